"""How much would lockstep SIMD lanes idle?  Per-body integrator steps per env step.

A block of W bodies stepped in lockstep costs, per control step, as many integrator
steps as its slowest lane; each body alone costs its own count.  This measures both on
the native vector env (random actions, default tol) and prints the lockstep efficiency
mean(steps) / mean(max over a block of W steps), the fraction of lane-steps doing work.

It also models the lane stepper as built (physics/speed/lane_stepper.py: ``--lanes`` lanes, a
lane taking the next body as soon as its own is done, a call over when all are): the
share of busy lane-rounds with the bodies in their order, in the order of the steps they
took in the previous call (most first), in the order the stepper claims them
(work_queue.claim_order: fastest toward the support first), and in the order of their
true steps (the best any order can do); and the correlation of a body's steps in two
successive calls.  Two threads of 8 lanes each draw from one queue: ``--lanes 16``.

    python benchmarks/lane_divergence.py [--envs 64] [--steps 200] [--width 8] [--lanes 8]
"""

from __future__ import annotations

import argparse
import heapq
import json

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the envs)
from contractile_gym.physics.model import layout
from contractile_gym.physics.speed.work_queue import claim_order


def per_body_steps(env_id: str, num_envs: int, steps: int,
                   seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps, num_envs) accepted + rejected integrator steps of each body per env step,
    the order the stepper claimed the bodies in at each env step, and each body's speed
    toward the support at its start (what that order sorts by)."""
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    batch = venv.unwrapped.batch
    rng = np.random.default_rng(seed)
    venv.reset(seed=seed)
    out = np.zeros((steps, num_envs))
    claimed = np.zeros((steps, num_envs), np.int64)
    toward = np.zeros((steps, num_envs))
    for k in range(steps):
        c0 = batch.counters[:, :2].sum(axis=1)
        claimed[k] = claim_order(batch.state, batch.prm)
        toward[k] = -(batch.state[:, layout.V_X] * batch.prm[:, layout.P_NX]
                      + batch.state[:, layout.V_Y] * batch.prm[:, layout.P_NY])
        venv.step(rng.uniform(-1.0, 1.0, size=(num_envs, venv.single_action_space.shape[0])))
        # a body reset in this step restarted its counters: count it as 0 (rare)
        out[k] = np.maximum(batch.counters[:, :2].sum(axis=1) - c0, 0)
    venv.close()
    return out, claimed, toward


def lockstep_efficiency(steps: np.ndarray, width: int) -> float:
    """mean lane work / mean block work for blocks of ``width`` consecutive bodies."""
    n = steps.shape[1] // width * width
    blocks = steps[:, :n].reshape(steps.shape[0], -1, width)
    return float(blocks.mean() / blocks.max(axis=2).mean())


def refill_rounds(work: np.ndarray, order, lanes: int) -> int:
    """Rounds until every body is done, each lane taking the next body when free."""
    free = [0] * lanes  # the round at which each lane is free
    heapq.heapify(free)
    for i in order:
        heapq.heappush(free, heapq.heappop(free) + int(work[i]))
    return max(free)


def refill_usage(steps: np.ndarray, claimed: np.ndarray, lanes: int) -> dict[str, float]:
    """Busy share of the lane-rounds of a call, by the order the bodies are taken in."""
    lanes = min(lanes, steps.shape[1])
    orders = {
        "as numbered": lambda k: range(steps.shape[1]),
        "most steps in the previous call first": lambda k: np.argsort(
            -(steps[k - 1] if k else np.zeros(steps.shape[1])), kind="stable"),
        "fastest toward the support first (as claimed)": lambda k: claimed[k],
        "most steps first (known in advance)": lambda k: np.argsort(-steps[k], kind="stable"),
    }
    out = {}
    for name, order in orders.items():
        rounds = sum(refill_rounds(steps[k], order(k), lanes) for k in range(len(steps)))
        out[name] = float(steps.sum() / (rounds * lanes))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--width", type=int, nargs="+", default=[4, 8, 16])
    ap.add_argument("--lanes", type=int, default=8, help="lanes of the refill model")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    if not (1 <= args.envs <= 4096 and 2 <= args.steps <= 100_000 and 1 <= args.lanes <= 64
            and all(1 <= w <= args.envs for w in args.width)):
        ap.error("need 1 <= envs <= 4096, 2 <= steps <= 100000, 1 <= lanes <= 64, "
                 "1 <= width <= envs")
    rows = []
    for env_id in ("ContractileCrawl-v0", "ContractileJump-v0"):
        s, claimed, toward = per_body_steps(env_id, args.envs, args.steps, args.seed)
        pct = np.percentile(s, [50, 90, 99])
        row = {"env": env_id, "mean_steps": float(s.mean()), "p50": pct[0], "p90": pct[1],
               "p99": pct[2], "max": float(s.max()),
               "efficiency": {w: lockstep_efficiency(s, w) for w in args.width},
               "refill_usage": refill_usage(s, claimed, args.lanes),
               "lag1_correlation": float(np.corrcoef(s[:-1].ravel(), s[1:].ravel())[0, 1]),
               "toward_support_correlation": float(np.corrcoef(toward.ravel(),
                                                               s.ravel())[0, 1])}
        rows.append(row)
        eff = ", ".join(f"W={w}: {e:.2f}" for w, e in row["efficiency"].items())
        print(f"{env_id}: integrator steps per body and env step mean {row['mean_steps']:.1f}, "
              f"p50/p90/p99/max {pct[0]:.0f}/{pct[1]:.0f}/{pct[2]:.0f}/{row['max']:.0f}; "
              f"lockstep efficiency {eff}")
        usage = ", ".join(f"{k} {v:.2f}" for k, v in row["refill_usage"].items())
        print(f"  {args.lanes} lanes with refill, busy share of the lane-rounds: {usage}; "
              f"a body's steps in successive calls: r = {row['lag1_correlation']:.3f}, "
              f"with its speed toward the support: r = "
              f"{row['toward_support_correlation']:.3f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"envs": args.envs, "steps": args.steps, "lanes": args.lanes,
                       "rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
