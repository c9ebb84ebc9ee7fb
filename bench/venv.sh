# Sourced by the bench scripts: makes sure $VENV (default bench/.venv) is a Python venv with
# SB3, Gymnasium, PyTorch, safetensors and TensorBoard, and sets PY to its interpreter.
VENV=${VENV:-bench/.venv}
if [ ! -x "$VENV/bin/python" ]; then
    echo "creating venv $VENV" >&2
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --upgrade pip >&2
fi
if ! "$VENV/bin/python" -c "import stable_baselines3, gymnasium, torch, safetensors, tensorboard" 2>/dev/null; then
    "$VENV/bin/pip" install stable-baselines3 gymnasium torch safetensors tensorboard >&2
fi
PY="$VENV/bin/python"
