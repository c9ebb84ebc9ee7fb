#!/usr/bin/env python3
"""Gymnasium / SB3 half of `bench/side_by_side.sh`: the same measurements as `reforco bench`.

Prints a JSON list of rows shaped like `reforco bench --json`
(`{what, env, steps, seconds, steps_per_second}`), `what` in `env.step`, `train course`,
`train tuned`, all on CartPole-v1 and on one CPU thread:

    python bench/sb3_side.py --env-steps 1000000 --timesteps 50000
    python bench/sb3_side.py --only step            # just the raw stepping row
    python bench/sb3_side.py --only course --only tuned

* `env.step`: `gym.make("CartPole-v1")` (with its default wrappers), actions drawn beforehand,
  reset when an episode ends, `--env-steps` steps timed.
* `train course`: `PPO("MlpPolicy", ...)` with SB3's defaults on `make_vec_env(..., n_envs=1)`.
* `train tuned`: rl-baselines3-zoo's CartPole-v1 hyperparameters on `make_vec_env(..., n_envs=8)`
  (DummyVecEnv). Learning rate and clip range decay linearly to 0.
Training rows time the `learn` call only (model construction excluded, as in `reforco bench`);
`steps` is `model.num_timesteps` (a whole number of rollouts, like Reforço).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

ENV_ID = "CartPole-v1"


def linear(initial: float):
    """rl-baselines3-zoo's `lin_<v>`: the value falls linearly from `initial` to 0."""

    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


def course_kwargs() -> dict:
    return {}  # SB3's defaults


def tuned_kwargs() -> dict:
    return dict(
        n_steps=32,
        batch_size=256,
        gae_lambda=0.8,
        gamma=0.98,
        n_epochs=20,
        ent_coef=0.0,
        learning_rate=linear(1e-3),
        clip_range=linear(0.2),
    )


PRESETS = {"course": (1, course_kwargs), "tuned": (8, tuned_kwargs)}


def row(what: str, steps: int, seconds: float) -> dict:
    return {"what": what, "env": ENV_ID, "steps": int(steps), "seconds": seconds, "steps_per_second": steps / seconds}


def env_stepping(steps: int, seed: int = 0) -> dict:
    env = gym.make(ENV_ID)
    actions = np.random.default_rng(seed).integers(0, 2, size=steps).tolist()
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
    seconds = time.perf_counter() - start
    env.close()
    return row("env.step", steps, seconds)


def make_model(preset: str, seed: int = 0):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    n_envs, kwargs = PRESETS[preset]
    venv = make_vec_env(ENV_ID, n_envs=n_envs, seed=seed)
    return PPO("MlpPolicy", venv, device="cpu", verbose=0, seed=seed, **kwargs())


def training(preset: str, timesteps: int, seed: int = 0) -> dict:
    model = make_model(preset, seed)
    start = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    seconds = time.perf_counter() - start
    return row(f"train {preset}", model.num_timesteps, seconds)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--env-steps", type=int, default=1_000_000)
    p.add_argument("--timesteps", type=int, default=50_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--only", action="append", choices=["step", "course", "tuned"], help="repeatable; default all")
    a = p.parse_args()
    torch.set_num_threads(1)
    which = a.only or ["step", "course", "tuned"]
    rows = []
    if "step" in which:
        rows.append(env_stepping(a.env_steps, a.seed))
    for preset in ("course", "tuned"):
        if preset in which:
            rows.append(training(preset, a.timesteps, a.seed))
    json.dump(rows, sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
