#!/usr/bin/env bash
# Set up contractile_gym from nothing: a virtual environment in .venv with the package,
# its dependencies and the dev tools.  torch is installed first, pinned, from PyTorch's
# CPU wheel index (an unpinned torch from the default index is a multi-GB CUDA build);
# TORCH_INDEX_URL=https://download.pytorch.org/whl/cu128 (for example) installs a CUDA
# build instead.  The video extra (moviepy) lets the tests cover Gymnasium's RecordVideo
# wrapper; the sweep extra (Ray Tune, Optuna: about
# 550 MB) and the zoo extra (rl-baselines3-zoo) let them run a sweep and the zoo's CLI.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
# PyTorch's own CPU wheel index first (the default index serves the CUDA build on Linux);
# where it cannot be reached, the default index (or the machine's own pip configuration)
TORCH=torch==2.13.0
CPU_INDEX=${TORCH_INDEX_URL:-https://download.pytorch.org/whl/cpu}
if ! .venv/bin/python -m pip install --quiet --timeout 20 --retries 1 --index-url "$CPU_INDEX" \
        "$TORCH" 2>/dev/null; then
    echo "bootstrap: $CPU_INDEX not reachable; installing $TORCH from the default index" >&2
    .venv/bin/python -m pip install --quiet "$TORCH"
fi
.venv/bin/python -m pip install --quiet -e ".[dev,video,sweep,zoo]"
echo "contractile_gym is installed in .venv"
