"""Tests for contractile_gym.physics.model.boundary_integrals (exact d^-k moments).

References are adaptive quadratures (scipy.integrate.quad at epsrel=1e-13 with break points at
the peak, and mpmath.quad at 30 digits for the most sharply peaked cases).  The asserted bound
is 1e-10 relative; the measured worst cases against these references are noted at each test.
Against a 60-120 digit mpmath reference (closed forms + tanh-sinh quadrature, k = 1..12,
da, db in [1e-6, 1e2], dmin/rho in [1e-5, 1e3]) the implementation itself measured:
    edge, Gauss-Legendre regime  <= 1.3e-15
    edge, closed form            <= 3.9e-15   (k = 2, m = 2, db / da ~ 1.5: bounded cancellation)
    circle J                     <= 1.8e-14   (conditioning of P_{k-1}(x) near x = 1, k = 12)
    circle U1, U2, recurrence    <= 1.1e-13   (dmin/rho <= 1; U2, k = 12, dmin/rho ~ 1e-4..0.2)
    circle U1, U2, trapezoidal   <= 8.9e-16   (dmin/rho > 1)
"""

import math
import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from contractile_gym.physics.model.boundary_integrals import circle_moments, edge_moments

KS = [1, 2, 3, 4, 6, 8, 9, 12]
RTOL = 1e-10


def _relerr(got, ref):
    return abs(got - ref) / abs(ref)


def _quad(f, a, b, points=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        val, _ = integrate.quad(f, a, b, epsabs=0.0, epsrel=1e-13, limit=500, points=points)
    return val


# ---------------------------------------------------------------------------------------------
# edge_moments
# ---------------------------------------------------------------------------------------------


def _edge_pairs():
    pairs = []
    for da in np.logspace(-6, 2, 5):
        pairs.append((da, da))
        for r in (1e-12, 1e-8, 1e-4, 0.3, 0.49, 0.5, 0.51, 1.0, 10.0, 1e4):
            for db in (da * (1.0 + r), da / (1.0 + r)):
                if 1e-6 <= db <= 1e2:
                    pairs.append((da, db))
    pairs += [(1e-6, 1e2), (1e2, 1e-6), (3e-6, 2e-2), (7.0, 1.3e-5)]
    return pairs


EDGE_PAIRS = _edge_pairs()


def _edge_points(da, db):
    """Break points resolving the peak at the nearer end (None for a smooth integrand)."""
    lo = min(da, db)
    if abs(db - da) <= 0.5 * lo:
        return None
    h = lo / abs(db - da)  # peak width in s, up to the factor 1/k
    # Geometric break points: for small k the mass is spread over every decade of s >= h.
    pts = [h * 10.0**j for j in range(-3, 12) if h * 10.0**j < 0.5]
    if db < da:
        pts = [1.0 - p for p in pts]
    return sorted(pts) or None


def _edge_ref(da, db, k, m):
    # Integrate in the variable t that starts at the nearer end: evaluating d(s) near a far-away
    # s = 1 would cost ~ |db - da| / db relative accuracy in d (e.g. 1e-8 for da/db = 1e8).
    if db >= da:

        def f(t):
            return t**m * (da + (db - da) * t) ** (-k)

        pts = _edge_points(da, db)
    else:

        def f(t):
            return (1.0 - t) ** m * (db + (da - db) * t) ** (-k)

        pts = _edge_points(db, da)
    return _quad(f, 0.0, 1.0, pts)


@pytest.mark.parametrize("k", KS)
def test_edge_moments_against_quad(k):
    # Measured worst case against scipy.quad: 3.8e-15 (closed form, k = 2, m = 2).
    worst = (0.0, None)
    for da, db in EDGE_PAIRS:
        got = edge_moments(da, db, k)
        for m in range(3):
            err = _relerr(got[m], _edge_ref(da, db, k, m))
            if err > worst[0]:
                worst = (err, (da, db, m))
    assert worst[0] < RTOL, worst


@pytest.mark.parametrize(
    "da, db, k",
    [
        (1e-6, 1e2, 12),
        (1e2, 1e-6, 12),
        (1e-6, 1e-2, 1),
        (1e-2, 1e-6, 3),
        (1.0, 1.5, 12),
        (1.0, 1.0 + 1e-8, 9),
    ],
)
def test_edge_moments_against_mpmath(da, db, k):
    # Measured worst case against 30-digit tanh-sinh: 1.1e-15.
    # mpmath.quad's stopping test is absolute, so the integrand is scaled by 1 / (expected value)
    # to make the integral O(1).  Nearer end first (see _edge_ref).
    got = edge_moments(da, db, k)
    lo, hi = min(da, db), max(da, db)
    pts = [0.0] + (_edge_points(lo, hi) or []) + [1.0]
    with mpmath.workdps(30):
        a, b = mpmath.mpf(lo), mpmath.mpf(hi)
        for m in range(3):

            def f(t, m=m):
                s = t if db >= da else 1 - t
                return s**m * (a + (b - a) * t) ** (-k) / got[m]

            ratio = mpmath.quad(f, pts)
            assert abs(float(ratio) - 1.0) < 1e-13, (m, got[m], ratio)


@pytest.mark.parametrize("k", KS)
def test_edge_moments_equal_ends_exact(k):
    for d in (1e-6, 0.37, 1.0, 1e2):
        scale = d ** (-k)
        got = edge_moments(d, d, k)
        for m in range(3):
            assert _relerr(got[m], scale / (m + 1)) < 1e-14


@pytest.mark.parametrize("k", KS)
def test_edge_moments_reflection(k):
    # Reversing the edge maps s -> 1 - s: M0' = M0, M1' = M0 - M1, M2' = M0 - 2 M1 + M2.
    for da, db in EDGE_PAIRS:
        m0, m1, m2 = edge_moments(da, db, k)
        r0, r1, r2 = edge_moments(db, da, k)
        # Compared on the scale of M0: the right-hand sides cancel when M1 ~ M0.
        assert abs(r0 - m0) <= 1e-13 * m0
        assert abs(r1 - (m0 - m1)) <= 1e-13 * m0
        assert abs(r2 - ((m0 - m1) - (m1 - m2))) <= 1e-13 * m0


def test_edge_moments_continuous_at_regime_switch():
    # |db - da| = min / 2 is the switch between quadrature and closed form.
    for k in KS:
        for da in (1e-3, 1.0):
            for db in (1.5 * da, da / 1.5):
                below = edge_moments(da, da + (db - da) * (1 - 1e-15), k)
                above = edge_moments(da, da + (db - da) * (1 + 1e-15), k)
                for m in range(3):
                    assert _relerr(above[m], below[m]) < 1e-13


def test_edge_moments_invalid_input():
    with pytest.raises(ValueError):
        edge_moments(0.0, 1.0, 2)
    with pytest.raises(ValueError):
        edge_moments(1.0, -1.0, 2)
    with pytest.raises(ValueError):
        edge_moments(1.0, 1.0, 0)


_log_d = st.floats(min_value=-6.0, max_value=2.0).map(lambda e: 10.0**e)


@st.composite
def _edge_case(draw):
    da = draw(_log_d)
    if draw(st.booleans()):
        db = draw(_log_d)
    else:  # nearly parallel edges
        eps = draw(st.floats(min_value=-0.6, max_value=0.6))
        db = min(max(da * (1.0 + eps), 1e-6), 1e2)
    return da, db, draw(st.integers(min_value=1, max_value=12))


@settings(max_examples=400, deadline=None, derandomize=True)
@given(_edge_case())
def test_edge_moments_properties(case):
    da, db, k = case
    m0, m1, m2 = edge_moments(da, db, k)
    assert m0 >= m1 >= m2 > 0.0
    assert m1 * m1 <= m0 * m2 * (1.0 + 1e-12)
    # Bounds from min(d) <= d <= max(d):
    lo, hi = min(da, db), max(da, db)
    assert hi ** (-k) * (1.0 - 1e-14) <= m0 <= lo ** (-k) * (1.0 + 1e-14)


# ---------------------------------------------------------------------------------------------
# circle_moments
# ---------------------------------------------------------------------------------------------

CIRCLE_RATIOS = sorted(set(np.logspace(-5, 3, 17).tolist() + [0.5, 0.999, 1.0, 1.001, 2.0]))


def _circle_points(q):
    w = math.sqrt(2.0 * q)  # peak half-width in phi (up to 1/sqrt(k))
    pts = [c * w for c in (0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0) if c * w < 3.0]
    return pts or None


def _circle_ref(dmin, rho, k, m):
    def f(phi):
        u = 2.0 * math.sin(0.5 * phi) ** 2
        return u**m * (dmin + rho * u) ** (-k)

    return 2.0 * _quad(f, 0.0, math.pi, _circle_points(dmin / rho))


@pytest.mark.parametrize("k", KS)
def test_circle_moments_against_quad(k):
    # Measured worst case against scipy.quad: 7.4e-14 (U2, k = 12, dmin/rho = 0.1).
    worst = (0.0, None)
    for q in CIRCLE_RATIOS:
        for rho in (0.3, 7.0):
            dmin = q * rho
            got = circle_moments(dmin, rho, k)
            for m in range(3):
                err = _relerr(got[m], _circle_ref(dmin, rho, k, m))
                if err > worst[0]:
                    worst = (err, (q, rho, m))
    assert worst[0] < RTOL, worst


@pytest.mark.parametrize(
    "dmin, rho, k",
    [
        (1e-5, 1.0, 12),
        (1e-5, 1.0, 1),
        (3e-4, 2.0, 9),
        (1.0, 1.0, 12),
        (1.001, 1.0, 12),
        (1e3, 1.0, 12),
        (50.0, 0.1, 4),
    ],
)
def test_circle_moments_against_mpmath(dmin, rho, k):
    # Measured worst case against 30-digit tanh-sinh: 2.0e-14.
    got = circle_moments(dmin, rho, k)
    w = math.sqrt(2.0 * dmin / rho)
    pts = [0.0] + [c * w for c in (0.1, 1.0, 10.0, 100.0) if c * w < 3.0] + [math.pi]
    with mpmath.workdps(30):
        a, r = mpmath.mpf(dmin), mpmath.mpf(rho)
        for m in range(3):
            # Scaled to O(1) by the expected value: mpmath.quad's stopping test is absolute.
            def f(phi, m=m):
                u = 2 * mpmath.sin(phi / 2) ** 2
                return u**m * (a + r * u) ** (-k) / got[m]

            ratio = 2 * mpmath.quad(f, pts)
            assert abs(float(ratio) - 1.0) < 1e-12, (m, got[m], ratio)


def test_circle_moments_low_order_closed_forms():
    # k = 1: J = 2 pi / sqrt(dmin (dmin + 2 rho)); U1 = (2 pi - dmin J) / rho.
    for dmin, rho in ((1e-3, 1.0), (0.5, 2.0), (20.0, 1.0)):
        j, u1, _ = circle_moments(dmin, rho, 1)
        s = math.sqrt(dmin * (dmin + 2.0 * rho))
        assert _relerr(j, 2.0 * math.pi / s) < 1e-14
        assert _relerr(u1, 2.0 * math.pi * (1.0 - dmin / s) / rho) < 1e-11
        # k = 2: J = 2 pi (dmin + rho) / s^3.
        j2, _, _ = circle_moments(dmin, rho, 2)
        assert _relerr(j2, 2.0 * math.pi * (dmin + rho) / s**3) < 1e-14


def test_circle_moments_continuous_at_regime_switch():
    for k in KS:
        for rho in (0.2, 1.0):
            below = circle_moments(rho * (1 - 1e-15), rho, k)
            above = circle_moments(rho * (1 + 1e-15), rho, k)
            for m in range(3):
                assert _relerr(above[m], below[m]) < 1e-13


def test_circle_moments_of_a_circle_infinitely_far_return():
    """A state that overflowed to inf must not hang the trapezoidal rule's point count: it
    returns, U1 and U2 zero, J not finite (so a stepper rejects the stage, as for any
    non-finite right-hand side)."""
    import subprocess
    import sys

    code = ("import math; from contractile_gym.physics.model.boundary_integrals import "
            "circle_moments; print(circle_moments(math.inf, 0.5, 8))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.split() == ["(nan,", "0.0,", "0.0)"]


def test_circle_moments_invalid_input():
    with pytest.raises(ValueError):
        circle_moments(0.0, 1.0, 2)
    with pytest.raises(ValueError):
        circle_moments(1.0, 0.0, 2)
    with pytest.raises(ValueError):
        circle_moments(1.0, 1.0, 0)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    st.floats(min_value=-5.0, max_value=3.0),
    st.floats(min_value=-2.0, max_value=2.0),
    st.integers(min_value=1, max_value=12),
)
def test_circle_moments_properties(log_q, log_rho, k):
    rho = 10.0**log_rho
    dmin = rho * 10.0**log_q
    j, u1, u2 = circle_moments(dmin, rho, k)
    assert j > 0.0 and u1 > 0.0 and u2 > 0.0
    # 0 <= u <= 2 and Cauchy-Schwarz; dmin^-k bounds J from above.
    slack = 1.0 + 1e-12
    assert u1 <= 2.0 * j * slack
    assert u2 <= 2.0 * u1 * slack
    assert u1 * u1 <= j * u2 * slack
    assert j <= 2.0 * math.pi * dmin ** (-k) * slack
