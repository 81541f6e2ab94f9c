"""Benchmark of the Gymnasium environments (env steps per wall second).

What is measured (each figure is the best of ``--repeats`` timed runs, random actions
drawn once from a seeded generator, episodes reset as they end):

1. The single environment through ``gym.make(id)`` (with its wrappers: TimeLimit,
   OrderEnforcing, PassiveEnvChecker) for ContractileCrawl-v0 and ContractileJump-v0,
   and the crawl env driven by the paper's (smooth) Fig. 9 gait instead.
2. Gymnasium's ``SyncVectorEnv`` of 8 (``make_vec(..., vectorization_mode="sync")``).
3. The native vector env (``vectorization_mode="vector_entry_point"``) with N = 8, 64,
   256 bodies in one BodyBatch: total env steps per second, plus the integrator's
   accepted / rejected steps per control step and the share of the accepted steps
   whose size the energy test set.
4. When ``mujoco`` is installed (the ``bench`` extra), Hopper-v5's single env and
   SyncVectorEnv of 8 in the same run, and the ratios to them.  Hopper's single env is
   timed at the start and again at the end, and the better figure is the reference.
5. Tolerance sweep: the single crawl env at a few integrator tolerances, with the
   energy-balance residual of a random-action episode relative to its energy scale.

Targets (2-core machine, both tasks, total env steps per second against Hopper-v5's single
env): single env >= 2x; native vector env at N = 64 >= 6x and at N = 256 >= 10x.

Usage::

    python benchmarks/bench_envs.py              # table
    python benchmarks/bench_envs.py --json       # only a JSON object on stdout
    python benchmarks/bench_envs.py --quick      # short runs, one repeat: smoke test
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
import warnings

import gymnasium as gym
import numba
import numpy as np

import contractile_gym  # noqa: F401  (registers the environments)
from contractile_gym.physics.model import layout
from contractile_gym.physics.solver.integrator import (
    COUNT_ACCEPTED,
    COUNT_ENERGY_LIMITED,
    COUNT_ENERGY_REJECTED,
    COUNT_REJECTED,
)
from contractile_gym.threads import add_threads_argument, set_threads

IDS = ("ContractileCrawl-v0", "ContractileJump-v0")
HOPPER = "Hopper-v5"
# the project's speed goals, as multiples of Hopper-v5's single env, for both tasks
TARGETS = {"single": 2.0, "native64": 6.0, "native256": 10.0}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def have_mujoco() -> bool:
    try:
        import mujoco  # noqa: F401
    except Exception:
        return False
    return True


def _actions(space: gym.spaces.Box, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(space.low, space.high, size=(n, *space.shape)).astype(space.dtype)


def time_single(env_id: str, steps: int, repeats: int, warmup: int = 50, **kw) -> dict:
    """Steps per second of gym.make(env_id) with random actions."""
    env = gym.make(env_id, **kw)
    acts = _actions(env.action_space, steps + warmup)
    best = float("inf")
    resets = 0
    for rep in range(repeats):
        env.reset(seed=rep)
        for a in acts[:warmup]:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        t0 = time.perf_counter()
        for a in acts[warmup:]:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
                resets += 1
        best = min(best, time.perf_counter() - t0)
    env.close()
    return {"steps": steps, "wall_s": best, "steps_per_s": steps / best,
            "us_per_step": 1e6 * best / steps, "resets": resets}


def time_vector(env_id: str, num_envs: int, env_steps: int, repeats: int, mode: str,
                warmup: int = 10, count_steps: int = 50, **kw) -> dict:
    """Total env steps per second of make_vec(env_id, num_envs, mode)."""
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode, **kw)
    n_steps = max(20, env_steps // num_envs)
    acts = _actions(venv.action_space, n_steps + warmup)
    best = float("inf")
    for rep in range(repeats):
        venv.reset(seed=1000 * rep)
        for a in acts[:warmup]:
            venv.step(a)
        t0 = time.perf_counter()
        for a in acts[warmup:]:
            venv.step(a)
        best = min(best, time.perf_counter() - t0)
    out = {"num_envs": num_envs, "vector_steps": n_steps, "env_steps": n_steps * num_envs,
           "wall_s": best, "env_steps_per_s": n_steps * num_envs / best,
           "vector_steps_per_s": n_steps / best}
    batch = getattr(venv.unwrapped, "batch", None)
    if batch is not None:
        # integrator steps per env step, untimed: a body's counters restart at its reset,
        # so count per step and per body (a body reset in that step did not advance)
        total = np.zeros(batch.counters.shape[1])
        for a in acts[:count_steps]:
            c0 = batch.counters.copy()
            venv.step(a)
            total += np.maximum(batch.counters - c0, 0).sum(axis=0)
        out["accepted_per_step"] = float(total[COUNT_ACCEPTED] / (count_steps * num_envs))
        out["rejected_per_step"] = float(total[COUNT_REJECTED] / (count_steps * num_envs))
        # the share of the accepted steps whose size the energy test set, and of the
        # rejections those by the energy test alone (integrator.COUNT_*)
        out["energy_limited_share"] = float(total[COUNT_ENERGY_LIMITED]
                                            / max(total[COUNT_ACCEPTED], 1))
        out["energy_rejected_share"] = float(total[COUNT_ENERGY_REJECTED]
                                             / max(total[COUNT_REJECTED], 1))
    venv.close()
    return out


def time_gait(steps: int, repeats: int) -> dict:
    """Single crawl env driven by the paper's Fig. 9 gait (smooth), steps per second."""
    from contractile_gym.paper import Fig9Gait

    env = gym.make(IDS[0])
    u = env.unwrapped
    period = Fig9Gait(mirror=True).actions(115, u.dt, u.config.max_rate)  # one period, 2.3 s
    best = float("inf")
    for rep in range(repeats):
        env.reset(seed=rep)
        t0 = time.perf_counter()
        for k in range(steps):
            _, _, term, trunc, _ = env.step(period[k % len(period)])
            if term or trunc:
                env.reset()
        best = min(best, time.perf_counter() - t0)
    env.close()
    return {"steps": steps, "wall_s": best, "steps_per_s": steps / best,
            "us_per_step": 1e6 * best / steps}


def tolerance_sweep(tols: list[float], steps: int) -> list[dict]:
    """Single crawl env, random actions: speed and energy-balance residual per tol."""
    rows = []
    for tol in tols:
        env = gym.make(IDS[0], tol=tol)
        acts = _actions(env.action_space, steps, seed=1)
        env.reset(seed=0)
        g = env.unwrapped.core
        obs_rows = [g.rows[0].copy()]
        t0 = time.perf_counter()
        for a in acts:
            env.step(a)
            obs_rows.append(g.rows[0].copy())
        wall = time.perf_counter() - t0
        o = np.array(obs_rows)
        k, u, phi, w = (o[:, c] for c in (layout.O_KINETIC, layout.O_GRAVITY,
                                          layout.O_ELASTIC, layout.O_CONTACT))
        work = o[:, layout.O_WORK] - o[0, layout.O_WORK]
        diss = o[:, layout.O_DISSIPATED] - o[0, layout.O_DISSIPATED]
        mech = k + u + phi + w
        res = (mech - mech[0]) - work + diss
        scale = float(np.max(np.maximum.reduce(
            [k + np.abs(u - u[0]) + phi + np.abs(w - w[0]), np.abs(work), diss])))
        c = g.batch.counters[0]
        rows.append({"tol": tol, "steps": steps, "steps_per_s": steps / wall,
                     "us_per_step": 1e6 * wall / steps,
                     "energy_residual_rel": float(np.max(np.abs(res)) / scale),
                     "energy_scale_J": scale,
                     "accepted_per_step": float(c[COUNT_ACCEPTED] / steps),
                     "rejected_per_step": float(c[COUNT_REJECTED] / steps),
                     "energy_limited_share": float(c[COUNT_ENERGY_LIMITED]
                                                   / max(c[COUNT_ACCEPTED], 1))})
        env.close()
    return rows


def run(args) -> dict:
    res: dict = {"machine": {
        "platform": platform.platform(), "python": platform.python_version(),
        "cpu_count": os.cpu_count(), "numba": numba.__version__,
        "numba_threads": numba.get_num_threads(), "numpy": np.__version__,
        "gymnasium": gym.__version__}, "settings": vars(args).copy()}
    ids = list(IDS)
    mujoco = have_mujoco() and not args.no_hopper
    if mujoco:
        import mujoco as mj
        res["machine"]["mujoco"] = mj.__version__
        ids.append(HOPPER)
    else:
        log("mujoco not installed (pip install -e '.[bench]'): no Hopper-v5 comparison")
    # compile / load the kernels once, untimed
    for env_id in IDS:
        e = gym.make(env_id)
        e.reset(seed=0)
        e.step(e.action_space.sample())
        v = gym.make_vec(env_id, num_envs=8, vectorization_mode="vector_entry_point")
        v.reset(seed=0)
        v.step(v.action_space.sample())
    res["single"], res["sync8"], res["native"] = {}, {}, {}
    for env_id in ids:
        log(f"{env_id}: single env ...")
        res["single"][env_id] = time_single(env_id, args.steps, args.repeats)
        if env_id == IDS[0]:
            log(f"{env_id}: single env, Fig. 9 gait ...")
            res["single_fig9_gait"] = time_gait(args.steps // 2, args.repeats)
        log(f"{env_id}: SyncVectorEnv(8) ...")
        res["sync8"][env_id] = time_vector(env_id, 8, args.steps, args.repeats, "sync")
        if env_id == HOPPER:
            continue
        res["native"][env_id] = {}
        for n in args.sizes:
            log(f"{env_id}: native vector env N = {n} ...")
            res["native"][env_id][str(n)] = time_vector(
                env_id, n, args.steps * args.native_factor, args.repeats, "vector_entry_point")
    if not args.no_sweep:
        log("tolerance sweep ...")
        res["tolerance_sweep"] = tolerance_sweep(args.sweep_tols, args.sweep_steps)
    if mujoco:
        # the reference again at the end, best of both: a burst of load on this shared
        # machine during the first measurement must not flatter the ratios
        log(f"{HOPPER}: single env, again ...")
        again = time_single(HOPPER, args.steps, args.repeats)
        if again["steps_per_s"] > res["single"][HOPPER]["steps_per_s"]:
            res["single"][HOPPER] = again
        hop = res["single"][HOPPER]["steps_per_s"]
        ratios: dict = {}
        for env_id in IDS:
            r = {"single": res["single"][env_id]["steps_per_s"] / hop,
                 "sync8": res["sync8"][env_id]["env_steps_per_s"] / hop}
            for n, v in res["native"][env_id].items():
                r[f"native{n}"] = v["env_steps_per_s"] / hop
            ratios[env_id] = r
        res["ratios_to_hopper_single"] = ratios
        res["targets"] = {}
        for env_id in IDS:
            for key, target in TARGETS.items():
                if key in ratios[env_id]:
                    value = ratios[env_id][key]
                    res["targets"][f"{env_id} {key} vs Hopper-v5"] = {
                        "target": target, "value": value, "pass": value >= target}
    return res


def print_table(res: dict) -> None:
    hop = res["single"].get(HOPPER, {}).get("steps_per_s")
    print(f"machine: {res['machine']['platform']}, {res['machine']['cpu_count']} CPUs, "
          f"numba threads {res['machine']['numba_threads']}")
    print(f"{'env':24s} {'setting':14s} {'env steps/s':>12s} {'x Hopper':>9s} "
          f"{'integrator acc/rej per step':>28s} {'energy-set':>10s}")
    for env_id, v in res["single"].items():
        rat = f"{v['steps_per_s'] / hop:9.2f}" if hop else f"{'-':>9s}"
        print(f"{env_id:24s} {'single':14s} {v['steps_per_s']:12.0f} {rat}")
        if env_id == IDS[0] and "single_fig9_gait" in res:
            gv = res["single_fig9_gait"]["steps_per_s"]
            rat = f"{gv / hop:9.2f}" if hop else f"{'-':>9s}"
            print(f"{'':24s} {'single, Fig. 9':14s} {gv:12.0f} {rat}")
        s = res["sync8"][env_id]
        rat = f"{s['env_steps_per_s'] / hop:9.2f}" if hop else f"{'-':>9s}"
        print(f"{'':24s} {'SyncVectorEnv 8':14s} {s['env_steps_per_s']:12.0f} {rat}")
        for n, nv in res["native"].get(env_id, {}).items():
            rat = f"{nv['env_steps_per_s'] / hop:9.2f}" if hop else f"{'-':>9s}"
            ar = f"{nv.get('accepted_per_step', 0):.1f} / {nv.get('rejected_per_step', 0):.1f}"
            share = f"{nv.get('energy_limited_share', 0):.0%}"
            print(f"{'':24s} {'native N=' + n:14s} {nv['env_steps_per_s']:12.0f} {rat} {ar:>28s}"
                  f" {share:>10s}")
    if "tolerance_sweep" in res:
        print("\ntolerance sweep (single ContractileCrawl-v0, random actions):")
        print(f"{'tol':>8s} {'steps/s':>9s} {'us/step':>8s} {'acc/rej per step':>17s} "
              f"{'energy residual / scale':>24s} {'energy-set':>10s}")
        for r in res["tolerance_sweep"]:
            print(f"{r['tol']:8.0e} {r['steps_per_s']:9.0f} {r['us_per_step']:8.1f} "
                  f"{r['accepted_per_step']:8.1f} /{r['rejected_per_step']:5.1f} "
                  f"{r['energy_residual_rel']:24.2e} {r['energy_limited_share']:10.0%}")
    for name, t in res.get("targets", {}).items():
        print(f"target {name}: {t['value']:.2f} (>= {t['target']}) "
              f"{'PASS' if t['pass'] else 'MISS'}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10_000,
                    help="timed env steps of a single env / SyncVectorEnv run")
    ap.add_argument("--native-factor", type=int, default=2,
                    help="native runs time --steps x this many env steps (min 20 calls)")
    ap.add_argument("--repeats", type=int, default=5, help="report the best of this many")
    ap.add_argument("--sizes", type=int, nargs="+", default=[8, 64, 256],
                    help="native vector env sizes")
    add_threads_argument(ap)
    ap.add_argument("--no-hopper", action="store_true", help="skip Hopper-v5 even if present")
    ap.add_argument("--no-sweep", action="store_true", help="skip the tolerance sweep")
    ap.add_argument("--sweep-tols", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4])
    ap.add_argument("--sweep-steps", type=int, default=500)
    ap.add_argument("--quick", action="store_true", help="short runs, one repeat")
    ap.add_argument("--json", action="store_true", help="print only a JSON object on stdout")
    ap.add_argument("--save", metavar="PATH", help="also write the JSON object to PATH")
    args = ap.parse_args(argv)
    if args.quick:
        args.steps, args.repeats, args.sweep_steps, args.native_factor = 500, 1, 100, 1
    set_threads(args.threads)  # numba and torch; default: every available core
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    res = run(args)
    text = json.dumps(res, indent=2)
    if args.save:
        with open(args.save, "w") as f:
            f.write(text + "\n")
    if args.json:
        print(text)
    else:
        print_table(res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
