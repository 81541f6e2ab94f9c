"""The single env's own cost per step, with the physics taken out, against Gymnasium's floor.

Three figures, each the best of ``--repeats`` runs of ``--steps`` steps (µs per step):

1. Gymnasium's floor: a trivial env (returns a constant observation) bare, and through
   ``gym.make``'s wrappers (TimeLimit, OrderEnforcing, PassiveEnvChecker).
2. Our env with its integrator stubbed (``BodyBatch.advance`` returns at once): the action
   kernels, observation, features, reward and info dict, unwrapped and through ``gym.make``.
3. Our env as it is (the physics included), for scale.

    python benchmarks/env_overhead.py [--env ContractileCrawl-v0] [--steps 5000] [--json F]
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401  (registers the envs)


class TrivialEnv(gym.Env):
    """The cheapest env with the same spaces: Gymnasium's own cost is what is left."""

    def __init__(self, obs_dim: int, act_dim: int):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float64)
        self._obs = np.zeros(obs_dim)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self._obs.copy(), {}

    def step(self, action):
        return self._obs.copy(), 0.0, False, False, {}


def make_wrapped(env: gym.Env) -> gym.Env:
    """The wrappers ``gym.make`` puts around an env (no registration needed)."""
    from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit

    return TimeLimit(OrderEnforcing(PassiveEnvChecker(env)), max_episode_steps=1000)


def per_step_us(env: gym.Env, actions: np.ndarray, repeats: int) -> float:
    best = np.inf
    for rep in range(repeats):
        env.reset(seed=rep)
        t0 = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / len(actions)


def stub_integrator(env: gym.Env) -> None:
    batch = env.unwrapped.batch
    status = np.zeros(len(batch), dtype=np.int64)
    batch.advance = lambda duration, raise_on_failure=True: status


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="ContractileCrawl-v0")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    if not 1 <= args.steps <= 10 ** 6 or not 1 <= args.repeats <= 100:
        ap.error("--steps must be in 1..1e6 and --repeats in 1..100")
    probe = gym.make(args.env)
    obs_dim, act_dim = probe.observation_space.shape[0], probe.action_space.shape[0]
    probe.close()
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (args.steps, act_dim))

    res = {"trivial_bare": per_step_us(TrivialEnv(obs_dim, act_dim), actions, args.repeats),
           "trivial_wrapped": per_step_us(make_wrapped(TrivialEnv(obs_dim, act_dim)), actions,
                                          args.repeats)}
    wrapped = gym.make(args.env)
    res["ours_full_wrapped"] = per_step_us(wrapped, actions[: max(args.steps // 5, 1)],
                                           args.repeats)
    stub_integrator(wrapped)
    res["ours_stubbed_wrapped"] = per_step_us(wrapped, actions, args.repeats)
    res["ours_stubbed_bare"] = per_step_us(wrapped.unwrapped, actions, args.repeats)
    res["wrapper_floor"] = res["trivial_wrapped"] - res["trivial_bare"]
    res["ours_own_layer"] = res["ours_stubbed_bare"]
    print(f"{args.env}, µs per step (best of {args.repeats} x {args.steps} steps):")
    print(f"  Gymnasium's wrappers (trivial env wrapped - bare): {res['wrapper_floor']:.2f} "
          f"(bare trivial env {res['trivial_bare']:.2f})")
    print(f"  our layer, integrator stubbed: bare {res['ours_stubbed_bare']:.2f}, "
          f"wrapped {res['ours_stubbed_wrapped']:.2f}")
    print(f"  our env with its physics, wrapped: {res['ours_full_wrapped']:.1f} "
          f"(layer {res['ours_stubbed_bare'] / res['ours_full_wrapped']:.0%} of it)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"env": args.env, "steps": args.steps, **res}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
