"""Where does a step's energy defect come from?  The state's error, or the integrals'?

The integrator's energy test bounds each step's defect  E(y1) - E(y0) - dW + dD.  This
takes states from a single env driven by random actions and, from each, makes one step of
the size the integrator would try next, twice: once as the integrator makes it (one step,
no step control) and once resolved (tol 1e-11, many steps).  The defect of the one step
then splits into

    E(y1) - E(y1_ref)        the mechanical state's error, seen through the energy,
    D(y1) - D(y1_ref)        the quadrature error of the dissipated energy,
    -(W(y1) - W(y1_ref))     the quadrature error of the actuator work,

(the resolved step's own defect is ~1e-6 of the bound), each in units of the energy
test's bound for that step.  The state's error is split further over the state
components (gradient of E times the component's error).

    python benchmarks/defect_split.py [--env ContractileCrawl-v0] [--steps 300] [--json F]
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.solver.bodies import PLANE
from contractile_gym.physics.solver.integrator import N_COUNTERS, SMOOTH_FORCE
from contractile_gym.physics.solver.plane_scales import energy_step_tolerance
from contractile_gym.physics.speed.lane_stepper import advance_serial

STATE_NAMES = {getattr(layout, k): k for k in dir(layout) if k[:2] in ("Q_", "V_", "G_")}
SIZE_BINS = ((0.0, 1e-5), (1e-5, 1e-4), (1e-4, 1.0))  # step sizes (s)


def one_step(t, h, y0, body, tol, first_h, max_steps):
    """Advance a copy of y0 by h; (state, status, accepted steps)."""
    prm, iprm, verts, drv = body
    y = y0.copy()[None]
    counters = np.zeros((1, N_COUNTERS), np.int64)
    jac = np.zeros((1, layout.NQ, 2 * layout.NQ))
    age = np.array([SMOOTH_FORCE])
    status = np.zeros(1, np.int64)
    advance_serial(PLANE, np.array([t]), np.array([t + h]), y, prm[None], iprm[None],
                   verts[None], drv[None], tol, 0, np.array([first_h]), status, counters,
                   max_steps, jac, age)
    return y[0], status[0], counters[0, 0]


def energy_gradient(t, y, body):
    prm, iprm, verts, drv = body
    grad = np.zeros(layout.NY)
    for i in STATE_NAMES:
        dy = 1e-7 * max(1.0, abs(y[i]))
        yp, ym = y.copy(), y.copy()
        yp[i] += dy
        ym[i] -= dy
        grad[i] = (stored_energy(t, yp, prm, iprm, verts, drv)
                   - stored_energy(t, ym, prm, iprm, verts, drv)) / (2 * dy)
    return grad


def sample(env_id: str, steps: int, seed: int) -> list[dict]:
    env = gym.make(env_id)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    batch = env.unwrapped.batch
    tol = batch.tol
    out = []
    for _ in range(steps):
        env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        t, h, y0 = float(batch.t[0]), float(batch.h[0]), batch.state[0].copy()
        body = (batch.prm[0], batch.iprm[0], batch.verts[0], batch.drive[0])
        # a huge tol takes exactly one step of h (its energy bound ~ sqrt(tol) is huge too)
        y1, s1, n1 = one_step(t, h, y0, body, 1e12, h, 1)
        yr, sr, _ = one_step(t, h, y0, body, 1e-11, h / 64, 10 ** 6)
        if s1 or sr or n1 != 1:
            continue
        prm, iprm, verts, drv = body
        e0, e1, er = (stored_energy(tt, yy, prm, iprm, verts, drv)
                      for tt, yy in ((t, y0), (t + h, y1), (t + h, yr)))
        d, w = layout.Z_DISSIPATED, layout.Z_WORK
        cap = energy_step_tolerance(prm, tol) * np.sqrt(h)
        parts = energy_gradient(t + h, yr, body) * (y1 - yr) / cap
        out.append({
            "h": h,
            "defect": (e1 - e0 - (y1[w] - y0[w]) + (y1[d] - y0[d])) / cap,
            "state": (e1 - er) / cap,
            "dissipation": (y1[d] - yr[d]) / cap,
            "work": -(y1[w] - yr[w]) / cap,
            "reference": (er - e0 - (yr[w] - y0[w]) + (yr[d] - y0[d])) / cap,
            "components": {STATE_NAMES[i]: float(parts[i]) for i in STATE_NAMES},
        })
    env.close()
    return out


def summarize(rows: list[dict]) -> list[dict]:
    table = []
    for lo, hi in SIZE_BINS:
        sel = [r for r in rows if lo <= r["h"] < hi]
        if not sel:
            continue
        mean = {k: float(np.mean([r[k] for r in sel]))
                for k in ("defect", "state", "dissipation", "work", "reference")}
        comps = {k: float(np.mean([r["components"][k] for r in sel])) for k in STATE_NAMES.values()}
        table.append({"h_from": lo, "h_to": hi, "samples": len(sel), "mean": mean,
                      "mean_abs_defect": float(np.mean([abs(r["defect"]) for r in sel])),
                      "components": {k: v for k, v in comps.items() if abs(v) >= 0.01}})
    return table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", nargs="+", default=["ContractileCrawl-v0", "ContractileJump-v0"])
    ap.add_argument("--steps", type=int, default=300, help="env steps (one sample each)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    if not 1 <= args.steps <= 100_000:
        ap.error("--steps must be in 1..100000")
    result = {}
    for env_id in args.env:
        table = summarize(sample(env_id, args.steps, args.seed))
        result[env_id] = table
        print(f"{env_id} (mean over the samples, in units of the step's energy bound; "
              "< 0: energy lost)")
        for row in table:
            m = row["mean"]
            print(f"  h in [{row['h_from']:g}, {row['h_to']:g}) s, {row['samples']} samples: "
                  f"defect {m['defect']:+.2f} (|defect| {row['mean_abs_defect']:.2f}) = state "
                  f"{m['state']:+.2f} + dissipation {m['dissipation']:+.2f} + work "
                  f"{m['work']:+.3f}; resolved step {m['reference']:+.1e}")
            comps = ", ".join(f"{k} {v:+.2f}" for k, v in row["components"].items())
            print(f"    state error by component: {comps}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"steps": args.steps, "seed": args.seed, "envs": result}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
