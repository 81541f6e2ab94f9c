"""Every keyword of an environment, checked, with its defaults resolved.

The body and its contact are described in the run configs' vocabulary
(:func:`contractile_gym.run_config.parse_body`,
:func:`~contractile_gym.run_config.parse_contact`,
docs/config.md): flat keywords (``c1=...``, ``beta_f_at_d0=...``) set single keys, and
``body=`` takes the ``body`` and ``contact`` sections of a run config (a YAML path, a
mapping or a :class:`~contractile_gym.run_config.RunConfig`), so a scenario's body can be
trained on as it is.  A wrong value raises a ``ValueError`` naming the key.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from contractile_gym import checks
from contractile_gym.envs.randomize import Range, check_ranges, parse_ranges
from contractile_gym.envs.task import Task
from contractile_gym.physics.batch import DEFAULT_TOL
from contractile_gym.physics.model import limits
from contractile_gym.physics.model.params import BodyModel, Drive, Support
from contractile_gym.run_config import RunConfig, parse_body, parse_contact
from contractile_gym.yaml_reader import read_yaml

# The environments' standard body: Fig. 6/9's soft disk (1 m, rho 400, c1 6e4 Pa,
# mu 100 Pa s) on a floor with the paper's repulsion (nu_r 8, calibrated so a flat face
# rests at d0 = 2 mm) and viscous friction nu_f = 6 at a tenth of Fig. 9's coefficient
# (1.6e9 Pa s/m at d0: enough grip to crawl, not so much that the body sticks).
STANDARD_BODY = {"shape": "disk", "size": 1.0, "density": 400.0, "c1": 6.0e4, "mu": 100.0}
STANDARD_CONTACT = {"d0": 0.002, "nu_r": 8, "nu_f": 6, "beta_f_at_d0": 1.6e9, "nu_d": 2,
                    "beta_d_at_d0": 0.0}
BODY_KEYS = ("shape", "size", "density", "c1", "mu", "mu_v")
CONTACT_KEYS = ("d0", "nu_r", "alpha_r", "nu_f", "beta_f_at_d0", "nu_d", "beta_d_at_d0",
                "nu_a", "beta_r_over_alpha_r", "beta_a_over_alpha_r")

# defaults that depend on the action mode (None in EnvConfig means "take these")
ACTION_MODES = ("contraction", "couple")
# contraction: G is prescribed, mu_v only sets the reactive couple; couple: mu_v sets how
# fast G follows Q (eq. (24)), 1e6 Pa s lets a couple of a few MPa deform the body in ~1 s
DEFAULT_MU_V = {"contraction": 1.0e2, "couple": 1.0e6}
# the couple mode's power includes the large mu_v |X|^2 dissipation
DEFAULT_CTRL_COST_WEIGHT = {"contraction": 0.02, "couple": 1.0e-4}


def incline_gravity(g: float, incline_degrees: float) -> tuple[float, float]:
    """Gravity in the support's frame (support y = 0, normal +y) for a support that rises
    towards +x at ``incline_degrees``: |g| (-sin, -cos), exact at multiples of 90."""
    exact = {0.0: (0.0, -1.0), 90.0: (-1.0, 0.0), 180.0: (0.0, 1.0), -90.0: (1.0, 0.0),
             -180.0: (0.0, 1.0)}
    a = math.radians(incline_degrees)
    sx, sy = exact.get(float(incline_degrees), (-math.sin(a), -math.cos(a)))
    return (sx * g, sy * g)


def _positive(name: str, value: Any) -> float:
    return checks.number(value, name, gt=0)


def _nonnegative(name: str, value: Any) -> float:
    return checks.number(value, name, ge=0)


def body_sections(source: str | Path | Mapping | RunConfig) -> tuple[dict, dict]:
    """The ``body`` and ``contact`` sections of a run config (file, mapping or RunConfig)."""
    if isinstance(source, RunConfig):
        return dict(source.data["body"]), dict(source.data["contact"])
    raw = read_yaml(source) if isinstance(source, (str, Path)) else source
    if not isinstance(raw, Mapping) or "body" not in raw:
        raise checks.ParameterError(f"body must be a run config (a YAML file or mapping with "
                                    f"a 'body' section), got {checks.show(source)}")
    for name in ("body", "contact"):  # checked key by key where they are parsed
        if raw.get(name) is not None and not isinstance(raw[name], Mapping):
            raise checks.ParameterError(f"{name} must be a mapping, got {checks.show(raw[name])}")
    return dict(raw["body"] or {}), dict(raw.get("contact") or {})


@dataclass(frozen=True)
class EnvConfig:
    """All keywords of an environment (docs/envs.md says why these values).

    ``None`` means the standard body's value (or the ``body`` run config's), or a
    default that depends on the action mode.  Build with :meth:`for_task`.
    """

    task: Task
    task_values: Mapping[str, float] = field(default_factory=dict)
    action_mode: str | None = None  # the task's default mode
    # body (run-config vocabulary, body and contact sections)
    body: Any = None  # a run config (path, mapping, RunConfig): its body and contact
    shape: str | None = None  # "disk" (diameter = size) or "square" (edge = size)
    size: float | None = None  # m
    density: float | None = None  # kg/m^3
    c1: float | None = None  # Pa, neo-Hookean modulus
    mu: float | None = None  # Pa s, viscosity
    mu_v: float | None = None  # Pa s; contraction: 1e2, couple: 1e6
    gravity: float = 9.81  # m/s^2
    # degrees: the support rises towards +x at this angle (90: a wall climbed along +x,
    # 180: a ceiling); the physics runs in the support's frame (see incline_gravity)
    incline: float = 0.0
    d0: float | None = None  # m, contact length (a flat face rests at d0)
    nu_r: int | None = None
    alpha_r: float | None = None  # None: calibrated on d0
    nu_f: int | None = None
    beta_f_at_d0: float | None = None  # Pa s/m: beta_f = beta_f_at_d0 * d0**nu_f
    nu_d: int | None = None
    beta_d_at_d0: float | None = None  # Pa s/m: beta_d = beta_d_at_d0 * d0**nu_d
    # adhesion (paper eq. (38)): the pair beta_r d^-nu_r - beta_a d^-nu_a, as multiples of
    # alpha_r; with an adhesion channel beta_a is the level-1 value
    nu_a: int | None = None
    beta_r_over_alpha_r: float | None = None
    beta_a_over_alpha_r: float | None = None  # 1/m^(nu_r - nu_a)
    # {keyword: [low, high] or {low, high, log}}: body/contact keywords drawn per episode
    # (envs/randomize.py); the keywords above are the values of the keys not drawn
    randomize: Mapping[str, Any] | None = None
    # control
    frame_dt: float = 0.005  # s
    frame_skip: int = 4  # control interval dt = frame_dt * frame_skip
    max_rate: float = 2.0  # 1/s, contraction mode: |X_ij| <= max_rate
    max_couple: float | None = None  # Pa, couple mode; None: max_rate * mu_v
    stretch_limit: float = 1.3  # principal stretches of G kept in [1/limit, limit]
    # contraction mode: bounds on the reactive couple |Q| (Pa) and the actuator power
    # |vol Q . X| (W per m) at the start of each step; None: no bound
    max_reactive_couple: float | None = None
    max_power: float | None = None
    tol: float = DEFAULT_TOL  # integrator tolerance (relative; docs/envs.md "Tolerance")
    max_substeps: int = 200_000  # integrator steps per control interval before failing
    reset_noise_scale: float = 0.01
    # reward
    ctrl_cost_weight: float | None = None  # contraction: 0.02, couple: 1e-4
    power_cost: str = "positive"  # "positive": max(P, 0); "absolute": |P|
    exclude_current_positions_from_observation: bool = True

    @classmethod
    def for_task(cls, task: Task, **kwargs: Any) -> EnvConfig:
        """Split ``kwargs`` into the task's own keywords and the common ones; a keyword
        that no task reads is a TypeError, one of another task a ValueError."""
        from contractile_gym.envs.registry import TASKS

        kwargs = {**task.defaults, **kwargs}  # the task's defaults of common keywords
        own = {k: kwargs.pop(k) for k in list(kwargs) if k in task.keywords}
        common = {f.name for f in dataclasses.fields(cls)} - {"task", "task_values"}
        for name in kwargs:
            if name in common:
                continue
            others = [t.env_id for t in TASKS.values() if name in t.keywords]
            if others:
                raise ValueError(f"{name} is not a keyword of {task.env_id} (it applies to "
                                 f"{', '.join(others)})")
            raise TypeError(f"{task.env_id} got an unexpected keyword argument {name!r}")
        return cls(task=task, task_values=task.resolve(own), **kwargs)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        mode = self.task.default_action_mode if self.action_mode is None else self.action_mode
        set_(self, "action_mode", checks.choice(mode, "action_mode", ACTION_MODES))
        set_(self, "gravity", checks.number(self.gravity, "gravity", gt=0,
                                            le=limits.GRAVITY_MAX))
        set_(self, "incline", checks.number(self.incline, "incline", ge=-180.0, le=180.0))
        for name in ("frame_dt", "max_rate"):
            set_(self, name, _positive(name, getattr(self, name)))
        set_(self, "reset_noise_scale",
             checks.number(self.reset_noise_scale, "reset_noise_scale", ge=0, le=0.2))
        set_(self, "frame_skip", checks.integer(self.frame_skip, "frame_skip", ge=1, le=10_000))
        set_(self, "max_substeps",
             checks.integer(self.max_substeps, "max_substeps", ge=1, le=10**9))
        set_(self, "stretch_limit",
             checks.number(self.stretch_limit, "stretch_limit", gt=1.0, le=3.0))
        set_(self, "tol", limits.check_tol(self.tol))
        set_(self, "ctrl_cost_weight", DEFAULT_CTRL_COST_WEIGHT[mode]
             if self.ctrl_cost_weight is None
             else _nonnegative("ctrl_cost_weight", self.ctrl_cost_weight))
        set_(self, "power_cost",
             checks.choice(self.power_cost, "power_cost", ("positive", "absolute")))
        exclude = self.exclude_current_positions_from_observation
        exclude = bool(exclude) if isinstance(exclude, np.bool_) else exclude
        set_(self, "exclude_current_positions_from_observation",
             checks.boolean(exclude, "exclude_current_positions_from_observation"))
        for name in ("max_reactive_couple", "max_power"):
            value = getattr(self, name)
            if value is not None:
                if mode != "contraction":
                    raise checks.ParameterError(f"{name} applies to the contraction mode only "
                                                f"(the couple mode is bounded by max_couple)")
                set_(self, name, _positive(name, value))
        if mode == "contraction" and self.max_couple is not None:
            raise checks.ParameterError(
                f"max_couple applies to action_mode 'couple' only (contraction mode scales "
                f"its actions by max_rate), got max_couple={checks.show(self.max_couple)}")
        self._resolve_body(mode)
        set_(self, "max_couple", self.max_rate * self.mu_v if self.max_couple is None
             else _positive("max_couple", self.max_couple))
        self._check_cost(self.model)
        ranges = parse_ranges(self.randomize)
        check_ranges(ranges, self.drawn_model)
        set_(self, "_ranges", ranges)

    def _check_cost(self, m: BodyModel, warn: bool = True) -> None:
        """Refuse a body whose fastest elastic mode needs more integrator steps per
        control step than limits.STEPS_MAX; warn above STEPS_WARN."""
        steps = limits.steps_per_interval(m, self.dt, self.tol)
        omega = limits.fastest_mode(m)
        why = (f"c1={m.material.c1:g} Pa (with density={m.material.density:g} kg/m^3, "
               f"size={m.shape.size:g} m) gives a fastest elastic mode of {omega:.3g} rad/s: "
               f"at tol={self.tol:g} and dt={self.dt:g} s one env step takes about "
               f"{steps:.3g} integrator steps (the standard body about 20)")
        if steps > limits.STEPS_MAX:
            raise checks.ParameterError(f"{why}, more than {limits.STEPS_MAX}, the most "
                                        f"allowed: lower c1, frame_skip or frame_dt, or raise "
                                        f"tol")
        if warn and steps > limits.STEPS_WARN:
            warnings.warn(f"{why}, {steps / 20:.0f} times the standard cost", stacklevel=4)

    def _resolve_body(self, mode: str) -> None:
        """The body and contact sections (standard, or from ``body``), the flat keywords
        on top, checked in the run configs' vocabulary; the model built from them."""
        set_ = object.__setattr__
        if self.body is None:
            body = {**STANDARD_BODY, "mu_v": DEFAULT_MU_V[mode]}
            contact = dict(STANDARD_CONTACT)
        else:
            body, contact = body_sections(self.body)
        for name in BODY_KEYS:
            if getattr(self, name) is not None:
                body[name] = getattr(self, name)
        for name in CONTACT_KEYS:
            if getattr(self, name) is not None:
                contact[name] = getattr(self, name)
        if body.get("shape") == "polygon" and "vertices" not in body:
            # the standard body's size would otherwise be blamed ("not used by a polygon")
            raise checks.ParameterError(
                "shape 'polygon' needs vertices, which no keyword gives: pass body= a run "
                "config whose body section has shape: polygon and its vertices "
                "(docs/config.md)")
        set_(self, "_raw_sections", (dict(body), dict(contact)))  # what draws start from
        body_data, contact_data, model, alpha_r = self._build(body, contact, mode)
        c = model.contact
        for name in BODY_KEYS:
            if name in body_data:
                set_(self, name, body_data[name])
        set_(self, "mu_v", model.material.mu_v)
        for name, value in (("d0", c.d0), ("nu_r", c.nu_r), ("nu_f", c.nu_f), ("nu_d", c.nu_d),
                            ("beta_f_at_d0", c.beta_f / c.d0**c.nu_f),
                            ("beta_d_at_d0", c.beta_d / c.d0**c.nu_d)):
            set_(self, name, value)
        set_(self, "_sections", {"body": body_data, "contact": contact_data})
        set_(self, "_model", model)
        set_(self, "_alpha_r", alpha_r)
        set_(self, "_rest_model", self.level_model(model))

    def level_model(self, model: BodyModel) -> BodyModel:
        """``model`` on a level support (incline 0): episodes start from its rest state."""
        return model if self.incline == 0.0 else dataclasses.replace(
            model, gravity=incline_gravity(self.gravity, 0.0))

    def _build(self, body: dict, contact: dict, mode: str
               ) -> tuple[dict, dict, BodyModel, float]:
        """The raw body and contact sections parsed and checked: (body data, contact data,
        model, alpha_r used)."""
        gravity = incline_gravity(self.gravity, self.incline)
        body_data, shape, material = parse_body(body)
        contact_data, contact_model, alpha_r = parse_contact(contact, shape, material.density,
                                                             gravity)
        drive = Drive(kind="contraction_rate" if mode == "contraction" else "couple")
        model = BodyModel(shape=shape, material=material, contact=contact_model,
                          support=Support(), gravity=gravity, drive=drive)
        return body_data, contact_data, model, alpha_r

    def drawn_model(self, values: Mapping[str, Any], warn: bool = True) -> BodyModel:
        """The model with ``values`` (randomizable keywords) in place of this config's,
        through every check those keywords get here (the cost check included)."""
        body, contact = self._raw_sections  # type: ignore[attr-defined]
        body, contact = dict(body), dict(contact)
        for name, value in values.items():
            (body if name in BODY_KEYS else contact)[name] = value
        model = self._build(body, contact, self.action_mode)[2]
        self._check_cost(model, warn)
        return model

    # --- derived -------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """The control interval (s): one env step."""
        return self.frame_dt * self.frame_skip

    @property
    def model(self) -> BodyModel:
        return self._model  # type: ignore[attr-defined]

    @property
    def rest_model(self) -> BodyModel:
        """The model on a level support (incline 0): episodes start from its rest state."""
        return self._rest_model  # type: ignore[attr-defined]

    @property
    def adhesion_max(self) -> float:
        """beta_a (Pa m^nu_a) at adhesion level 1 (tasks with an adhesion channel)."""
        return float(self.model.contact.beta_a)

    @property
    def sections(self) -> dict[str, dict]:
        """The body and contact sections in the run configs' vocabulary (SI form)."""
        return self._sections  # type: ignore[attr-defined]

    @property
    def ranges(self) -> tuple[Range, ...]:
        """The ``randomize`` ranges, checked (empty: no randomization)."""
        return self._ranges  # type: ignore[attr-defined]

    @property
    def command_dim(self) -> int:
        """Action entries that drive the shape: 3 (contraction) or 2 (couple)."""
        return 3 if self.action_mode == "contraction" else 2

    @property
    def action_dim(self) -> int:
        """The shape commands, then the adhesion channel if the task has one (every entry
        in [-1, 1], as SB3 recommends; the adhesion level is (a + 1) / 2)."""
        return self.command_dim + (1 if self.task.adhesion_channel else 0)

    @property
    def include_x(self) -> bool:
        return not self.exclude_current_positions_from_observation

    @property
    def weight(self) -> float:
        """m |g| (N per m depth): the power is divided by it in the control cost."""
        return self.model.mass * self.gravity

    def public_dict(self) -> dict[str, Any]:
        """The resolved keywords (what the env really uses)."""
        skip = {"task", "task_values", "body"}
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
             if f.name not in skip}
        d.update(self.task_values)
        return {k: v for k, v in d.items() if v is not None}
