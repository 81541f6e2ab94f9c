"""Equations of motion of the 3-D affine body (rigid or soft) in reduced coordinates.

The 3-D counterpart of :mod:`dynamics` (docs/physics.md, Equations of motion; The body in
three dimensions).  Matrices are the row-major 9-tuples of :mod:`linalg3`.  The body is
x = p0 + P r (r the reference position relative to the barycenter), P = R(phi) U(u)
(:mod:`kinematics3`); a rigid body has P = R(phi).

Translation:   m p0'' = m g + f                                              (10)
Deformation:   sum_j (dP_i . dP_j E) q''_j = dP_i . (M - vol S - Pddot0 E)   (11)

projected on the tangents dP_i = dP/dq_i (``kinematics3.tangents``: 8 for the soft body,
the 3 rotation tangents dR_i for the rigid one), which removes the pressure
(dP_i . P^-T = tr(P^-1 dP_i) = 0).  Pddot0 = sum_ij d2P/dq_i dq_j q'_i q'_j is the
acceleration of P at q'' = 0 (``kinematics3.quadratic_acceleration``; for the rigid body
``rotation_curvature``), f and the moment tensor M (M_ij = int q_i r_j dA) are the contact
wrench (``contact3.wrench_from_moments3``), E = int rho r (x) r dV the Euler tensor
(:func:`euler_tensor3`).  The stress enters through its power on the tangents, as in the
plane ``dynamics._shape_force``:

    dP_i . S = mu sym(L_e) . (dP_i P^-1) + 2 c1 F . (dP_i G^-1),

F = P G^-1, L_e = P' P^-1 - F X F^-1 (``material3.elastic_rate3``), X = G' G^-1.  X is
solved from eq. (24) in couple mode (``material3.contraction_rate3``, from the couple Q),
or prescribed, and then Q is the reactive couple (``material3.reactive_couple3``).  A rigid
body has no stress term.

The rates that ride along (as the plane ``rhs_terms``): the dissipation rate

    D = D_contact + vol (mu |sym L_e|^2 + mu_v |X|^2)     (rigid: D_contact alone)

and the actuator power vol Q . X; they make the balance
d/dt (K + U + Phi + W) = vol Q . X - D exact (docs/physics.md, Energy balance), with
K = m |p0'|^2 / 2 + P' . (P' E) / 2, U = -m g . p0, Phi = vol c1 (|F|^2 - 3).

A body that reached the support (nearest distance <= 0), or a soft body whose u left the
chart's domain (``kinematics3.stretch_admissible``, the plane's chi <= 0), is
inadmissible: the returned accelerations and rates are NaN (the plane code signals it by
the distance instead; the caller must retry the step).

The rigid right-hand side is tuples only; the soft one solves its 8x8 symmetric positive
definite mass matrix with ``linalg3.solve8`` on one small local array (one heap
allocation per call, as ``material3.contraction_rate3`` does in couple mode).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from contractile_gym.physics.model.contact3 import (
    SHAPE_BOX,
    SHAPE_SPHERE,
    contact_moments3,
    wrench_from_moments3,
)
from contractile_gym.physics.model.kinematics3 import (
    angular_velocity,
    quadratic_acceleration,
    rate,
    rotation,
    rotation_curvature,
    rotation_tangents,
    stretch,
    stretch_admissible,
    tangents,
)
from contractile_gym.physics.model.linalg3 import (
    ddot,
    hat,
    inv,
    mm,
    solve8,
    sub,
    sym,
)
from contractile_gym.physics.model.material import solve3
from contractile_gym.physics.model.material3 import (
    contraction_rate3,
    elastic_rate3,
    reactive_couple3,
)

__all__ = ["euler_tensor3", "rigid_rhs3", "soft_rhs3"]

_NAN3 = (math.nan, math.nan, math.nan)
_NAN5 = (math.nan,) * 5
_NAN8 = (math.nan,) * 8
_NAN9 = (math.nan,) * 9


def euler_tensor3(shape, size, density):
    """(mass, volume, E) of a homogeneous ball or box, E = int rho r (x) r dV (9-tuple).

    Ball of radius R = size[0]: vol = 4 pi R^3/3, E = rho 4 pi R^5/15 I.
    Box [-hx, hx] x [-hy, hy] x [-hz, hz]: vol = 8 hx hy hz,
    E = rho 8 hx hy hz/3 diag(hx^2, hy^2, hz^2).
    """
    if shape == SHAPE_SPHERE:
        r = float(size[0])
        vol = 4.0 * math.pi * r**3 / 3.0
        e = density * 4.0 * math.pi * r**5 / 15.0
        return density * vol, vol, (e, 0.0, 0.0, 0.0, e, 0.0, 0.0, 0.0, e)
    if shape == SHAPE_BOX:
        hx, hy, hz = (float(s) for s in size)
        vol = 8.0 * hx * hy * hz
        k = density * vol / 3.0
        return density * vol, vol, (k * hx * hx, 0.0, 0.0, 0.0, k * hy * hy, 0.0, 0.0, 0.0,
                                    k * hz * hz)
    raise ValueError(f"unknown shape {shape!r}")


@njit(cache=True, error_model="numpy")
def rigid_rhs3(p0, phi, v0, phid, mass, eul, gravity, shape, size, normal, point, exponents,
               coefficients):
    """(v0, phid, a0, phidd, dissipation rate) of a rigid body (P = R(phi)).

    ``p0, phi, v0, phid, gravity, normal, point`` are 3-tuples, ``eul`` the Euler tensor
    (9-tuple), ``shape, size, exponents, coefficients`` as in :mod:`contact3`.
    a0 = g + f/m; phidd from the 3 rotation rows of (11) without the stress:
    sum_j (dR_i . dR_j E) phidd_j = dR_i . (M - Rddot0 E).  NaN if the body touches the
    support.
    """
    r = rotation(phi)
    rd = mm(r, hat(angular_velocity(phi, phid)))
    moments = contact_moments3(shape, size, normal, point, p0, r, exponents, coefficients)
    if not moments[0] > 0.0:
        return v0, phid, _NAN3, _NAN3, math.nan
    fc, mc, dissipation = wrench_from_moments3(coefficients, normal, moments, v0, rd)
    a0 = (gravity[0] + fc[0] / mass, gravity[1] + fc[1] / mass, gravity[2] + fc[2] / mass)
    d0, d1, d2 = rotation_tangents(phi)
    rhs = sub(mc, mm(rotation_curvature(phi, phid), eul))
    m0 = mm(d0, eul)
    m1 = mm(d1, eul)
    m2 = mm(d2, eul)
    phidd = solve3(
        (ddot(d0, m0), ddot(d0, m1), ddot(d0, m2)),
        (ddot(d1, m0), ddot(d1, m1), ddot(d1, m2)),
        (ddot(d2, m0), ddot(d2, m1), ddot(d2, m2)),
        (ddot(d0, rhs), ddot(d1, rhs), ddot(d2, rhs)),
    )
    return v0, phid, a0, phidd, dissipation


@njit(cache=True, error_model="numpy")
def soft_rhs3(p0, phi, u, v0, phid, ud, g, drive, couple_mode, mass, vol, eul, gravity, c1, mu,
              muv, shape, size, normal, point, exponents, coefficients):
    """(v0, phid, ud, a0, phidd, udd, dG/dt, X, Q, dissipation rate, actuator power) of the
    soft body P = R(phi) U(u).

    ``u, ud`` are 5-tuples (``kinematics3``), ``g`` the relaxed shape G (9-tuple, det 1),
    ``drive`` the couple Q if ``couple_mode`` (X is then solved from eq. (24)), else the
    prescribed traceless X (Q is then the reactive couple).  dG/dt = X G.  The 8 rows of
    (11) are sum_j (dP_i . dP_j E) qdd_j = dP_i . (M - Pddot0 E) - vol dP_i . S (module
    docstring).  NaN if the body touches the support or u is outside the chart's domain
    (``kinematics3.stretch_admissible``, the plane model's chi <= 0).
    """
    inadmissible = (v0, phid, ud, _NAN3, _NAN3, _NAN5, _NAN9, _NAN9, _NAN9, math.nan, math.nan)
    if not stretch_admissible(u):
        return inadmissible
    pm = mm(rotation(phi), stretch(u))
    pd = rate(phi, u, phid, ud)
    moments = contact_moments3(shape, size, normal, point, p0, pm, exponents, coefficients)
    if not moments[0] > 0.0:
        return inadmissible
    fc, mc, dissipation = wrench_from_moments3(coefficients, normal, moments, v0, pd)
    a0 = (gravity[0] + fc[0] / mass, gravity[1] + fc[1] / mass, gravity[2] + fc[2] / mass)

    pinv = inv(pm)
    ginv = inv(g)
    f = mm(pm, ginv)
    finv = inv(f)
    if couple_mode:
        q = drive
        x = contraction_rate3(f, mm(pd, pinv), q, c1, mu, muv)
        le = elastic_rate3(pd, pinv, f, finv, x)
    else:
        x = drive
        le = elastic_rate3(pd, pinv, f, finv, x)
        q = reactive_couple3(f, le, x, c1, mu, muv)
    dsym = sym(le)

    tg = tangents(phi, u)
    rhs = sub(mc, mm(quadratic_acceleration(phi, u, phid, ud), eul))
    a = np.empty((8, 9))
    for i in range(8):
        di = tg[i]
        # dP_i . S = mu D . (dP_i P^-1) + 2 c1 F . (dP_i G^-1)   (the pressure drops out)
        stress = mu * ddot(dsym, mm(di, pinv)) + 2.0 * c1 * ddot(f, mm(di, ginv))
        a[i, 8] = ddot(di, rhs) - vol * stress
        mi = mm(di, eul)
        for j in range(i + 1):  # the mass matrix is symmetric: each entry computed once
            a[i, j] = ddot(tg[j], mi)
            a[j, i] = a[i, j]
    acc = solve8(a)
    dissipated = dissipation + vol * (mu * ddot(dsym, dsym) + muv * ddot(x, x))
    return (v0, phid, ud, a0, (acc[0], acc[1], acc[2]), (acc[3], acc[4], acc[5], acc[6], acc[7]),
            mm(x, g), x, q, dissipated, vol * ddot(q, x))
