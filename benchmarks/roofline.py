"""Roofline-style estimate of the integrator step: floating-point work, vector use, time.

Compiles the hot functions afresh (caching off, so their LLVM IR and assembly can be
read) and prints per function the floating-point instructions in the IR (a static count:
every branch once, loop bodies once), the transcendental calls, and in the assembly the
zmm / ymm registers and packed vs scalar double instructions.  Then times the stepper on
the Fig. 9 crawler (N = 1) and prints ns per integrator step and the static flops per step
(4 right-hand sides, one energy, one contact Jacobian, the stepper's own arithmetic) over
that time, against a core's peak (``--ghz``, 2 FMA units: 4 flops / cycle scalar,
32 with AVX-512).  The same for the lane kernels (physics/speed/lanes.py, lane_algebra.py,
lane_jacobian.py), and the stepper in lanes against the threaded scalar one on
``--lane-bodies`` Fig. 9 crawlers (phases spread): ns per lane-step (an integrator step
of one body), same run.

    python benchmarks/roofline.py [--ghz 2.6] [--json F]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import time

os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="roofline-"))
# everything compiles here: no helper process compiling beside the timed runs
os.environ["CONTRACTILE_GYM_COMPILE_AHEAD"] = "0"

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402
from numba.core.caching import NullCache  # noqa: E402

from contractile_gym import paper  # noqa: E402
from contractile_gym.physics.batch import BodyBatch  # noqa: E402
from contractile_gym.physics.model import layout  # noqa: E402
from contractile_gym.physics.model.dynamics import evaluate  # noqa: E402
from contractile_gym.physics.model.observation import stored_energy  # noqa: E402
from contractile_gym.physics.solver import integrator  # noqa: E402
from contractile_gym.physics.solver.jacobian import contact_jacobian  # noqa: E402
from contractile_gym.physics.speed import lane_algebra, lane_jacobian, lanes  # noqa: E402

FP_OPS = ("fadd", "fsub", "fmul", "fdiv")
CALLS = ("sqrt", "pow", "sin", "cos", "log", "exp")


def static_counts(fn) -> dict:
    """FP instructions of the compiled function's IR and vector use of its assembly."""
    sig = fn.signatures[0]
    ir = fn.inspect_llvm(sig)
    asm = fn.inspect_asm(sig)
    ops = {k: len(re.findall(rf"= (?:\w+ )*{k} (?:double|<)", ir)) for k in FP_OPS}
    calls = {k: len(re.findall(rf"call [^\n]*@(?:llvm\.)?{k}(?:\.f64)?\(", ir)) for k in CALLS}
    return {"flops": sum(ops.values()), **ops, "calls": calls,
            "zmm": len(re.findall(r"%zmm", asm)), "ymm": len(re.findall(r"%ymm", asm)),
            "packed": len(re.findall(r"\bv\w+pd\b", asm)),
            "scalar": len(re.findall(r"\bv\w+sd\b", asm))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ghz", type=float, default=2.6, help="core clock for the peak")
    ap.add_argument("--steps", type=int, default=200, help="timed control steps of 0.02 s")
    ap.add_argument("--lane-bodies", type=int, default=256, help="bodies of the lanes' batch")
    ap.add_argument("--json", help="write the numbers to this file")
    args = ap.parse_args(argv)
    if not 2 <= args.lane_bodies <= 4096 or not 1 <= args.steps <= 10_000:
        ap.error("--lane-bodies must lie in [2, 4096] and --steps in [1, 10000]")
    fns = {"evaluate": evaluate, "stored_energy": stored_energy,
           "contact_jacobian": contact_jacobian, "advance_body": integrator.advance_body,
           "lanes._geometry": lanes._geometry, "lanes._field": lanes._field,
           "lanes._rhs_prescribed": lanes._rhs_prescribed,
           "lanes._rhs_couple": lanes._rhs_couple,
           "lanes._energy_prescribed": lanes._energy_prescribed,
           "lane_algebra.factor_step_matrix_lanes": lane_algebra.factor_step_matrix_lanes,
           "lane_algebra.stage_increment_lanes": lane_algebra.stage_increment_lanes,
           "lane_algebra.error_estimate_lanes": lane_algebra.error_estimate_lanes,
           "lane_jacobian._circle3": lane_jacobian._circle3,
           "lane_jacobian._columns": lane_jacobian._columns,
           "lane_jacobian.assemble_jacobian_lanes": lane_jacobian.assemble_jacobian_lanes}
    for fn in fns.values():
        fn._cache = NullCache()  # compile here, so that IR and assembly can be inspected
    model, y0 = paper.fig9_crawler()
    prm, iprm, verts, drv = model.pack()
    f = np.zeros(layout.NY)
    moments = evaluate(0.0, y0, prm, iprm, verts, drv, f)
    stored_energy(0.0, y0, prm, iprm, verts, drv)
    contact_jacobian(y0, prm, iprm, verts, moments, 5, np.zeros((5, 10)))
    integrator.advance_body(0.0, 0.02, y0.copy(), prm, iprm, verts, drv, 1e-3, 1e-4, 10**6,
                            np.zeros(integrator.N_COUNTERS, np.int64), np.zeros((5, 10)),
                            np.full(1, integrator.SMOOTH_FORCE, np.int64), *integrator.scratch())
    block = np.zeros(lane_jacobian.N_BLOCK_ROWS * lanes.LANES)
    block[(lanes.R_Y + layout.Q_CH) * lanes.LANES:] = 1.0  # an admissible block to compile on
    for kernel in (lanes._geometry, lanes._rhs_prescribed, lanes._rhs_couple,
                   lanes._energy_prescribed, lane_algebra.factor_step_matrix_lanes,
                   lane_jacobian.assemble_jacobian_lanes):
        kernel(block)
    lanes._field(block, 8)
    lane_algebra.stage_increment_lanes(block, 1)
    lane_algebra.error_estimate_lanes(block, 1e-3, False)
    lane_jacobian._circle3(block, 9)
    lane_jacobian._columns(block, 8, 6, 2, 2)
    counts = {name: static_counts(fn) for name, fn in fns.items()}
    print(f"{'function':38} {'FP ops':>7} {'div':>5} {'calls':>24} {'zmm':>4} {'ymm':>4} "
          f"{'packed':>7} {'scalar':>7}")
    for name, c in counts.items():
        calls = " ".join(f"{k}{v}" for k, v in c["calls"].items() if v)
        print(f"{name:38} {c['flops']:7d} {c['fdiv']:5d} {calls:>24} {c['zmm']:4d} "
              f"{c['ymm']:4d} {c['packed']:7d} {c['scalar']:7d}")
    # advance_body's own count includes what was inlined into it; the callees are calls
    per_step = (4 * counts["evaluate"]["flops"] + counts["stored_energy"]["flops"]
                + counts["contact_jacobian"]["flops"] + counts["advance_body"]["flops"])

    batch = BodyBatch([model], y0[None].copy())
    for _ in range(25):
        batch.advance(0.02)
    c0 = batch.counters[:, :2].sum()
    t0 = time.perf_counter()
    for _ in range(args.steps):
        batch.advance(0.02)
    wall = time.perf_counter() - t0
    steps = batch.counters[:, :2].sum() - c0
    ns = 1e9 * wall / steps
    gflops = per_step / ns
    print(f"\nFig. 9 crawler, N = 1: {ns:.0f} ns per integrator step (accepted + rejected)")
    print(f"static FP ops per step (4 evaluate + energy + contact Jacobian + stepper): "
          f"{per_step}  ->  {gflops:.2f} GFLOP/s if all were executed")
    print(f"peak of one core at {args.ghz} GHz: {4 * args.ghz:.1f} GFLOP/s scalar FMA, "
          f"{32 * args.ghz:.0f} AVX-512: {100 * gflops / (4 * args.ghz):.0f} % / "
          f"{100 * gflops / (32 * args.ghz):.1f} %")

    # the stepper in lanes against the threaded one on the same bodies, same run
    out = {"counts": counts, "ns_per_step_n1": ns, "static_flops_per_step": per_step,
           "lanes": lanes.LANES, "lane_bodies": args.lane_bodies}
    models, states = [], []
    for i in range(args.lane_bodies):
        m, y = paper.fig9_crawler(phase=2 * np.pi * i / args.lane_bodies)
        models.append(m)
        states.append(y)
    batches = {k: BodyBatch(models, np.stack(states)) for k in ("advance_lanes",
                                                               "advance_parallel")}
    for kernel, b in batches.items():
        for _ in range(5):
            assert b._step_with(kernel, 0.02) == 0
    for _ in range(3):  # alternating, the best of 3 each: the host's speed drifts
        for kernel, b in batches.items():
            c0 = b.counters[:, :2].sum()
            t0 = time.perf_counter()
            for _ in range(max(1, args.steps // 10)):
                assert b._step_with(kernel, 0.02) == 0
            ns_step = 1e9 * (time.perf_counter() - t0) / (b.counters[:, :2].sum() - c0)
            key = f"ns_per_lane_step_{kernel}"
            out[key] = min(out.get(key, np.inf), ns_step)
    out.update(time_right_hand_sides(batches["advance_lanes"]))
    ratio = out["ns_per_lane_step_advance_parallel"] / out["ns_per_lane_step_advance_lanes"]
    print(f"\n{args.lane_bodies} Fig. 9 crawlers, {numba_threads()} threads: "
          f"{out['ns_per_lane_step_advance_lanes']:.0f} ns per body-step in lanes of "
          f"{lanes.LANES}, {out['ns_per_lane_step_advance_parallel']:.0f} ns without: "
          f"{ratio:.2f}x")
    print(f"a right-hand side at these states: {out['ns_per_rhs_lanes']:.0f} ns per body in "
          f"lanes, {out['ns_per_rhs_scalar']:.0f} ns with evaluate (one thread)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


@njit(error_model="numpy")
def _rhs_scalar(reps, t, state, prm, iprm, verts, drv, ydot):
    for _ in range(reps):
        for b in range(state.shape[0]):
            evaluate(t[b], state[b], prm[b], iprm[b], verts[b], drv[b], ydot[b])


@njit(error_model="numpy")
def _rhs_lanes(reps, t, state, prm, iprm, drv, ydot):
    w = lanes.LANES
    block = np.zeros(lanes.N_ROWS * w)
    for _ in range(reps):
        for first in range(0, state.shape[0] - w + 1, w):
            for lane in range(w):  # the copies in and out are part of the cost
                b = first + lane
                for i in range(layout.NY):
                    block[(lanes.R_Y + i) * w + lane] = state[b, i]
                for i in range(layout.NP):
                    block[(lanes.R_P + i) * w + lane] = prm[b, i]
                for i in range(layout.ND):
                    block[(lanes.R_D + i) * w + lane] = drv[b, i]
                block[lanes.R_T * w + lane] = t[b]
            lanes.evaluate_lanes(block, iprm[first])
            for lane in range(w):
                for i in range(layout.NY):
                    ydot[first + lane, i] = block[(lanes.R_YDOT + i) * w + lane]


def time_right_hand_sides(b: BodyBatch, reps: int = 200) -> dict:
    """ns per body of the right-hand side at the batch's states: in lanes, and scalar."""
    n = len(b) - len(b) % lanes.LANES
    args = (b.t[:n], b.state[:n], b.prm[:n], b.iprm[:n])
    ydot = np.zeros((n, layout.NY))
    out = {}
    for name, run in (("lanes", lambda k: _rhs_lanes(k, *args, b.drive[:n], ydot)),
                      ("scalar", lambda k: _rhs_scalar(k, *args, b.verts[:n], b.drive[:n],
                                                       ydot))):
        run(1)
        best = min(_timed(run, reps) for _ in range(5))
        out[f"ns_per_rhs_{name}"] = 1e9 * best / (reps * n)
    return out


def _timed(run, reps: int) -> float:
    t0 = time.perf_counter()
    run(reps)
    return time.perf_counter() - t0


def numba_threads() -> int:
    import numba

    return numba.get_num_threads()


if __name__ == "__main__":
    sys.exit(main())
