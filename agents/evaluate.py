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
import io
import itertools
import json
import zipfile
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from contractile_gym.agents import baselines

if TYPE_CHECKING:
    from contractile_gym.agents.config import AgentConfig
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.vec_env import VecNormalize

BASELINES_CONFIG = Path(__file__).resolve().parent.parent / "configs" / "agents" / "baselines.yaml"
METRICS = ("episode_return", "distance", "peak_clearance", "mean_speed", "energy",
           "cost_of_transport")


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
                    label: str = "policy") -> EvalResult:
    """Run deterministic episodes of ``make_policy(env.unwrapped)`` and measure them."""
    import gymnasium as gym

    import contractile_gym  # noqa: F401  (registers the environments)

    kwargs = dict(env_kwargs)
    if max_steps is not None:
        kwargs["max_episode_steps"] = max_steps
    env = gym.make(env_id, render_mode="rgb_array" if video else None, **kwargs)
    base = env.unwrapped
    policy = make_policy(base)
    direction = float(base.config.task_values.get("forward_direction", 1.0))
    frames, results = [], []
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
                done = terminated or truncated
                if video and ep == 0:
                    frames.append(env.render())
            distance = direction * (info["x_position"] - x0)
            duration = steps * base.dt
            cot = energy / (base.config.weight * abs(distance)) if distance != 0 else np.inf
            results.append(EpisodeMetrics(total, distance, peak, distance / duration, energy,
                                          cot, steps))
    finally:
        env.close()
    if video:
        from contractile_gym.rendering import write_video

        write_video(frames, video, fps=1.0 / base.dt)
    return EvalResult(label, env_id, results)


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
    kwargs = {k: v for k, v in kwargs.items() if k != "device"}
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
                raise ValueError(f"{model_path}: no policy.pth (not an SB3 PPO model)")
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
                 action_space: Any, source: str | Path = "model") -> ActorCriticPolicy:
    """The config's SB3 policy for these spaces, with ``weights`` loaded (CPU, eval mode)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.utils import FloatSchedule

    unknown = sorted(set(cfg.policy_kwargs) - PLAIN_POLICY_KWARGS)
    if unknown:
        raise ValueError(f"{source}: policy_kwargs.{unknown[0]} is not supported when loading "
                         f"(allowed: {', '.join(sorted(PLAIN_POLICY_KWARGS))})")
    policy_class = PPO.policy_aliases[cfg.policy]
    lr = FloatSchedule(float(cfg.ppo.get("learning_rate", 3e-4)))  # only sizes the optimiser
    policy = policy_class(observation_space, action_space, lr, use_sde=False,
                          **cfg.policy_kwargs)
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
    data and weights (``load_normalization``, ``load_policy_weights``).
    """
    if spec.startswith("baseline:"):
        name = spec.split(":", 1)[1]
        settings = _baseline_settings(name)
        gait = baselines.make_gait(name, settings.get("params"))
        env_kwargs = {**settings.get("env_kwargs", {}), "action_mode": gait.action_mode}
        env = env_id or settings.get("env_id") or baselines.DEFAULT_ENV[name]
        return (lambda e: baselines.OpenLoopPolicy(gait, e)), env, env_kwargs, None, spec
    from contractile_gym.agents.config import load_agent_config

    path = Path(spec)
    run_dir = path if path.is_dir() else path.parent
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
    return ((lambda e: build_policy(weights, cfg, e.observation_space, e.action_space,
                                    model_path)),
            env_id or cfg.env_id, cfg.env_kwargs, normalizer, str(run_dir))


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
    parser.add_argument("agent", help="run folder, model.zip, or baseline:fig9 / baseline:fig8")
    parser.add_argument("--env", help="environment id (default: the run's or the baseline's)")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-steps", type=int, help="episode length (default: registered)")
    parser.add_argument("--video", help="write an MP4 (GIF fallback) of the first episode")
    parser.add_argument("--plot", help="write the learning curve PNG (runs only)")
    parser.add_argument("--json", action="store_true", help="print the metrics as JSON")
    return parser


def run(args: argparse.Namespace) -> int:
    make_policy, env_id, env_kwargs, normalizer, label = load_agent(args.agent, args.env)
    res = evaluate_policy(make_policy, env_id, env_kwargs, args.episodes, args.seed,
                          args.max_steps, normalizer, args.video, label)
    if args.plot:
        if args.agent.startswith("baseline:"):
            raise SystemExit("--plot needs a training run (a baseline has no learning curve)")
        plot_learning_curve(Path(args.agent) if Path(args.agent).is_dir()
                            else Path(args.agent).parent, args.plot)
    if args.json:
        print(json.dumps({"label": label, "env_id": env_id, "summary": res.summary(),
                          "episodes": [asdict(e) for e in res.episodes]}, indent=2))
    else:
        print(res.table())
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(build_parser().parse_args(argv))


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
