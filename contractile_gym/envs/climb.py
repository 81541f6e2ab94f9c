"""ContractileClimb-v0: a soft contractile disk holds on to a wall by adhesion and climbs it.

Climb a wall: hold on by adhesion, move up by changing shape.

Written in the support's frame: the support is the line y = 0 and gravity points
along -x at ``incline`` = 90 degrees (a wall; 180 is a ceiling, 0 a floor), so +x is
up the wall.  Body as ContractileCrawl-v0's (a soft disk, 1 m), with an adhesion
well (``beta_r d^-nu_r - beta_a d^-nu_a``) whose depth the policy sets.

## Action space  ``Box(-1, 1, (4,), float32)``

The contraction rate as in ContractileCrawl-v0 (or the couple, 2 entries, with
``action_mode="couple"``), then the adhesion entry ``a``: the level ``l = (a + 1) / 2``
in [0, 1] sets ``beta_a = l * beta_a_over_alpha_r * alpha_r``, reached by the end of
the step (the change is spread over it: ``BodyBatch.ramp_adhesion``).  Changing
``beta_a`` changes the contact potential at fixed shape; that jump is booked as
actuator work (releasing a held body costs energy, as a cell pays to break its
adhesions).

## Observation space  ``Box(17,)`` float32 (18 with the position along the wall)

ContractileCrawl-v0's 16 entries in the support's frame (y is the distance of the
barycenter from the wall), then the adhesion level.

## Reward

``climb_reward_weight * (x(t + dt) - x(t)) / dt + hold_reward - ctrl_cost_weight *
max(power, 0) / (m |g|)``: the upward speed along the wall (weight 10), 0.05 for
every step the body is still held, minus the control cost as in Crawl (its power
includes the work of changing the adhesion).

## Episode

Starts at rest against the support, held at adhesion level 1 (the rest state on a
level support, then gravity turns to the incline).  Terminated when the nearest
distance to the support exceeds ``detach_distance`` (2.5 mm): the body has let go.
Truncated at 1000 steps (20 s).

``info``: the common keys (docs/envs.md), ``reward_climb`` and ``adhesion``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from contractile_gym.envs.registry import register_task
from contractile_gym.envs.task import (
    Infos,
    ScriptedBaseline,
    Task,
    TaskDoc,
    TaskKeyword,
    TaskMetric,
)

CLIMB_WEIGHT, HOLD_REWARD, DETACH_DISTANCE = 0, 1, 2  # the reward's params row
R_CLIMB, ADHESION = 0, 1  # the task's terms


@njit(cache=True, error_model="numpy")
def climb_reward(step, active, params, task_state, task_terms, obs, terminated):
    """climb_reward_weight * upward speed along the support + hold_reward - control
    cost; terminated when the nearest distance to the support exceeds detach_distance."""
    last = obs.shape[1] - 1
    for b in range(step.shape[0]):
        if not active[b]:
            continue
        s = step[b]
        r_climb = params[CLIMB_WEIGHT] * s.x_velocity
        if not math.isfinite(r_climb):
            r_climb = 0.0
        task_terms[b, R_CLIMB] = r_climb
        task_terms[b, ADHESION] = s.adhesion
        obs[b, last] = s.adhesion
        detached = s.clearance > params[DETACH_DISTANCE]
        r_hold = 0.0 if detached else params[HOLD_REWARD]
        s.reward = r_climb + r_hold + s.reward_ctrl
        terminated[b] = detached


def _distance(value, name: str) -> float:
    from contractile_gym import checks

    return checks.number(value, name, gt=0.0, le=10.0)


# The adhesion well at level 1 (paper eq. (38), as multiples of alpha_r): deep enough that
# the standard disk hangs on a wall without sliding (docs/envs.md "Climb"), and the
# friction of Figs. 4 and 9 so that the stance grips.
CLIMB_DEFAULTS = {
    "incline": 90.0,
    "nu_a": 6,
    "beta_r_over_alpha_r": 40.0,
    "beta_a_over_alpha_r": 4.0e8,
    "beta_f_at_d0": 1.6e10,
    # impact damping (d^-2): it absorbs the energy a release sets free, so the body stays
    # at the wall instead of bouncing off, and it makes a step with random actions ~20x
    # cheaper (docs/envs.md "Climb")
    "nu_d": 2,
    "beta_d_at_d0": 2.5e7,
}

def height_climbed(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    """The height climbed: the task runs in the support's frame, x is up the wall."""
    return float(infos[-1]["x_position"]) - float(first["x_position"])


@dataclass(frozen=True)
class ShearClimb:
    """Climb: a shear of the relaxed shape parallel to the wall, ``X12 = +-rate``
    alternating every half ``period`` (symmetric, so G returns to I), at a fixed adhesion
    level.  Found by a grid over period x rate x adhesion levels phased to the stance
    (docs/envs.md "Climb"); phasing did not help, full adhesion throughout climbs best."""

    period: float = 0.6  # s; an even number of env steps
    rate: float = 1.0  # of max_rate
    adhesion: float = 1.0
    action_mode: str = field(default="contraction", init=False)

    def action(self, step: int, env: Any, observation: Any = None) -> np.ndarray:
        n = int(round(self.period / env.dt))
        if n < 2 or n % 2:
            raise ValueError(f"period {self.period} s must be an even number (>= 2) of env "
                             f"steps of {env.dt} s")
        shear = self.rate if step % n < n // 2 else -self.rate
        return np.array([0.0, shear, 0.0, 2.0 * self.adhesion - 1.0])  # level -> action


CLIMB = Task(
    name="climb",
    env_id="ContractileClimb-v0",
    max_episode_steps=1000,  # 20 s
    default_action_mode="contraction",
    reward=climb_reward,
    term_names=("reward_climb", "adhesion"),
    keywords={
        "climb_reward_weight": TaskKeyword(
            10.0, "per m/s of upward speed: a climbing gait makes a few cm/s, and 10 puts "
            "that on the scale of its control cost"),
        "hold_reward": TaskKeyword(0.05, "per step still held (Hopper's healthy reward): "
                                   "letting go ends the episode"),
        "detach_distance": TaskKeyword(
            0.0025, "m: past d0 (2 mm, where the repulsion alone rests a flat face) the "
            "adhesion no longer holds the body: it has let go and rolls down the wall "
            "(released, it drifts out to ~3 mm)", _distance),
    },
    defaults=CLIMB_DEFAULTS,
    adhesion_channel=True,
    observation_extras=(("adhesion", 0.0, 1.0),),
    # from the learning benchmark (docs/benchmark.md, agents/benchmark.py:
    # suggest_reward_threshold): the higher of the best algorithm's level and the
    # best baseline's mean, rounded up (above every algorithm's level: climb-shear's mean 176)
    reward_threshold=180.0,
    caption=lambda info: f"height {info['x_position']:+.3f} m, adhesion {info['adhesion']:.2f}",
    off_policy_benchmark=True,
    metric=TaskMetric("height_climbed", "m", "height climbed along the support",
                      height_climbed),
    # chosen over period {0.4, 0.6} s x rate {0.6, 0.8, 1.0} x the swing's adhesion level
    # {1.0, 0.9, 0.8, 0.7, 0.5, 0.3, 0} (scored by height climbed in 10 s): a lower level
    # in the swing only slid the body down and paid the release work
    baselines={"climb-shear": ScriptedBaseline(ShearClimb, {"period": 0.6, "rate": 1.0,
                                                            "adhesion": 1.0})},
    doc=TaskDoc("climb a wall (`incline` 90; 180 a ceiling), held by adhesion the policy "
                "sets", '`"contraction"` + an adhesion channel',
                "terminates when the body lets go"),
)


register_task(CLIMB)
