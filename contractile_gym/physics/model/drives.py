"""Drive laws: the prescribed relaxed shape G(t) or the external couple Q(t).

``drive_mode`` tells the dynamics what is known:

* ``MODE_FROZEN``      G fixed (passive body): X = dG/dt G^-1 = 0, no actuator.
* ``MODE_COUPLE``      Q(t) given; X follows from eq. (24) (solved in material.py).
* ``MODE_PRESCRIBED``  G(t) and X given; Q is the reactive couple of eq. (24).
"""

from __future__ import annotations

import math

from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.linalg2 import ROT90, expm_traceless, inv, mm, rot, transpose

MODE_FROZEN = 0
MODE_COUPLE = 1
MODE_PRESCRIBED = 2


@njit(cache=True, error_model="numpy")
def drive_mode(kind):
    if kind == layout.DRIVE_COUPLE:
        return MODE_COUPLE
    if kind == layout.DRIVE_ROTATING_CONTRACTION or kind == layout.DRIVE_CONTRACTION_RATE:
        return MODE_PRESCRIBED
    return MODE_FROZEN


@njit(cache=True, error_model="numpy")
def external_couple(t, drv):
    """Q(t) = Qc + sin(omega t + phase) Qa (couple mode), symmetric deviatoric."""
    s = math.sin(drv[layout.DR_OMEGA] * t + drv[layout.DR_PHASE])
    a = drv[layout.DR_QC_A] + s * drv[layout.DR_QA_A]
    b = drv[layout.DR_QC_B] + s * drv[layout.DR_QA_B]
    return (a, b, b, -a)


@njit(cache=True, error_model="numpy")
def prescribed_contraction(t, kind, drv):
    """(G, X = dG/dt G^-1) of a contraction-mode drive at time t."""
    if kind == layout.DRIVE_ROTATING_CONTRACTION:
        w = drv[layout.DR_G_OMEGA]
        ph = w * t + drv[layout.DR_G_PHASE]
        amp = drv[layout.DR_GAMMA0] - 1.0
        gam = 1.0 + amp * math.sin(ph)
        gamd = amp * w * math.cos(ph)
        spin = drv[layout.DR_SPIN]
        r = rot(drv[layout.DR_AXIS0] + spin * t)
        d = (gam, 0.0, 0.0, 1.0 / gam)
        dd = (gamd, 0.0, 0.0, -gamd / (gam * gam))
        rt = transpose(r)
        g = mm(mm(r, d), rt)
        # dG/dt = R (spin J D + dD/dt - spin D J) R^T
        jd = mm(ROT90, d)
        dj = mm(d, ROT90)
        inner = (
            spin * (jd[0] - dj[0]) + dd[0],
            spin * (jd[1] - dj[1]) + dd[1],
            spin * (jd[2] - dj[2]) + dd[2],
            spin * (jd[3] - dj[3]) + dd[3],
        )
        gd = mm(mm(r, inner), rt)
        return g, mm(gd, inv(g))
    # DRIVE_CONTRACTION_RATE: G(t) = exp((t - t0) X) G0
    x = (drv[layout.DR_X11], drv[layout.DR_X12], drv[layout.DR_X21], -drv[layout.DR_X11])
    g0 = (drv[layout.DR_G11], drv[layout.DR_G12], drv[layout.DR_G21], drv[layout.DR_G22])
    return mm(expm_traceless(x, t - drv[layout.DR_T0]), g0), x
