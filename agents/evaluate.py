"""Evaluate a trained controller or one of the paper's gaits with the same metrics.

    contractile-gym evaluate RUN_OR_MODEL [--env ID] [--episodes N] [--video out.mp4]
                                          [--plot curve.png] [--json]

RUN_OR_MODEL is a run folder of ``contractile_gym.agents.train``, a ``model.zip``, or
``baseline:fig9`` / ``baseline:fig8`` (parameters from ``configs/agents/baselines.yaml``,
shipped with the package).
Metrics per episode: return; distance crawled (x at the end minus x at the start, in the
task's forward direction); peak clearance (highest distance of the lowest boundary point
from the floor); mean speed (distance / duration); energy spent (the actuator's positive
work, J per unit depth); cost of transport = energy / (weight * |distance|).
"""

from __future__ import annotations

import argparse
import json
import pickle
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from contractile_gym.agents import baselines

from contractile_gym import resources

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
    direction = float(getattr(base.config, "forward_direction", None) or 1.0)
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
    from contractile_gym.config import read_yaml

    # a missing baselines.yaml is a ResourceError, not the gait's untuned defaults
    return (read_yaml(resources.agent_config("baselines")) or {}).get(name, {}) or {}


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
