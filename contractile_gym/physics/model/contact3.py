"""Contact force fields of a rigid support plane acting on a 3-D affine body (sphere or box).

The 3-D counterpart of :mod:`contact` (see docs/physics.md, Contact fields and Energy
balance), with the surface moments of :mod:`surface_integrals`.  A boundary point with
reference position r = x - x0 lies at distance

    d(r) = dc + a . r,        dc = (p0 - o) . n,   a = P^T n,

from the support plane (point o, unit normal n into the body's side) and moves with
v(r) = v0 + Pd r (Pd = dP/dt).  The tractions per unit *reference* area are those of the
plane model with 3-D vectors:

    repulsion and adhesion   q_c = (cr d^-nu_r - beta_a d^-nu_a) n,   cr = alpha_r + beta_r
    impact damping           q_d = -beta_d d^-nu_d (n . v) n
    viscous friction         q_f = -beta_f d^-nu_f T v,               T = I - n n^T

(T v is the whole tangential velocity, a vector in the support plane; in the plane model
T = tau tau^T and it is the one component tau . v).  With the moments of d^-k over the
reference surface,

    I0 = int d^-k dA,   I1 = int d^-k r dA,   I2 = int d^-k r (x) r dA,

kept as the 10-tuple (I0, I1x, I1y, I1z, I2xx, I2xy, I2xz, I2yy, I2yz, I2zz), write the
normal velocity n . v(r) = w0 + w . r (w0 = n . v0, w = Pd^T n) and the tangential one
T v(r) = t0 + Tp r (t0 = v0 - n w0, Tp = Pd - n w^T, rows Tp_i).  Moments of the exponent
of each field (superscripts r, a, d, f) then give, with the shorthands

    S0[m](c0, c) = c0 I0 + c . I1                   = int d^-k (c0 + c . r) dA
    S1[m](c0, c) = c0 I1 + I2 c                     = int d^-k (c0 + c . r) r dA
    S2[m](c0, c) = c0^2 I0 + 2 c0 c . I1 + c^T I2 c = int d^-k (c0 + c . r)^2 dA,

the total force f = int q dA, the moment tensor M = int q (x) r dA (M_ij = int q_i r_j dA)
and the contact dissipation rate D:

    f    = n (cr I0^r - beta_a I0^a - beta_d S0[d](w0, w)) - beta_f (t0 I0^f + Tp I1^f)
    M_ij = n_i (cr I1^r - beta_a I1^a - beta_d S1[d](w0, w))_j
           - beta_f (t0_i I1^f_j + (Tp I2^f)_ij)
    D    = beta_d S2[d](w0, w) + beta_f sum_i S2[f](t0_i, Tp_i)
         = beta_d int d^-nu_d (n . v)^2 dA + beta_f int d^-nu_f |T v|^2 dA  >= 0,

equal to -int (q_d + q_f) . v dA (the paper's (32)).

The potential of the conservative fields is W = int w(d) dA with
w(d) = cr d^(1-nu_r) / (nu_r - 1) - beta_a d^(1-nu_a) / (nu_a - 1), i.e. the I0 of the
exponents nu_r - 1 and nu_a - 1 (:func:`contact_potential3`).  Since w'(d) = -(cr d^-nu_r -
beta_a d^-nu_a) and d/dt d(r) = n . v(r), the conservative part of the wrench satisfies

    f_c . v0 + M_c : Pd = int q_c . v dA = -dW/dt,

which is what makes the energy balance close (docs/physics.md, Energy balance): the contact
enters the balance through W and D alone.

Which fields are computed is the plane model's rule (:func:`contact.field_on`,
:func:`contact.friction_shares_damping`): repulsion always; adhesion, damping and friction
when their coefficient is non-zero, zeros otherwise; friction takes damping's moments when
damping is on and the exponents are equal.

Conventions: a 3x3 matrix is the row-major 9-tuple, a vector a 3-tuple; ``shape`` is
SHAPE_SPHERE (``size = (radius, 0, 0)``) or SHAPE_BOX (``size = (hx, hy, hz)``, the box
[-hx, hx] x [-hy, hy] x [-hz, hz]); ``exponents = (nu_r, nu_a, nu_d, nu_f)`` (integers),
``coefficients = (alpha_r, beta_r, beta_a, beta_d, beta_f)``.  Tuples only: nothing is
allocated.
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.model.contact import (
    adhesion_potential,
    field_on,
    friction_shares_damping,
    repulsion_potential,
)
from contractile_gym.physics.model.surface_integrals import (
    box_min_distance,
    box_moments,
    sphere_min_distance,
    sphere_moments,
)

__all__ = [
    "SHAPE_SPHERE",
    "SHAPE_BOX",
    "ZERO_MOMENTS3",
    "support_frame3",
    "min_distance3",
    "surface_moments3",
    "field_moments3",
    "contact_moments3",
    "wrench_from_moments3",
    "contact_potential3",
]

SHAPE_SPHERE = 0
SHAPE_BOX = 1

ZERO_MOMENTS3 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

@njit(cache=True, error_model="numpy", inline="always")
def support_frame3(normal, point, p0, pm):
    """(dc, a) for a body at (p0, P): dc = (p0 - o) . n and a = P^T n (pm row-major P)."""
    dc = ((p0[0] - point[0]) * normal[0] + (p0[1] - point[1]) * normal[1]
          + (p0[2] - point[2]) * normal[2])
    a = (
        pm[0] * normal[0] + pm[3] * normal[1] + pm[6] * normal[2],
        pm[1] * normal[0] + pm[4] * normal[1] + pm[7] * normal[2],
        pm[2] * normal[0] + pm[5] * normal[1] + pm[8] * normal[2],
    )
    return dc, a


@njit(cache=True, error_model="numpy")
def min_distance3(shape, size, dc, a):
    """Distance from the support of the surface point nearest to it."""
    if shape == SHAPE_SPHERE:
        return sphere_min_distance(size[0], dc, a[0], a[1], a[2])
    return box_min_distance(size[0], size[1], size[2], dc, a[0], a[1], a[2])


@njit(cache=True, error_model="numpy")
def surface_moments3(shape, size, dc, a, k):
    """The 10-tuple of moments of d^-k over the reference surface (body clear of the support)."""
    if shape == SHAPE_SPHERE:
        return sphere_moments(size[0], dc, a[0], a[1], a[2], k)
    return box_moments(size[0], size[1], size[2], dc, a[0], a[1], a[2], k)


@njit(cache=True, error_model="numpy")
def field_moments3(shape, size, dc, a, exponents, coefficients):
    """``(m_rep, m_adh, m_damp, m_fric)``: surface moments of each field's exponent.

    Zeros for absent fields (:func:`contact.field_on`); friction shares damping's moments
    when damping is on and :func:`contact.friction_shares_damping`.  Requires the body clear
    of the support (d > 0).
    """
    m_rep = surface_moments3(shape, size, dc, a, exponents[0])
    m_adh = ZERO_MOMENTS3
    if field_on(coefficients[2]):
        m_adh = surface_moments3(shape, size, dc, a, exponents[1])
    m_damp = ZERO_MOMENTS3
    if field_on(coefficients[3]):
        m_damp = surface_moments3(shape, size, dc, a, exponents[2])
    m_fric = ZERO_MOMENTS3
    if field_on(coefficients[4]):
        if field_on(coefficients[3]) and friction_shares_damping(exponents[3], exponents[2]):
            m_fric = m_damp
        else:
            m_fric = surface_moments3(shape, size, dc, a, exponents[3])
    return m_rep, m_adh, m_damp, m_fric


@njit(cache=True, error_model="numpy")
def contact_moments3(shape, size, normal, point, p0, pm, exponents, coefficients):
    """The position-only part of the contact: ``(dmin, m_rep, m_adh, m_damp, m_fric)``.

    Surface moments of the exponent of each field (repulsion, adhesion's attraction, damping,
    friction); zeros for absent fields, and all zeros when ``dmin <= 0``.
    """
    dc, a = support_frame3(normal, point, p0, pm)
    dmin = min_distance3(shape, size, dc, a)
    if not dmin > 0.0:
        return dmin, ZERO_MOMENTS3, ZERO_MOMENTS3, ZERO_MOMENTS3, ZERO_MOMENTS3
    m_rep, m_adh, m_damp, m_fric = field_moments3(shape, size, dc, a, exponents, coefficients)
    return dmin, m_rep, m_adh, m_damp, m_fric


@njit(cache=True, error_model="numpy", inline="always")
def _s0(m, c0, c):
    """int d^-k (c0 + c . r) dA."""
    return c0 * m[0] + c[0] * m[1] + c[1] * m[2] + c[2] * m[3]


@njit(cache=True, error_model="numpy", inline="always")
def _s1(m, c0, c):
    """int d^-k (c0 + c . r) r dA = c0 I1 + I2 c."""
    return (
        c0 * m[1] + m[4] * c[0] + m[5] * c[1] + m[6] * c[2],
        c0 * m[2] + m[5] * c[0] + m[7] * c[1] + m[8] * c[2],
        c0 * m[3] + m[6] * c[0] + m[8] * c[1] + m[9] * c[2],
    )


@njit(cache=True, error_model="numpy", inline="always")
def _s2(m, c0, c):
    """int d^-k (c0 + c . r)^2 dA = c0^2 I0 + 2 c0 c . I1 + c^T I2 c."""
    return (
        c0 * c0 * m[0]
        + 2.0 * c0 * (c[0] * m[1] + c[1] * m[2] + c[2] * m[3])
        + c[0] * (m[4] * c[0] + 2.0 * (m[5] * c[1] + m[6] * c[2]))
        + c[1] * (m[7] * c[1] + 2.0 * m[8] * c[2])
        + c[2] * m[9] * c[2]
    )


# inlined, as the plane wrench_from_moments, for callers that need the rhs without calls
@njit(cache=True, error_model="numpy", inline="always")
def wrench_from_moments3(coefficients, normal, moments, v0, pd):
    """Total contact force f, moment tensor M (row-major, M_ij = int q_i r_j dA) and
    dissipation rate from the moments ``(dmin, m_rep, m_adh, m_damp, m_fric)``.

    The tractions are linear in the velocity (v0, dP/dt, pd row-major), so once the moments
    are known (they depend on position only) this is a few multiply-adds.
    """
    dmin, m_rep, m_adh, m_damp, m_fric = moments
    n = normal
    # normal traction: repulsion and adhesion (conservative), then damping
    coef = coefficients[0] + coefficients[1]
    beta_a = coefficients[2]
    qn0 = coef * m_rep[0] - beta_a * m_adh[0]
    qn1x = coef * m_rep[1] - beta_a * m_adh[1]
    qn1y = coef * m_rep[2] - beta_a * m_adh[2]
    qn1z = coef * m_rep[3] - beta_a * m_adh[3]
    dissipation = 0.0
    # w = Pd^T n: the normal velocity is w0 + w . r
    w = (
        pd[0] * n[0] + pd[3] * n[1] + pd[6] * n[2],
        pd[1] * n[0] + pd[4] * n[1] + pd[7] * n[2],
        pd[2] * n[0] + pd[5] * n[1] + pd[8] * n[2],
    )
    w0 = n[0] * v0[0] + n[1] * v0[1] + n[2] * v0[2]
    beta_d = coefficients[3]
    if beta_d != 0.0:  # impact damping
        s1 = _s1(m_damp, w0, w)
        qn0 -= beta_d * _s0(m_damp, w0, w)
        qn1x -= beta_d * s1[0]
        qn1y -= beta_d * s1[1]
        qn1z -= beta_d * s1[2]
        dissipation += beta_d * _s2(m_damp, w0, w)
    f = (qn0 * n[0], qn0 * n[1], qn0 * n[2])
    mt = (
        n[0] * qn1x, n[0] * qn1y, n[0] * qn1z,
        n[1] * qn1x, n[1] * qn1y, n[1] * qn1z,
        n[2] * qn1x, n[2] * qn1y, n[2] * qn1z,
    )
    beta_f = coefficients[4]
    if beta_f != 0.0:  # viscous friction, tangential velocity t0 + Tp r, row by row
        t0 = (v0[0] - n[0] * w0, v0[1] - n[1] * w0, v0[2] - n[2] * w0)
        tx = (pd[0] - n[0] * w[0], pd[1] - n[0] * w[1], pd[2] - n[0] * w[2])
        ty = (pd[3] - n[1] * w[0], pd[4] - n[1] * w[1], pd[5] - n[1] * w[2])
        tz = (pd[6] - n[2] * w[0], pd[7] - n[2] * w[1], pd[8] - n[2] * w[2])
        sx = _s1(m_fric, t0[0], tx)
        sy = _s1(m_fric, t0[1], ty)
        sz = _s1(m_fric, t0[2], tz)
        f = (
            f[0] - beta_f * _s0(m_fric, t0[0], tx),
            f[1] - beta_f * _s0(m_fric, t0[1], ty),
            f[2] - beta_f * _s0(m_fric, t0[2], tz),
        )
        mt = (
            mt[0] - beta_f * sx[0], mt[1] - beta_f * sx[1], mt[2] - beta_f * sx[2],
            mt[3] - beta_f * sy[0], mt[4] - beta_f * sy[1], mt[5] - beta_f * sy[2],
            mt[6] - beta_f * sz[0], mt[7] - beta_f * sz[1], mt[8] - beta_f * sz[2],
        )
        dissipation += beta_f * (_s2(m_fric, t0[0], tx) + _s2(m_fric, t0[1], ty)
                                 + _s2(m_fric, t0[2], tz))
    return f, mt, dissipation


@njit(cache=True, error_model="numpy")
def contact_potential3(shape, size, normal, point, p0, pm, exponents, coefficients):
    """W = int w(d) dA, the potential of repulsion and adhesion (inf at the support).

    From the I0 of the exponents nu_r - 1 and nu_a - 1, by the plane model's
    :func:`contact.repulsion_potential` and :func:`contact.adhesion_potential`.
    """
    dc, a = support_frame3(normal, point, p0, pm)
    if not min_distance3(shape, size, dc, a) > 0.0:
        return math.inf
    kr = exponents[0]
    w = repulsion_potential(coefficients[0], coefficients[1], kr,
                            surface_moments3(shape, size, dc, a, kr - 1)[0])
    if field_on(coefficients[2]):
        ka = exponents[1]
        w -= adhesion_potential(coefficients[2], ka,
                                surface_moments3(shape, size, dc, a, ka - 1)[0])
    return w
