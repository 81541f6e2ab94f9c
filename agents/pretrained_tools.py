"""Package a training run as a pretrained controller, and check one against its record.

    python -m contractile_gym.agents.pretrained_tools pack RUN_DIR NAME \
        --baseline baseline:fig9-tuned

(RUN_DIR a run folder of ``contractile-gym train`` or of the benchmark, any algorithm; the
baseline one of the scripted gaits of the same task, ``Task.baselines``)

writes ``agents/pretrained/NAME/`` with the model, its normalisation statistics, config,
training summary, the evaluation next to the baseline's (5 episodes each), and a short
reference episode (``check.json``) that ``tests/agents/test_pretrained.py`` replays.

    python -m contractile_gym.agents.pretrained_tools refresh NAME --baseline baseline:fig9-tuned

re-evaluates a packed controller and re-records its reference episode, keeping the model
(after a change of the simulation core that moves trajectories within its tolerance).

    python -m contractile_gym.agents.pretrained_tools convert RUN_DIR

rewrites a run's ``vecnormalize.pkl`` (SB3's pickle, from older runs) as
``vecnormalize.npz``, the plain arrays that evaluation reads.  Unpickling runs whatever
code the file holds: convert only files you made yourself.
"""

from __future__ import annotations

import argparse
import json
import shutil
from dataclasses import asdict
from pathlib import Path
from typing import Any

from contractile_gym.agents.episodes import evaluate_policy
from contractile_gym.agents.loading import load_agent, same_tolerance
from contractile_gym.agents.normalization import (
    NORMALIZATION_FILE,
    load_normalization,
    save_normalization,
)

from contractile_gym import resources
from contractile_gym.envs.registry import get_task
from contractile_gym.machine import cpu_model

PRETRAINED = resources.pretrained_dir()  # agents/pretrained, shipped with the package
CHECK_STEPS = 200  # length of the reference episode replayed by the test
CHECK_SEED = 0
BASELINE_HELP = ("the gait to compare with, baseline:NAME of the task's scripted gaits "
                 "for the same task (fig9-tuned, fig8-tuned, climb-shear, reach-fig9)")


def reference_episode(agent: str) -> dict[str, Any]:
    """A short deterministic episode's metrics (what the test compares)."""
    make_policy, env_id, env_kwargs, normalizer, label = load_agent(agent)
    res = evaluate_policy(make_policy, env_id, env_kwargs, episodes=1, seed=CHECK_SEED,
                          max_steps=CHECK_STEPS, normalizer=normalizer, label=label)
    return {"env_id": env_id, "seed": CHECK_SEED, "max_steps": CHECK_STEPS,
            **asdict(res.episodes[0]), "recorded_on": cpu_model()}


def pack(run_dir: Path, name: str, baseline: str, episodes: int = 5) -> Path:
    out = PRETRAINED / name
    out.mkdir(parents=True, exist_ok=True)
    for f in ("model.zip", NORMALIZATION_FILE, "config.yaml", "summary.json"):
        shutil.copy(run_dir / f, out / f)
    return refresh(name, baseline, episodes)


def convert(run_dir: Path) -> Path:
    """Write ``run_dir/vecnormalize.npz`` from the run's trusted ``vecnormalize.pkl``, check
    that it reads back equal, and delete the pickle."""
    import pickle

    import numpy as np

    pkl = run_dir / "vecnormalize.pkl"
    with open(pkl, "rb") as f:
        old = pickle.load(f)  # trusted by the caller: this runs the file's code
    out = save_normalization(old, run_dir / NORMALIZATION_FILE)
    new = load_normalization(out)
    for a, b in ((old.obs_rms, new.obs_rms), (old.ret_rms, new.ret_rms)):
        if not (np.array_equal(a.mean, b.mean) and np.array_equal(a.var, b.var)
                and a.count == b.count):
            raise RuntimeError(f"{out} does not read back as {pkl}")
    pkl.unlink()
    return out


def refresh(name: str, baseline: str, episodes: int = 5) -> Path:
    """(Re-)write a packed controller's evaluation.json and check.json."""
    out = PRETRAINED / name
    evaluation = {}
    reference: dict[str, Any] = {}  # the baseline runs at the controller's tolerance
    for label, spec in (("controller", str(out)), ("baseline", baseline)):
        make_policy, env_id, env_kwargs, normalizer, lab = load_agent(spec)
        if label == "controller":
            reference = env_kwargs
        else:
            env_kwargs = same_tolerance(env_kwargs, reference)
        metric = get_task(env_id).metric
        res = evaluate_policy(make_policy, env_id, env_kwargs, episodes=episodes,
                              normalizer=normalizer, label=lab, task_metric=metric)
        evaluation[label] = {"agent": spec if label == "baseline" else name,
                             "env_id": env_id, "env_kwargs": env_kwargs,
                             "summary": res.summary(),
                             "episodes": [asdict(e) for e in res.episodes]}
        if metric is not None:  # the task's own measure (height climbed, distance to target)
            evaluation[label]["task_metric"] = {**res.task_metric_summary(), "unit": metric.unit}
    (out / "evaluation.json").write_text(json.dumps(evaluation, indent=1))
    (out / "check.json").write_text(json.dumps(reference_episode(str(out)), indent=1))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m contractile_gym.agents.pretrained_tools")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pack", help="package a run folder as agents/pretrained/NAME")
    p.add_argument("run_dir", type=Path)
    p.add_argument("name")
    p.add_argument("--baseline", required=True, help=BASELINE_HELP)
    p.add_argument("--episodes", type=int, default=5)
    r = sub.add_parser("refresh", help="re-evaluate agents/pretrained/NAME, keep its model")
    r.add_argument("name")
    r.add_argument("--baseline", required=True, help=BASELINE_HELP)
    r.add_argument("--episodes", type=int, default=5)
    c = sub.add_parser("convert", help="rewrite RUN_DIR/vecnormalize.pkl as vecnormalize.npz "
                       "(unpickles it: only for your own files)")
    c.add_argument("run_dir", type=Path)
    args = parser.parse_args(argv)
    if args.command == "convert":
        print(f"wrote {convert(args.run_dir)}; removed {args.run_dir / 'vecnormalize.pkl'}")
    elif args.command == "pack":
        out = pack(args.run_dir, args.name, args.baseline, args.episodes)
        print(f"packed {args.run_dir} as {out}")
    else:
        out = refresh(args.name, args.baseline, args.episodes)
        print(f"re-evaluated {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
