"""What a reset costs with ``randomize`` (docs/envs.md, Randomized bodies).

Times ``reset(seed=s)`` of ContractileCrawl-v0 with the ranges of docs/envs.md's example: first
with new seeds (every draw is a new body: its resting state is settled, the cold cost),
then the same seeds again (the draws are served by the cache), against the same env
without ``randomize``; and, for scale, 1000 random-action steps (one episode).

    .venv/bin/python docgen/randomize_cost.py [--resets 40]
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

import contractile_gym  # noqa: F401

SPEC = {"c1": [3e4, 1.2e5], "beta_f_at_d0": [1.6e8, 1.6e10], "density": [300, 500]}


def _times(env: gym.Env, seeds: range) -> np.ndarray:
    out = []
    for s in seeds:
        t0 = time.perf_counter()
        env.reset(seed=s)
        out.append(time.perf_counter() - t0)
    return 1e3 * np.array(out)  # ms


def _line(name: str, ms: np.ndarray) -> str:
    return (f"{name:<34} median {np.median(ms):8.3f} ms   mean {ms.mean():8.3f}   "
            f"max {ms.max():8.3f}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--resets", type=int, default=40)
    n = p.parse_args().resets
    plain = gym.make("ContractileCrawl-v0")
    rnd = gym.make("ContractileCrawl-v0", randomize=SPEC)
    _times(plain, range(10_000, 10_002))  # compile / warm up
    _times(rnd, range(10_000, 10_002))
    seeds = range(n)
    print(f"randomize={SPEC}, {n} resets, load average {os.getloadavg()[0]:.2f}")
    print(_line("reset, no randomize", _times(plain, seeds)))
    cold = _times(rnd, seeds)
    print(_line("reset, randomize, new draws (cold)", cold))
    cached = _times(rnd, seeds)
    print(_line("reset, randomize, same seeds (cache)", cached))
    r = rnd.unwrapped.core.randomizer
    print(f"cache: {r.misses} settled, {r.hits} served; saves {np.mean(cold - cached):.3f} ms "
          f"per reset on average")
    rng = np.random.default_rng(0)
    rnd.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(1000):
        rnd.step(rng.uniform(-1, 1, 3))
    print(f"for scale: one episode (1000 random steps) {1e3 * (time.perf_counter() - t0):.0f} ms")


if __name__ == "__main__":
    main()
