"""Energy accounting and derived quantities of a state (docs/physics.md, Energy balance).

    d/dt (K + U + Phi + W) = vol Q . dG G^-1 - D,

K kinetic, U gravity, Phi elastic, W contact potential; the dissipated energy and the
actuator work are integrated by the stepper as part of the state, so the balance
residual ``(K+U+Phi+W)(t) - (K+U+Phi+W)(0) - work + dissipated`` measures the
integrator's error.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import (
    contact_potential,
    contact_wrench,
    min_distance,
    support_frame,
)
from contractile_gym.physics.model.drives import MODE_PRESCRIBED, drive_mode, prescribed_contraction
from contractile_gym.physics.model.dynamics import body_matrices, euler_tensor, relaxed_shape
from contractile_gym.physics.model.kinematics import matrix_of
from contractile_gym.physics.model.linalg2 import IDENTITY, ddot, inv, mm
from contractile_gym.physics.model.material import strain_energy_density


@njit(cache=True, error_model="numpy", inline="always")
def energy_from(y, prm, rigid, pm, pd, g, w):
    """K + U + Phi + W of a state row from its P and dP/dt, its relaxed shape g (soft
    bodies) and its contact potential w: what :func:`stored_energy` and the lanes
    (lanes.stored_energy_lanes) share."""
    mass = prm[layout.P_MASS]
    e = (0.5 * mass * (y[layout.V_X] ** 2 + y[layout.V_Y] ** 2)
         + 0.5 * ddot(pd, mm(pd, euler_tensor(prm))))
    e += -mass * (prm[layout.P_GX] * y[layout.Q_X] + prm[layout.P_GY] * y[layout.Q_Y])
    if not rigid:
        e += prm[layout.P_VOL] * strain_energy_density(mm(pm, inv(g)), prm[layout.P_C1])
    return e + w


@njit(cache=True, error_model="numpy")
def stored_energy(t, y, prm, iprm, verts, drv):
    """K + U + Phi + W of a state row (the integrator's energy-balance test uses it).

    The same arithmetic as the energy rows of :func:`observe`; inf at the support.
    """
    rigid = iprm[layout.I_RIGID] == 1
    r, u, pm, pd = body_matrices(y, rigid)
    g = IDENTITY
    if not rigid:
        kind = iprm[layout.I_DRIVE]
        if drive_mode(kind) == MODE_PRESCRIBED:
            g = prescribed_contraction(t, kind, drv)[0]
        else:
            g = matrix_of(y[layout.G_TH], y[layout.G_KA], y[layout.G_CH])
    w = contact_potential(prm, iprm, verts, (y[layout.Q_X], y[layout.Q_Y]), pm)
    return energy_from(y, prm, rigid, pm, pd, g, w)


@njit(cache=True, error_model="numpy")
def observe(t, y, prm, iprm, verts, drv, out):
    """Fill ``out`` (length layout.NO) with energies, P, dP/dt, G, Q and the contact force
    of a state row."""
    rigid = iprm[layout.I_RIGID] == 1
    r, u, pm, pd = body_matrices(y, rigid)
    p0 = (y[layout.Q_X], y[layout.Q_Y])
    mass = prm[layout.P_MASS]
    eul = euler_tensor(prm)
    out[layout.O_KINETIC] = (0.5 * mass * (y[layout.V_X] ** 2 + y[layout.V_Y] ** 2)
                             + 0.5 * ddot(pd, mm(pd, eul)))
    out[layout.O_GRAVITY] = -mass * (prm[layout.P_GX] * p0[0] + prm[layout.P_GY] * p0[1])
    out[layout.O_CONTACT] = contact_potential(prm, iprm, verts, p0, pm)
    n, tau, dc, a = support_frame(prm, p0, pm)
    out[layout.O_MIN_DISTANCE] = min_distance(prm, iprm, verts, dc, a[0], a[1])
    f, _, _, _ = contact_wrench(prm, iprm, verts, p0, pm, (y[layout.V_X], y[layout.V_Y]), pd)
    out[layout.O_FORCE_X] = f[0]
    out[layout.O_FORCE_Y] = f[1]
    out[layout.O_DISSIPATED] = y[layout.Z_DISSIPATED]
    out[layout.O_WORK] = y[layout.Z_WORK]
    if rigid:
        g = IDENTITY
        q = (0.0, 0.0, 0.0, 0.0)
        out[layout.O_ELASTIC] = 0.0
        out[layout.O_POWER] = 0.0
    else:
        g, x, q, le = relaxed_shape(t, y, prm, iprm, drv, pm, pd)
        f = mm(pm, inv(g))
        out[layout.O_ELASTIC] = prm[layout.P_VOL] * strain_energy_density(f, prm[layout.P_C1])
        out[layout.O_POWER] = prm[layout.P_VOL] * ddot(q, x)
    for i in range(4):
        out[layout.O_P + i] = pm[i]
        out[layout.O_PDOT + i] = pd[i]
        out[layout.O_G + i] = g[i]
        out[layout.O_Q + i] = q[i]


@njit(cache=True, error_model="numpy")
def observe_serial(t, state, prm, iprm, verts, drive):
    """Observation rows (N, layout.NO) of a batch, one thread (small batches)."""
    out = np.empty((state.shape[0], layout.NO))
    for b in range(state.shape[0]):
        observe(t[b], state[b], prm[b], iprm[b], verts[b], drive[b], out[b])
    return out


@njit(cache=True, error_model="numpy", parallel=True)
def observe_parallel(t, state, prm, iprm, verts, drive):
    """Observation rows (N, layout.NO) of a batch, bodies spread over threads."""
    out = np.empty((state.shape[0], layout.NO))
    for b in prange(state.shape[0]):
        observe(t[b], state[b], prm[b], iprm[b], verts[b], drive[b], out[b])
    return out
