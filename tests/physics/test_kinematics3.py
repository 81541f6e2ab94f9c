"""The 3-D chart P = R(phi) U(u) of physics/model/kinematics3.py.

What is checked, and to what (each test prints its worst error; pytest -s shows them):

* R is a rotation to round-off, and is exp(hat(phi)) (scipy's expm; a Taylor series for
  tiny angles); Jr, Jr^-1 and dOmega/dt match their formulas evaluated in 50-digit mpmath,
  across the switch from series to closed form at |phi| = 2;
* det U = 1 and det P = 1 to round-off, in exact rational arithmetic on the stored floats:
  1e-13 for U entries up to 10 (cond U up to 1e3); up to 20 (cond U up to 8e3) the floor
  (rounding U11 alone) passes 1e-13, and the test is 4 eps times the condition of det;
  U symmetric positive definite;
* every derivative against central differences along random directions, Richardson-
  extrapolated from steps h and h/2 (truncation O(h^4)): first derivatives with
  h = 1e-4 (round-off ~eps/h = 1e-12) held to 1e-7 relative, second derivatives
  d2/ds2 P(q + s qd) at s = 0 with h = 1e-3 (round-off ~eps/h^2 = 1e-10) held to 1e-5;
* the inverse chart returns (phi, u) and (phid, ud) to 1e-12;
* the plane model is the special case phi = (0, 0, theta), u = (kappa, 0, chi, 0, 1), to
  1e-14 relative, and the plane x3 = 0 is a plane of symmetry (exact zeros).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from contractile_gym.physics.model import kinematics as k2
from contractile_gym.physics.model import kinematics3 as k3
from contractile_gym.physics.model.linalg2 import ROT90, rot
from contractile_gym.physics.model.linalg2 import mm as mm2
from contractile_gym.physics.model.linalg3 import IDENTITY3, ZERO_VECTOR3, hat

EPS = np.finfo(float).eps
H1, TOL1 = 1e-4, 1e-7  # first derivatives: step, relative tolerance
H2, TOL2 = 1e-3, 1e-5  # second derivatives


def _m(a):
    return np.array(a, dtype=float).reshape(3, 3)


def _t(a):
    return tuple(float(x) for x in np.ravel(a))


def _worst(name, errs):
    worst = float(np.max(errs))
    print(f"\n{name}: worst {worst:.2e}")
    return worst


def _exact_det(m):
    """det of the stored floats in rational arithmetic: no rounding of its own."""
    a = [[Fraction(float(x)) for x in row] for row in np.asarray(m).reshape(3, 3)]
    return float(a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                 - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                 + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]) - 1)


def _exact_gram_defect(r):
    """max |R^T R - I| of the stored floats, exactly."""
    a = [[Fraction(float(x)) for x in row] for row in np.asarray(r).reshape(3, 3)]
    return max(abs(float(sum(a[k][i] * a[k][j] for k in range(3)) - (i == j)))
               for i in range(3) for j in range(3))


def _rotvec(rng, lo, hi):
    """A random axis times a magnitude log-uniform in [lo, hi]."""
    n = rng.normal(size=3)
    return n / np.linalg.norm(n) * math.exp(rng.uniform(math.log(lo), math.log(hi)))


def _spd_unimodular(rng, lmax=20.0):
    """(U, u): U = Q diag(l) Q^T, l1 l2 l3 = 1, l_max <= lmax, so cond U <= lmax^3."""
    l1 = rng.uniform(0.0, math.log(lmax))
    l2 = rng.uniform(-0.5 * l1, l1)
    lam = np.exp([l1, l2, -l1 - l2])
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    u = q @ np.diag(lam) @ q.T
    u = 0.5 * (u + u.T)
    return u, (u[0, 1], u[0, 2], u[1, 1], u[1, 2], u[2, 2])


def _det_condition(u):
    """sum |U_ij (U^-1)_ji|: the relative condition number of det U."""
    return float(np.sum(np.abs(u * np.linalg.inv(u).T)))


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(31415)


# --------------------------------------------------------------------------- rotation

PHI_MAGNITUDES = [0.0, 1e-300, 1e-12, 1e-8, 1e-4, 0.3, 1.0, 2.0 - 1e-12, 2.0, 2.0 + 1e-12,
                  2.5, 3.0, 3.1, math.pi]


def test_rotation_is_orthogonal_with_det_one(rng):
    defects, dets = [], []
    for mag in PHI_MAGNITUDES + list(np.exp(rng.uniform(math.log(1e-12), math.log(3.1), 200))):
        n = rng.normal(size=3)
        r = k3.rotation(_t(n / np.linalg.norm(n) * mag))
        defects.append(_exact_gram_defect(r))
        dets.append(abs(_exact_det(r)))
    assert k3.rotation(ZERO_VECTOR3) == IDENTITY3
    # rounding an exact rotation entrywise alone leaves up to ~4e-16; 2e-15 is 9 eps
    assert _worst("|R^T R - I| (exact)", defects) <= 2e-15
    assert _worst("|det R - 1| (exact)", dets) <= 2e-15


def test_rotation_is_the_exponential(rng):
    from scipy.linalg import expm

    errs, errs_mp = [], []
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30
    for mag in PHI_MAGNITUDES[2:] + list(np.exp(rng.uniform(math.log(1e-6), math.log(6.2),
                                                            200))):
        n = rng.normal(size=3)
        phi = n / np.linalg.norm(n) * mag
        r = _m(k3.rotation(_t(phi)))
        if mag <= math.pi:  # scipy's expm is itself off by up to ~6e-14 at |phi| ~ 6
            errs.append(np.abs(r - expm(_m(hat(_t(phi))))).max())
        ref = mp.expm(mp.matrix(_m(hat(_t(phi))).tolist()))
        errs_mp.append(np.abs(r - np.array(ref.tolist(), dtype=float)).max())
    assert _worst("|R - scipy expm|, |phi| <= pi", errs) <= 4e-15
    assert _worst("|R - mpmath expm|, |phi| < 6.2", errs_mp) <= 2e-15
    # tiny angles: the off-diagonal entries, which carry phi, to their own relative accuracy
    errs = []
    for _ in range(100):
        phi = _rotvec(rng, 1e-12, 1e-3)
        h = _m(hat(_t(phi)))
        series, term = np.eye(3), np.eye(3)
        for k in range(1, 9):  # to h^8/8!: the rest is under 1e-27 |phi|
            term = term @ h / k
            series = series + term
        off = ~np.eye(3, dtype=bool)
        got = _m(k3.rotation(_t(phi)))
        errs.append(np.abs(got - series)[off].max() / np.linalg.norm(phi))
        assert np.abs(got - series)[~off].max() <= EPS
    assert _worst("tiny angles, off-diagonal / |phi|", errs) <= 1e-15


def _mp_coefficients(mp, phi):
    x = mp.sqrt(sum(mp.mpf(p) ** 2 for p in phi))
    a = mp.sin(x) / x
    al = (1 - mp.cos(x)) / x**2
    be = (x - mp.sin(x)) / x**3
    return a, al, be, (a - 2 * al) / x**2, (al - 3 * be) / x**2


def test_jacobians_and_angular_acceleration_match_50_digits(rng):
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 50
    ulps = {"Jr": [], "Jr^-1": [], "Omegad": []}
    mags = [1e-8, 0.5, 1.0, 1.9, 2.0 - 1e-9, 2.0, 2.0 + 1e-9, 2.1, 3.0, math.pi, 5.0]
    for mag in mags + list(rng.uniform(0.01, math.pi, 60)):
        n = rng.normal(size=3)
        phi = n / np.linalg.norm(n) * mag
        phid = rng.normal(size=3)
        a, al, be, al1, be1 = _mp_coefficients(mp, phi)
        h = mp.matrix(_m(hat(_t(phi))).tolist())
        i3 = mp.eye(3)
        jr = i3 - al * h + be * h * h
        ga = -al1 / (2 * al)
        jri = i3 + h / 2 + ga * h * h
        p = mp.matrix(list(phi))
        v = mp.matrix(list(phid))

        def cross(x, y):
            return mp.matrix([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                              x[0] * y[1] - x[1] * y[0]])

        c = cross(p, v)
        pv = sum(p[i] * v[i] for i in range(3))
        wd = pv * (be1 * cross(p, c) - al1 * c) + be * cross(v, c)
        for key, got, ref in [("Jr", k3.right_jacobian(_t(phi)), jr),
                              ("Jr^-1", k3.right_jacobian_inverse(_t(phi)), jri),
                              ("Omegad", k3.quadratic_angular_acceleration(_t(phi), _t(phid)),
                               wd)]:
            ref = np.array([float(x) for x in ref], dtype=float)
            ulps[key].append(np.abs(np.array(got) - ref).max() / (np.abs(ref).max() * EPS))
    for key, errs in ulps.items():
        assert _worst(f"{key} vs mpmath, ulp of its largest entry", errs) <= 8.0
    errs = []
    for mag in mags:
        n = rng.normal(size=3)
        phi = _t(n / np.linalg.norm(n) * mag)
        errs.append(np.abs(_m(k3.right_jacobian(phi)) @ _m(k3.right_jacobian_inverse(phi))
                           - np.eye(3)).max())
    assert _worst("|Jr Jr^-1 - I|", errs) <= 1e-14


def _d1(f, x, d, h=H1):
    """d/ds f(x + s d) at 0: central differences at h and h/2, Richardson-extrapolated
    (truncation O(h^4), round-off ~eps/h)."""
    def central(k):
        return (f(x + k * d) - f(x - k * d)) / (2 * k)
    return (4 * central(h / 2) - central(h)) / 3


def _d2(f, x, d, h=H2):
    """d2/ds2 f(x + s d) at 0: second differences at h and h/2, Richardson-extrapolated
    (truncation O(h^4), round-off ~eps/h^2)."""
    f0 = f(x)

    def second(k):
        return (f(x + k * d) - 2 * f0 + f(x - k * d)) / k**2
    return (4 * second(h / 2) - second(h)) / 3


def _rel(got, ref):
    return np.abs(np.asarray(got) - ref).max() / max(np.abs(ref).max(), 1e-300)


def test_rotation_tangents_and_curvature_are_finite_differences(rng):
    def rmat(p):
        return _m(k3.rotation(_t(p)))

    e1, e2 = [], []
    for mag in PHI_MAGNITUDES[:-1] + list(rng.uniform(0.0, 3.1, 60)):
        n = rng.normal(size=3)
        phi = n / np.linalg.norm(n) * mag
        phid = rng.normal(size=3)
        tangents = k3.rotation_tangents(_t(phi))
        for i in range(3):
            e1.append(_rel(_m(tangents[i]), _d1(rmat, phi, np.eye(3)[i])))
        e1.append(_rel(sum(phid[i] * _m(tangents[i]) for i in range(3)), _d1(rmat, phi, phid)))
        # dR/dt = R hat(Omega), Omega = Jr phid
        omega = np.array(k3.angular_velocity(_t(phi), _t(phid)))
        e1.append(_rel(rmat(phi) @ _m(hat(_t(omega))), _d1(rmat, phi, phid)))
        e2.append(_rel(_m(k3.rotation_curvature(_t(phi), _t(phid))), _d2(rmat, phi, phid)))
    assert _worst("dR/dphi vs differences", e1) <= TOL1
    assert _worst("d2R vs differences", e2) <= TOL2


# ---------------------------------------------------------------------------- stretch


@pytest.mark.parametrize("lmax", [10.0, 20.0])
def test_stretch_is_unimodular_and_positive_definite(rng, lmax):
    """Entries up to lmax, cond U up to lmax^3 (1e3, 8e3).  The round-off floor of det U is
    eps/2 U11 det B (rounding U11 alone), ~1e-13 at entries 10 and ~1e-12 at 20: held to
    1e-13 at 10, and to 4 eps times the condition number of det (see _det_condition)."""
    dets, scaled, conds, recon = [], [], [], []
    for _ in range(300):
        target, u = _spd_unimodular(rng, lmax)
        s = _m(k3.stretch(u))
        assert k3.stretch_admissible(u)
        assert (s == s.T).all()
        assert np.linalg.eigvalsh(s).min() > 0.0
        conds.append(np.linalg.cond(s))
        p = k3.matrix_of(_t(_rotvec(rng, 1e-3, math.pi)), u)
        for m in (s, p):
            d = abs(_exact_det(m))
            dets.append(d)
            scaled.append(d / (EPS * _det_condition(_m(m))))
        recon.append(abs(s[0, 0] - target[0, 0]) / (EPS * _det_condition(s) * abs(target[0, 0])))
    print(f"\ncond U up to {max(conds):.1e}, entries up to {lmax}")
    worst = _worst("|det U - 1|, |det P - 1| (exact)", dets)
    assert lmax > 10.0 or worst <= 1e-13
    assert _worst("|det - 1| in eps cond(det)", scaled) <= 4.0
    assert _worst("U11 vs the sampled U, in eps cond(det)", recon) <= 4.0


def test_stretch_on_its_whole_domain(rng):
    """Sampled in u: B positive definite, |b| up to 10, cond B up to 1e4."""
    dets, n = [], 0
    while n < 300:
        u = (rng.uniform(-10, 10), rng.uniform(-10, 10), math.exp(rng.uniform(-3, 2.3)),
             rng.uniform(-1, 1), math.exp(rng.uniform(-3, 2.3)))
        u = (u[0], u[1], u[2], u[3] * math.sqrt(u[2] * u[4]) * (1 - 10 ** rng.uniform(-4, 0)),
             u[4])
        assert k3.stretch_admissible(u)
        s = _m(k3.stretch(u))
        if np.linalg.cond(s[1:, 1:]) > 1e4:
            continue
        n += 1
        assert np.linalg.eigvalsh(s).min() > 0.0
        dets.append(abs(_exact_det(s)) / (EPS * _det_condition(s)))
    assert _worst("|det U - 1| in eps cond(det)", dets) <= 4.0


def test_stretch_domain():
    assert k3.stretch(k3.IDENTITY_STRETCH) == IDENTITY3
    assert k3.stretch_admissible((5.0, -3.0, 0.1, 0.9, 8.2))
    assert not k3.stretch_admissible((0.0, 0.0, -1.0, 0.0, -1.0))  # det B > 0, B < 0
    assert not k3.stretch_admissible((0.0, 0.0, 1.0, 1.0, 1.0))  # det B = 0
    assert not k3.stretch_admissible((0.0, 0.0, 0.0, 0.0, 1.0))
    assert not k3.stretch_admissible((0.0, 0.0, math.nan, 0.0, 1.0))


def _random_point(rng, lmax=8.0):
    phi = _rotvec(rng, 1e-3, 3.1)
    _, u = _spd_unimodular(rng, lmax)
    return phi, np.array(u)


def test_stretch_derivatives_are_finite_differences(rng):
    def umat(x):
        return _m(k3.stretch(_t(x)))

    e1, e2 = [], []
    for _ in range(100):
        _, u = _random_point(rng)
        ud = rng.normal(size=5)
        tangents = k3.stretch_tangents(_t(u))
        for k in range(5):
            e1.append(_rel(_m(tangents[k]), _d1(umat, u, np.eye(5)[k])))
        e1.append(_rel(_m(k3.stretch_rate(_t(u), _t(ud))), _d1(umat, u, ud)))
        e2.append(_rel(_m(k3.stretch_curvature(_t(u), _t(ud))), _d2(umat, u, ud)))
    assert _worst("dU vs differences", e1) <= TOL1
    assert _worst("d2U vs differences", e2) <= TOL2


# ---------------------------------------------------------------- deformation gradient


def _pmat(q):
    return _m(k3.matrix_of(_t(q[:3]), _t(q[3:])))


def test_deformation_gradient_derivatives_are_finite_differences(rng):
    e1, e2, eb = [], [], []
    special = [0.0, 1e-9, 2.0, 3.1]
    for i in range(120):
        phi, u = _random_point(rng)
        if i < len(special):
            phi = phi / np.linalg.norm(phi) * special[i]
        q = np.concatenate([phi, u])
        qd = rng.normal(size=8)
        args = (_t(phi), _t(u), _t(qd[:3]), _t(qd[3:]))
        tangents = k3.tangents(_t(phi), _t(u))
        for k in range(8):
            e1.append(_rel(_m(tangents[k]), _d1(_pmat, q, np.eye(8)[k])))
        e1.append(_rel(_m(k3.rate(*args)), _d1(_pmat, q, qd)))
        e2.append(_rel(_m(k3.quadratic_acceleration(*args)), _d2(_pmat, q, qd)))
        # the body-frame versions are R^T times the lab ones
        r = _m(k3.rotation(_t(phi)))
        body = k3.body_tangents(_t(phi), _t(u))
        for k in range(8):
            eb.append(_rel(r @ _m(body[k]), _m(tangents[k])))
        eb.append(_rel(r @ _m(k3.body_rate(*args)), _m(k3.rate(*args))))
        eb.append(_rel(r @ _m(k3.body_quadratic_acceleration(*args)),
                       _m(k3.quadratic_acceleration(*args))))
    assert _worst("dP vs differences", e1) <= TOL1
    assert _worst("d2P vs differences", e2) <= TOL2
    assert _worst("R body == lab", eb) <= 1e-15


def test_rigid_body_is_the_first_three_coordinates_at_u_identity(rng):
    for _ in range(20):
        phi = _t(_rotvec(rng, 1e-6, 3.1))
        phid = _t(rng.normal(size=3))
        lab = k3.tangents(phi, k3.IDENTITY_STRETCH)[:3]
        for a, b in zip(lab, k3.rotation_tangents(phi), strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)
        np.testing.assert_allclose(
            k3.quadratic_acceleration(phi, k3.IDENTITY_STRETCH, phid, (0.0,) * 5),
            k3.rotation_curvature(phi, phid), rtol=0, atol=1e-14)
        assert k3.matrix_of(phi, k3.IDENTITY_STRETCH) == k3.rotation(phi)


# ---------------------------------------------------------------------- inverse chart


def test_coordinates_of_inverts_matrix_of(rng):
    ephi, eu = [], []
    mags = [0.0, 1e-12, 1e-6, 1.0, 2.0, 3.0, math.pi - 1e-2, math.pi - 1e-5, math.pi - 1e-8]
    for i in range(300):
        _, u = _spd_unimodular(rng)
        n = rng.normal(size=3)
        mag = mags[i] if i < len(mags) else (rng.uniform(0.0, math.pi) if i % 2
                                             else math.pi - 10 ** rng.uniform(-8, -1))
        phi = n / np.linalg.norm(n) * mag
        p = k3.matrix_of(_t(phi), _t(u))
        phi2, u2 = k3.coordinates_of(p)
        ephi.append(np.abs(np.array(phi2) - phi).max())
        eu.append(np.abs(np.array(u2) - u).max())
    assert _worst("phi from P", ephi) <= 1e-12
    assert _worst("u from P (entries up to 20)", eu) <= 1e-12


def test_coordinates_of_at_a_half_turn(rng):
    errs = []
    for _ in range(50):
        n = rng.normal(size=3)
        phi = n / np.linalg.norm(n) * math.pi
        _, u = _spd_unimodular(rng, 5.0)
        phi2, u2 = k3.coordinates_of(k3.matrix_of(_t(phi), u))
        assert abs(np.linalg.norm(phi2) - math.pi) <= 1e-14
        errs.append(min(np.abs(np.array(phi2) - phi).max(), np.abs(np.array(phi2) + phi).max()))
        np.testing.assert_allclose(u2, u, rtol=0, atol=1e-12)
    assert _worst("phi at |phi| = pi, up to its sign", errs) <= 1e-12


def test_coordinates_of_rejects_det_not_positive():
    p = k3.matrix_of((0.3, -1.2, 0.5), (0.4, 0.1, 2.0, -0.3, 0.7))
    for bad in [tuple(-x for x in p), (0.0,) * 9, (math.nan,) * 9]:
        phi, u = k3.coordinates_of(bad)
        assert np.isnan(phi).all() and np.isnan(u).all()


def test_polar_decomposition(rng):
    r, s = k3.polar_decomposition(_t(np.diag([1.0, 1.0, -1.0])))
    assert np.isnan(r).all() and np.isnan(s).all()  # not the improper orthogonal factor
    for _ in range(50):
        a = rng.normal(size=(3, 3))
        if np.linalg.det(a) < 0:
            a[0] *= -1
        r, s = k3.polar_decomposition(_t(a))
        r, s = _m(r), _m(s)
        assert _exact_gram_defect(r) <= 4 * EPS and abs(_exact_det(r)) <= 4 * EPS
        assert (s == s.T).all() and np.linalg.eigvalsh(s).min() > 0
        np.testing.assert_allclose(r @ s, a, atol=20 * EPS * np.linalg.cond(a))


def test_coordinate_rates_of_inverts_rate(rng):
    errs, errs_cond = [], []
    for i in range(300):
        phi, u = _random_point(rng, 20.0)
        if i < 3:
            phi = phi / np.linalg.norm(phi) * (0.0, 2.0, math.pi)[i]
        phid, ud = rng.normal(size=3), rng.normal(size=5)
        pd = k3.rate(_t(phi), _t(u), _t(phid), _t(ud))
        phid2, ud2 = k3.coordinate_rates_of(_t(phi), _t(u), pd)
        err = max(np.abs(np.array(phid2) - phid).max(), np.abs(np.array(ud2) - ud).max())
        errs.append(err / max(np.abs(phid).max(), np.abs(ud).max()))
        errs_cond.append(errs[-1] / (EPS * np.linalg.cond(_m(k3.stretch(_t(u))))))
    _worst("rates from dP/dt, in eps cond U", errs_cond)
    assert _worst("rates from dP/dt, relative to |qd|", errs) <= 1e-12


def _embed(a2):
    return np.array([[a2[0], a2[1], 0.0], [a2[2], a2[3], 0.0], [0.0, 0.0, 0.0]])


def _upper(a):
    return _m(a)[:2, :2].ravel()


def test_the_plane_model_is_a_special_case(rng):
    errs = []
    for _ in range(200):
        th, ka, ch = rng.uniform(-math.pi, math.pi), rng.uniform(-3, 3), math.exp(rng.normal())
        thd, kad, chd = rng.normal(size=3)
        phi, u = (0.0, 0.0, th), (ka, 0.0, ch, 0.0, 1.0)
        phid, ud = (0.0, 0.0, thd), (kad, 0.0, chd, 0.0, 0.0)
        p3 = _m(k3.matrix_of(phi, u))
        assert p3[2].tolist() == [0.0, 0.0, 1.0] and p3[:2, 2].tolist() == [0.0, 0.0]
        r2 = rot(th)
        u2 = k2.stretch(ka, ch)
        scale = np.abs(p3).max()
        cases = [
            (_upper(p3), k2.matrix_of(th, ka, ch)),
            # tangents of (theta, kappa, chi) = (phi3, U12, U22): lab and body frames
            (_upper(k3.tangents(phi, u)[2]), mm2(r2, mm2(ROT90, u2))),
            (_upper(k3.tangents(phi, u)[3]), mm2(r2, k2.stretch_dka(ka, ch))),
            (_upper(k3.tangents(phi, u)[5]), mm2(r2, k2.stretch_dch(ka, ch))),
            (_upper(k3.body_tangents(phi, u)[2]), mm2(ROT90, u2)),
            (_upper(k3.body_tangents(phi, u)[3]), k2.stretch_dka(ka, ch)),
            (_upper(k3.body_tangents(phi, u)[5]), k2.stretch_dch(ka, ch)),
            (_upper(k3.stretch(u)), u2),
            (_upper(k3.stretch_rate(u, ud)), k2.stretch_rate(ka, ch, kad, chd)),
            # kinematics.quadratic_acceleration is body-frame: W with R W the lab one
            (_upper(k3.body_quadratic_acceleration(phi, u, phid, ud)),
             k2.quadratic_acceleration(ka, ch, thd, kad, chd)),
            (_upper(k3.quadratic_acceleration(phi, u, phid, ud)),
             mm2(r2, k2.quadratic_acceleration(ka, ch, thd, kad, chd))),
        ]
        for got, ref in cases:
            errs.append(np.abs(got - np.array(ref)).max() / max(scale, np.abs(ref).max()))
        # the inverse chart, too
        phi3, u3 = k3.coordinates_of(k3.matrix_of(phi, u))
        th2, ka2, ch2 = k2.coordinates_of(k2.matrix_of(th, ka, ch))
        errs.append(np.abs(np.array(phi3) - (0.0, 0.0, th2)).max() / math.pi)
        errs.append(np.abs(np.array(u3) - (ka2, 0.0, ch2, 0.0, 1.0)).max() / scale)
        pd3 = k3.rate(phi, u, phid, ud)
        phid3, ud3 = k3.coordinate_rates_of(phi, u, pd3)
        # kinematics.coordinate_rates_of takes the lab-frame dP/dt, as kinematics3's does
        thd2, kad2, chd2 = k2.coordinate_rates_of(th, ka, ch, tuple(_upper(pd3)))
        pscale = np.abs(pd3).max()
        errs.append(np.abs(np.array(phid3) - (0.0, 0.0, thd2)).max() / pscale)
        errs.append(np.abs(np.array(ud3) - (kad2, 0.0, chd2, 0.0, 0.0)).max() / pscale)
    assert _worst("plane vs 3-D, relative to the matrices' size", errs) <= 1e-14


SYMMETRIC = [2, 3, 5, 7]  # phi3, U12, U22, U33: even under x3 -> -x3
ANTISYMMETRIC = [0, 1, 4, 6]  # phi1, phi2, U13, U23: odd
IN_PLANE = [0, 1, 3, 4, 8]  # entries of a block-diagonal matrix [[2x2, 0], [0, 1x1]]
OUT_OF_PLANE = [2, 5, 6, 7]


def test_the_plane_of_symmetry_is_invariant(rng):
    for _ in range(100):
        th, ka, ch, c = (rng.uniform(-math.pi, math.pi), rng.uniform(-3, 3),
                         math.exp(rng.normal()), math.exp(rng.normal()))
        thd, kad, chd, cd = rng.normal(size=4)
        phi, u = (0.0, 0.0, th), (ka, 0.0, ch, 0.0, c)
        phid, ud = (0.0, 0.0, thd), (kad, 0.0, chd, 0.0, cd)
        for a in [k3.matrix_of(phi, u), k3.rate(phi, u, phid, ud),
                  k3.quadratic_acceleration(phi, u, phid, ud),
                  k3.body_quadratic_acceleration(phi, u, phid, ud)]:
            assert [a[i] for i in OUT_OF_PLANE] == [0.0] * 4
        tangents = k3.tangents(phi, u)
        for i in SYMMETRIC:
            assert [tangents[i][k] for k in OUT_OF_PLANE] == [0.0] * 4
        for i in ANTISYMMETRIC:
            assert [tangents[i][k] for k in IN_PLANE] == [0.0] * 5
        # so the mass matrix sum_ij dP_i : dP_j E (E block diagonal) decouples exactly
        e = np.diag(rng.uniform(0.1, 1.0, 3))
        e[0, 1] = e[1, 0] = 0.05
        for i in SYMMETRIC:
            for j in ANTISYMMETRIC:
                assert np.sum(_m(tangents[i]) * (_m(tangents[j]) @ e)) == 0.0
