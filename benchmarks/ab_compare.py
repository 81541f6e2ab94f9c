"""Before/after of one run: a benchmark in this checkout (A) and in a baseline checkout (B).

The machine's speed drifts (other processes, frequency), so two benchmark runs minutes
apart cannot be compared.  This runs ``python benchmarks/BENCH --json ARGS`` alternately
in A and B (A B A B ...), each with its own interpreter, and reports for every number the
two benchmarks print in common: the median of A, the median of B and the median of the
pairwise ratios A / B (a pair ran back to back, so a drift between pairs cancels).

    git worktree add ../baseline <commit> && (cd ../baseline && bash scripts/bootstrap.sh)
    python benchmarks/ab_compare.py --baseline ../baseline -- bench_core.py --quick --no-compile
    python benchmarks/ab_compare.py --baseline ../baseline --pairs 3 --keys steps_per_s \\
        --save benchmarks/results_ab_envs.json -- bench_envs.py --no-sweep

The baseline runs with ``BASELINE/.venv/bin/python`` when it exists (its own package
install), else ``--baseline-python``.  ``--keys`` keeps the numbers whose JSON path
matches a regular expression.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def flatten(obj, prefix: str = "") -> dict[str, float]:
    """Numeric leaves of a JSON object as {"a.b.0.c": value} (bools left out)."""
    out: dict[str, float] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}{k}."))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}{i}."))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out[prefix[:-1]] = float(obj)
    return out


def run_bench(python: str, root: str, bench: list[str]) -> dict[str, float]:
    """One ``--json`` run of ``benchmarks/<bench[0]>`` in checkout ``root``."""
    cmd = [python, os.path.join(root, "benchmarks", bench[0]), "--json", *bench[1:]]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, cwd=root, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode}:\n{done.stderr[-2000:]}")
    print(f"  {root}: {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    return flatten(json.loads(done.stdout))


def compare(runs_a: list[dict], runs_b: list[dict], keys: str | None) -> list[dict]:
    """Per common key: medians of A and B and the median pairwise ratio A / B."""
    common = set.intersection(*(set(r) for r in runs_a + runs_b))
    pattern = re.compile(keys) if keys else None
    rows = []
    for key in sorted(common):
        if pattern is not None and not pattern.search(key):
            continue
        a = [r[key] for r in runs_a]
        b = [r[key] for r in runs_b]
        ratios = [x / y for x, y in zip(a, b, strict=True) if y != 0.0]
        rows.append({"key": key, "a": statistics.median(a), "b": statistics.median(b),
                     "ratio": statistics.median(ratios) if ratios else None,
                     "ratio_min": min(ratios) if ratios else None,
                     "ratio_max": max(ratios) if ratios else None})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="the baseline checkout (B)")
    ap.add_argument("--baseline-python", default=None,
                    help="interpreter for B (default: BASELINE/.venv/bin/python)")
    ap.add_argument("--pairs", type=int, default=3, help="A B runs, alternating")
    ap.add_argument("--keys", default=None, help="regular expression on the JSON paths")
    ap.add_argument("--save", metavar="PATH", help="write runs and comparison as JSON")
    ap.add_argument("bench", nargs=argparse.REMAINDER,
                    help="-- BENCH.py [ARGS]: a benchmark of benchmarks/ that has --json")
    args = ap.parse_args(argv)
    bench = args.bench[1:] if args.bench[:1] == ["--"] else args.bench
    if not bench:
        ap.error("name the benchmark after --, e.g. -- bench_core.py --quick")
    root_b = os.path.abspath(args.baseline)
    python_b = args.baseline_python or os.path.join(root_b, ".venv", "bin", "python")
    if not os.path.exists(python_b):
        ap.error(f"no interpreter for the baseline: {python_b} (give --baseline-python)")
    runs_a, runs_b = [], []
    for i in range(args.pairs):
        print(f"pair {i + 1} / {args.pairs}", file=sys.stderr, flush=True)
        runs_a.append(run_bench(sys.executable, REPO_ROOT, bench))
        runs_b.append(run_bench(python_b, root_b, bench))
    rows = compare(runs_a, runs_b, args.keys)
    width = max((len(r["key"]) for r in rows), default=10)
    print(f"{'key':{width}}  {'A (this)':>12}  {'B (baseline)':>12}  {'A/B median [min, max]'}")
    for r in rows:
        ratio = ("-" if r["ratio"] is None else
                 f"{r['ratio']:.3f} [{r['ratio_min']:.3f}, {r['ratio_max']:.3f}]")
        print(f"{r['key']:{width}}  {r['a']:12.5g}  {r['b']:12.5g}  {ratio}")
    if args.save:
        with open(args.save, "w") as fh:
            json.dump({"bench": bench, "baseline": root_b, "pairs": args.pairs,
                       "comparison": rows, "runs_a": runs_a, "runs_b": runs_b}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
