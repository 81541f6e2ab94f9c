"""The 3-D material of physics/model/material3.py: eq. (24) without plane strain.

States: F = Q1 diag(s1, s2, 1/(s1 s2)) Q2 with random rotations Q1, Q2 and s1, s2
log-uniform in [1/5, 5] (so |F| |F^-1| reaches ~180), lp = dP/dt P^-1 random (entries
~10 1/s), Q random deviatoric (entries ~1e5 Pa, the size of 2 c1 C), c1 = 6e4 Pa,
mu_v = 1e3 Pa s and mu / mu_v in {0, 1e-3, 1, 1e3}.

Scale.  Errors of (24) are relative to S, a bound on the size of each of its terms,

    S = mu_v |X| + mu |F| |F^-1| (|sym lp| + |F| |F^-1| |X|) + 2 c1 |C| + |Q|

(Frobenius norms): the round-off of any evaluation of (24), numpy's included, is a few eps S.
Errors in X are measured as couples, mu_v |dX| / S.  That is the right unit: for traceless
X, X : (mu_v X + mu dev(F^T sym(F X F^-1) F^-T)) = mu_v |X|^2 + mu |sym(F X F^-1)|^2
>= mu_v |X|^2, so the operator of (24) has an inverse of norm <= 1/mu_v and an error e in
the equation moves X by at most e / mu_v; |dX| / |X| alone would grow with the condition of
the system, which can reach about (mu / mu_v) (|F| |F^-1|)^2 ~ 3e7 here (an estimate).

What is checked (each test prints its worst error; pytest -s shows them):

* contraction_rate3 solves (24): residual <= 1e-12 S, and <= 1e-12 of the largest term
  present; tr X = 0 to 4 eps |X|; only dev Q acts; mu = 0 is the explicit solution;
* reactive_couple3 inverts it, Q -> X -> Q' = dev Q and X -> Q -> X' = X, to 1e-12 S;
* the plane as a special case (see test_plane_model_is_the_3d_model_held_plane);
* the energy: d phi/dt by finite differences along a path P(t), G(t) is 2 c1 F : (L_e F)
  with L_e from elastic_rate3 (1e-7), the stress power on dP/dt (the pressure drops out)
  is d phi/dt + D - Q : X (1e-7), and (24) contracted with X, Q : X = mu_v |X|^2 -
  (mu F^T sym(L_e) F^-T + 2 c1 C) : X, holds to 1e-12 |X| S;
* frame indifference: F -> R F, lp -> R lp R^T + W (W = dR/dt R^T skew, zero or not)
  leaves X and the reactive Q unchanged, to 1e-12 S.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from contractile_gym.physics.model import linalg3 as la3
from contractile_gym.physics.model import material as m2
from contractile_gym.physics.model import material3 as m3
from contractile_gym.physics.model.linalg2 import IDENTITY
from contractile_gym.physics.model.linalg2 import inv as inv2

C1 = 6e4  # Pa
MUV = 1e3  # Pa s
RATIOS = (0.0, 1e-3, 1.0, 1e3)  # mu / mu_v
N = 100  # states per ratio
TOL = 1e-12  # (24) and everything exact but round-off, relative to S
TOL_FD = 1e-7  # against Richardson-extrapolated central differences
EPS = np.finfo(float).eps


def _t(a):
    return tuple(float(v) for v in np.ravel(a))


def _m(a):
    return np.array(a, dtype=float).reshape(3, 3)


def _norm(a):
    return float(np.linalg.norm(a))


def _sym(a):
    return 0.5 * (a + a.T)


def _dev(a):
    return a - np.trace(a) / 3.0 * np.eye(3)


def _rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0.0:
        q[:, 0] = -q[:, 0]
    return q


def _unimodular(rng, smax=5.0):
    s1, s2 = np.exp(rng.uniform(-np.log(smax), np.log(smax), 2))
    return _rotation(rng) @ np.diag([s1, s2, 1.0 / (s1 * s2)]) @ _rotation(rng)


def _deviatoric(rng, size):
    return _dev(rng.normal(size=(3, 3)) * size)


def _scale(f, lp, q, x, mu):
    """S of the module docstring: a bound on every term of (24) at this state."""
    cf = _norm(f) * _norm(np.linalg.inv(f))
    return (MUV * _norm(x) + mu * cf * (_norm(_sym(lp)) + cf * _norm(x))
            + 2.0 * C1 * _norm(f.T @ f) + _norm(q))


def _residual(f, lp, q, x, mu):
    """mu_v X - dev(mu F^T sym(L_e) F^-T + 2 c1 C + Q), L_e = lp - F X F^-1."""
    fi = np.linalg.inv(f)
    le = lp - f @ x @ fi
    return MUV * x - _dev(mu * f.T @ _sym(le) @ fi.T + 2.0 * C1 * f.T @ f + q)


def _worst(name, errs):
    worst = float(np.max(errs))
    print(f"\n{name}: worst {worst:.2e}")
    return worst


@pytest.fixture(scope="module")
def states():
    """(mu, F, lp, Q) for each ratio, N states each."""
    rng = np.random.default_rng(20240612)
    out = []
    for ratio in RATIOS:
        for _ in range(N):
            out.append((ratio * MUV, _unimodular(rng), rng.normal(size=(3, 3)) * 10.0,
                        _deviatoric(rng, 1e5)))
    return out


def test_contraction_rate_solves_eq24_and_is_traceless(states):
    res, trace, devq, sharp = [], [], [], []
    rng = np.random.default_rng(7)
    for mu, f, lp, q in states:
        x = _m(m3.contraction_rate3(_t(f), _t(lp), _t(q), C1, mu, MUV))
        s = _scale(f, lp, q, x, mu)
        r = _norm(_residual(f, lp, q, x, mu))
        res.append(r / s)
        # the same residual against the largest term actually present (sharper)
        fi = np.linalg.inv(f)
        terms = (MUV * x, mu * f.T @ _sym(lp) @ fi.T, mu * f.T @ _sym(f @ x @ fi) @ fi.T,
                 2.0 * C1 * f.T @ f, q)
        sharp.append(r / max(_norm(t) for t in terms))
        trace.append(abs(np.trace(x)) / _norm(x))
        # a spherical part of Q does nothing
        qs = q + rng.normal() * 1e5 * np.eye(3)
        xs = _m(m3.contraction_rate3(_t(f), _t(lp), _t(qs), C1, mu, MUV))
        devq.append(MUV * _norm(xs - x) / s)
    assert _worst("residual of (24) / S", res) <= TOL
    assert _worst("residual of (24) / its largest term", sharp) <= TOL
    assert _worst("|tr X| / |X|", trace) <= 4.0 * EPS
    assert _worst("Q + a I against Q, mu_v |dX| / S", devq) <= TOL


def test_mu_zero_is_the_explicit_solution(states):
    """mu = 0 (the shortcut): X0 = dev(2 c1 C + Q) / mu_v.  The 8x8 solve at a tiny mu is
    X0 + (mu / mu_v) dev(F^T sym(lp - F X0 F^-1) F^-T) + O((mu / mu_v)^2 |F|^4 |F^-1|^4),
    so at mu = 1e-12 mu_v the two paths agree to round-off once the first order is added."""
    errs, cont = [], []
    mu_small = 1e-12 * MUV
    for mu, f, lp, q in states:
        if mu != 0.0:
            continue
        x = _m(m3.contraction_rate3(_t(f), _t(lp), _t(q), C1, 0.0, MUV))
        ref = _dev(2.0 * C1 * f.T @ f + q) / MUV
        s = _scale(f, lp, q, x, 0.0)
        errs.append(MUV * _norm(x - ref) / s)
        xt = _m(m3.contraction_rate3(_t(f), _t(lp), _t(q), C1, mu_small, MUV))
        fi = np.linalg.inv(f)
        first = mu_small / MUV * _dev(f.T @ _sym(lp - f @ x @ fi) @ fi.T)
        cont.append(MUV * _norm(xt - x - first) / s)
    assert _worst("mu = 0 against dev(2 c1 C + Q) / mu_v", errs) <= TOL
    assert _worst("mu = 1e-12 mu_v against mu = 0 + first order", cont) <= TOL


def test_reactive_couple_inverts_contraction_rate(states):
    rng = np.random.default_rng(8)
    back_q, back_x = [], []
    for mu, f, lp0, q in states:
        # P = F G with a relaxed shape G, dP/dt = lp0 P; lp as dynamics forms it
        g = _unimodular(rng, 2.0)
        p = f @ g
        pd, pinv = _t(lp0 @ p), la3.inv(_t(p))
        lp = _m(la3.mm(pd, pinv))
        ft, finv = _t(f), la3.inv(_t(f))
        qa = q + rng.normal() * 1e5 * np.eye(3)  # reactive_couple3 returns dev Q only
        x = m3.contraction_rate3(ft, _t(lp), _t(qa), C1, mu, MUV)
        le = m3.elastic_rate3(pd, pinv, ft, finv, x)
        q2 = _m(m3.reactive_couple3(ft, le, x, C1, mu, MUV))
        s = _scale(f, lp, q, _m(x), mu)
        back_q.append(_norm(q2 - q) / s)
        # and the other way: a prescribed X, its reactive couple, the X that couple drives
        xp = _deviatoric(rng, 1e2)
        lep = m3.elastic_rate3(pd, pinv, ft, finv, _t(xp))
        qr = m3.reactive_couple3(ft, lep, _t(xp), C1, mu, MUV)
        x2 = _m(m3.contraction_rate3(ft, _t(lp), qr, C1, mu, MUV))
        back_x.append(MUV * _norm(x2 - xp) / _scale(f, lp, _m(qr), xp, mu))
    assert _worst("Q -> X -> Q', |Q' - dev Q| / S", back_q) <= TOL
    assert _worst("X -> Q -> X', mu_v |X' - X| / S", back_x) <= TOL


def _embed(a2, a33):
    """The 3x3 matrix [[a2, 0], [0, a33]] from a 2x2 one."""
    a = np.zeros((3, 3))
    a[:2, :2] = a2
    a[2, 2] = a33
    return a


@pytest.mark.parametrize("ratio", RATIOS)
def test_plane_model_is_the_3d_model_held_plane(ratio):
    """The plane code's X against the 3-D one for F = [[F2, 0], [0, 1]],
    lp = [[lp2, 0], [0, 0]], Q = [[Q2, 0], [0, q33]].

    Worked out from the 3-D (24): the right-hand side has no entries off the (2+1) blocks
    and the operator keeps the blocks apart, so X = [[X2, 0], [0, X33]] (those zeros are
    exact in floating point).  The 2x2 deviatoric part of the in-plane block is the plane
    equation word for word, because the spherical part -X33/2 I of X2 passes F^T (.) F^-T
    unchanged and dev2 removes it: dev2 X2 = X_plane for every q33.  The trace of (24)
    gives the out-of-plane rate,

        (mu_v + mu) X33 = dev3(Q)_33 - (2/3) phi - (mu/3) tr lp2,
        dev3(Q)_33 = (2 q33 - tr Q2) / 3,   phi = c1 (|F2|^2 - 2) >= 0,

    so the 3-D relaxed shape leaves the plane (X33 < 0: the stored energy relaxes through
    the third direction) and X2 = X_plane - X33/2 I2 differs from the plane X, unless the
    out-of-plane couple holds it: with dev3(Q)_33 = (2/3) phi + (mu/3) tr lp2, X33 = 0 and
    the whole in-plane block is X_plane.  That couple is the reactive couple of the plane
    constraint X33 = 0: reactive_couple3 at X = [[X_plane, 0], [0, 0]] is
    [[dev2 Q2, 0], [0, 0]] + dev3(Q)_33 diag(-1/2, -1/2, 1).  All to 1e-12 S (exact zeros
    exact); the plane lp2 is traceless (det P = 1) but the X33 formula is also checked with
    tr lp2 != 0.
    """
    mu = ratio * MUV
    rng = np.random.default_rng(90 + RATIOS.index(ratio))
    zeros, devpart, x33err, held, react, gap, plane_res = [], [], [], [], [], [], []
    for i in range(N):
        a, s = rng.uniform(-np.pi, np.pi, 2), np.exp(rng.uniform(-np.log(5), np.log(5)))
        rot = [np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]) for t in a]
        f2 = rot[0] @ np.diag([s, 1.0 / s]) @ rot[1]
        lp2 = rng.normal(size=(2, 2)) * 10.0
        if i % 2 == 0:
            lp2 -= 0.5 * np.trace(lp2) * np.eye(2)  # the plane's det P = 1
        q2 = rng.normal(size=(2, 2)) * 1e5
        phi = C1 * (np.sum(f2 * f2) - 2.0)
        f, lp = _embed(f2, 1.0), _embed(lp2, 0.0)
        xp2 = np.array(m2.contraction_rate(_t(f2), _t(lp2), _t(q2), C1, mu, MUV)).reshape(2, 2)
        xp = _embed(xp2, 0.0)
        held_q33 = 2.0 / 3.0 * phi + mu / 3.0 * np.trace(lp2)  # dev3(Q)_33 that holds it
        for q33 in (0.0, rng.normal() * 1e5, (3.0 * held_q33 + np.trace(q2)) / 2.0):
            q = _embed(q2, q33)
            x = _m(m3.contraction_rate3(_t(f), _t(lp), _t(q), C1, mu, MUV))
            sc = _scale(f, lp, q, x, mu)
            zeros.append(np.abs(x[[0, 1, 2, 2], [2, 2, 0, 1]]).max())
            x2 = x[:2, :2]
            devpart.append(MUV * _norm(x2 - 0.5 * np.trace(x2) * np.eye(2) - xp2) / sc)
            q33d = (2.0 * q33 - np.trace(q2)) / 3.0
            x33 = (q33d - 2.0 / 3.0 * phi - mu / 3.0 * np.trace(lp2)) / (MUV + mu)
            x33err.append(MUV * abs(x[2, 2] - x33) / sc)
            if q33 == 0.0:
                gap.append(_norm(x - xp) / _norm(xp))
        # the held case (the last q33): the whole X is the plane one
        held.append(MUV * _norm(x - xp) / sc)
        # the reactive couple of the constraint X33 = 0, against the plane code's reactive
        # couple at its own X (that is dev2 Q2 up to the plane solve's residual, which its
        # explicit 3x3 inverse leaves at up to ~1e-12 S for mu = 1e3 mu_v)
        le = m3.elastic_rate3(_t(lp), la3.IDENTITY3, _t(f), la3.inv(_t(f)), _t(xp))
        qr = _m(m3.reactive_couple3(_t(f), le, _t(xp), C1, mu, MUV))
        le2 = m2.elastic_rate(_t(lp2), IDENTITY, _t(f2), inv2(_t(f2)), _t(xp2))
        q2r = np.array(m2.reactive_couple(_t(f2), le2, _t(xp2), C1, mu, MUV)).reshape(2, 2)
        ref = _embed(q2r, 0.0) + held_q33 * np.diag([-0.5, -0.5, 1.0])
        react.append(_norm(qr - ref) / _scale(f, lp, qr, xp, mu))
        plane_res.append(_norm(q2r - q2 + 0.5 * np.trace(q2) * np.eye(2))
                         / _scale(f, lp, qr, xp, mu))
    assert _worst("X13, X23, X31, X32 (exact zeros)", zeros) == 0.0
    assert _worst("dev2 X2 against the plane X, any q33", devpart) <= TOL
    assert _worst("X33 against its closed form", x33err) <= TOL
    assert _worst("out-of-plane couple held: X against the plane X", held) <= TOL
    assert _worst("reactive couple of X33 = 0", react) <= TOL
    print(f"\nthe plane code's own residual, |Q_plane(X_plane) - dev2 Q2| / S: worst "
          f"{max(plane_res):.2e}")
    # without the holding couple the two models differ at order one
    print(f"\nq33 = 0: |X3d - X_plane| / |X_plane| from {min(gap):.2e} to {max(gap):.2e}, "
          f"median {np.median(gap):.2e}")
    assert max(gap) > 0.1


def _elastic_energy_rate(f, c1, fdot):
    return 2.0 * c1 * float(np.sum(f * fdot))


def test_energy_identities(states):
    """The material part of the energy balance, along P(t) = exp(t A) P0 (tr A = 0, so
    det P = 1 and the pressure's power -pi tr(dP/dt P^-1) vanishes) and G(t) = exp(t X) G0
    with X from contraction_rate3 at t = 0."""
    rng = np.random.default_rng(10)
    dphi, balance, power = [], [], []
    for mu, f, lp0, q in states:
        a = lp0 - np.trace(lp0) / 3.0 * np.eye(3)
        g0 = _unimodular(rng, 2.0)
        p0 = f @ g0
        pd, pinv = _t(a @ p0), la3.inv(_t(p0))
        lp = _m(la3.mm(pd, pinv))
        ft, finv = _t(f), la3.inv(_t(f))
        xt = m3.contraction_rate3(ft, _t(lp), _t(q), C1, mu, MUV)
        x = _m(xt)
        le = _m(m3.elastic_rate3(pd, pinv, ft, finv, xt))

        def phi_at(t, a=a, p0=p0, x=x, g0=g0):
            ft_ = expm(t * a) @ p0 @ np.linalg.inv(expm(t * x) @ g0)
            return m3.strain_energy_density3(_t(ft_), C1)

        omega = _norm(a) + _norm(f) * _norm(x) * _norm(np.linalg.inv(f))
        h = 1e-3 / omega
        d1 = (phi_at(h) - phi_at(-h)) / (2.0 * h)
        d2 = (phi_at(h / 2) - phi_at(-h / 2)) / h
        fd = (4.0 * d2 - d1) / 3.0  # Richardson: O(h^4)
        fdot = le @ f
        exact = _elastic_energy_rate(f, C1, fdot)
        e_scale = 2.0 * C1 * _norm(f) * _norm(fdot)
        dphi.append(abs(fd - exact) / e_scale)
        # stress power on dP/dt: mu sym(L_e) . (dP/dt P^-1) + 2 c1 F . (dP/dt G^-1)
        sp = mu * np.sum(_sym(le) * lp) + 2.0 * C1 * np.sum(f * (_m(pd) @ np.linalg.inv(g0)))
        diss = mu * np.sum(_sym(le) ** 2) + MUV * np.sum(x * x)
        qx = float(np.sum(q * x))
        balance.append(abs(sp - fd - diss + qx) / (abs(sp) + e_scale + diss + abs(qx)))
        # (24) contracted with X: dev drops out because X is traceless
        fi = np.linalg.inv(f)
        rhs = MUV * np.sum(x * x) - np.sum((mu * f.T @ _sym(le) @ fi.T
                                            + 2.0 * C1 * f.T @ f) * x)
        power.append(abs(qx - rhs) / (_norm(x) * _scale(f, lp, q, x, mu)))
        assert diss >= 0.0
    assert _worst("d phi/dt: finite difference against 2 c1 F . (L_e F)", dphi) <= TOL_FD
    assert _worst("S . dP/dt = d phi/dt + D - Q . X", balance) <= TOL_FD
    assert _worst("Q . X = mu_v |X|^2 - (mu F^T sym L_e F^-T + 2 c1 C) . X", power) <= TOL


def test_frame_indifference(states):
    rng = np.random.default_rng(11)
    errs, errq = [], []
    for mu, f, lp, q in states:
        x = _m(m3.contraction_rate3(_t(f), _t(lp), _t(q), C1, mu, MUV))
        le = lp - f @ x @ np.linalg.inv(f)
        qr = _m(m3.reactive_couple3(_t(f), _t(le), _t(x), C1, mu, MUV))
        s = _scale(f, lp, q, x, mu)
        r = _rotation(rng)
        for w in (np.zeros(3), rng.normal(size=3) * 10.0):
            spin = _m(la3.hat(_t(w)))  # dR/dt R^T: skew, no stretching
            xr = _m(m3.contraction_rate3(_t(r @ f), _t(r @ lp @ r.T + spin), _t(q), C1, mu,
                                         MUV))
            errs.append(MUV * _norm(xr - x) / s)
            qrr = _m(m3.reactive_couple3(_t(r @ f), _t(r @ le @ r.T + spin), _t(x), C1, mu,
                                         MUV))
            errq.append(_norm(qrr - qr) / s)
    assert _worst("X of the rotated state, mu_v |dX| / S", errs) <= TOL
    assert _worst("reactive Q of the rotated state, |dQ| / S", errq) <= TOL
