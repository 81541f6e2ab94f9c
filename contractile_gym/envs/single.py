"""The ``gymnasium.Env`` of every task: one body (an :class:`EnvCore` of one)."""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from contractile_gym import checks
from contractile_gym.envs.core import (
    EnvCore,
    check_actions,
    check_options,
    check_seed,
    closed_error,
    status_message,
)
from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.features import observation_bounds
from contractile_gym.envs.task import Task, env_task
from contractile_gym.physics.batch import BodyBatch, compile_ahead_for
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.params import BodyModel


class ContractileEnv(gym.Env):
    """One body of ``task`` (a :class:`Task` or its registered env id, which ``gym.make``
    passes; see the task module's docstring)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    task: Task

    def __init__(self, render_mode: str | None = None, width: int = 480, height: int = 320,
                 pixels_per_meter: float = 120.0, trace_length: int = 500, *,
                 task: Task | str | None = None, **kwargs: Any) -> None:
        self.task = env_task(task, type(self))
        compile_ahead_for(1)  # a cold numba cache: the stepper compiles meanwhile
        self.config = EnvConfig.for_task(self.task, **kwargs)
        self._core = EnvCore(self.config, 1)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} "
                             f"or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._render_size = (checks.integer(width, "width", ge=1, le=10_000),
                             checks.integer(height, "height", ge=1, le=10_000))
        self._ppm = checks.number(pixels_per_meter, "pixels_per_meter", gt=0)
        self._trace_length = checks.integer(trace_length, "trace_length", ge=0, le=10**6)
        fps = 1.0 / self.config.dt
        self.metadata = {**type(self).metadata,
                         "render_fps": int(round(fps)) if abs(fps - round(fps)) < 1e-9 else fps}
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.config.action_dim,),
                                       dtype=np.float32)
        lo, hi = observation_bounds(self.config.include_x, self.task.observation_extras)
        self.observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self._action = np.zeros((1, self.config.action_dim))
        self._trace: deque = deque(maxlen=max(self._trace_length, 1))
        self._renderer = None
        self._needs_reset = True
        self._closed = False

    # --- properties ------------------------------------------------------------
    @property
    def dt(self) -> float:
        """The control interval (s) = frame_dt * frame_skip."""
        return self.config.dt

    @property
    def model(self) -> BodyModel:
        """The body of this episode (the keywords' body, or this reset's draw)."""
        return self._core.models[0]

    @property
    def batch(self) -> BodyBatch:
        """The one-body BodyBatch behind this environment (for inspection)."""
        return self._core.batch

    @property
    def core(self) -> EnvCore:
        """The arithmetic of the step (observation rows, step terms) for inspection."""
        return self._core

    @property
    def rest_clearance(self) -> float:
        """m, the nearest distance to the support at rest (of this episode's body)."""
        return float(self._core.rest_clearances[0])

    # --- gym API -----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._closed:
            raise closed_error("reset")
        check_options(options, ())
        super().reset(seed=check_seed(seed))
        self._core.reset([0], [self.np_random])
        self._needs_reset = False
        t = self._core.terms[0]
        self._trace.clear()
        self._trace.append((float(t[layout.T_X]), float(t[layout.T_Y])))
        if self._renderer is not None:
            self._renderer.reset_camera()
        if self.render_mode == "human":
            self.render()
        info = {k: float(v[0]) for k, v in self._core.info_arrays(reset=True).items()}
        info["time"] = 0.0
        return self._core.obs[0].copy(), info

    def step(self, action):
        if self._closed:
            raise closed_error("step")
        if self._needs_reset:
            raise ResetNeeded("Cannot call env.step() before calling env.reset()")
        self._action[0] = check_actions(action, (self.config.action_dim,))
        status = int(self._core.step(self._action)[0])
        failed = status != layout.STATUS_OK
        t = self._core.terms[0]
        if self._trace_length:
            self._trace.append((float(t[layout.T_X]), float(t[layout.T_Y])))
        info = self._core.info_of(0)
        info["time"] = float(self._core.batch.t[0])
        info["integration_failed"] = failed
        info["integrator_status"] = status
        if failed:
            info["integrator_message"] = status_message(status)
        if self.render_mode == "human":
            self.render()
        terminated = bool(self._core.terminated[0])
        return self._core.obs[0].copy(), float(t[layout.T_REWARD]), terminated, failed, info

    # --- rendering ---------------------------------------------------------------
    def render(self):
        if self._closed:
            raise closed_error("render")
        if self.render_mode is None:
            gym.logger.warn("You are calling render method without specifying any render mode. "
                            "You can specify the render_mode at initialization, e.g. "
                            f'gym.make("{self.spec.id if self.spec else "..."}", '
                            'render_mode="rgb_array")')
            return None
        from contractile_gym.envs.view import body_scene
        from contractile_gym.rendering import Renderer

        if self._renderer is None:
            w, h = self._render_size
            self._renderer = Renderer(width=w, height=h, pixels_per_meter=self._ppm,
                                      render_mode=self.render_mode,
                                      fps=float(self.metadata["render_fps"]), follow=True,
                                      window_title=self.task.env_id)
        core = self._core
        trace = np.array(self._trace) if self._trace_length and len(self._trace) > 1 else None
        caption = self.task.caption(core.info_of(0))
        scene = body_scene(core, 0, trace,
                           f"{self.task.name} ({self.config.action_mode})  {caption}")
        return self._renderer.render(scene)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._closed = True

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_renderer"] = None  # a pygame window or surface does not pickle
        return state
