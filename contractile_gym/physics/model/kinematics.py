"""Plane reduced coordinates of an isochoric deformation gradient (docs/physics.md, Kinematics).

``P = R(theta) U(kappa, chi)`` with the symmetric, unimodular stretch

    U = [[(1 + kappa^2)/chi, kappa], [kappa, chi]],   chi > 0,

is a global chart of {det P = 1}: det P equals 1 to round-off for any
coordinates, so incompressibility never drifts.  The same chart holds the
relaxed shape ``G`` (isochoric contraction).  A rigid body uses ``U = I``.

Derivatives are returned in the *body frame*: ``dP/dq_i = R A_i``, which
keeps every inner product rotation-free (``dP_i . dP_j E = tr(A_i^T A_j E)``).
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.model.linalg2 import ROT90, mm, mtm, rot


@njit(cache=True, error_model="numpy")
def stretch(ka, ch):
    return ((1.0 + ka * ka) / ch, ka, ka, ch)


@njit(cache=True, error_model="numpy")
def stretch_dka(ka, ch):
    return (2.0 * ka / ch, 1.0, 1.0, 0.0)


@njit(cache=True, error_model="numpy")
def stretch_dch(ka, ch):
    return (-(1.0 + ka * ka) / (ch * ch), 0.0, 0.0, 1.0)


@njit(cache=True, error_model="numpy")
def matrix_of(th, ka, ch):
    """P = R(theta) U(kappa, chi)."""
    return mm(rot(th), stretch(ka, ch))


@njit(cache=True, error_model="numpy")
def stretch_rate(ka, ch, kad, chd):
    """dU/dt."""
    a = stretch_dka(ka, ch)
    b = stretch_dch(ka, ch)
    return (a[0] * kad + b[0] * chd, kad, kad, chd)



@njit(cache=True, error_model="numpy")
def quadratic_acceleration(ka, ch, thd, kad, chd):
    """Body-frame W with sum_jk d2P/dq_j dq_k qd_j qd_k = R W.

    W = -thd^2 U + 2 thd J dU/dt + d2U(qd, qd).
    """
    u = stretch(ka, ch)
    ud = stretch_rate(ka, ch, kad, chd)
    jud = mm(ROT90, ud)
    # only U11 = (1 + ka^2)/ch has second derivatives
    u11_qq = (
        2.0 / ch * kad * kad
        - 4.0 * ka / (ch * ch) * kad * chd
        + 2.0 * (1.0 + ka * ka) / (ch * ch * ch) * chd * chd
    )
    t2 = thd * thd
    return (
        -t2 * u[0] + 2.0 * thd * jud[0] + u11_qq,
        -t2 * u[1] + 2.0 * thd * jud[1],
        -t2 * u[2] + 2.0 * thd * jud[2],
        -t2 * u[3] + 2.0 * thd * jud[3],
    )


@njit(cache=True, error_model="numpy")
def coordinates_of(p):
    """(theta, kappa, chi) of a matrix with det 1 (polar decomposition P = R U)."""
    th = math.atan2(p[2] - p[1], p[0] + p[3])
    u = mtm(rot(th), p)
    return th, 0.5 * (u[1] + u[2]), u[3]


@njit(cache=True, error_model="numpy")
def coordinate_rates_of(th, ka, ch, pdot):
    """(thd, kad, chd) with matrix_rate(th, ka, ch, thd, kad, chd) == pdot.

    R^T dP/dt = thd J U + dU/dt with dU/dt symmetric: the skew part fixes thd.
    """
    b = mtm(rot(th), pdot)
    u = stretch(ka, ch)
    thd = -(b[1] - b[2]) / (u[0] + u[3])
    ju = mm(ROT90, u)
    return thd, b[1] - thd * ju[1], b[3] - thd * ju[3]
