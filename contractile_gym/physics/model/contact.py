"""Contact force fields of the rigid support and their boundary integrals.

See docs/physics.md, Contact fields.

A boundary point with reference position r = x - x0 lies at distance

    d(r) = dc + a . r,        dc = (p0 - o) . n,   a = P^T n,

from the support, and moves with v(r) = v0 + dP/dt r.  Every traction is a power of
d times a polynomial of degree <= 1 in r, so the total force, the moment tensor
M = int q (x) r dA and the dissipation rate all reduce to the
boundary moments  I0 = int d^-k dA,  I1 = int d^-k r dA,  I2 = int d^-k r (x) r dA,
which :mod:`boundary_integrals` evaluates exactly (closed forms on straight edges,
Legendre forms on the circle).  Moments are a tuple (I0, I1x, I1y, I2xx, I2xy, I2yy).
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.boundary_integrals import circle_moments, edge_moments
from contractile_gym.physics.model.linalg2 import mtv


@njit(cache=True, error_model="numpy")
def disk_geometry(prm, dc, ax, ay):
    """(dmin, rho, ex, ey) of a disk: nearest distance, rho = R |a|, nearest direction."""
    rad = prm[layout.P_RADIUS]
    na = math.sqrt(ax * ax + ay * ay)
    rho = rad * na
    return dc - rho, rho, -ax / na, -ay / na  # e: direction (reference frame) nearest the support


@njit(cache=True, error_model="numpy")
def _disk_moments(rad, dmin, rho, ex, ey, k):
    """(I0, I1x, I1y, I2xx, I2xy, I2yy) of d^-k over a circle of radius rad."""
    j0, u1, u2 = circle_moments(dmin, rho, k)
    return disk_moments_from(rad, j0, u1, u2, ex, ey)


@njit(cache=True, error_model="numpy", inline="always")
def disk_moments_from(rad, j0, u1, u2, ex, ey):
    """The disk's moments from the circle integrals (J, U1, U2) of its exponent."""
    cos1 = j0 - u1  # int cos(phi) d^-k dphi
    cos2 = j0 - 2.0 * u1 + u2  # int cos^2
    sin2 = 2.0 * u1 - u2  # int sin^2
    r2 = rad * rad
    r3 = r2 * rad
    return (
        rad * j0,
        r2 * cos1 * ex,
        r2 * cos1 * ey,
        r3 * (cos2 * ex * ex + sin2 * ey * ey),
        r3 * (cos2 - sin2) * ex * ey,
        r3 * (cos2 * ey * ey + sin2 * ex * ex),
    )


@njit(cache=True, error_model="numpy")
def boundary_moments(prm, iprm, verts, dc, ax, ay, k):
    """(I0, I1x, I1y, I2xx, I2xy, I2yy) of d^-k over the reference boundary."""
    if iprm[layout.I_SHAPE] == layout.SHAPE_DISK:
        dmin, rho, ex, ey = disk_geometry(prm, dc, ax, ay)
        return _disk_moments(prm[layout.P_RADIUS], dmin, rho, ex, ey, k)
    nv = iprm[layout.I_NVERT]
    i0 = i1x = i1y = i2xx = i2xy = i2yy = 0.0
    for i in range(nv):
        rax = verts[i, 0]
        ray = verts[i, 1]
        j = i + 1 if i + 1 < nv else 0
        ex = verts[j, 0] - rax
        ey = verts[j, 1] - ray
        length = math.sqrt(ex * ex + ey * ey)
        da = dc + ax * rax + ay * ray
        db = dc + ax * verts[j, 0] + ay * verts[j, 1]
        m0, m1, m2 = edge_moments(da, db, k)
        m0 *= length
        m1 *= length
        m2 *= length
        i0 += m0
        i1x += rax * m0 + ex * m1
        i1y += ray * m0 + ey * m1
        i2xx += rax * rax * m0 + 2.0 * rax * ex * m1 + ex * ex * m2
        i2xy += rax * ray * m0 + (rax * ey + ex * ray) * m1 + ex * ey * m2
        i2yy += ray * ray * m0 + 2.0 * ray * ey * m1 + ey * ey * m2
    return (i0, i1x, i1y, i2xx, i2xy, i2yy)


@njit(cache=True, error_model="numpy")
def min_distance(prm, iprm, verts, dc, ax, ay):
    """Distance of the boundary point nearest the support."""
    if iprm[layout.I_SHAPE] == layout.SHAPE_DISK:
        return dc - prm[layout.P_RADIUS] * math.sqrt(ax * ax + ay * ay)
    d = math.inf
    for i in range(iprm[layout.I_NVERT]):
        d = min(d, dc + ax * verts[i, 0] + ay * verts[i, 1])
    return d


@njit(cache=True, error_model="numpy", inline="always")
def support_frame(prm, p0, pm):
    """Normal n, tangent tau, dc and a = P^T n of the support for a body at (p0, P)."""
    n = (prm[layout.P_NX], prm[layout.P_NY])
    tau = (-n[1], n[0])
    dc = (p0[0] - prm[layout.P_OX]) * n[0] + (p0[1] - prm[layout.P_OY]) * n[1]
    a = mtv(pm, n)
    return n, tau, dc, a


@njit(cache=True, error_model="numpy", inline="always")
def _linear(m, c0, c):
    """(int d^-k (c0 + c.r) dA, int d^-k (c0 + c.r) r dA) from moments m."""
    s0 = c0 * m[0] + c[0] * m[1] + c[1] * m[2]
    s1x = c0 * m[1] + m[3] * c[0] + m[4] * c[1]
    s1y = c0 * m[2] + m[4] * c[0] + m[5] * c[1]
    return s0, s1x, s1y


@njit(cache=True, error_model="numpy", inline="always")
def _quadratic(m, c0, c, e0, e):
    """int d^-k (c0 + c.r)(e0 + e.r) dA from moments m."""
    return (
        c0 * e0 * m[0]
        + c0 * (e[0] * m[1] + e[1] * m[2])
        + e0 * (c[0] * m[1] + c[1] * m[2])
        + c[0] * (m[3] * e[0] + m[4] * e[1])
        + c[1] * (m[4] * e[0] + m[5] * e[1])
    )


ZERO_MOMENTS = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


# --- which fields' moments a body needs: the one rule, for one body here and for the lanes'
# bodies at once (speed/lanes.py).  Repulsion is always on.

@njit(cache=True, error_model="numpy", inline="always")
def field_on(beta):
    """Whether a field with coefficient ``beta`` is present (an absent one's moments are
    zeros, and are not computed)."""
    return beta != 0.0


@njit(cache=True, error_model="numpy", inline="always")
def friction_shares_damping(nu_f, nu_d):
    """Whether friction's moments are damping's: the same exponent gives the same numbers,
    computed once."""
    return nu_f == nu_d


@njit(cache=True, error_model="numpy")
def field_moments(prm, iprm, verts, dc, ax, ay):
    """``(m_rep, m_adh, m_damp, m_fric)``: boundary moments of each field's exponent.

    Zeros for absent fields; requires the body clear of the support (d > 0).
    """
    if iprm[layout.I_SHAPE] == layout.SHAPE_DISK:  # the geometry once for all fields
        rad = prm[layout.P_RADIUS]
        dmin, rho, ex, ey = disk_geometry(prm, dc, ax, ay)
        m_rep = _disk_moments(rad, dmin, rho, ex, ey, iprm[layout.I_NU_R])
        m_adh = m_damp = m_fric = ZERO_MOMENTS
        if field_on(prm[layout.P_BETA_A]):
            m_adh = _disk_moments(rad, dmin, rho, ex, ey, iprm[layout.I_NU_A])
        if field_on(prm[layout.P_BETA_D]):
            m_damp = _disk_moments(rad, dmin, rho, ex, ey, iprm[layout.I_NU_D])
        if field_on(prm[layout.P_BETA_F]):
            if field_on(prm[layout.P_BETA_D]) and friction_shares_damping(
                    iprm[layout.I_NU_F], iprm[layout.I_NU_D]):
                m_fric = m_damp
            else:
                m_fric = _disk_moments(rad, dmin, rho, ex, ey, iprm[layout.I_NU_F])
        return m_rep, m_adh, m_damp, m_fric
    m_rep = boundary_moments(prm, iprm, verts, dc, ax, ay, iprm[layout.I_NU_R])
    m_adh = ZERO_MOMENTS
    if field_on(prm[layout.P_BETA_A]):
        m_adh = boundary_moments(prm, iprm, verts, dc, ax, ay, iprm[layout.I_NU_A])
    m_damp = ZERO_MOMENTS
    if field_on(prm[layout.P_BETA_D]):
        m_damp = boundary_moments(prm, iprm, verts, dc, ax, ay, iprm[layout.I_NU_D])
    m_fric = ZERO_MOMENTS
    if field_on(prm[layout.P_BETA_F]):
        if field_on(prm[layout.P_BETA_D]) and friction_shares_damping(iprm[layout.I_NU_F],
                                                                      iprm[layout.I_NU_D]):
            m_fric = m_damp
        else:
            m_fric = boundary_moments(prm, iprm, verts, dc, ax, ay, iprm[layout.I_NU_F])
    return m_rep, m_adh, m_damp, m_fric


@njit(cache=True, error_model="numpy")
def contact_moments(prm, iprm, verts, p0, pm):
    """The position-only part of the contact: ``(dmin, m_rep, m_adh, m_damp, m_fric)``.

    Boundary moments of the exponent of each field (repulsion, adhesion's attraction,
    damping, friction); zeros for absent fields, and all zeros when ``dmin <= 0``.
    """
    n, tau, dc, a = support_frame(prm, p0, pm)
    dmin = min_distance(prm, iprm, verts, dc, a[0], a[1])
    if not dmin > 0.0:
        return dmin, ZERO_MOMENTS, ZERO_MOMENTS, ZERO_MOMENTS, ZERO_MOMENTS
    m_rep, m_adh, m_damp, m_fric = field_moments(prm, iprm, verts, dc, a[0], a[1])
    return dmin, m_rep, m_adh, m_damp, m_fric


# inlined: the lane kernels need the right-hand side without calls (lanes.py)
@njit(cache=True, error_model="numpy", inline="always")
def wrench_from_moments(prm, moments, v0, pd):
    """Total contact force f, moment tensor M and dissipation rate from the moments.

    The tractions are linear in the velocity (v0, dP/dt), so once the moments are known
    (they depend on position only) this is a few multiply-adds.
    """
    dmin, m_rep, m_adh, m_damp, m_fric = moments
    n = (prm[layout.P_NX], prm[layout.P_NY])
    tau = (-n[1], n[0])
    # normal traction: repulsion and adhesion (conservative), then damping
    coef = prm[layout.P_ALPHA_R] + prm[layout.P_BETA_R]
    beta_a = prm[layout.P_BETA_A]
    qn0 = coef * m_rep[0] - beta_a * m_adh[0]
    qn1x = coef * m_rep[1] - beta_a * m_adh[1]
    qn1y = coef * m_rep[2] - beta_a * m_adh[2]
    dissipation = 0.0
    beta_d = prm[layout.P_BETA_D]
    if beta_d != 0.0:  # impact damping, normal velocity w0 + w.r
        w0 = n[0] * v0[0] + n[1] * v0[1]
        w = mtv(pd, n)
        s0, s1x, s1y = _linear(m_damp, w0, w)
        qn0 -= beta_d * s0
        qn1x -= beta_d * s1x
        qn1y -= beta_d * s1y
        dissipation += beta_d * _quadratic(m_damp, w0, w, w0, w)
    qt0 = qt1x = qt1y = 0.0
    beta_f = prm[layout.P_BETA_F]
    if beta_f != 0.0:  # viscous friction, tangential velocity t0 + t.r
        t0 = tau[0] * v0[0] + tau[1] * v0[1]
        tv = mtv(pd, tau)
        s0, s1x, s1y = _linear(m_fric, t0, tv)
        qt0 = -beta_f * s0
        qt1x = -beta_f * s1x
        qt1y = -beta_f * s1y
        dissipation += beta_f * _quadratic(m_fric, t0, tv, t0, tv)
    f = (qn0 * n[0] + qt0 * tau[0], qn0 * n[1] + qt0 * tau[1])
    mt = (
        n[0] * qn1x + tau[0] * qt1x,
        n[0] * qn1y + tau[0] * qt1y,
        n[1] * qn1x + tau[1] * qt1x,
        n[1] * qn1y + tau[1] * qt1y,
    )
    return f, mt, dissipation


@njit(cache=True, error_model="numpy")
def contact_wrench(prm, iprm, verts, p0, pm, v0, pd):
    """Total contact force f, moment tensor M and dissipation rate of a body.

    Returns ``(f, M, dissipation, dmin)``; when ``dmin <= 0`` the body has reached the
    support (forbidden) and the other values are zeros.
    """
    moments = contact_moments(prm, iprm, verts, p0, pm)
    if not moments[0] > 0.0:
        return (0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0.0, moments[0]
    f, mt, dissipation = wrench_from_moments(prm, moments, v0, pd)
    return f, mt, dissipation, moments[0]


@njit(cache=True, error_model="numpy")
def contact_potential(prm, iprm, verts, p0, pm):
    """W = int w(d) dA, the potential of repulsion and adhesion (inf at the support)."""
    n, tau, dc, a = support_frame(prm, p0, pm)
    if not min_distance(prm, iprm, verts, dc, a[0], a[1]) > 0.0:
        return math.inf
    kr = iprm[layout.I_NU_R]
    w = repulsion_potential(prm[layout.P_ALPHA_R], prm[layout.P_BETA_R], kr,
                            boundary_moments(prm, iprm, verts, dc, a[0], a[1], kr - 1)[0])
    if field_on(prm[layout.P_BETA_A]):
        ka = iprm[layout.I_NU_A]
        w -= adhesion_potential(prm[layout.P_BETA_A], ka,
                                boundary_moments(prm, iprm, verts, dc, a[0], a[1], ka - 1)[0])
    return w


@njit(cache=True, error_model="numpy", inline="always")
def repulsion_potential(alpha_r, beta_r, kr, i0):
    """The potential of repulsion and adhesion's repulsive part, from I0 of d^-(kr-1) (in
    the plane or in space)."""
    return (alpha_r + beta_r) / (kr - 1.0) * i0


@njit(cache=True, error_model="numpy", inline="always")
def adhesion_potential(beta_a, ka, i0):
    """Minus the potential of adhesion's attraction, from I0 of d^-(ka-1)."""
    return beta_a / (ka - 1.0) * i0
