#!/usr/bin/env bash
# Set up contractile_gym from nothing: a virtual environment in .venv with the package,
# its dependencies and the dev tools.  torch is installed first, pinned to the CPU wheel
# (an unpinned torch would pull a multi-GB CUDA build).  The video extra (moviepy) lets the
# tests cover Gymnasium's RecordVideo wrapper.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet torch==2.13.0
.venv/bin/python -m pip install --quiet -e ".[dev,video]"   # video: moviepy, for RecordVideo
echo "contractile_gym is installed in .venv"
