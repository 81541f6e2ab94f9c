"""Regenerate the gallery: docs/gallery/<scenario>.png, docs/gallery/gallery.json and the
run table of docs/gallery.md.

    .venv/bin/python docgen/make_gallery.py [--only NAME ...] [--out docs/gallery]

Each scenario is simulated in full (1-2 minutes for all twelve on 2 cores) and drawn with
``contractile_gym.plots.overview`` as a palette PNG (kept well under 80 kB).
``gallery.json`` records what each figure's title quotes (simulated time, the config's
``tol``, the energy-balance residual), and the table between the ``gallery-runs`` markers
of ``docs/gallery.md`` is rewritten from it; ``tests/test_docs_numbers.py`` checks that
the two agree.  With ``--only`` the other scenarios keep their recorded entries.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from contractile_gym.plots import overview
from contractile_gym.run_config import load_config
from contractile_gym.scenarios import scenario_names, scenario_path
from contractile_gym.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
GALLERY_MD = ROOT / "docs" / "gallery.md"
BEGIN = "<!-- gallery-runs: written by docgen/make_gallery.py from gallery/gallery.json -->"
END = "<!-- /gallery-runs -->"


def entry(name: str, traj) -> dict:
    """What the gallery quotes of one run (the residual as the figure's title prints it)."""
    return {"t_end": float(traj.t[-1]), "tol": load_config(scenario_path(name)).run.tol,
            "residual": traj.relative_energy_residual,
            "residual_text": f"{traj.relative_energy_residual:.2g}",
            "steps_accepted": int(traj.steps_accepted), "wall_time_s": round(traj.wall_time, 2)}


def run_table(record: dict) -> str:
    """The markdown table of docs/gallery.md (between the markers), from gallery.json."""
    rows = ["| scenario | simulated | `tol` | max \\|energy residual\\| / energy scale |",
            "|---|---|---|---|"]
    for name in scenario_names():
        e = record["scenarios"][name]
        rows.append(f"| `{name}` | {e['t_end']:g} s | {e['tol']:g} | {e['residual_text']} |")
    return "\n".join(rows)


def write_markdown(record: dict, path: Path = GALLERY_MD) -> None:
    text = path.read_text(encoding="utf-8")
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{path}: the gallery-runs markers are missing")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{BEGIN}\n{run_table(record)}\n{END}{tail}", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", nargs="*", metavar="NAME", help="just these scenarios")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "gallery")
    p.add_argument("--dpi", type=float, default=80.0)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    json_path = args.out / "gallery.json"
    record = json.loads(json_path.read_text()) if json_path.exists() and args.only else {}
    record.setdefault("scenarios", {})
    start = time.perf_counter()
    for name in args.only or scenario_names():
        traj = simulate(scenario_path(name))
        path = overview(traj, args.out / f"{name}.png", dpi=args.dpi, colours=96)
        record["scenarios"][name] = entry(name, traj)
        print(f"{name}: {traj.t[-1]:g} s simulated in {traj.wall_time:.2f} s, residual "
              f"{traj.relative_energy_residual:.2g}; {path} ({path.stat().st_size // 1024} kB)")
    record["command"] = "python docgen/make_gallery.py"
    if not args.only:
        record["wall_time_s"] = round(time.perf_counter() - start, 1)
    json_path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"wrote {json_path}")
    complete = all(name in record["scenarios"] for name in scenario_names())
    if args.out.resolve() == (ROOT / "docs" / "gallery").resolve() and complete:
        write_markdown(record)
        print(f"wrote the run table of {GALLERY_MD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
