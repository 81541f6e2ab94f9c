"""``contractile-gym evaluate``: a trained controller or a task's scripted gait, measured
with the same metrics (:mod:`~contractile_gym.agents.episodes`).

    contractile-gym evaluate RUN_OR_MODEL [--env ID] [--episodes N] [--video out.mp4]
                                          [--plot curve.png] [--json]

RUN_OR_MODEL is a run folder of ``contractile_gym.agents.train``, a ``model.zip`` (also
a checkpoint, ``RUN/checkpoints/*.zip``: the run's config.yaml and vecnormalize.npz are
read from RUN), or ``baseline:NAME``, one of the scripted gaits every task declares
(``Task.baselines``: ``fig9-paper`` / ``fig8-paper`` with the paper's values,
``fig9-tuned`` / ``fig8-tuned`` tuned on the environment, ...; ``contractile-gym evaluate
--help`` lists those registered).  The metrics per episode are those of
:mod:`~contractile_gym.agents.episodes`, with the task's own metric.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from contractile_gym.agents import baselines
from contractile_gym.agents.curves import plot_learning_curve
from contractile_gym.agents.episodes import evaluate_policy
from contractile_gym.agents.loading import load_agent, run_folder_of_model

from contractile_gym.cli_args import (
    PROG,
    UsageError,
    check_existing_folder,
    check_output_file,
    check_writable,
    nonnegative_int,
    path_arg,
    positive_float,
    positive_int,
    progress_enabled,
)
from contractile_gym.commands import add_parser
from contractile_gym.envs.registry import get_task
from contractile_gym.threads import add_threads_argument, set_threads

VIDEO_SUFFIXES = (".mp4", ".gif")
HELP = "evaluate a run, a model or a task's scripted gait (baseline:fig9-tuned, ...)"
DESCRIPTION = ("Deterministic episodes with distance, peak clearance, speed, energy, cost of "
               "transport and the task's own metric; optional video and learning curve.")


def add_subcommand(subparsers: argparse._SubParsersAction) -> None:
    """Register ``contractile-gym evaluate``."""
    add_parser(subparsers, "evaluate", HELP, DESCRIPTION, build_parser, run)


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.evaluate",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("agent", metavar="AGENT",
                        help="a run folder of 'contractile-gym train', its model.zip (or a "
                        "checkpoint .zip), or baseline:NAME, NAME one of "
                        + ", ".join(baselines.baseline_names()))
    parser.add_argument("--env", metavar="ID",
                        help="environment id (default: the one the run was trained on, or "
                        "the baseline's)")
    parser.add_argument("--allow-other-env", action="store_true",
                        help="evaluate on an --env other than the agent's own (observation "
                        "and action spaces must still match)")
    parser.add_argument("--episodes", type=positive_int, default=5, metavar="N",
                        help="number of deterministic episodes")
    parser.add_argument("--seed", type=nonnegative_int, default=0,
                        help="seed of the first episode (episode i uses seed + i)")
    parser.add_argument("--max-steps", type=positive_int, metavar="N",
                        help="episode length in steps (default: the environment's)")
    parser.add_argument("--tol", type=positive_float, metavar="TOL",
                        help="the integrator's tolerance (default: the agent's own); a "
                        "second, tighter one shows whether a score depends on it")
    parser.add_argument("--video", metavar="FILE.mp4", type=path_arg,
                        help="write the first episode as MP4 (or .gif; a GIF where no MP4 "
                        "encoder is present)")
    parser.add_argument("--plot", metavar="FILE.png", type=path_arg,
                        help="write the learning curve (runs with a progress.csv only)")
    parser.add_argument("--json", action="store_true",
                        help="print the metrics as JSON (only JSON on stdout)")
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar (there is none either when stderr is not a "
                        "terminal)")
    return parser


@dataclass(frozen=True)
class EvaluationPlan:
    """What ``evaluate`` will do, every argument checked (see :func:`plan_evaluation`)."""

    run_dir: Path | None  # None for a baseline
    env_id: str | None  # None: the agent's own
    video: Path | None
    plot: Path | None


def _plot_suffixes() -> list[str]:
    from matplotlib.backend_bases import FigureCanvasBase

    return [f".{s}" for s in FigureCanvasBase.get_supported_filetypes()]


def _known_env_ids() -> list[str]:
    from contractile_gym.envs.registry import TASKS, register_builtin_tasks

    register_builtin_tasks()
    return sorted(TASKS)


def _check_spaces(own_id: str, other_id: str, env_kwargs: dict[str, Any]) -> None:
    """A policy can only act on an environment with its observation and action spaces."""
    import gymnasium as gym

    envs = []
    try:
        for env_id in (own_id, other_id):
            try:
                envs.append(gym.make(env_id, **env_kwargs))
            except (TypeError, ValueError) as err:
                raise UsageError(f"--env {other_id}: the agent's env_kwargs do not suit it: "
                                 f"{err}") from None
        for space in ("observation_space", "action_space"):
            own, other = (getattr(e, space) for e in envs)
            if own != other:
                raise UsageError(f"--env {other_id}: its {space} {other} differs from the "
                                 f"agent's ({own_id}: {own}); the agent cannot act on it")
    finally:
        for e in envs:
            e.close()


def _output_file(option: str, path: str, suffixes: Sequence[str]) -> Path:
    """An output written after the episodes: checked, in an existing folder (a folder
    that is not there is most likely a typo), and writable, all before any episode."""
    out = check_output_file(option, path, suffixes)
    check_existing_folder(option, out)
    check_writable(option, out)
    return out


def plan_evaluation(args: argparse.Namespace) -> EvaluationPlan:
    """Check every argument before any episode runs; UsageError names the culprit."""
    from contractile_gym.agents.agent_config import check_env_kwargs, load_agent_config

    spec = args.agent
    video = _output_file("--video", args.video, VIDEO_SUFFIXES) if args.video else None
    plot = _output_file("--plot", args.plot, _plot_suffixes()) if args.plot else None
    known = _known_env_ids()
    if args.env is not None and args.env not in known:
        raise UsageError(f"--env {args.env!r} is not a contractile_gym environment (choose "
                         f"from {', '.join(known)})")
    if spec.startswith("baseline:"):
        name = spec.split(":", 1)[1]
        if name in ("fig9", "fig8"):  # two gaits of that name: the paper's and the tuned one
            raise UsageError(f"{spec!r} names two gaits: baseline:{name}-paper (the paper's "
                             f"values) or baseline:{name}-tuned (tuned on the environment)")
        names = baselines.baseline_names()
        if name not in names:
            raise UsageError(f"unknown baseline {spec!r} (the baselines are "
                             f"{', '.join('baseline:' + n for n in names)})")
        if plot is not None:
            raise UsageError(f"--plot needs a training run's learning curve; {spec} has none")
        own = baselines.find_baseline(name)[0].env_id
        if args.env not in (None, own) and not args.allow_other_env:
            raise UsageError(f"--env {args.env}: {spec} is the gait of {own}; pass "
                             "--allow-other-env to run it on another task anyway")
        return EvaluationPlan(None, args.env, video, plot)
    path = Path(spec)
    what = "pass a run folder of 'contractile-gym train', its model.zip, or baseline:fig9-tuned"
    if not path.exists():
        raise UsageError(f"AGENT {spec!r}: no such run folder or model file ({what})")
    if path.name == "config.yaml" and (path.parent / "model.zip").is_file():
        raise UsageError(f"AGENT {spec!r} is the config of a run: pass the run folder "
                         f"{str(path.parent)!r} instead")
    if path.is_file() and path.suffix.lower() in (".yaml", ".yml"):
        raise UsageError(f"AGENT {spec!r} is an agent config, not a trained run: train it "
                         f"first ('contractile-gym train {spec} --out runs/NAME') and pass "
                         "the run folder runs/NAME")
    if path.is_dir():
        run_dir = path
        if not (path / "model.zip").is_file():
            raise UsageError(f"AGENT {spec!r}: the folder has no model.zip ({what})")
    elif path.suffix.lower() == ".zip":
        run_dir = run_folder_of_model(path)
    else:
        raise UsageError(f"AGENT {spec!r} is neither a run folder nor a model .zip ({what})")
    if not (run_dir / "config.yaml").is_file():
        raise UsageError(f"AGENT {spec!r}: no config.yaml in {str(run_dir)!r} (the run's "
                         "environment is read from it)")
    cfg = load_agent_config(run_dir / "config.yaml")
    check_env_kwargs(cfg.env_id, cfg.env_kwargs, run_dir / "config.yaml")
    if plot is not None and not (run_dir / "progress.csv").is_file():
        raise UsageError(f"--plot: {str(run_dir)!r} has no progress.csv, so there is no "
                         "learning curve to plot (a packed controller keeps none); drop --plot")
    if args.env not in (None, cfg.env_id):
        if not args.allow_other_env:
            raise UsageError(f"--env {args.env}: the run was trained on {cfg.env_id}; pass "
                             "--allow-other-env to evaluate it on another task anyway")
        _check_spaces(cfg.env_id, args.env, cfg.env_kwargs)
    return EvaluationPlan(run_dir, args.env, video, plot)


def _report_failure(option: str, path: Path, err: Exception) -> None:
    print(f"{PROG} evaluate: error: {option}: could not write {str(path)!r}: "
          f"{type(err).__name__}: {err}", file=sys.stderr)


def _refusing_policy(make_policy: Callable[[Any], Any], spec: str) -> Callable[[Any], Any]:
    """``make_policy`` with its refusals (weights that do not fit the env's spaces, ...)
    as a UsageError: the policy is built only once the first env exists."""

    def make(env: Any) -> Any:
        try:
            return make_policy(env)
        except ValueError as err:
            raise UsageError(f"AGENT {spec!r}: {err}") from None

    return make


def run(args: argparse.Namespace) -> int:
    plan = plan_evaluation(args)
    set_threads(args.threads)
    try:
        make_policy, env_id, env_kwargs, normalizer, label = load_agent(args.agent, plan.env_id)
    except (ValueError, FileNotFoundError) as err:  # a refused run: its message says why
        raise UsageError(f"AGENT {args.agent!r}: {err}") from None
    make_policy = _refusing_policy(make_policy, args.agent)
    if args.tol is not None:
        from contractile_gym.agents.agent_config import check_env_kwargs

        env_kwargs = {**env_kwargs, "tol": args.tol}
        try:
            check_env_kwargs(env_id, env_kwargs, "--tol")
        except ValueError as err:
            raise UsageError(str(err)) from None
    frames: list[np.ndarray] | None = [] if plan.video is not None else None
    res = evaluate_policy(make_policy, env_id, env_kwargs, args.episodes, args.seed,
                          args.max_steps, normalizer, None, label, frames=frames,
                          progress=progress_enabled(args.no_progress),
                          task_metric=get_task(env_id).metric)
    # the metrics come first: an optional output that fails afterwards cannot hide them
    if args.json:
        doc = {"label": label, "env_id": env_id, "summary": res.summary(),
               "episodes": [asdict(e) for e in res.episodes]}
        if res.task_metric is not None:
            doc["task_metric"] = res.task_metric_summary()
        print(json.dumps(doc, indent=2))
    else:
        print(res.table())
    sys.stdout.flush()
    notes = sys.stderr if args.json else sys.stdout  # stdout stays pure JSON
    code = 0
    if plan.video is not None:
        from contractile_gym.rendering import write_video

        try:
            written = write_video(frames, plan.video, fps=1.0 / res.dt)
            print(f"video saved to {written}", file=notes)
        except Exception as err:  # reported; the metrics are already out
            _report_failure("--video", plan.video, err)
            code = 1
    if plan.plot is not None:
        try:
            written = plot_learning_curve(plan.run_dir, plan.plot)
            print(f"learning curve saved to {written}", file=notes)
        except Exception as err:  # reported; the metrics are already out
            _report_failure("--plot", plan.plot, err)
            code = 1
    return code


def main(argv: list[str] | None = None) -> int:
    """``python -m contractile_gym.agents.evaluate ...``: ``contractile-gym evaluate``."""
    from contractile_gym.commands import run_subcommand

    return run_subcommand(add_subcommand, sys.argv[1:] if argv is None else argv)


if __name__ == "__main__":
    raise SystemExit(main())
