"""ContractileCrawl-v0: a soft contractile disk learns to crawl along a horizontal floor.

Crawl as far as possible along ``forward_direction`` (+x by default).

A soft, incompressible, viscoelastic disk (diameter 1 m; ``shape="square"`` for a
square) rests on a horizontal floor through the paper's contact fields (repulsion
``d^-8`` calibrated so a flat face rests at ``d0`` = 2 mm, viscous friction ``d^-6``).
It moves only by changing its relaxed shape ``G`` (isochoric, ``det G = 1``); the
floor's friction turns the shape change into locomotion (the paper's Fig. 9 gait
rolls/crawls about 0.1 m/s).  One step is ``dt = frame_dt * frame_skip`` = 0.02 s.

## Action space  ``Box(-1, 1, (3,), float32)`` (contraction) / ``(2,)`` (couple)

Out-of-range entries are clipped to [-1, 1]; NaN or inf raises ``ValueError``.

| mode | action | drive held over the step |
|---|---|---|
| ``"contraction"`` (default) | ``(a0, a1, a2)`` | rate ``X = dG/dt G^-1 =`` |
|  |  | ``max_rate [[a0, a1], [a2, -a0]]`` (1/s); ``G(t) = exp((t - t_k) X) G(t_k)`` |
| ``"couple"`` | ``(a0, a1)`` | couple ``Q = max_couple [[a0, a1], [a1, -a0]]`` (Pa); |
|  |  | ``G`` follows eq. (24) |

In both modes the action's rate is scaled down (direction kept, factor in
``info["drive_scale"]``) when ``G`` would otherwise end the step with a principal
stretch outside ``[1/stretch_limit, stretch_limit]`` = [1/1.3, 1.3].

## Observation space  ``Box(16,)`` float32 (17 with the x position)

| index | observation | unit |
|---|---|---|
| (0) | x of the barycenter (``exclude_current_positions_from_observation=False``) | m |
| 0 | y of the barycenter (height above the floor) | m |
| 1-4 | deformation gradient ``P`` (P11, P12, P21, P22; ``det P = 1``) | - |
| 5-8 | its rate ``dP/dt`` | 1/s |
| 9-12 | relaxed shape ``G`` (G11, G12, G21, G22; ``det G = 1``) | - |
| 13-14 | barycenter velocity (vx, vy) | m/s |
| 15 | nearest distance of the boundary to the floor | m |

With the x position every index shifts by one.  Bounds are finite (|x| <= 1e4,
|y|, distance <= 1e3, |P|, |G| <= 100, |dP/dt| <= 1e4, |v| <= 1e3); values beyond
them are clipped (never reached in practice).

## Reward

``reward = forward_reward_weight * direction * (x(t+dt) - x(t)) / dt
- ctrl_cost_weight * max(power, 0) / (m |g|)`` where ``power`` is the actuator's mean
power over the step, ``vol Q . dG/dt G^-1`` (W per m depth, from the integrated
work), divided by the body's weight so that the cost is a speed like the forward
term (``power_cost="absolute"`` uses ``|power|``).  Defaults: forward weight 1,
ctrl weight 0.02 (contraction) / 1e-4 (couple, whose power includes the large
``mu_v |X|^2`` dissipation).

## Episode

Starts at rest on the floor (a settled state) with uniform noise of half-width
``reset_noise_scale`` (0.01) on the angle, shear and rates.  No termination;
truncation at 1000 steps (20 s) through ``gym.make``, or when the integrator fails
(``info["integration_failed"]``; the state then stays at its last good value).

``info``: ``x_position``, ``y_position``, ``x_velocity``, ``y_velocity``,
``clearance``, ``power``, ``energy``, ``reward_forward``, ``reward_ctrl``,
``drive_scale``, ``time``, ``integration_failed``, ``integrator_status``.

## Keywords

The task's own: ``forward_reward_weight`` (1.0), ``forward_direction`` (+1 or -1).
The body, contact and control keywords shared by every task (size, density, c1, mu,
mu_v, d0, nu_r, nu_f, beta_f_at_d0, nu_d, beta_d_at_d0, ``body=`` a run config,
frame_dt, frame_skip, max_rate, max_couple, stretch_limit, tol, ...) and their
defaults are in ``docs/envs.md`` and :class:`~contractile_gym.envs.env_config.EnvConfig`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from contractile_gym import checks, paper
from contractile_gym.envs.registry import register_task
from contractile_gym.envs.task import (
    Infos,
    ScriptedBaseline,
    Task,
    TaskDoc,
    TaskKeyword,
    TaskMetric,
)

FORWARD_WEIGHT, DIRECTION = 0, 1  # the reward's params row
R_FORWARD = 0  # the task's terms


@njit(cache=True, error_model="numpy")
def crawl_reward(step, active, params, task_state, task_terms, obs, terminated):
    """forward_reward_weight * direction * x_velocity - control cost."""
    for b in range(step.shape[0]):
        if not active[b]:
            continue
        s = step[b]
        r_fwd = params[FORWARD_WEIGHT] * params[DIRECTION] * s.x_velocity
        if not math.isfinite(r_fwd):
            r_fwd = 0.0
        task_terms[b, R_FORWARD] = r_fwd
        s.reward = r_fwd + s.reward_ctrl


def _direction(value: Any, name: str) -> float:
    v = checks.number(value, name)
    if v not in (1.0, -1.0):
        raise checks.ParameterError(f"{name} must be +1 or -1, got {value!r}")
    return v


def distance_crawled(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    """The distance crawled along the task's forward direction (+1 or -1 along x)."""
    direction = float(env.config.task_values.get("forward_direction", 1.0))
    return direction * (float(infos[-1]["x_position"]) - float(first["x_position"]))


@dataclass(frozen=True)
class Fig9Gait(paper.Fig9Gait):
    """Fig. 9's rotating contraction as a policy (contraction mode); ``mirror`` (the
    default here) crawls towards +x, the direction the crawl task rewards."""

    mirror: bool = True
    action_mode: str = field(default="contraction", init=False)

    def action(self, step: int, env: Any, observation: Any = None) -> np.ndarray:
        x = self.rate(step, env.dt)
        return np.clip(np.array([x[0, 0], x[0, 1], x[1, 0]]) / env.config.max_rate, -1, 1)


# Fig. 9's gait twice: with the paper's values (period 1.15 s, gamma0 1.2, spin 0.87 pi /
# period) and tuned on the environment by contractile_gym.agents.tune over three successive
# grids (2 episodes each, scored by mean distance), 69 gaits in all:
#   period {0.6, 0.8, 1.15, 1.6} x gamma0 {1.1, 1.2, 1.28} x spin_ratio {0.5, 0.87, 1.3},
#   then period {1.15, 1.6, 2.2} x gamma0 {1.2, 1.28} x spin_ratio {0.2, 0.35, 0.5},
#   then period {0.9, 1.15, 1.4} x gamma0 1.28 x spin_ratio {0.05 .. 0.25}.
# Best: period 1.15 s (the paper's), gamma0 1.28 (near the env's stretch bound 1.3),
# spin 0.2 pi / T; the paper's own (1.2, 0.87) crawls about 4x less far.
FIG9_TUNED = {"period": 1.15, "gamma0": 1.28, "spin_ratio": 0.2, "mirror": True}

CRAWL = Task(
    name="crawl",
    env_id="ContractileCrawl-v0",
    max_episode_steps=1000,  # 20 s: several periods of the slowest gaits
    default_action_mode="contraction",  # the paper's crawling drive (Fig. 9)
    reward=crawl_reward,
    term_names=("reward_forward",),
    keywords={
        "forward_reward_weight": TaskKeyword(1.0, "the reward is the forward speed (m/s)"),
        "forward_direction": TaskKeyword(1.0, "+1 rewards crawling to +x, -1 to -x",
                                         _direction),
    },
    # from the learning benchmark (docs/benchmark.md, agents/benchmark.py:
    # suggest_reward_threshold): the higher of the best algorithm's level and the
    # best baseline's mean, rounded up (SAC's level, mean 2108 - std 40 over seeds)
    reward_threshold=2100.0,
    caption=lambda info: f"x = {info['x_position']:+.3f} m",
    off_policy_benchmark=True,
    metric=TaskMetric("distance", "m", "distance crawled forward", distance_crawled),
    baselines={
        "fig9-paper": ScriptedBaseline(Fig9Gait, {"period": 1.15, "gamma0": 1.2,
                                                  "spin_ratio": 0.87, "mirror": True},
                                       tuned=False),
        "fig9-tuned": ScriptedBaseline(Fig9Gait, FIG9_TUNED),
    },
    doc=TaskDoc("crawl along `forward_direction` (+x), on any `incline`",
                '`"contraction"` (the paper\'s Fig. 9 drive)', "never terminates"),
)


register_task(CRAWL)
