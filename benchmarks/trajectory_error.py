"""What a tolerance buys: the error of short runs from env states against resolved runs.

States are taken from a single env driven by random actions (every ``--every`` steps); from
each, the body (with the drive the env had set) is advanced ``--duration`` s at each of
``--tols`` and at tol 1e-9 (the reference).  Printed per tol: the centroid's distance from
the reference in units of the contact length d0 (median and max over the starts), the
stored energy's difference |E - E_ref| (J), and the integrator steps per start.

    python benchmarks/trajectory_error.py [--env ContractileCrawl-v0] [--tols 1e-2 1e-3 1e-4]
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.batch import DEFAULT_ENERGY_CONTROL, BodyBatch
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.solver.integrator import CONTROLS

REFERENCE_TOL = 1e-9


def starts_from_env(env_id: str, count: int, every: int, seed: int) -> tuple[list, object]:
    """(t, state, prm, iprm, verts, drive) rows of one env, every ``every`` random steps."""
    env = gym.make(env_id)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    b = env.unwrapped.batch
    starts = []
    while len(starts) < count:
        for _ in range(every):
            env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        starts.append((float(b.t[0]), b.state[0].copy(), b.prm[0].copy(), b.iprm[0].copy(),
                       b.verts[0].copy(), b.drive[0].copy()))
    model = b.models[0]
    env.close()
    return starts, model


def advance_from(start, model, tol: float, duration: float,
                 control: str = DEFAULT_ENERGY_CONTROL):
    """(state, stored energy, integrator steps) after ``duration`` s from a start row."""
    t, y, prm, iprm, verts, drive = start
    batch = BodyBatch([model], y[None], t0=t, tol=tol, energy_control=control)
    batch.prm[0], batch.iprm[0], batch.verts[0], batch.drive[0] = prm, iprm, verts, drive
    batch.advance(duration)
    y1 = batch.state[0].copy()
    energy = stored_energy(float(batch.t[0]), y1, prm, iprm, verts, drive)
    return y1, energy, int(batch.counters[0, :2].sum())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="ContractileCrawl-v0")
    ap.add_argument("--tols", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4])
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--every", type=int, default=20, help="env steps between starts")
    ap.add_argument("--duration", type=float, default=0.2, help="simulated s from each start")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--controls", nargs="+", default=[DEFAULT_ENERGY_CONTROL],
                    choices=list(CONTROLS), help="how a step's energy balance is held")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    if not (1 <= args.starts <= 1000 and 1 <= args.every <= 1000
            and 0.0 < args.duration <= 2.0 and all(1e-8 <= t <= 0.1 for t in args.tols)):
        ap.error("--starts and --every must be in 1..1000, --duration in (0, 2] s and "
                 "each tol in [1e-8, 0.1]")
    starts, model = starts_from_env(args.env, args.starts, args.every, args.seed)
    d0 = starts[0][2][layout.P_D0]
    refs = [advance_from(s, model, REFERENCE_TOL, args.duration) for s in starts]
    rows = []
    for control, tol in ((c, t) for c in args.controls for t in args.tols):
        pos, energy, steps = [], [], []
        for s, (y_ref, e_ref, _) in zip(starts, refs, strict=True):
            y, e, n = advance_from(s, model, tol, args.duration, control)
            pos.append(float(np.hypot(*(y[:2] - y_ref[:2]))) / d0)
            energy.append(abs(e - e_ref))
            steps.append(n)
        row = {"control": control, "tol": tol, "centroid_error_d0_median": float(np.median(pos)),
               "centroid_error_d0_max": float(np.max(pos)),
               "energy_error_J_median": float(np.median(energy)),
               "energy_error_J_max": float(np.max(energy)),
               "steps_per_start": float(np.mean(steps))}
        rows.append(row)
        print(f"{args.env} {control} tol {tol:g}: centroid error / d0 median "
              f"{row['centroid_error_d0_median']:.2e} max {row['centroid_error_d0_max']:.2e}; "
              f"|E - E_ref| median "
              f"{row['energy_error_J_median']:.3g} J max {row['energy_error_J_max']:.3g} J; "
              f"{row['steps_per_start']:.0f} integrator steps per {args.duration:g} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"env": args.env, "starts": args.starts, "duration": args.duration,
                       "reference_tol": REFERENCE_TOL, "rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
