#!/usr/bin/env bash
# Runs every ```python block of the lessons as a student following the course would, with
# Stable-Baselines3 and Gymnasium, and checks each against its mark (run, continues, sketch,
# ros2, file=, wrong=): bench/lesson_code.py does the work; its docstring says exactly what runs,
# where, and what is cut for time.
#
# Usage, from anywhere:
#   bench/lesson_code.sh                        # cut for time: a few minutes on 2 cores
#   LESSON_CODE_FULL=1 bench/lesson_code.sh     # nothing cut (the lessons' step counts)
#   LESSON_CODE_CUT=20 bench/lesson_code.sh     # divide step/episode counts by 20 instead of 10
#   LESSON_CODE_DIR=/tmp/aluno bench/lesson_code.sh   # the student's folder (default: a fresh temp dir)
#   bench/lesson_code.sh --list                 # only validate the marks and list the blocks
#   bench/lesson_code.sh lessons/03-*.md        # only these lessons (later ones may need earlier files)
# The venv is bench/.venv (VENV=... to change it), made by bench/venv.sh with SB3, Gymnasium,
# PyTorch, safetensors and TensorBoard; this script adds what the lessons' code also needs:
# matplotlib (lesson 4's plots) and pygame, through "gymnasium[classic-control]" (lesson 2's
# CartPole window).
set -euo pipefail

cd "$(dirname "$0")/.."

case "${1:-}" in -h|--help) sed -n '2,18p' "$0"; exit 0 ;; esac

VENV=${VENV:-bench/.venv}
# shellcheck source=bench/venv.sh
. bench/venv.sh
if ! "$PY" -c "import matplotlib, pygame" >/dev/null 2>&1; then
    "$VENV/bin/pip" install matplotlib "gymnasium[classic-control]" >&2
fi

exec "$PY" bench/lesson_code.py "$@"
