"""Scripted gaits as policies with SB3's ``predict`` interface.

* ``fig9`` (crawl, contraction mode): :class:`contractile_gym.paper.Fig9Gait`;
* ``fig8`` (jump, couple mode): :class:`contractile_gym.paper.Fig8Couple`;
* ``climb-shear`` (climb): :class:`ShearClimb`, a shear oscillation held by adhesion;
* ``reach-fig9`` (reach): :class:`ReachCrawl`, Fig. 9's gait steered by the target's
  side, stopped at the target (closed loop: it reads the observation).

A gait keeps its own clock (steps since the episode started), so it needs no time in the
observation; ``contractile_gym.agents.evaluate.tune`` searches its parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from contractile_gym import paper


@dataclass(frozen=True)
class Fig9Gait(paper.Fig9Gait):
    """Fig. 9's rotating contraction as a policy (contraction mode); ``mirror`` (the
    default here) crawls towards +x, the direction the crawl task rewards."""

    mirror: bool = True
    action_mode: str = field(default="contraction", init=False)

    def action(self, step: int, env: Any, observation: Any = None) -> np.ndarray:
        x = self.rate(step, env.dt)
        return np.clip(np.array([x[0, 0], x[0, 1], x[1, 0]]) / env.config.max_rate, -1, 1)


@dataclass(frozen=True)
class Fig8Couple(paper.Fig8Couple):
    """Fig. 8's vertical pulsing couple as a policy (couple mode), Q0 = ratio * mu_v."""

    action_mode: str = field(default="couple", init=False)

    def action(self, step: int, env: Any, observation: Any = None) -> np.ndarray:
        q11 = self.q11((step + 0.5) * env.dt, env.config.mu_v)  # held at its mid-step value
        return np.clip(np.array([q11 / env.config.max_couple, 0.0]), -1, 1)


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


# Each gait twice, named apart: "-paper" with the paper's values, "-tuned" with the values
# tuned on the environment (configs/agents/baselines.yaml says how).
GAITS = {"fig9-paper": Fig9Gait, "fig9-tuned": Fig9Gait,
         "fig8-paper": Fig8Couple, "fig8-tuned": Fig8Couple,
         "climb-shear": ShearClimb, "reach-fig9": ReachCrawl}
DEFAULT_ENV = {"fig9-paper": "ContractileCrawl-v0", "fig9-tuned": "ContractileCrawl-v0",
               "fig8-paper": "ContractileJump-v0", "fig8-tuned": "ContractileJump-v0",
               "climb-shear": "ContractileClimb-v0", "reach-fig9": "ContractileReach-v0"}


class OpenLoopPolicy:
    """A gait as a policy: ``predict(obs, state, episode_start)`` like an SB3 model.

    ``env`` is the (unwrapped) environment it drives, for dt and the action scales.
    """

    def __init__(self, gait: Any, env: Any) -> None:
        self.gait = gait
        self.env = env
        self._step = 0

    def reset(self) -> None:
        self._step = 0
        if hasattr(self.gait, "reset"):  # a closed-loop gait's own state
            self.gait.reset()

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if episode_start is not None and np.any(episode_start):
            self.reset()
        action = self.gait.action(self._step, self.env, observation).astype(np.float32)
        self._step += 1
        return action, state


def make_gait(name: str, params: dict[str, Any] | None = None) -> Any:
    if name not in GAITS:
        raise ValueError(f"unknown baseline {name!r} (choose from {', '.join(GAITS)})")
    try:
        return GAITS[name](**(params or {}))
    except TypeError as err:
        raise ValueError(f"baseline {name}: {err}") from None
