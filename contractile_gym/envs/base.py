"""Shared machinery of the environments: parameters, the body group, the base ``Env``.

* :class:`EnvConfig` - every constructor keyword of the environments, validated (a bad
  value raises ``ValueError`` naming the keyword), with the task-dependent defaults
  resolved.  It builds the :class:`~contractile_gym.physics.params.BodyModel`.
* :class:`BodyGroup` - N bodies of one configuration in one
  :class:`~contractile_gym.physics.batch.BodyBatch`: reset with noise, apply actions,
  advance, observe, reward.  The single environment is a group of one, the native
  vector environment a group of N, so both run the same arithmetic.
* :class:`ContractileEnv` - the ``gymnasium.Env`` both tasks derive from.

See ``docs/envs.md`` for the tables of observations, actions, rewards and defaults.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from contractile_gym.envs import kernels as K
from contractile_gym.physics import actuation, layout
from contractile_gym.physics.batch import DEFAULT_TOL, STATUS_MESSAGES, BodyBatch
from contractile_gym.physics.params import BodyModel, Contact, Drive, Material, Support
from contractile_gym.physics.shapes import disk, square
from contractile_gym.physics.state import initial_state

SETTLE_SECONDS = 1.5  # damped settling of the resting state (see rest_state)
SETTLE_BETA_D_AT_D0 = 2.5e5  # Pa s/m, impact damping used only while settling (nu_d = 2)
SETTLE_TOL = 1e-7

# task-dependent defaults (None in EnvConfig means "take these")
DEFAULT_ACTION_MODE = {"crawl": "contraction", "jump": "couple"}
DEFAULT_MU_V = {"contraction": 1.0e2, "couple": 1.0e6}
DEFAULT_CTRL_COST_WEIGHT = {"contraction": 0.02, "couple": 1.0e-4}
TASK_ONLY = {
    "forward_reward_weight": ("crawl", 1.0),
    "forward_direction": ("crawl", 1.0),
    "height_reward_weight": ("jump", 10.0),
    "rise_reward_weight": ("jump", 1.0),
}


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _positive(name: str, value: Any) -> float:
    v = _number(name, value)
    if not v > 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def _nonnegative(name: str, value: Any) -> float:
    v = _number(name, value)
    if not v >= 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def _integer(name: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return int(value)


@dataclass(frozen=True)
class EnvConfig:
    """All constructor keywords of the environments (see docs/envs.md for why these values).

    ``None`` means a default that depends on the task or the action mode.
    """

    task: str = "crawl"
    action_mode: str | None = None  # crawl: "contraction", jump: "couple"
    # body
    shape: str = "disk"  # "disk" (diameter = size) or "square" (edge = size)
    size: float = 1.0  # m
    density: float = 400.0  # kg/m^3
    c1: float = 6.0e4  # Pa, neo-Hookean modulus
    mu: float = 100.0  # Pa s, viscosity
    mu_v: float | None = None  # Pa s; contraction: 1e2, couple: 1e6
    gravity: float = 9.81  # m/s^2, downward, floor horizontal
    # contact
    d0: float = 0.002  # m, contact length (a flat face rests at d0)
    nu_r: int = 8
    alpha_r: float | None = None  # None: calibrated on d0
    nu_f: int = 6
    beta_f_at_d0: float = 1.6e9  # Pa s/m: beta_f = beta_f_at_d0 * d0**nu_f
    nu_d: int = 2
    beta_d_at_d0: float = 0.0  # Pa s/m: beta_d = beta_d_at_d0 * d0**nu_d
    # control
    frame_dt: float = 0.005  # s
    frame_skip: int = 4  # control interval dt = frame_dt * frame_skip
    max_rate: float = 2.0  # 1/s, contraction mode: |X_ij| <= max_rate
    max_couple: float | None = None  # Pa, couple mode; None: max_rate * mu_v
    stretch_limit: float = 1.3  # principal stretches of G kept in [1/limit, limit]
    tol: float = DEFAULT_TOL  # integrator tolerance (relative; docs/envs.md "Tolerance")
    max_substeps: int = 200_000  # integrator steps per control interval before failing
    reset_noise_scale: float = 0.01
    # reward
    ctrl_cost_weight: float | None = None  # contraction: 0.02, couple: 1e-4
    power_cost: str = "positive"  # "positive": max(P, 0); "absolute": |P|
    forward_reward_weight: float | None = None  # crawl only (1.0)
    forward_direction: float | None = None  # crawl only: +1 (to +x) or -1
    height_reward_weight: float | None = None  # jump only (10 per m)
    rise_reward_weight: float | None = None  # jump only (1 s/m)
    exclude_current_positions_from_observation: bool = True

    def __post_init__(self) -> None:  # noqa: C901 - one check per keyword
        set_ = object.__setattr__
        if self.task not in ("crawl", "jump"):
            raise ValueError(f"task must be 'crawl' or 'jump', got {self.task!r}")
        mode = DEFAULT_ACTION_MODE[self.task] if self.action_mode is None else self.action_mode
        if mode not in ("contraction", "couple"):
            raise ValueError(f"action_mode must be 'contraction' or 'couple', got {mode!r}")
        set_(self, "action_mode", mode)
        if self.shape not in ("disk", "square"):
            raise ValueError(f"shape must be 'disk' or 'square', got {self.shape!r}")
        for name in ("size", "density", "c1", "gravity", "d0", "frame_dt", "max_rate"):
            set_(self, name, _positive(name, getattr(self, name)))
        for name in ("mu", "beta_f_at_d0", "beta_d_at_d0", "reset_noise_scale"):
            set_(self, name, _nonnegative(name, getattr(self, name)))
        set_(self, "mu_v", DEFAULT_MU_V[mode] if self.mu_v is None
             else _positive("mu_v", self.mu_v))
        if self.alpha_r is not None:
            set_(self, "alpha_r", _positive("alpha_r", self.alpha_r))
        set_(self, "nu_r", _integer("nu_r", self.nu_r, 2, 24))
        set_(self, "nu_f", _integer("nu_f", self.nu_f, 1, 24))
        set_(self, "nu_d", _integer("nu_d", self.nu_d, 1, 24))
        set_(self, "frame_skip", _integer("frame_skip", self.frame_skip, 1, 10_000))
        set_(self, "max_substeps", _integer("max_substeps", self.max_substeps, 1, 10**9))
        set_(self, "max_couple", self.max_rate * self.mu_v if self.max_couple is None
             else _positive("max_couple", self.max_couple))
        lim = _number("stretch_limit", self.stretch_limit)
        if not 1.0 < lim <= 3.0:
            raise ValueError(f"stretch_limit must lie in (1, 3], got {self.stretch_limit!r}")
        set_(self, "stretch_limit", lim)
        tol = _number("tol", self.tol)
        if not 1e-10 <= tol <= 1e-1:
            raise ValueError(f"tol must lie in [1e-10, 0.1], got {self.tol!r}")
        set_(self, "tol", tol)
        if self.reset_noise_scale > 0.2:
            raise ValueError(f"reset_noise_scale must be <= 0.2, got {self.reset_noise_scale!r}")
        set_(self, "ctrl_cost_weight", DEFAULT_CTRL_COST_WEIGHT[mode]
             if self.ctrl_cost_weight is None
             else _nonnegative("ctrl_cost_weight", self.ctrl_cost_weight))
        if self.power_cost not in ("positive", "absolute"):
            raise ValueError(f"power_cost must be 'positive' or 'absolute', got "
                             f"{self.power_cost!r}")
        if not isinstance(self.exclude_current_positions_from_observation, (bool, np.bool_)):
            raise ValueError("exclude_current_positions_from_observation must be True or False, "
                             f"got {self.exclude_current_positions_from_observation!r}")
        for name, (task, default) in TASK_ONLY.items():
            value = getattr(self, name)
            if task != self.task:
                if value is not None:
                    raise ValueError(f"{name} applies to the {task} task only")
                continue
            set_(self, name, default if value is None else _number(name, value))
        if self.task == "crawl" and self.forward_direction not in (1.0, -1.0):
            raise ValueError(f"forward_direction must be +1 or -1, got {self.forward_direction!r}")
        if self.task == "jump":
            for name in ("height_reward_weight", "rise_reward_weight"):
                _nonnegative(name, getattr(self, name))
        # the model itself (its own checks cannot fail after the ones above)
        set_(self, "_model", self._build_model())

    # --- derived -------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """The control interval (s): one env step."""
        return self.frame_dt * self.frame_skip

    @property
    def model(self) -> BodyModel:
        return self._model  # type: ignore[attr-defined]

    @property
    def action_dim(self) -> int:
        return 3 if self.action_mode == "contraction" else 2

    @property
    def include_x(self) -> bool:
        return not self.exclude_current_positions_from_observation

    @property
    def weight(self) -> float:
        """m |g| (N per m depth): the power is divided by it in the control cost."""
        return self.model.mass * self.gravity

    def _build_model(self) -> BodyModel:
        shape = disk(self.size) if self.shape == "disk" else square(self.size)
        d0 = self.d0
        drive = Drive(kind="contraction_rate" if self.action_mode == "contraction" else "couple")
        return BodyModel(
            shape=shape,
            material=Material(density=self.density, c1=self.c1, mu=self.mu, mu_v=self.mu_v),
            contact=Contact(d0=d0, nu_r=self.nu_r, alpha_r=self.alpha_r,
                            nu_f=self.nu_f, beta_f=self.beta_f_at_d0 * d0**self.nu_f,
                            nu_d=self.nu_d, beta_d=self.beta_d_at_d0 * d0**self.nu_d),
            support=Support(),
            gravity=(0.0, -self.gravity),
            drive=drive,
        )

    def public_dict(self) -> dict[str, Any]:
        """The resolved keywords (what the env really uses)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {k: v for k, v in d.items() if v is not None}


# --------------------------------------------------------------------------- rest state
_REST_CACHE: dict[bytes, np.ndarray] = {}


def rest_state(model: BodyModel) -> np.ndarray:
    """The state row of the body at rest on the floor, G = I, all rates zero.

    Found by letting the passive body settle for SETTLE_SECONDS from a flat-face
    clearance of d0 with extra impact damping (which does not move the equilibrium),
    then zeroing the rates.  Cached per parameter set.
    """
    prm, iprm, verts, _ = model.pack()
    key = prm.tobytes() + iprm.tobytes() + verts.tobytes()
    hit = _REST_CACHE.get(key)
    if hit is not None:
        return hit.copy()
    c = model.contact
    settle = dataclasses.replace(
        model, drive=Drive(kind="passive"),
        contact=dataclasses.replace(c, nu_d=2, beta_d=SETTLE_BETA_D_AT_D0 * c.d0**2))
    y0 = initial_state(settle, clearance=c.d0)
    batch = BodyBatch([settle], y0[None], tol=SETTLE_TOL)
    batch.advance(SETTLE_SECONDS)
    y = batch.state[0].copy()
    for i in (layout.V_X, layout.V_Y, layout.V_TH, layout.V_KA, layout.V_CH):
        y[i] = 0.0
    y[layout.Q_X] = 0.0
    y[layout.Z_DISSIPATED] = 0.0
    y[layout.Z_WORK] = 0.0
    _REST_CACHE[key] = y
    return y.copy()


# --------------------------------------------------------------------------- body group
class BodyGroup:
    """N bodies of one configuration, stepped together (the core of every env here)."""

    def __init__(self, config: EnvConfig, n: int) -> None:
        self.config = config
        self.n = int(n)
        model = config.model
        self.model = model
        self.rest = rest_state(model)
        states = np.tile(self.rest, (self.n, 1))
        self.batch = BodyBatch([model] * self.n, states, tol=config.tol,
                               max_steps=config.max_substeps)
        self.drive0 = self.batch.drive[0].copy()
        self.rest_clearance = float(self.batch.observe()[0, layout.O_MIN_DISTANCE])
        self.command = (actuation.COMMAND_CONTRACTION if config.action_mode == "contraction"
                        else actuation.COMMAND_COUPLE)
        self.task = K.TASK_CRAWL if config.task == "crawl" else K.TASK_JUMP
        self.max_drive = (config.max_rate if self.command == actuation.COMMAND_CONTRACTION
                          else config.max_couple)
        self.frob2_max = actuation.frob2_limit(config.stretch_limit)
        self.dt = config.dt
        w = np.zeros(K.NW)
        w[K.W_FORWARD] = config.forward_reward_weight or 0.0
        w[K.W_DIRECTION] = config.forward_direction or 0.0
        w[K.W_HEIGHT] = config.height_reward_weight or 0.0
        w[K.W_RISE] = config.rise_reward_weight or 0.0
        w[K.W_CTRL] = config.ctrl_cost_weight
        w[K.W_REST_CLEARANCE] = self.rest_clearance
        w[K.W_WEIGHT] = config.weight
        w[K.W_ABS_POWER] = 1.0 if config.power_cost == "absolute" else 0.0
        w[K.W_DT] = self.dt
        self.w = w
        self.include_x = config.include_x
        self.obs_dim = 17 if self.include_x else 16
        self.obs = np.zeros((self.n, self.obs_dim), dtype=np.float32)
        self.terms = np.zeros((self.n, K.NT))
        self.prev = np.zeros((self.n, 3))
        self.scale = np.ones(self.n)
        self.all_active = np.ones(self.n, dtype=np.bool_)
        self.rows = self.batch.observe()
        self._radius = float(model.shape.radius)
        self._vref = math.sqrt(config.gravity * config.d0)  # m/s, velocity noise scale

    # --- reset -------------------------------------------------------------------
    def initial_state(self, rng: np.random.Generator) -> np.ndarray:
        """The resting state with uniform noise of half-width reset_noise_scale on
        the angle (rad), the shear kappa, the velocities (in units of sqrt(g d0)) and the
        rotation / stretch rates (in units of sqrt(g d0) / R); the body is then placed
        with its nearest point at the resting clearance."""
        s = self.config.reset_noise_scale
        u = rng.uniform(-s, s, size=7)
        if s == 0.0:
            return self.rest.copy()
        r = self.rest
        v, w = self._vref, self._vref / self._radius
        y = initial_state(
            self.model, position=(0.0, float(r[layout.Q_Y])), clearance=self.rest_clearance,
            angle=float(r[layout.Q_TH] + u[0]), kappa=float(r[layout.Q_KA] + u[1]),
            chi=float(r[layout.Q_CH]), velocity=(float(u[2] * v), float(u[3] * v)),
            angular_velocity=float(u[4] * w), kappa_rate=float(u[5] * w),
            chi_rate=float(u[6] * w))
        return y

    def reset(self, indices, rngs) -> None:
        """Reset the bodies ``indices`` (rngs[k] draws the noise of indices[k])."""
        b = self.batch
        for i, rng in zip(indices, rngs, strict=True):
            y = self.initial_state(rng)
            b.reset_body(i, y)
            b.drive[i] = self.drive0
            self.prev[i] = (y[layout.Q_X], y[layout.Q_Y], y[layout.Z_WORK])
            self.scale[i] = 1.0
        self.rows = b.observe()
        active = np.zeros(self.n, dtype=np.bool_)
        active[list(indices)] = True
        K.features(self.rows, b.state, self.prev, active, self.task, self.include_x, self.w,
                   self.scale, self.obs, self.terms)

    # --- step --------------------------------------------------------------------
    def step(self, actions: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
        """Apply ``actions`` (N, A) float64 to the active bodies and advance them one
        control interval (inactive ones stay put).  Returns the status per body."""
        if not actuation.commands_finite(actions):
            raise ValueError("action contains NaN or inf; actions must be finite "
                             "(values outside [-1, 1] are clipped)")
        b = self.batch
        if active is None:
            active = self.all_active
            duration = self.dt
        else:
            duration = np.where(active, self.dt, 0.0)
        actuation.apply_commands(actions, active, self.command, b.t, b.state, b.prm, b.drive,
                                 self.max_drive, self.frob2_max, self.dt, self.scale)
        status = b.advance(duration, raise_on_failure=False)
        self.rows = b.observe()
        K.features(self.rows, b.state, self.prev, active, self.task, self.include_x, self.w,
                   self.scale, self.obs, self.terms)
        return status


def status_message(code: int) -> str:
    return STATUS_MESSAGES.get(int(code), "ok")


# --------------------------------------------------------------------------- the env
class ContractileEnv(gym.Env):
    """Base of ContractileCrawl and ContractileJump (one body)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    task = "crawl"

    def __init__(self, render_mode: str | None = None, width: int = 480, height: int = 320,
                 pixels_per_meter: float = 120.0, trace_length: int = 500,
                 **kwargs: Any) -> None:
        self.config = EnvConfig(task=self.task, **kwargs)
        self._group = BodyGroup(self.config, 1)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} "
                             f"or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._render_size = (_integer("width", width, 1, 10_000),
                             _integer("height", height, 1, 10_000))
        self._ppm = _positive("pixels_per_meter", pixels_per_meter)
        self._trace_length = _integer("trace_length", trace_length, 0, 10**6)
        fps = 1.0 / self.config.dt
        self.metadata = {**type(self).metadata,
                         "render_fps": int(round(fps)) if abs(fps - round(fps)) < 1e-9 else fps}
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.config.action_dim,),
                                       dtype=np.float32)
        lo, hi = K.observation_bounds(self.config.include_x)
        self.observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self._action = np.zeros((1, self.config.action_dim))
        self._trace: deque = deque(maxlen=max(self._trace_length, 1))
        self._renderer = None

    # --- properties ------------------------------------------------------------
    @property
    def dt(self) -> float:
        """The control interval (s) = frame_dt * frame_skip."""
        return self.config.dt

    @property
    def model(self) -> BodyModel:
        return self.config.model

    @property
    def batch(self) -> BodyBatch:
        """The one-body BodyBatch behind this environment (for inspection)."""
        return self._group.batch

    @property
    def rest_clearance(self) -> float:
        return self._group.rest_clearance

    # --- gym API -----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._group.reset([0], [self.np_random])
        self._trace.clear()
        self._trace.append((float(self._group.terms[0, K.T_X]),
                            float(self._group.terms[0, K.T_Y])))
        if self._renderer is not None:
            self._renderer.reset_camera()
        if self.render_mode == "human":
            self.render()
        return self._group.obs[0].copy(), self._reset_info()

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (self.config.action_dim,):
            a = a.reshape(-1)
            if a.shape != (self.config.action_dim,):
                raise ValueError(f"action must have shape ({self.config.action_dim},), got "
                                 f"{np.shape(action)}")
        self._action[0] = a
        status = int(self._group.step(self._action)[0])
        failed = status != layout.STATUS_OK
        t = self._group.terms[0]
        if self._trace_length:
            self._trace.append((float(t[K.T_X]), float(t[K.T_Y])))
        info = self._step_info(t)
        info["integration_failed"] = failed
        info["integrator_status"] = status
        if failed:
            info["integrator_message"] = status_message(status)
        if self.render_mode == "human":
            self.render()
        return self._group.obs[0].copy(), float(t[K.T_REWARD]), False, failed, info

    def _reset_info(self) -> dict[str, Any]:
        t = self._group.terms[0]
        return {"x_position": float(t[K.T_X]), "y_position": float(t[K.T_Y]),
                "clearance": float(t[K.T_CLEARANCE]), "energy": float(t[K.T_ENERGY]),
                "time": 0.0}

    def _step_info(self, t: np.ndarray) -> dict[str, Any]:
        """The physical quantities of the step (as MuJoCo v5) and the task's reward terms."""
        return {
            "x_position": float(t[K.T_X]),
            "y_position": float(t[K.T_Y]),
            "x_velocity": float(t[K.T_X_VELOCITY]),
            "y_velocity": float(t[K.T_Y_VELOCITY]),
            "clearance": float(t[K.T_CLEARANCE]),
            "power": float(t[K.T_POWER]),
            "energy": float(t[K.T_ENERGY]),
            **self._task_info(t),
            "reward_ctrl": -float(t[K.T_R_CTRL]),
            "drive_scale": float(t[K.T_DRIVE_SCALE]),
            "time": float(self._group.batch.t[0]),
        }

    def _task_info(self, t: np.ndarray) -> dict[str, Any]:  # overridden per task
        raise NotImplementedError

    # --- rendering ---------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("You are calling render method without specifying any render mode. "
                            "You can specify the render_mode at initialization, e.g. "
                            f'gym.make("{self.spec.id if self.spec else "..."}", '
                            'render_mode="rgb_array")')
            return None
        from contractile_gym.rendering import Renderer, scene_from_state

        if self._renderer is None:
            w, h = self._render_size
            self._renderer = Renderer(width=w, height=h, pixels_per_meter=self._ppm,
                                      render_mode=self.render_mode,
                                      fps=float(self.metadata["render_fps"]), follow=True,
                                      window_title=type(self).__name__)
        g = self._group
        b = g.batch
        trace = np.array(self._trace) if self._trace_length and len(self._trace) > 1 else None
        scene = scene_from_state(
            self.model, b.state[0], g.rows[0], trace=trace, time=float(b.t[0]),
            caption=self._caption(), packed=(b.prm[0], b.iprm[0], b.verts[0]))
        return self._renderer.render(scene)

    def _caption(self) -> str:
        return f"{type(self).__name__} ({self.config.action_mode})"

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_renderer"] = None  # a pygame window or surface does not pickle
        return state
