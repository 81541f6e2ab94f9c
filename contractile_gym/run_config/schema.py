"""What a run config holds: its sections and keys, and the objects they become.

docs/config.md documents every key; this module is its counterpart in code (the key
tuples the section parsers accept, the dataclasses they fill).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from contractile_gym.checks import ParameterError
from contractile_gym.physics.batch import DEFAULT_MAX_STEPS, DEFAULT_TOL
from contractile_gym.physics.model.actuation import rate_between
from contractile_gym.physics.model.params import Drive

# A configuration that cannot be used; the message names the offending key path.  One
# class for run configs, env keywords and the physics dataclasses (checks.py).
ConfigError = ParameterError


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
        """The relaxed shape G_k of a contraction table at ``times[k]``."""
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
    """The ``run`` section: how long to simulate, how often to record, and the integrator's
    tolerance and step budget."""

    t_end: float = 2.0
    output_interval: float = 0.01
    tol: float = DEFAULT_TOL
    max_steps: int = DEFAULT_MAX_STEPS


# --------------------------------------------------------------------------- keys

TOP_LEVEL_KEYS = ("body", "contact", "support", "gravity", "drive", "drive_table", "initial",
                  "density_ramp", "run", "plots")
# contact coefficient -> its alternative form (value = coefficient / factor)
CONTACT_ALTERNATIVES = {"beta_r": "beta_r_over_alpha_r", "beta_a": "beta_a_over_alpha_r",
                        "beta_d": "beta_d_at_d0", "beta_f": "beta_f_at_d0"}
_CONTACT_PLAIN = ("d0", "nu_r", "alpha_r", "calibration_edge", "nu_a", "nu_d", "nu_f")
# drive.kind -> the keys that kind reads
DRIVE_KEYS = {
    "passive": (),
    "couple": ("qc_a", "qc_b", "qa_a", "qa_b", "omega", "phase", "period"),
    "rotating_contraction": ("gamma0", "omega", "phase", "axis0", "spin", "period"),
    "contraction_rate": ("x11", "x12", "x21", "g0", "t0"),
}
# section -> its keys (the drive's depend on its kind: DRIVE_KEYS)
SECTION_KEYS = {
    "body": ("shape", "size", "vertices", "rigid", "density", "c1", "mu", "mu_v"),
    "contact": _CONTACT_PLAIN + tuple(k for pair in CONTACT_ALTERNATIVES.items() for k in pair),
    "support": ("point", "normal"),
    "drive": ("kind",) + tuple(sorted({k for keys in DRIVE_KEYS.values() for k in keys})),
    "drive_table": ("mode", "times", "values"),
    "initial": tuple(InitialConditions.__dataclass_fields__),
    "density_ramp": ("start", "rate", "interval"),
    "run": tuple(RunSettings.__dataclass_fields__),
    "plots": tuple(PlotSettings.__dataclass_fields__),
}
BODY_SHAPES = ("disk", "square", "polygon")
DRIVE_TABLE_MODES = ("couple", "contraction")
POINT_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,15}$")  # plots.points names

MAX_STEPS_LIMIT = 2**63 - 1  # the integrator counts steps in int64
MAX_SAMPLES = 1_000_000  # recorded samples (t_end / output_interval): bounded memory
