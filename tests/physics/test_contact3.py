"""Tests for contractile_gym.physics.model.contact3 (contact wrench of a 3-D sphere or box).

References are brute-force surface quadratures of the *tractions* (never of the moments):
at every node the distance d = (p0 + P r - o) . n and the velocity v = v0 + Pd r are formed,
the four tractions summed,

    q = ((alpha_r + beta_r) d^-nu_r - beta_a d^-nu_a) n - beta_d d^-nu_d (n . v) n
        - beta_f d^-nu_f (v - (n . v) n),

and f = sum w q, M = sum w q (x) r, D = -sum w (q_damp + q_fric) . v.

* sphere: Gauss-Legendre (16 nodes per interval) in u = 1 - cos(theta) about the reference
  direction nearest the support, on intervals cut geometrically toward the nearest point
  (each at most 1/4 of its distance from the pole of d^-k at u = -dmin / (R |a|)), times the
  trapezoidal rule in phi (16 points: exact for the trigonometric polynomials of degree <= 2
  that phi contributes);
* box: on each face a tensor Gauss-Legendre rule (16 x 16 per cell) on cells graded toward the
  face's nearest corner in both coordinates (each side at most 1/4 of the distance of its
  start from the singular line d = 0).

The size is the radius (sphere) or the longest edge (box).  Errors are measured relative to
the norm of the reference: |f - f_ref| / |f_ref|, Frobenius for M, |D - D_ref| / D_ref.

Conditioning, not quadrature, sets the floor: rounding p0 + P r - o (|p0| ~ 1) moves d by
~eps, and the integrals' sensitivity to d is ~ nu / dmin, so both sides carry ~ nu eps / dmin
relative (2e-12 at nu = 24, dmin = 7e-4).  Refining the references (cells 1/8 of their
distance, 24 nodes) changes them by <= 7e-13, the same noise (checked when this file was
written; not rerun here).

Measured worst cases when written (tolerances in brackets):
    wrench vs brute force, dmin / size = 1e-1 .. 1e-3, exponents (8, 4, 4, 4), (8, 6, 3, 6),
        (24, 12, 12, 24); max over f, M, D:
        sphere 4.7e-13 / 3.7e-13 / 1.6e-12, box 6.5e-14 / 4.1e-14 / 5.0e-13         [1e-9]
    same, velocity vanishing at the nearest point (rolling)            3.5e-12    [1e-9]
    conservative identity f.v0 + M:Pd = -dW/dt (6th-order difference)   5.0e-10    [1e-6]
    W vs brute force (the parts cancel to ~1/20)                       1.2e-12    [1e-10]
    plane special case: f_z and M's third row / M's third column       0 / 7.4e-16 [0 / 1e-14]
        difference of two depths vs the plane model (f, M, D)         3.4e-15 / 3.7e-15 /
                                                                       9.2e-15    [1e-11]
    rotation about the normal: f, M, D / W                             9.8e-14 / 9.8e-13
                                                                                  [1e-12 /
                                                                                   1e-10]
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.contact import contact_wrench
from contractile_gym.physics.model.contact3 import (
    SHAPE_BOX,
    SHAPE_SPHERE,
    ZERO_MOMENTS3,
    contact_moments3,
    contact_potential3,
    field_moments3,
    min_distance3,
    support_frame3,
    surface_moments3,
    wrench_from_moments3,
)

# (nu_r, nu_a, nu_d, nu_f): friction sharing damping's exponent; the paper's Fig. 5 set (the
# one run with all four fields); the steepest the parameters allow (exponents <= 24)
EXPONENTS = {"plain": (8, 4, 4, 4), "paper": (8, 6, 3, 6), "steep": (24, 12, 12, 24)}
DISTANCES = (1e-1, 1e-2, 1e-3)  # nearest point, relative to the size
SPHERE = (SHAPE_SPHERE, (0.7, 0.0, 0.0))
BOX = (SHAPE_BOX, (0.5, 0.35, 0.2))
RTOL_WRENCH = 1e-9
RTOL_POWER = 1e-6

GL_NODES = 16
GRADE = 0.25
N_PHI = 16


# --- configurations -------------------------------------------------------------------------

def _rotation(rng):
    """A random rotation matrix."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0.0:
        q[:, 0] = -q[:, 0]
    return q


def _about(axis, angle):
    """Rotation by ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def _unimodular(rng):
    """P = Q diag(s1, s2, 1 / (s1 s2)) Q' with random rotations Q, Q': det P = 1."""
    s1, s2 = rng.uniform(0.7, 1.4, 2)
    p = _rotation(rng) @ np.diag([s1, s2, 1.0 / (s1 * s2)]) @ _rotation(rng)
    return p


def _size(shape, size):
    return size[0] if shape == SHAPE_SPHERE else 2.0 * max(size)


def _place(rng, shape, size, pm, rel):
    """(normal, point, p0): a random support plane and a barycenter such that the nearest
    surface point is at rel * size from it."""
    n = rng.standard_normal(3)
    n /= np.linalg.norm(n)
    o = rng.uniform(-1.0, 1.0, 3)
    a = pm.T @ n
    if shape == SHAPE_SPHERE:
        reach = size[0] * np.linalg.norm(a)
    else:
        reach = float(np.abs(a) @ np.asarray(size))
    tang = rng.standard_normal(3)
    tang -= (tang @ n) * n
    p0 = o + (reach + rel * _size(shape, size)) * n + 0.3 * tang
    return n, o, p0


def _coefficients(exps, dmin, fields="all"):
    """(alpha_r, beta_r, beta_a, beta_d, beta_f), each field's traction O(1) at dmin."""
    nr, na, nd, nf = exps
    alpha_r = dmin**nr
    beta_r = 0.5 * dmin**nr
    beta_a = 0.2 * dmin**na
    beta_d = 0.8 * dmin**nd
    beta_f = 0.6 * dmin**nf
    if fields == "conservative":
        return (alpha_r, beta_r, beta_a, 0.0, 0.0)
    return (alpha_r, beta_r, beta_a, beta_d, beta_f)


def _tup(x):
    return tuple(float(v) for v in np.ravel(x))


def _case(seed, shape, size, rel, exps, fields="all"):
    rng = np.random.default_rng(seed)
    pm = _unimodular(rng)
    n, o, p0 = _place(rng, shape, size, pm, rel)
    v0 = rng.standard_normal(3)
    pd = rng.standard_normal((3, 3))
    dmin = rel * _size(shape, size)
    coef = _coefficients(exps, dmin, fields)
    return dict(shape=shape, size=size, n=n, o=o, p0=p0, pm=pm, v0=v0, pd=pd, exps=exps,
                coef=coef)


def _wrench(c):
    """contact3's (f, M (3x3), D, moments)."""
    moments = contact_moments3(c["shape"], c["size"], _tup(c["n"]), _tup(c["o"]),
                               _tup(c["p0"]), _tup(c["pm"]), c["exps"], c["coef"])
    f, mt, dis = wrench_from_moments3(c["coef"], _tup(c["n"]), moments, _tup(c["v0"]),
                                      _tup(c["pd"]))
    return np.array(f), np.array(mt).reshape(3, 3), dis, moments


def _potential(c, p0, pm):
    return contact_potential3(c["shape"], c["size"], _tup(c["n"]), _tup(c["o"]), _tup(p0),
                              _tup(pm), c["exps"], c["coef"])


# --- brute-force quadrature of the tractions --------------------------------------------------

_GX, _GW = np.polynomial.legendre.leggauss(GL_NODES)


def _graded(length, d0, g, ratio=GRADE):
    """Breakpoints of [0, length] for a distance d0 + g s: each interval at most ``ratio``
    times the distance of its start from the zero of d."""
    if g * length <= ratio * d0:
        return np.array([0.0, length])
    tau = d0 / g
    lam = math.log1p(ratio)
    count = math.ceil(math.log1p(length / tau) / lam)
    cuts = tau * np.expm1(lam * np.arange(count))
    return np.append(cuts, length)


def _gauss(breaks, gx=_GX, gw=_GW):
    """Gauss-Legendre nodes and weights on the intervals of ``breaks``."""
    lo = breaks[:-1, None]
    h = np.diff(breaks)[:, None]
    return (lo + 0.5 * h * (gx + 1.0)).ravel(), (0.5 * h * gw).ravel()


def _sphere_nodes(radius, a, ratio=GRADE, gx=_GX, gw=_GW, n_phi=N_PHI, dmin=None):
    """Nodes r (N, 3) and weights on the sphere |r| = radius, graded toward -a."""
    na = np.linalg.norm(a)
    e = -a / na
    f1 = np.cross(e, [1.0, 0.0, 0.0] if abs(e[0]) < 0.9 else [0.0, 1.0, 0.0])
    f1 /= np.linalg.norm(f1)
    f2 = np.cross(e, f1)
    rho = radius * na
    u, wu = _gauss(_graded(2.0, dmin, rho, ratio), gx, gw)
    phi = 2.0 * np.pi * np.arange(n_phi) / n_phi
    c = 1.0 - u
    s = np.sqrt(np.maximum(u * (2.0 - u), 0.0))
    dirs = (c[:, None, None] * e
            + s[:, None, None] * (np.cos(phi)[None, :, None] * f1
                                  + np.sin(phi)[None, :, None] * f2))
    r = radius * dirs.reshape(-1, 3)
    w = np.repeat(radius * radius * wu * (2.0 * np.pi / n_phi), n_phi)
    return r, w


def _box_nodes(size, dc, a, ratio=GRADE, gx=_GX, gw=_GW):
    """Nodes and weights on the surface of the box, each face graded toward its nearest
    corner in both coordinates."""
    h = np.asarray(size, dtype=float)
    rs, ws = [], []
    for ax in range(3):
        iu, iv = [i for i in range(3) if i != ax]
        for sign in (-1.0, 1.0):
            rn = sign * h[ax]
            su = 1.0 if a[iu] >= 0.0 else -1.0  # d grows along su from the corner
            sv = 1.0 if a[iv] >= 0.0 else -1.0
            d0 = dc + a[ax] * rn - abs(a[iu]) * h[iu] - abs(a[iv]) * h[iv]
            s, wsu = _gauss(_graded(2.0 * h[iu], d0, abs(a[iu]), ratio), gx, gw)
            t, wtv = _gauss(_graded(2.0 * h[iv], d0, abs(a[iv]), ratio), gx, gw)
            r = np.empty((s.size, t.size, 3))
            r[:, :, ax] = rn
            r[:, :, iu] = (-su * h[iu] + su * s)[:, None]
            r[:, :, iv] = (-sv * h[iv] + sv * t)[None, :]
            rs.append(r.reshape(-1, 3))
            ws.append(np.outer(wsu, wtv).ravel())
    return np.concatenate(rs), np.concatenate(ws)


def _nodes(c, **kw):
    dc = float((c["p0"] - c["o"]) @ c["n"])
    a = c["pm"].T @ c["n"]
    if c["shape"] == SHAPE_SPHERE:
        dmin = dc - c["size"][0] * np.linalg.norm(a)
        return _sphere_nodes(c["size"][0], a, dmin=dmin, **kw)
    return _box_nodes(c["size"], dc, a, **kw)


def _reference(c, **kw):
    """Brute-force (f, M, D) from the tractions at quadrature nodes."""
    r, w = _nodes(c, **kw)
    n = c["n"]
    x = c["p0"] + r @ c["pm"].T
    d = (x - c["o"]) @ n
    assert d.min() > 0.0
    v = c["v0"] + r @ c["pd"].T
    nr, na, nd, nf = c["exps"]
    alpha_r, beta_r, beta_a, beta_d, beta_f = c["coef"]
    vn = v @ n
    q_cons = ((alpha_r + beta_r) * d**-nr - beta_a * d**-na)[:, None] * n
    q_damp = (-beta_d * d**-nd * vn)[:, None] * n
    q_fric = (-beta_f * d**-nf)[:, None] * (v - vn[:, None] * n)
    q = q_cons + q_damp + q_fric
    f = w @ q
    mt = (q * w[:, None]).T @ r
    dis = -w @ np.einsum("ij,ij->i", q_damp + q_fric, v)
    return f, mt, dis


def _rel(got, ref):
    return float(np.linalg.norm(np.asarray(got) - ref) / np.linalg.norm(ref))


def _wrench_errors(c):
    f, mt, dis, _ = _wrench(c)
    f_ref, mt_ref, dis_ref = _reference(c)
    return _rel(f, f_ref), _rel(mt, mt_ref), abs(dis - dis_ref) / dis_ref


# --- the wrench against brute force -------------------------------------------------------------

@pytest.mark.parametrize("exps", list(EXPONENTS.values()), ids=list(EXPONENTS))
@pytest.mark.parametrize("rel", DISTANCES)
@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_wrench_matches_brute_force(body, rel, exps):
    """f, M and D of all four fields against surface quadrature of the tractions: random P
    with det P = 1, random v0, Pd and support plane; relative 1e-9."""
    shape, size = body
    worst = 0.0
    for seed in range(2):
        c = _case(1000 * seed + int(-math.log10(rel)), shape, size, rel, exps)
        assert abs(np.linalg.det(c["pm"]) - 1.0) < 1e-13
        assert min_distance3(shape, size, *support_frame3(
            _tup(c["n"]), _tup(c["o"]), _tup(c["p0"]), _tup(c["pm"]))) == pytest.approx(
            rel * _size(shape, size), rel=1e-9, abs=0.0)
        ef, em, ed = _wrench_errors(c)
        worst = max(worst, ef, em, ed)
    assert worst < RTOL_WRENCH


@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_wrench_when_velocity_vanishes_at_the_nearest_point(body):
    """Rolling without slip at the nearest point (v(r*) = 0): the dissipation's moment terms
    nearly cancel; it stays positive and matches brute force."""
    shape, size = body
    for rel in DISTANCES:
        c = _case(7, shape, size, rel, EXPONENTS["plain"])
        dc = float((c["p0"] - c["o"]) @ c["n"])
        a = c["pm"].T @ c["n"]
        if shape == SHAPE_SPHERE:
            rstar = -size[0] * a / np.linalg.norm(a)
        else:
            rstar = -np.sign(a) * np.asarray(size)
        assert dc + a @ rstar == pytest.approx(rel * _size(shape, size), rel=1e-9, abs=0.0)
        c["v0"] = -c["pd"] @ rstar
        ef, em, ed = _wrench_errors(c)
        assert _wrench(c)[2] > 0.0
        assert max(ef, em, ed) < RTOL_WRENCH


# --- energy: the conservative part is the rate of W; the dissipation is >= 0 ----------------------

@pytest.mark.parametrize("exps", list(EXPONENTS.values()), ids=list(EXPONENTS))
@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_conservative_power_is_minus_dW_dt(body, exps):
    """Repulsion + adhesion: f . v0 + M : Pd = -dW/dt, dW/dt by a 6th-order central difference
    of contact_potential3 along (v0, Pd) (step: 3e-3 dmin per bound on |dd/dt|; what is left
    is mostly the rounding of W, whose sensitivity to dc is ~ nu dc / dmin); relative 1e-6."""
    shape, size = body
    for rel in DISTANCES:
        c = _case(11 + int(-math.log10(rel)), shape, size, rel, exps, fields="conservative")
        f, mt, dis, _ = _wrench(c)
        assert dis == 0.0
        power = f @ c["v0"] + np.sum(mt * c["pd"])
        n = c["n"]
        reach = np.linalg.norm(size)
        rate = abs(n @ c["v0"]) + np.linalg.norm(c["pd"].T @ n) * reach  # >= max |dd/dt|
        h = 3e-3 * rel * _size(shape, size) / rate

        def w_at(t, c=c):
            return _potential(c, c["p0"] + t * c["v0"], c["pm"] + t * c["pd"])

        dw = (45.0 * (w_at(h) - w_at(-h)) - 9.0 * (w_at(2 * h) - w_at(-2 * h))
              + (w_at(3 * h) - w_at(-3 * h))) / (60.0 * h)
        assert abs(power + dw) <= RTOL_POWER * abs(power)


def test_dissipation_nonnegative_over_random_states():
    """D >= 0 for random states of both shapes, every exponent set, all fields on."""
    for seed in range(60):
        rng = np.random.default_rng(500 + seed)
        shape, size = (SPHERE, BOX)[seed % 2]
        rel = 10.0 ** rng.uniform(-3.0, 0.0)
        exps = list(EXPONENTS.values())[seed % 3]
        c = _case(500 + seed, shape, size, rel, exps)
        c["v0"] = rng.standard_normal(3) * 10.0 ** rng.uniform(-3, 3)
        assert _wrench(c)[2] >= 0.0


@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_no_dissipation_for_tangential_rigid_motion_without_friction(body):
    """Damping on, friction off: a rigid translation along the support and a rigid rotation
    about the normal dissipate nothing (to round-off)."""
    shape, size = body
    for seed in range(4):
        rng = np.random.default_rng(40 + seed)
        c = _case(40 + seed, shape, size, 1e-2, EXPONENTS["paper"])
        c["coef"] = c["coef"][:4] + (0.0,)
        n = c["n"]
        v = rng.standard_normal(3)
        c["v0"] = v - (v @ n) * n
        c["pd"] = np.zeros((3, 3))
        _, _, dis, moments = _wrench(c)
        scale = c["coef"][3] * moments[3][0] * (c["v0"] @ c["v0"])
        assert 0.0 <= dis <= 1e-28 * scale
        # rotation about an axis along n: v = omega n x (P r) + v0 (v0 tangential)
        omega = rng.standard_normal()
        nx = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
        c["pd"] = omega * nx @ c["pm"]
        _, _, dis, moments = _wrench(c)
        scale = c["coef"][3] * moments[3][0] * (np.sum(c["pd"] ** 2) * np.sum(size) ** 2
                                                + c["v0"] @ c["v0"])
        assert 0.0 <= dis <= 1e-28 * scale


@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_friction_opposes_slip_and_damping_opposes_approach(body):
    """Translating body (Pd = 0): the friction force is -beta_f I0 v_t (antiparallel to the
    tangential slip), the damping force -beta_d I0 (n . v0) n (against the normal velocity)."""
    shape, size = body
    for seed in range(4):
        rng = np.random.default_rng(70 + seed)
        c = _case(70 + seed, shape, size, 1e-2, EXPONENTS["paper"])
        n = c["n"]
        c["pd"] = np.zeros((3, 3))
        c["v0"] = rng.standard_normal(3)
        vt = c["v0"] - (c["v0"] @ n) * n
        f, _, _, moments = _wrench(c)
        coef = c["coef"]

        def without(i, c=c, n=n, moments=moments):
            k = list(c["coef"])
            k[i] = 0.0
            return np.array(wrench_from_moments3(tuple(k), _tup(n), moments, _tup(c["v0"]),
                                                 _tup(c["pd"]))[0])

        f_fric = f - without(4)
        assert f_fric @ vt < 0.0
        assert np.linalg.norm(np.cross(f_fric, vt)) <= 1e-14 * np.linalg.norm(f_fric) * \
            np.linalg.norm(vt)
        assert abs(f_fric @ n) <= 1e-14 * np.linalg.norm(f_fric)
        assert _rel(f_fric, -coef[4] * moments[4][0] * vt) < 1e-13
        f_damp = f - without(3)
        assert (f_damp @ n) * (c["v0"] @ n) < 0.0
        assert np.linalg.norm(f_damp - (f_damp @ n) * n) <= 1e-14 * np.linalg.norm(f_damp)
        for sign in (1.0, -1.0):  # approaching and receding along n
            c2 = dict(c, v0=sign * 0.5 * n)
            f2, _, dis, _ = _wrench(c2)
            c3 = dict(c2, coef=coef[:3] + (0.0, coef[4]))
            f3 = _wrench(c3)[0]
            assert ((f2 - f3) @ n) * sign < 0.0
            assert dis > 0.0


# --- symmetry: the plane as a special case, rotations about the normal ---------------------------

def _plane_wrench(h2, n2, o2, p02, pm2, v02, pd2, exps, coef):
    """The plane model's (f, M, D) for the rectangle [-hx, hx] x [-hy, hy]."""
    prm = np.zeros(layout.NP)
    prm[layout.P_NX], prm[layout.P_NY] = n2
    prm[layout.P_OX], prm[layout.P_OY] = o2
    (prm[layout.P_ALPHA_R], prm[layout.P_BETA_R], prm[layout.P_BETA_A], prm[layout.P_BETA_D],
     prm[layout.P_BETA_F]) = coef
    iprm = np.zeros(layout.NI, dtype=np.int64)
    iprm[layout.I_SHAPE] = layout.SHAPE_POLYGON
    iprm[layout.I_NVERT] = 4
    iprm[layout.I_NU_R], iprm[layout.I_NU_A], iprm[layout.I_NU_D], iprm[layout.I_NU_F] = exps
    verts = np.zeros((layout.MAXV, 2))
    hx, hy = h2
    verts[:4] = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
    f, mt, dis, dmin = contact_wrench(prm, iprm, verts, _tup(p02), _tup(pm2), _tup(v02),
                                      _tup(pd2))
    assert dmin > 0.0
    return np.array(f), np.array(mt).reshape(2, 2), dis


@pytest.mark.parametrize("exps", list(EXPONENTS.values()), ids=list(EXPONENTS))
def test_box_in_plane_motion_reduces_to_the_plane_model(exps):
    """P = [[P2, 0], [0, 1]], v0, Pd and n in the (x, y) plane: the force has no z component
    and M's third row vanishes (exactly), its third column to round-off; the side faces are
    the plane model's rectangle times the depth 2 hz, so the difference of two depths is
    (2 dhz) times the plane wrench (f, M_xy block, D), whatever the end faces give."""
    rng = np.random.default_rng(3)
    hx, hy = 0.5, 0.35
    for rel in DISTANCES:
        th = rng.uniform(0, 2 * np.pi)
        s = rng.uniform(0.7, 1.4)
        k = rng.uniform(-0.5, 0.5)
        u2 = np.array([[(1 + k * k) / s, k], [k, s]])  # the plane chart, det 1
        p2 = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]) @ u2
        ang = rng.uniform(0, 2 * np.pi)
        n2 = np.array([math.cos(ang), math.sin(ang)])
        o2 = rng.uniform(-1, 1, 2)
        a2 = p2.T @ n2
        dmin = rel * 2.0 * hx
        p02 = o2 + (abs(a2[0]) * hx + abs(a2[1]) * hy + dmin) * n2 + 0.2 * np.array([-n2[1],
                                                                                     n2[0]])
        v02 = rng.standard_normal(2)
        pd2 = rng.standard_normal((2, 2))
        coef = _coefficients(exps, dmin)
        f2, m2, d2 = _plane_wrench((hx, hy), n2, o2, p02, p2, v02, pd2, exps, coef)
        out = []
        for hz in (0.25, 0.75):
            pm = np.eye(3)
            pm[:2, :2] = p2
            pd = np.zeros((3, 3))
            pd[:2, :2] = pd2
            c = dict(shape=SHAPE_BOX, size=(hx, hy, hz), n=np.append(n2, 0.0),
                     o=np.append(o2, 0.3), p0=np.append(p02, -0.1), pm=pm,
                     v0=np.append(v02, 0.0), pd=pd, exps=exps, coef=coef)
            f, mt, dis, _ = _wrench(c)
            scale = np.linalg.norm(mt)
            assert f[2] == 0.0 and np.all(mt[2, :] == 0.0)  # q_z = 0 term by term
            assert np.all(np.abs(mt[:, 2]) <= 1e-14 * scale)
            out.append((f, mt, dis))
        depth = 2.0 * (0.75 - 0.25)
        assert _rel((out[1][0] - out[0][0])[:2], depth * f2) < 1e-11
        assert _rel((out[1][1] - out[0][1])[:2, :2], depth * m2) < 1e-11
        assert abs((out[1][2] - out[0][2]) - depth * d2) < 1e-11 * depth * d2


@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_rotation_about_the_normal(body):
    """Rotating the whole configuration by R about n (p0 - o, P, v0, Pd -> R .): f -> R f,
    M -> R M, D and W unchanged.  A sphere's reference is symmetric, so for it also
    P -> R P R^T, Pd -> R Pd R^T gives M -> R M R^T; checked under a rigid motion
    (P a rotation, Pd = Omega P) and a deformed one."""
    shape, size = body
    for seed in range(3):
        rng = np.random.default_rng(90 + seed)
        c = _case(90 + seed, shape, size, 1e-2, EXPONENTS["plain"])
        if shape == SHAPE_SPHERE and seed == 0:  # rigid motion
            c["pm"] = _rotation(rng)
            om = rng.standard_normal(3)
            c["pd"] = np.array([[0, -om[2], om[1]], [om[2], 0, -om[0]], [-om[1], om[0], 0]]) \
                @ c["pm"]
            n = c["n"]
            c["p0"] = c["o"] + (size[0] + 1e-2 * size[0]) * n
        f, mt, dis, _ = _wrench(c)
        w = _potential(c, c["p0"], c["pm"])
        rot = _about(c["n"], rng.uniform(0.3, 6.0))
        turned = dict(c, p0=c["o"] + rot @ (c["p0"] - c["o"]), pm=rot @ c["pm"],
                      v0=rot @ c["v0"], pd=rot @ c["pd"])
        f1, mt1, dis1, _ = _wrench(turned)
        assert _rel(f1, rot @ f) < 1e-12
        assert _rel(mt1, rot @ mt) < 1e-12
        assert dis1 == pytest.approx(dis, rel=1e-12, abs=0.0)
        # W's repulsive and attractive parts cancel to ~1/20 here: a looser bound
        assert _potential(turned, turned["p0"], turned["pm"]) == pytest.approx(w, rel=1e-10,
                                                                               abs=0.0)
        if shape == SHAPE_SPHERE:
            spun = dict(turned, pm=turned["pm"] @ rot.T, pd=turned["pd"] @ rot.T)
            f2, mt2, dis2, _ = _wrench(spun)
            assert _rel(f2, rot @ f) < 1e-12
            assert _rel(mt2, rot @ mt @ rot.T) < 1e-12
            assert dis2 == pytest.approx(dis, rel=1e-12, abs=0.0)


# --- field selection and the small pieces -------------------------------------------------------

@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_field_selection(body):
    """Absent fields give zeros; friction shares damping's moments when damping is on and the
    exponents match (the same numbers), and has its own otherwise."""
    shape, size = body
    c = _case(5, shape, size, 1e-2, EXPONENTS["plain"])
    dc, a = support_frame3(_tup(c["n"]), _tup(c["o"]), _tup(c["p0"]), _tup(c["pm"]))
    exps = (8, 4, 4, 4)

    def moments_of(k):
        return surface_moments3(shape, size, dc, a, k)

    m_rep, m_adh, m_damp, m_fric = field_moments3(shape, size, dc, a, exps,
                                                  (1.0, 0.0, 0.0, 0.0, 0.0))
    assert m_rep == moments_of(8)
    assert m_adh == m_damp == m_fric == ZERO_MOMENTS3
    m = field_moments3(shape, size, dc, a, exps, (1.0, 0.5, 0.2, 0.3, 0.4))
    assert m == (moments_of(8), moments_of(4), moments_of(4), moments_of(4))
    assert m[3] == m[2]
    # damping off: friction's own moments, of its exponent
    m = field_moments3(shape, size, dc, a, exps, (1.0, 0.0, 0.0, 0.0, 0.4))
    assert m[1] == m[2] == ZERO_MOMENTS3 and m[3] == moments_of(4)
    m = field_moments3(shape, size, dc, a, (8, 6, 3, 5), (1.0, 0.0, 0.2, 0.3, 0.4))
    assert m == (moments_of(8), moments_of(6), moments_of(3), moments_of(5))
    # the wrench of a field with a zero coefficient is not there
    full = contact_moments3(shape, size, _tup(c["n"]), _tup(c["o"]), _tup(c["p0"]),
                            _tup(c["pm"]), exps, (1.0, 0.0, 0.0, 0.0, 0.0))
    f, mt, dis = wrench_from_moments3((1.0, 0.0, 0.0, 0.0, 0.0), _tup(c["n"]), full,
                                      _tup(c["v0"]), _tup(c["pd"]))
    assert dis == 0.0
    assert np.array(f) == pytest.approx(m_rep[0] * c["n"], rel=1e-15, abs=0.0)
    assert np.array(mt).reshape(3, 3) == pytest.approx(np.outer(c["n"], m_rep[1:4]),
                                                        rel=1e-15, abs=0.0)


@pytest.mark.parametrize("body", [SPHERE, BOX], ids=["sphere", "box"])
def test_touching_body(body):
    """dmin <= 0: all moments zeros (and dmin returned), the potential inf."""
    shape, size = body
    c = _case(6, shape, size, 1e-2, EXPONENTS["paper"])
    for shift in (-1.01e-2 * _size(shape, size), -0.3 * _size(shape, size)):
        p0 = c["p0"] + shift * c["n"]
        out = contact_moments3(shape, size, _tup(c["n"]), _tup(c["o"]), _tup(p0),
                               _tup(c["pm"]), c["exps"], c["coef"])
        assert out[0] <= 0.0
        assert out[1:] == (ZERO_MOMENTS3,) * 4
        assert math.isinf(_potential(c, p0, c["pm"]))


def test_support_frame3():
    """dc = (p0 - o) . n, a = P^T n (P row-major)."""
    rng = np.random.default_rng(8)
    pm = rng.standard_normal((3, 3))
    n = rng.standard_normal(3)
    n /= np.linalg.norm(n)
    o, p0 = rng.standard_normal((2, 3))
    dc, a = support_frame3(_tup(n), _tup(o), _tup(p0), _tup(pm))
    assert dc == pytest.approx((p0 - o) @ n, rel=1e-14, abs=0.0)
    assert _rel(a, pm.T @ n) < 1e-15


def test_potential_matches_brute_force():
    """W = int w(d) dA against the same quadratures (both shapes, adhesion on)."""
    for shape, size in (SPHERE, BOX):
        for rel in DISTANCES:
            c = _case(21, shape, size, rel, EXPONENTS["paper"], fields="conservative")
            r, wts = _nodes(c)
            d = (c["p0"] + r @ c["pm"].T - c["o"]) @ c["n"]
            nr, na = c["exps"][:2]
            alpha_r, beta_r, beta_a = c["coef"][:3]
            ref = wts @ ((alpha_r + beta_r) * d ** (1 - nr) / (nr - 1)
                         - beta_a * d ** (1 - na) / (na - 1))
            assert _potential(c, c["p0"], c["pm"]) == pytest.approx(ref, rel=1e-10, abs=0.0)
