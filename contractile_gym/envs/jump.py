"""ContractileJump-v0: a soft contractile disk learns to jump off a horizontal floor.

Lift the body's lowest point as high above the floor as possible.

The body, the floor, the actions and the observations are those of
:mod:`~contractile_gym.envs.crawl` (see there or ``docs/envs.md``); the
default action mode here is ``"couple"``: the action is the deviatoric couple
``Q = max_couple [[a0, a1], [a1, -a0]]`` (``max_couple = max_rate * mu_v`` =
3e6 Pa with ``mu_v = 1e6`` Pa s), the paper's Fig. 8 drive; ``"contraction"`` is
available too.

## Reward

``reward = height_reward_weight * max(d - d_rest, 0)
+ rise_reward_weight * (y(t+dt) - y(t)) / dt
- ctrl_cost_weight * max(power, 0) / (m |g|)``

* ``d`` is the nearest distance of the boundary to the floor (the lowest point's
  height) at the end of the step, ``d_rest`` its value at rest (1.29 mm for the
  default disk, ``env.rest_clearance``).  Weight 10 per m: a 4 cm jump earns 0.4 per
  step at its top.
* The rise term (weight 1 s/m) is a potential-based shaping with potential ``y`` of
  the barycenter: it sums to ``y(end) - y(start)`` over an episode, so it makes
  standing tall worth nothing in the long run but credits the push-off at once.
* The control cost is that of the crawl task (default weight 1e-4 in couple mode,
  0.02 in contraction mode).

## Keywords

The task's own: ``height_reward_weight`` (10 per m), ``rise_reward_weight`` (1 s/m);
the shared ones as for :mod:`~contractile_gym.envs.crawl`.

## Episode

No termination; truncation at 500 steps (10 s) through ``gym.make`` or on an
integrator failure (``info["integration_failed"]``).

``info``: ``x_position``, ``y_position``, ``x_velocity``, ``y_velocity``,
``clearance``, ``height`` (``d - d_rest``), ``power``, ``energy``,
``reward_height``, ``reward_rise``, ``reward_ctrl``, ``drive_scale``, ``time``,
``integration_failed``, ``integrator_status``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from contractile_gym import paper
from contractile_gym.envs.registry import register_task
from contractile_gym.envs.task import (
    Infos,
    ScriptedBaseline,
    Task,
    TaskDoc,
    TaskKeyword,
    TaskMetric,
)

HEIGHT_WEIGHT, RISE_WEIGHT = 0, 1  # the reward's params row
HEIGHT, R_HEIGHT, R_RISE = 0, 1, 2  # the task's terms


@njit(cache=True, error_model="numpy")
def jump_reward(step, active, params, task_state, task_terms, obs, terminated):
    """height_reward_weight * max(d - d_rest, 0) + rise_reward_weight * y_velocity - cost."""
    for b in range(step.shape[0]):
        if not active[b]:
            continue
        s = step[b]
        height = s.clearance - s.rest_clearance
        r_height = params[HEIGHT_WEIGHT] * max(height, 0.0)
        r_rise = params[RISE_WEIGHT] * s.y_velocity
        if not (math.isfinite(r_height) and math.isfinite(r_rise)):
            r_height = 0.0
            r_rise = 0.0
        task_terms[b, HEIGHT] = height
        task_terms[b, R_HEIGHT] = r_height
        task_terms[b, R_RISE] = r_rise
        s.reward = r_height + r_rise + s.reward_ctrl


def peak_clearance(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    """The highest clearance of the lowest point over the episode's steps."""
    return max(float(info["clearance"]) for info in infos)


@dataclass(frozen=True)
class Fig8Couple(paper.Fig8Couple):
    """Fig. 8's vertical pulsing couple as a policy (couple mode), Q0 = ratio * mu_v."""

    action_mode: str = field(default="couple", init=False)

    def action(self, step: int, env: Any, observation: Any = None) -> np.ndarray:
        q11 = self.q11((step + 0.5) * env.dt, env.config.mu_v)  # held at its mid-step value
        return np.clip(np.array([q11 / env.config.max_couple, 0.0]), -1, 1)


JUMP = Task(
    name="jump",
    env_id="ContractileJump-v0",
    max_episode_steps=500,  # 10 s: room for several jumps
    default_action_mode="couple",  # the paper's jumping drive (Fig. 8)
    reward=jump_reward,
    term_names=("height", "reward_height", "reward_rise"),
    keywords={
        "height_reward_weight": TaskKeyword(10.0, "per m of the lowest point's height: a 4 cm "
                                            "jump earns 0.4 per step at its top"),
        "rise_reward_weight": TaskKeyword(1.0, "s/m: potential-based shaping on the centre's "
                                          "height (credits the push-off at once)"),
    },
    # from the learning benchmark (docs/benchmark.md, agents/benchmark.py:
    # suggest_reward_threshold): the higher of the best algorithm's level and the
    # best baseline's mean, rounded up (TD3's level, mean 1291 - std 670 over seeds)
    reward_threshold=630.0,
    caption=lambda info: f"lowest point {1e3 * info['clearance']:.1f} mm",
    off_policy_benchmark=True,
    metric=TaskMetric("peak_clearance", "m", "highest clearance of the lowest point",
                      peak_clearance),
    # Fig. 8's couple Q = Q0 sin(2 pi t / T)(n n - tau tau), Q0 = ratio * mu_v, with the
    # paper's values (period 0.4 s, ratio 0.95 1/s) and tuned over period {0.25 .. 3.0} x
    # ratio {0.95 .. 2.0} (scored by peak clearance): the env's max_couple caps the ratio
    # at 2.0 with mu_v = 1e6
    baselines={
        "fig8-paper": ScriptedBaseline(Fig8Couple, {"period": 0.4, "ratio": 0.95},
                                       tuned=False),
        "fig8-tuned": ScriptedBaseline(Fig8Couple, {"period": 1.5, "ratio": 2.0}),
    },
    doc=TaskDoc("lift the lowest point off the floor",
                '`"couple"` (the paper\'s Fig. 8 drive)', "never terminates"),
)


register_task(JUMP)
