"""The ranges of the physical parameters and the up-front checks of what they imply.

:mod:`checks` says whether one value is of the right kind; this module holds the
bounds within which the compiled core's arithmetic is finite and its work bounded, and
the checks of quantities derived from several parameters (mass, weight, the calibrated
repulsion, the cost of the fastest elastic mode; the energy stored in the contact layer
at the start, which needs the compiled core, is checked by :mod:`start_check`).  Every
message names the keys (``body.size``, ``contact.d0``, ``initial.clearance``, ...) and
their values.  The bounds are documented in
docs/config.md (Limits) and docs/envs.md.
"""

from __future__ import annotations

import math

import numpy as np

from contractile_gym import checks
from contractile_gym.checks import ParameterError

# one-value ranges (inclusive)
SIZE_RANGE = (1.0e-3, 1.0e3)  # m: body.size, and a polygon's diameter
DENSITY_RANGE = (1.0e-3, 1.0e6)  # kg/m^3
C1_MAX = 1.0e12  # Pa
MU_MAX = 1.0e10  # Pa s
MU_V_MAX = 1.0e12  # Pa s
GRAVITY_MAX = 1.0e3  # m/s^2 (about 100 g)
D0_OVER_SIZE = (1.0e-5, 0.1)  # contact.d0 (and calibration_edge's d0) / body size
COORDINATE_MAX = 1.0e6  # m: positions (support point, initial position, polygon vertices)
SPEED_MAX = 1.0e4  # m/s: initial velocity components
RATE_MAX = 1.0e4  # 1/s: initial angular velocity and stretch rates
COUPLE_MAX = 1.0e12  # Pa: drive couples
DRIVE_RATE_MAX = 1.0e4  # 1/s: drive frequencies and contraction rates
G_ENTRY_MAX = 100.0  # entries of a relaxed shape G (det 1): stretches up to about 100
TOL_RANGE = (1.0e-12, 0.1)  # integrator tolerance (run.tol, the envs' tol, BodyBatch)

# contact coefficients
ALPHA_R_RATIO = 1.0e6  # a given alpha_r within this factor of the calibrated value
ADHESION_RATIO = 1.0e6  # adhesion tractions at d0, relative to the repulsion's
DAMPING_AT_D0_MAX = 1.0e15  # Pa s/m: beta_d and beta_f at d0 (the paper's largest: 1.6e10)

# the start: energy stored in the contact layer, in units of m |g| size (the body would
# be thrown this many body sizes high); zero gravity: in units of alpha_r d0^-nu_r size^2

# envs: integrator steps per control step, estimated from the fastest elastic mode
STEPS_WARN = 2_000  # about 100 x the standard body's cost
STEPS_MAX = 20_000  # refused beyond (about 1 s of wall time per control step and more)


def d0_range(size: float) -> tuple[float, float]:
    """The admissible contact.d0 (m) for a body of this size (m)."""
    return D0_OVER_SIZE[0] * size, D0_OVER_SIZE[1] * size


def check_tol(tol: float, path: str = "tol") -> float:
    """The integrator tolerance within TOL_RANGE, as a float; the one range of every layer
    (run.tol, the envs' tol, a BodyBatch's tol)."""
    return checks.number(tol, path, ge=TOL_RANGE[0], le=TOL_RANGE[1])


def check_d0(d0: float, size: float, size_key: str = "body.size") -> None:
    lo, hi = d0_range(size)
    if not lo <= d0 <= hi:
        raise ParameterError(
            f"contact.d0 must lie in [{lo:.3g}, {hi:.3g}] m for {size_key} {size:g} m "
            f"({D0_OVER_SIZE[0]:g} to {D0_OVER_SIZE[1]:g} of the body size: a thicker contact "
            f"layer is not a contact, a thinner one makes the resting state take unbounded "
            f"work to find), got {d0:g}")


def check_contact(values: dict, alpha_r: float, calibrated: float | None, given: set) -> None:
    """The contact coefficients (SI form, ``values`` as parse_contact builds them) within
    the ranges above; ``calibrated`` is the alpha_r that carries the weight at d0 (None
    without gravity), ``given`` the keys the user gave (to name the form used)."""
    def key(name: str, alt: str) -> str:
        return f"contact.{alt}" if alt in given else f"contact.{name}"

    if calibrated is not None and "alpha_r" in given:
        ratio = alpha_r / calibrated
        if not 1.0 / ALPHA_R_RATIO <= ratio <= ALPHA_R_RATIO:
            raise ParameterError(
                f"contact.alpha_r {alpha_r:g} is {ratio:.3g} times the value that carries the "
                f"body's weight at contact.d0 ({calibrated:.4g}); it must lie within a factor "
                f"{ALPHA_R_RATIO:g} of it (or leave alpha_r out to calibrate it)")
    d0, nu_r = values["d0"], values["nu_r"]
    repulsion = alpha_r * d0 ** (-nu_r)
    for name, alt, traction in (
            ("beta_r", "beta_r_over_alpha_r", values["beta_r"] * d0 ** (-nu_r)),
            ("beta_a", "beta_a_over_alpha_r", values["beta_a"] * d0 ** (-values["nu_a"]))):
        if name == "beta_a" and values["nu_a"] >= nu_r:
            continue  # refused by Contact: nu_a must be < nu_r
        if not traction <= ADHESION_RATIO * repulsion:
            raise ParameterError(
                f"{key(name, alt)}: the adhesion traction at d0 ({traction:.3g} Pa) must be at "
                f"most {ADHESION_RATIO:g} times the repulsion's ({repulsion:.3g} Pa)")
    for name, alt, nu in (("beta_d", "beta_d_at_d0", "nu_d"), ("beta_f", "beta_f_at_d0", "nu_f")):
        at_d0 = values[name] * d0 ** (-values[nu])
        if not at_d0 <= DAMPING_AT_D0_MAX:
            raise ParameterError(f"{key(name, alt)}: {name} at d0 ({alt} = {at_d0:.3g} Pa s/m) "
                                 f"must be <= {DAMPING_AT_D0_MAX:g} Pa s/m")


def _finite_positive(value: float) -> bool:
    return math.isfinite(value) and value > 0


def check_derived(model, alpha_r: float) -> None:
    """Mass, Euler tensor, weight and the repulsion at d0 of ``model`` finite and > 0."""
    m, c, s = model.material, model.contact, model.shape
    size_key = "body.vertices" if s.kind == "polygon" else "body.size"
    inputs = f"body.density {m.density:g} kg/m^3, {size_key} {s.size:g} m"
    mass = m.density * s.area
    if not _finite_positive(mass):
        raise ParameterError(f"{inputs}: the mass {mass:g} kg/m is not a finite positive number")
    euler = m.density * s.second_moment()
    if not (np.all(np.isfinite(euler)) and euler[0, 0] > 0 and euler[1, 1] > 0):
        raise ParameterError(f"{inputs}: the Euler tensor is not finite and positive")
    weight = mass * float(np.hypot(*model.gravity))
    if not math.isfinite(weight):
        raise ParameterError(f"{inputs}, gravity {list(model.gravity)}: the weight is not finite")
    if not _finite_positive(alpha_r):
        raise ParameterError(f"contact.alpha_r {alpha_r:g} (from contact.d0 {c.d0:g} m, "
                             f"contact.nu_r {c.nu_r}, {inputs}) is not a finite positive number")
    at_d0 = alpha_r * c.d0 ** (-c.nu_r)
    if not _finite_positive(at_d0) or not math.isfinite(at_d0 * s.size**2):
        raise ParameterError(f"contact.alpha_r {alpha_r:g} with contact.d0 {c.d0:g} m and "
                             f"contact.nu_r {c.nu_r}: the repulsion at d0 ({at_d0:g} Pa) is not "
                             f"finite and positive")
    if not m.rigid and not math.isfinite(m.c1 * s.area):
        raise ParameterError(f"body.c1 {m.c1:g} Pa with {inputs}: the elastic energy scale "
                             f"is not finite")


def fastest_mode(model) -> float:
    """omega (rad/s) of the free shear mode, omega^2 = 8 c1 vol / K_e with K_e the trace
    of the Euler tensor (docs/physics.md, Free shear-mode frequency)."""
    if model.material.rigid:
        return 0.0
    s = model.shape
    ke = float(np.trace(model.material.density * s.second_moment()))
    return math.sqrt(8.0 * model.material.c1 * s.area / ke)


def steps_per_interval(model, dt: float, tol: float) -> float:
    """About how many integrator steps one interval dt takes: the adaptive third-order
    step resolves the fastest elastic mode with h ~ tol^(1/3) / omega."""
    return max(1.0, dt * fastest_mode(model) * tol ** (-1.0 / 3.0))
