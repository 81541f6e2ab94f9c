"""ContractileClimb-v0: a soft contractile disk holds on to a wall by adhesion and climbs it."""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.envs.registry import register_task
from contractile_gym.envs.single import ContractileEnv
from contractile_gym.envs.task import Task, TaskKeyword
from contractile_gym.envs.vector import ContractileVectorEnv
from contractile_gym.physics.model import layout

CLIMB_WEIGHT, HOLD_REWARD, DETACH_DISTANCE = 0, 1, 2  # the reward's params row
R_CLIMB, ADHESION = 0, 1  # the task's terms


@njit(cache=True, error_model="numpy")
def climb_reward(terms, active, params, task_state, task_terms, obs, terminated):
    """climb_reward_weight * upward speed along the support + hold_reward - control
    cost; terminated when the nearest distance to the support exceeds detach_distance."""
    last = obs.shape[1] - 1
    for b in range(terms.shape[0]):
        if not active[b]:
            continue
        r_climb = params[CLIMB_WEIGHT] * terms[b, layout.T_X_VELOCITY]
        if not math.isfinite(r_climb):
            r_climb = 0.0
        task_terms[b, R_CLIMB] = r_climb
        task_terms[b, ADHESION] = terms[b, layout.T_ADHESION]
        obs[b, last] = terms[b, layout.T_ADHESION]
        detached = terms[b, layout.T_CLEARANCE] > params[DETACH_DISTANCE]
        r_hold = 0.0 if detached else params[HOLD_REWARD]
        terms[b, layout.T_REWARD] = r_climb + r_hold + terms[b, layout.T_REWARD_CTRL]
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
)


class ClimbEnv(ContractileEnv):
    r"""Climb a wall: hold on by adhesion, move up by changing shape.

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

    task = CLIMB


class ClimbVectorEnv(ContractileVectorEnv):
    """Native vector version of ContractileClimb-v0."""

    task = CLIMB


register_task(CLIMB, "contractile_gym.envs.climb:ClimbEnv",
              "contractile_gym.envs.climb:ClimbVectorEnv")
