"""Native vector environment: N bodies in one BodyBatch, stepped by one compiled call.

>>> venv = gym.make_vec("ContractileCrawl-v0", num_envs=256,
...                     vectorization_mode="vector_entry_point")
>>> obs, info = venv.reset(seed=0)        # env i is seeded with seed + i
>>> obs, rew, term, trunc, info = venv.step(venv.action_space.sample())

Autoreset: Gymnasium 1.x ``AutoresetMode.NEXT_STEP`` by default (as ``SyncVectorEnv``):
the step after an episode ended resets that sub-environment and returns its first
observation with reward 0 and ``terminated = truncated = False``; its action is
ignored (the body is not advanced in that call).  ``autoreset_mode=SAME_STEP`` resets in
the step that ends the episode and puts the last observation and info in
``info["final_obs"]`` / ``info["final_info"]`` (the SB3 adapter uses it);
``DISABLED`` leaves resetting to ``reset(options={"reset_mask": mask})``.
``metadata["autoreset_mode"]`` tells which.

Sub-environment i behaves exactly like ``gym.make(id)`` reset with seed ``seed + i``:
same noise, same arithmetic (tested bit for bit), truncation after
``max_episode_steps`` (1000 crawl / 500 jump through ``make_vec``) or on an integrator
failure (``info["integration_failed"]``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from contractile_gym import checks
from contractile_gym.envs.core import (
    EnvCore,
    check_actions,
    check_options,
    check_seed,
    closed_error,
)
from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.features import observation_bounds
from contractile_gym.envs.task import Task, env_task
from contractile_gym.physics.batch import compile_ahead_for
from contractile_gym.physics.model import layout

TRACE_LENGTH = 500  # centre positions kept per sub-environment for rendering


class ContractileVectorEnv(VectorEnv):
    """``num_envs`` bodies of ``task`` (a :class:`Task` or its registered env id, which
    ``gym.make_vec`` passes) stepped together (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50,
                "autoreset_mode": AutoresetMode.NEXT_STEP}
    task: Task

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None, width: int = 480, height: int = 320,
                 pixels_per_meter: float = 120.0, task: Task | str | None = None,
                 **kwargs: Any) -> None:
        self.task = env_task(task, type(self))
        self.num_envs = checks.integer(num_envs, "num_envs", ge=1, le=1_000_000)
        if max_episode_steps is not None:
            max_episode_steps = checks.integer(max_episode_steps, "max_episode_steps", ge=1,
                                               le=10**12)
        self.max_episode_steps = max_episode_steps
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"autoreset_mode must be one of "
                             f"{[m.value for m in AutoresetMode]}, got {autoreset_mode!r}"
                             ) from None
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self._render_args = (checks.integer(width, "width", ge=1, le=10_000),
                             checks.integer(height, "height", ge=1, le=10_000),
                             checks.number(pixels_per_meter, "pixels_per_meter", gt=0))
        compile_ahead_for(self.num_envs)  # a cold numba cache: the stepper compiles meanwhile
        self.config = EnvConfig.for_task(self.task, **kwargs)
        self._core = EnvCore(self.config, self.num_envs)
        fps = 1.0 / self.config.dt
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode,
                         "render_fps": int(round(fps)) if abs(fps - round(fps)) < 1e-9
                         else fps}
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self.config.action_dim,),
                                              dtype=np.float32)
        lo, hi = observation_bounds(self.config.include_x, self.task.observation_extras)
        self.single_observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._actions = np.zeros((self.num_envs, self.config.action_dim))
        self._renderers: list | None = None
        self._traces = [[] for _ in range(self.num_envs)]
        self._needs_reset = True

    # --- properties ----------------------------------------------------------------
    @property
    def dt(self) -> float:
        return self.config.dt

    @property
    def batch(self):
        """The BodyBatch of all sub-environments' bodies (for inspection)."""
        return self._core.batch

    @property
    def core(self) -> EnvCore:
        """The arithmetic of the step (observation rows, step terms) for inspection."""
        return self._core

    @property
    def rngs(self) -> list[np.random.Generator | None]:
        """The per-env random generators (the reset noise of env i is drawn from rngs[i])."""
        return self._rngs

    @property
    def rest_clearance(self) -> float:
        return self._core.rest_clearance

    # --- reset -----------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None):
        if self.closed:
            raise closed_error("reset")
        options = check_options(options, ("reset_mask",))
        n = self.num_envs
        if seed is None or not isinstance(seed, (list, tuple, np.ndarray)):
            first = check_seed(seed)
            seeds: list[int | None] = [None if first is None else first + i for i in range(n)]
        else:
            seeds = [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
            if len(seeds) != n:
                raise ValueError(f"seed must be None, a non-negative integer or a list of {n} "
                                 f"such seeds (None allowed), got a list of {len(seeds)}")
        mask = np.ones(n, dtype=np.bool_)
        if self._needs_reset and options and "reset_mask" in options:
            raise ResetNeeded("Cannot call reset(options={'reset_mask': ...}) before a full "
                              "reset()")
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=np.bool_)
            if mask.shape != (n,):
                raise ValueError(f"options['reset_mask'] must have shape ({n},)")
        idx = np.flatnonzero(mask)
        for i in idx:
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
        self._reset_bodies(idx)
        self._autoreset[idx] = False
        self._needs_reset = False
        return self._core.obs.copy(), self._reset_info()

    def _reset_bodies(self, idx: np.ndarray) -> None:
        self._core.reset(idx, [self._rngs[i] for i in idx])
        self._elapsed[idx] = 0
        for i in idx:
            self._traces[i] = []

    def _reset_info(self) -> dict[str, Any]:
        return _with_masks(self._core.info_arrays(reset=True), self.num_envs)

    # --- step ------------------------------------------------------------------
    def step(self, actions):
        if self.closed:
            raise closed_error("step")
        if self._needs_reset:
            raise ResetNeeded("Cannot call env.step() before calling env.reset()")
        a = check_actions(actions, self._actions.shape, "actions")
        g = self._core
        n = self.num_envs
        resetting = self._autoreset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP \
            else np.zeros(n, dtype=np.bool_)
        any_reset = bool(resetting.any())
        if any_reset:
            if not np.isfinite(a).all():  # checked before anything changes
                raise ValueError("action contains NaN or inf; actions must be finite "
                                 "(values outside [-1, 1] are clipped)")
            self._reset_bodies(np.flatnonzero(resetting))
            status = g.step(a, ~resetting)
        else:
            status = g.step(a)
        terms = g.terms
        self._elapsed += 1
        failed = status != 0
        terminated = g.terminated.copy()
        truncated = failed.copy()
        if self.max_episode_steps is not None:
            truncated |= self._elapsed >= self.max_episode_steps
        rewards = terms[:, layout.T_REWARD].copy()
        if any_reset:
            rewards[resetting] = 0.0
            truncated[resetting] = False
            terminated[resetting] = False
            self._elapsed[resetting] = 0
        info = self._step_info(status)
        obs = g.obs.copy()
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._autoreset = done
        elif self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            idx = np.flatnonzero(done)
            final_obs = np.empty(n, dtype=object)
            for i in idx:
                final_obs[i] = obs[i].copy()
            info["final_obs"] = final_obs
            info["_final_obs"] = done.copy()
            info["final_info"] = {k: v.copy() for k, v in info.items()
                                  if not k.startswith("_") and k != "final_obs"}
            info["_final_info"] = done.copy()
            self._reset_bodies(idx)
            obs[idx] = g.obs[idx]
        if self.render_mode is not None:
            for i in range(n):
                tr = self._traces[i]
                tr.append((float(terms[i, layout.T_X]), float(terms[i, layout.T_Y])))
                if len(tr) > TRACE_LENGTH:
                    del tr[0]
        return obs, rewards, terminated, truncated, info

    def _step_info(self, status: np.ndarray) -> dict[str, Any]:
        info = self._core.info_arrays()
        info["time"] = self._core.batch.t.copy()
        info["integration_failed"] = status != 0
        info["integrator_status"] = status.copy()
        return _with_masks(info, self.num_envs)

    # --- rendering -------------------------------------------------------------
    def render(self):
        if self.closed:
            raise closed_error("render")
        if self.render_mode is None:
            gym.logger.warn("You are calling render method without specifying any render mode. "
                            "You can specify the render_mode at initialization, e.g. "
                            f'gym.make_vec("{self.task.env_id}", num_envs={self.num_envs}, '
                            'vectorization_mode="vector_entry_point", render_mode="rgb_array")')
            return None
        from contractile_gym.envs.view import body_scene
        from contractile_gym.rendering import Renderer

        if self._renderers is None:
            w, h, ppm = self._render_args
            self._renderers = [Renderer(width=w, height=h, pixels_per_meter=ppm,
                                        render_mode="rgb_array",
                                        fps=float(self.metadata["render_fps"]), follow=True)
                               for _ in range(self.num_envs)]
        g = self._core
        frames = []
        for i, r in enumerate(self._renderers):
            tr = np.array(self._traces[i]) if len(self._traces[i]) > 1 else None
            scene = body_scene(g, i, tr, f"{self.task.name} env {i}")
            frames.append(r.render(scene))
        return tuple(frames)

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderers is not None:
            for r in self._renderers:
                r.close()
            self._renderers = None


def _with_masks(info: dict[str, Any], n: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in info.items():
        out[k] = v
        out["_" + k] = np.ones(n, dtype=np.bool_)
    return out
