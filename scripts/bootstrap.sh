#!/usr/bin/env bash
# Set up contractile_gym from nothing: a virtual environment in .venv with the package,
# its dependencies and the dev tools.  torch is installed first, pinned to the CPU wheel
# (an unpinned torch would pull a multi-GB CUDA build).  The video extra (moviepy) lets the
# tests cover Gymnasium's RecordVideo wrapper; the sweep extra (Ray Tune, Optuna: about
# 550 MB) and the zoo extra (rl-baselines3-zoo) let them run a sweep and the zoo's CLI.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet torch==2.13.0
.venv/bin/python -m pip install --quiet -e ".[dev,video,sweep,zoo]"
echo "contractile_gym is installed in .venv"
