"""3x3 helpers of physics/model/linalg3.py against numpy, on random matrices.

Tolerances are relative to the operands' size: every product or sum of k terms is exact
to about k ulp of the largest term, so ``|got - numpy| <= 1e-14 |a| |b|`` (Frobenius
norms) for the bilinear ones; the inverse is held to ``1e-14 cond(a) |a^-1|`` (the
accuracy of any inverse, numpy's included).  Each test prints its worst error (pytest -s).
"""

from __future__ import annotations

import numpy as np
import pytest

from contractile_gym.physics.model import linalg3 as la

RTOL = 1e-14
N = 300


def _m(a):
    return np.array(a, dtype=float).reshape(3, 3)


def _t(a):
    return tuple(float(x) for x in np.ravel(a))


@pytest.fixture(scope="module")
def pairs():
    rng = np.random.default_rng(20240611)
    # entries of every scale: normal ones, times 10^[-3, 3] per matrix
    s = 10.0 ** rng.uniform(-3, 3, (N, 2, 1, 1))
    return rng.normal(size=(N, 2, 3, 3)) * s


def _worst(name, errs):
    worst = float(np.max(errs))
    print(f"\n{name}: worst relative error {worst:.2e}")
    return worst


@pytest.mark.parametrize("name, ref", [
    ("mm", lambda a, b: a @ b),
    ("mtm", lambda a, b: a.T @ b),
    ("mmt", lambda a, b: a @ b.T),
    ("add", lambda a, b: a + b),
    ("sub", lambda a, b: a - b),
])
def test_binary_matrix_operations_are_numpys(pairs, name, ref):
    fn = getattr(la, name)
    errs = []
    for a, b in pairs:
        got = _m(fn(_t(a), _t(b)))
        errs.append(np.abs(got - ref(a, b)).max() / (np.linalg.norm(a) * np.linalg.norm(b)
                                                    if name.startswith("m") else
                                                    np.linalg.norm(a) + np.linalg.norm(b)))
    assert _worst(name, errs) <= RTOL


def test_matrix_vector_products_scale_and_transpose_are_numpys(pairs):
    errs = []
    for a, b in pairs:
        v = b[0]
        scale_ab = np.linalg.norm(a) * np.linalg.norm(v)
        errs.append(np.abs(np.array(la.mv(_t(a), _t(v))) - a @ v).max() / scale_ab)
        errs.append(np.abs(np.array(la.mtv(_t(a), _t(v))) - a.T @ v).max() / scale_ab)
        errs.append(np.abs(_m(la.scale(_t(a), v[1])) - v[1] * a).max() / scale_ab)
        assert _m(la.transpose(_t(a))).tolist() == a.T.tolist()  # a permutation: exact
    assert _worst("mv, mtv, scale", errs) <= RTOL


def test_scalar_valued_functions_are_numpys(pairs):
    errs = []
    for a, b in pairs:
        na, nb = np.linalg.norm(a), np.linalg.norm(b)
        errs.append(abs(la.ddot(_t(a), _t(b)) - np.sum(a * b)) / (na * nb))
        errs.append(abs(la.trace(_t(a)) - np.trace(a)) / na)
        errs.append(abs(la.det(_t(a)) - np.linalg.det(a)) / na**3)
    assert _worst("ddot, trace, det", errs) <= RTOL


def test_inverse_and_cofactor_are_numpys(pairs):
    errs = []
    for a, _ in pairs:
        ref = np.linalg.inv(a)
        cond = np.linalg.cond(a)
        errs.append(np.abs(_m(la.inv(_t(a))) - ref).max() / (cond * np.linalg.norm(ref)))
        cof = np.linalg.det(a) * ref.T
        errs.append(np.abs(_m(la.cofactor(_t(a))) - cof).max()
                    / (cond * np.linalg.norm(a) ** 2))
    assert _worst("inv, cofactor", errs) <= RTOL


def test_symmetric_skew_and_deviatoric_parts(pairs):
    errs = []
    for a, _ in pairs:
        na = np.linalg.norm(a)
        s, k, d = _m(la.sym(_t(a))), _m(la.skew(_t(a))), _m(la.dev(_t(a)))
        assert (s == s.T).all() and (k == -k.T).all() and (np.diag(k) == 0.0).all()
        errs.append(np.abs(s - 0.5 * (a + a.T)).max() / na)
        errs.append(np.abs(k - 0.5 * (a - a.T)).max() / na)
        errs.append(np.abs(d - (a - np.trace(a) / 3.0 * np.eye(3))).max() / na)
        errs.append(abs(np.trace(d)) / na)
    assert _worst("sym, skew, dev", errs) <= RTOL


def test_hat_vee_cross_and_vector_helpers(pairs):
    errs = []
    for a, b in pairs:
        w, v = a[0], b[1]
        nwv = np.linalg.norm(w) * np.linalg.norm(v)
        h = la.hat(_t(w))
        assert (_m(h) == -_m(h).T).all()
        assert la.vee(h) == _t(w)  # exact inverse on skew matrices
        assert la.vee(_t(a)) == la.vee(la.skew(_t(a)))
        errs.append(np.abs(np.array(la.mv(h, _t(v))) - np.cross(w, v)).max() / nwv)
        errs.append(np.abs(np.array(la.cross(_t(w), _t(v))) - np.cross(w, v)).max() / nwv)
        errs.append(abs(la.dot(_t(w), _t(v)) - w @ v) / nwv)
        errs.append(np.abs(_m(la.outer(_t(w), _t(v))) - np.outer(w, v)).max() / nwv)
        errs.append(abs(la.norm(_t(w)) - np.linalg.norm(w)) / np.linalg.norm(w))
        errs.append(np.abs(np.array(la.vadd(_t(w), _t(v))) - (w + v)).max()
                    / (np.linalg.norm(w) + np.linalg.norm(v)))
        errs.append(np.abs(np.array(la.vsub(_t(w), _t(v))) - (w - v)).max()
                    / (np.linalg.norm(w) + np.linalg.norm(v)))
        errs.append(np.abs(np.array(la.vscale(_t(w), v[0])) - v[0] * w).max() / nwv)
    assert _worst("hat, vee, cross, dot, outer, norm, vadd, vsub, vscale", errs) <= RTOL


def test_constants():
    assert _m(la.IDENTITY3).tolist() == np.eye(3).tolist()
    assert la.ZERO3 == (0.0,) * 9 and la.ZERO_VECTOR3 == (0.0,) * 3
    a = _t(np.arange(9.0) + 1.0)
    assert la.mm(la.IDENTITY3, a) == a and la.mm(a, la.IDENTITY3) == a
