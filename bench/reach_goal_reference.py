#!/usr/bin/env python3
"""Python reference for Reforço's `ReachGoal-v0` and `ReachGoal-v1` (src/rl/env/reach_goal.rs).

`ReachGoal-v0` is the course's `RoboAlcancaObjetivo` (módulo 2.3, Parte 3.2) ported to Gymnasium
faithfully, except that it draws from `self.np_random` (seeded by `reset(seed=...)`) instead of the
global `np.random` (the course's bug: `reset(seed)` did not make episodes reproducible).
`ReachGoal-v1` is the same robot, arena, start/goal distributions, 200-step limit and 0.3 m success
radius, with an egocentric bounded observation and a progress reward so that PPO learns it.

Subcommands (run from the repo root with a venv made by bench/venv.sh, e.g. bench/.venv/bin/python):

    python bench/reach_goal_reference.py controllers            # random / proportional baselines
    python bench/reach_goal_reference.py train --env v1 --preset course --seed 0 --steps 200000
    python bench/reach_goal_reference.py train --env v1 --preset tuned  --seed 0 --steps 200000
    python bench/reach_goal_reference.py train --env v0 --preset course --seed 0 --steps 100000
    python bench/reach_goal_reference.py train --env v1 --preset tuned --seed 0 --save /tmp/v1.zip
    python bench/reach_goal_reference.py eval --env v1 --model /tmp/v1.zip

Every evaluation is deterministic: 1,000 episodes with reset seeds 1_000_000..1_000_999, all run
in lockstep (one batched policy call per step), reporting success rate and mean return ± std.
`train` also evaluates at 25k/50k/100k/200k steps (cheap thanks to the batched evaluator). Each
evaluation prints one JSON line; `--results FILE` (before the subcommand) also appends them to FILE.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit

# --- shared robot, arena, episode constants (v0 and v1) -----------------------------------------

DT = 0.1  # s
MAX_LINEAR = 0.5  # m/s for a0 = 1
MAX_ANGULAR = 1.0  # rad/s for a1 = 1
ARENA = 10.0  # |x| or |y| > ARENA leaves the arena
GOAL_RADIUS = 0.3  # success when distance < GOAL_RADIUS
START_LOW, START_HIGH = -2.0, 2.0
GOAL_LOW, GOAL_HIGH = 3.0, 7.0
MAX_EPISODE_STEPS = 200

EVAL_SEED0 = 1_000_000
EVAL_EPISODES = 1_000

# --- v1 constants ------------------------------------------------------------------------------

V1_D_SCALE = 10.0  # obs[0] = min(distance / V1_D_SCALE, 1)
V1_PROGRESS_GAIN = 1.0  # reward per metre of progress towards the goal
V1_SUCCESS_BONUS = 10.0
V1_TIME_PENALTY = 0.01  # per step
V1_OUT_PENALTY = 10.0  # leaving the arena


def wrap_angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def robot_step(x: float, y: float, theta: float, a0: float, a1: float):
    """The course's unicycle kinematics: one explicit-Euler step of dt = 0.1 s.

    Position uses the heading *before* the turn, then theta is wrapped with atan2(sin, cos).
    """
    v = a0 * MAX_LINEAR
    w = a1 * MAX_ANGULAR
    x = x + v * math.cos(theta) * DT
    y = y + v * math.sin(theta) * DT
    theta = wrap_angle(theta + w * DT)
    return x, y, theta


class _ReachGoalBase(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self):
        super().__init__()
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.x = self.y = self.theta = 0.0
        self.gx = self.gy = 0.0

    # Shared reset: start uniform(-2,2)^2, theta uniform(-pi,pi), goal uniform(3,7)^2, drawn in
    # that order (x, y, theta, gx, gy) from self.np_random; options start/goal override.
    def _reset_state(self, seed, options):
        super().reset(seed=seed)
        rng = self.np_random
        pos = rng.uniform(START_LOW, START_HIGH, size=2)
        theta = rng.uniform(-math.pi, math.pi)
        goal = rng.uniform(GOAL_LOW, GOAL_HIGH, size=2)
        self.x, self.y, self.theta = float(pos[0]), float(pos[1]), float(theta)
        self.gx, self.gy = float(goal[0]), float(goal[1])
        if options:
            if "start" in options:
                self.x, self.y, self.theta = (float(v) for v in options["start"])
            if "goal" in options:
                self.gx, self.gy = (float(v) for v in options["goal"])

    def distance(self) -> float:
        return math.hypot(self.x - self.gx, self.y - self.gy)

    def bearing_error(self) -> float:
        """Angle from the robot's heading to the goal, wrapped to [-pi, pi]."""
        return wrap_angle(math.atan2(self.gy - self.y, self.gx - self.x) - self.theta)

    def _move(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)  # as SB3 clips
        self.x, self.y, self.theta = robot_step(self.x, self.y, self.theta, a[0], a[1])

    def _out_of_arena(self) -> bool:
        return abs(self.x) > ARENA or abs(self.y) > ARENA


class ReachGoalV0(_ReachGoalBase):
    """The course's RoboAlcancaObjetivo, seeded properly. Observation [x, y, theta, gx, gy]."""

    def __init__(self):
        super().__init__()
        self.observation_space = spaces.Box(
            low=np.array([-10, -10, -np.pi, -10, -10], dtype=np.float32),
            high=np.array([10, 10, np.pi, 10, 10], dtype=np.float32),
            dtype=np.float32,
        )

    def _obs(self):
        return np.array([self.x, self.y, self.theta, self.gx, self.gy], dtype=np.float32)

    def reset(self, seed=None, options=None):
        self._reset_state(seed, options)
        return self._obs(), {"distance": self.distance(), "is_success": False}

    def step(self, action):
        self._move(action)
        d = self.distance()
        reward = -d
        terminated = False
        success = d < GOAL_RADIUS
        if success:
            reward += 100.0
            terminated = True
        if self._out_of_arena():
            reward -= 50.0
            terminated = True
        reward -= 0.1
        return self._obs(), reward, terminated, False, {"distance": d, "is_success": success}


class ReachGoalV1(_ReachGoalBase):
    """Same robot and episodes; egocentric bounded observation, progress reward.

    obs = [min(d / 10, 1), cos(e), sin(e)] with d the distance to the goal and e the bearing error
    (angle from heading to goal, wrapped). Box low [0, -1, -1], high [1, 1, 1].
    reward = 1.0 * (d_prev - d) - 0.01, +10 on success (d < 0.3, terminates),
    -10 on leaving the arena (terminates).
    """

    def __init__(self):
        super().__init__()
        self.observation_space = spaces.Box(
            low=np.array([0.0, -1.0, -1.0], dtype=np.float32),
            high=np.array([1.0, 1.0, 1.0], dtype=np.float32),
            dtype=np.float32,
        )
        self.prev_d = 0.0

    def _obs(self):
        d = self.distance()
        e = self.bearing_error()
        return np.array([min(d / V1_D_SCALE, 1.0), math.cos(e), math.sin(e)], dtype=np.float32)

    def reset(self, seed=None, options=None):
        self._reset_state(seed, options)
        self.prev_d = self.distance()
        return self._obs(), {"distance": self.prev_d, "is_success": False}

    def step(self, action):
        self._move(action)
        d = self.distance()
        reward = V1_PROGRESS_GAIN * (self.prev_d - d) - V1_TIME_PENALTY
        self.prev_d = d
        terminated = False
        success = d < GOAL_RADIUS
        if success:
            reward += V1_SUCCESS_BONUS
            terminated = True
        elif self._out_of_arena():
            reward -= V1_OUT_PENALTY
            terminated = True
        return self._obs(), reward, terminated, False, {"distance": d, "is_success": success}


ENVS = {"v0": ReachGoalV0, "v1": ReachGoalV1}


def make_env(version: str):
    return TimeLimit(ENVS[version](), max_episode_steps=MAX_EPISODE_STEPS)


# --- controllers --------------------------------------------------------------------------------

P_K_DIST = 2.0  # a0 = clip(P_K_DIST * d, 0, 1) * max(cos e, 0): full speed beyond 0.5 m
P_K_HEAD = 2.0  # a1 = clip(P_K_HEAD * e, -1, 1)


def proportional_action(x, y, theta, gx, gy, allow_reverse=False):
    """Go-to-goal: forward speed ∝ distance (clipped) times max(cos e, 0), turn ∝ heading error.

    With allow_reverse, the robot drives backwards when the goal is behind it (|e| > pi/2):
    speed sign follows cos e and it turns its *back* towards the goal.
    """
    d = math.hypot(gx - x, gy - y)
    e = wrap_angle(math.atan2(gy - y, gx - x) - theta)
    speed = min(max(P_K_DIST * d, 0.0), 1.0)
    if allow_reverse and abs(e) > math.pi / 2:
        e_back = wrap_angle(e - math.pi)
        return np.array([-speed * math.cos(e_back), np.clip(P_K_HEAD * e_back, -1, 1)], np.float32)
    return np.array([speed * max(math.cos(e), 0.0), np.clip(P_K_HEAD * e, -1, 1)], np.float32)


# --- batched deterministic evaluation -----------------------------------------------------------


def evaluate(version: str, act_batch, episodes=EVAL_EPISODES, seed0=EVAL_SEED0):
    """Runs `episodes` envs in lockstep, env i reset with seed seed0 + i.

    act_batch(obs [n, obs_dim], envs) -> actions [n, 2]. Returns a dict of stats.
    """
    envs = [make_env(version) for _ in range(episodes)]
    obs = np.stack([e.reset(seed=seed0 + i)[0] for i, e in enumerate(envs)])
    active = np.ones(episodes, bool)
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, int)
    success = np.zeros(episodes, bool)
    while active.any():
        idx = np.flatnonzero(active)
        acts = act_batch(obs[idx], [envs[i] for i in idx])
        for j, i in enumerate(idx):
            o, r, term, trunc, info = envs[i].step(acts[j])
            obs[i] = o
            returns[i] += r
            lengths[i] += 1
            if term or trunc:
                active[i] = False
                success[i] = bool(info.get("is_success", False))
    return {
        "success": float(success.mean()),
        "mean_return": float(returns.mean()),
        "std_return": float(returns.std()),
        "mean_length": float(lengths.mean()),
    }


def model_actor(model):
    def act(obs, _envs):
        a, _ = model.predict(obs, deterministic=True)  # SB3 clips to the action space here
        return a

    return act


def controller_actor(allow_reverse):
    def act(_obs, envs):
        out = []
        for e in envs:
            u = e.unwrapped
            out.append(proportional_action(u.x, u.y, u.theta, u.gx, u.gy, allow_reverse))
        return np.stack(out)

    return act


def random_actor(seed=0):
    space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    space.seed(seed)

    def act(obs, _envs):
        return np.stack([space.sample() for _ in range(len(obs))])

    return act


def reachable_fraction(episodes=EVAL_EPISODES, seed0=EVAL_SEED0):
    """Share of eval episodes whose goal is within 200 steps of straight full-speed driving."""
    budget = MAX_EPISODE_STEPS * MAX_LINEAR * DT
    ok = 0
    for i in range(episodes):
        e = ReachGoalV0()
        e.reset(seed=seed0 + i)
        ok += e.distance() - GOAL_RADIUS < budget
    return ok / episodes


# --- SB3 ----------------------------------------------------------------------------------------

PRESETS = {
    # The course's Parte 3.3 settings (clip_range 0.2 and 1 env are SB3 defaults).
    "course": dict(
        n_envs=1, learning_rate=3e-4, n_steps=2048, batch_size=64, n_epochs=10,
        gamma=0.99, gae_lambda=0.95, clip_range=0.2,
    ),
    # 8 envs x 64 steps (rollouts of 512, so 4 times more updates per step than the course's 2,048),
    # minibatches of 128, lr 1e-3. Measured on the 1,000 eval seeds, seeds 0 / 1 / 2: 80.3 / 94.8 /
    # 95.0 % at 10k steps, 95.1 / 95.1 / 95.3 % from 50k to 200k. The course settings need ~25-50k
    # (1.8 % / 0.3 % at 10k) and end at 95.1-95.3 %; 8 x 256 with batch 256 behaves like the course.
    "tuned": dict(
        n_envs=8, learning_rate=1e-3, n_steps=64, batch_size=128, n_epochs=10,
        gamma=0.99, gae_lambda=0.95, clip_range=0.2,
    ),
}

RESULTS = None  # set by --results


def log_result(row):
    print(json.dumps(row), flush=True)
    if RESULTS:
        with open(RESULTS, "a") as f:
            f.write(json.dumps(row) + "\n")


def cmd_train(args):
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    hp = dict(PRESETS[args.preset])
    for kv in args.set or []:
        k, v = kv.split("=", 1)
        hp[k] = json.loads(v)
    n_envs = hp.pop("n_envs", 1)
    policy_kwargs = hp.pop("policy_kwargs", None)
    if policy_kwargs and "activation_fn" in policy_kwargs:
        policy_kwargs["activation_fn"] = getattr(torch.nn, policy_kwargs["activation_fn"])
    venv = make_vec_env(lambda: make_env(args.env), n_envs=n_envs, seed=args.seed)
    model = PPO("MlpPolicy", venv, seed=args.seed, verbose=0, device="cpu",
                policy_kwargs=policy_kwargs, **hp)
    checkpoints = sorted(int(c) for c in args.checkpoints.split(",") if int(c) <= args.steps)
    base = dict(env=args.env, preset=args.preset, overrides=args.set or [], seed=args.seed,
                n_envs=n_envs)
    t0 = time.time()

    class EvalAt(BaseCallback):
        def __init__(self):
            super().__init__()
            self.pending = list(checkpoints)

        def _on_step(self):
            while self.pending and self.num_timesteps >= self.pending[0]:
                self.pending.pop(0)
                stats = evaluate(args.env, model_actor(self.model))
                log_result(dict(base, steps=self.num_timesteps,
                                wall_s=round(time.time() - t0, 1), **stats))
            return True

    model.learn(total_timesteps=args.steps, callback=EvalAt())
    if args.save:
        os.makedirs(os.path.dirname(args.save) or ".", exist_ok=True)
        model.save(args.save)
    if not checkpoints or checkpoints[-1] < model.num_timesteps:
        stats = evaluate(args.env, model_actor(model))
        log_result(dict(base, steps=model.num_timesteps, wall_s=round(time.time() - t0, 1),
                        **stats))


def cmd_eval(args):
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    model = PPO.load(args.model, device="cpu")
    print(json.dumps(dict(env=args.env, model=args.model, **evaluate(args.env, model_actor(model)))))


def cmd_controllers(args):
    print(json.dumps({"reachable_straight_line": reachable_fraction()}))
    for version in args.envs.split(","):
        for name, actor in [
            ("random", random_actor(0)),
            ("proportional", controller_actor(False)),
            ("proportional_reverse", controller_actor(True)),
        ]:
            log_result(dict(env=version, preset=name, seed=None, steps=0, **evaluate(version, actor)))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--results", default=None, help="also append every evaluation row to this file")
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train", help="train SB3 PPO and evaluate at checkpoints")
    t.add_argument("--env", choices=ENVS, default="v1")
    t.add_argument("--preset", choices=PRESETS, default="course")
    t.add_argument("--set", action="append", metavar="KEY=JSON",
                   help="override a PPO kwarg, e.g. --set n_envs=8 --set ent_coef=0.0")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--steps", type=int, default=200_000)
    t.add_argument("--checkpoints", default="25000,50000,100000,200000")
    t.add_argument("--save", default=None, help="path of the .zip to save the final model to")
    e = sub.add_parser("eval", help="evaluate a saved model on the 1,000 eval seeds")
    e.add_argument("--env", choices=ENVS, default="v1")
    e.add_argument("--model", required=True)
    c = sub.add_parser("controllers", help="random and proportional baselines on the eval seeds")
    c.add_argument("--envs", default="v0,v1")
    args = p.parse_args(argv)
    global RESULTS
    RESULTS = args.results
    {"train": cmd_train, "eval": cmd_eval, "controllers": cmd_controllers}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
