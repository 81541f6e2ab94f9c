"""Fixed 1, fixed 2 and governed threads, interleaved over 3 repeats, at N = 8, 64 and 256, in
three settings: alone; beside a busy process ("process", one core taken); and beside a torch
learner in the same process ("torch": a thread doing matrix products on torch's own threads,
as an SB3 learner's gradient steps do).  Longer runs than threads.py's cells (about 25,000 to
64,000 body steps each).  Results are written after every cell, and a rerun fills in what is
missing.

    python benchmarks/threads_ab.py      # writes benchmarks/results_threads_ab.json
    python benchmarks/threads_ab.py --repeats 6 --settings process --sizes 8   # more of some
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CODE = r'''
import time, sys, numpy as np, gymnasium as gym, contractile_gym, numba
n, th, beside = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
numba.set_num_threads(th)
if beside == "torch":
    import threading, torch
    a, stop = torch.randn(512, 512), threading.Event()
    def learner():
        while not stop.is_set():
            a @ a
    learner_thread = threading.Thread(target=learner)
    learner_thread.start()
venv = gym.make_vec("ContractileCrawl-v0", num_envs=n, vectorization_mode="vector_entry_point")
rng = np.random.default_rng(0); venv.reset(seed=0)
for _ in range(30): venv.step(rng.uniform(-1, 1, venv.action_space.shape))
steps = {8: 3000, 64: 600, 256: 250}[n]
t = time.perf_counter()
for _ in range(steps): venv.step(rng.uniform(-1, 1, venv.action_space.shape))
print(n * steps / (time.perf_counter() - t), flush=True)
if beside == "torch":  # a torch thread still running at exit aborts the interpreter
    stop.set()
    learner_thread.join()
'''
CONFIGS = (("fixed1", 1, "0"), ("fixed2", 2, "0"), ("governed", 2, "1"))


def run(n: int, threads: int, adaptive: str, beside: str) -> float:
    env = {**os.environ, "CONTRACTILE_GYM_ADAPTIVE_THREADS": adaptive,
           "CONTRACTILE_GYM_COMPILE_AHEAD": "0"}
    out = subprocess.run([sys.executable, "-c", CODE, str(n), str(threads), beside], env=env,
                         capture_output=True, text=True, cwd=ROOT, check=True)
    return float(out.stdout.strip().splitlines()[-1])


RESULTS = os.path.join(ROOT, "benchmarks", "results_threads_ab.json")
REPEATS = 3
SIZES = (8, 64, 256)
SETTINGS = ("alone", "process", "torch")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=REPEATS, help="runs of each cell in all")
    p.add_argument("--settings", nargs="+", default=SETTINGS, choices=SETTINGS)
    p.add_argument("--sizes", nargs="+", type=int, default=SIZES, choices=SIZES)
    args = p.parse_args()
    res: dict[str, list[int]] = {}
    if os.path.exists(RESULTS):
        with open(RESULTS) as f:
            res = json.load(f)
    for beside in args.settings:
        busy = (subprocess.Popen([sys.executable, "-c", "while True: pass"])
                if beside == "process" else None)
        try:
            for repeat in range(args.repeats):
                for n in args.sizes:
                    for name, threads, adaptive in CONFIGS:
                        key = f"{beside} N={n} {name}"
                        if len(res.get(key, [])) > repeat:
                            continue
                        res.setdefault(key, []).append(
                            round(run(n, threads, adaptive, beside)))
                        print(key, res[key][-1], flush=True)
                        with open(RESULTS, "w") as f:
                            json.dump(res, f, indent=1)
        finally:
            if busy is not None:
                busy.kill()
    print(table(res))


def table(res: dict[str, list[int]]) -> str:
    """The medians as a markdown table: env steps/s, and governed over fixed 1 thread."""
    lines = ["| beside | N | 1 thread | 2 threads | governed | governed / 1 thread |",
             "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for beside in SETTINGS:
        for n in SIZES:
            cells = [res.get(f"{beside} N={n} {name}") for name, _, _ in CONFIGS]
            if not all(cells):
                continue
            one, two, governed = (statistics.median(c) for c in cells)
            lines.append(f"| {beside} | {n} | {one:,.0f} | {two:,.0f} | {governed:,.0f} | "
                         f"{governed / one:.2f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
