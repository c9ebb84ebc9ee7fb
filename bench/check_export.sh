#!/usr/bin/env bash
# "Baixar como Python": exports the lessons' whole-env scripts as Gymnasium env files (the
# example export_script, i.e. rl::script::export::to_gymnasium) and checks them with Gymnasium and
# Stable-Baselines3 the way a student would on their machine; bench/check_export.py does the
# checking, its docstring says what.
#
# Usage, from anywhere:
#   bench/check_export.sh                        # files in a fresh temp dir (printed)
#   CHECK_EXPORT_DIR=/tmp/aluno bench/check_export.sh
# The venv is bench/.venv (VENV=... to change it), made by bench/venv.sh.
set -euo pipefail

cd "$(dirname "$0")/.."

case "${1:-}" in -h|--help) sed -n '2,10p' "$0"; exit 0 ;; esac

VENV=${VENV:-bench/.venv}
# shellcheck source=bench/venv.sh
. bench/venv.sh

dir=${CHECK_EXPORT_DIR:-$(mktemp -d)}
mkdir -p "$dir"
echo "exported files in $dir"

log="$dir/cargo.log"
if ! cargo build --release --example export_script >"$log" 2>&1; then
    cat "$log" >&2
    exit 1
fi
files=()
# script, env id
for pair in "robo_alcanca_objetivo meu/RoboAlcancaObjetivo-v3" "meu_ambiente meu/MeuAmbiente-v0"; do
    set -- $pair
    cargo run --quiet --release --example export_script -- "lessons/scripts/$1.py" "$2" >"$dir/$1.py" 2>>"$log"
    files+=("$dir/$1.py")
done

exec "$PY" bench/check_export.py "${files[@]}"
