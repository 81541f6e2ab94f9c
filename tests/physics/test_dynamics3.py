"""Tests for contractile_gym.physics.model.dynamics3 (3-D rigid and soft right-hand sides).

Every reference is independent of the equations being solved: conservation laws and
balances evaluated by the chain rule from the returned rates (``kinematics3`` supplies the
derivatives of the chart), Euler's rigid-body equations, exact symmetries, and the
calibrated contact frequency of docs/physics.md (Calibration of alpha_r).

Measured worst cases when written (tolerances in brackets; all relative):
    torque-free rigid box, 24 random states (|phi| 0.3 .. 3): dK/dt 1.4e-16, dL/dt 4.0e-16,
        Euler's equations I Omegad = (I Omega) x Omega 1.8e-16                      [1e-10]
    rigid body at rest, gravity only: a0 = g, phidd = 0                              exact
    plane state (tilted support, adhesion, damping, friction): a0_z                  exact 0
        phidd_1, phidd_2: sphere exact 0; box 1.8e-16 of phidd_3 (round-off of the box
        moments' I1z, I2xz, I2yz, which are face sums, not exact zeros)             [1e-12]
    vertical oscillation of a box resting on a floor (nu_r = 8, d0 = 2 mm, edge 0.2 m):
        rest height d0 to 1e-12; omega^2 vs nu_r |g| / d0: -7.1e-4                  [1e-2]
        vs the same with the side faces counted: 1.5e-7                            [1e-5]
    soft energy balance without contact, 16 states per shape: couple mode 1.2e-15,
        prescribed X 5.8e-15 (of the largest term of the balance)                  [1e-9]
    same with contact (repulsion, adhesion, damping, friction; dW/dt by a 4th-order
        central difference, its share of the largest term ~1 in the median): 6.7e-9 [1e-6]
    soft body without contact, dL/dt: 4.0e-16                                      [1e-10]
    soft sphere moving rigidly (U = G = I, X = 0) vs rigid_rhs3, with contact: 7.5e-16
                                                                                  [1e-12]
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from contractile_gym.physics.model import kinematics3 as k3
from contractile_gym.physics.model.contact3 import (
    SHAPE_BOX,
    SHAPE_SPHERE,
    contact_potential3,
    min_distance3,
    support_frame3,
    surface_moments3,
)
from contractile_gym.physics.model.dynamics3 import euler_tensor3, rigid_rhs3, soft_rhs3

FAR_NORMAL = (0.0, 0.0, 1.0)
FAR_POINT = (0.0, 0.0, -100.0)
NO_CONTACT = (0.0, 0.0, 0.0, 0.0, 0.0)
EXPONENTS = (8, 4, 2, 2)
ZERO = (0.0, 0.0, 0.0)
BOX = (0.3, 0.5, 0.7)
SPHERE = (0.4, 0.0, 0.0)
RHO = 1.0e3


def _m(a):
    return np.asarray(a, dtype=float).reshape(3, 3)


def _t(a):
    return tuple(float(v) for v in np.asarray(a, dtype=float).ravel())


def _rel(err, scale):
    return float(err) / float(scale)


def _random_phi(rng):
    """A rotation vector of length 0.3 .. 3 (both branches of the chart's coefficients)."""
    v = rng.normal(size=3)
    return _t(v / np.linalg.norm(v) * rng.uniform(0.3, 3.0))


def _unimodular_spd(rng, s=0.4):
    a = rng.normal(scale=s, size=(3, 3))
    a = 0.5 * (a + a.T)
    return expm(a - np.trace(a) / 3.0 * np.eye(3))


def _unimodular(rng, s=0.4):
    a = rng.normal(scale=s, size=(3, 3))
    return expm(a - np.trace(a) / 3.0 * np.eye(3))


def _traceless(rng, s=1.0):
    a = rng.normal(scale=s, size=(3, 3))
    return a - np.trace(a) / 3.0 * np.eye(3)


def _u_of(us):
    return (us[0, 1], us[0, 2], us[1, 1], us[1, 2], us[2, 2])


# ---------------------------------------------------------------------------------- rigid


def _rigid_box_state(rng):
    return _random_phi(rng), _t(rng.normal(size=3)), _t(rng.normal(scale=2.0, size=3))


def test_euler_tensor3():
    m, vol, e = euler_tensor3(SHAPE_BOX, BOX, RHO)
    assert vol == pytest.approx(8 * 0.3 * 0.5 * 0.7, rel=1e-15)
    assert m == pytest.approx(RHO * vol, rel=1e-15)
    assert e[0] == pytest.approx(m * 0.09 / 3, rel=1e-15)
    m, vol, e = euler_tensor3(SHAPE_SPHERE, SPHERE, RHO)
    assert vol == pytest.approx(4 * math.pi * 0.4**3 / 3, rel=1e-15)
    # tr E = int rho |r|^2 dV = 3 m R^2 / 5
    assert e[0] + e[4] + e[8] == pytest.approx(0.6 * m * 0.16, rel=1e-15)


def test_torque_free_rigid_box_conserves_energy_and_momentum():
    rng = np.random.default_rng(31)
    m, _, eul = euler_tensor3(SHAPE_BOX, BOX, RHO)
    e = _m(eul)
    inertia = np.trace(e) * np.eye(3) - e
    worst = {"K": 0.0, "L": 0.0, "euler": 0.0}
    for _ in range(24):
        phi, v0, phid = _rigid_box_state(rng)
        p0 = _t(rng.normal(size=3))
        _, _, a0, phidd, diss = rigid_rhs3(p0, phi, v0, phid, m, eul, ZERO, SHAPE_BOX, BOX,
                                           FAR_NORMAL, FAR_POINT, EXPONENTS, NO_CONTACT)
        assert a0 == (0.0, 0.0, 0.0)
        assert diss == 0.0
        r = _m(k3.rotation(phi))
        omega = np.array(k3.angular_velocity(phi, phid))
        rd = r @ _m(k3.hat(tuple(omega)))
        curv = _m(k3.rotation_curvature(phi, phid))
        tg = [_m(d) for d in k3.rotation_tangents(phi)]
        rdd = curv + sum(d * a for d, a in zip(tg, phidd, strict=True))
        # K = m |v0|^2 / 2 + tr(Rd E Rd^T) / 2
        dk = m * np.dot(v0, a0) + np.sum(rdd * (rd @ e))
        worst["K"] = max(worst["K"], _rel(abs(dk), np.linalg.norm(curv @ e) * np.linalg.norm(rd)))
        # L = vee(Rd E R^T - R E Rd^T): dL/dt = vee(Rdd E R^T - R E Rdd^T)
        a = rdd @ e @ r.T
        b = a - a.T
        dl = np.array([b[2, 1], b[0, 2], b[1, 0]])
        worst["L"] = max(worst["L"], _rel(np.linalg.norm(dl), np.linalg.norm(curv @ e)))
        # Euler: I Omegad = (I Omega) x Omega, Omegad = Jr phidd + (dJr/dt) phid
        omegad = _m(k3.right_jacobian(phi)) @ np.array(phidd) + np.array(
            k3.quadratic_angular_acceleration(phi, phid))
        res = inertia @ omegad - np.cross(inertia @ omega, omega)
        worst["euler"] = max(worst["euler"], _rel(np.linalg.norm(res), np.linalg.norm(inertia)
                                                  * np.dot(omega, omega)))
    print("torque-free rigid box, worst relative:", worst)
    assert max(worst.values()) < 1e-10


def test_rigid_body_at_rest_falls_with_g():
    rng = np.random.default_rng(5)
    g = (0.3, -1.2, -9.81)
    for shape, size in ((SHAPE_BOX, BOX), (SHAPE_SPHERE, SPHERE)):
        m, _, eul = euler_tensor3(shape, size, RHO)
        for _ in range(4):
            _, _, a0, phidd, diss = rigid_rhs3(_t(rng.normal(size=3)), _random_phi(rng), ZERO,
                                               ZERO, m, eul, g, shape, size, FAR_NORMAL,
                                               FAR_POINT, EXPONENTS, NO_CONTACT)
            assert a0 == g
            assert phidd == (0.0, 0.0, 0.0)
            assert diss == 0.0


@pytest.mark.parametrize("shape, size", [(SHAPE_BOX, BOX), (SHAPE_SPHERE, SPHERE)])
def test_plane_state_of_the_rigid_body_stays_plane(shape, size):
    """phi = (0, 0, theta), in-plane velocities, support normal and gravity in the plane.

    a0_z is exactly 0 (the contact force is along n or the in-plane tangential velocity).
    phidd_1, phidd_2 are exactly 0 for the sphere; for the box they are round-off: its
    surface moments I1z, I2xz, I2yz are sums over the faces that cancel to ~1e-14 of their
    terms instead of being exact zeros (surface_integrals.box_moments), so they are
    bounded relative to the in-plane phidd_3.
    """
    rng = np.random.default_rng(11)
    m, _, eul = euler_tensor3(shape, size, RHO)
    d0 = 2e-3
    alpha_r = RHO * 9.81 * 1.4 * d0**8
    coefficients = (alpha_r, 0.0, 0.1 * alpha_r / d0**4, 2.5e5 * d0**2, 2.5e7 * d0**2)
    worst = 0.0
    for _ in range(8):
        th = rng.uniform(-math.pi, math.pi)
        tilt = rng.uniform(-0.5, 0.5)
        normal = (math.sin(tilt), math.cos(tilt), 0.0)
        phi = (0.0, 0.0, th)
        pm = k3.rotation(phi)
        dc0, a = support_frame3(normal, ZERO, ZERO, pm)
        lift = d0 * rng.uniform(0.5, 3.0) - min_distance3(shape, size, dc0, a)
        p0 = (lift * normal[0], lift * normal[1], 0.0)
        v0 = (rng.normal(scale=0.1), rng.normal(scale=0.1), 0.0)
        phid = (0.0, 0.0, rng.normal())
        _, _, a0, phidd, diss = rigid_rhs3(p0, phi, v0, phid, m, eul, (0.0, -9.81, 0.0),
                                           shape, size, normal, ZERO, EXPONENTS,
                                           coefficients)
        assert abs(a0[1] + 9.81) > 1e-2 and diss > 0.0  # the contact acts
        assert a0[2] == 0.0
        if shape == SHAPE_SPHERE:
            assert phidd[0] == 0.0 and phidd[1] == 0.0
        else:
            worst = max(worst, max(abs(phidd[0]), abs(phidd[1])) / abs(phidd[2]))
    print(f"plane state, shape {shape}: out-of-plane phidd / phidd_3 {worst:.2e}")
    assert worst < 1e-12


def _rest_height_and_omega2(nu, d0, h):
    size = (h, h, h)
    g = 9.81
    m, _, eul = euler_tensor3(SHAPE_BOX, size, RHO)
    # calibration: the box with its bottom face at d0 carries its weight, every face counted
    i0 = surface_moments3(SHAPE_BOX, size, h + d0, (0.0, 0.0, 1.0), nu)[0]
    coefficients = (m * g / i0, 0.0, 0.0, 0.0, 0.0)
    exponents = (nu, 4, 2, 2)

    def az(z):
        return rigid_rhs3((0.0, 0.0, h + z), ZERO, ZERO, ZERO, m, eul, (0.0, 0.0, -g),
                          SHAPE_BOX, size, FAR_NORMAL, ZERO, exponents, coefficients)[2][2]

    lo, hi = 0.5 * d0, 2.0 * d0
    assert az(lo) > 0.0 > az(hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if az(mid) > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15 * d0:
            break
    z = 0.5 * (lo + hi)
    dz = 1e-4 * d0
    omega2 = -(az(z + dz) - az(z - dz)) / (2.0 * dz)
    return z, omega2, nu * g / d0


def test_rigid_box_vertical_oscillation_frequency():
    """omega^2 = nu_r |g| / d0 (docs/physics.md, Calibration) to 1 %, and exactly with the
    side faces counted: they carry the share s = 2 d0 / ((nu_r - 1) h) of the bottom face's
    load with the stiffness per load (nu_r - 1)/d0 instead of nu_r/d0, so
    omega^2 = nu_r |g| / d0 (1 - s / (nu_r (1 + s)))."""
    nu, d0, h = 8, 2e-3, 0.1
    z, omega2, expected = _rest_height_and_omega2(nu, d0, h)
    s = 2.0 * d0 / ((nu - 1) * h)
    exact = expected * (1.0 - s / (nu * (1.0 + s)))
    print(f"rest height {z:.12e}, omega^2 {omega2:.8e} vs nu g / d0 {expected:.8e} "
          f"({omega2 / expected - 1:.2e}), with the side faces {exact:.8e} "
          f"({omega2 / exact - 1:.2e})")
    assert z == pytest.approx(d0, rel=1e-9)  # the calibration's rest height
    assert omega2 == pytest.approx(expected, rel=1e-2)
    assert omega2 == pytest.approx(exact, rel=1e-5)


# ----------------------------------------------------------------------------------- soft


C1 = 6.0e4
MU = 1.0e2
MUV = 1.0e3


def _soft_state(rng, size_scale):
    phi = _random_phi(rng)
    u = _u_of(_unimodular_spd(rng))
    assert k3.stretch_admissible(u)
    v0 = _t(rng.normal(scale=0.1, size=3))
    phid = _t(rng.normal(size=3))
    ud = _t(rng.normal(scale=0.5, size=5))
    g = _t(_unimodular(rng))
    return phi, u, v0, phid, ud, g, size_scale


def _energy_rates(state, out, m, vol, eul, gravity, c1):
    """(dK/dt, dU/dt, dPhi/dt, power, dissipation) by the chain rule from the rates."""
    phi, u, v0, phid, ud, g, _ = state
    _, _, _, a0, phidd, udd, _, x, _, diss, power = out
    e = _m(eul)
    pm = _m(k3.matrix_of(phi, u))
    pd = _m(k3.rate(phi, u, phid, ud))
    tg = [_m(d) for d in k3.tangents(phi, u)]
    qdd = tuple(phidd) + tuple(udd)
    pdd = _m(k3.quadratic_acceleration(phi, u, phid, ud)) + sum(
        d * a for d, a in zip(tg, qdd, strict=True))
    dk = m * np.dot(v0, a0) + np.sum(pdd * (pd @ e))
    du = -m * np.dot(gravity, v0)
    ginv = np.linalg.inv(_m(g))
    f = pm @ ginv
    fdot = pd @ ginv - f @ _m(x)  # d(G^-1)/dt = -G^-1 X
    dphi = vol * 2.0 * c1 * np.sum(f * fdot)
    return dk, du, dphi, power, diss


def _check_balance(state, out, m, vol, eul, gravity, c1=C1, dw=0.0):
    """(|residual| / scale, |dW/dt| / scale), scale the largest term of the balance."""
    dk, du, dphi, power, diss = _energy_rates(state, out, m, vol, eul, gravity, c1)
    res = dk + du + dphi + dw - (power - diss)
    scale = max(abs(dk), abs(du), abs(dphi), abs(dw), abs(power), abs(diss))
    return abs(res) / scale, abs(dw) / scale


SHAPES = ((SHAPE_BOX, BOX), (SHAPE_SPHERE, SPHERE))


@pytest.mark.parametrize("couple_mode", [True, False])
def test_soft_energy_balance_without_contact(couple_mode):
    rng = np.random.default_rng(101 if couple_mode else 202)
    gravity = (0.5, -0.2, -9.81)
    worst = 0.0
    for shape, size in SHAPES:
        m, vol, eul = euler_tensor3(shape, size, RHO)
        for _ in range(16):
            state = _soft_state(rng, size)
            phi, u, v0, phid, ud, g, _ = state
            drive = _t(rng.normal(scale=C1, size=(3, 3)) if couple_mode
                       else _traceless(rng))
            p0 = _t(rng.normal(size=3))
            out = soft_rhs3(p0, phi, u, v0, phid, ud, g, drive, couple_mode, m, vol, eul,
                            gravity, C1, MU, MUV, shape, size, FAR_NORMAL, FAR_POINT,
                            EXPONENTS, NO_CONTACT)
            x = _m(out[7])
            assert abs(np.trace(x)) < 1e-12 * np.linalg.norm(x)
            assert np.allclose(_m(out[6]), x @ _m(g), rtol=0, atol=1e-14 * np.linalg.norm(x))
            assert out[9] > 0.0
            worst = max(worst, _check_balance(state, out, m, vol, eul, gravity)[0])
    print(f"soft energy balance without contact (couple mode {couple_mode}): {worst:.2e}")
    assert worst < 1e-9


def _contact_potential_along(state, p0, shape, size, normal, exponents, coefficients, s):
    phi, u, v0, phid, ud, _, _ = state
    ph = tuple(a + s * b for a, b in zip(phi, phid, strict=True))
    uu = tuple(a + s * b for a, b in zip(u, ud, strict=True))
    pp = tuple(a + s * b for a, b in zip(p0, v0, strict=True))
    return contact_potential3(shape, size, normal, ZERO, pp, k3.matrix_of(ph, uu), exponents,
                              coefficients)


@pytest.mark.parametrize("couple_mode", [True, False])
def test_soft_energy_balance_with_contact(couple_mode):
    rng = np.random.default_rng(303 if couple_mode else 404)
    gravity = (0.0, 0.0, -9.81)
    d0 = 2e-3
    # a weak material and a stiff contact, so that the contact's share of the balance is
    # not lost in the round-off of the material terms
    c1, mu, muv = 1.0, 0.01, 0.1
    worst = 0.0
    shares = []
    for shape, size in SHAPES:
        m, vol, eul = euler_tensor3(shape, size, RHO)
        # repulsion ~1e6 times the weight at d0: the contact leads the balance
        alpha_r = RHO * 9.81 * 1e6 * d0**8
        coefficients = (alpha_r, 0.5 * alpha_r, 0.1 * alpha_r / d0**4, 2.5e3 * d0**2,
                        1e4 * d0**2)
        for _ in range(6):
            state = _soft_state(rng, size)
            phi, u, v0, phid, ud, g, _ = state
            normal = _t(rng.normal(size=3))
            normal = _t(np.array(normal) / np.linalg.norm(normal))
            pm = k3.matrix_of(phi, u)
            dc0, a = support_frame3(normal, ZERO, ZERO, pm)
            lift = d0 * rng.uniform(0.7, 3.0) - min_distance3(shape, size, dc0, a)
            n = np.array(normal)
            t = rng.normal(size=3)
            p0 = _t(lift * n + t - np.dot(t, n) * n)  # any point at the height lift
            drive = _t(rng.normal(scale=c1, size=(3, 3)) if couple_mode
                       else _traceless(rng, 0.01))
            out = soft_rhs3(p0, phi, u, v0, phid, ud, g, drive, couple_mode, m, vol, eul,
                            gravity, c1, mu, muv, shape, size, normal, ZERO, EXPONENTS,
                            coefficients)
            # a coordinate step h moves the nearest point by ~ h |v|; keep it << d0 / nu
            speed = np.linalg.norm(v0) + max(size) * (np.linalg.norm(phid)
                                                      + np.linalg.norm(ud))
            h = 1e-3 * d0 / speed
            w = [_contact_potential_along(state, p0, shape, size, normal, EXPONENTS,
                                          coefficients, s * h) for s in (-2, -1, 1, 2)]
            dw = (w[0] - 8.0 * w[1] + 8.0 * w[2] - w[3]) / (12.0 * h)
            res, share = _check_balance(state, out, m, vol, eul, gravity, c1, dw)
            worst = max(worst, res)
            shares.append(share)
    print(f"soft energy balance with contact (couple mode {couple_mode}): {worst:.2e}, "
          f"dW/dt's share of the largest term: min {min(shares):.2e}, "
          f"median {np.median(shares):.2e}")
    assert np.median(shares) > 0.1  # the contact is a leading term of the balance
    assert worst < 1e-6


def test_inadmissible_state_gives_nan():
    m, vol, eul = euler_tensor3(SHAPE_BOX, BOX, RHO)
    out = rigid_rhs3(ZERO, ZERO, ZERO, ZERO, m, eul, ZERO, SHAPE_BOX, BOX, FAR_NORMAL, ZERO,
                     EXPONENTS, (1.0, 0.0, 0.0, 0.0, 0.0))
    assert all(math.isnan(a) for a in out[2] + out[3])
    assert math.isnan(out[4])
    eye = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    for p0, u in ((ZERO, k3.IDENTITY_STRETCH), ((0.0, 0.0, 5.0), (0.0, 0.0, 1.0, 1.0, 1.0))):
        out = soft_rhs3(p0, ZERO, u, ZERO, ZERO, (0.0,) * 5, eye, (0.0,) * 9, False, m, vol,
                        eul, ZERO, C1, MU, MUV, SHAPE_BOX, BOX, FAR_NORMAL, ZERO, EXPONENTS,
                        (1.0, 0.0, 0.0, 0.0, 0.0))
        assert all(math.isnan(a) for a in out[3] + out[4] + out[5] + out[6])
        assert math.isnan(out[9]) and math.isnan(out[10])


def test_soft_body_without_contact_conserves_angular_momentum():
    """S P^T is symmetric (mu D + 2 c1 F F^T - pressure), so the stress exerts no torque and
    dL/dt = vee(Pdd E P^T - P E Pdd^T) vanishes: the rotation tangents hat(w) P are in the
    span of the chart's tangents, so the projected (11) keeps skew(Pdd E P^T) = 0."""
    rng = np.random.default_rng(77)
    worst = 0.0
    for shape, size in SHAPES:
        m, vol, eul = euler_tensor3(shape, size, RHO)
        e = _m(eul)
        for couple_mode in (True, False):
            for _ in range(6):
                phi, u, v0, phid, ud, g, _ = _soft_state(rng, size)
                drive = _t(rng.normal(scale=C1, size=(3, 3)) if couple_mode
                           else _traceless(rng))
                out = soft_rhs3(ZERO, phi, u, v0, phid, ud, g, drive, couple_mode, m, vol, eul,
                                ZERO, C1, MU, MUV, shape, size, FAR_NORMAL, FAR_POINT,
                                EXPONENTS, NO_CONTACT)
                pm = _m(k3.matrix_of(phi, u))
                tg = [_m(d) for d in k3.tangents(phi, u)]
                qdd = tuple(out[4]) + tuple(out[5])
                terms = [d * a for d, a in zip(tg, qdd, strict=True)]
                pdd = _m(k3.quadratic_acceleration(phi, u, phid, ud)) + sum(terms)
                a = pdd @ e @ pm.T
                b = a - a.T
                dl = np.array([b[2, 1], b[0, 2], b[1, 0]])
                scale = max(np.linalg.norm(t @ e @ pm.T) for t in terms)
                worst = max(worst, _rel(np.linalg.norm(dl), scale))
    print(f"soft body, dL/dt relative: {worst:.2e}")
    assert worst < 1e-10


def test_soft_sphere_moving_rigidly_matches_the_rigid_body():
    """At U = I, ud = 0, G = I, X = 0 the soft sphere is stress-free (F = I, D = 0) and,
    E being isotropic, its rotation and stretch rows decouple (hat : dU_k = 0): a0, phidd
    and the dissipation rate are the rigid body's, with contact; udd is the centrifugal
    stretching."""
    rng = np.random.default_rng(9)
    m, vol, eul = euler_tensor3(SHAPE_SPHERE, SPHERE, RHO)
    d0 = 2e-3
    alpha_r = RHO * 9.81 * 0.4 * d0**8
    coefficients = (alpha_r, 0.0, 0.1 * alpha_r / d0**4, 2.5e5 * d0**2, 2.5e7 * d0**2)
    gravity = (0.0, 0.0, -9.81)
    worst = 0.0
    for _ in range(6):
        phi = _random_phi(rng)
        phid = _t(rng.normal(size=3))
        v0 = _t(rng.normal(scale=0.1, size=3))
        p0 = (0.3, -0.2, SPHERE[0] + d0 * rng.uniform(0.7, 2.0))
        rigid = rigid_rhs3(p0, phi, v0, phid, m, eul, gravity, SHAPE_SPHERE, SPHERE,
                           FAR_NORMAL, ZERO, EXPONENTS, coefficients)
        soft = soft_rhs3(p0, phi, k3.IDENTITY_STRETCH, v0, phid, (0.0,) * 5,
                         (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), (0.0,) * 9, False, m,
                         vol, eul, gravity, C1, MU, MUV, SHAPE_SPHERE, SPHERE, FAR_NORMAL,
                         ZERO, EXPONENTS, coefficients)
        assert rigid[4] > 0.0
        for x, y in ((rigid[2], soft[3]), (rigid[3], soft[4])):
            worst = max(worst, np.linalg.norm(np.subtract(x, y)) / np.linalg.norm(x))
        worst = max(worst, abs(rigid[4] - soft[9]) / rigid[4])
        assert soft[10] == 0.0
    print(f"soft sphere moving rigidly vs rigid_rhs3: {worst:.2e}")
    assert worst < 1e-12
