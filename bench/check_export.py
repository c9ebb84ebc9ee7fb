#!/usr/bin/env python3
"""Checks Gymnasium env files exported from whole-env scripts ("Baixar como Python").

    bench/check_export.sh                        # exports the lessons' scripts, then runs this
    python bench/check_export.py FILE.py ...     # files already exported

For each file, in this interpreter (the venv's, with Gymnasium and Stable-Baselines3):
  1. import it (which runs its gym.register), and read the class and the id it registers;
  2. gymnasium.utils.env_checker.check_env on an instance of the class, and again on
     gym.make(id).unwrapped (with a spec, Gymnasium also checks that reset(seed=...) repeats
     the observation), then SB3's stable_baselines3.common.env_checker.check_env: each must
     pass with no warning but the two ALLOWED below, which are printed;
  3. a few seeded episodes with random actions: reset with the same seed repeats the
     observation; every observation has the space's dtype and shape and lies in the space
     (except the one that ends an episode by leaving it); rewards are floats, terminated and
     truncated bools;
  4. run the file as the student would, `python FILE.py`, in its directory: its __main__ block
     (both check_envs and a short PPO training) must exit 0, print its three "ok" lines and
     write no warning to stderr but the ALLOWED ones.
Exits 1 if anything fails, after checking every file.

ALLOWED warnings, neither about the export: "Box low's/high's precision lowered by casting to
float32" is the student's own code (the module's spaces.Box(low=np.array([-1.0, ...]),
dtype=np.float32) has float64 bounds), kept as written; "Not able to test alternative render
modes due to the environment not having a spec" is Gymnasium's check_env on an instance made by
hand, check_env(Class()), which the exported file's __main__ block runs as the course does.
"""

import importlib.util
import os
import re
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

REGISTER = re.compile(r'^gym\.register\(id="([^"]+)", entry_point=(\w+), max_episode_steps=(\d+)\)$', re.M)
ALLOWED = ["precision lowered by casting to float32", "Not able to test alternative render modes"]
OK_LINES = ["check_env do Gymnasium: ok", "check_env do Stable-Baselines3: ok", "PPO: 2048 passos de treino, ok"]


def allowed(message):
    return any(a in message for a in ALLOWED)


def no_warnings(what, fn):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn()
    messages = sorted({re.sub(r"\x1b\[[0-9;]*m", "", str(w.message)) for w in caught})
    bad = [m for m in messages if not allowed(m)]
    if bad:
        raise AssertionError(f"{what}: " + "; ".join(bad))
    print(f"  {what}: ok" + ("" if messages else ", no warnings"))
    for m in messages:
        print(f"    (allowed) {m}")


def rollouts(env, episodes=5, steps=300):
    space = env.observation_space
    env.action_space.seed(0)
    for episode in range(episodes):
        first, _ = env.reset(seed=episode)
        again, _ = env.reset(seed=episode)
        assert np.array_equal(first, again), f"reset(seed={episode}) does not repeat the observation"
        obs = first
        for t in range(steps):
            assert obs.dtype == space.dtype and obs.shape == space.shape, f"obs {obs.dtype}{obs.shape} at step {t}"
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            assert type(reward) is float, f"reward is {type(reward).__name__}"
            assert type(terminated) is bool and type(truncated) is bool, "terminated/truncated not bool"
            assert terminated or obs in space, f"step {t}: obs {obs} outside the space without ending"
            if terminated or truncated:
                break


def check(path):
    text = open(path, encoding="utf-8").read()
    found = REGISTER.findall(text)
    assert len(found) == 1, "no single gym.register(...) line"
    env_id, class_name, max_steps = found[0]
    print(f"{os.path.basename(path)}: class {class_name}, id {env_id}, max_episode_steps {max_steps}")

    spec = importlib.util.spec_from_file_location(f"exported_{class_name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    cls = getattr(module, class_name)
    assert issubclass(cls, gym.Env)
    assert gym.spec(env_id).max_episode_steps == int(max_steps)

    no_warnings(f"Gymnasium check_env({class_name}())", lambda: check_env(cls()))
    no_warnings(f"Gymnasium check_env(gym.make({env_id!r}).unwrapped)", lambda: check_env(gym.make(env_id).unwrapped))
    no_warnings(f"SB3 check_env({class_name}())", lambda: sb3_check_env(cls()))
    no_warnings("seeded episodes of random actions", lambda: rollouts(cls()))

    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    run = subprocess.run(
        [sys.executable, os.path.basename(path)],
        cwd=os.path.dirname(os.path.abspath(path)),
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    out = run.stdout.splitlines()
    stray = [l for l in run.stderr.splitlines() if ("Warn" in l or "WARN" in l) and not allowed(l)]
    if run.returncode != 0 or out != OK_LINES or stray:
        raise AssertionError(
            f"python {os.path.basename(path)}: exit {run.returncode}\n--- stdout\n{run.stdout}--- stderr\n{run.stderr}"
        )
    print(f"  python {os.path.basename(path)}: exit 0")
    for line in out:
        print(f"    | {line}")


def main(paths):
    if not paths:
        sys.exit(__doc__)
    failed = 0
    for path in paths:
        try:
            check(path)
        except Exception as e:  # report and go on with the next file
            failed += 1
            print(f"  FAILED: {type(e).__name__}: {e}")
    print(f"{len(paths) - failed}/{len(paths)} exported files pass")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main(sys.argv[1:])
