"""Shared set-up of the test suite: headless rendering and plotting.

Set before any test module imports pygame or matplotlib, so the suite runs with no
display (CI, a remote shell).
"""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # pygame: no window system needed
os.environ.setdefault("MPLBACKEND", "Agg")  # matplotlib: render to files only
