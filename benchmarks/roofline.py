"""Roofline-style estimate of the integrator step: floating-point work, vector use, time.

Compiles the hot functions afresh (caching off, so their LLVM IR and assembly can be
read) and prints per function the floating-point instructions in the IR (a static count:
every branch once, loop bodies once), the transcendental calls, and in the assembly the
zmm / ymm registers and packed vs scalar double instructions.  Then times the stepper on
the Fig. 9 crawler (N = 1) and prints ns per integrator step and the static flops per step
(4 right-hand sides, one energy, one contact Jacobian, the stepper's own arithmetic) over
that time, against a core's peak (``--ghz``, 2 FMA units: 4 flops / cycle scalar,
32 with AVX-512).

    python benchmarks/roofline.py [--ghz 2.6]
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
import time

os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="roofline-"))

import numpy as np  # noqa: E402
from numba.core.caching import NullCache  # noqa: E402

from contractile_gym import paper  # noqa: E402
from contractile_gym.physics import integrator, layout  # noqa: E402
from contractile_gym.physics.batch import BodyBatch  # noqa: E402
from contractile_gym.physics.dynamics import evaluate  # noqa: E402
from contractile_gym.physics.jacobian import contact_jacobian  # noqa: E402
from contractile_gym.physics.observation import stored_energy  # noqa: E402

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
    args = ap.parse_args(argv)
    fns = {"evaluate": evaluate, "stored_energy": stored_energy,
           "contact_jacobian": contact_jacobian, "advance_body": integrator.advance_body}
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
    counts = {name: static_counts(fn) for name, fn in fns.items()}
    print(f"{'function':18} {'FP ops':>7} {'div':>5} {'calls':>24} {'zmm':>4} {'ymm':>4} "
          f"{'packed':>7} {'scalar':>7}")
    for name, c in counts.items():
        calls = " ".join(f"{k}{v}" for k, v in c["calls"].items() if v)
        print(f"{name:18} {c['flops']:7d} {c['fdiv']:5d} {calls:>24} {c['zmm']:4d} "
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
