"""Evaluate a trained controller or one of the paper's gaits with the same metrics.

    contractile-gym evaluate RUN_OR_MODEL [--env ID] [--episodes N] [--video out.mp4]
                                          [--plot curve.png] [--json]

RUN_OR_MODEL is a run folder of ``contractile_gym.agents.train``, a ``model.zip``, or
``baseline:fig9`` / ``baseline:fig8`` (parameters from ``configs/agents/baselines.yaml``
when present).
Metrics per episode: return; distance crawled (x at the end minus x at the start, in the
task's forward direction); peak clearance (highest distance of the lowest boundary point
from the floor); mean speed (distance / duration); energy spent (the actuator's positive
work, J per unit depth); cost of transport = energy / (weight * |distance|).
"""

from __future__ import annotations

import argparse
import json
import pickle
import sys
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from contractile_gym.agents import baselines

from contractile_gym.cli_args import (
    PROG,
    UsageError,
    check_output_file,
    nonnegative_int,
    path_arg,
    positive_int,
    progress_enabled,
)
from contractile_gym.threads import add_threads_argument, set_threads

BASELINES_CONFIG = Path(__file__).resolve().parent.parent / "configs" / "agents" / "baselines.yaml"
METRICS = ("episode_return", "distance", "peak_clearance", "mean_speed", "energy",
           "cost_of_transport")
VIDEO_SUFFIXES = (".mp4", ".gif")


@dataclass
class EpisodeMetrics:
    episode_return: float
    distance: float
    peak_clearance: float
    mean_speed: float
    energy: float
    cost_of_transport: float
    steps: int


@dataclass
class EvalResult:
    label: str
    env_id: str
    episodes: list[EpisodeMetrics]
    dt: float | None = None  # the control interval (s): the video's frame time

    def summary(self) -> dict[str, dict[str, float]]:
        out = {}
        for m in METRICS:
            v = np.array([getattr(e, m) for e in self.episodes], dtype=float)
            out[m] = {"mean": float(v.mean()), "std": float(v.std())}
        return out

    def table(self) -> str:
        s = self.summary()
        rows = [f"{self.label} on {self.env_id}, {len(self.episodes)} episodes"]
        for m in METRICS:
            rows.append(f"  {m:<18} {s[m]['mean']:>12.4g} +- {s[m]['std']:.3g}")
        return "\n".join(rows)


def evaluate_policy(make_policy: Callable[[Any], Any], env_id: str, env_kwargs: dict[str, Any],
                    episodes: int = 5, seed: int = 0, max_steps: int | None = None,
                    normalizer: Any = None, video: str | Path | None = None,
                    label: str = "policy", frames: list[np.ndarray] | None = None,
                    progress: bool = False) -> EvalResult:
    """Run deterministic episodes of ``make_policy(env.unwrapped)`` and measure them.

    ``video`` writes the first episode; ``frames`` (a list) collects its frames instead, for
    a caller that writes the video only after reporting the metrics.  ``progress`` shows a
    bar of the steps on stderr.
    """
    import gymnasium as gym
    from tqdm import tqdm

    import contractile_gym  # noqa: F401  (registers the environments)

    kwargs = dict(env_kwargs)
    if max_steps is not None:
        kwargs["max_episode_steps"] = max_steps
    record = video is not None or frames is not None
    env = gym.make(env_id, render_mode="rgb_array" if record else None, **kwargs)
    base = env.unwrapped
    policy = make_policy(base)
    direction = float(getattr(base.config, "forward_direction", None) or 1.0)
    frames = [] if frames is None else frames
    results = []
    per_episode = max_steps or (env.spec.max_episode_steps if env.spec else None)
    bar = tqdm(total=episodes * per_episode if per_episode else None, desc=label,
               unit="step", file=sys.stderr, disable=not progress, leave=False)
    try:
        for ep in range(episodes):
            obs, info = env.reset(seed=seed + ep)
            if hasattr(policy, "reset"):
                policy.reset()
            x0, total, energy, peak, steps, start = info["x_position"], 0.0, 0.0, 0.0, 0, True
            done = False
            while not done:
                o = normalizer.normalize_obs(obs) if normalizer is not None else obs
                action, _ = policy.predict(o, deterministic=True,
                                           episode_start=np.array([start]))
                start = False
                obs, reward, terminated, truncated, info = env.step(action)
                total += float(reward)
                energy += max(info["power"], 0.0) * base.dt
                peak = max(peak, info["clearance"])
                steps += 1
                bar.update()
                done = terminated or truncated
                if record and ep == 0:
                    frames.append(env.render())
            if per_episode:  # an episode that ended early: the bar jumps to the next one
                bar.update(max(per_episode - steps, 0))
            distance = direction * (info["x_position"] - x0)
            duration = steps * base.dt
            cot = energy / (base.config.weight * abs(distance)) if distance != 0 else np.inf
            results.append(EpisodeMetrics(total, distance, peak, distance / duration, energy,
                                          cot, steps))
    finally:
        bar.close()
        env.close()
    if video:
        from contractile_gym.rendering import write_video

        write_video(frames, video, fps=1.0 / base.dt)
    return EvalResult(label, env_id, results, dt=base.dt)


def _baseline_settings(name: str) -> dict[str, Any]:
    if not BASELINES_CONFIG.exists():
        return {}
    from contractile_gym.config import read_yaml

    return (read_yaml(BASELINES_CONFIG) or {}).get(name, {}) or {}


def same_tolerance(env_kwargs: dict[str, Any], reference: dict[str, Any]) -> dict[str, Any]:
    """``env_kwargs`` with the integrator tolerance of ``reference`` (if it sets one), so
    that a baseline is measured on the same physics as the controller it is compared to."""
    if "tol" not in reference:
        return dict(env_kwargs)
    return {**env_kwargs, "tol": reference["tol"]}


def load_agent(spec: str, env_id: str | None = None
               ) -> tuple[Callable[[Any], Any], str, dict[str, Any], Any, str]:
    """(make_policy, env_id, env_kwargs, normalizer, label) of a run, model or baseline."""
    if spec.startswith("baseline:"):
        name = spec.split(":", 1)[1]
        settings = _baseline_settings(name)
        gait = baselines.make_gait(name, settings.get("params"))
        env_kwargs = {**settings.get("env_kwargs", {}), "action_mode": gait.action_mode}
        env = env_id or settings.get("env_id") or baselines.DEFAULT_ENV[name]
        return (lambda e: baselines.OpenLoopPolicy(gait, e)), env, env_kwargs, None, spec
    from contractile_gym.agents.config import load_agent_config
    from stable_baselines3 import PPO

    path = Path(spec)
    run_dir = path if path.is_dir() else path.parent
    model_path = path / "model.zip" if path.is_dir() else path
    if not model_path.exists():
        raise FileNotFoundError(f"no model at {model_path}")
    cfg = load_agent_config(run_dir / "config.yaml")
    normalizer = None
    if (run_dir / "vecnormalize.pkl").exists():
        with open(run_dir / "vecnormalize.pkl", "rb") as f:
            normalizer = pickle.load(f)
        normalizer.training = False
        normalizer.norm_reward = False
    model = PPO.load(model_path, device="cpu")
    return (lambda e: model), env_id or cfg.env_id, cfg.env_kwargs, normalizer, str(run_dir)


def plot_learning_curve(run_dir: str | Path, out: str | Path) -> Path:
    """Mean episode return against timesteps, from the run's progress.csv."""
    import csv

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = list(csv.DictReader(open(Path(run_dir) / "progress.csv")))
    pts = [(float(r["time/total_timesteps"]), float(r["rollout/ep_rew_mean"]))
           for r in rows if r.get("rollout/ep_rew_mean") not in (None, "")]
    fig = Figure(figsize=(5, 3.2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    if pts:
        ax.plot(*zip(*pts, strict=True), marker=".")
    ax.set_xlabel("timesteps")
    ax.set_ylabel("mean episode return")
    ax.set_title(Path(run_dir).name, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.evaluate",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("agent", metavar="AGENT",
                        help="a run folder of 'contractile-gym train', its model.zip, or "
                        "baseline:fig9 / baseline:fig8")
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
    import gymnasium as gym

    import contractile_gym  # noqa: F401  (registers the environments)

    return sorted(i for i in gym.registry if i.startswith("Contractile"))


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


def plan_evaluation(args: argparse.Namespace) -> EvaluationPlan:
    """Check every argument before any episode runs; UsageError names the culprit."""
    from contractile_gym.agents.config import check_env_kwargs, load_agent_config

    spec = args.agent
    video = check_output_file("--video", args.video, VIDEO_SUFFIXES) if args.video else None
    plot = check_output_file("--plot", args.plot, _plot_suffixes()) if args.plot else None
    known = _known_env_ids()
    if args.env is not None and args.env not in known:
        raise UsageError(f"--env {args.env!r} is not a contractile_gym environment (choose "
                         f"from {', '.join(known)})")
    if spec.startswith("baseline:"):
        name = spec.split(":", 1)[1]
        if name not in baselines.GAITS:
            raise UsageError(f"unknown baseline {spec!r} (the baselines are "
                             f"{', '.join('baseline:' + n for n in baselines.GAITS)})")
        if plot is not None:
            raise UsageError(f"--plot needs a training run's learning curve; {spec} has none")
        own = _baseline_settings(name).get("env_id") or baselines.DEFAULT_ENV[name]
        if args.env not in (None, own) and not args.allow_other_env:
            raise UsageError(f"--env {args.env}: {spec} is the gait of {own}; pass "
                             "--allow-other-env to run it on another task anyway")
        return EvaluationPlan(None, args.env, video, plot)
    path = Path(spec)
    what = "pass a run folder of 'contractile-gym train', its model.zip, or baseline:fig9"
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
        run_dir = path.parent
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


def run(args: argparse.Namespace) -> int:
    plan = plan_evaluation(args)
    set_threads(args.threads)
    make_policy, env_id, env_kwargs, normalizer, label = load_agent(args.agent, plan.env_id)
    frames: list[np.ndarray] | None = [] if plan.video is not None else None
    res = evaluate_policy(make_policy, env_id, env_kwargs, args.episodes, args.seed,
                          args.max_steps, normalizer, None, label, frames=frames,
                          progress=progress_enabled(args.no_progress))
    # the metrics come first: an optional output that fails afterwards cannot hide them
    if args.json:
        print(json.dumps({"label": label, "env_id": env_id, "summary": res.summary(),
                          "episodes": [asdict(e) for e in res.episodes]}, indent=2))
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
    """``contractile-gym evaluate ...`` (the same checks and one-line errors)."""
    from contractile_gym.cli import main as cli_main

    return cli_main(["evaluate", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())
