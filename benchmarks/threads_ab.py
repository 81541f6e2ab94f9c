"""Fixed 1, fixed 2 and governed threads, interleaved over 3 repeats, alone and beside a busy
process, at N = 8, 64 and 256: longer runs than threads.py's cells (about 25,000 to 64,000
body steps each).  Results are written after every cell, and a rerun fills in what is missing.

    python benchmarks/threads_ab.py      # writes benchmarks/results_threads_ab.json
"""

import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CODE = r'''
import time, sys, numpy as np, gymnasium as gym, contractile_gym, numba
n, th = int(sys.argv[1]), int(sys.argv[2])
numba.set_num_threads(th)
venv = gym.make_vec("ContractileCrawl-v0", num_envs=n, vectorization_mode="vector_entry_point")
rng = np.random.default_rng(0); venv.reset(seed=0)
for _ in range(30): venv.step(rng.uniform(-1, 1, venv.action_space.shape))
steps = {8: 3000, 64: 600, 256: 250}[n]
t = time.perf_counter()
for _ in range(steps): venv.step(rng.uniform(-1, 1, venv.action_space.shape))
print(n * steps / (time.perf_counter() - t))
'''
CONFIGS = (("fixed1", 1, "0"), ("fixed2", 2, "0"), ("governed", 2, "1"))


def run(n: int, threads: int, adaptive: str) -> float:
    env = {**os.environ, "CONTRACTILE_GYM_ADAPTIVE_THREADS": adaptive,
           "CONTRACTILE_GYM_COMPILE_AHEAD": "0"}
    out = subprocess.run([sys.executable, "-c", CODE, str(n), str(threads)], env=env,
                         capture_output=True, text=True, cwd=ROOT, check=True)
    return float(out.stdout.strip().splitlines()[-1])


RESULTS = os.path.join(ROOT, "benchmarks", "results_threads_ab.json")
REPEATS = 3
SIZES = (8, 64, 256)


def main() -> None:
    res: dict[str, list[int]] = {}
    if os.path.exists(RESULTS):
        with open(RESULTS) as f:
            res = json.load(f)
    for shared in (False, True):
        busy = (subprocess.Popen([sys.executable, "-c", "while True: pass"]) if shared
                else None)
        try:
            for repeat in range(REPEATS):
                for n in SIZES:
                    for name, threads, adaptive in CONFIGS:
                        key = f"{'shared' if shared else 'alone'} N={n} {name}"
                        if len(res.get(key, [])) > repeat:
                            continue
                        res.setdefault(key, []).append(round(run(n, threads, adaptive)))
                        print(key, res[key][-1], flush=True)
                        with open(RESULTS, "w") as f:
                            json.dump(res, f, indent=1)
        finally:
            if busy is not None:
                busy.kill()


if __name__ == "__main__":
    main()
