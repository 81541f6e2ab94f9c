"""Does the first command win?  ``contractile-gym quickstart`` over several seeds.

Each seed runs the quickstart exactly as a user would (its default budget, 3 evaluation
episodes of the trained crawler and of the tuned Fig. 9 gait on the same physics) in its
own process, and its printed table is parsed.  Every finished seed is written to the JSON
at once; a rerun skips the seeds already there (``--fresh`` starts over).

Usage::

    python benchmarks/quickstart_seeds.py --seeds 0 1 2 3 4 \\
        --save benchmarks/results_quickstart_seeds.json
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from contractile_gym.machine import cpu_model

ROW = re.compile(r"^(\w+)\s+(\S+) \+- (\S+)\s+(\S+) \+- (\S+)\s*$")


def parse_table(text: str) -> dict[str, dict[str, float]]:
    """{metric: {"learner": mean, "learner_std": std, "gait": mean, "gait_std": std}} of
    the quickstart's printed comparison."""
    out = {}
    for line in text.splitlines():
        m = ROW.match(line)
        if m:
            name, *values = m.groups()
            learner, learner_std, gait, gait_std = map(float, values)
            out[name] = {"learner": learner, "learner_std": learner_std, "gait": gait,
                         "gait_std": gait_std}
    return out


def run_seed(seed: int, timesteps: int | None, threads: int | None = None) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "contractile_gym.cli", "quickstart", "--seed", str(seed),
               "--out", str(Path(tmp) / "run"), "--no-progress"]
        if timesteps is not None:
            cmd += ["--timesteps", str(timesteps)]
        if threads is not None:
            cmd += ["--threads", str(threads)]
        start = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"seed {seed}: quickstart exited {done.returncode}:\n"
                           f"{done.stderr[-2000:]}")
    table = parse_table(done.stdout)
    if "distance" not in table:
        raise RuntimeError(f"seed {seed}: no distance row in:\n{done.stdout}")
    return {"seed": seed, "wall_s": round(wall, 1), "metrics": table,
            "wins": table["distance"]["learner"] > table["distance"]["gait"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--timesteps", type=int, default=None,
                    help="training budget (default: the quickstart's own)")
    ap.add_argument("--save", type=Path, default=Path("benchmarks/results_quickstart_seeds.json"))
    ap.add_argument("--fresh", action="store_true", help="ignore the seeds already saved")
    ap.add_argument("--jobs", type=int, default=1,
                    help="seeds at once (each gets cores / jobs threads)")
    args = ap.parse_args()
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    saved = {} if args.fresh or not args.save.exists() else json.loads(args.save.read_text())
    runs = {r["seed"]: r for r in saved.get("runs", [])}
    meta = {"cpu": cpu_model(), "cores": os.cpu_count(),
            "timesteps": args.timesteps or "default"}
    todo = [s for s in args.seeds if s not in runs]
    threads = None if args.jobs == 1 else max(1, (os.cpu_count() or 1) // args.jobs)
    with ThreadPoolExecutor(args.jobs) as pool:  # each seed is its own process
        futures = {pool.submit(run_seed, s, args.timesteps, threads): s for s in todo}
        for future in as_completed(futures):
            r = future.result()
            runs[r["seed"]] = r
            print(f"seed {r['seed']}: learner {r['metrics']['distance']['learner']:.2f} m, gait "
                  f"{r['metrics']['distance']['gait']:.2f} m ({r['wall_s']:.0f} s)",
                  flush=True)
            rows = sorted(runs.values(), key=lambda r: r["seed"])
            args.save.write_text(json.dumps({**meta, "date": time.strftime("%Y-%m-%d"),
                                             "jobs": args.jobs,
                                             "wins": sum(r["wins"] for r in rows),
                                             "runs": rows}, indent=1) + "\n")
    rows = sorted(runs.values(), key=lambda r: r["seed"])
    print(f"The learner beats the gait's distance in {sum(r['wins'] for r in rows)} of {len(rows)} "
          "seeds")


if __name__ == "__main__":
    main()
