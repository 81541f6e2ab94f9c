"""Regenerate docs/gallery/<scenario>.png: one small overview figure per bundled scenario.

    .venv/bin/python scripts/make_gallery.py [--only NAME ...] [--out docs/gallery]

Each scenario is simulated in full (a few seconds each) and drawn with
``contractile_gym.plots.overview`` as a palette PNG (kept well under 80 kB).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from contractile_gym.plots import overview
from contractile_gym.scenarios import scenario_names, scenario_path
from contractile_gym.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", nargs="*", metavar="NAME", help="just these scenarios")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "gallery")
    p.add_argument("--dpi", type=float, default=80.0)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only or scenario_names():
        traj = simulate(scenario_path(name))
        path = overview(traj, args.out / f"{name}.png", dpi=args.dpi, colours=96)
        print(f"{name}: {traj.t[-1]:g} s simulated in {traj.wall_time:.2f} s, residual "
              f"{traj.relative_energy_residual:.2g}; {path} ({path.stat().st_size // 1024} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
