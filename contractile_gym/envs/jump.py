"""ContractileJump-v0: a soft contractile disk learns to jump off a horizontal floor."""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.envs.registry import register_task
from contractile_gym.envs.single import ContractileEnv
from contractile_gym.envs.task import Task, TaskKeyword
from contractile_gym.envs.vector import ContractileVectorEnv
from contractile_gym.physics.model import layout

HEIGHT_WEIGHT, RISE_WEIGHT = 0, 1  # the reward's params row
HEIGHT, R_HEIGHT, R_RISE = 0, 1, 2  # the task's terms


@njit(cache=True, error_model="numpy")
def jump_reward(terms, active, params, task_state, task_terms, obs, terminated):
    """height_reward_weight * max(d - d_rest, 0) + rise_reward_weight * y_velocity - cost."""
    for b in range(terms.shape[0]):
        if not active[b]:
            continue
        height = terms[b, layout.T_CLEARANCE] - terms[b, layout.T_REST_CLEARANCE]
        r_height = params[HEIGHT_WEIGHT] * max(height, 0.0)
        r_rise = params[RISE_WEIGHT] * terms[b, layout.T_Y_VELOCITY]
        if not (math.isfinite(r_height) and math.isfinite(r_rise)):
            r_height = 0.0
            r_rise = 0.0
        task_terms[b, HEIGHT] = height
        task_terms[b, R_HEIGHT] = r_height
        task_terms[b, R_RISE] = r_rise
        terms[b, layout.T_REWARD] = r_height + r_rise + terms[b, layout.T_REWARD_CTRL]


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
)


class JumpEnv(ContractileEnv):
    r"""Lift the body's lowest point as high above the floor as possible.

    The body, the floor, the actions and the observations are those of
    :class:`~contractile_gym.envs.crawl.CrawlEnv` (see there or ``docs/envs.md``); the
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
    the shared ones as for :class:`~contractile_gym.envs.crawl.CrawlEnv`.

    ## Episode

    No termination; truncation at 500 steps (10 s) through ``gym.make`` or on an
    integrator failure (``info["integration_failed"]``).

    ``info``: ``x_position``, ``y_position``, ``x_velocity``, ``y_velocity``,
    ``clearance``, ``height`` (``d - d_rest``), ``power``, ``energy``,
    ``reward_height``, ``reward_rise``, ``reward_ctrl``, ``drive_scale``, ``time``,
    ``integration_failed``, ``integrator_status``.
    """

    task = JUMP


class JumpVectorEnv(ContractileVectorEnv):
    """Native vector version of ContractileJump-v0."""

    task = JUMP


register_task(JUMP, "contractile_gym.envs.jump:JumpEnv",
              "contractile_gym.envs.jump:JumpVectorEnv")
