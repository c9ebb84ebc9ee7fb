#!/usr/bin/env bash
# ObstacleAvoid-v0 acceptance figures: the random, reactive and potential baselines, and PPO
# `--preset tuned` trained TIMESTEPS steps on each of SEEDS, all evaluated deterministically on the
# same 1,000 episodes (reset seeds 1_000_000..1_000_999). Prints a table of success and collision
# rates, with each training's wall time. Target (issue 4): PPO success >= 70 % and collisions
# <= 10 %, better than reactive on both, and within 10 points of potential's success.
#
# Usage: bench/obstacle_avoid.sh            (SEEDS="0 1 2" TIMESTEPS=200000 PRESET=tuned)
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=${SEEDS:-"0 1 2"}
TIMESTEPS=${TIMESTEPS:-200000}
PRESET=${PRESET:-tuned}
ENV_ID=ObstacleAvoid-v0
EPISODES=${EPISODES:-1000}
EVAL_SEED=${EVAL_SEED:-1000000}

cargo build --release >&2
REFORCO=target/release/reforco
export RAYON_NUM_THREADS=1
OUT=$(mktemp -d "${TMPDIR:-/tmp}/obstacle_avoid.XXXXXX")
trap 'rm -rf "$OUT"' EXIT

SUMMARY=$(cat <<'PY'
import json, sys
d = json.load(sys.stdin)
print(f"{100 * d['success_rate']:.1f} % | {100 * d['collision_rate']:.1f} % | {d['mean_reward']:.2f}")
PY
)
summary() { python3 -c "$SUMMARY"; }

echo "| policy | seed | success | collisions | return | train wall time |"
echo "|---|---:|---:|---:|---:|---:|"
for p in random reactive potential; do
    echo "| $p | – | $($REFORCO eval --env "$ENV_ID" --policy "$p" --episodes "$EPISODES" --seed "$EVAL_SEED" | summary) | – |"
done
for s in $SEEDS; do
    t0=$(date +%s.%N)
    $REFORCO train --env "$ENV_ID" --preset "$PRESET" --timesteps "$TIMESTEPS" --seed "$s" --log-interval 0 \
        --out "$OUT/$s.safetensors" >/dev/null 2>&1
    t1=$(date +%s.%N)
    wall=$(python3 -c "print(f'{$t1 - $t0:.1f} s')")
    echo "| PPO $PRESET ${TIMESTEPS} | $s | $($REFORCO eval --model "$OUT/$s.safetensors" --episodes "$EPISODES" --seed "$EVAL_SEED" | summary) | $wall |"
done
