"""What the pieces of one integrator step cost, on a state from a random-action crawl env.

Each piece is called in a compiled loop (no Python in between), on the state the single
``ContractileCrawl-v0`` env reaches after ``--warmup`` random steps; ns per call, best of
``--repeats``.  An accepted step makes 4 ``evaluate`` calls (3 stages and the new state),
one ``stored_energy`` and, in contact, one ``contact_jacobian``.

    python benchmarks/step_parts.py [--calls 200000] [--json F]
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import numpy as np
from numba import njit

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import contact_moments
from contractile_gym.physics.model.dynamics import body_matrices, evaluate
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.solver.jacobian import contact_jacobian

# each loop nudges x by 1e-12 m so that no call can be hoisted out of it


@njit(cache=True)
def _evaluate(n, t, y, prm, iprm, verts, drv, f):
    s = 0.0
    for _ in range(n):
        y[layout.Q_X] += 1e-12
        s += evaluate(t, y, prm, iprm, verts, drv, f)[0]
    return s


@njit(cache=True)
def _stored_energy(n, t, y, prm, iprm, verts, drv):
    s = 0.0
    for _ in range(n):
        y[layout.Q_X] += 1e-12
        s += stored_energy(t, y, prm, iprm, verts, drv)
    return s


@njit(cache=True)
def _contact_moments(n, y, prm, iprm, verts):
    s = 0.0
    for _ in range(n):
        y[layout.Q_X] += 1e-12
        pm = body_matrices(y, iprm[layout.I_RIGID] == 1)[2]
        s += contact_moments(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)[0]
    return s


@njit(cache=True)
def _contact_jacobian(n, y, prm, iprm, verts, jac):
    s = 0.0
    for _ in range(n):
        y[layout.Q_X] += 1e-12
        pm = body_matrices(y, iprm[layout.I_RIGID] == 1)[2]
        moments = contact_moments(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)
        contact_jacobian(y, prm, iprm, verts, moments, jac.shape[0], jac)
        s += jac[0, 0]
    return s


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=60, help="random env steps before")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    if not 1 <= args.calls <= 10 ** 8 or not 1 <= args.repeats <= 100:
        ap.error("--calls must be in 1..1e8 and --repeats in 1..100")
    env = gym.make("ContractileCrawl-v0")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(args.warmup):
        env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
    b = env.unwrapped.batch
    y0 = b.state[0].copy()
    t = float(b.t[0])
    prm, iprm, verts, drv = b.prm[0], b.iprm[0], b.verts[0], b.drive[0]
    f = np.zeros(layout.NY)
    jac = np.zeros((layout.NQ, 2 * layout.NQ))
    pieces = {
        "evaluate": lambda n, y: _evaluate(n, t, y, prm, iprm, verts, drv, f),
        "stored_energy": lambda n, y: _stored_energy(n, t, y, prm, iprm, verts, drv),
        "contact_moments": lambda n, y: _contact_moments(n, y, prm, iprm, verts),
        "contact_jacobian (with its moments)":
            lambda n, y: _contact_jacobian(n, y, prm, iprm, verts, jac),
    }
    res = {"nearest_distance_m": float(evaluate(t, y0.copy(), prm, iprm, verts, drv, f)[0])}
    for name, run in pieces.items():
        run(10, y0.copy())  # compile
        best = np.inf
        for _ in range(args.repeats):
            y = y0.copy()
            t0 = time.perf_counter()
            run(args.calls, y)
            best = min(best, time.perf_counter() - t0)
        res[name] = 1e9 * best / args.calls
        print(f"{name:38s} {res[name]:7.0f} ns")
    print(f"(state after {args.warmup} random steps: nearest distance "
          f"{res['nearest_distance_m']:.3g} m)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
