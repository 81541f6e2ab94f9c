"""Tests for contractile_gym.physics.model.surface_integrals (d^-k moments over 3-D surfaces).

Error measure: per component, relative to the largest magnitude among the components of the same
order (I0; I1x..I1z; I2xx..I2zz), so components that vanish by symmetry are checked against
that scale.  The asserted bound is RTOL = 1e-10.

References, computed here in brute force:
* sphere near the support (dmin / R = 1e-2, 1e-4, 1e-6): Gauss-Legendre in cos(theta) about the
  nearest direction e, cut geometrically toward the nearest point (each interval <= 1/4 of its
  distance from the pole of the integrand, 24 nodes), times the trapezoidal rule in phi (exact
  for the trigonometric polynomials of degree <= 2 that phi contributes), with r built from an
  arbitrary frame (e, f1, f2) and the moments summed in Cartesian components;
* sphere at moderate distance (dmin / R = 0.3 .. 10): Gauss-Legendre in cos(theta) about the
  fixed z axis (400 nodes) times the trapezoidal rule in phi (800 points), d = dc + a . r --
  independent of e altogether;
* box: on each face, a tensor Gauss-Legendre rule (20 x 20 nodes per cell) cut geometrically
  toward the face's nearest corner in both coordinates (cells <= 1/4 of their distance from
  the singular line), r from the face's centred coordinates;
* far from the support (dmin / size = 1e3): a 30-digit mpmath Gauss-Legendre rule (the
  double-precision references above lose about eps * dc / size to the cancellation of I1).
The near-contact references resolve d / size = 1e-6 for every k tested (1 .. 24): finer
references (cells <= 0.12 of the distance, 30-32 nodes) agree with them to <= 1.2e-14.

Conditioning: the moments' sensitivity to dc is k dc / dmin, so rounding dc + a . r alone
would cost 2.4e-9 at k = 24, dmin / size = 1e-6.  Box inputs are therefore quantised (a on a
2^-40 grid, dmin on 2^-42, dyadic half-widths) so that every corner distance is exact in double
precision, whatever the evaluation order; sphere references use dmin = sphere_min_distance(...).

Measured worst cases (implementation vs these references, over the cases below):
    sphere, near (1e-2 .. 1e-6), k = 1 .. 24             <= 5e-15
    sphere, moderate: fixed-axis / aligned reference     <= 6e-14 / 9e-15  (the former: its
                                                            own rounding of dc + a . r)
    sphere, far (mpmath)                                 <= 2e-15
    box, Fig. 2 (a)-(c) at 1e-2 .. 1e-6                  <= 5e-15
    box, random orientations, cube and brick             <= 8e-15
    box, across the far switch (spread / d0 = 0.49, 0.51) <= 5e-15
    box, far (mpmath)                                    <= 1e-15
    box vs the edge_moments product (d along x only)     <= 8e-16 (d0 <= 1), 6e-14 (d0 = 100:
                                                            the product's own I1 cancellation)
"""

import functools
import itertools
import math

import mpmath as mp
import numpy as np
import pytest

from contractile_gym.physics.model.boundary_integrals import edge_moments
from contractile_gym.physics.model.surface_integrals import (
    box_min_distance,
    box_moments,
    sphere_min_distance,
    sphere_moments,
)

KS = [1, 2, 3, 5, 12, 24]
RTOL = 1e-10
ORDERS = (slice(0, 1), slice(1, 4), slice(4, 10))
PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))  # the I2 components, in tuple order


def _relerr(got, ref):
    """Per component error relative to the largest |component| of the same order in ref."""
    got = np.asarray(got, dtype=float)
    ref = np.asarray(ref, dtype=float)
    err = np.zeros(10)
    for sl in ORDERS:
        err[sl] = np.abs(got[sl] - ref[sl]) / np.max(np.abs(ref[sl]))
    return err


def _tensors(m):
    """(I0, I1 vector, I2 matrix) of a 10-tuple."""
    m = np.asarray(m, dtype=float)
    i2 = np.empty((3, 3))
    for c, (p, q) in enumerate(PAIRS):
        i2[p, q] = i2[q, p] = m[4 + c]
    return m[0], m[1:4], i2


def _tuple(i0, i1, i2):
    return np.array([i0, *i1, *(i2[p, q] for p, q in PAIRS)])


def _moments(x, y, z, f):
    """10-tuple of the weights f at the points (x, y, z): pairwise sums of contiguous arrays
    (a BLAS dot over 10^6 terms of this dynamic range would cost ~1e-12)."""
    fx, fy, fz = f * x, f * y, f * z
    return np.array([np.sum(f), np.sum(fx), np.sum(fy), np.sum(fz), np.sum(fx * x),
                     np.sum(fx * y), np.sum(fx * z), np.sum(fy * y), np.sum(fy * z),
                     np.sum(fz * z)])


@functools.cache
def _gauss(n):
    """n-point Gauss-Legendre rule on [-1, 1] (leggauss(400) costs about a second)."""
    return np.polynomial.legendre.leggauss(n)


def _graded(tau, length, ratio, nodes):
    """Gauss-Legendre nodes and weights on [0, length], cut geometrically toward 0 for a
    singularity at -tau (cells <= ratio times their distance from it); tau None: smooth."""
    x, w = _gauss(nodes)
    x = 0.5 * (x + 1.0)
    w = 0.5 * w
    if tau is None or length <= ratio * tau:
        br = np.array([0.0, length])
    else:
        big = math.log1p(length / tau)
        n = math.ceil(big / math.log1p(ratio))
        br = tau * np.expm1(np.arange(n + 1) * big / n)
        br[0], br[-1] = 0.0, length
    h = np.diff(br)
    return (br[:-1, None] + h[:, None] * x).ravel(), (h[:, None] * w).ravel()


def _frame(e):
    t = np.array([1.0, 0.0, 0.0]) if abs(e[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    f1 = np.cross(e, t)
    f1 /= np.linalg.norm(f1)
    return f1, np.cross(e, f1)


def _sphere_ref_aligned(radius, dc, a, k, ratio=0.25, nodes=24, nphi=8):
    """Surface quadrature about the nearest direction, graded toward the nearest point."""
    a = np.asarray(a, dtype=float)
    na = np.linalg.norm(a)
    rho = radius * na
    dmin = sphere_min_distance(radius, dc, *a)
    e = -a / na
    f1, f2 = _frame(e)
    u, wu = _graded(dmin / rho, 2.0, ratio, nodes)  # u = 1 - cos(theta)
    phi = 2.0 * np.pi * np.arange(nphi) / nphi
    c = (1.0 - u)[:, None, None]
    sn = np.sqrt(u * (2.0 - u))[:, None, None]
    r = radius * (c * e + sn * (np.cos(phi)[None, :, None] * f1 + np.sin(phi)[None, :, None] * f2))
    f = (radius * radius * 2.0 * np.pi / nphi * wu * (dmin + rho * u) ** -float(k))[:, None]
    f = np.broadcast_to(f, (u.size, nphi)).ravel()
    r = r.reshape(-1, 3)
    return _moments(*(np.ascontiguousarray(r[:, i]) for i in range(3)), f)


def _sphere_ref_fixed(radius, dc, a, k, n=400, nphi=800):
    """Surface quadrature about the z axis: Gauss-Legendre in cos(theta), trapezoid in phi."""
    x, wx = _gauss(n)
    phi = 2.0 * np.pi * np.arange(nphi) / nphi
    st = np.sqrt(1.0 - x * x)[:, None]
    px = (radius * st * np.cos(phi)[None, :]).ravel()
    py = (radius * st * np.sin(phi)[None, :]).ravel()
    pz = np.repeat(radius * x, nphi)
    d = dc + a[0] * px + a[1] * py + a[2] * pz
    f = np.repeat(radius * radius * wx * 2.0 * np.pi / nphi, nphi) * d ** -float(k)
    return _moments(px, py, pz, f)


def _box_ref(h, dc, a, k, ratio=0.25, nodes=20):
    """Per-face tensor Gauss-Legendre rule graded toward each face's nearest corner."""
    h = np.asarray(h, dtype=float)
    a = np.asarray(a, dtype=float)
    out = np.zeros(10)
    for n in range(3):
        u, v = (i for i in range(3) if i != n)
        gu, gv = abs(a[u]), abs(a[v])
        eu = 1.0 if a[u] >= 0.0 else -1.0
        ev = 1.0 if a[v] >= 0.0 else -1.0
        for rn in (-h[n], h[n]):
            d0 = (dc + a[n] * rn) - (gu * h[u] + gv * h[v])  # exact for the quantised inputs
            s, ws = _graded(d0 / gu if gu > 0 else None, 2.0 * h[u], ratio, nodes)
            t, wt = _graded(d0 / gv if gv > 0 else None, 2.0 * h[v], ratio, nodes)
            d = d0 + gu * s[:, None] + gv * t[None, :]
            f = (ws[:, None] * wt[None, :] * d ** -float(k)).ravel()
            pts = [None, None, None]
            pts[n] = np.full(f.size, rn)
            pts[u] = np.repeat(eu * (s - h[u]), t.size)
            pts[v] = np.tile(ev * (t - h[v]), s.size)
            out += _moments(*pts, f)
    return out


@functools.cache
def _mp_gauss(n):
    """n-point Gauss-Legendre nodes and weights at the working precision (Newton on P_n)."""
    nodes, weights = [], []
    for x0 in _gauss(n)[0]:
        t = mp.mpf(x0)
        for _ in range(4):
            p0, p1 = mp.mpf(1), t
            for j in range(2, n + 1):
                p0, p1 = p1, ((2 * j - 1) * t * p1 - (j - 1) * p0) / j
            dp = n * (t * p1 - p0) / (t * t - 1)
            t -= p1 / dp
        nodes.append(t)
        weights.append(2 / ((1 - t * t) * dp * dp))
    return nodes, weights


def _mp_accumulate(out, r, f):
    out[0] += f
    for c in range(3):
        out[1 + c] += f * r[c]
    for c, (p, q) in enumerate(PAIRS):
        out[4 + c] += f * r[p] * r[q]


def _box_ref_mp(h, dc, a, k, n=16):
    """30-digit tensor Gauss-Legendre rule per face (a smooth integrand: far from the support)."""
    with mp.workdps(30):
        xs, ws = _mp_gauss(n)
        h = [mp.mpf(float(v)) for v in h]
        a = [mp.mpf(float(v)) for v in a]
        dc = mp.mpf(float(dc))
        out = [mp.mpf(0)] * 10
        for nn in range(3):
            u, v = (i for i in range(3) if i != nn)
            for sgn in (-1, 1):
                for xi, wi in zip(xs, ws, strict=True):
                    for xj, wj in zip(xs, ws, strict=True):
                        r = [None, None, None]
                        r[nn], r[u], r[v] = sgn * h[nn], h[u] * xi, h[v] * xj
                        d = dc + a[0] * r[0] + a[1] * r[1] + a[2] * r[2]
                        _mp_accumulate(out, r, wi * wj * h[u] * h[v] * d ** (-k))
        return np.array([float(o) for o in out])


def _sphere_ref_mp(radius, dc, a, k, n=20, nphi=24):
    """30-digit Gauss-Legendre in cos(theta) times trapezoid in phi (far from the support)."""
    with mp.workdps(30):
        xs, ws = _mp_gauss(n)
        rad = mp.mpf(float(radius))
        a = [mp.mpf(float(v)) for v in a]
        dc = mp.mpf(float(dc))
        out = [mp.mpf(0)] * 10
        for x, wx in zip(xs, ws, strict=True):
            st = mp.sqrt(1 - x * x)
            for j in range(nphi):
                ph = 2 * mp.pi * j / nphi
                r = [rad * st * mp.cos(ph), rad * st * mp.sin(ph), rad * x]
                d = dc + a[0] * r[0] + a[1] * r[1] + a[2] * r[2]
                _mp_accumulate(out, r, wx * 2 * mp.pi / nphi * rad * rad * d ** (-k))
        return np.array([float(o) for o in out])


def _quantise(x, bits=40):
    return np.round(np.asarray(x, dtype=float) * 2.0**bits) / 2.0**bits


def _directions(seed, count):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        v = rng.normal(size=3)
        out.append(v / np.linalg.norm(v) * rng.uniform(0.5, 2.0))
    return out


def _box_dc(h, a, d0):
    """dc placing the nearest corner at d0 (exact: quantised a and d0, dyadic h)."""
    dc = d0 + float(np.sum(np.abs(a) * np.asarray(h)))
    assert box_min_distance(*h, dc, *a) == d0
    return dc


def _rotation(seed):
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


# ---------------------------------------------------------------------------------------------
# sphere
# ---------------------------------------------------------------------------------------------

SPHERE_A = _directions(11, 3)


@pytest.mark.parametrize("q", [1e-2, 1e-4, 1e-6])
@pytest.mark.parametrize("case", range(len(SPHERE_A)))
def test_sphere_near_contact(case, q):
    a = SPHERE_A[case]
    radius = 1.3
    dc = q * radius + radius * np.linalg.norm(a)
    for k in KS:
        got = sphere_moments(radius, dc, *a, k)
        err = _relerr(got, _sphere_ref_aligned(radius, dc, a, k))
        assert err.max() < RTOL, (k, err)  # measured <= 5e-15


@pytest.mark.parametrize("q", [0.3, 1.0, 3.99, 4.01, 10.0])
def test_sphere_moderate_distance_fixed_axis(q):
    """Independent of e (and across the switch of W1's evaluation at dmin / rho = 4)."""
    a = SPHERE_A[0]
    radius = 0.8
    rho = radius * np.linalg.norm(a)
    dc = q * rho + rho
    for k in KS:
        got = sphere_moments(radius, dc, *a, k)
        for ref in (_sphere_ref_fixed(radius, dc, a, k), _sphere_ref_aligned(radius, dc, a, k)):
            err = _relerr(got, ref)
            assert err.max() < RTOL, (k, err)  # measured <= 6e-14 (fixed), 9e-15 (aligned)


@pytest.mark.parametrize("k", [1, 5, 24])
def test_sphere_far(k):
    a = SPHERE_A[1]
    radius = 1.0
    dc = 1e3 * radius + radius * np.linalg.norm(a)
    err = _relerr(sphere_moments(radius, dc, *a, k), _sphere_ref_mp(radius, dc, a, k))
    assert err.max() < RTOL, err  # measured <= 2e-15


@pytest.mark.parametrize("k", KS)
def test_sphere_a_zero(k):
    radius, dc = 0.7, 2.5
    p = dc ** -float(k)
    c = 4.0 * math.pi / 3.0 * radius**4 * p
    want = [4.0 * math.pi * radius**2 * p, 0.0, 0.0, 0.0, c, 0.0, 0.0, c, 0.0, c]
    got = sphere_moments(radius, dc, 0.0, 0.0, 0.0, k)
    np.testing.assert_allclose(got, want, rtol=1e-15, atol=0.0)
    # continuous at a -> 0 (tiny but nonzero a takes the general path)
    near = np.array(sphere_moments(radius, dc, 1e-9, -2e-9, 0.5e-9, k))
    assert abs(near[0] / want[0] - 1.0) < 1e-12
    assert np.max(np.abs(near[4:] - want[4:])) < 1e-12 * c


@pytest.mark.parametrize("q", [1e-2, 0.5, 30.0])
def test_sphere_rotates_covariantly(q):
    """Up to the rounding of |R a| (one ulp), which moves dmin by eps rho: a relative change
    of about k eps rho / dmin in the moments."""
    radius = 1.1
    a = SPHERE_A[2]
    rho = radius * np.linalg.norm(a)
    dc = q * radius + rho
    for seed, k in zip(range(3), (1, 5, 24), strict=True):
        rot = _rotation(seed)
        i0, i1, i2 = _tensors(sphere_moments(radius, dc, *a, k))
        want = _tuple(i0, rot @ i1, rot @ i2 @ rot.T)
        got = sphere_moments(radius, dc, *(rot @ a), k)
        tol = 1e-13 + 4.0 * k * np.finfo(float).eps * rho / (q * radius)
        assert _relerr(got, want).max() < tol


# ---------------------------------------------------------------------------------------------
# box
# ---------------------------------------------------------------------------------------------

CUBE = (1.0, 1.0, 1.0)
BRICK = (1.0, 0.75, 0.5)
BOX_A = [_quantise(a) for a in _directions(23, 3)]


def _fig2(name):
    """a of the paper's Fig. 2 cube: (a) flat, (b) rotated by pi/100 about a lower edge,
    (c) rotated by pi/4, resting on an edge (rotations about y, support normal z)."""
    angle = {"flat": 0.0, "tilted": math.pi / 100.0, "edge": math.pi / 4.0}[name]
    return _quantise([math.sin(angle), 0.0, math.cos(angle)])


def _check_box(h, a, d0, ks=KS):
    dc = _box_dc(h, a, d0)
    worst = 0.0
    for k in ks:
        err = _relerr(box_moments(*h, dc, *a, k), _box_ref(h, dc, a, k))
        assert err.max() < RTOL, (k, err)
        worst = max(worst, err.max())
    return worst


@pytest.mark.parametrize("q", [1e-2, 1e-4, 1e-6])
@pytest.mark.parametrize("name", ["flat", "tilted", "edge"])
def test_box_fig2_configurations(name, q):
    _check_box(CUBE, _fig2(name), _quantise(q * 2.0, 42))  # measured <= 5e-15


@pytest.mark.parametrize("q", [1e-2, 1e-4, 1e-6, 0.3])
@pytest.mark.parametrize("case", range(len(BOX_A)))
def test_box_random_orientation_near(case, q):
    _check_box(CUBE, BOX_A[case], _quantise(q * 2.0, 42))  # measured <= 8e-15


@pytest.mark.parametrize("q", [1e-6, 1e-3, 3.0])
def test_brick_random_orientation(q):
    for a in BOX_A[:2]:
        _check_box(BRICK, a, _quantise(q * 2.0, 42))  # measured <= 7e-15


@pytest.mark.parametrize("ratio", [0.49, 0.51])
def test_box_across_far_switch(ratio):
    """spread = 2 sum |a_i| h_i against BOX_FAR_RATIO = 1/2 of the corner distance."""
    a = BOX_A[1]
    spread = 2.0 * float(np.sum(np.abs(a) * np.asarray(BRICK)))
    _check_box(BRICK, a, _quantise(spread / ratio, 42))  # measured <= 5e-15


@pytest.mark.parametrize("k", [1, 5, 24])
def test_box_far(k):
    a = BOX_A[0]
    dc = _box_dc(BRICK, a, 1e3 * 2.0)
    err = _relerr(box_moments(*BRICK, dc, *a, k), _box_ref_mp(BRICK, dc, a, k))
    assert err.max() < RTOL, err  # measured <= 1e-15


def _box_product(h, dc, ax, k):
    """Moments of a box with a = (ax, 0, 0) from edge_moments: on the faces y = +-hy and
    z = +-hz, d varies along x only (a 1-D edge times a polynomial in the other coordinate);
    the faces x = +-hx have constant d."""
    hx, hy, hz = h
    length = 2.0 * hx
    m0, m1, m2 = edge_moments(dc - ax * hx, dc + ax * hx, k)  # x = -hx + length s
    x0 = length * m0
    x1 = length * (-hx * m0 + length * m1)
    x2 = length * (hx * hx * m0 - 2.0 * hx * length * m1 + length * length * m2)
    out = np.zeros(10)
    # faces y = +-hy (in-face z, half-width hz) and z = +-hz (in-face y, half-width hy):
    # (half-width across, normal half-width, index of I2_nn, index of I2 across)
    for w, hn, i_nn, i_across in ((hz, hy, 7, 9), (hy, hz, 9, 7)):
        out[0] += 2 * 2.0 * w * x0
        out[1] += 2 * 2.0 * w * x1
        out[4] += 2 * 2.0 * w * x2
        out[i_nn] += 2 * hn * hn * 2.0 * w * x0  # r_n^2 = hn^2 on both faces
        out[i_across] += 2 * x0 * 2.0 * w**3 / 3.0  # int_{-w}^{w} t^2 dt
    area = 4.0 * hy * hz
    for sgn in (-1.0, 1.0):  # faces x = +-hx
        p = area * (dc + sgn * ax * hx) ** -float(k)
        out[0] += p
        out[1] += sgn * hx * p
        out[4] += hx * hx * p
        out[7] += p * hy * hy / 3.0
        out[9] += p * hz * hz / 3.0
    return out


@pytest.mark.parametrize("d0", [1e-6, 0.01, 1.0, 100.0])
def test_box_matches_edge_moments_product(d0):
    """The 2-D/3-D link: d varying along one axis reduces each face to edge_moments."""
    for ax, k in itertools.product((0.5, -1.25), KS):
        dc = d0 + abs(ax) * BRICK[0]
        got = box_moments(*BRICK, dc, ax, 0.0, 0.0, k)
        want = _box_product(BRICK, dc, ax, k)
        err = _relerr(got, want)
        # the product's I1 = L (-hx M0 + L M1) itself loses ~eps dc / hx far away
        assert err.max() < 2e-14 * (1.0 + d0), (ax, k, err)


@pytest.mark.parametrize("k", KS)
def test_box_a_zero(k):
    h = BRICK
    dc = 1.7
    hx, hy, hz = h
    area = 8.0 * (hx * hy + hy * hz + hx * hz)
    jxx = 8.0 * hx**3 * (hy + hz) / 3.0 + 8.0 * hx * hx * hy * hz  # int x^2 dA
    jyy = 8.0 * hy**3 * (hx + hz) / 3.0 + 8.0 * hy * hy * hx * hz
    jzz = 8.0 * hz**3 * (hx + hy) / 3.0 + 8.0 * hz * hz * hx * hy
    p = dc ** -float(k)
    want = p * np.array([area, 0, 0, 0, jxx, 0, 0, jyy, 0, jzz])
    got = np.array(box_moments(*h, dc, 0.0, 0.0, 0.0, k))
    assert abs(got[0] / want[0] - 1.0) < 1e-14
    assert np.all(got[1:4] == 0.0)
    assert np.max(np.abs(got[4:] - want[4:])) < 1e-14 * np.max(want[4:])


def _signed_permutations():
    for perm in itertools.permutations(range(3)):
        for signs in ((1, 1, 1), (-1, 1, 1), (1, -1, -1)):
            mat = np.zeros((3, 3))
            for i, (j, s) in enumerate(zip(perm, signs, strict=True)):
                mat[i, j] = s
            yield mat


@pytest.mark.parametrize("q", [1e-5, 0.2, 50.0])
def test_box_symmetries_permute_components(q):
    """Swapping axes (and reflecting them) maps a box to a box: I1 -> S I1, I2 -> S I2 S^T."""
    a = BOX_A[2]
    h = np.asarray(BRICK)
    dc = _box_dc(BRICK, a, _quantise(q * 2.0, 42))
    for k in (1, 5, 24):
        i0, i1, i2 = _tensors(box_moments(*h, dc, *a, k))
        for mat in _signed_permutations():
            hp = np.abs(mat) @ h
            got = box_moments(*hp, dc, *(mat @ a), k)
            want = _tuple(i0, mat @ i1, mat @ i2 @ mat.T)
            assert _relerr(got, want).max() < 1e-13


# ---------------------------------------------------------------------------------------------
# both: a distant body, distances, errors
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("k", KS)
def test_distant_body_limits(k):
    """dc -> inf:  I0 -> area dc^-k,  I1 -> -k dc^-(k+1) J a,  I2 -> dc^-k J  (J = int r r dA);
    the relative corrections are O(k^2 (size / dc)^2) <= 2e-14 here.  The cancellation-free
    first moment is what this checks: summing face by face would leave ~eps dc / (k size)."""
    a = np.array([0.3, -0.8, 0.55])
    dc = 1e8
    radius = 1.2
    j_sph = 4.0 * math.pi / 3.0 * radius**4 * np.eye(3)
    hx, hy, hz = BRICK
    j_box = np.diag([8.0 * hx**3 * (hy + hz) / 3.0 + 8.0 * hx * hx * hy * hz,
                     8.0 * hy**3 * (hx + hz) / 3.0 + 8.0 * hy * hy * hx * hz,
                     8.0 * hz**3 * (hx + hy) / 3.0 + 8.0 * hz * hz * hx * hy])
    cases = [
        (sphere_moments(radius, dc, *a, k), 4.0 * math.pi * radius**2, j_sph),
        (box_moments(*BRICK, dc, *a, k), 8.0 * (hx * hy + hy * hz + hx * hz), j_box),
    ]
    p = dc ** -float(k)
    for got, area, jmat in cases:
        i0, i1, i2 = _tensors(got)
        assert abs(i0 / (area * p) - 1.0) < 1e-12
        want1 = -k * p / dc * (jmat @ a)
        assert np.max(np.abs(i1 - want1)) < 1e-11 * np.max(np.abs(want1))
        assert np.max(np.abs(i2 - p * jmat)) < 1e-12 * np.max(np.abs(p * jmat))


def test_min_distances():
    rng = np.random.default_rng(5)
    for _ in range(20):
        a = rng.normal(size=3)
        h = rng.uniform(0.1, 2.0, size=3)
        dc = rng.uniform(-1.0, 5.0)
        corners = [dc + a @ (np.array(s) * h) for s in itertools.product((-1, 1), repeat=3)]
        assert box_min_distance(*h, dc, *a) == pytest.approx(min(corners), rel=1e-14, abs=1e-14)
        assert sphere_min_distance(0.7, dc, *a) == pytest.approx(
            dc - 0.7 * np.linalg.norm(a), rel=1e-14, abs=1e-14)


def test_invalid_arguments_raise():
    a = (0.0, 0.0, 1.0)
    with pytest.raises(ValueError):
        sphere_moments(1.0, 1.0, *a, 3)  # touching
    with pytest.raises(ValueError):
        sphere_moments(1.0, 0.5, *a, 3)  # penetrating
    with pytest.raises(ValueError):
        sphere_moments(1.0, 2.0, *a, 0)
    with pytest.raises(ValueError):
        box_moments(1.0, 1.0, 1.0, 1.0, *a, 3)  # bottom face on the support
    with pytest.raises(ValueError):
        box_moments(1.0, 1.0, 1.0, 0.5, 0.3, 0.3, 0.3, 3)  # corner below it
    with pytest.raises(ValueError):
        box_moments(1.0, 1.0, 1.0, 2.0, *a, 0)
