"""The arithmetic every environment shares: N bodies of one task stepped together.

:class:`EnvCore` holds the :class:`~contractile_gym.physics.batch.BodyBatch` of an env's
bodies and turns actions into drives (:mod:`contractile_gym.physics.model.actuation`), advances
the batch, and computes observations, step terms and the task's reward.  The single
environment is a core of one body, the native vector environment a core of N, so both
run the same arithmetic (bit for bit).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from contractile_gym.envs.env_config import EnvConfig
from contractile_gym.envs.features import features
from contractile_gym.envs.randomize import Randomizer
from contractile_gym.physics.batch import STATUS_MESSAGES, BodyBatch
from contractile_gym.physics.model import actuation, layout
from contractile_gym.physics.model.state import initial_state
from contractile_gym.physics.rest import rest_state
from contractile_gym.physics.speed import compile_ahead

# info keys every task reports -> their step-terms column (the first NT_INFO, in order, so
# one slice gives them all)
COMMON_INFO = {
    "x_position": layout.T_X,
    "y_position": layout.T_Y,
    "x_velocity": layout.T_X_VELOCITY,
    "y_velocity": layout.T_Y_VELOCITY,
    "clearance": layout.T_CLEARANCE,
    "power": layout.T_POWER,
    "energy": layout.T_ENERGY,
    "reward_ctrl": layout.T_REWARD_CTRL,
    "drive_scale": layout.T_DRIVE_SCALE,
    "couple_scale": layout.T_COUPLE_SCALE,
    "power_scale": layout.T_POWER_SCALE,
    # the energy balance since the reset (J per m of depth): the integrator's residual is
    # energy - energy(reset) + energy_dissipated - actuator_work, against energy_scale
    "energy_dissipated": layout.T_DISSIPATED,
    "actuator_work": layout.T_WORK,
    "energy_scale": layout.T_ENERGY_SCALE,
}
_INFO_NAMES = tuple(COMMON_INFO)
# every step term by name: the record a task's reward reads and writes, one per body
# (a view of the (N, NT) terms array, so reading a field by name costs what indexing did)
STEP_TERM_COLUMNS = {**COMMON_INFO, "vx": layout.T_VX, "vy": layout.T_VY,
                     "rest_clearance": layout.T_REST_CLEARANCE, "reward": layout.T_REWARD,
                     "adhesion": layout.T_ADHESION}
assert sorted(STEP_TERM_COLUMNS.values()) == list(range(layout.NT))
STEP_TERMS = np.dtype({"names": list(STEP_TERM_COLUMNS), "formats": ["f8"] * layout.NT,
                       "offsets": [8 * c for c in STEP_TERM_COLUMNS.values()],
                       "itemsize": 8 * layout.NT})
assert list(COMMON_INFO.values()) == list(range(layout.NT_INFO))
RESET_INFO = ("x_position", "y_position", "clearance", "energy", "energy_dissipated",
              "actuator_work", "energy_scale")


# increments in which a step spreads a change of the adhesion level: with Climb's impact
# damping 3 keep a release as gentle as 10 (nearest point 0.54 mm either way, releasing
# 70 % of the well) at half the cost of random actions
ADHESION_PIECES = 3


def status_message(code: int) -> str:
    return STATUS_MESSAGES.get(int(code), "ok")


def check_actions(action, shape: tuple[int, ...], name: str = "action") -> np.ndarray:
    """``action`` as a float64 array of exactly ``shape``; real numbers only (float or
    integer dtypes, as ``action_space.sample()`` or a float array gives): a bool,
    complex, string or object array, or another shape, is a ValueError saying what is
    expected.  NaN and inf are refused by :meth:`EnvCore.step`."""
    try:
        a = np.asarray(action)
    except (TypeError, ValueError):
        a = None
    if a is not None and a.shape == shape and a.dtype.kind in "fiu":  # the hot path
        return a.astype(np.float64, copy=False)
    expected = f"a real (float or int) array of shape {shape} such as action_space.sample()"
    if a is None:
        raise ValueError(f"{name} must be {expected}, got {type(action).__name__}")
    if a.dtype.kind not in "fiu":
        raise ValueError(f"{name} must be {expected}, got dtype {a.dtype}")
    raise ValueError(f"{name} must be {expected}, got shape {a.shape}")


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """``seed`` as Gymnasium's ``Env.reset`` takes it: None or a non-negative integer (a
    NumPy integer is converted); a bool or anything else is a ValueError."""
    if seed is None:
        return None
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)) \
            and seed >= 0:
        return int(seed)
    raise ValueError(f"{name} must be None or a non-negative integer, got {seed!r}")


def check_options(options: Any, known: tuple[str, ...]) -> dict[str, Any]:
    """``reset(options=...)`` as a dict whose keys are all ``known`` (None: empty); an
    unknown key is a ValueError naming the known ones, not ignored."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict or None, got {type(options).__name__}")
    unknown = sorted(str(k) for k in options if k not in known)
    if unknown:
        allowed = ", ".join(repr(k) for k in known) if known else "none"
        raise ValueError(f"unknown reset option {unknown[0]!r} (known: {allowed})")
    return options


def closed_error(method: str) -> Exception:
    from gymnasium.error import ClosedEnvironmentError

    return ClosedEnvironmentError(f"Cannot call {method}() on a closed environment; make a "
                                  "new one")


class EnvCore:
    """N bodies of one configuration and task, stepped together."""

    def __init__(self, config: EnvConfig, n: int) -> None:
        self.config = config
        self.task = config.task
        self.n = int(n)
        model = config.model
        self.model = model
        # the bodies' states are the rest state, set once it is settled (below)
        self.batch = BodyBatch([model] * self.n, np.zeros((self.n, layout.NY)), tol=config.tol,
                               max_steps=config.max_substeps)
        self.drive0 = self.batch.drive[0].copy()
        self.command = (actuation.COMMAND_CONTRACTION if config.action_mode == "contraction"
                        else actuation.COMMAND_COUPLE)
        self.max_drive = (config.max_rate if self.command == actuation.COMMAND_CONTRACTION
                          else config.max_couple)
        self.frob2_max = actuation.frob2_limit(config.stretch_limit)
        self.couple_max = config.max_reactive_couple or math.inf  # inf: no bound
        self.power_max = config.max_power or math.inf
        self.factors = np.ones((self.n, actuation.NFACTORS))
        self.dt = config.dt
        w = np.zeros(layout.NW)
        w[layout.W_CTRL] = config.ctrl_cost_weight
        w[layout.W_WEIGHT] = config.weight
        w[layout.W_ABS_POWER] = 1.0 if config.power_cost == "absolute" else 0.0
        w[layout.W_DT] = self.dt
        self.w = w
        # randomized bodies (envs/randomize.py): each lane's model and what follows from it
        ranges = config.ranges
        self.randomizer = (Randomizer(ranges, config.drawn_model, config.level_model,
                                      config.gravity) if ranges else None)
        self.draw_names = tuple(f"randomized_{r.name}" for r in ranges)
        self.draws = np.full((self.n, len(ranges)), np.nan)  # set by each lane's reset
        self.models = [model] * self.n
        self.weights = np.full(self.n, config.weight)
        if ranges:
            w[layout.W_WEIGHT] = 1.0  # the cost is divided by each lane's weight in _measure
        self.task_params = self.task.params(config.task_values)
        self._reward = self.task.reward
        self.include_x = config.include_x
        self.obs_dim = (17 if self.include_x else 16) + len(self.task.observation_extras)
        self.obs = np.zeros((self.n, self.obs_dim), dtype=np.float32)
        self.terms = np.zeros((self.n, layout.NT))
        self.step_terms = self.terms.view(STEP_TERMS)[:, 0]  # (N,) records on the same memory
        self.task_terms = np.zeros((self.n, len(self.task.term_names)))
        self.task_state = np.zeros((self.n, len(self.task.state_names)))
        self.terminated = np.zeros(self.n, dtype=np.bool_)
        # the adhesion channel: the last action entry a sets beta_a = level * adhesion_max,
        # level = (a + 1) / 2
        self.adhesion_channel = self.task.adhesion_channel
        self.adhesion_max = np.full(self.n, config.adhesion_max)  # per lane: it may be drawn
        self.adhesion0 = 1.0 if config.adhesion_max > 0 else 0.0  # episodes start adhered
        self.adhesion = np.full(self.n, self.adhesion0)
        self._commands = np.zeros((self.n, config.command_dim))
        self.prev = np.zeros((self.n, 3))
        self.reset_ref = np.zeros((self.n, layout.NR))
        self.scale = np.ones(self.n)
        self.all_active = np.ones(self.n, dtype=np.bool_)
        self.rows = np.zeros((self.n, layout.NO))
        self.rest_clearances = np.zeros(self.n)
        # settled on a level support; on a cold numba cache the settling waits for the
        # stepper to compile (physics/speed/compile_ahead.py): the step's kernels compile meanwhile
        with compile_ahead.meanwhile(self._compile_step_kernels):
            self.rest = rest_state(config.rest_model)
        self.batch.state[:] = self.rest
        self.rests = np.tile(self.rest, (self.n, 1))
        self.rows = self.batch.observe()
        self.rest_clearance = float(self.rows[0, layout.O_MIN_DISTANCE])
        self.rest_clearances[:] = self.rest_clearance

    def _compile_step_kernels(self) -> None:
        """Call the step's compiled kernels with no body active: they compile (or load
        from the cache) and change nothing."""
        idle = np.zeros(self.n, dtype=np.bool_)
        self._command(np.zeros((self.n, self.config.action_dim)), idle)
        self._measure(idle)

    # --- reset -------------------------------------------------------------------
    def initial_state(self, rng: np.random.Generator, i: int = 0) -> np.ndarray:
        """Body ``i``'s resting state with uniform noise of half-width reset_noise_scale on
        the angle (rad), the shear kappa, the velocities (in units of sqrt(g d0)) and the
        rotation / stretch rates (in units of sqrt(g d0) / R); the body is then placed
        with its nearest point at the resting clearance."""
        s = self.config.reset_noise_scale
        u = rng.uniform(-s, s, size=7)
        r = self.rests[i]
        if s == 0.0:
            return r.copy()
        model = self.models[i]
        v = math.sqrt(self.config.gravity * model.contact.d0)  # m/s, velocity noise scale
        w = v / float(model.shape.radius)
        return initial_state(
            model, position=(0.0, float(r[layout.Q_Y])), clearance=self.rest_clearances[i],
            angle=float(r[layout.Q_TH] + u[0]), kappa=float(r[layout.Q_KA] + u[1]),
            chi=float(r[layout.Q_CH]), velocity=(float(u[2] * v), float(u[3] * v)),
            angular_velocity=float(u[4] * w), kappa_rate=float(u[5] * w),
            chi_rate=float(u[6] * w))

    def reset(self, indices, rngs) -> None:
        """Reset the bodies ``indices`` (rngs[k] draws the body, if randomized, then the
        noise of indices[k])."""
        b = self.batch
        if self.adhesion_channel:  # back to level 1 first: the reset state replaces the
            idx = np.asarray(list(indices), dtype=np.int64)  # work this books
            self.adhesion[idx] = self.adhesion0
            b.set_adhesion(self.adhesion0 * self.adhesion_max[idx], idx)
        for i, rng in zip(indices, rngs, strict=True):
            if self.randomizer is not None:
                self._draw_body(i, rng)
            y = self.initial_state(rng, i)
            b.reset_body(i, y)
            b.drive[i] = self.drive0
            self.prev[i] = (y[layout.Q_X], y[layout.Q_Y], y[layout.Z_WORK])
            self.scale[i] = 1.0
            self.factors[i] = 1.0
            self.terminated[i] = False
            if self.task.reset_state is not None:
                self.task_state[i] = self.task.reset_state(rng, self.config.task_values)
        self.rows = b.observe()
        for i in indices:
            o = self.rows[i]
            self.reset_ref[i] = (o[layout.O_GRAVITY], o[layout.O_CONTACT],
                                 o[layout.O_DISSIPATED], o[layout.O_WORK], 0.0)
        active = np.zeros(self.n, dtype=np.bool_)
        active[list(indices)] = True
        self._measure(active)

    def _draw_body(self, i: int, rng: np.random.Generator) -> None:
        d = self.randomizer.draw(rng)
        self.batch.set_model(i, d.model, d.packed)
        self.models[i] = d.model
        self.rests[i] = d.rest
        self.rest_clearances[i] = d.rest_clearance
        self.weights[i] = d.weight
        self.adhesion_max[i] = d.adhesion_max
        self.draws[i] = d.values

    # --- step --------------------------------------------------------------------
    def step(self, actions: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
        """Apply ``actions`` (N, A) float64 to the active bodies and advance them one
        control interval (inactive ones stay put).  Returns the status per body."""
        b = self.batch
        if active is None:
            active = self.all_active
            duration = self.dt
        else:
            duration = np.where(active, self.dt, 0.0)
        self._command(actions, active)
        if self.adhesion_channel:
            status = self._advance_with_adhesion(actions[:, -1], active, duration)
        else:
            status = b.advance(duration, raise_on_failure=False)
        self.rows = b.observe()
        self._measure(active)
        return status

    def _command(self, actions: np.ndarray, active: np.ndarray) -> None:
        """Set the drives of the ``active`` bodies from their actions (but the adhesion
        entry): physics.actuation.apply_commands."""
        b = self.batch
        commands = actions
        if self.adhesion_channel:
            commands = self._commands
            commands[:] = actions[:, :-1]
        if not actuation.apply_commands(commands, active, self.command, b.t, b.state, b.prm,
                                        b.drive, self.max_drive, self.frob2_max, self.dt,
                                        self.scale, self.couple_max, self.power_max,
                                        self.factors):
            raise ValueError("action contains NaN or inf; actions must be finite "
                             "(values outside [-1, 1] are clipped)")

    def _advance_with_adhesion(self, levels: np.ndarray, active: np.ndarray,
                               duration) -> np.ndarray:
        """Advance one control interval while the adhesion level of the active bodies moves
        to (a + 1) / 2 of their adhesion entries ``a`` (clipped to [-1, 1]) over the
        interval (BodyBatch.ramp_adhesion)."""
        if not np.isfinite(levels).all():
            raise ValueError("action contains NaN or inf; actions must be finite "
                             "(values outside the bounds are clipped)")
        new = 0.5 * (np.clip(levels, -1.0, 1.0) + 1.0)
        changed = active & (new != self.adhesion)
        if not changed.any():
            return self.batch.advance(duration, raise_on_failure=False)
        self.adhesion[changed] = new[changed]
        return self.batch.ramp_adhesion(self.adhesion * self.adhesion_max, changed, duration,
                                        pieces=ADHESION_PIECES)

    def _measure(self, active: np.ndarray) -> None:
        features(self.rows, self.batch.state, self.prev, self.reset_ref, active,
                 self.include_x, self.w, self.scale, self.factors, self.rest_clearances,
                 self.obs, self.terms)
        if self.randomizer is not None:  # w holds weight 1: the lane's own weight here
            self.terms[active, layout.T_REWARD_CTRL] /= self.weights[active]
        self.terms[:, layout.T_ADHESION] = self.adhesion
        self._reward(self.step_terms, active, self.task_params, self.task_state,
                     self.task_terms, self.obs, self.terminated)

    # --- info --------------------------------------------------------------------
    def info_of(self, i: int) -> dict[str, float]:
        """The info keys of body ``i`` as floats (one env's step info)."""
        info = dict(zip(_INFO_NAMES, self.terms[i, :layout.NT_INFO].tolist(),
                        strict=True))
        info.update(zip(self.task.term_names, self.task_terms[i].tolist(), strict=True))
        info.update(zip(self.draw_names, self.draws[i].tolist(), strict=True))
        return info

    def info_arrays(self, reset: bool = False) -> dict[str, np.ndarray]:
        """The info keys of every body as arrays (copies): the common ones, then the
        task's terms (or, after a reset, the reset keys), then the randomized draws."""
        t = self.terms
        draws = {name: self.draws[:, j].copy() for j, name in enumerate(self.draw_names)}
        if reset:
            return {**{k: t[:, COMMON_INFO[k]].copy() for k in RESET_INFO}, **draws}
        info: dict[str, Any] = {k: t[:, col].copy() for k, col in COMMON_INFO.items()}
        for j, name in enumerate(self.task.term_names):
            info[name] = self.task_terms[:, j].copy()
        info.update(draws)
        return info
