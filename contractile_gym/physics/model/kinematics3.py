"""Reduced coordinates of an isochoric 3-D deformation gradient: the chart P = R(phi) U(u).

The 3-D counterpart of :mod:`kinematics` (docs/physics.md, Kinematics).  The shape has
the 8 coordinates ``q = (phi1, phi2, phi3, u1, ..., u5)``; a rigid body uses the first 3.

Rotation
--------
``R(phi) = exp(hat(phi))`` by Rodrigues' formula, with ``x = |phi|``, ``t = x^2``:

    R = I + A hat(phi) + alpha hat(phi)^2,   A = sin(x)/x,  alpha = (1 - cos x)/x^2.

Its right Jacobian ``Jr`` (``R(phi + d) = R(phi) exp(hat(Jr d)) + O(d^2)``) and inverse are

    Jr = I - alpha hat(phi) + beta hat(phi)^2,           beta  = (x - sin x)/x^3,
    Jr^-1 = I + hat(phi)/2 + gamma hat(phi)^2,           gamma = -alpha1 / (2 alpha),

so that ``dR/dphi_i = R hat(Jr e_i)`` and the body angular velocity is
``Omega = Jr phid`` (``dR/dt = R hat(Omega)``).  Along ``phi(s) = phi + s phid``
(``phid`` fixed, i.e. at ``phidd = 0``),

    d2R/ds2 = R (hat(Omega)^2 + hat(Omegad)),   Omegad = (dJr/ds) phid,

and differentiating Jr with ``d alpha/ds = alpha1 (phi . phid)``, ``d beta/ds =
beta1 (phi . phid)`` (``alpha1 = alpha'(x)/x = (A - 2 alpha)/x^2``, ``beta1 = beta'(x)/x =
(alpha - 3 beta)/x^2``), the terms with ``phid x phid = 0`` dropping out:

    Omegad = (phi . phid) (beta1 phi x (phi x phid) - alpha1 phi x phid)
             + beta phid x (phi x phid).

That is ``rotation_curvature = sum_ij d2R/dphi_i dphi_j phid_i phid_j`` in closed form.
The five coefficients are even, entire functions of x, evaluated as functions of ``t``:
by their Taylor series (12 terms, Horner) for ``t < 4`` (``|phi| < 2``) and in closed
form above.  Why 2: the closed forms of beta, alpha1, beta1 are differences of O(1)
terms that cancel to O(x^2) (e.g. A - 2 alpha = -x^2/12 + ...), so they lose about
(6 .. 60) eps/x^2: at ``|phi| = 2`` the worst (beta1) is within 16 ulp and the others
within 3 (at 1 rad beta1 would lose 42); below 2, 12 terms of the series (truncation
under 1e-18 relative at t = 4) are within about 1 ulp, all checked against mpmath.
A and alpha have no cancellation; ``phi = 0`` exactly (or ``t`` underflowing) is just
the series' first term.
The chart is valid for ``|phi| < 2 pi`` (Jr is singular at ``|phi| = 2 pi``); the caller
keeps ``|phi| <= pi`` by re-basing (``phi -> phi (1 - 2 pi/|phi|)`` describes the same R),
which is not done here.  :func:`log_rotation` returns ``|phi| <= pi``.

Stretch
-------
``u = (U12, U13, U22, U23, U33)``; with ``b = (U12, U13)``, ``B = [[U22, U23], [U23, U33]]``,

    U = [[a, b^T], [b, B]],   det U = det B (a - b^T B^-1 b) = 1  =>  a = 1/det B + b^T B^-1 b,

the exact generalization of the plane's ``U11 = (1 + kappa^2)/chi`` (``kappa = U12``,
``chi = U22 = B``).  It is a global chart of the symmetric positive definite unimodular
matrices on the domain {B positive definite} = {U22 > 0, U22 U33 - U23^2 > 0}
(:func:`stretch_admissible`, the analogue of chi > 0): the Schur complement
``a - b^T B^-1 b = 1/det B`` is then positive, so U is.  Only ``U11 = a`` is nonlinear in
u.  With ``h = 1/det B``, ``g = B^-1 b``, and along ``u + s ud``:

    da/ds   = 2 bd . g - g^T Bd g - h tr(B^-1 Bd),
    d2a/ds2 = h (tr(M)^2 + tr(M^2)) + 2 w^T B^-1 w,   M = B^-1 Bd,  w = bd - Bd g.

``a`` is evaluated as ``1/det B + c^2/(U33 det B) + U13^2/U33`` (``c = U33 U12 - U23 U13``):
a sum of positive terms, where the textbook form ``(1 + b^T adj(B) b)/det B`` cancels.

Deformation gradient
--------------------
``P = R(phi) U(u)``: det P = 1 to round-off for any coordinates.  The derivatives are
returned in the *lab frame* (``tangents``, ``rate``, ``quadratic_acceleration``) and, as
:mod:`kinematics` does, in the *body frame* (``body_*``: the lab quantity is ``R`` times
it):

    dP/dphi_i = R hat(Jr e_i) U,    dP/du_k = R dU/du_k,
    dP/dt     = R (hat(Omega) U + Ud),
    sum_ij d2P/dq_i dq_j qd_i qd_j = R ((hat(Omega)^2 + hat(Omegad)) U + 2 hat(Omega) Ud + Udd)

(``Udd = stretch_curvature``).  The plane model is the special case ``phi = (0, 0, theta)``,
``u = (kappa, 0, chi, 0, 1)``: ``P = [[P2, 0], [0, 1]]``, and motions with
``phi1 = phi2 = U13 = U23 = 0`` (and their rates) stay block diagonal (the plane x3 = 0 is
a plane of symmetry), U33 free.

Inverse chart
-------------
:func:`coordinates_of` takes the polar decomposition ``P = R U`` by Higham's scaled Newton
iteration ``X <- (z X + X^-T / z)/2`` (Frobenius scaling ``z = (|X^-1|/|X|)^(1/2)``,
switched off near convergence; ``X^-T = cof(X)/det X``): 2 to 6 steps for cond U up
to 1e4, no eigen-solver; then ``U = sym(R^T P)``.  Checked against 40-digit mpmath:
R is within ``eps s1/(s2 + s3)`` of the exact polar factor (s the singular values;
that is its condition number) and U within ``2 eps s1`` for cond P up to ~1e4 (U's
error grows beyond: ~10 eps s1 at cond 1e6, ~200 eps s1 at 1e9).  ``phi = log R`` via
the unit quaternion of R (Shepperd's method: the largest of 4 w^2, 4 v_i^2 is taken
from the diagonal, so no division by a small number, near |phi| = pi included), then
``phi = 2 atan2(|v|, w) v/|v|`` with ``w >= 0``, so ``|phi| <= pi``.
:func:`coordinate_rates_of` solves ``dP/dt = sum_i dP/dq_i qd_i`` by exact elimination:
``B = R^T dP/dt = hat(Omega) U + Ud``; its skew part is ``hat((tr U I - U) Omega)/2``
(U symmetric), which fixes ``Omega`` (``tr U I - U`` is positive definite); ``phid =
Jr^-1 Omega``; ``ud`` is read off ``sym(B - hat(Omega) U)``.  The remaining (1, 1)
equation is the consistency condition ``tr(P^-1 dP/dt) = 0`` and is not used.
"""

from __future__ import annotations

import math
from fractions import Fraction
from math import factorial

from numba import njit

from contractile_gym.physics.model.linalg3 import (
    add,
    cofactor,
    cross,
    ddot,
    det,
    dot,
    hat,
    inv,
    mm,
    mtm,
    mv,
    outer,
    scale,
    sub,
    sym,
    vee,
)

__all__ = [
    "IDENTITY_STRETCH", "NQ_SHAPE", "NQ_RIGID",
    "rotation", "right_jacobian", "right_jacobian_inverse", "angular_velocity",
    "quadratic_angular_acceleration", "rotation_tangents", "rotation_curvature",
    "stretch", "stretch_admissible", "stretch_tangents", "stretch_rate", "stretch_curvature",
    "matrix_of", "tangents", "rate", "quadratic_acceleration",
    "body_tangents", "body_rate", "body_quadratic_acceleration",
    "polar_decomposition", "log_rotation", "coordinates_of", "coordinate_rates_of",
]

NQ_SHAPE = 8  # (phi1, phi2, phi3, U12, U13, U22, U23, U33)
NQ_RIGID = 3  # (phi1, phi2, phi3)
IDENTITY_STRETCH = (0.0, 0.0, 1.0, 0.0, 1.0)  # u of U = I (exactly: stretch gives I's bits)

SERIES_BELOW = 4.0  # t = |phi|^2 below which the coefficients come from their series
_NTERMS = 12
_NAN_MATRIX = (math.nan,) * 9


def _taylor(coefficient):
    """Coefficients c_k of a series in t = x^2, each the float nearest the exact rational."""
    return tuple(float(coefficient(k)) for k in range(_NTERMS))


_SERIES_A = _taylor(lambda k: Fraction((-1) ** k, factorial(2 * k + 1)))  # sin x / x
_SERIES_ALPHA = _taylor(lambda k: Fraction((-1) ** k, factorial(2 * k + 2)))  # (1 - cos x)/x^2
_SERIES_BETA = _taylor(lambda k: Fraction((-1) ** k, factorial(2 * k + 3)))  # (x - sin x)/x^3
# alpha1 = alpha'(x)/x = 2 d alpha/dt, beta1 = 2 d beta/dt
_SERIES_ALPHA1 = _taylor(lambda k: Fraction(2 * (k + 1) * (-1) ** (k + 1), factorial(2 * k + 4)))
_SERIES_BETA1 = _taylor(lambda k: Fraction(2 * (k + 1) * (-1) ** (k + 1), factorial(2 * k + 5)))


@njit(cache=True, error_model="numpy")
def _horner(c, t):
    s = c[len(c) - 1]
    for k in range(len(c) - 2, -1, -1):
        s = s * t + c[k]
    return s


@njit(cache=True, error_model="numpy")
def _sinc(t):
    """A = sin(x)/x."""
    if t < SERIES_BELOW:
        return _horner(_SERIES_A, t)
    x = math.sqrt(t)
    return math.sin(x) / x


@njit(cache=True, error_model="numpy")
def _alpha(t):
    """alpha = (1 - cos x)/x^2 = (sin(x/2)/(x/2))^2 / 2: no cancellation in this form."""
    if t < SERIES_BELOW:
        return _horner(_SERIES_ALPHA, t)
    y = 0.5 * math.sqrt(t)
    s = math.sin(y) / y
    return 0.5 * s * s


@njit(cache=True, error_model="numpy")
def _beta(t):
    """beta = (x - sin x)/x^3."""
    if t < SERIES_BELOW:
        return _horner(_SERIES_BETA, t)
    x = math.sqrt(t)
    return (x - math.sin(x)) / (t * x)


@njit(cache=True, error_model="numpy")
def _alpha1(t):
    """alpha1 = alpha'(x)/x = (A - 2 alpha)/x^2."""
    if t < SERIES_BELOW:
        return _horner(_SERIES_ALPHA1, t)
    return (_sinc(t) - 2.0 * _alpha(t)) / t


@njit(cache=True, error_model="numpy")
def _beta1(t):
    """beta1 = beta'(x)/x = (alpha - 3 beta)/x^2."""
    if t < SERIES_BELOW:
        return _horner(_SERIES_BETA1, t)
    return (_alpha(t) - 3.0 * _beta(t)) / t


@njit(cache=True, error_model="numpy")
def _i_hat_hat2(w, c1, c2):
    """I + c1 hat(w) + c2 hat(w)^2, with hat(w)^2 = w w^T - |w|^2 I written so that the
    diagonal is 1 - c2 (w_j^2 + w_k^2): exactly 1 where the other two components are 0."""
    s0 = w[0] * w[0]
    s1 = w[1] * w[1]
    s2 = w[2] * w[2]
    p01 = c2 * w[0] * w[1]
    p02 = c2 * w[0] * w[2]
    p12 = c2 * w[1] * w[2]
    return (
        1.0 - c2 * (s1 + s2), p01 - c1 * w[2], p02 + c1 * w[1],
        p01 + c1 * w[2], 1.0 - c2 * (s0 + s2), p12 - c1 * w[0],
        p02 - c1 * w[1], p12 + c1 * w[0], 1.0 - c2 * (s0 + s1),
    )


@njit(cache=True, error_model="numpy")
def rotation(phi):
    """R = exp(hat(phi)) (Rodrigues)."""
    t = dot(phi, phi)
    return _i_hat_hat2(phi, _sinc(t), _alpha(t))


@njit(cache=True, error_model="numpy")
def right_jacobian(phi):
    """Jr(phi) = I - alpha hat(phi) + beta hat(phi)^2: dR/dphi_i = R hat(Jr e_i)."""
    t = dot(phi, phi)
    return _i_hat_hat2(phi, -_alpha(t), _beta(t))


@njit(cache=True, error_model="numpy")
def right_jacobian_inverse(phi):
    """Jr(phi)^-1 = I + hat(phi)/2 + gamma hat(phi)^2, gamma = 1/x^2 - (1 + cos x)/(2 x sin x)
    = -alpha1/(2 alpha) (finite for |phi| < 2 pi)."""
    t = dot(phi, phi)
    return _i_hat_hat2(phi, 0.5, -0.5 * _alpha1(t) / _alpha(t))


@njit(cache=True, error_model="numpy")
def angular_velocity(phi, phid):
    """Body angular velocity Omega = Jr(phi) phid: dR/dt = R hat(Omega)."""
    return mv(right_jacobian(phi), phid)


@njit(cache=True, error_model="numpy")
def quadratic_angular_acceleration(phi, phid):
    """dOmega/dt at phidd = 0: (dJr/dt) phid (module docstring)."""
    t = dot(phi, phi)
    c = cross(phi, phid)
    cc = cross(phi, c)
    vc = cross(phid, c)
    pv = dot(phi, phid)
    k1 = pv * _beta1(t)
    k2 = -pv * _alpha1(t)
    b = _beta(t)
    return (k1 * cc[0] + k2 * c[0] + b * vc[0],
            k1 * cc[1] + k2 * c[1] + b * vc[1],
            k1 * cc[2] + k2 * c[2] + b * vc[2])


@njit(cache=True, error_model="numpy")
def _columns(a):
    return (a[0], a[3], a[6]), (a[1], a[4], a[7]), (a[2], a[5], a[8])


@njit(cache=True, error_model="numpy")
def _body_rotation_tangents(phi):
    """hat(Jr e_i), i = 1..3: dR/dphi_i = R hat(Jr e_i)."""
    j0, j1, j2 = _columns(right_jacobian(phi))
    return hat(j0), hat(j1), hat(j2)


@njit(cache=True, error_model="numpy")
def rotation_tangents(phi):
    """(dR/dphi_1, dR/dphi_2, dR/dphi_3) in the lab frame (the rigid body's tangents)."""
    r = rotation(phi)
    h0, h1, h2 = _body_rotation_tangents(phi)
    return mm(r, h0), mm(r, h1), mm(r, h2)


@njit(cache=True, error_model="numpy")
def _omega_terms(phi, phid):
    """(hat(Omega), hat(Omega)^2 + hat(Omegad)): the body-frame velocity and quadratic
    acceleration of R."""
    w = angular_velocity(phi, phid)
    wd = quadratic_angular_acceleration(phi, phid)
    hw = hat(w)
    ww = dot(w, w)
    o = outer(w, w)
    # hat(w)^2 = w w^T - |w|^2 I
    return hw, add((o[0] - ww, o[1], o[2], o[3], o[4] - ww, o[5], o[6], o[7], o[8] - ww),
                   hat(wd))


@njit(cache=True, error_model="numpy")
def rotation_curvature(phi, phid):
    """sum_ij d2R/dphi_i dphi_j phid_i phid_j = R (hat(Omega)^2 + hat(Omegad)), lab frame."""
    return mm(rotation(phi), _omega_terms(phi, phid)[1])


@njit(cache=True, error_model="numpy")
def stretch_admissible(u):
    """True where u is in the chart's domain: B = [[U22, U23], [U23, U33]] positive definite
    (False for NaN)."""
    return u[2] > 0.0 and u[2] * u[4] - u[3] * u[3] > 0.0


@njit(cache=True, error_model="numpy")
def stretch(u):
    """The symmetric unimodular U of u = (U12, U13, U22, U23, U33); U11 from det U = 1."""
    b0, b1, c0, c1, c2 = u[0], u[1], u[2], u[3], u[4]
    h = 1.0 / (c0 * c2 - c1 * c1)
    # b^T B^-1 b = (c2 b0 - c1 b1)^2 h / c2 + b1^2 / c2: positive terms (c2 > 0 on the domain)
    e = c2 * b0 - c1 * b1
    a = h + (e * e * h + b1 * b1) / c2
    return (a, b0, b1, b0, c0, c1, b1, c1, c2)


@njit(cache=True, error_model="numpy")
def _stretch_gradient(u):
    """(h, g0, g1, da/du_k for k = 1..5): h = 1/det B, g = B^-1 b, a = U11."""
    b0, b1, c0, c1, c2 = u[0], u[1], u[2], u[3], u[4]
    h = 1.0 / (c0 * c2 - c1 * c1)
    g0 = (c2 * b0 - c1 * b1) * h
    g1 = (c0 * b1 - c1 * b0) * h
    # a = h + b^T B^-1 b: d(1/det B) = -h tr(B^-1 dB), d(b^T B^-1 b) = 2 db.g - g^T dB g
    return (h, g0, g1, 2.0 * g0, 2.0 * g1, -c2 * h * h - g0 * g0,
            2.0 * (c1 * h * h - g0 * g1), -c0 * h * h - g1 * g1)


@njit(cache=True, error_model="numpy")
def stretch_tangents(u):
    """(dU/du_1, ..., dU/du_5)."""
    d = _stretch_gradient(u)
    return (
        (d[3], 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        (d[4], 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
        (d[5], 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
        (d[6], 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0),
        (d[7], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
    )


@njit(cache=True, error_model="numpy")
def stretch_rate(u, ud):
    """dU/dt."""
    d = _stretch_gradient(u)
    ad = d[3] * ud[0] + d[4] * ud[1] + d[5] * ud[2] + d[6] * ud[3] + d[7] * ud[4]
    return (ad, ud[0], ud[1], ud[0], ud[2], ud[3], ud[1], ud[3], ud[4])


@njit(cache=True, error_model="numpy")
def stretch_curvature(u, ud):
    """sum_kl d2U/du_k du_l ud_k ud_l: only U11 = a is nonlinear,
    d2a = h (tr(M)^2 + tr(M^2)) + 2 w^T B^-1 w, M = B^-1 Bd, w = bd - Bd B^-1 b."""
    c0, c1, c2 = u[2], u[3], u[4]
    bd0, bd1, cd0, cd1, cd2 = ud[0], ud[1], ud[2], ud[3], ud[4]
    d = _stretch_gradient(u)
    h, g0, g1 = d[0], d[1], d[2]
    # M = B^-1 Bd with B^-1 = h [[c2, -c1], [-c1, c0]]
    m00 = h * (c2 * cd0 - c1 * cd1)
    m01 = h * (c2 * cd1 - c1 * cd2)
    m10 = h * (c0 * cd1 - c1 * cd0)
    m11 = h * (c0 * cd2 - c1 * cd1)
    tm = m00 + m11
    w0 = bd0 - cd0 * g0 - cd1 * g1
    w1 = bd1 - cd1 * g0 - cd2 * g1
    a11 = (h * (tm * tm + m00 * m00 + 2.0 * m01 * m10 + m11 * m11)
            + 2.0 * h * (c2 * w0 * w0 - 2.0 * c1 * w0 * w1 + c0 * w1 * w1))
    return (a11, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, error_model="numpy")
def matrix_of(phi, u):
    """P = R(phi) U(u)."""
    return mm(rotation(phi), stretch(u))


@njit(cache=True, error_model="numpy")
def body_tangents(phi, u):
    """A_i with dP/dq_i = R A_i: (hat(Jr e_1) U, hat(Jr e_2) U, hat(Jr e_3) U, dU/du_1..5)."""
    s = stretch(u)
    h0, h1, h2 = _body_rotation_tangents(phi)
    d0, d1, d2, d3, d4 = stretch_tangents(u)
    return mm(h0, s), mm(h1, s), mm(h2, s), d0, d1, d2, d3, d4


@njit(cache=True, error_model="numpy")
def tangents(phi, u):
    """The 8 lab-frame tangents dP/dq_i; a rigid body's are the first 3 at u =
    IDENTITY_STRETCH (= rotation_tangents)."""
    r = rotation(phi)
    a = body_tangents(phi, u)
    return (mm(r, a[0]), mm(r, a[1]), mm(r, a[2]), mm(r, a[3]), mm(r, a[4]), mm(r, a[5]),
            mm(r, a[6]), mm(r, a[7]))


@njit(cache=True, error_model="numpy")
def body_rate(phi, u, phid, ud):
    """R^T dP/dt = hat(Omega) U + dU/dt."""
    return add(mm(hat(angular_velocity(phi, phid)), stretch(u)), stretch_rate(u, ud))


@njit(cache=True, error_model="numpy")
def rate(phi, u, phid, ud):
    """dP/dt in the lab frame."""
    return mm(rotation(phi), body_rate(phi, u, phid, ud))


@njit(cache=True, error_model="numpy")
def body_quadratic_acceleration(phi, u, phid, ud):
    """Body-frame W with sum_ij d2P/dq_i dq_j qd_i qd_j = R W:
    W = (hat(Omega)^2 + hat(Omegad)) U + 2 hat(Omega) dU/dt + d2U(ud, ud)."""
    hw, rr = _omega_terms(phi, phid)
    return add(add(mm(rr, stretch(u)), scale(mm(hw, stretch_rate(u, ud)), 2.0)),
               stretch_curvature(u, ud))


@njit(cache=True, error_model="numpy")
def quadratic_acceleration(phi, u, phid, ud):
    """sum_ij d2P/dq_i dq_j qd_i qd_j in the lab frame (the acceleration of P at qdd = 0)."""
    return mm(rotation(phi), body_quadratic_acceleration(phi, u, phid, ud))


@njit(cache=True, error_model="numpy")
def polar_decomposition(p):
    """(R, U) with p = R U, R a rotation, U symmetric positive definite (det p > 0).

    Higham's scaled Newton iteration; the scaling is dropped once a step moves X less
    than 1e-2 (quadratic convergence from there), and the iteration stops after an
    unscaled step of under 1e-8: the error left is about its square.  NaN entries if
    det p <= 0 (the iteration would give an orthogonal factor with det -1) or if it does
    not converge (non-finite p).
    """
    if not det(p) > 0.0:
        return _NAN_MATRIX, _NAN_MATRIX
    x = p
    scaled = True
    for _ in range(100):
        y = scale(cofactor(x), 1.0 / det(x))  # X^-T
        if scaled:
            z = math.sqrt(math.sqrt(ddot(y, y) / ddot(x, x)))
            xn = add(scale(x, 0.5 * z), scale(y, 0.5 / z))
        else:
            xn = scale(add(x, y), 0.5)
        dx = sub(xn, x)
        step = math.sqrt(ddot(dx, dx))
        x = xn
        if not scaled and step < 1e-8:
            return x, sym(mtm(x, p))
        if step < 1e-2:
            scaled = False
    return _NAN_MATRIX, _NAN_MATRIX


@njit(cache=True, error_model="numpy")
def log_rotation(r):
    """phi with rotation(phi) = r and |phi| <= pi, via the unit quaternion (w, v) of r.

    Shepperd's method: 4 w^2 = 1 + tr r, 4 v_i^2 = 1 + 2 r_ii - tr r; the largest gives
    its component by a square root and the others from the off-diagonal sums and
    differences divided by it (at least 1/2, so nothing is lost).  At |phi| = pi
    exactly both signs are rotations by pi; the one returned is the branch's.
    """
    tr = r[0] + r[4] + r[8]
    cw = 1.0 + tr
    c0 = 1.0 + 2.0 * r[0] - tr
    c1 = 1.0 + 2.0 * r[4] - tr
    c2 = 1.0 + 2.0 * r[8] - tr
    if cw >= c0 and cw >= c1 and cw >= c2:
        k = 2.0 * math.sqrt(cw)  # 4 w
        w, v0, v1, v2 = 0.25 * k, (r[7] - r[5]) / k, (r[2] - r[6]) / k, (r[3] - r[1]) / k
    elif c0 >= c1 and c0 >= c2:
        k = 2.0 * math.sqrt(c0)
        w, v0, v1, v2 = (r[7] - r[5]) / k, 0.25 * k, (r[1] + r[3]) / k, (r[2] + r[6]) / k
    elif c1 >= c2:
        k = 2.0 * math.sqrt(c1)
        w, v0, v1, v2 = (r[2] - r[6]) / k, (r[1] + r[3]) / k, 0.25 * k, (r[5] + r[7]) / k
    else:
        k = 2.0 * math.sqrt(c2)
        w, v0, v1, v2 = (r[3] - r[1]) / k, (r[2] + r[6]) / k, (r[5] + r[7]) / k, 0.25 * k
    if w < 0.0:  # q and -q are the same rotation; w >= 0 gives the angle in [0, pi]
        w, v0, v1, v2 = -w, -v0, -v1, -v2
    n = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    # angle/|v| = 2 atan2(|v|, w)/|v|: no cancellation; its limit 2/w at v = 0 (w = 1 there)
    f = 2.0 * math.atan2(n, w) / n if n > 0.0 else 2.0 / w
    return (f * v0, f * v1, f * v2)


@njit(cache=True, error_model="numpy")
def coordinates_of(p):
    """(phi, u) of a matrix with det p = 1, |phi| <= pi (the polar decomposition p = R U).

    u is read off U, whose U11 is then the chart's.  p is taken as it is, as
    :func:`kinematics.coordinates_of` does: rescaling by det(p)^(-1/3) would cost accuracy,
    as det of an ill-conditioned p is only known to about cond(p) eps in floating point
    (tried: at cond U ~ 3e3 it put u off by 1e-12 instead of 4e-15).  NaN entries if
    det p <= 0.
    """
    r, s = polar_decomposition(p)
    return log_rotation(r), (s[1], s[2], s[4], s[5], s[8])


@njit(cache=True, error_model="numpy")
def coordinate_rates_of(phi, u, pdot):
    """(phid, ud) with rate(phi, u, phid, ud) == pdot, by exact elimination (module
    docstring); pdot must be tangent (tr(P^-1 pdot) = 0), the equation that checks it is
    not used."""
    s = stretch(u)
    b = mtm(rotation(phi), pdot)
    ts = s[0] + s[4] + s[8]
    # vee(skew(hat(w) U)) = (tr U I - U) w / 2 for a symmetric U
    k = (ts - s[0], -s[1], -s[2], -s[3], ts - s[4], -s[5], -s[6], -s[7], ts - s[8])
    e = vee(b)
    w = mv(inv(k), (2.0 * e[0], 2.0 * e[1], 2.0 * e[2]))
    sd = sym(sub(b, mm(hat(w), s)))
    return mv(right_jacobian_inverse(phi), w), (sd[1], sd[2], sd[4], sd[5], sd[8])

