"""Validated parameters of a body, its support and its drive, packed for the kernels.

Everything here is plain Python + numpy: the dataclasses check their values when built
with :mod:`checks` (a wrong value raises :class:`~checks.ParameterError`, a
``ValueError``, naming the key in the configuration vocabulary: ``body.c1`` for a
material field, ``contact.nu_f``, ``support.normal``, ``drive.gamma0``), and
:meth:`BodyModel.pack` turns them into one row of the arrays described in :mod:`layout`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from contractile_gym import checks
from contractile_gym.physics.model import layout, limits
from contractile_gym.physics.model.shapes import Shape, calibrated_alpha_r, disk


@dataclass(frozen=True)
class Material:
    """Body material. A rigid body ignores c1, mu and mu_v."""

    density: float = 1.0e3  # kg/m^3 (per unit depth: kg/m^2 of area)
    rigid: bool = False
    c1: float = 6.0e4  # Pa, neo-Hookean modulus
    mu: float = 1.0e2  # Pa s, viscosity
    mu_v: float = 1.0e6  # Pa s, resistance to contraction

    def __post_init__(self) -> None:
        checks.number(self.density, "body.density", ge=limits.DENSITY_RANGE[0],
                      le=limits.DENSITY_RANGE[1])
        checks.boolean(self.rigid, "body.rigid")
        checks.number(self.c1, "body.c1", gt=0, le=limits.C1_MAX)
        checks.number(self.mu, "body.mu", ge=0, le=limits.MU_MAX)
        checks.number(self.mu_v, "body.mu_v", gt=0, le=limits.MU_V_MAX)


@dataclass(frozen=True)
class Contact:
    """Contact force fields (docs/physics.md, Contact fields), coefficients in SI units.

    ``alpha_r=None`` calibrates repulsion so that a square of edge
    ``calibration_edge`` (default: the body size) and the body's density rests flat at d0.
    """

    d0: float = 0.002
    nu_r: int = 8
    alpha_r: float | None = None
    calibration_edge: float | None = None
    beta_r: float = 0.0  # adhesion, repulsive part (exponent nu_r)
    beta_a: float = 0.0  # adhesion, attractive part
    nu_a: int = 6
    beta_d: float = 0.0  # impact damping
    nu_d: int = 2
    beta_f: float = 0.0  # viscous friction
    nu_f: int = 2

    def __post_init__(self) -> None:
        checks.number(self.d0, "contact.d0", gt=0)
        checks.exponent(self.nu_r, "contact.nu_r", 2)
        checks.exponent(self.nu_a, "contact.nu_a", 2)
        checks.exponent(self.nu_d, "contact.nu_d", 1)
        checks.exponent(self.nu_f, "contact.nu_f", 1)
        if self.alpha_r is not None:
            checks.number(self.alpha_r, "contact.alpha_r", gt=0)
        if self.calibration_edge is not None:
            checks.number(self.calibration_edge, "contact.calibration_edge",
                          ge=limits.SIZE_RANGE[0], le=limits.SIZE_RANGE[1])
        for name in ("beta_r", "beta_a", "beta_d", "beta_f"):
            checks.number(getattr(self, name), f"contact.{name}", ge=0)
        if self.beta_a > 0 and self.nu_a >= self.nu_r:
            raise checks.ParameterError("contact.nu_a must be < contact.nu_r (repulsion must win "
                                        "as d -> 0)")


@dataclass(frozen=True)
class Support:
    """The rigid plane: a point on it and its unit normal, pointing to the body's side."""

    point: tuple[float, float] = (0.0, 0.0)
    normal: tuple[float, float] = (0.0, 1.0)

    def __post_init__(self) -> None:
        n = np.array(checks.vector(self.normal, "support.normal", 2))
        for i, c in enumerate(checks.vector(self.point, "support.point", 2)):
            checks.number(c, f"support.point[{i}]", ge=-limits.COORDINATE_MAX,
                          le=limits.COORDINATE_MAX)
        if not np.hypot(*n) > 0:
            raise checks.ParameterError(f"support.normal must be a non-zero 2-vector, got "
                                        f"{self.normal!r}")
        p = np.array(checks.vector(self.point, "support.point", 2))
        object.__setattr__(self, "normal", tuple(float(c) for c in n / np.hypot(*n)))
        object.__setattr__(self, "point", tuple(float(c) for c in p))


DRIVE_KINDS = {
    "passive": layout.DRIVE_PASSIVE,
    "couple": layout.DRIVE_COUPLE,
    "rotating_contraction": layout.DRIVE_ROTATING_CONTRACTION,
    "contraction_rate": layout.DRIVE_CONTRACTION_RATE,
}


@dataclass(frozen=True)
class Drive:
    """How the relaxed shape G is driven.

    * ``passive``: G frozen at its initial value.
    * ``couple``: Q(t) = Qc + sin(omega t + phase) Qa, with Qc = [[qc_a, qc_b], [qc_b, -qc_a]]
      and Qa = [[qa_a, qa_b], [qa_b, -qa_a]] (Pa); G evolves by eq. (24).
    * ``rotating_contraction`` (Fig. 9): G = R(a) diag(g, 1/g) R(a)^T with
      g = 1 + (gamma0 - 1) sin(omega t + phase), a = axis0 + spin t.
    * ``contraction_rate``: G(t) = exp((t - t0) X) G0 with X = [[x11, x12], [x21, -x11]] (1/s).
    """

    kind: str = "passive"
    qc_a: float = 0.0
    qc_b: float = 0.0
    qa_a: float = 0.0
    qa_b: float = 0.0
    omega: float = 0.0
    phase: float = 0.0
    gamma0: float = 1.0
    axis0: float = 0.0
    spin: float = 0.0
    x11: float = 0.0
    x12: float = 0.0
    x21: float = 0.0
    g0: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 1.0)
    t0: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in DRIVE_KINDS:
            raise checks.ParameterError(f"drive.kind must be one of {sorted(DRIVE_KINDS)}, got "
                                        f"{self.kind!r}")
        bounds = dict.fromkeys(("qc_a", "qc_b", "qa_a", "qa_b"), limits.COUPLE_MAX)
        bounds.update(dict.fromkeys(("omega", "spin", "x11", "x12", "x21"),
                                    limits.DRIVE_RATE_MAX))
        bounds.update(dict.fromkeys(("phase", "axis0", "t0"), 1.0e6))
        for name, bound in bounds.items():
            checks.number(getattr(self, name), f"drive.{name}", ge=-bound, le=bound)
        checks.number(self.gamma0, "drive.gamma0", gt=0.0, lt=2.0)  # G stays positive
        g0 = checks.vector(self.g0, "drive.g0", 4)
        for i, c in enumerate(g0):
            checks.number(c, f"drive.g0[{i}]", ge=-limits.G_ENTRY_MAX, le=limits.G_ENTRY_MAX)
        if abs(g0[0] * g0[3] - g0[1] * g0[2] - 1.0) > 1e-9:
            raise checks.ParameterError(f"drive.g0 must be a 2x2 matrix (row-major) with det 1, "
                                        f"got {self.g0!r}")

    def pack(self) -> np.ndarray:
        row = np.zeros(layout.ND)
        if self.kind == "couple":
            row[[layout.DR_QC_A, layout.DR_QC_B, layout.DR_QA_A, layout.DR_QA_B]] = (
                self.qc_a, self.qc_b, self.qa_a, self.qa_b)
            row[layout.DR_OMEGA] = self.omega
            row[layout.DR_PHASE] = self.phase
        elif self.kind == "rotating_contraction":
            row[layout.DR_GAMMA0] = self.gamma0
            row[layout.DR_G_OMEGA] = self.omega
            row[layout.DR_G_PHASE] = self.phase
            row[layout.DR_AXIS0] = self.axis0
            row[layout.DR_SPIN] = self.spin
        elif self.kind == "contraction_rate":
            row[[layout.DR_X11, layout.DR_X12, layout.DR_X21]] = (self.x11, self.x12, self.x21)
            row[[layout.DR_G11, layout.DR_G12, layout.DR_G21, layout.DR_G22]] = self.g0
            row[layout.DR_T0] = self.t0
        return row


@dataclass(frozen=True)
class BodyModel:
    """A body on a support: shape, material, contact, gravity and drive."""

    shape: Shape = field(default_factory=lambda: disk(1.0))
    material: Material = field(default_factory=Material)
    contact: Contact = field(default_factory=Contact)
    support: Support = field(default_factory=Support)
    gravity: tuple[float, float] = (0.0, -9.81)
    drive: Drive = field(default_factory=Drive)

    def __post_init__(self) -> None:
        g = checks.vector(self.gravity, "gravity", 2)
        if not math.hypot(*g) <= limits.GRAVITY_MAX:
            raise checks.ParameterError(f"gravity must have a magnitude <= "
                                        f"{limits.GRAVITY_MAX:g} m/s^2, got {list(g)}")
        size_key = "body.vertices (diameter)" if self.shape.kind == "polygon" else "body.size"
        checks.number(self.shape.size, size_key, ge=limits.SIZE_RANGE[0],
                      le=limits.SIZE_RANGE[1])
        limits.check_d0(self.contact.d0, self.shape.size, size_key)
        if self.contact.calibration_edge is not None:
            limits.check_d0(self.contact.d0, self.contact.calibration_edge,
                            "contact.calibration_edge")
        limits.check_derived(self, self.alpha_r)
        if self.material.rigid and self.drive.kind != "passive":
            raise checks.ParameterError("a rigid body cannot contract: drive.kind must be "
                                        "'passive'")

    @property
    def mass(self) -> float:
        return self.material.density * self.shape.area

    @property
    def alpha_r(self) -> float:
        c = self.contact
        if c.alpha_r is not None:
            return float(c.alpha_r)
        gnorm = float(np.hypot(*self.gravity))
        if gnorm == 0.0:
            raise checks.ParameterError("contact.alpha_r must be given when gravity is zero "
                             "(the d0 calibration uses the weight)")
        edge = c.calibration_edge if c.calibration_edge is not None else self.shape.size
        return calibrated_alpha_r(self.material.density, edge, gnorm, c.d0, c.nu_r)

    def pack(self, alpha_r: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                          np.ndarray]:
        """(prm, iprm, verts, drive) rows for the kernels."""
        m, c, s = self.material, self.contact, self.shape
        prm = np.zeros(layout.NP)
        prm[layout.P_RHO] = m.density
        prm[layout.P_MASS] = self.mass
        prm[layout.P_VOL] = s.area
        e = m.density * s.second_moment()
        prm[[layout.P_E11, layout.P_E12, layout.P_E22]] = e[0, 0], e[0, 1], e[1, 1]
        prm[layout.P_C1] = m.c1
        prm[layout.P_MU] = m.mu
        prm[layout.P_MUV] = m.mu_v
        prm[[layout.P_GX, layout.P_GY]] = self.gravity
        prm[[layout.P_OX, layout.P_OY]] = self.support.point
        prm[[layout.P_NX, layout.P_NY]] = self.support.normal
        prm[layout.P_ALPHA_R] = self.alpha_r if alpha_r is None else alpha_r
        prm[layout.P_BETA_R] = c.beta_r
        prm[layout.P_BETA_A] = c.beta_a
        prm[layout.P_BETA_D] = c.beta_d
        prm[layout.P_BETA_F] = c.beta_f
        prm[layout.P_RADIUS] = s.radius
        prm[layout.P_LENGTH] = s.size
        prm[layout.P_D0] = c.d0
        iprm = np.zeros(layout.NI, dtype=np.int64)
        iprm[layout.I_SHAPE] = layout.SHAPE_DISK if s.kind == "disk" else layout.SHAPE_POLYGON
        iprm[layout.I_NVERT] = len(s.vertices)
        iprm[layout.I_RIGID] = int(m.rigid)
        iprm[[layout.I_NU_R, layout.I_NU_A, layout.I_NU_D, layout.I_NU_F]] = (
            c.nu_r, c.nu_a, c.nu_d, c.nu_f)
        iprm[layout.I_DRIVE] = DRIVE_KINDS[self.drive.kind]
        verts = np.zeros((layout.MAXV, 2))
        verts[: len(s.vertices)] = s.vertices
        return prm, iprm, verts, self.drive.pack()
