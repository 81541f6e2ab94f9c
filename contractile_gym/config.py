"""Run configurations: a YAML file (or a dict) checked and turned into physics objects.

The schema is documented in ``docs/config.md``.  :func:`load_config` refuses anything it
does not understand - unknown keys, wrong types, out-of-range values, two forms of one
coefficient - with a :class:`ConfigError` whose message names the full key path.

>>> cfg = load_config("configs/examples/rigid_disk_drop.yaml")
>>> cfg.model, cfg.state0, cfg.run.t_end      # BodyModel, initial state row, seconds
"""

from __future__ import annotations

import dataclasses
import math
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from numbers import Real
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from contractile_gym import checks
from contractile_gym.checks import ParameterError, show
from contractile_gym.physics import start_check
from contractile_gym.physics.batch import DEFAULT_MAX_STEPS, DEFAULT_TOL
from contractile_gym.physics.model import limits, shapes
from contractile_gym.physics.model.actuation import rate_between
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material, Support
from contractile_gym.physics.model.state import initial_state

__all__ = [
    "ConfigError",
    "parse_body",
    "parse_contact",
    "DensityRamp",
    "InitialConditions",
    "PlotSettings",
    "RunConfig",
    "RunSettings",
    "load_config",
    "read_yaml",
]


# A configuration that cannot be used; the message names the offending key path.  One
# class for run configs, env keywords and the physics dataclasses (physics.checks).
ConfigError = ParameterError


# --------------------------------------------------------------------------- objects


@dataclass(frozen=True)
class InitialConditions:
    """Keyword arguments of :func:`contractile_gym.physics.model.state.initial_state`."""

    position: tuple[float, float] = (0.0, 0.0)
    clearance: float | None = None
    angle: float = 0.0
    velocity: tuple[float, float] = (0.0, 0.0)
    angular_velocity: float = 0.0
    kappa: float = 0.0
    chi: float = 1.0
    kappa_rate: float = 0.0
    chi_rate: float = 0.0
    relaxed_shape: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class DensityRamp:
    """From ``start`` on, the density is raised by ``rate * interval`` every ``interval``."""

    start: float
    rate: float  # kg/m^3/s
    interval: float  # s

    def density(self, rho0: float, t: float) -> float:
        """Density at time ``t`` (piecewise constant, steps at start + k * interval)."""
        if t < self.start:
            return rho0
        steps = math.floor((t - self.start) / self.interval + 1e-9)
        return rho0 + self.rate * steps * self.interval


@dataclass(frozen=True)
class DriveTable:
    """A time table of the drive, for any drive that is not a built-in law.

    ``mode="couple"``: ``values[k] = (qc_a, qc_b)`` (Pa), the deviatoric couple
    Q = [[qc_a, qc_b], [qc_b, -qc_a]] held from ``times[k]`` to ``times[k+1]`` (and after
    the last time).  ``mode="contraction"``: ``values[k] = (gamma, axis)`` is the relaxed
    shape G_k = R(axis) diag(gamma, 1/gamma) R(axis)^T reached at ``times[k]``; in between
    G follows the geodesic exp((t - t_k) X_k) G_k with X_k = log(G_{k+1} G_k^-1) / (t_{k+1}
    - t_k), so G is continuous and isochoric; it stays at the last shape afterwards.
    """

    mode: str
    times: tuple[float, ...]
    values: tuple[tuple[float, float], ...]

    def shape_at(self, k: int) -> np.ndarray:
        gamma, axis = self.values[k]
        c, s = math.cos(axis), math.sin(axis)
        r = np.array([[c, -s], [s, c]])
        return r @ np.diag([gamma, 1.0 / gamma]) @ r.T

    def drives(self) -> list[Drive]:
        """The drive in force from each ``times[k]`` on."""
        if self.mode == "couple":
            return [Drive(kind="couple", qc_a=a, qc_b=b) for a, b in self.values]
        out = []
        for k, t in enumerate(self.times):
            g = self.shape_at(k)
            x = np.zeros((2, 2))
            if k + 1 < len(self.times):
                x = rate_between(g, self.shape_at(k + 1), self.times[k + 1] - t)
            out.append(Drive(kind="contraction_rate", x11=float(x[0, 0]), x12=float(x[0, 1]),
                             x21=float(x[1, 0]), g0=tuple(float(v) for v in g.ravel()),
                             t0=float(t)))
        return out


@dataclass(frozen=True)
class PlotSettings:
    """What the plots of a run show (``plots`` section); no effect on the simulation.

    ``points`` maps a name to a material point, in reference coordinates about the
    barycenter (m): its distance from the support is plotted (the paper's edges A, B,
    bottom point B, centre C).  ``outline_times`` are the times (s) at which the body's
    outline is drawn on the trajectory plot (``None``: evenly spaced).  ``title`` is a
    one-line description (plot titles, ``contractile-gym scenarios``).
    """

    points: dict[str, tuple[float, float]] = field(default_factory=dict)
    outline_times: tuple[float, ...] | None = None
    title: str = ""


@dataclass(frozen=True)
class RunSettings:
    t_end: float = 2.0
    output_interval: float = 0.01
    tol: float = DEFAULT_TOL
    max_steps: int = DEFAULT_MAX_STEPS


@dataclass(frozen=True, eq=False)
class RunConfig:
    """A validated run: the body model, its initial state and the run settings.

    ``data`` is the normalised config (every key present, coefficients in SI form);
    ``load_config(cfg.data)`` rebuilds the same run.
    """

    model: BodyModel
    initial: InitialConditions
    state0: np.ndarray
    density_ramp: DensityRamp | None
    run: RunSettings
    alpha_r: float  # repulsion coefficient used (given, or calibrated from d0)
    data: dict = field(repr=False)
    plots: PlotSettings = field(default_factory=PlotSettings)
    drive_table: DriveTable | None = None

    def with_run(self, **settings: Any) -> RunConfig:
        """A copy with some ``run`` keys replaced (``None`` values are ignored); the run
        section is checked again, the rest is kept as it was validated."""
        settings = {k: v for k, v in settings.items() if v is not None}
        if not settings:
            return self
        run_data, run = _run({**self.data["run"], **settings})
        _check_ramp(self.density_ramp, self.model.material.density, run)
        return dataclasses.replace(self, run=run, data={**self.data, "run": run_data})


# --------------------------------------------------------------------------- YAML


MAX_FILE_BYTES = 1_000_000  # a config file is a few hundred bytes to a few kB
MAX_DEPTH = 32  # nesting of mappings and lists (a config needs 4)
MAX_NODES = 100_000  # values of the document once every alias is expanded


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads ``1e3`` as a float (YAML 1.2), refuses duplicate keys, and
    bounds the work a small file can ask for: the nesting depth (MAX_DEPTH) and the
    number of values once aliases are expanded (MAX_NODES; a "billion laughs" file of
    nested anchors is refused before anything is built from it)."""

    _depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise ConfigError(f"nested more than {MAX_DEPTH} levels deep (line "
                                  f"{mark.line + 1})")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_document(self, node):
        _check_expanded_size(node)
        return super().construct_document(node)


def _check_expanded_size(root: yaml.Node) -> None:
    """Count the values of ``root`` with every alias expanded (memoised per node, so the
    count itself is cheap); refuse more than MAX_NODES."""
    sizes: dict[int, int] = {}

    def size(node: yaml.Node, depth: int) -> int:
        known = sizes.get(id(node))
        if known is not None:
            return known
        if depth > MAX_DEPTH:  # a cycle through a recursive alias
            raise ConfigError(f"nested more than {MAX_DEPTH} levels deep (line "
                              f"{node.start_mark.line + 1})")
        n = 1
        if isinstance(node, yaml.SequenceNode):
            n += sum(size(child, depth + 1) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            n += sum(size(k, depth + 1) + size(v, depth + 1) for k, v in node.value)
        if n > MAX_NODES:
            raise ConfigError(f"the document expands to more than {MAX_NODES} values once "
                              f"its aliases are expanded (line {node.start_mark.line + 1}): "
                              f"refused")
        sizes[id(node)] = n
        return n

    size(root, 0)


def _construct_int(loader: _Loader, node: yaml.ScalarNode) -> int:
    try:
        return loader.construct_yaml_int(node)
    except ValueError:  # Python's limit on the digits of an integer read from text
        raise ConfigError(f"an integer of {len(node.value)} characters (line "
                          f"{node.start_mark.line + 1}) is too large for any value of a "
                          "config") from None


_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*\.?[0-9_]*|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            line = key_node.start_mark.line + 1
            raise ConfigError(f"duplicate key {key!r} (line {line})")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file; a missing or unparseable file raises :class:`ConfigError`."""
    path = Path(path)
    name = str(path)
    try:
        with path.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as err:
        raise ConfigError(f"cannot read config file {name!r}: {err.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(f"config file {name!r} is larger than {MAX_FILE_BYTES} bytes: not "
                          f"a run config")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(f"config file {name!r} is not UTF-8 text (byte {err.start}): not a "
                          f"YAML file") from None
    return parse_yaml(text, f"config file {name!r}")


def parse_yaml(text: str, what: str = "config") -> Any:
    """Parse YAML text with the bounded loader; errors are ConfigErrors naming ``what``."""
    try:
        return yaml.load(text, Loader=_Loader)  # a SafeLoader subclass
    except ConfigError as err:
        raise ConfigError(f"{what}: {err}") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{what} is not valid YAML: {err}") from None
    except RecursionError:
        raise ConfigError(f"{what}: nested too deeply to parse") from None


# --------------------------------------------------------------------------- value checks


def _check_float_range(value: Any, path: str) -> None:
    """Refuse an integer anywhere in ``value`` that no float can hold (YAML reads
    ``1000...0`` as an int, and ``float()`` of one above ~1.8e308 raises OverflowError
    deep inside the checks); the error names its key path."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            _check_float_range(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            _check_float_range(item, f"{path}[{i}]")
    elif isinstance(value, int) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            digits = int(value.bit_length() * math.log10(2)) + 1
            raise ConfigError(f"{path} is too large: an integer of about {digits} digits "
                              f"(a number must be below {sys.float_info.max:.3g})") from None


def _section(value: Any, path: str, allowed: tuple[str, ...]) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ConfigError(f"{path} must be a mapping, got {show(value)}")
    for key in value:
        if key not in allowed:
            where = f"{path}.{key}" if path else str(key)
            raise ConfigError(f"unknown key {show(where)} (allowed: {', '.join(allowed)})")
    return dict(value)


def _number(value: Any, path: str, **bounds: float) -> float:
    return checks.number(value, path, **bounds)


def _integer(value: Any, path: str, *, gt: int) -> int:
    return checks.integer(value, path, ge=gt + 1)


_vector = checks.vector
_boolean = checks.boolean


def _optional(value: Any, check, *args, **kwargs):
    return None if value is None else check(value, *args, **kwargs)


def _reraise(err: ValueError, renames: Mapping[str, str] = ()) -> ConfigError:
    """A dataclass' ValueError as a ConfigError, its field prefixes renamed to config keys."""
    msg = str(err)
    for old, new in dict(renames).items():
        msg = msg.replace(old, new)
    return ConfigError(msg)


# --------------------------------------------------------------------------- sections

_TOP = ("body", "contact", "support", "gravity", "drive", "drive_table", "initial",
        "density_ramp", "run", "plots")
_BODY = ("shape", "size", "vertices", "rigid", "density", "c1", "mu", "mu_v")
_CONTACT_PLAIN = ("d0", "nu_r", "alpha_r", "calibration_edge", "nu_a", "nu_d", "nu_f")
# coefficient -> its alternative form (value = coefficient / factor)
_ALTERNATIVES = {"beta_r": "beta_r_over_alpha_r", "beta_a": "beta_a_over_alpha_r",
                 "beta_d": "beta_d_at_d0", "beta_f": "beta_f_at_d0"}
_CONTACT = _CONTACT_PLAIN + tuple(k for pair in _ALTERNATIVES.items() for k in pair)
_DRIVE_FIELDS = {
    "passive": (),
    "couple": ("qc_a", "qc_b", "qa_a", "qa_b", "omega", "phase", "period"),
    "rotating_contraction": ("gamma0", "omega", "phase", "axis0", "spin", "period"),
    "contraction_rate": ("x11", "x12", "x21", "g0", "t0"),
}
_INITIAL = tuple(InitialConditions.__dataclass_fields__)
_RAMP = ("start", "rate", "interval")
_RUN = tuple(RunSettings.__dataclass_fields__)
_PLOTS = tuple(PlotSettings.__dataclass_fields__)
_POINT_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,15}$")


def parse_body(raw: Any) -> tuple[dict, shapes.Shape, Material]:
    """The ``body`` section: (normalised data, reference shape, material)."""
    if raw is None:
        raise ConfigError("body is required (a mapping such as {shape: disk, size: 1.0})")
    b = _section(raw, "body", _BODY)
    _check_float_range(b, "body")
    kind = b.get("shape", "disk")
    if kind not in ("disk", "square", "polygon"):
        raise ConfigError(f"body.shape must be one of disk, square, polygon, got {show(kind)}")
    out: dict[str, Any] = {"shape": kind}
    try:
        if kind == "polygon":
            if "size" in b:
                raise ConfigError("body.size is not used by a polygon (its vertices fix it)")
            if "vertices" not in b:
                raise ConfigError("body.vertices is required for body.shape 'polygon'")
            v = b["vertices"]
            if not isinstance(v, (list, tuple)):
                raise ConfigError(f"body.vertices must be a list of [x, y] pairs, got {show(v)}")
            verts = [list(_vector(p, f"body.vertices[{i}]", 2)) for i, p in enumerate(v)]
            for i, p in enumerate(verts):
                for j, c in enumerate(p):
                    _number(c, f"body.vertices[{i}][{j}]", ge=-limits.SIZE_RANGE[1],
                            le=limits.SIZE_RANGE[1])
            shape = shapes.polygon(verts)
            _number(shape.size, "body.vertices (the polygon's diameter)",
                    ge=limits.SIZE_RANGE[0], le=limits.SIZE_RANGE[1])
            out["vertices"] = verts
        else:
            if "vertices" in b:
                raise ConfigError(f"body.vertices is only for body.shape 'polygon', not "
                                  f"{show(kind)}")
            size = _number(b.get("size", 1.0), "body.size", ge=limits.SIZE_RANGE[0],
                           le=limits.SIZE_RANGE[1])
            shape = shapes.disk(size) if kind == "disk" else shapes.square(size)
            out["size"] = size
    except ConfigError:
        raise
    except ValueError as err:
        raise ConfigError(f"body.{'vertices' if kind == 'polygon' else 'size'}: {err}") from None
    defaults = Material()  # the material's defaults live there, and so do its checks
    for key in ("rigid", "density", "c1", "mu", "mu_v"):
        value = b.get(key, getattr(defaults, key))
        is_number = isinstance(value, Real) and not isinstance(value, bool)
        out[key] = float(value) if is_number and key != "rigid" else value
    material = Material(**{k: out[k] for k in ("density", "rigid", "c1", "mu", "mu_v")})
    return out, shape, material


def parse_contact(raw: Any, shape: shapes.Shape, density: float, gravity: tuple[float, float]
                  ) -> tuple[dict, Contact, float]:
    """The ``contact`` section: (normalised data in SI form, Contact, alpha_r used)."""
    c = _section(raw, "contact", _CONTACT)
    _check_float_range(c, "contact")
    defaults = Contact()
    out: dict[str, Any] = {
        "d0": _number(c.get("d0", defaults.d0), "contact.d0", gt=0),
        "nu_r": checks.exponent(c.get("nu_r", defaults.nu_r), "contact.nu_r", 2),
        "alpha_r": _optional(c.get("alpha_r"), _number, "contact.alpha_r", gt=0),
        "calibration_edge": _optional(c.get("calibration_edge"), _number,
                                      "contact.calibration_edge", ge=limits.SIZE_RANGE[0],
                                      le=limits.SIZE_RANGE[1]),
        "nu_a": checks.exponent(c.get("nu_a", defaults.nu_a), "contact.nu_a", 2),
        "nu_d": checks.exponent(c.get("nu_d", defaults.nu_d), "contact.nu_d", 1),
        "nu_f": checks.exponent(c.get("nu_f", defaults.nu_f), "contact.nu_f", 1),
    }
    size_key = "body.vertices (diameter)" if shape.kind == "polygon" else "body.size"
    limits.check_d0(out["d0"], shape.size, size_key)
    if out["calibration_edge"] is not None:
        limits.check_d0(out["d0"], out["calibration_edge"], "contact.calibration_edge")
    # alpha_r first: the adhesion coefficients may be given as multiples of it
    try:
        alpha_r = out["alpha_r"]
        if alpha_r is None:
            if math.hypot(*gravity) == 0:
                raise ConfigError("contact.alpha_r must be given when gravity is zero "
                                  "(the d0 calibration uses the weight)")
            edge = out["calibration_edge"] or shape.size
            alpha_r = shapes.calibrated_alpha_r(density, edge, math.hypot(*gravity),
                                                out["d0"], out["nu_r"])
    except ConfigError:
        raise
    except ValueError as err:  # pragma: no cover - the inputs are checked above
        raise ConfigError(f"contact.alpha_r: {err}") from None
    factor = {"beta_r": alpha_r, "beta_a": alpha_r,
              "beta_d": out["d0"] ** out["nu_d"], "beta_f": out["d0"] ** out["nu_f"]}
    for name, alt in _ALTERNATIVES.items():
        if name in c and alt in c:
            raise ConfigError(f"contact.{name} and contact.{alt} are two forms of one "
                              f"coefficient: give at most one")
        if alt in c:
            out[name] = _number(c[alt], f"contact.{alt}", ge=0) * factor[name]
        else:
            out[name] = _number(c.get(name, getattr(defaults, name)), f"contact.{name}", ge=0)
    calibrated = None
    if math.hypot(*gravity) > 0 and out["alpha_r"] is not None:
        calibrated = shapes.calibrated_alpha_r(density, out["calibration_edge"] or shape.size,
                                               math.hypot(*gravity), out["d0"], out["nu_r"])
    limits.check_contact(out, alpha_r, calibrated, set(c))
    return out, Contact(**out), float(alpha_r)


def _support(raw: Any) -> tuple[dict, Support]:
    s = _section(raw, "support", ("point", "normal"))
    point = _vector(s.get("point", [0.0, 0.0]), "support.point", 2)
    normal = _vector(s.get("normal", [0.0, 1.0]), "support.normal", 2)
    try:
        support = Support(point=point, normal=normal)
    except ValueError as err:
        raise _reraise(err) from None
    return {"point": list(support.point), "normal": list(support.normal)}, support


def _drive(raw: Any) -> tuple[dict, Drive]:
    d = _section(raw, "drive", ("kind",) + tuple(sorted(
        {k for keys in _DRIVE_FIELDS.values() for k in keys})))
    kind = d.pop("kind", "passive")
    if kind not in _DRIVE_FIELDS:
        raise ConfigError(f"drive.kind must be one of {', '.join(_DRIVE_FIELDS)}, got {show(kind)}")
    allowed = _DRIVE_FIELDS[kind]
    for key in d:
        if key not in allowed:
            raise ConfigError(f"drive.{key} is not used by drive.kind {show(kind)} (allowed: "
                              f"{', '.join(('kind',) + allowed)})")
    out: dict[str, Any] = {"kind": kind}
    if "period" in d:
        if "omega" in d:
            raise ConfigError("drive.omega and drive.period are two forms of one value: "
                              "give at most one")
        d["omega"] = 2.0 * math.pi / _number(d.pop("period"), "drive.period", gt=0)
    for key, value in d.items():
        out[key] = list(_vector(value, f"drive.{key}", 4)) if key == "g0" else _number(
            value, f"drive.{key}")
    try:
        drive = Drive(**{k: tuple(v) if k == "g0" else v for k, v in out.items()})
    except ValueError as err:
        raise _reraise(err) from None
    return out, drive


def _initial(raw: Any, model: BodyModel) -> tuple[dict, InitialConditions, np.ndarray]:
    i = _section(raw, "initial", _INITIAL)
    prescribed = model.drive.kind in ("rotating_contraction", "contraction_rate")
    if "relaxed_shape" in i and (model.material.rigid or prescribed):
        why = "a rigid body" if model.material.rigid else f"drive.kind {model.drive.kind!r}"
        raise ConfigError(f"initial.relaxed_shape is not used with {why} (G is fixed by it)")
    defaults = InitialConditions()
    values: dict[str, Any] = {}
    for key in _INITIAL:
        value = i.get(key, getattr(defaults, key))
        path = f"initial.{key}"
        if key in ("position", "velocity"):
            values[key] = _vector(value, path, 2)
        elif key == "relaxed_shape":
            values[key] = _vector(value, path, 4)
        elif key == "clearance":
            values[key] = _optional(value, _number, path, gt=0)
        else:
            values[key] = _number(value, path, gt=0 if key == "chi" else None)
    bounds = {"position": limits.COORDINATE_MAX, "velocity": limits.SPEED_MAX,
              "clearance": limits.COORDINATE_MAX, "angle": 1.0e6,
              "angular_velocity": limits.RATE_MAX, "kappa_rate": limits.RATE_MAX,
              "chi_rate": limits.RATE_MAX, "kappa": 1.0e3, "chi": 1.0e3}
    for key, bound in bounds.items():
        value = values[key]
        parts = [(f"initial.{key}[{j}]", c) for j, c in enumerate(value)] if isinstance(
            value, tuple) else [(f"initial.{key}", value)]
        for path, c in parts:
            if c is not None:
                _number(c, path, ge=-bound, le=bound)
    for j, c in enumerate(values["relaxed_shape"]):
        _number(c, f"initial.relaxed_shape[{j}]", ge=-limits.G_ENTRY_MAX,
                le=limits.G_ENTRY_MAX)
    if values["chi"] < 1.0e-3:
        raise ConfigError(f"initial.chi must be >= 0.001, got {values['chi']:g}")
    conditions = InitialConditions(**values)
    try:
        state0 = initial_state(model, **values)
    except ValueError as err:
        where = ("initial:" if values["clearance"] is None else
                 f"initial.clearance {values['clearance']:g} m:")
        raise _reraise(err, {"initial state:": where}) from None
    start_check.check_start(model, state0)
    data = {k: list(v) if isinstance(v, tuple) else v for k, v in values.items()
            if k != "relaxed_shape" or not (model.material.rigid or prescribed)}
    return data, conditions, state0


MAX_STEPS_LIMIT = 2**63 - 1  # the integrator counts steps in int64
MAX_SAMPLES = 1_000_000  # recorded samples (t_end / output_interval): bounded memory


def _run(raw: Any) -> tuple[dict, RunSettings]:
    r = _section(raw, "run", _RUN)
    d = RunSettings()
    settings = RunSettings(
        t_end=_number(r.get("t_end", d.t_end), "run.t_end", gt=0),
        output_interval=_number(r.get("output_interval", d.output_interval),
                                "run.output_interval", gt=0),
        tol=_number(r.get("tol", d.tol), "run.tol", ge=limits.TOL_RANGE[0],
                    le=limits.TOL_RANGE[1]),
        max_steps=checks.integer(r.get("max_steps", d.max_steps), "run.max_steps", ge=1,
                                 le=MAX_STEPS_LIMIT),
    )
    samples = settings.t_end / settings.output_interval
    if samples > MAX_SAMPLES:
        raise ConfigError(f"run.t_end {settings.t_end:g} s with run.output_interval "
                          f"{settings.output_interval:g} s records {samples:.3g} samples (at "
                          f"most {MAX_SAMPLES}): shorten the run or raise run.output_interval")
    return dict(settings.__dict__), settings


def _check_ramp(ramp: DensityRamp | None, density: float, run: RunSettings) -> None:
    if ramp is None:
        return
    steps = max(run.t_end - ramp.start, 0.0) / ramp.interval
    if steps > MAX_SAMPLES:
        raise ConfigError(f"density_ramp.interval {ramp.interval:g} s makes {steps:.3g} density "
                          f"steps before run.t_end (at most {MAX_SAMPLES})")
    if ramp.rate > 0:
        final = ramp.density(density, run.t_end)
        if not final <= limits.DENSITY_RANGE[1]:
            raise ConfigError(f"density_ramp.rate: the density would reach {final:g} kg/m^3 "
                              f"(> {limits.DENSITY_RANGE[1]:g}) before run.t_end")
    if ramp.rate < 0:
        final = ramp.density(density, run.t_end)
        if not final > 0:
            raise ConfigError(f"density_ramp.rate: the density would fall to {final:g} kg/m^3 "
                              f"(<= 0) before run.t_end")


def _plots(raw: Any) -> tuple[dict, PlotSettings]:
    p = _section(raw, "plots", _PLOTS)
    points: dict[str, tuple[float, float]] = {}
    raw_points = p.get("points")
    if raw_points is not None:
        if not isinstance(raw_points, Mapping):
            raise ConfigError(f"plots.points must be a mapping of names to [x, y], got "
                              f"{show(raw_points)}")
        for name, value in raw_points.items():
            if not isinstance(name, str) or not _POINT_NAME.match(name):
                raise ConfigError(f"plots.points: a point name must be a letter followed by "
                                  f"up to 15 letters, digits or _, got {show(name)}")
            points[name] = _vector(value, f"plots.points.{name}", 2)
    times = p.get("outline_times")
    if times is not None:
        if not isinstance(times, (list, tuple)) or not times:
            raise ConfigError(f"plots.outline_times must be a non-empty list of times (s), "
                              f"got {show(times)}")
        times = tuple(_number(v, f"plots.outline_times[{i}]", ge=0)
                      for i, v in enumerate(times))
    title = p.get("title", "")
    if title is None:
        title = ""
    if not isinstance(title, str) or "\n" in title:
        raise ConfigError(f"plots.title must be a one-line string, got {show(title)}")
    settings = PlotSettings(points=points, outline_times=times, title=title)
    data = {"points": {k: list(v) for k, v in points.items()},
            "outline_times": None if times is None else list(times), "title": title}
    return data, settings


def _drive_table(raw: Any) -> tuple[dict, DriveTable]:
    d = _section(raw, "drive_table", ("mode", "times", "values"))
    mode = d.get("mode")
    if mode not in ("couple", "contraction"):
        raise ConfigError(f"drive_table.mode must be 'couple' or 'contraction', got {show(mode)}")
    times, values = d.get("times"), d.get("values")
    if not isinstance(times, list) or not times:
        raise ConfigError(f"drive_table.times must be a non-empty list of times (s), got "
                          f"{show(times)}")
    if not isinstance(values, list) or len(values) != len(times):
        raise ConfigError("drive_table.values must be a list with one entry per time")
    ts = [_number(t, f"drive_table.times[{k}]", ge=0) for k, t in enumerate(times)]
    if ts[0] != 0.0 or any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise ConfigError("drive_table.times must start at 0 and increase strictly")
    vs = [tuple(_vector(v, f"drive_table.values[{k}]", 2)) for k, v in enumerate(values)]
    if mode == "contraction":
        g = limits.G_ENTRY_MAX
        for k, (gamma, axis) in enumerate(vs):
            if not 1.0 / g <= gamma <= g:
                raise ConfigError(f"drive_table.values[{k}]: gamma must lie in [{1 / g:g}, "
                                  f"{g:g}], got {show(gamma)}")
            _number(axis, f"drive_table.values[{k}][1]", ge=-1.0e6, le=1.0e6)
    else:
        for k, v in enumerate(vs):
            for j, q in enumerate(v):
                _number(q, f"drive_table.values[{k}][{j}]", ge=-limits.COUPLE_MAX,
                        le=limits.COUPLE_MAX)
    table = DriveTable(mode=mode, times=tuple(ts), values=tuple(vs))
    if mode == "contraction":
        _check_table_rates(table)
    return {"mode": mode, "times": ts, "values": [list(v) for v in vs]}, table


def _check_table_rates(table: DriveTable) -> None:
    """Each step of a contraction table must be reachable at a rate the drive allows;
    otherwise the Drive it becomes would report ``drive.x11 must be <= ...``, a key the
    config does not have."""
    for k in range(len(table.times) - 1):
        step = table.times[k + 1] - table.times[k]
        try:  # the rate over one second, divided by the step below (no overflow)
            log = rate_between(table.shape_at(k), table.shape_at(k + 1), 1.0)
        except ValueError as err:
            raise ConfigError(f"drive_table: from times[{k}] to times[{k + 1}]: {err}") from None
        rate = float(np.max(np.abs(log))) / step
        if not rate <= limits.DRIVE_RATE_MAX:
            raise ConfigError(
                f"drive_table: the step from times[{k}] = {table.times[k]:.15g} s to "
                f"times[{k + 1}] = {table.times[k + 1]:.15g} s ({step:.3g} s) is too short for its "
                f"change of shape: it needs a contraction rate of {rate:.3g} 1/s (at most "
                f"{limits.DRIVE_RATE_MAX:g}); space the times further apart or change the "
                "values less between them")


def _density_ramp(raw: Any, output_interval: float) -> tuple[dict | None, DensityRamp | None]:
    if raw is None:
        return None, None
    r = _section(raw, "density_ramp", _RAMP)
    if "rate" not in r:
        raise ConfigError("density_ramp.rate is required (kg/m^3/s)")
    ramp = DensityRamp(
        start=_number(r.get("start", 0.0), "density_ramp.start", ge=0),
        rate=_number(r["rate"], "density_ramp.rate"),
        interval=_optional(r.get("interval"), _number, "density_ramp.interval", gt=0)
        or output_interval,
    )
    return dict(ramp.__dict__), ramp


# --------------------------------------------------------------------------- entry point


def load_config(source: Mapping | str | Path | RunConfig) -> RunConfig:
    """Validate a run config given as a dict, a YAML file path, or an existing RunConfig.

    Raises :class:`ConfigError` (a ``ValueError``) naming the key path of the first problem.
    """
    if isinstance(source, RunConfig):
        return source
    raw = read_yaml(source) if isinstance(source, (str, Path)) else source
    if not isinstance(raw, Mapping):
        raise ConfigError(f"a config must be a mapping with at least 'body', got {show(raw)}")
    top = _section(raw, "", _TOP)
    _check_float_range(top, "")
    gravity = _vector(top.get("gravity", [0.0, -9.81]), "gravity", 2)
    body, shape, material = parse_body(top.get("body"))
    contact_data, contact, alpha_r = parse_contact(top.get("contact"), shape, material.density,
                                              gravity)
    support_data, support = _support(top.get("support"))
    drive_data, drive = _drive(top.get("drive"))
    table_data, table = None, None
    if top.get("drive_table") is not None:
        if top.get("drive") is not None:
            raise ConfigError("drive and drive_table are two ways to give the drive: give one")
        table_data, table = _drive_table(top["drive_table"])
        drive, drive_data = table.drives()[0], None
    try:
        model = BodyModel(shape=shape, material=material, contact=contact, support=support,
                          gravity=gravity, drive=drive)
    except ValueError as err:
        raise _reraise(err) from None
    initial_data, initial, state0 = _initial(top.get("initial"), model)
    run_data, run = _run(top.get("run"))
    ramp_data, ramp = _density_ramp(top.get("density_ramp"), run.output_interval)
    plots_data, plots = _plots(top.get("plots"))
    _check_ramp(ramp, material.density, run)
    data = {"body": body, "contact": contact_data, "support": support_data,
            "gravity": list(gravity), "drive": drive_data, "drive_table": table_data,
            "initial": initial_data, "density_ramp": ramp_data, "run": run_data,
            "plots": plots_data}
    return RunConfig(model=model, initial=initial, state0=state0, density_ramp=ramp, run=run,
                     alpha_r=alpha_r, data=data, plots=plots, drive_table=table)
