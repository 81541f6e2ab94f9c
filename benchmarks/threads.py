"""Threads beside other work: the native vector env with 1 and 2 threads, alone and with
the cores shared, for each of numba's threading set-ups.

Each cell is a fresh process (the threading layer is chosen once per process) stepping a
native ``ContractileCrawl-v0`` vector env of N bodies with random actions for
``--seconds`` after a warm-up; its figure is env steps per second (N x steps / wall time).
"Shared" runs it while another process keeps one core busy (a plain Python loop), as a
learner's gradient steps or a second job would.  The ``sb3`` rows time plain
stable-baselines3 PPO learning ``--sb3-steps`` on the SB3 adapter of 8 bodies, the case
where the env's and torch's threads take turns, with torch on 1 thread and on its default
(one per core; the "2T" column).

Set-ups (environment variables of the cell's process):

* ``omp``: numba's OpenMP layer, libgomp's default wait policy (its threads spin a while
  after each parallel region);
* ``omp-passive``: the same with ``OMP_WAIT_POLICY=passive`` (they sleep at once);
* ``workqueue``: numba's own thread pool, whose threads sleep on a condition variable.
* ``governed``: no variable set, what ``import contractile_gym`` gives: numba's default
  layer (omp here) with the thread governor (``physics/speed/thread_governor.py``): "2
  threads" there means up to 2, one when that is faster.

The first three hold the thread count fixed (``CONTRACTILE_GYM_ADAPTIVE_THREADS=0``).

Every finished cell is saved at once; a rerun skips them (``--fresh`` starts over).

Usage::

    python benchmarks/threads.py --save benchmarks/results_threads.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

FIXED = {"CONTRACTILE_GYM_ADAPTIVE_THREADS": "0"}  # the thread count as set, every call
SETUPS = {
    "omp": {"NUMBA_THREADING_LAYER": "omp", **FIXED},
    "omp-passive": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "passive", **FIXED},
    "workqueue": {"NUMBA_THREADING_LAYER": "workqueue", **FIXED},
    "governed": {},  # what import contractile_gym gives: omp, and the thread governor
}
CLEARED = ("NUMBA_THREADING_LAYER", "OMP_WAIT_POLICY", "CONTRACTILE_GYM_ADAPTIVE_THREADS")


def worker_env(n: int, threads: int, seconds: float) -> dict:
    import gymnasium as gym
    import numba
    import numpy as np

    import contractile_gym  # noqa: F401
    from contractile_gym.threads import set_threads

    set_threads(threads)
    venv = gym.make_vec("ContractileCrawl-v0", num_envs=n, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(0)
    venv.reset(seed=0)
    for _ in range(30):  # warm-up: compiles and caches every kernel of this size
        venv.step(rng.uniform(-1, 1, venv.action_space.shape))
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        venv.step(rng.uniform(-1, 1, venv.action_space.shape))
        steps += 1
    wall = time.perf_counter() - start
    return {"env_steps_per_s": n * steps / wall, "layer": numba.threading_layer()}


def worker_sb3(total: int, torch_threads: int) -> dict:
    import numba
    import torch
    from stable_baselines3 import PPO

    import contractile_gym  # noqa: F401
    from contractile_gym.envs.sb3 import ContractileSB3VecEnv

    if torch_threads:
        torch.set_num_threads(torch_threads)
    venv = ContractileSB3VecEnv("ContractileCrawl-v0", num_envs=8)
    model = PPO("MlpPolicy", venv, n_steps=128, batch_size=256, seed=0, verbose=0)
    model.learn(128 * 8)  # warm-up (one rollout): compiles, fills caches
    done, start = model.num_timesteps, time.perf_counter()
    model.learn(total, reset_num_timesteps=False)
    wall = time.perf_counter() - start
    return {"env_steps_per_s": (model.num_timesteps - done) / wall,
            "layer": numba.threading_layer()}


def run_cell(setup: str, kind: str, n: int, threads: int, shared: bool, seconds: float,
             sb3_steps: int) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in CLEARED}
    env.update(SETUPS[setup])
    env["CONTRACTILE_GYM_COMPILE_AHEAD"] = "0"  # the warm-up compiles what is missing
    # an sb3 cell's "threads" is torch's (0: its default, one per core); numba's is its own
    args = ([kind, str(n), str(threads), str(seconds)] if kind == "env"
            else [kind, str(sb3_steps), str(threads)])
    competitor = (subprocess.Popen([sys.executable, "-c", "while True: pass"])
                  if shared else None)
    try:
        done = subprocess.run([sys.executable, __file__, "--worker", *args], env=env,
                              capture_output=True, text=True, timeout=1800, check=False)
    finally:
        if competitor is not None:
            competitor.kill()
            competitor.wait()
    if done.returncode != 0:
        raise RuntimeError(f"{setup} {args}: {done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        kind, *rest = sys.argv[2:]
        out = (worker_env(int(rest[0]), int(rest[1]), float(rest[2])) if kind == "env"
               else worker_sb3(int(rest[0]), int(rest[1])))
        print(json.dumps(out))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setups", nargs="+", default=list(SETUPS), choices=list(SETUPS))
    ap.add_argument("--sizes", type=int, nargs="+", default=[8, 64, 256])
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--sb3-steps", type=int, default=2048, help="after a first rollout of 1024")
    ap.add_argument("--no-sb3", action="store_true", help="only the env rows")
    ap.add_argument("--save", type=Path, default=Path("benchmarks/results_threads.json"))
    ap.add_argument("--fresh", action="store_true")
    args = ap.parse_args()
    saved = {} if args.fresh or not args.save.exists() else json.loads(args.save.read_text())
    cells = saved.get("cells", {})
    meta = {"cpu": _cpu_name(), "cores": os.cpu_count(), "seconds": args.seconds,
            "sb3_steps": args.sb3_steps}
    plan = [(s, "env", n, t, sh) for sh in (False, True) for n in args.sizes
            for t in (1, 2) for s in args.setups]
    if not args.no_sb3:
        plan += [(s, "sb3", 8, t, sh) for sh in (False, True) for t in (1, 0)
                 for s in args.setups]
    for setup, kind, n, threads, shared in plan:
        key = f"{setup}|{kind}|{n}|{threads}|{'shared' if shared else 'alone'}"
        if key in cells:
            continue
        cells[key] = run_cell(setup, kind, n, threads, shared, args.seconds, args.sb3_steps)
        print(f"{key}: {cells[key]['env_steps_per_s']:,.0f} env steps/s "
              f"({cells[key]['layer']})", flush=True)
        args.save.write_text(json.dumps({**meta, "date": time.strftime("%Y-%m-%d"),
                                         "cells": cells}, indent=1) + "\n")
    print(table(cells))


def table(cells: dict) -> str:
    """Markdown: a row per (kind, N, alone/shared), a column per set-up and thread count."""
    setups = sorted({k.split("|")[0] for k in cells}, key=list(SETUPS).index)
    rows = sorted({tuple(k.split("|")[1:3]) + (k.split("|")[4],) for k in cells},
                  key=lambda r: (r[0], int(r[1]), r[2]))
    head = ["run", *[f"{s} {t}T" for s in setups for t in (1, 2)]]
    # sb3 rows: the columns are torch's threads, 1 and its default (0 in the key)
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for kind, n, where in rows:
        out = [f"{kind} N={n} {where}"]
        for s in setups:
            for t in (1, 2):
                t_key = 0 if kind == "sb3" and t == 2 else t
                cell = cells.get(f"{s}|{kind}|{n}|{t_key}|{where}")
                out.append(f"{cell['env_steps_per_s']:,.0f}" if cell else "")
        lines.append("| " + " | ".join(out) + " |")
    return "\n".join(lines)


def _cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


if __name__ == "__main__":
    main()
