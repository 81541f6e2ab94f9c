"""Distribution of the reactive couple |Q| and the actuator power in ContractileCrawl-v0
(contraction mode), under random actions and under the paper's Fig. 9 gait.

Used to choose defaults for the actuator bounds of physics/model/actuation.py: apply_commands.
Each control interval is stepped as EnvCore.step does (no bound), and three values are
recorded per interval: |Q|_F and the power vol Q . X at the start of the interval (what the
bounds act on) and the largest |Q|_F and |power| at sub-samples inside the interval.

    .venv/bin/python docgen/actuator_stats.py [--steps 1500] [--episodes 4]
        [--couple-max PA] [--power-max W_PER_M]   # the same runs with bounds applied
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the environments)
from contractile_gym.paper import Fig9Gait
from contractile_gym.physics.model import actuation, layout

PCTS = (50, 90, 99, 100)
SUBSAMPLES = 4  # observation points inside an interval for the in-interval maxima
DEFAULT_STEPS, DEFAULT_EPISODES = 1500, 4  # 30 s episodes; docgen/docs_numbers.py runs these


def run(policy: str, steps: int, seed: int, couple_max: float = np.inf,
        power_max: float = np.inf) -> dict[str, np.ndarray]:
    env = gym.make("ContractileCrawl-v0")
    env.reset(seed=seed)
    core = env.unwrapped.core
    b = core.batch
    rng = np.random.default_rng(seed)
    if policy == "gait":
        acts = Fig9Gait(mirror=True).actions(steps, core.dt, core.config.max_rate)
    out = {k: [] for k in ("q_start", "p_start", "q_max", "p_max", "p_mean", "x", "factors")}
    act = np.zeros((1, 3))
    factors = np.ones((1, actuation.NFACTORS))
    for k in range(steps):
        act[0] = rng.uniform(-1, 1, 3) if policy == "random" else acts[k]
        actuation.apply_commands(act, core.all_active, core.command, b.t, b.state, b.prm,
                                 b.drive, core.max_drive, core.frob2_max, core.dt, core.scale,
                                 couple_max, power_max, factors)
        out["factors"].append(factors[0].copy())
        w0 = b.state[0, layout.Z_WORK]
        rows = [b.observe()[0]]
        for _ in range(SUBSAMPLES):
            b.advance(core.dt / SUBSAMPLES)
            rows.append(b.observe()[0])
        o = np.array(rows)
        q = np.linalg.norm(o[:, layout.O_Q:layout.O_Q + 4], axis=1)
        p = o[:, layout.O_POWER]
        out["q_start"].append(q[0])
        out["p_start"].append(p[0])
        out["q_max"].append(q.max())
        out["p_max"].append(np.abs(p).max())
        out["p_mean"].append((b.state[0, layout.Z_WORK] - w0) / core.dt)
        out["x"].append(b.state[0, layout.Q_X])
    env.close()
    return {k: np.array(v) for k, v in out.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=DEFAULT_STEPS,
                    help="control steps per episode")
    ap.add_argument("--episodes", type=int, default=DEFAULT_EPISODES,
                    help="random-action episodes")
    ap.add_argument("--couple-max", type=float, default=np.inf, help="bound on |Q| (Pa)")
    ap.add_argument("--power-max", type=float, default=np.inf, help="bound on |P| (W/m)")
    args = ap.parse_args()
    bounds = dict(couple_max=args.couple_max, power_max=args.power_max)
    results = {"gait": run("gait", args.steps, 0, **bounds)}
    rnd = [run("random", args.steps, s, **bounds) for s in range(args.episodes)]
    results["random"] = {k: np.concatenate([r[k] for r in rnd]) for k in rnd[0]}
    finals = [f"{r['x'][-1]:+.2f}" for r in rnd]
    print(f"ContractileCrawl-v0, {args.steps} steps of 0.02 s; random: {args.episodes} episodes;"
          f" bounds |Q| <= {args.couple_max:g} Pa, |P| <= {args.power_max:g} W/m")
    print("percentiles " + " ".join(f"{p:>9}" for p in PCTS))
    print(f"random episodes end at x = {', '.join(finals)} m")
    for name, r in results.items():
        rows = {
            "|Q| start (Pa)": r["q_start"],
            "|Q| in-step max": r["q_max"],
            "P start (W/m)": r["p_start"],
            "|P| start": np.abs(r["p_start"]),
            "|P| in-step max": r["p_max"],
            "P mean (W/m)": r["p_mean"],
        }
        f = r["factors"]
        print(f"--- {name}: max |x| {np.abs(r['x']).max():.3f} m;"
              f" steps scaled by stretch/couple/power: "
              + "/".join(f"{np.mean(f[:, j] < 1):.1%}" for j in range(actuation.NFACTORS)))
        for label, v in rows.items():
            print(f"{label:<16}" + " ".join(f"{np.percentile(v, p):9.4g}" for p in PCTS))


if __name__ == "__main__":
    main()
