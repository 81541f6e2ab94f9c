"""SAC's training speed through each way of feeding it a contractile_gym task.

Off-policy algorithms take one gradient step per collected transition, so they run on few
lanes; which path collects those transitions fastest?

1. ``single``: one ``gym.make`` env in SB3's DummyVecEnv (what SB3 builds from an id);
2. ``subproc2``: SB3's SubprocVecEnv of 2 single envs (one process each);
3. ``adapterN``: :class:`contractile_gym.envs.sb3.ContractileSB3VecEnv` with N lanes
   (N bodies in one compiled call), N = 1, 2, 4.

Every path trains SAC (MlpPolicy 256x256, SB3 defaults) with one gradient step per
transition (``gradient_steps = n_envs``), so each learns the same amount per env step; the
figure is env steps per wall second over ``--steps`` steps after ``learning_starts``, the
best of ``--repeats`` runs (the paths interleaved).  The env alone (random actions, no
learning) is timed too.  One thread (``--threads``) unless told otherwise.

    python benchmarks/bench_offpolicy.py [--steps 2000] [--env ContractileCrawl-v0] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

import contractile_gym  # noqa: F401  (registers the environments)
from contractile_gym.threads import add_threads_argument, set_threads


def make_path(name: str, env_id: str):
    """The VecEnv of path ``name`` (see the module docstring)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from contractile_gym.envs.sb3 import ContractileSB3VecEnv

    if name == "single":
        return make_vec_env(env_id, n_envs=1, seed=0)
    if name == "subproc2":
        return make_vec_env(env_id, n_envs=2, seed=0, vec_env_cls=SubprocVecEnv,
                            vec_env_kwargs={"start_method": "fork"})
    if name.startswith("adapter"):
        venv = ContractileSB3VecEnv(env_id, int(name[len("adapter"):]))
        venv.seed(0)
        return venv
    raise ValueError(f"unknown path {name!r}")


def env_rate(venv, steps: int) -> float:
    """Env steps per second with random actions (all lanes counted)."""
    rng = np.random.default_rng(0)
    venv.reset()
    n = venv.num_envs
    actions = rng.uniform(-1, 1, (steps // n + 1, n) + venv.action_space.shape).astype(
        np.float32)
    start = time.perf_counter()
    for a in actions:
        venv.step(a)
    return len(actions) * n / (time.perf_counter() - start)


def sac_rate(venv, steps: int, warmup: int) -> float:
    """SAC env steps per second (one gradient step per transition), after ``warmup``."""
    from stable_baselines3 import SAC

    n = venv.num_envs
    model = SAC("MlpPolicy", venv, learning_starts=warmup, gradient_steps=n, seed=0,
                device="cpu", verbose=0)
    model.learn(warmup + 200)  # fills the buffer and builds every graph before timing
    start_steps = model.num_timesteps
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return (model.num_timesteps - start_steps) / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="ContractileCrawl-v0")
    p.add_argument("--steps", type=int, default=2000, help="timed SAC steps per path")
    p.add_argument("--paths", default="single,subproc2,adapter1,adapter2,adapter4")
    p.add_argument("--repeats", type=int, default=2, help="timed runs per path (best kept)")
    p.add_argument("--json", action="store_true", help="only a JSON object on stdout")
    add_threads_argument(p)
    args = p.parse_args(argv)
    set_threads(args.threads if args.threads is not None else 1)
    results: dict[str, dict[str, float]] = {}
    for rep in range(args.repeats):  # paths interleaved: a load spike hits one repeat
        for name in args.paths.split(","):
            venv = make_path(name, args.env)
            try:
                env_only = env_rate(venv, 2000)
                sac = sac_rate(venv, args.steps, warmup=500)
            finally:
                venv.close()
            best = results.setdefault(name, {"env_steps_per_s": 0.0, "sac_steps_per_s": 0.0})
            best["env_steps_per_s"] = max(best["env_steps_per_s"], env_only)
            best["sac_steps_per_s"] = max(best["sac_steps_per_s"], sac)
            print(f"[{rep + 1}/{args.repeats}] {name:<10} env alone {env_only:8.0f} steps/s"
                  f"   SAC {sac:6.0f} steps/s", file=sys.stderr, flush=True)
    if args.json:
        print(json.dumps({"env_id": args.env, "steps": args.steps, "paths": results},
                         indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
