"""Equations of motion of the affine body in reduced coordinates.

See docs/physics.md, Equations of motion.

Translation:   m d2p0/dt2 = m g + f                                     (10)
Deformation:   sum_j (dP_i . dP_j E) q''_j = dP_i . (M - vol S - Pddot0 E)   (11)
projected on the tangents dP_i = dP/dq_i of {det P = 1}, which removes the pressure.
The relaxed shape G follows eq. (24) (couple mode), a prescribed law, or is frozen.
Two integrals ride along: the dissipated energy and the actuator work.
"""

from __future__ import annotations

from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import ZERO_MOMENTS, contact_moments, wrench_from_moments
from contractile_gym.physics.model.drives import (
    MODE_COUPLE,
    MODE_PRESCRIBED,
    drive_mode,
    external_couple,
    prescribed_contraction,
)
from contractile_gym.physics.model.kinematics import (
    coordinate_rates_of,
    matrix_of,
    quadratic_acceleration,
    stretch,
    stretch_dch,
    stretch_dka,
    stretch_rate,
)
from contractile_gym.physics.model.linalg2 import (
    IDENTITY,
    ROT90,
    ddot,
    inv,
    mm,
    rot,
    sym,
)
from contractile_gym.physics.model.material import (
    contraction_rate,
    elastic_rate,
    reactive_couple,
    solve3,
)

ZERO2 = (0.0, 0.0, 0.0, 0.0)
INADMISSIBLE = (-1.0, ZERO_MOMENTS, ZERO_MOMENTS, ZERO_MOMENTS, ZERO_MOMENTS)


@njit(cache=True, error_model="numpy", inline="always")
def body_matrices(y, rigid):
    """(R, U, P, dP/dt) of a state row."""
    th = y[layout.Q_TH]
    thd = y[layout.V_TH]
    r = rot(th)
    if rigid:
        u = IDENTITY
        ud = ZERO2
    else:
        u = stretch(y[layout.Q_KA], y[layout.Q_CH])
        ud = stretch_rate(y[layout.Q_KA], y[layout.Q_CH], y[layout.V_KA], y[layout.V_CH])
    ju = mm(ROT90, u)
    pd = mm(r, (thd * ju[0] + ud[0], thd * ju[1] + ud[1], thd * ju[2] + ud[2], thd * ju[3] + ud[3]))
    return r, u, mm(r, u), pd


@njit(cache=True, error_model="numpy", inline="always")
def tangents(y, r, u, rigid):
    """dP/dq_i for the shape coordinates (theta[, kappa, chi]) in the lab frame."""
    d_th = mm(r, mm(ROT90, u))
    if rigid:
        return d_th, ZERO2, ZERO2
    ka = y[layout.Q_KA]
    ch = y[layout.Q_CH]
    return d_th, mm(r, stretch_dka(ka, ch)), mm(r, stretch_dch(ka, ch))


@njit(cache=True, error_model="numpy", inline="always")
def euler_tensor(prm):
    return (prm[layout.P_E11], prm[layout.P_E12], prm[layout.P_E12], prm[layout.P_E22])


@njit(cache=True, error_model="numpy")
def relaxed_shape(t, y, prm, iprm, drv, pm, pd):
    """(G, X = dG/dt G^-1, Q, L_e = dF/dt F^-1) of a soft body at time t."""
    kind = iprm[layout.I_DRIVE]
    mode = drive_mode(kind)
    g, x = drive_shape(t, y, kind, drv)
    return relaxed_shape_from(t, mode, g, x, prm, drv, pm, pd)


@njit(cache=True, error_model="numpy", inline="always")
def drive_shape(t, y, kind, drv):
    """(G, X) as far as the drive fixes them: the prescribed law, else G of the state, X = 0."""
    if drive_mode(kind) == MODE_PRESCRIBED:
        return prescribed_contraction(t, kind, drv)
    return matrix_of(y[layout.G_TH], y[layout.G_KA], y[layout.G_CH]), ZERO2


@njit(cache=True, error_model="numpy", inline="always")
def relaxed_shape_from(t, mode, g, x, prm, drv, pm, pd):
    """:func:`relaxed_shape` from the drive's (G, X) (:func:`drive_shape`); X is solved for
    in couple mode.  No loops or calls but arithmetic: the lane kernels inline it."""
    pinv = inv(pm)
    ginv = inv(g)
    f = mm(pm, ginv)
    lp = mm(pd, pinv)
    c1 = prm[layout.P_C1]
    mu = prm[layout.P_MU]
    muv = prm[layout.P_MUV]
    q = ZERO2
    if mode == MODE_COUPLE:
        q = external_couple(t, drv)
        x = contraction_rate(f, lp, q, c1, mu, muv)
    le = elastic_rate(pd, pinv, f, inv(f), x)
    if mode == MODE_PRESCRIBED:
        q = reactive_couple(f, le, x, c1, mu, muv)
    return g, x, q, le


@njit(cache=True, error_model="numpy")
def evaluate(t, y, prm, iprm, verts, drv, ydot):
    """Fill ydot = dy/dt; return y's contact moments (``contact.contact_moments``).

    ``moments[0]`` is the nearest distance to the support; a non-positive value means
    the state is inadmissible (the body reached the support, or chi <= 0), ydot is then
    meaningless and the step must be retried.
    """
    rigid = iprm[layout.I_RIGID] == 1
    if not rigid and not y[layout.Q_CH] > 0.0:
        return INADMISSIBLE
    r, u, pm, pd = body_matrices(y, rigid)
    moments = contact_moments(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)
    if moments[0] > 0.0:
        kind = iprm[layout.I_DRIVE]
        g, x = (IDENTITY, ZERO2) if rigid else drive_shape(t, y, kind, drv)
        d = rhs_terms(t, y, prm, rigid, drive_mode(kind), drv, moments, r, u, pm, pd, g, x)
        for i in range(layout.NY):
            ydot[i] = d[i]
    return moments


@njit(cache=True, error_model="numpy")
def rhs(t, y, prm, iprm, verts, drv, ydot):
    """Fill ydot = dy/dt; return the nearest distance to the support (see :func:`evaluate`)."""
    return evaluate(t, y, prm, iprm, verts, drv, ydot)[0]


@njit(cache=True, error_model="numpy", inline="always")
def rhs_terms(t, y, prm, rigid, mode, drv, moments, r, u, pm, pd, g, x):
    """dy/dt as a tuple in state order, from y's moments, matrices and the drive's (G, X).

    Arithmetic only (no loops, no calls that stay calls): the lane kernels
    (:mod:`lanes`) inline it into a loop over bodies, which the compiler vectorizes.
    ``y``, ``prm`` and ``drv`` may be arrays or tuples.
    """
    v0 = (y[layout.V_X], y[layout.V_Y])
    fc, mc, dissipation = wrench_from_moments(prm, moments, v0, pd)
    mass = prm[layout.P_MASS]
    ax = prm[layout.P_GX] + fc[0] / mass
    ay = prm[layout.P_GY] + fc[1] / mass
    eul = euler_tensor(prm)
    d_th, d_ka, d_ch = tangents(y, r, u, rigid)
    if rigid:
        w = quadratic_acceleration(0.0, 1.0, y[layout.V_TH], 0.0, 0.0)
        inertial = mm(mm(r, w), eul)
        ath = (ddot(d_th, mc) - ddot(d_th, inertial)) / ddot(d_th, mm(d_th, eul))
        return (y[layout.V_X], y[layout.V_Y], y[layout.V_TH], 0.0, 0.0, ax, ay, ath, 0.0, 0.0,
                0.0, 0.0, 0.0, dissipation, 0.0)

    w = quadratic_acceleration(y[layout.Q_KA], y[layout.Q_CH], y[layout.V_TH], y[layout.V_KA],
                               y[layout.V_CH])
    inertial = mm(mm(r, w), eul)
    g, x, q, le = relaxed_shape_from(t, mode, g, x, prm, drv, pm, pd)
    vol = prm[layout.P_VOL]
    mu = prm[layout.P_MU]
    c1 = prm[layout.P_C1]
    pinv = inv(pm)
    ginv = inv(g)
    f = mm(pm, ginv)
    dsym = sym(le)
    # generalized force of coordinate i: dP_i . (M - Pddot0 E - vol S)
    #   dP_i . S = mu D . (dP_i P^-1) + 2 c1 F . (dP_i G^-1)   (the pressure drops out)
    b = (
        _shape_force(d_th, mc, inertial, dsym, pinv, f, ginv, vol, mu, c1),
        _shape_force(d_ka, mc, inertial, dsym, pinv, f, ginv, vol, mu, c1),
        _shape_force(d_ch, mc, inertial, dsym, pinv, f, ginv, vol, mu, c1),
    )
    m_th = mm(d_th, eul)
    m_ka = mm(d_ka, eul)
    m_ch = mm(d_ch, eul)
    acc = solve3(
        (ddot(d_th, m_th), ddot(d_th, m_ka), ddot(d_th, m_ch)),
        (ddot(d_ka, m_th), ddot(d_ka, m_ka), ddot(d_ka, m_ch)),
        (ddot(d_ch, m_th), ddot(d_ch, m_ka), ddot(d_ch, m_ch)),
        b,
    )
    gth = gka = gch = 0.0
    if mode == MODE_COUPLE:
        gth, gka, gch = coordinate_rates_of(y[layout.G_TH], y[layout.G_KA], y[layout.G_CH],
                                            mm(x, g))
    dissipated = dissipation + vol * (mu * ddot(dsym, dsym) + prm[layout.P_MUV] * ddot(x, x))
    return (y[layout.V_X], y[layout.V_Y], y[layout.V_TH], y[layout.V_KA], y[layout.V_CH],
            ax, ay, acc[0], acc[1], acc[2], gth, gka, gch, dissipated, vol * ddot(q, x))


@njit(cache=True, error_model="numpy", inline="always")
def _shape_force(dp, mc, inertial, dsym, pinv, f, ginv, vol, mu, c1):
    stress = mu * ddot(dsym, mm(dp, pinv)) + 2.0 * c1 * ddot(f, mm(dp, ginv))
    return ddot(dp, mc) - ddot(dp, inertial) - vol * stress
