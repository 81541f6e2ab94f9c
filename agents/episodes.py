"""The episode loop: deterministic episodes of a policy, measured the same way for
evaluation, the benchmark, the score table and the tuning of gaits.

Metrics per episode: return; distance crawled (x at the end minus x at the start, in the
task's forward direction); peak clearance (highest distance of the lowest boundary point
from the floor); mean speed (distance / duration); energy spent (the actuator's positive
work, J per unit depth); cost of transport = energy / (weight * |distance|); and the
task's own metric where it has one (``Task.metric``: height climbed, final distance to
the target, ...).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from contractile_gym.envs.task import TaskMetric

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
    bar of the steps on stderr.  ``task_metric`` (a task's ``Task.metric``) is measured on
    every episode too.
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
