"""ContractileJump-v0: a soft contractile disk learns to jump off a horizontal floor."""

from __future__ import annotations

from typing import Any

import numpy as np

from contractile_gym.envs import kernels as K
from contractile_gym.envs.base import ContractileEnv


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

    No termination; truncation at 500 steps (10 s) through ``gym.make`` or on an
    integrator failure (``info["integration_failed"]``).

    ``info``: ``x_position``, ``y_position``, ``x_velocity``, ``y_velocity``,
    ``clearance``, ``height`` (``d - d_rest``), ``power``, ``energy``,
    ``reward_height``, ``reward_rise``, ``reward_ctrl``, ``drive_scale``, ``time``,
    ``integration_failed``, ``integrator_status``.
    """

    task = "jump"

    def _task_info(self, t: np.ndarray) -> dict[str, Any]:
        return {
            "height": float(t[K.T_CLEARANCE]) - self._group.rest_clearance,
            "reward_height": float(t[K.T_R_HEIGHT]),
            "reward_rise": float(t[K.T_R_SHAPING]),
        }

    def _caption(self) -> str:
        t = self._group.terms[0]
        return (f"jump ({self.config.action_mode})  lowest point "
                f"{1e3 * t[K.T_CLEARANCE]:.1f} mm")
