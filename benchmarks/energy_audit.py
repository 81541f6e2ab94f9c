"""Energy audit of the environments: does any action pattern create energy?

For each task (crawl, jump, climb, reach) x action mode (contraction, couple) x action pattern, one
native vector env (``gym.make_vec(id, num_envs=episodes,
vectorization_mode="vector_entry_point")``) runs ``episodes`` episodes of the pattern
side by side (env i seeded with seed + i), and the energy balance of each episode is
taken from the observation rows (``contractile_gym.physics.model.energy_balance``):

    r = Delta(K + U + Phi + W) - Delta W_act + Delta D   (r > 0: energy created),
    scale = max_t [K + |U - U0| + Phi + |W - W0|]        (the mechanical energy held).

Printed per task x mode x pattern: episodes, max and min r / scale, the fraction of
episodes with r / scale > 1e-3 (energy created), the mu_v |X|^2 part that cancels
between work and dissipation (mean, / scale), and integrator steps per simulated second.

Patterns (actions in [-1, 1]^A, A = 3 contraction / 2 couple):

* ``random``          uniform, seeded per env
* ``const+iK/-iK``    +-1 on component K, 0 elsewhere (``const+i1`` is [0, 1, 0])
* ``const+1/-1``      all components +-1
* ``bangP-i0``        component 0 switching between +1 and -1 every P steps
* ``bangP-all``       all components switching between +1 and -1 every P steps
  (P in 1, 2, 5, 10, 25, 50)
* ``bangP-iK``        on Climb, K its adhesion channel (the last): the adhesions made
  and released every P steps, the shape's channels at 0

Usage::

    python benchmarks/energy_audit.py                      # every pattern, 10 episodes
    python benchmarks/energy_audit.py --episodes 20 --steps 200 --tol 1e-4
    python benchmarks/energy_audit.py --patterns random bang10-i0 --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.batch import DEFAULT_ENERGY_CONTROL
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.energy_balance import balance, muv_dissipation
from contractile_gym.physics.solver.integrator import CONTROLS

TASKS = {"crawl": "ContractileCrawl-v0", "jump": "ContractileJump-v0",
         "climb": "ContractileClimb-v0", "reach": "ContractileReach-v0"}
EPISODE_STEPS = {"crawl": 1000, "jump": 500, "climb": 1000, "reach": 1000}
MODES = ("contraction", "couple")
PERIODS = (1, 2, 5, 10, 25, 50)
CREATED = 1e-3  # r / scale above this counts as energy created


def pattern_names(dim: int, adhesion: bool = False) -> list[str]:
    """The patterns of an action of ``dim`` components (``adhesion``: the last one is an
    adhesion channel, switched on its own too)."""
    names = ["random"]
    for k in range(dim):
        names += [f"const+i{k}", f"const-i{k}"]
    names += ["const+1", "const-1"]
    for p in PERIODS:
        names += [f"bang{p}-i0", f"bang{p}-all"]
        if adhesion:
            names.append(f"bang{p}-i{dim - 1}")
    return names


def action_dim(task: str, mode: str) -> tuple[int, bool]:
    """(components, whether the last is an adhesion channel) of a task's action."""
    env = gym.make(TASKS[task], action_mode=mode)
    dim = env.action_space.shape[0]
    adhesion = bool(env.unwrapped.task.adhesion_channel)
    env.close()
    return dim, adhesion


def actions_of(name: str, step: int, n: int, dim: int, rng: np.random.Generator) -> np.ndarray:
    if name == "random":
        return rng.uniform(-1.0, 1.0, size=(n, dim))
    a = np.zeros((n, dim))
    if name.startswith("const"):
        sign = 1.0 if name[5] == "+" else -1.0
        if name[6:] == "1":
            a[:] = sign
        else:
            a[:, int(name[7:])] = sign
        return a
    if name.startswith("bang"):
        period, which = name[4:].split("-")
        sign = 1.0 if (step // int(period)) % 2 == 0 else -1.0
        if which == "all":
            a[:] = sign
        else:
            a[:, int(which[1:])] = sign
        return a
    raise ValueError(f"unknown pattern {name!r}")


def run_pattern(task: str, mode: str, name: str, episodes: int, steps: int | None,
                tol: float | None, seed: int,
                energy_control: str = DEFAULT_ENERGY_CONTROL) -> dict:
    """One batch of ``episodes`` episodes of a pattern; the row of the table (a dict)."""
    steps = steps or EPISODE_STEPS[task]
    kwargs = {"action_mode": mode}
    if tol is not None:
        kwargs["tol"] = tol
    venv = gym.make_vec(TASKS[task], num_envs=episodes, vectorization_mode="vector_entry_point",
                        autoreset_mode=gym.vector.AutoresetMode.DISABLED, **kwargs)
    env = venv.unwrapped
    env.batch.energy_control = energy_control
    dim = env.single_action_space.shape[0]
    rng = np.random.default_rng(seed)
    venv.reset(seed=seed)
    batch = env.batch
    batch.counters[:] = 0
    rows = [batch.observe()]
    failed = np.zeros(episodes, dtype=bool)
    t0 = time.perf_counter()
    for k in range(steps):
        _, _, _, trunc, info = venv.step(actions_of(name, k, episodes, dim, rng))
        failed |= info["integration_failed"]
        rows.append(batch.observe())
    wall = time.perf_counter() - t0
    rows = np.stack(rows)
    sim = steps * env.dt
    muv = muv_dissipation(rows, batch.prm, batch.iprm, env.dt)
    bal = balance(rows, muv=muv)
    ok = ~failed
    rel = bal.relative[ok] if ok.any() else np.array([np.nan])
    venv.close()
    return {
        "task": task, "mode": mode, "pattern": name, "episodes": episodes, "steps": steps,
        "tol": env.config.tol, "energy_control": energy_control, "failed": int(failed.sum()),
        "max_rel": float(rel.max()), "min_rel": float(rel.min()),
        "frac_created": float(np.mean(rel > CREATED)),
        "mean_scale": float(bal.scale.mean()),
        "muv_over_scale": float(np.mean(muv / bal.scale)),
        "accepted_per_sim_s": float(batch.counters[:, 0].mean() / sim),
        "rejected_per_sim_s": float(batch.counters[:, 1].mean() / sim),
        "wall_s": wall,
        "relative": bal.relative.tolist(),
    }


def print_table(results: list[dict]) -> None:
    head = (f"{'task':5} {'mode':11} {'pattern':11} {'eps':>4} {'max r/E':>10} {'min r/E':>10} "
            f"{'r/E>1e-3':>8} {'muv/E':>8} {'acc/s':>7} {'rej/s':>6} {'wall s':>7}")
    print(head)
    print("-" * len(head))
    for r in results:
        print(f"{r['task']:5} {r['mode']:11} {r['pattern']:11} {r['episodes']:4d} "
              f"{r['max_rel']:+10.2e} {r['min_rel']:+10.2e} {r['frac_created']:8.2f} "
              f"{r['muv_over_scale']:8.1e} {r['accepted_per_sim_s']:7.0f} "
              f"{r['rejected_per_sim_s']:6.0f} {r['wall_s']:7.1f}"
              + (f"  ({r['failed']} failed)" if r["failed"] else ""))
    allmax = max(r["max_rel"] for r in results)
    allmin = min(r["min_rel"] for r in results)
    print(f"\nworst: max r/E = {allmax:+.2e}, min r/E = {allmin:+.2e}; "
          f"bounds r/E <= {CREATED:g} and |r/E| <= 1e-2: "
          f"{'PASS' if allmax <= CREATED and allmin >= -1e-2 else 'FAIL'}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=10,
                    help="episodes per pattern (10: 6-12 min on 2 cores; the full audit: 100)")
    ap.add_argument("--steps", type=int, default=None,
                    help="steps per episode (default: the env's, 500 jump / 1000 the others)")
    ap.add_argument("--tol", type=float, default=None, help="integrator tolerance "
                    "(default: the env's default)")
    ap.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
    ap.add_argument("--patterns", nargs="+", default=None, help="subset of the patterns")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--energy-control", default=DEFAULT_ENERGY_CONTROL, choices=list(CONTROLS),
                    help="how a step's energy balance is held")
    ap.add_argument("--json", metavar="FILE", help="write the results as JSON to FILE")
    args = ap.parse_args(argv)
    results = []
    t_start = time.perf_counter()
    for task in args.tasks:
        for mode in args.modes:
            known = pattern_names(*action_dim(task, mode))
            names = known if args.patterns is None else \
                [p for p in args.patterns if p in known]
            for name in names:
                r = run_pattern(task, mode, name, args.episodes, args.steps, args.tol, args.seed,
                                args.energy_control)
                results.append(r)
                print(f"  {task} {mode} {name}: max {r['max_rel']:+.2e} min "
                      f"{r['min_rel']:+.2e} ({r['wall_s']:.1f} s)", file=sys.stderr, flush=True)
    print_table(results)
    print(f"total wall time {time.perf_counter() - t_start:.0f} s, "
          f"{os.cpu_count()} CPUs")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"created_threshold": CREATED, "layout_NO": layout.NO,
                       "results": results}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
