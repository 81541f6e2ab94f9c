"""The section parsers of a run config: each takes one raw section and returns its
normalised data (every key present, SI form) with the objects built from it.

Each check names the key path (``contact.beta_f_at_d0``); the bounds are in
:mod:`contractile_gym.physics.model.limits`, the kinds of value in
:mod:`contractile_gym.checks`, the keys in :mod:`.schema`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from numbers import Real
from typing import Any

import numpy as np

from contractile_gym import checks
from contractile_gym.checks import show
from contractile_gym.physics import start_check
from contractile_gym.physics.model import limits, shapes
from contractile_gym.physics.model.actuation import rate_between
from contractile_gym.physics.model.params import BodyModel, Contact, Drive, Material, Support
from contractile_gym.physics.model.state import initial_state
from contractile_gym.run_config.schema import (
    BODY_SHAPES,
    CONTACT_ALTERNATIVES,
    DRIVE_KEYS,
    DRIVE_TABLE_MODES,
    MAX_SAMPLES,
    MAX_STEPS_LIMIT,
    POINT_NAME,
    SECTION_KEYS,
    ConfigError,
    DensityRamp,
    DriveTable,
    InitialConditions,
    PlotSettings,
    RunSettings,
)

__all__ = ["check_ramp", "parse_body", "parse_contact", "parse_density_ramp", "parse_drive",
           "parse_drive_table", "parse_initial", "parse_plots", "parse_run", "parse_support"]


def _optional(value: Any, check, *args, **kwargs):
    return None if value is None else check(value, *args, **kwargs)


def _reraise(err: ValueError, renames: Mapping[str, str] = ()) -> ConfigError:
    """A dataclass' ValueError as a ConfigError, its field prefixes renamed to config keys."""
    msg = str(err)
    for old, new in dict(renames).items():
        msg = msg.replace(old, new)
    return ConfigError(msg)


def parse_body(raw: Any) -> tuple[dict, shapes.Shape, Material]:
    """The ``body`` section: (normalised data, reference shape, material)."""
    if raw is None:
        raise ConfigError("body is required (a mapping such as {shape: disk, size: 1.0})")
    b = checks.mapping(raw, "body", SECTION_KEYS["body"])
    checks.fits_float(b, "body")
    kind = checks.choice(b.get("shape", "disk"), "body.shape", BODY_SHAPES)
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
            verts = [list(checks.vector(p, f"body.vertices[{i}]", 2)) for i, p in enumerate(v)]
            for i, p in enumerate(verts):
                for j, c in enumerate(p):
                    checks.number(c, f"body.vertices[{i}][{j}]", ge=-limits.SIZE_RANGE[1],
                                  le=limits.SIZE_RANGE[1])
            shape = shapes.polygon(verts)
            checks.number(shape.size, "body.vertices (the polygon's diameter)",
                          ge=limits.SIZE_RANGE[0], le=limits.SIZE_RANGE[1])
            out["vertices"] = verts
        else:
            if "vertices" in b:
                raise ConfigError(f"body.vertices is only for body.shape 'polygon', not "
                                  f"{show(kind)}")
            size = checks.number(b.get("size", 1.0), "body.size", ge=limits.SIZE_RANGE[0],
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
    c = checks.mapping(raw, "contact", SECTION_KEYS["contact"])
    checks.fits_float(c, "contact")
    defaults = Contact()
    out: dict[str, Any] = {
        "d0": checks.number(c.get("d0", defaults.d0), "contact.d0", gt=0),
        "nu_r": checks.exponent(c.get("nu_r", defaults.nu_r), "contact.nu_r", 2),
        "alpha_r": _optional(c.get("alpha_r"), checks.number, "contact.alpha_r", gt=0),
        "calibration_edge": _optional(c.get("calibration_edge"), checks.number,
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
    for name, alt in CONTACT_ALTERNATIVES.items():
        if name in c and alt in c:
            raise ConfigError(f"contact.{name} and contact.{alt} are two forms of one "
                              f"coefficient: give at most one")
        if alt in c:
            out[name] = checks.number(c[alt], f"contact.{alt}", ge=0) * factor[name]
        else:
            out[name] = checks.number(c.get(name, getattr(defaults, name)), f"contact.{name}",
                                      ge=0)
    calibrated = None
    if math.hypot(*gravity) > 0 and out["alpha_r"] is not None:
        calibrated = shapes.calibrated_alpha_r(density, out["calibration_edge"] or shape.size,
                                               math.hypot(*gravity), out["d0"], out["nu_r"])
    limits.check_contact(out, alpha_r, calibrated, set(c))
    return out, Contact(**out), float(alpha_r)


def parse_support(raw: Any) -> tuple[dict, Support]:
    """The ``support`` section: (normalised data, Support)."""
    s = checks.mapping(raw, "support", SECTION_KEYS["support"])
    point = checks.vector(s.get("point", [0.0, 0.0]), "support.point", 2)
    normal = checks.vector(s.get("normal", [0.0, 1.0]), "support.normal", 2)
    try:
        support = Support(point=point, normal=normal)
    except ValueError as err:
        raise _reraise(err) from None
    return {"point": list(support.point), "normal": list(support.normal)}, support


def parse_drive(raw: Any) -> tuple[dict, Drive]:
    """The ``drive`` section: (normalised data, Drive); ``period`` becomes ``omega``."""
    d = checks.mapping(raw, "drive", SECTION_KEYS["drive"])
    kind = checks.choice(d.pop("kind", "passive"), "drive.kind", DRIVE_KEYS)
    allowed = DRIVE_KEYS[kind]
    for key in d:
        if key not in allowed:
            raise ConfigError(f"drive.{key} is not used by drive.kind {show(kind)} (allowed: "
                              f"{', '.join(('kind',) + allowed)})")
    out: dict[str, Any] = {"kind": kind}
    if "period" in d:
        if "omega" in d:
            raise ConfigError("drive.omega and drive.period are two forms of one value: "
                              "give at most one")
        d["omega"] = 2.0 * math.pi / checks.number(d.pop("period"), "drive.period", gt=0)
    for key, value in d.items():
        out[key] = list(checks.vector(value, f"drive.{key}", 4)) if key == "g0" else (
            checks.number(value, f"drive.{key}"))
    try:
        drive = Drive(**{k: tuple(v) if k == "g0" else v for k, v in out.items()})
    except ValueError as err:
        raise _reraise(err) from None
    return out, drive


# initial.<key> -> the largest magnitude of each of its components
_INITIAL_BOUNDS = {"position": limits.COORDINATE_MAX, "velocity": limits.SPEED_MAX,
                   "clearance": limits.COORDINATE_MAX, "angle": 1.0e6,
                   "angular_velocity": limits.RATE_MAX, "kappa_rate": limits.RATE_MAX,
                   "chi_rate": limits.RATE_MAX, "kappa": 1.0e3, "chi": 1.0e3}


def parse_initial(raw: Any, model: BodyModel) -> tuple[dict, InitialConditions, np.ndarray]:
    """The ``initial`` section: (normalised data, InitialConditions, state row), the start
    checked with the compiled core (start_check)."""
    keys = SECTION_KEYS["initial"]
    i = checks.mapping(raw, "initial", keys)
    prescribed = model.drive.kind in ("rotating_contraction", "contraction_rate")
    if "relaxed_shape" in i and (model.material.rigid or prescribed):
        why = "a rigid body" if model.material.rigid else f"drive.kind {model.drive.kind!r}"
        raise ConfigError(f"initial.relaxed_shape is not used with {why} (G is fixed by it)")
    defaults = InitialConditions()
    values: dict[str, Any] = {}
    for key in keys:
        value = i.get(key, getattr(defaults, key))
        path = f"initial.{key}"
        if key in ("position", "velocity"):
            values[key] = checks.vector(value, path, 2)
        elif key == "relaxed_shape":
            values[key] = checks.vector(value, path, 4)
        elif key == "clearance":
            values[key] = _optional(value, checks.number, path, gt=0)
        else:
            values[key] = checks.number(value, path, gt=0 if key == "chi" else None)
    for key, bound in _INITIAL_BOUNDS.items():
        value = values[key]
        parts = [(f"initial.{key}[{j}]", c) for j, c in enumerate(value)] if isinstance(
            value, tuple) else [(f"initial.{key}", value)]
        for path, c in parts:
            if c is not None:
                checks.number(c, path, ge=-bound, le=bound)
    for j, c in enumerate(values["relaxed_shape"]):
        checks.number(c, f"initial.relaxed_shape[{j}]", ge=-limits.G_ENTRY_MAX,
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


def parse_run(raw: Any) -> tuple[dict, RunSettings]:
    """The ``run`` section: (normalised data, RunSettings); the samples it records are
    bounded (MAX_SAMPLES)."""
    r = checks.mapping(raw, "run", SECTION_KEYS["run"])
    d = RunSettings()
    settings = RunSettings(
        t_end=checks.number(r.get("t_end", d.t_end), "run.t_end", gt=0),
        output_interval=checks.number(r.get("output_interval", d.output_interval),
                                      "run.output_interval", gt=0),
        tol=limits.check_tol(r.get("tol", d.tol), "run.tol"),
        max_steps=checks.integer(r.get("max_steps", d.max_steps), "run.max_steps", ge=1,
                                 le=MAX_STEPS_LIMIT),
    )
    samples = settings.t_end / settings.output_interval
    if samples > MAX_SAMPLES:
        raise ConfigError(f"run.t_end {settings.t_end:g} s with run.output_interval "
                          f"{settings.output_interval:g} s records {samples:.3g} samples (at "
                          f"most {MAX_SAMPLES}): shorten the run or raise run.output_interval")
    return dict(settings.__dict__), settings


def check_ramp(ramp: DensityRamp | None, density: float, run: RunSettings) -> None:
    """A density ramp keeps the density within its range until ``run.t_end``, in a bounded
    number of steps."""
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


def parse_plots(raw: Any) -> tuple[dict, PlotSettings]:
    """The ``plots`` section: (normalised data, PlotSettings)."""
    p = checks.mapping(raw, "plots", SECTION_KEYS["plots"])
    points: dict[str, tuple[float, float]] = {}
    raw_points = p.get("points")
    if raw_points is not None:
        if not isinstance(raw_points, Mapping):
            raise ConfigError(f"plots.points must be a mapping of names to [x, y], got "
                              f"{show(raw_points)}")
        for name, value in raw_points.items():
            if not isinstance(name, str) or not POINT_NAME.match(name):
                raise ConfigError(f"plots.points: a point name must be a letter followed by "
                                  f"up to 15 letters, digits or _, got {show(name)}")
            points[name] = checks.vector(value, f"plots.points.{name}", 2)
    times = p.get("outline_times")
    if times is not None:
        if not isinstance(times, (list, tuple)) or not times:
            raise ConfigError(f"plots.outline_times must be a non-empty list of times (s), "
                              f"got {show(times)}")
        times = tuple(checks.number(v, f"plots.outline_times[{i}]", ge=0)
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


def parse_drive_table(raw: Any) -> tuple[dict, DriveTable]:
    """The ``drive_table`` section: (normalised data, DriveTable)."""
    d = checks.mapping(raw, "drive_table", SECTION_KEYS["drive_table"])
    mode = checks.choice(d.get("mode"), "drive_table.mode", DRIVE_TABLE_MODES)
    times, values = d.get("times"), d.get("values")
    if not isinstance(times, list) or not times:
        raise ConfigError(f"drive_table.times must be a non-empty list of times (s), got "
                          f"{show(times)}")
    if not isinstance(values, list) or len(values) != len(times):
        raise ConfigError("drive_table.values must be a list with one entry per time")
    ts = [checks.number(t, f"drive_table.times[{k}]", ge=0) for k, t in enumerate(times)]
    if ts[0] != 0.0 or any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise ConfigError("drive_table.times must start at 0 and increase strictly")
    vs = [tuple(checks.vector(v, f"drive_table.values[{k}]", 2)) for k, v in enumerate(values)]
    if mode == "contraction":
        g = limits.G_ENTRY_MAX
        for k, (gamma, axis) in enumerate(vs):
            if not 1.0 / g <= gamma <= g:
                raise ConfigError(f"drive_table.values[{k}]: gamma must lie in [{1 / g:g}, "
                                  f"{g:g}], got {show(gamma)}")
            checks.number(axis, f"drive_table.values[{k}][1]", ge=-1.0e6, le=1.0e6)
    else:
        for k, v in enumerate(vs):
            for j, q in enumerate(v):
                checks.number(q, f"drive_table.values[{k}][{j}]", ge=-limits.COUPLE_MAX,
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


def parse_density_ramp(raw: Any, output_interval: float
                       ) -> tuple[dict | None, DensityRamp | None]:
    """The ``density_ramp`` section (optional): (normalised data, DensityRamp); the
    interval defaults to ``run.output_interval``."""
    if raw is None:
        return None, None
    r = checks.mapping(raw, "density_ramp", SECTION_KEYS["density_ramp"])
    if "rate" not in r:
        raise ConfigError("density_ramp.rate is required (kg/m^3/s)")
    ramp = DensityRamp(
        start=checks.number(r.get("start", 0.0), "density_ramp.start", ge=0),
        rate=checks.number(r["rate"], "density_ramp.rate"),
        interval=_optional(r.get("interval"), checks.number, "density_ramp.interval", gt=0)
        or output_interval,
    )
    return dict(ramp.__dict__), ramp
