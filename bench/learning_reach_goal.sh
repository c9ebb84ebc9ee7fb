#!/usr/bin/env bash
# ReachGoal-v1 learning figures: `reforco train --preset tuned` for SEEDS, TIMESTEPS each, with
# checkpoints every 50k; every checkpoint and the final model evaluated deterministically on 1,000
# episodes (reset seeds 1_000_000..1_000_999), beside the random policy and the proportional
# controllers on the same seeds. SB3's figures on the Python port: bench/reach_goal_reference.py.
#
# Usage: bench/learning_reach_goal.sh            (SEEDS="0 1 2 3 4" TIMESTEPS=200000 PRESET=tuned)
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=${SEEDS:-"0 1 2 3 4"}
TIMESTEPS=${TIMESTEPS:-200000}
PRESET=${PRESET:-tuned}
ENV_ID=${ENV_ID:-ReachGoal-v1}
EPISODES=${EPISODES:-1000}
EVAL_SEED=${EVAL_SEED:-1000000}

cargo build --release >&2
REFORCO=target/release/reforco
export RAYON_NUM_THREADS=1
OUT=$(mktemp -d "${TMPDIR:-/tmp}/learning_reach_goal.XXXXXX")
trap 'rm -rf "$OUT"' EXIT

SUMMARY=$(cat <<'PY'
import json, sys
d = json.load(sys.stdin)
print(f"{100 * d['success_rate']:.1f} % | {d['mean_reward']:.2f} ± {d['std_reward']:.2f}")
PY
)
summary() { python3 -c "$SUMMARY"; }

echo "| policy | seed | steps | success | return |"
echo "|---|---:|---:|---:|---:|"
for p in random proportional proportional-reverse; do
    echo "| $p | – | – | $($REFORCO eval --env "$ENV_ID" --policy "$p" --episodes "$EPISODES" --seed "$EVAL_SEED" | summary) |"
done
for s in $SEEDS; do
    $REFORCO train --env "$ENV_ID" --preset "$PRESET" --timesteps "$TIMESTEPS" --seed "$s" --log-interval 0 \
        --checkpoint-every 50000 --checkpoint-dir "$OUT/$s" --out "$OUT/$s.safetensors" 2>/dev/null
    for c in $(ls -v "$OUT/$s"/*.safetensors); do
        steps=$(basename "$c" | sed -E 's/ppo_model_([0-9]+)_steps.safetensors/\1/')
        echo "| PPO $PRESET | $s | $steps | $($REFORCO eval --model "$c" --episodes "$EPISODES" --seed "$EVAL_SEED" | summary) |"
    done
done
