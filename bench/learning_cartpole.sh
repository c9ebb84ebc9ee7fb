#!/usr/bin/env bash
# CartPole-v1 learning acceptance figures for Reforço, with SB3 beside it.
#   (a) `tuned`, seeds TUNED_SEEDS, TUNED_TIMESTEPS each: `reforco train`, then
#       `reforco eval --episodes 20 --seed 1000` (deterministic); mean_reward per seed and how many
#       seeds reach >= 475.
#   (b) `course`, seeds COURSE_SEEDS, COURSE_TIMESTEPS each, with --log-json: the first
#       time/total_timesteps at which rollout/ep_rew_mean >= 475 (or "never within N").
#   (c) the same as (b) for SB3 2.x PPO("MlpPolicy") with its defaults, seeds SB3_SEEDS: a callback
#       reads ep_info_buffer after each rollout (the mean of the last 100 episode returns, exactly
#       SB3's rollout/ep_rew_mean); training stops as soon as it reaches the threshold.
#
# Usage (from anywhere):
#   bench/learning_cartpole.sh
#   VENV=path/to/venv SB3_SEEDS="0 1" bench/learning_cartpole.sh
#   KEEP=/tmp/learning bench/learning_cartpole.sh      # keep models and logs in /tmp/learning
# Defaults: TUNED_SEEDS="0 1 2 3 4", TUNED_TIMESTEPS=100000, COURSE_SEEDS="0 1 2 3 4",
# COURSE_TIMESTEPS=150000, SB3_SEEDS="0 1 2", THRESHOLD=475, VENV=bench/.venv (created if missing).
# Everything runs one after the other on one thread (RAYON_NUM_THREADS=1, torch.set_num_threads(1)).
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$(pwd)

TUNED_SEEDS=${TUNED_SEEDS:-"0 1 2 3 4"}
TUNED_TIMESTEPS=${TUNED_TIMESTEPS:-100000}
COURSE_SEEDS=${COURSE_SEEDS:-"0 1 2 3 4"}
COURSE_TIMESTEPS=${COURSE_TIMESTEPS:-150000}
SB3_SEEDS=${SB3_SEEDS:-"0 1 2"}
THRESHOLD=${THRESHOLD:-475}
EVAL_EPISODES=${EVAL_EPISODES:-20}
EVAL_SEED=${EVAL_SEED:-1000}
VENV=${VENV:-bench/.venv}

case "${1:-}" in -h|--help) sed -n '2,20p' "$0"; exit 0 ;; esac

# shellcheck source=bench/venv.sh
. bench/venv.sh

cargo build --release >&2
REFORCO="$ROOT/target/release/reforco"
export RAYON_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

if [ -n "${KEEP:-}" ]; then
    OUT=$KEEP; mkdir -p "$OUT"
else
    OUT=$(mktemp -d "${TMPDIR:-/tmp}/learning_cartpole.XXXXXX")
    trap 'rm -rf "$OUT"' EXIT
fi
RESULTS="$OUT/results.jsonl"
: >"$RESULTS"
START=$(date +%s)
echo "before: $(uptime)" >&2

# First total_timesteps with ep_rew_mean >= THRESHOLD in a `reforco train --log-json` file, and the
# last ep_rew_mean, as one JSON object.
first_reach() {
    "$PY" - "$1" "$THRESHOLD" <<'EOF'
import json, sys
path, thr = sys.argv[1], float(sys.argv[2])
first, last, total = None, None, 0
for line in open(path):
    r = json.loads(line)
    total = int(r["time/total_timesteps"])
    if "rollout/ep_rew_mean" in r:
        last = r["rollout/ep_rew_mean"]
        if first is None and last >= thr:
            first = total
print(json.dumps({"first": first, "last_ep_rew_mean": last, "total": total}))
EOF
}

# (a) tuned
for seed in $TUNED_SEEDS; do
    echo "(a) reforco tuned seed $seed" >&2
    t0=$(date +%s.%N)
    "$REFORCO" train --env CartPole-v1 --preset tuned --timesteps "$TUNED_TIMESTEPS" --seed "$seed" \
        --out "$OUT/tuned_$seed.safetensors" --log-interval 0 2>/dev/null
    t1=$(date +%s.%N)
    ev=$("$REFORCO" eval --model "$OUT/tuned_$seed.safetensors" --episodes "$EVAL_EPISODES" --seed "$EVAL_SEED")
    "$PY" -c "import json,sys; e=json.loads(sys.argv[1]); print(json.dumps({'part':'a','seed':int(sys.argv[2]),'mean':e['mean_reward'],'std':e['std_reward'],'seconds':float(sys.argv[3])}))" \
        "$ev" "$seed" "$(echo "$t1 - $t0" | bc)" >>"$RESULTS"
done

# (b) course, Reforço
for seed in $COURSE_SEEDS; do
    echo "(b) reforco course seed $seed" >&2
    t0=$(date +%s.%N)
    "$REFORCO" train --env CartPole-v1 --preset course --timesteps "$COURSE_TIMESTEPS" --seed "$seed" \
        --out "$OUT/course_$seed.safetensors" --log-interval 0 --log-json "$OUT/course_$seed.jsonl" 2>/dev/null
    t1=$(date +%s.%N)
    fr=$(first_reach "$OUT/course_$seed.jsonl")
    ev=$("$REFORCO" eval --model "$OUT/course_$seed.safetensors" --episodes "$EVAL_EPISODES" --seed "$EVAL_SEED")
    "$PY" -c "import json,sys; f=json.loads(sys.argv[1]); e=json.loads(sys.argv[2]); f.update(part='b',impl='Reforço',seed=int(sys.argv[3]),seconds=float(sys.argv[4]),eval=e['mean_reward']); print(json.dumps(f))" \
        "$fr" "$ev" "$seed" "$(echo "$t1 - $t0" | bc)" >>"$RESULTS"
done

# (c) course, SB3
for seed in $SB3_SEEDS; do
    echo "(c) SB3 course seed $seed" >&2
    "$PY" - "$seed" "$COURSE_TIMESTEPS" "$THRESHOLD" >>"$RESULTS" <<'EOF'
import json, sys, time
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

seed, total, thr = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
torch.set_num_threads(1)

class FirstReach(BaseCallback):
    """After each rollout: mean of ep_info_buffer (= rollout/ep_rew_mean); stop once >= thr."""
    def __init__(self):
        super().__init__()
        self.first, self.last = None, None
    def _on_rollout_end(self) -> None:
        buf = self.model.ep_info_buffer
        if buf:
            self.last = float(np.mean([ep["r"] for ep in buf]))
            if self.first is None and self.last >= thr:
                self.first = self.model.num_timesteps
    def _on_step(self) -> bool:
        return self.first is None

model = PPO("MlpPolicy", make_vec_env("CartPole-v1", n_envs=1, seed=seed), device="cpu", verbose=0, seed=seed)
cb = FirstReach()
t0 = time.perf_counter()
model.learn(total_timesteps=total, callback=cb)
print(json.dumps({"part": "c", "impl": "SB3", "seed": seed, "first": cb.first, "last_ep_rew_mean": cb.last,
                  "total": model.num_timesteps, "seconds": time.perf_counter() - t0, "eval": None}))
EOF
done

echo "after:  $(uptime)" >&2
"$PY" - "$RESULTS" "$THRESHOLD" "$TUNED_TIMESTEPS" "$COURSE_TIMESTEPS" "$EVAL_EPISODES" "$EVAL_SEED" "$(( $(date +%s) - START ))" <<'EOF'
import json, statistics, sys
path, thr, tuned_ts, course_ts, n_eval, eval_seed, wall = sys.argv[1:]
thr = float(thr)
rows = [json.loads(l) for l in open(path)]
a = [r for r in rows if r["part"] == "a"]
bc = [r for r in rows if r["part"] in ("b", "c")]

print(f"(a) Reforço `tuned`, {tuned_ts} timesteps, `reforco eval --episodes {n_eval} --seed {eval_seed}` (deterministic)")
print()
print(f"| seed | mean_reward | std_reward | ≥ {thr:g} | train s |")
print("|---:|---:|---:|:---:|---:|")
for r in a:
    print(f"| {r['seed']} | {r['mean']:.1f} | {r['std']:.1f} | {'yes' if r['mean'] >= thr else 'no'} | {r['seconds']:.1f} |")
print()
print(f"{sum(r['mean'] >= thr for r in a)} of {len(a)} seeds reach mean_reward ≥ {thr:g}.")
print()
print(f"(b, c) `course` (SB3 defaults, 1 env), up to {course_ts} timesteps: first time/total_timesteps with "
      f"rollout/ep_rew_mean ≥ {thr:g}")
print()
print(f"| impl | seed | first reaches ≥ {thr:g} at | last ep_rew_mean | eval mean ({n_eval} ep) | train s |")
print("|---|---:|---:|---:|---:|---:|")
for r in bc:
    first = f"{r['first']:,}" if r["first"] is not None else f"never within {int(course_ts):,}"
    last = f"{r['last_ep_rew_mean']:.1f}" if r["last_ep_rew_mean"] is not None else "—"
    ev = f"{r['eval']:.1f}" if r.get("eval") is not None else "—"
    note = " (stopped there)" if r["impl"] == "SB3" and r["first"] is not None else ""
    print(f"| {r['impl']} | {r['seed']} | {first} | {last}{note} | {ev} | {r['seconds']:.1f} |")
print()
for impl in ("Reforço", "SB3"):
    rs = [r for r in bc if r["impl"] == impl]
    if not rs:
        continue
    got = [r["first"] for r in rs if r["first"] is not None]
    med = f"median first-reach {statistics.median(got):,.0f}" if got else "no seed reached it"
    print(f"- {impl}: {len(got)} of {len(rs)} seeds reach ≥ {thr:g} within {int(course_ts):,}; {med} (among those that did)")
print()
print(f"wall time {int(wall) // 60} min {int(wall) % 60} s")
EOF
