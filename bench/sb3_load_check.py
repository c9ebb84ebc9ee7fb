#!/usr/bin/env python3
"""Checks that a CartPole-v1 model saved by `reforco train` loads into SB3 and behaves the same.

    python bench/sb3_load_check.py --model /tmp/cp_tuned.safetensors

1. Prints the file's safetensors metadata (format, env id, hyperparameters, timesteps).
2. Builds `PPO("MlpPolicy", gym.make("CartPole-v1"))` and loads the tensors with
   `model.policy.load_state_dict(sd, strict=True)` (fails on any missing, extra or misshaped key).
3. For ~50 observations (random, in CartPole's usual range, plus reset states) compares SB3's
   deterministic action, `policy.predict_values` and the action logits
   (`policy.get_distribution(obs).distribution.logits`, which torch normalises to log-probs; the
   raw `action_net` output is compared too) with `reforco predict` for the same observations.
   Prints the max absolute differences; exits 1 if an action differs or a difference > --tol.
4. Evaluates the loaded SB3 model with `evaluate_policy(..., n_eval_episodes=20,
   deterministic=True)` and prints mean ± std (and `reforco eval` on the same file, for reference).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from safetensors import safe_open  # noqa: E402
from safetensors.torch import load_file  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.evaluation import evaluate_policy  # noqa: E402
from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
ENV_ID = "CartPole-v1"


def observations(n_random: int, n_reset: int, seed: int) -> np.ndarray:
    """Random states inside the non-terminal region, plus `env.reset` states."""
    rng = np.random.default_rng(seed)
    low = np.array([-2.4, -3.0, -0.2095, -3.5])
    high = -low
    rand = rng.uniform(low, high, size=(n_random, 4))
    env = gym.make(ENV_ID)
    resets = [env.reset(seed=seed + i)[0] for i in range(n_reset)]
    env.close()
    return np.concatenate([rand, np.array(resets)]).astype(np.float32)


def reforco_predict(binary: str, model: str, obs: np.ndarray, batch: int) -> list[dict]:
    out = []
    for i in range(0, len(obs), batch):
        # repr of the float32 value as a double parses back to the same f32 in Rust.
        arg = ";".join(",".join(repr(float(v)) for v in o) for o in obs[i : i + batch])
        res = subprocess.run([binary, "predict", "--model", model, "--obs", arg], check=True, capture_output=True, text=True)
        out += [json.loads(line) for line in res.stdout.splitlines() if line.strip()]
    if len(out) != len(obs):
        raise SystemExit(f"reforco predict returned {len(out)} rows for {len(obs)} observations")
    return out


def print_metadata(path: str) -> None:
    with safe_open(path, "pt") as f:
        meta = f.metadata() or {}
    print("safetensors metadata:")
    for k, v in meta.items():
        if k == "reforco":
            continue
        print(f"  {k}: {v}")
    if "reforco" in meta:
        info = json.loads(meta["reforco"])
        print("  reforco (JSON):")
        for k, v in info.items():
            if k == "hyperparameters":
                print("    hyperparameters:")
                for hk, hv in v.items():
                    print(f"      {hk}: {json.dumps(hv)}")
            else:
                print(f"    {k}: {json.dumps(v)}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="a CartPole-v1 .safetensors from `reforco train`")
    p.add_argument("--reforco", default=str(ROOT / "target" / "release" / "reforco"))
    p.add_argument("--n-random", type=int, default=40)
    p.add_argument("--n-reset", type=int, default=10)
    p.add_argument("--batch", type=int, default=10, help="observations per `reforco predict` call")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--tol", type=float, default=1e-4)
    p.add_argument("--eval-episodes", type=int, default=20)
    p.add_argument("--eval-seed", type=int, default=1000)
    a = p.parse_args()
    torch.set_num_threads(1)

    print_metadata(a.model)
    print()

    model = PPO("MlpPolicy", gym.make(ENV_ID), device="cpu", verbose=0)
    sd = load_file(a.model)
    try:
        model.policy.load_state_dict(sd, strict=True)
    except RuntimeError as e:
        print(f"FAIL: load_state_dict(strict=True): {e}")
        return 1
    print(f"load_state_dict(strict=True): ok ({len(sd)} tensors, {sum(t.numel() for t in sd.values())} parameters)")
    model.policy.set_training_mode(False)

    obs = observations(a.n_random, a.n_reset, a.seed)
    ours = reforco_predict(a.reforco, a.model, obs, a.batch)

    actions_sb3, _ = model.predict(obs, deterministic=True)
    with torch.no_grad():
        t = torch.as_tensor(obs)
        values_sb3 = model.policy.predict_values(t).numpy()[:, 0]
        logits_sb3 = model.policy.get_distribution(t).distribution.logits.numpy()
        latent_pi = model.policy.mlp_extractor.forward_actor(model.policy.extract_features(t))
        raw_sb3 = model.policy.action_net(latent_pi).numpy()

    obs_back = np.array([r["obs"] for r in ours], dtype=np.float32)
    actions_ours = np.array([int(round(r["action"][0])) for r in ours])
    values_ours = np.array([r["value"] for r in ours], dtype=np.float64)
    raw_ours = np.array([r["distribution"]["logits"] for r in ours], dtype=np.float64)
    # torch's Categorical stores logits normalised to log-probabilities: do the same to ours.
    m = raw_ours.max(axis=1, keepdims=True)
    logits_ours = raw_ours - (m + np.log(np.exp(raw_ours - m).sum(axis=1, keepdims=True)))

    obs_diff = float(np.abs(obs_back - obs).max())
    action_mismatch = int((actions_ours != actions_sb3).sum())
    d_value = float(np.abs(values_ours - values_sb3).max())
    r_value = float((np.abs(values_ours - values_sb3) / np.maximum(1.0, np.abs(values_sb3))).max())
    d_logits = float(np.abs(logits_ours - logits_sb3).max())
    d_raw = float(np.abs(raw_ours - raw_sb3).max())

    print(f"{len(obs)} observations ({a.n_random} random, {a.n_reset} reset states), "
          f"{sum(actions_sb3 == 0)} with action 0 and {sum(actions_sb3 == 1)} with action 1 in SB3")
    print(f"  observations round-trip (max |diff|):           {obs_diff:.3g}")
    print(f"  deterministic actions differing:                {action_mismatch} / {len(obs)}")
    print(f"  value, predict_values (max |diff|):             {d_value:.3g}  (|value| up to {np.abs(values_sb3).max():.3g}; relative {r_value:.3g})")
    print(f"  logits, get_distribution().distribution.logits: {d_logits:.3g}")
    print(f"  raw action_net output (max |diff|):             {d_raw:.3g}")
    worst = max(obs_diff, d_value, d_logits, d_raw)
    ok = action_mismatch == 0 and worst <= a.tol
    print(f"  => {'PASS' if ok else 'FAIL'} (tolerance {a.tol:g} absolute; float32 rounding alone gives ~1e-6 relative)")
    print()

    env = DummyVecEnv([lambda: Monitor(gym.make(ENV_ID))])
    env.seed(a.eval_seed)
    mean, std = evaluate_policy(model, env, n_eval_episodes=a.eval_episodes, deterministic=True)
    print(f"SB3 evaluate_policy, {a.eval_episodes} episodes, deterministic (env seed {a.eval_seed}): {mean:.2f} ± {std:.2f}")
    res = subprocess.run([a.reforco, "eval", "--model", a.model, "--episodes", str(a.eval_episodes), "--seed", str(a.eval_seed)],
                         capture_output=True, text=True)
    if res.returncode == 0:
        ev = json.loads(res.stdout)
        print(f"reforco eval, same file, {a.eval_episodes} episodes, seed {a.eval_seed}:              "
              f"{ev['mean_reward']:.2f} ± {ev['std_reward']:.2f}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
