"""ContractileReach-v0: crawl to a target drawn on either side of the start, and stop there.

Crawl to a target on the support and stay there at rest.

ContractileCrawl-v0's body, support and actions; at every reset a target is drawn
at a distance uniform in [``target_min``, ``target_max``] = [0.3, 1] m from the start,
on either side with equal odds, so a policy must find the direction, turn around
when it overshoots, and stop.

## Action space  ``Box(-1, 1, (3,), float32)`` (contraction) / ``(2,)`` (couple)

As ContractileCrawl-v0.

## Observation space  ``Box(17,)`` float32 (18 with the x position)

ContractileCrawl-v0's 16 entries, then ``target - x`` (m, clipped to +-1e4).

## Reward

``approach_reward_weight * sign(target - x) * (x(t + dt) - x(t)) / dt`` (the speed
towards the target) ``+ rest_reward`` (0.1) on every step that ends within
``rest_radius`` (0.05 m) of the target (staying there means having stopped), minus
the control cost as in Crawl.

## Episode

As ContractileCrawl-v0: no termination, truncated at 1000 steps (20 s).  ``info``:
the common keys (docs/envs.md), ``distance_to_target``, ``reward_approach``,
``reward_rest`` and ``target`` (its x).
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

# the reward's params row (the order of the keywords)
APPROACH_WEIGHT, REST_REWARD, REST_RADIUS, TARGET_MIN, TARGET_MAX = range(5)
TARGET = 0  # the task's state: the target's x (m, along the support)
DISTANCE, R_APPROACH, R_REST, TARGET_X = 0, 1, 2, 3  # the task's terms
TARGET_BOUND = 1.0e4  # m, the observation's bound on target - x


@njit(cache=True, error_model="numpy")
def reach_reward(step, active, params, task_state, task_terms, obs, terminated):
    """approach_reward_weight * speed towards the target + rest_reward on a step that
    ends within rest_radius of it - control cost."""
    last = obs.shape[1] - 1
    for b in range(step.shape[0]):
        if not active[b]:
            continue
        s = step[b]
        offset = task_state[b, TARGET] - s.x_position
        towards = 1.0 if offset > 0.0 else -1.0
        r_approach = params[APPROACH_WEIGHT] * towards * s.x_velocity
        r_rest = params[REST_REWARD] if abs(offset) <= params[REST_RADIUS] else 0.0
        if not math.isfinite(r_approach):
            r_approach = 0.0
        task_terms[b, DISTANCE] = abs(offset)
        task_terms[b, R_APPROACH] = r_approach
        task_terms[b, R_REST] = r_rest
        task_terms[b, TARGET_X] = task_state[b, TARGET]
        obs[b, last] = min(TARGET_BOUND, max(-TARGET_BOUND, offset))
        s.reward = r_approach + r_rest + s.reward_ctrl
        terminated[b] = False


def draw_target(rng: np.random.Generator, values: Mapping[str, float]) -> np.ndarray:
    """The target's x: a distance uniform in [target_min, target_max] on a side drawn
    with equal odds (the body starts at x = 0)."""
    lo, hi = values["target_min"], values["target_max"]
    if lo > hi:
        raise checks.ParameterError(f"target_min ({lo:g}) must be <= target_max ({hi:g})")
    side = 1.0 if rng.uniform() < 0.5 else -1.0
    return np.array([side * rng.uniform(lo, hi)])


def _length(value: Any, name: str) -> float:
    return checks.number(value, name, ge=0.0, le=100.0)


def final_distance(env: Any, first: Mapping[str, Any], infos: Infos) -> float:
    """The distance to the target at the episode's end."""
    return float(infos[-1]["distance_to_target"])


@dataclass
class ReachCrawl:
    """Reach: the tuned Fig. 9 gait towards the target's side, one gait period at a time,
    frozen (no drive: the body, an ellipse, stops rolling) within ``stop_radius``.

    Closed loop: it reads ``target - x`` (the observation's last entry) and the speed
    (fourth from last).  The direction is chosen only at the start of a period, since
    switching within one breaks the gait's rhythm and pumps the body into rolling, and
    the drive pauses while the body is faster than ``max_speed``.
    """

    period: float = 1.15
    gamma0: float = 1.28
    spin_ratio: float = 0.2
    stop_radius: float = 0.03  # m
    restart_radius: float = 0.06  # m: a frozen body sets off again beyond this
    max_speed: float = 0.15  # m/s: faster, the drive pauses until the body slows to half
    action_mode: str = field(default="contraction", init=False)
    _start: int | None = field(default=None, init=False, repr=False)  # step the period began
    _forward: bool = field(default=True, init=False, repr=False)
    _paused: bool = field(default=False, init=False, repr=False)

    def reset(self) -> None:
        self._start = None
        self._paused = False

    def action(self, step: int, env: Any, observation: Any = None) -> np.ndarray:
        obs = np.asarray(observation, dtype=float)
        offset, vx = float(obs[-1]), float(obs[-4])
        n = max(1, int(round(self.period / env.dt)))
        if abs(vx) > self.max_speed or (self._paused and abs(vx) > 0.5 * self.max_speed):
            self._paused = True  # a frozen ellipse stops rolling
            return np.zeros(3)
        self._paused = False
        if self._start is not None and abs(offset) <= self.stop_radius:
            self._start = None  # arrived: freeze
        if self._start is None:
            if abs(offset) <= self.restart_radius:
                return np.zeros(3)
            self._start, self._forward = step, offset > 0
        elif (step - self._start) % n == 0:
            self._forward = offset > 0  # a new period: turn if it overshot
        gait = paper.Fig9Gait(period=self.period, gamma0=self.gamma0,
                              spin_ratio=self.spin_ratio, mirror=self._forward)
        x = gait.rate(step - self._start, env.dt)
        return np.clip(np.array([x[0, 0], x[0, 1], x[1, 0]]) / env.config.max_rate, -1, 1)


REACH = Task(
    name="reach",
    env_id="ContractileReach-v0",
    max_episode_steps=1000,  # 20 s: a gait of 0.1 m/s covers 1 m in 10 s and stops
    default_action_mode="contraction",
    reward=reach_reward,
    term_names=("distance_to_target", "reward_approach", "reward_rest", "target"),
    keywords={
        "approach_reward_weight": TaskKeyword(1.0, "the reward is the speed towards the "
                                              "target (m/s)"),
        "rest_reward": TaskKeyword(0.1, "per step at the target: 0.1 is the approach "
                                   "reward of a 0.1 m/s gait, so staying pays as much as "
                                   "crawling on"),
        "rest_radius": TaskKeyword(0.05, "m: a tenth of the body's radius; a body that "
                                   "stays this close has stopped", _length),
        "target_min": TaskKeyword(0.3, "m: nearest target (more than half a diameter)",
                                  _length),
        "target_max": TaskKeyword(1.0, "m: farthest target (10 s of a 0.1 m/s gait)",
                                  _length),
    },
    observation_extras=(("target_offset", -TARGET_BOUND, TARGET_BOUND),),
    state_names=("target",),
    reset_state=draw_target,
    # from the learning benchmark (docs/benchmark.md, agents/benchmark.py:
    # suggest_reward_threshold): the higher of the best algorithm's level and the
    # best baseline's mean, rounded up (PPO's level, mean 19.8 - std 16.8 over seeds)
    reward_threshold=3.1,
    caption=lambda info: (f"x = {info['x_position']:+.3f} m, target "
                          f"{info['target']:+.3f} m"),
    metric=TaskMetric("final_distance", "m", "distance to the target at the end",
                      final_distance, higher_is_better=False),
    # crawl's tuned Fig. 9 gait towards the target, the side chosen once a period, paused
    # while faster than 0.15 m/s, frozen (no drive) within 3 cm, set off again beyond 6 cm.
    # Chosen over max_speed {0.05, 0.1, 0.15, 0.3, 0.5} x gamma0 {1.15, 1.28} x stop_radius
    # {0.03, 0.05} (6 episodes each, by return and final distance), then 0.15 and 0.3 on
    # the 10 episodes of the score table (return 5.3 against -0.6)
    baselines={"reach-fig9": ScriptedBaseline(ReachCrawl, {
        "period": 1.15, "gamma0": 1.28, "spin_ratio": 0.2, "stop_radius": 0.03,
        "restart_radius": 0.06, "max_speed": 0.15})},
    doc=TaskDoc("crawl to a target drawn on either side of the start and stay there",
                '`"contraction"`', "never terminates"),
)


register_task(REACH)
