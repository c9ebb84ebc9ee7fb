#!/usr/bin/env bash
# Reforço vs Gymnasium/SB3 on CartPole-v1, same machine, same run, one CPU thread each:
#   (a) raw env stepping (random actions drawn beforehand, reset at episode end);
#   (b) PPO training throughput, `course` (SB3 defaults) and `tuned` (rl-baselines3-zoo), env
#       steps per second over the whole learn call.
# Rust (`reforco bench --json`) and Python (`bench/sb3_side.py`) run one after the other, never at
# the same time, alternating which goes first, REPS times; the table shows the median of each side
# and the ratio of medians (Reforço / Gymnasium-SB3).
#
# Usage (from anywhere):
#   bench/side_by_side.sh [--timesteps N] [--env-steps N] [--reps N]
#   VENV=path/to/venv bench/side_by_side.sh          # reuse an existing venv
# Defaults: TIMESTEPS=50000, ENV_STEPS=1000000, REPS=3, VENV=bench/.venv (created if missing with
# `pip install stable-baselines3 gymnasium torch`). The same settings can come from the environment.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$(pwd)

TIMESTEPS=${TIMESTEPS:-50000}
ENV_STEPS=${ENV_STEPS:-1000000}
REPS=${REPS:-3}
VENV=${VENV:-bench/.venv}

while [ $# -gt 0 ]; do
    case "$1" in
        --timesteps) TIMESTEPS=$2; shift 2 ;;
        --env-steps) ENV_STEPS=$2; shift 2 ;;
        --reps) REPS=$2; shift 2 ;;
        -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
        *) echo "unknown argument: $1 (try --help)" >&2; exit 2 ;;
    esac
done

# --- Python side ---------------------------------------------------------------------------------
# shellcheck source=bench/venv.sh
. bench/venv.sh

# --- Rust side -----------------------------------------------------------------------------------
cargo build --release >&2
REFORCO="$ROOT/target/release/reforco"

# One thread everywhere.
export RAYON_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

OUT=$(mktemp -d "${TMPDIR:-/tmp}/side_by_side.XXXXXX")
trap 'rm -rf "$OUT"' EXIT

run_rust() {
    "$REFORCO" bench --json --env-steps "$ENV_STEPS" --timesteps "$TIMESTEPS" >"$OUT/rust_$1.json"
}
run_python() {
    "$PY" "$ROOT/bench/sb3_side.py" --env-steps "$ENV_STEPS" --timesteps "$TIMESTEPS" >"$OUT/py_$1.json"
}

LOAD_BEFORE=$(uptime)
echo "before: $LOAD_BEFORE" >&2
"$PY" -c "import stable_baselines3 as s, gymnasium as g, torch as t; print(f'SB3 {s.__version__}, Gymnasium {g.__version__}, torch {t.__version__}')" >"$OUT/versions"
for rep in $(seq 1 "$REPS"); do
    if [ $((rep % 2)) -eq 1 ]; then
        echo "rep $rep/$REPS: Reforço, then Gymnasium/SB3" >&2
        run_rust "$rep"; run_python "$rep"
    else
        echo "rep $rep/$REPS: Gymnasium/SB3, then Reforço" >&2
        run_python "$rep"; run_rust "$rep"
    fi
done
LOAD_AFTER=$(uptime)
echo "after:  $LOAD_AFTER" >&2

"$PY" - "$OUT" "$REPS" "$ENV_STEPS" "$TIMESTEPS" "$LOAD_BEFORE" "$LOAD_AFTER" <<'EOF'
import json, statistics, sys, platform
out, reps, env_steps, timesteps, before, after = sys.argv[1:]
reps = int(reps)

def rows(side, rep):
    with open(f"{out}/{side}_{rep}.json") as f:
        return {r["what"]: r for r in json.load(f) if r["env"] == "CartPole-v1"}

measures = [
    ("env.step", "CartPole-v1 env.step (steps/s)", 100),
    ("train course", "PPO course, 1 env (env steps/s)", 60),
    ("train tuned", "PPO tuned, 8 envs (env steps/s)", 15),
]
theirs = {w: [rows("py", r)[w]["steps_per_second"] for r in range(1, reps + 1)] for w, _, _ in measures}
ours = {w: [rows("rust", r)[w]["steps_per_second"] for r in range(1, reps + 1)] for w, _, _ in measures}
steps_py = {w: rows("py", 1)[w]["steps"] for w, _, _ in measures}
steps_rs = {w: rows("rust", 1)[w]["steps"] for w, _, _ in measures}

print(f"CartPole-v1, one thread, median of {reps} alternating runs; {env_steps} env steps, "
      f"{timesteps} training timesteps per preset.")
print(f"{open(f'{out}/versions').read().strip()}; {platform.python_version()}; {platform.machine()}")
print(f"load before: {before.strip()}")
print(f"load after:  {after.strip()}")
print()
print("| measurement | Gymnasium/SB3 | Reforço | ratio | target | met |")
print("|---|---:|---:|---:|---:|:---:|")
for w, label, target in measures:
    t, o = statistics.median(theirs[w]), statistics.median(ours[w])
    ratio = o / t
    print(f"| {label} | {t:,.0f} | {o:,.0f} | {ratio:,.1f}× | ≥{target}× | {'yes' if ratio >= target else 'no'} |")
print()
print("Per run (steps/s), Gymnasium/SB3 | Reforço; steps counted:")
for w, _, _ in measures:
    t = ", ".join(f"{v:,.0f}" for v in theirs[w])
    o = ", ".join(f"{v:,.0f}" for v in ours[w])
    print(f"- {w}: {t} | {o}   ({steps_py[w]} | {steps_rs[w]} steps)")
EOF
