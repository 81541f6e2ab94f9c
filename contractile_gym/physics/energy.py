"""Energy accounting and derived quantities of a state (PHYSICS.md sect. 7).

    d/dt (K + U + Phi + W) = vol Q . dG G^-1 - D,

K kinetic, U gravity, Phi elastic, W contact potential; the dissipated energy and the
actuator work are integrated by the stepper as part of the state, so the balance
residual ``(K+U+Phi+W)(t) - (K+U+Phi+W)(0) - work + dissipated`` measures the
integrator's error.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from contractile_gym.physics import layout as L
from contractile_gym.physics.contact import contact_potential, min_distance, support_frame
from contractile_gym.physics.dynamics import body_matrices, euler_tensor, relaxed_shape
from contractile_gym.physics.linalg2 import IDENTITY, ddot, inv, mm
from contractile_gym.physics.material import strain_energy_density

# columns of an observation row
O_KINETIC, O_GRAVITY, O_ELASTIC, O_CONTACT = 0, 1, 2, 3
O_DISSIPATED, O_WORK, O_POWER, O_MIN_DISTANCE = 4, 5, 6, 7
O_P = 8  # 4 entries, row-major
O_PDOT = 12
O_G = 16
O_Q = 20
NO = 24


@njit(cache=True, error_model="numpy")
def observe(t, y, prm, iprm, verts, drv, out):
    """Fill ``out`` (length NO) with energies, P, dP/dt, G, Q of a state row."""
    rigid = iprm[L.I_RIGID] == 1
    r, u, pm, pd = body_matrices(y, rigid)
    p0 = (y[L.Q_X], y[L.Q_Y])
    mass = prm[L.P_MASS]
    eul = euler_tensor(prm)
    out[O_KINETIC] = 0.5 * mass * (y[L.V_X] ** 2 + y[L.V_Y] ** 2) + 0.5 * ddot(pd, mm(pd, eul))
    out[O_GRAVITY] = -mass * (prm[L.P_GX] * p0[0] + prm[L.P_GY] * p0[1])
    out[O_CONTACT] = contact_potential(prm, iprm, verts, p0, pm)
    n, tau, dc, a = support_frame(prm, p0, pm)
    out[O_MIN_DISTANCE] = min_distance(prm, iprm, verts, dc, a[0], a[1])
    out[O_DISSIPATED] = y[L.Z_DISSIPATED]
    out[O_WORK] = y[L.Z_WORK]
    if rigid:
        g = IDENTITY
        q = (0.0, 0.0, 0.0, 0.0)
        out[O_ELASTIC] = 0.0
        out[O_POWER] = 0.0
    else:
        g, x, q, le = relaxed_shape(t, y, prm, iprm, drv, pm, pd)
        f = mm(pm, inv(g))
        out[O_ELASTIC] = prm[L.P_VOL] * strain_energy_density(f, prm[L.P_C1])
        out[O_POWER] = prm[L.P_VOL] * ddot(q, x)
    for i in range(4):
        out[O_P + i] = pm[i]
        out[O_PDOT + i] = pd[i]
        out[O_G + i] = g[i]
        out[O_Q + i] = q[i]


@njit(cache=True, error_model="numpy")
def observe_serial(t, state, prm, iprm, verts, drive):
    """Observation rows (N, NO) of a batch, one thread (small batches)."""
    out = np.empty((state.shape[0], NO))
    for b in range(state.shape[0]):
        observe(t[b], state[b], prm[b], iprm[b], verts[b], drive[b], out[b])
    return out


@njit(cache=True, error_model="numpy", parallel=True)
def observe_parallel(t, state, prm, iprm, verts, drive):
    """Observation rows (N, NO) of a batch, bodies spread over threads."""
    out = np.empty((state.shape[0], NO))
    for b in prange(state.shape[0]):
        observe(t[b], state[b], prm[b], iprm[b], verts[b], drive[b], out[b])
    return out
