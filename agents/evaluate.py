"""Evaluate a trained controller or one of the paper's gaits with the same metrics.

    contractile-gym evaluate RUN_OR_MODEL [--env ID] [--episodes N] [--video out.mp4]
                                          [--plot curve.png] [--json]

RUN_OR_MODEL is a run folder of ``contractile_gym.agents.train``, a ``model.zip`` (also
a checkpoint, ``RUN/checkpoints/*.zip``: the run's config.yaml and vecnormalize.npz are
read from RUN), or ``baseline:NAME``, one of the scripted gaits of
``contractile_gym.agents.baselines.GAITS``: ``fig9-paper`` / ``fig8-paper`` with the
paper's values, ``fig9-tuned`` / ``fig8-tuned`` tuned on the environment, ``climb-shear``
(climb) and ``reach-fig9`` (reach); their parameters are in
``configs/agents/baselines.yaml``, shipped with the package.
Metrics per episode: return; distance crawled (x at the end minus x at the start, in the
task's forward direction); peak clearance (highest distance of the lowest boundary point
from the floor); mean speed (distance / duration); energy spent (the actuator's positive
work, J per unit depth); cost of transport = energy / (weight * |distance|); and the
task's own metric where it has one (``contractile_gym.agents.task_metrics``: height
climbed, final distance to the target, ...).
"""

from __future__ import annotations

import argparse
import io
import itertools
import json
import sys
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from contractile_gym.agents import baselines
from contractile_gym.agents.portable_policy import portable

from contractile_gym import resources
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
from contractile_gym.threads import add_threads_argument, set_threads

if TYPE_CHECKING:
    from contractile_gym.agents.agent_config import AgentConfig
    from contractile_gym.agents.task_metrics import TaskMetric
    from stable_baselines3.common.policies import BasePolicy
    from stable_baselines3.common.vec_env import VecNormalize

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
    task_metric: list[float] | None = None  # per episode, when a task metric was given
    task_metric_name: str = ""  # the name of that metric

    def summary(self) -> dict[str, dict[str, float]]:
        out = {}
        for m in METRICS:
            v = np.array([getattr(e, m) for e in self.episodes], dtype=float)
            out[m] = {"mean": float(v.mean()), "std": float(v.std())}
        return out

    def task_metric_summary(self) -> dict[str, Any] | None:
        """The task's own metric: its name, the value of every episode, mean and std."""
        if self.task_metric is None:
            return None
        v = np.asarray(self.task_metric, dtype=float)
        return {"name": self.task_metric_name, "values": v.tolist(),
                "mean": float(v.mean()) if v.size else None,
                "std": float(v.std()) if v.size else None}

    def table(self) -> str:
        s = self.summary()
        rows = [f"{self.label} on {self.env_id}, {len(self.episodes)} episodes"]
        metric = self.task_metric_summary()
        own = metric["name"] if metric and metric["values"] else None
        for m in METRICS:
            # a task metric that is one of the common ones (crawl's distance, jump's peak
            # clearance) is the same number: mark its row instead of printing it twice
            note = "   (the task's metric)" if m == own else ""
            rows.append(f"  {m:<18} {s[m]['mean']:>12.4g} +- {s[m]['std']:.3g}{note}")
        if own is not None and own not in METRICS:  # the task's own measure (height, ...)
            rows.append(f"  {own:<18} {metric['mean']:>12.4g} +- "
                        f"{metric['std']:.3g}   (the task's metric)")
        return "\n".join(rows)


def evaluate_policy(make_policy: Callable[[Any], Any], env_id: str, env_kwargs: dict[str, Any],
                    episodes: int = 5, seed: int = 0, max_steps: int | None = None,
                    normalizer: Any = None, video: str | Path | None = None,
                    label: str = "policy", frames: list[np.ndarray] | None = None,
                    progress: bool = False,
                    task_metric: TaskMetric | None = None) -> EvalResult:
    """Run deterministic episodes of ``make_policy(env.unwrapped)`` and measure them.

    ``video`` writes the first episode; ``frames`` (a list) collects its frames instead, for
    a caller that writes the video only after reporting the metrics.  ``progress`` shows a
    bar of the steps on stderr.  ``task_metric`` (a task's entry of
    ``contractile_gym.agents.task_metrics``) is measured on every episode too.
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
    direction = float(base.config.task_values.get("forward_direction", 1.0))
    frames = [] if frames is None else frames
    results = []
    metric_values: list[float] = []
    per_episode = max_steps or (env.spec.max_episode_steps if env.spec else None)
    bar = tqdm(total=episodes * per_episode if per_episode else None, desc=label,
               unit="step", file=sys.stderr, disable=not progress, leave=False)
    try:
        for ep in range(episodes):
            obs, info = env.reset(seed=seed + ep)
            # this episode's body (randomize= draws a new mass at each reset)
            weight = base.batch.models[0].mass * base.config.gravity
            if hasattr(policy, "reset"):
                policy.reset()
            x0, total, energy, peak, steps, start = info["x_position"], 0.0, 0.0, 0.0, 0, True
            first_info, infos = info, []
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
                if task_metric is not None:
                    infos.append(info)
                if record and ep == 0:
                    frames.append(env.render())
            if per_episode:  # an episode that ended early: the bar jumps to the next one
                bar.update(max(per_episode - steps, 0))
            distance = direction * (info["x_position"] - x0)
            duration = steps * base.dt
            cot = energy / (weight * abs(distance)) if distance != 0 else np.inf
            results.append(EpisodeMetrics(total, distance, peak, distance / duration, energy,
                                          cot, steps))
            if task_metric is not None:
                metric_values.append(float(task_metric.value(base, first_info, infos)))
    finally:
        bar.close()
        env.close()
    if video:
        from contractile_gym.rendering import write_video

        write_video(frames, video, fps=1.0 / base.dt)
    return EvalResult(label, env_id, results, dt=base.dt,
                      task_metric=metric_values if task_metric is not None else None,
                      task_metric_name=task_metric.name if task_metric is not None else "")


def _baseline_settings(name: str) -> dict[str, Any]:
    from contractile_gym.yaml_reader import read_yaml

    # a missing baselines.yaml is a ResourceError, not the gait's untuned defaults
    return (read_yaml(resources.agent_config("baselines")) or {}).get(name, {}) or {}


def same_tolerance(env_kwargs: dict[str, Any], reference: dict[str, Any]) -> dict[str, Any]:
    """``env_kwargs`` with the integrator tolerance of ``reference`` (if it sets one), so
    that a baseline is measured on the same physics as the controller it is compared to."""
    if "tol" not in reference:
        return dict(env_kwargs)
    return {**env_kwargs, "tol": reference["tol"]}


# The normalisation statistics of a run, as plain arrays (a VecNormalize pickle could run
# code when loaded).
NORMALIZATION_FILE = "vecnormalize.npz"
_NORM_FLOATS = ("obs_count", "ret_mean", "ret_var", "ret_count", "clip_obs", "clip_reward",
                "epsilon", "gamma")
_NORM_KEYS = {"obs_mean", "obs_var", *_NORM_FLOATS, "norm_obs", "norm_reward"}
# policy_kwargs that are plain data (the others name Python classes, which a config
# cannot hold safely)
PLAIN_POLICY_KWARGS = {"net_arch", "log_std_init", "ortho_init", "full_std", "use_expln",
                       "squash_output", "share_features_extractor", "normalize_images"}


def save_normalization(normalizer: VecNormalize, path: str | Path) -> Path:
    """Write a VecNormalize's statistics and settings to ``path`` (.npz, no pickle)."""
    path = Path(path)
    obs, ret = normalizer.obs_rms, normalizer.ret_rms
    if isinstance(obs, dict):
        raise ValueError("dict observation spaces are not supported")
    with open(path, "wb") as f:  # a file object: np.savez would append .npz to a name
        np.savez(f, obs_mean=obs.mean, obs_var=obs.var, obs_count=obs.count,
                 ret_mean=ret.mean, ret_var=ret.var, ret_count=ret.count,
                 clip_obs=normalizer.clip_obs, clip_reward=normalizer.clip_reward,
                 epsilon=normalizer.epsilon, gamma=normalizer.gamma,
                 norm_obs=normalizer.norm_obs, norm_reward=normalizer.norm_reward)
    return path


def load_normalization(path: str | Path) -> VecNormalize:
    """A VecNormalize (without a venv, not training) from ``save_normalization``'s file.

    Read with ``allow_pickle=False``; a file with other entries, shapes or types is refused.
    """
    from gymnasium import spaces
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files}
    except (OSError, ValueError, zipfile.BadZipFile) as err:
        raise ValueError(f"{path}: not a normalisation file ({err})") from err
    if set(arrays) != _NORM_KEYS:
        raise ValueError(f"{path}: unexpected entries {sorted(set(arrays) ^ _NORM_KEYS)}")
    mean, var = arrays["obs_mean"], arrays["obs_var"]
    ok = (mean.dtype.kind == "f" and var.dtype == mean.dtype and mean.ndim == 1
          and var.shape == mean.shape and np.all(np.isfinite(mean)) and np.all(var >= 0)
          and all(arrays[k].shape == () and arrays[k].dtype.kind == "f"
                  and np.isfinite(arrays[k]) for k in _NORM_FLOATS)
          and all(arrays[k].shape == () and arrays[k].dtype.kind == "b"
                  for k in ("norm_obs", "norm_reward")))
    if not ok:
        raise ValueError(f"{path}: malformed normalisation statistics")
    obs_rms, ret_rms = RunningMeanStd(shape=mean.shape), RunningMeanStd(shape=())
    obs_rms.mean, obs_rms.var, obs_rms.count = mean, var, float(arrays["obs_count"])
    ret_rms.mean, ret_rms.var, ret_rms.count = (arrays["ret_mean"], arrays["ret_var"],
                                                float(arrays["ret_count"]))
    normalizer = VecNormalize.__new__(VecNormalize)
    # the state a VecNormalize pickle restores (set_venv() attaches an env if needed)
    normalizer.__setstate__({
        "observation_space": spaces.Box(-np.inf, np.inf, mean.shape, np.float32),
        "norm_obs": bool(arrays["norm_obs"]), "norm_obs_keys": None,
        "norm_reward": bool(arrays["norm_reward"]), "obs_rms": obs_rms, "ret_rms": ret_rms,
        "clip_obs": float(arrays["clip_obs"]), "clip_reward": float(arrays["clip_reward"]),
        "gamma": float(arrays["gamma"]), "epsilon": float(arrays["epsilon"]),
        "training": False, "old_reward": np.array([])})
    return normalizer


def _model_policy_kwargs(data: dict[str, Any], model_path: Path) -> dict[str, Any] | None:
    """The plain policy_kwargs recorded in a model's ``data`` (None: not recorded)."""
    if "policy_kwargs" not in data:
        return None
    kwargs = data["policy_kwargs"]
    if not isinstance(kwargs, dict) or ":serialized:" in kwargs:
        raise ValueError(f"{model_path}: policy_kwargs is a pickled object, which is not "
                         "loaded (only plain JSON is read from a model)")
    # SB3 adds these itself (SAC records use_sde, which the model's data says anyway)
    kwargs = {k: v for k, v in kwargs.items() if k not in ("device", "use_sde")}
    arch = kwargs.get("net_arch")
    if isinstance(arch, list) and arch and isinstance(arch[0], dict):  # as SB3's load does
        kwargs["net_arch"] = arch[0]
    return kwargs


def load_policy_weights(model_path: str | Path, cfg: AgentConfig) -> dict[str, Any]:
    """The policy's state dict from an SB3 ``model.zip``, without unpickling anything.

    Only the archive's JSON ``data`` (its cloudpickled ``:serialized:`` entries are never
    decoded) and ``policy.pth`` (``torch.load(weights_only=True)``) are read; the rest of
    what SB3's ``PPO.load`` takes from the file comes from the run's config and the env.
    A model whose plain data contradicts the config is refused.
    """
    import torch

    model_path = Path(model_path)
    try:
        with zipfile.ZipFile(model_path) as archive:
            names = set(archive.namelist())
            if "policy.pth" not in names:
                raise ValueError(f"{model_path}: no policy.pth (not an SB3 model)")
            data = json.loads(archive.read("data")) if "data" in names else {}
            weights_bytes = archive.read("policy.pth")
    except zipfile.BadZipFile as err:
        raise ValueError(f"{model_path}: not a zip archive") from err
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"{model_path}: its data entry is not JSON ({err})") from err
    if not isinstance(data, dict):
        raise ValueError(f"{model_path}: its data entry is not a JSON object")
    recorded = _model_policy_kwargs(data, model_path)
    if recorded is not None and recorded != cfg.policy_kwargs:
        raise ValueError(f"{model_path}: trained with policy_kwargs {recorded}, but the run's "
                         f"config.yaml says {cfg.policy_kwargs}")
    if data.get("use_sde", False) is not False:
        raise ValueError(f"{model_path}: use_sde policies are not supported")
    try:
        weights = torch.load(io.BytesIO(weights_bytes), map_location="cpu", weights_only=True)
    except Exception as err:  # weights_only refuses anything but tensors and plain data
        raise ValueError(f"{model_path}: policy.pth is not a plain state dict ({err})") from err
    if not (isinstance(weights, dict) and all(isinstance(k, str) and torch.is_tensor(v)
                                              for k, v in weights.items())):
        raise ValueError(f"{model_path}: policy.pth is not a state dict of tensors")
    return weights


def build_policy(weights: dict[str, Any], cfg: AgentConfig, observation_space: Any,
                 action_space: Any, source: str | Path = "model") -> BasePolicy:
    """The config's SB3 policy (its ``algo``'s) for these spaces, with ``weights`` loaded
    (CPU, eval mode)."""
    from contractile_gym.agents.algos import algo_class
    from stable_baselines3.common.utils import FloatSchedule

    unknown = sorted(set(cfg.policy_kwargs) - PLAIN_POLICY_KWARGS)
    if unknown:
        raise ValueError(f"{source}: policy_kwargs.{unknown[0]} is not supported when loading "
                         f"(allowed: {', '.join(sorted(PLAIN_POLICY_KWARGS))})")
    policy_class = algo_class(cfg.algo).policy_aliases[cfg.policy]
    # the learning rate only sizes the optimiser
    lr = FloatSchedule(float(cfg.hyperparams.get("learning_rate", 3e-4)))
    sde = {} if cfg.algo == "td3" else {"use_sde": False}  # TD3's policy has no such switch
    policy = policy_class(observation_space, action_space, lr, **sde, **cfg.policy_kwargs)
    try:
        policy.load_state_dict(weights, strict=True)
    except RuntimeError as err:
        raise ValueError(f"{source}: its weights do not fit a {cfg.policy} with "
                         f"{cfg.policy_kwargs} for observations {observation_space.shape} "
                         f"and actions {action_space.shape}: {err}") from err
    policy.set_training_mode(False)
    return policy


def load_agent(spec: str, env_id: str | None = None
               ) -> tuple[Callable[[Any], Any], str, dict[str, Any], Any, str]:
    """(make_policy, env_id, env_kwargs, normalizer, label) of a run, model or baseline.

    A run's files are read without unpickling: ``vecnormalize.npz`` and the model's JSON
    data and weights (``load_normalization``, ``load_policy_weights``).  A run's policy acts
    through ``portable_policy.portable``: its actions have the same bits on every CPU.
    """
    if spec.startswith("baseline:"):
        name = spec.split(":", 1)[1]
        settings = _baseline_settings(name)
        gait = baselines.make_gait(name, settings.get("params"))
        env_kwargs = {**settings.get("env_kwargs", {}), "action_mode": gait.action_mode}
        env = env_id or settings.get("env_id") or baselines.DEFAULT_ENV[name]
        return (lambda e: baselines.OpenLoopPolicy(gait, e)), env, env_kwargs, None, spec
    from contractile_gym.agents.agent_config import load_agent_config

    path = Path(spec)
    run_dir = path if path.is_dir() else run_folder_of_model(path)
    model_path = path / "model.zip" if path.is_dir() else path
    if not model_path.exists():
        raise FileNotFoundError(f"no model at {model_path}")
    cfg = load_agent_config(run_dir / "config.yaml")
    normalizer = None
    if (run_dir / NORMALIZATION_FILE).exists():
        normalizer = load_normalization(run_dir / NORMALIZATION_FILE)
        normalizer.training = False
        normalizer.norm_reward = False
    elif (run_dir / "vecnormalize.pkl").exists():
        raise ValueError(
            f"{run_dir / 'vecnormalize.pkl'} is a pickle, which can run code when loaded, so "
            f"it is not read. If you trust it, convert it once: python -m "
            f"contractile_gym.agents.pretrained_tools convert {run_dir}")
    elif cfg.normalize is not None and cfg.normalize.get("norm_obs", True):
        raise FileNotFoundError(f"no {NORMALIZATION_FILE} in {run_dir}, but its config.yaml "
                                "normalises observations")
    weights = load_policy_weights(model_path, cfg)
    # the same bits on every CPU where the network allows it (portable_policy.py)
    return ((lambda e: portable(build_policy(weights, cfg, e.observation_space,
                                             e.action_space, model_path))),
            env_id or cfg.env_id, cfg.env_kwargs, normalizer, str(run_dir))


def learning_curve_figure(rows: list[dict[str, str]], title: str = ""):
    """The figure of a run's progress.csv rows: the mean return of the last 100 episodes
    (SB3's ``rollout/ep_rew_mean``) against timesteps, or a message while no episode
    has finished."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import EngFormatter, MaxNLocator

    pts = [(float(r["time/total_timesteps"]), float(r["rollout/ep_rew_mean"]))
           for r in rows if r.get("rollout/ep_rew_mean") not in (None, "")]
    fig = Figure(figsize=(5, 3.2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    if pts:
        ax.plot(*zip(*pts, strict=True), marker=".", lw=1.0)
    else:
        steps = max((float(r.get("time/total_timesteps") or 0) for r in rows), default=0.0)
        ax.text(0.5, 0.5, f"no episode has finished yet\n({steps:,.0f} timesteps trained)",
                ha="center", va="center", transform=ax.transAxes, fontsize=9, color="0.3")
    ax.xaxis.set_major_formatter(EngFormatter())  # 1M, not 1000000: labels stay apart
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel("timesteps")
    ax.set_ylabel("mean return (last 100 episodes)")
    ax.set_title(title, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_learning_curve(run_dir: str | Path, out: str | Path) -> Path:
    """Write the learning curve of a run (see :func:`learning_curve_figure`)."""
    import csv

    with open(Path(run_dir) / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    fig = learning_curve_figure(rows, Path(run_dir).name)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    parser = parser or argparse.ArgumentParser(prog="python -m contractile_gym.agents.evaluate",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("agent", metavar="AGENT",
                        help="a run folder of 'contractile-gym train', its model.zip (or a "
                        "checkpoint .zip), or baseline:NAME, NAME one of "
                        + ", ".join(baselines.GAITS))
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


def run_folder_of_model(model: Path) -> Path:
    """The run folder of a model file: its own folder, or for a checkpoint
    (``RUN/checkpoints/NAME.zip``, see ``agents/train.py``) the run folder above, which
    holds the config.yaml and vecnormalize.npz."""
    folder = model.parent
    if (folder.name == "checkpoints" and not (folder / "config.yaml").is_file()
            and (folder.parent / "config.yaml").is_file()):
        return folder.parent
    return folder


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
    from contractile_gym.agents.task_metrics import env_task_metric

    res = evaluate_policy(make_policy, env_id, env_kwargs, args.episodes, args.seed,
                          args.max_steps, normalizer, None, label, frames=frames,
                          progress=progress_enabled(args.no_progress),
                          task_metric=env_task_metric(env_id))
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
    """``contractile-gym evaluate ...`` (the same checks and one-line errors)."""
    from contractile_gym.cli import main as cli_main

    return cli_main(["evaluate", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    raise SystemExit(main())


def tune(name: str, env_id: str, grid: dict[str, list[Any]], score: str, episodes: int = 1,
         env_kwargs: dict[str, Any] | None = None, max_steps: int | None = None,
         seed: int = 0) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Grid search of a gait's parameters; returns (best parameters, every result)."""
    base = baselines.make_gait(name)
    results = []
    for values in itertools.product(*grid.values()):
        params = dict(zip(grid, values, strict=True))
        gait = replace(base, **params)
        res = evaluate_policy(lambda env, g=gait: baselines.OpenLoopPolicy(g, env), env_id,
                              {**(env_kwargs or {}), "action_mode": gait.action_mode},
                              episodes=episodes, max_steps=max_steps, seed=seed)
        results.append({"params": params, **res.summary()})
    best = max(results, key=lambda r: r[score]["mean"])
    return best["params"], results
