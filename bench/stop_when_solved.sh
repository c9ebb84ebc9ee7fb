#!/usr/bin/env bash
# "Parar quando resolver" for CartPole-v1 `tuned`: for each seed, `reforco train` with evaluations every
# EVAL_FREQ steps of the 8 envs on N_EVAL episodes, stopping once their mean reaches THRESHOLD; then the
# job's final evaluation as the server makes it (`reforco eval`, 10 episodes from seed 0). Prints, per
# seed, where it stopped and the final mean reward, and how many fell below 475. The figures quoted in
# lessons/00-playground.md: THRESHOLD=475 (5 of 30 below) against THRESHOLD=500 (0 of 30).
#
# Usage: bench/stop_when_solved.sh        (SEEDS="1 … 30" THRESHOLD=500 N_EVAL=20 EVAL_FREQ=500)
set -euo pipefail
cd "$(dirname "$0")/.."
SEEDS=${SEEDS:-$(seq 1 30)}
THRESHOLD=${THRESHOLD:-500}
N_EVAL=${N_EVAL:-20}
EVAL_FREQ=${EVAL_FREQ:-500}
cargo build --release >&2
REFORCO=target/release/reforco
OUT=$(mktemp -d "${TMPDIR:-/tmp}/stop_when_solved.XXXXXX")
trap 'rm -rf "$OUT"' EXIT
below=0; n=0
echo "| seed | stopped at (steps) | final evaluation |"
echo "|---:|---:|---:|"
for s in $SEEDS; do
    log=$("$REFORCO" train --env CartPole-v1 --preset tuned --timesteps 100000 --seed "$s" \
        --eval-freq "$EVAL_FREQ" --n-eval-episodes "$N_EVAL" --stop-at-reward "$THRESHOLD" \
        --log-interval 0 --out "$OUT/m$s.safetensors" 2>&1)
    at=$(grep -o 'em [0-9]* passos;' <<<"$log" | grep -o '[0-9]*' || echo "not solved")
    final=$("$REFORCO" eval --model "$OUT/m$s.safetensors" --episodes 10 --seed 0 |
        python3 -c 'import json, sys; print(json.load(sys.stdin)["mean_reward"])')
    echo "| $s | $at | $final |"
    n=$((n + 1))
    if python3 -c "import sys; sys.exit(0 if float('$final') < 475 else 1)"; then below=$((below + 1)); fi
done
echo
echo "threshold $THRESHOLD on $N_EVAL episodes every $EVAL_FREQ × 8 steps: $below of $n final evaluations below 475"
