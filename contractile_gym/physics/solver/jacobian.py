"""The Jacobian of the accelerations, d(qddot)/d(q, qdot), for the implicit stepper.

A Rosenbrock-W method keeps its order with any matrix, but it takes large steps only
if the matrix is right where the dynamics is stiff.  Here that is the contact: the
repulsion ~ d^-(nu_r+1), and the friction and damping, whose coefficients ~ d^-nu
change steeply with position (so d(friction)/dq matters as much as d(friction)/dqdot).
Elasticity, viscosity and inertia are smooth on the time scales of a step.

So the matrix has two parts:

* :func:`contact_jacobian`, fresh every step.  The boundary moments depend on position
  only through the scalar dc = (p0 - o) . n and the vector a = P^T n; their derivatives
  in (dc, a) are analytic for a disk near the support (moments of exponent k + 1 up to
  third order, :func:`boundary_integrals.circle_moments3`) and forward differences
  otherwise (one boundary integral per field and direction, not one right-hand side per
  coordinate).  The tractions are linear in the moments and in the velocities
  (v0, dP/dt), so the rest is the chain rule.  Dropped, because they are smooth: the
  change of the tangents dP_i and of the mass matrix with q, times the contact wrench.
* :func:`smooth_jacobian`, the contact-free dynamics by forward differences, which
  may be reused over several steps.

Both fill ``jac`` of shape (ndof, 2 ndof): row i is acceleration i, columns are
q_0..q_{ndof-1} then qdot_0..qdot_{ndof-1} (ndof = 3 for a rigid body, 5 for a soft one).
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.boundary_integrals import circle_moments3
from contractile_gym.physics.model.contact import (
    ZERO_MOMENTS,
    field_moments,
    field_on,
    friction_shares_damping,
    support_frame,
    wrench_from_moments,
)
from contractile_gym.physics.model.dynamics import (
    body_matrices,
    euler_tensor,
    evaluate,
    tangents,
)
from contractile_gym.physics.model.kinematics import stretch_dch, stretch_dka
from contractile_gym.physics.model.linalg2 import ROT90, ddot, mm, mtv
from contractile_gym.physics.model.material import inverse3

MOMENT_FD_STEP = 1e-6  # relative to the nearest distance (moments vary on that scale)
SMOOTH_FD_STEP = 1e-7  # relative to the coordinate (or 1)
CONTACT_COEFFICIENTS = (layout.P_ALPHA_R, layout.P_BETA_R, layout.P_BETA_A, layout.P_BETA_D,
                        layout.P_BETA_F)
ZERO2 = (0.0, 0.0, 0.0, 0.0)
NO_SLOPES = (ZERO_MOMENTS, ZERO_MOMENTS, ZERO_MOMENTS)  # of a field that is off
ZERO_COLUMN = (0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, error_model="numpy")
def _moment_slope(m1, m0, inv_h):
    return (
        (m1[0] - m0[0]) * inv_h, (m1[1] - m0[1]) * inv_h, (m1[2] - m0[2]) * inv_h,
        (m1[3] - m0[3]) * inv_h, (m1[4] - m0[4]) * inv_h, (m1[5] - m0[5]) * inv_h,
    )


@njit(cache=True, error_model="numpy")
def _slopes(m1, moments, inv_h):
    """d(moments) along one direction, as a moments tuple (the tractions are linear in it)."""
    return (
        0.0,
        _moment_slope(m1[0], moments[1], inv_h),
        _moment_slope(m1[1], moments[2], inv_h),
        _moment_slope(m1[2], moments[3], inv_h),
        _moment_slope(m1[3], moments[4], inv_h),
    )


@njit(cache=True, error_model="numpy")
def _disk_field_slopes(rad, dmin, rho, e, k):
    """d(moments of d^-k)/d(dc, ax, ay) on a circle of radius rad, nearest direction e.

    d = dc + a . r, so d/d(dc) int d^-k phi = -k int d^-(k+1) phi and
    d/d(a_j) int d^-k phi = -k int d^-(k+1) r_j phi: the moments of exponent k + 1
    up to third order.  With r = rad (c e + s p), p = e rotated by +pi/2, c = cos,
    odd powers of s integrate to zero; c = 1 - u, s^2 = 2u - u^2.
    """
    j, u1, u2, u3 = circle_moments3(dmin, rho, k + 1)
    return field_slopes_from(rad, e, k, j, u1, u2, u3)


@njit(cache=True, error_model="numpy", inline="always")
def field_slopes_from(rad, e, k, j, u1, u2, u3):
    """:func:`_disk_field_slopes` from circle_moments3 of exponent k + 1, (J, U1, U2, U3)."""
    c1 = j - u1
    c2 = j - 2.0 * u1 + u2
    s2 = 2.0 * u1 - u2
    c3 = j - 3.0 * u1 + 3.0 * u2 - u3
    cs2 = 2.0 * u1 - 3.0 * u2 + u3
    ex, ey = e
    px, py = -ey, ex
    r2 = rad * rad
    r3 = r2 * rad
    r4 = r3 * rad
    t0 = rad * j
    t1x = r2 * c1 * ex
    t1y = r2 * c1 * ey
    t2xx = r3 * (c2 * ex * ex + s2 * px * px)
    t2xy = r3 * (c2 * ex * ey + s2 * px * py)
    t2yy = r3 * (c2 * ey * ey + s2 * py * py)
    t3xxx = r4 * (c3 * ex * ex * ex + 3.0 * cs2 * ex * px * px)
    t3xxy = r4 * (c3 * ex * ex * ey + cs2 * (2.0 * ex * px * py + px * px * ey))
    t3xyy = r4 * (c3 * ex * ey * ey + cs2 * (ex * py * py + 2.0 * px * ey * py))
    t3yyy = r4 * (c3 * ey * ey * ey + 3.0 * cs2 * ey * py * py)
    m = -float(k)
    return (
        (m * t0, m * t1x, m * t1y, m * t2xx, m * t2xy, m * t2yy),
        (m * t1x, m * t2xx, m * t2xy, m * t3xxx, m * t3xxy, m * t3xyy),
        (m * t1y, m * t2xy, m * t2yy, m * t3xxy, m * t3xyy, m * t3yyy),
    )


@njit(cache=True, error_model="numpy", inline="always")
def nearest_direction(a):
    """The unit direction e of the disk's point nearest the support, from a = P^T n."""
    na = math.sqrt(a[0] * a[0] + a[1] * a[1])
    return (-a[0] / na, -a[1] / na)


@njit(cache=True, error_model="numpy", inline="always")
def slopes_of_fields(rep, adh, damp, fric):
    """The fields' slopes as three moments tuples: d/d(dc), d/d(ax), d/d(ay)."""
    return (
        (0.0, rep[0], adh[0], damp[0], fric[0]),
        (0.0, rep[1], adh[1], damp[1], fric[1]),
        (0.0, rep[2], adh[2], damp[2], fric[2]),
    )


@njit(cache=True, error_model="numpy")
def _disk_slopes(prm, iprm, dmin, rho, a):
    """Analytic d(moments)/d(dc), d/d(ax), d/d(ay) of a disk (as three moments tuples)."""
    rad = prm[layout.P_RADIUS]
    e = nearest_direction(a)
    rep = _disk_field_slopes(rad, dmin, rho, e, iprm[layout.I_NU_R])
    adh = damp = fric = NO_SLOPES
    if field_on(prm[layout.P_BETA_A]):
        adh = _disk_field_slopes(rad, dmin, rho, e, iprm[layout.I_NU_A])
    if field_on(prm[layout.P_BETA_D]):
        damp = _disk_field_slopes(rad, dmin, rho, e, iprm[layout.I_NU_D])
    if field_on(prm[layout.P_BETA_F]):
        if field_on(prm[layout.P_BETA_D]) and friction_shares_damping(iprm[layout.I_NU_F],
                                                                      iprm[layout.I_NU_D]):
            fric = damp
        else:
            fric = _disk_field_slopes(rad, dmin, rho, e, iprm[layout.I_NU_F])
    return slopes_of_fields(rep, adh, damp, fric)


@njit(cache=True, error_model="numpy")
def _wrench6(prm, moments, v0, pd):
    """Contact (f, M) as the 6-tuple (fx, fy, M11, M12, M21, M22)."""
    f, mt, _ = wrench_from_moments(prm, moments, v0, pd)
    return (f[0], f[1], mt[0], mt[1], mt[2], mt[3])


@njit(cache=True, error_model="numpy")
def _combine(c0, w0, c1, w1, c2, w2, w3, w4):
    """c0 w0 + c1 w1 + c2 w2 + w3 - w4 for wrench 6-tuples."""
    return (
        c0 * w0[0] + c1 * w1[0] + c2 * w2[0] + w3[0] - w4[0],
        c0 * w0[1] + c1 * w1[1] + c2 * w2[1] + w3[1] - w4[1],
        c0 * w0[2] + c1 * w1[2] + c2 * w2[2] + w3[2] - w4[2],
        c0 * w0[3] + c1 * w1[3] + c2 * w2[3] + w3[3] - w4[3],
        c0 * w0[4] + c1 * w1[4] + c2 * w2[4] + w3[4] - w4[4],
        c0 * w0[5] + c1 * w1[5] + c2 * w2[5] + w3[5] - w4[5],
    )


@njit(cache=True, error_model="numpy")
def _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv):
    """Generalized accelerations caused by a wrench change dw (mass matrix at y)."""
    mt = (dw[2], dw[3], dw[4], dw[5])
    g0 = ddot(d_th, mt)
    if rigid:
        return dw[0] * inv_mass, dw[1] * inv_mass, g0 * kinv[0][0], 0.0, 0.0
    g1 = ddot(d_ka, mt)
    g2 = ddot(d_ch, mt)
    return (
        dw[0] * inv_mass,
        dw[1] * inv_mass,
        kinv[0][0] * g0 + kinv[0][1] * g1 + kinv[0][2] * g2,
        kinv[1][0] * g0 + kinv[1][1] * g1 + kinv[1][2] * g2,
        kinv[2][0] * g0 + kinv[2][1] * g1 + kinv[2][2] * g2,
    )


@njit(cache=True, error_model="numpy")
def _store(jac, col, acc, ndof):
    for i in range(ndof):
        jac[i, col] = acc[i]


@njit(cache=True, error_model="numpy", inline="always")
def _shape_columns(k, y, prm, moments, r, pd, n, dp, w_dc, w_ax, w_ay, w_static, mass_terms):
    """The columns of shape coordinate k (0 theta, 1 kappa, 2 chi): d/dq_k, d/dqdot_k.
    a = P^T n changes by dP_k^T n; dP/dt changes with q at fixed qdot."""
    inv_mass, rigid, d_th, d_ka, d_ch, kinv = mass_terms
    zero_v = (0.0, 0.0)
    if k == 0:
        dpd = mm(ROT90, pd)  # P = R(theta) U: d/dtheta = J (.)
    else:  # dP/dt = R (thd J U + dU/dt); only U11 = (1 + ka^2) / ch is nonlinear
        ka = y[layout.Q_KA]
        ch = y[layout.Q_CH]
        kad = y[layout.V_KA]
        chd = y[layout.V_CH]
        if k == 1:
            du = stretch_dka(ka, ch)
            dud11 = 2.0 * kad / ch - 2.0 * ka * chd / (ch * ch)
        else:
            du = stretch_dch(ka, ch)
            dud11 = -2.0 * ka * kad / (ch * ch) + 2.0 * (1.0 + ka * ka) * chd / (ch * ch * ch)
        thd = y[layout.V_TH]
        jdu = mm(ROT90, du)
        dpd = mm(r, (thd * jdu[0] + dud11, thd * jdu[1], thd * jdu[2], thd * jdu[3]))
    da = mtv(dp, n)
    dw = _combine(0.0, w_dc, da[0], w_ax, da[1], w_ay, _wrench6(prm, moments, zero_v, dpd),
                  w_static)
    c_q = _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv)
    dw = _combine(0.0, w_dc, 0.0, w_ax, 0.0, w_ay, _wrench6(prm, moments, zero_v, dp), w_static)
    return c_q, _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv)


@njit(cache=True, error_model="numpy", inline="always")
def jacobian_columns(y, prm, rigid, moments, slopes, r, u, pd, n):
    """``(ok, columns)``: the contact wrench's d(accelerations)/d(q_x, q_y, q_th, q_ka,
    q_ch, v_x, v_y, v_th, v_ka, v_ch) at y from the moments' slopes along dc, ax, ay (the
    chain rule of :func:`contact_jacobian`; a rigid body's kappa and chi columns are
    zero).  ok is False where the slopes' wrenches are not finite."""
    s_dc, s_ax, s_ay = slopes
    d_th, d_ka, d_ch = tangents(y, r, u, rigid)
    v0 = (y[layout.V_X], y[layout.V_Y])
    eul = euler_tensor(prm)
    m_th = mm(d_th, eul)
    m_ka = mm(d_ka, eul)
    m_ch = mm(d_ch, eul)
    k00 = ddot(d_th, m_th)
    if rigid:
        kinv = ((1.0 / k00, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    else:
        kinv = inverse3(
            (k00, ddot(d_th, m_ka), ddot(d_th, m_ch)),
            (ddot(d_ka, m_th), ddot(d_ka, m_ka), ddot(d_ka, m_ch)),
            (ddot(d_ch, m_th), ddot(d_ch, m_ka), ddot(d_ch, m_ch)),
        )
    mass_terms = (1.0 / prm[layout.P_MASS], rigid, d_th, d_ka, d_ch, kinv)
    inv_mass = mass_terms[0]
    zero_v = (0.0, 0.0)
    w_dc = _wrench6(prm, s_dc, v0, pd)
    w_ax = _wrench6(prm, s_ax, v0, pd)
    w_ay = _wrench6(prm, s_ay, v0, pd)
    ok = (math.isfinite(w_dc[0] + w_dc[2] + w_dc[5]) and math.isfinite(w_ax[2] + w_ax[5])
          and math.isfinite(w_ay[2] + w_ay[5]))
    w_static = _wrench6(prm, moments, zero_v, ZERO2)  # repulsion and adhesion alone
    # translation: only dc changes, along n; dP/dt does not depend on p0
    dw = _combine(n[0], w_dc, 0.0, w_ax, 0.0, w_ay, w_static, w_static)
    c_qx = _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv)
    dw = _combine(0.0, w_dc, 0.0, w_ax, 0.0, w_ay, _wrench6(prm, moments, (1.0, 0.0), ZERO2),
                  w_static)
    c_vx = _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv)
    dw = _combine(n[1], w_dc, 0.0, w_ax, 0.0, w_ay, w_static, w_static)
    c_qy = _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv)
    dw = _combine(0.0, w_dc, 0.0, w_ax, 0.0, w_ay, _wrench6(prm, moments, (0.0, 1.0), ZERO2),
                  w_static)
    c_vy = _accelerations(dw, inv_mass, rigid, d_th, d_ka, d_ch, kinv)
    c_qth, c_vth = _shape_columns(0, y, prm, moments, r, pd, n, d_th, w_dc, w_ax, w_ay,
                                  w_static, mass_terms)
    if rigid:
        c_qka = c_vka = c_qch = c_vch = ZERO_COLUMN
    else:
        c_qka, c_vka = _shape_columns(1, y, prm, moments, r, pd, n, d_ka, w_dc, w_ax, w_ay,
                                      w_static, mass_terms)
        c_qch, c_vch = _shape_columns(2, y, prm, moments, r, pd, n, d_ch, w_dc, w_ax, w_ay,
                                      w_static, mass_terms)
    return ok, (c_qx, c_qy, c_qth, c_qka, c_qch, c_vx, c_vy, c_vth, c_vka, c_vch)


@njit(cache=True, error_model="numpy")
def contact_jacobian(y, prm, iprm, verts, moments, ndof, jac):
    """Fill ``jac`` with d(accelerations)/d(q, qdot) of the contact wrench at y.

    ``moments`` are y's contact moments (``contact.contact_moments``, dmin > 0).
    Returns False if a perturbed moment evaluation is not finite.
    """
    rigid = ndof == 3
    r, u, pm, pd = body_matrices(y, rigid)
    n, tau, dc, a = support_frame(prm, (y[layout.Q_X], y[layout.Q_Y]), pm)
    # moments along dc, ax, ay
    rho = prm[layout.P_RADIUS] * math.sqrt(a[0] * a[0] + a[1] * a[1])
    if iprm[layout.I_SHAPE] == layout.SHAPE_DISK and moments[0] <= rho:
        slopes = _disk_slopes(prm, iprm, moments[0], rho, a)
    else:  # forward differences, one boundary integral per field and direction
        hd = MOMENT_FD_STEP * moments[0]
        ha = hd / prm[layout.P_LENGTH]
        slopes = (
            _slopes(field_moments(prm, iprm, verts, dc + hd, a[0], a[1]), moments, 1.0 / hd),
            _slopes(field_moments(prm, iprm, verts, dc, a[0] + ha, a[1]), moments, 1.0 / ha),
            _slopes(field_moments(prm, iprm, verts, dc, a[0], a[1] + ha), moments, 1.0 / ha),
        )
    ok, cols = jacobian_columns(y, prm, rigid, moments, slopes, r, u, pd, n)
    if not ok:
        return False
    # columns q_x, q_y, q_th (, q_ka, q_ch), then the rates'
    _store(jac, 0, cols[0], ndof)
    _store(jac, 1, cols[1], ndof)
    _store(jac, 2, cols[2], ndof)
    _store(jac, ndof, cols[5], ndof)
    _store(jac, ndof + 1, cols[6], ndof)
    _store(jac, ndof + 2, cols[7], ndof)
    if not rigid:
        _store(jac, 3, cols[3], ndof)
        _store(jac, 4, cols[4], ndof)
        _store(jac, ndof + 3, cols[8], ndof)
        _store(jac, ndof + 4, cols[9], ndof)
    return True


@njit(cache=True, error_model="numpy")
def contact_free(prm, out):
    """``out`` = the parameter row ``prm`` with every contact field switched off."""
    for i in range(prm.shape[0]):
        out[i] = prm[i]
    for i in CONTACT_COEFFICIENTS:
        out[i] = 0.0


@njit(cache=True, error_model="numpy")
def smooth_jacobian(t, y, f0, prm_free, iprm, verts, drv, ndof, yst, f, jac):
    """Fill ``jac`` with d(accelerations)/d(q, qdot) of the contact-free dynamics.

    Forward differences of :func:`dynamics.evaluate` with ``prm_free`` (see
    :func:`contact_free`); ``f0`` is that right-hand side at y.  Translation does not
    enter it (the dynamics without contact is invariant under it and gravity is
    constant), and a rigid body's free rotation is force-free, so only the shape
    columns of a soft body are nonzero.  A perturbed state that touches the support
    leaves its column at zero (any matrix is a valid W matrix).
    """
    for i in range(ndof):
        for j in range(2 * ndof):
            jac[i, j] = 0.0
    if ndof == 3:
        return
    for col in (layout.Q_TH, layout.Q_KA, layout.Q_CH, layout.V_TH, layout.V_KA, layout.V_CH):
        for i in range(layout.NY):
            yst[i] = y[i]
        dlt = SMOOTH_FD_STEP * max(abs(y[col]), 1.0)
        yst[col] += dlt
        if not evaluate(t, yst, prm_free, iprm, verts, drv, f)[0] > 0.0:
            continue
        j = col - layout.Q_X if col < layout.V_X else ndof + col - layout.V_X
        for i in range(ndof):
            jac[i, j] = (f[layout.V_X + i] - f0[layout.V_X + i]) / dlt
