"""Exact moments of inverse-power contact tractions along boundary primitives.

Contact tractions decay like ``d**-k`` (``k >= 1`` an integer) where ``d > 0`` is the distance of
a boundary point from a plane.  This module provides the low-order moments of that kernel that
the assembly code needs, to (close to) machine precision, as scalar ``numba`` functions.

Straight edge -- :func:`edge_moments`
    ``d`` is linear in the normalised arc length ``s`` in [0, 1]: ``d(s) = da + (db - da) s``, and

        M_m = int_0^1 s^m d(s)^-k ds,    m = 0, 1, 2.

    *Nearly parallel edge* (``|db - da| <= min(da, db) / 2``): the nearest pole of the integrand,
    ``s = -da / (db - da)``, lies at distance >= 2 from [0, 1], so Gauss-Legendre quadrature
    converges like ``(5 + sqrt(24))**(-2n)``; 16 nodes (module constants) give full double
    precision (measured <= 2e-15 for k up to 20) and the sum has only positive terms.

    *Strongly inclined edge*: orient the edge from its nearer end ``a = min(da, db)`` to its far
    end ``b``, write ``t = (b - a) / a`` (> 1/2), and substitute ``w = 1 / (1 + t s)``.  Then

        I_m = int_0^1 s^m (1 + t s)^-k ds = t^-(m+1) int_0^x v^m (1 - v)^(k-m-2) dv,

    with ``x = (b - a) / b``, an incomplete beta function.  For ``k >= m + 2`` it has the finite
    positive expansion (``y = 1 - x = a / b``)

        I_m = m! / ((k-1)...(k-m-1)) * y^(m+1) * sum_{i=0}^{k-m-2} C(k-1, m+1+i) x^i y^(k-m-2-i),

    which has no cancellation at all.  The five remaining cases (k = 1, m <= 2; k = 2, m >= 1;
    k = 3, m = 2) are elementary (``log1p``); because ``t > 1/2`` their cancellation is bounded
    by a small constant.  The moments of the edge are ``a^-k I_m``; if the nearer end is ``db``
    they are mapped back with ``s -> 1 - s``: ``M0 = I0, M1 = I0 - I1, M2 = I0 - 2 I1 + I2``
    (bounded cancellation, since then the mass sits at ``s = 1``).

Circle -- :func:`circle_moments`
    On a circle of radius ``rho`` whose nearest point is at distance ``dmin``,
    ``d = dmin + rho u`` with ``u = 1 - cos(phi)``, and

        J = int d^-k dphi,   U1 = int u d^-k dphi,   U2 = int u^2 d^-k dphi   (phi in [-pi, pi]).

    With ``A = dmin + rho``, ``B = rho``, ``A^2 - B^2 = dmin (dmin + 2 rho)`` (evaluated in this
    factored form) and ``x = A / sqrt(A^2 - B^2) >= 1`` (Laplace's integral),

        J_k = 2 pi (A^2 - B^2)^(-k/2) P_{k-1}(x),   J_0 = 2 pi,

    with the Legendre polynomial from its three-term recurrence (stable for x >= 1).  Because
    ``rho u = d - dmin``:

        U1_k = (J_{k-1} - dmin J_k) / rho,   U1_0 = 2 pi,
        U2_k = (U1_{k-1} - dmin U1_k) / rho,  U2_0 = 3 pi.

    These differences lose about a factor ``(1 + dmin/rho)`` per level, so for
    ``dmin > rho * CIRCLE_TRAP_RATIO`` U1 and U2 are instead computed with the trapezoidal rule
    on the periodic integrand (positive terms only).  Its relative error is about
    ``2 C(N+k-1, k-1) exp(-N alpha)`` with ``alpha = arccosh(A / B)``, the distance of the poles
    of the integrand from the real axis; ``N`` is chosen from that bound (about 60 points at the
    switch-over, 10 at ``dmin / rho = 1e3``).  J always comes from the closed form.
"""

import math

import numba
import numpy as np

__all__ = ["edge_moments", "circle_moments"]

# Gauss-Legendre rule mapped to [0, 1].  Numba freezes global arrays as compile-time constants.
_GL_ORDER = 16
_gl_x, _gl_w = np.polynomial.legendre.leggauss(_GL_ORDER)
_GL_NODES = np.ascontiguousarray(0.5 * (_gl_x + 1.0))
_GL_WEIGHTS = np.ascontiguousarray(0.5 * _gl_w)
del _gl_x, _gl_w

# Edge: Gauss-Legendre when |db - da| <= _EDGE_GL_RATIO * min(da, db), closed form otherwise.
_EDGE_GL_RATIO = 0.5
# Circle: trapezoidal rule for U1, U2 when dmin > CIRCLE_TRAP_RATIO * rho.
CIRCLE_TRAP_RATIO = 1.0
# Target relative error of the trapezoidal rule (natural log), ~1e-17 incl. safety factors.
_TRAP_LOG_TOL = -39.0

TWO_PI = 2.0 * math.pi
# 1/n for the Legendre recurrence (a product is several times cheaper than a division)
_RECIPROCALS = np.ascontiguousarray(1.0 / np.arange(1, 65, dtype=np.float64))
_THREE_PI = 3.0 * math.pi


@numba.njit(cache=True, error_model="numpy", inline="always")
def _reciprocal(n):
    """1.0 / n for an integer n >= 1 (from a table while it lasts)."""
    return _RECIPROCALS[n - 1] if n <= _RECIPROCALS.shape[0] else 1.0 / n


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def _edge_moments_gl(da, db, k):
    """Gauss-Legendre moments (smooth integrand: |db - da| <= min(da, db) / 2)."""
    delta = db - da
    fk = -float(k)
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    for i in range(_GL_NODES.shape[0]):
        s = _GL_NODES[i]
        f = _GL_WEIGHTS[i] * math.pow(da + delta * s, fk)
        m0 += f
        m1 += f * s
        m2 += f * s * s
    return m0, m1, m2


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def _beta_moment(m, k, x, y):
    """I_m = int_0^1 s^m (1 + t s)^-k ds for k >= m + 2, x = t / (1 + t), y = 1 / (1 + t).

    Uses I_m = m! / prod_{i=1}^{m+1} (k - i) * y^(m+1) * sum_{i=0}^{n} c_i x^i y^(n-i),
    n = k - m - 2, c_i = C(k-1, m+1+i); all terms positive, evaluated by homogeneous Horner.
    """
    n = k - m - 2
    big_n = k - 1
    # c_n = C(k-1, k-1) = 1; c_{i-1} = c_i * j / (N - j + 1) with j = m + 1 + i.
    c = 1.0
    acc = 1.0
    ypow = 1.0
    for i in range(n, 0, -1):
        j = m + 1 + i
        c = c * j / (big_n - j + 1)
        ypow *= y
        acc = acc * x + c * ypow
    pref = 1.0
    for i in range(1, m + 1):
        pref *= i
    for i in range(1, m + 2):
        pref /= k - i
    ym1 = y
    for _ in range(m):
        ym1 *= y
    return pref * ym1 * acc


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def _oriented_edge_moments(a, b, k):
    """Moments of an edge oriented from its nearer end a to its far end b, b - a > a / 2."""
    x = (b - a) / b
    y = a / b
    scale = math.pow(a, -float(k))
    if k >= 4:
        i0 = _beta_moment(0, k, x, y)
        i1 = _beta_moment(1, k, x, y)
        i2 = _beta_moment(2, k, x, y)
        return scale * i0, scale * i1, scale * i2
    t = (b - a) / a
    lg = math.log1p(t)
    t2 = t * t
    t3 = t2 * t
    if k == 1:
        i0 = lg / t
        i1 = (t - lg) / t2
        i2 = ((0.5 * t - 1.0) * t + lg) / t3
    elif k == 2:
        i0 = _beta_moment(0, 2, x, y)
        i1 = (lg - x) / t2  # x = t / (1 + t)
        i2 = (t + x - 2.0 * lg) / t3
    else:  # k == 3
        i0 = _beta_moment(0, 3, x, y)
        i1 = _beta_moment(1, 3, x, y)
        # int (y-1)^2 / y^3 over [1, 1+t] = log1p(t) - 2 t/(1+t) + t (2 + t) / (2 (1+t)^2)
        i2 = (lg - 2.0 * x + 0.5 * x * (1.0 + y)) / t3
    return scale * i0, scale * i1, scale * i2


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def edge_moments(da, db, k):
    """Moments (M0, M1, M2), M_m = int_0^1 s^m (da + (db - da) s)^-k ds.

    Requires da > 0, db > 0 and integer k >= 1 (raises ValueError otherwise).
    """
    if not (da > 0.0 and db > 0.0):
        raise ValueError("edge_moments: distances must be positive")
    if k < 1:
        raise ValueError("edge_moments: k must be >= 1")
    lo = min(da, db)
    if abs(db - da) <= _EDGE_GL_RATIO * lo:
        return _edge_moments_gl(da, db, k)
    if da < db:
        return _oriented_edge_moments(da, db, k)
    i0, i1, i2 = _oriented_edge_moments(db, da, k)
    # s -> 1 - s:  M1 = I0 - I1,  M2 = I0 - 2 I1 + I2 = (I0 - I1) - (I1 - I2).
    return i0, i0 - i1, (i0 - i1) - (i1 - i2)


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def _trap_points(q, k):
    """Even number of trapezoidal points for the circle integrands (q = dmin / rho)."""
    # alpha = arccosh(1 + q): distance of the integrand's poles from the real axis.
    alpha = math.log1p(q + math.sqrt(q * (q + 2.0)))
    if not alpha < math.inf:  # q = inf: the integrand is 0 (the test below would never pass)
        return 8
    # Relative error ~ 2 C(N+k-1, k-1) exp(-N alpha) amplified by up to (1+q)^2 k^2 for U2.
    extra = math.log(2.0) + 2.0 * math.log1p(q) + 2.0 * math.log(float(k))
    n = 2 * max(4, int(math.ceil(-_TRAP_LOG_TOL / (2.0 * alpha))))
    while True:
        lbin = 0.0
        for i in range(1, k):
            lbin += math.log((n + i) / i)
        if lbin + extra - n * alpha <= _TRAP_LOG_TOL:
            return n
        n += 2


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def circle_u_trap(dmin, rho, k):
    """U1, U2 by the (geometrically convergent) trapezoidal rule on the periodic integrand."""
    n = _trap_points(dmin / rho, k)
    half = n // 2
    h = math.pi / half
    fk = -float(k)
    s1 = 0.0
    s2 = 0.0
    # phi = 0 contributes nothing (u = 0); phi = pi gets half weight.  Even integrand:
    # int_{-pi}^{pi} f = 2 h (sum_{j=1}^{half-1} f(j h) + f(pi) / 2).
    for j in range(1, half + 1):
        sn = math.sin(0.5 * j * h)
        u = 2.0 * sn * sn
        p = math.pow(dmin + rho * u, fk)
        if j == half:
            p *= 0.5
        s1 += u * p
        s2 += u * u * p
    return 2.0 * h * s1, 2.0 * h * s2


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def circle_moments(dmin, rho, k):
    """(J, U1, U2) = int_{-pi}^{pi} (1, u, u^2) d^-k dphi with u = 1 - cos(phi), d = dmin + rho u.

    Requires dmin > 0, rho > 0 and integer k >= 1 (raises ValueError otherwise).
    """
    if not (dmin > 0.0 and rho > 0.0):
        raise ValueError("circle_moments: dmin and rho must be positive")
    if k < 1:
        raise ValueError("circle_moments: k must be >= 1")
    # the recurrence up to P_{k-1}: P_{k-1}, P_{k-2}, P_{k-3} and s^-(k-1), then s^-k
    s, inv_s, rec = legendre_run(dmin, rho, k - 1)
    s_pow, p_km1, p_km2, p_km3 = rec[0], rec[1], rec[2], rec[3]
    pow_k = s_pow * inv_s
    if dmin > CIRCLE_TRAP_RATIO * rho:
        u1, u2 = circle_u_trap(dmin, rho, k)
        return TWO_PI * p_km1 * pow_k, u1, u2
    return circle_from_legendre(dmin, rho, s, k, p_km1, p_km2, p_km3, pow_k)


@numba.njit(cache=True, error_model="numpy", inline="always")
def legendre_start(dmin, rho):
    """(s, x, 1/s) of the circle's Legendre form: s = sqrt(A^2 - B^2), x = A / s."""
    s = math.sqrt(dmin * (dmin + 2.0 * rho))  # sqrt(A^2 - B^2), no cancellation
    return s, (dmin + rho) / s, 1.0 / s


@numba.njit(cache=True, error_model="numpy", inline="always")
def legendre_step(n, x, p_n, p_nm1):
    """P_{n+1}(x) from P_n and P_{n-1} (the three-term recurrence)."""
    return ((2 * n + 1) * x * p_n - n * p_nm1) * _reciprocal(n + 1)


# the recurrence's state at m = 0: (s^-m, P_m, P_{m-1}, P_{m-2}, J_m, J_{m-1}, J_{m-2}, J_{m-3})
LEGENDRE_START = (1.0, 1.0, 0.0, 0.0, TWO_PI, 0.0, 0.0, 0.0)


@numba.njit(cache=True, error_model="numpy", inline="always")
def legendre_advance(m, x, inv_s, rec):
    """The recurrence's state at m from that at m - 1 (:data:`LEGENDRE_START` at m = 0):
    s^-m by products (cheaper than pow for these small m), J_m = 2 pi P_{m-1} s^-m and
    P_m.  The one recurrence of the circle's moments (:func:`circle_moments`) and slopes
    (:func:`circle_moments3`), the lanes' included (speed/lanes.py); what a caller does
    not use of the state the compiler drops."""
    s_pow, p0, p1, p2, j0, j1, j2, j3 = rec
    s_pow = s_pow * inv_s
    j_m = TWO_PI * p0 * s_pow
    return s_pow, legendre_step(m - 1, x, p0, p1), p0, p1, j_m, j0, j1, j2


@numba.njit(cache=True, error_model="numpy", inline="always")
def legendre_run(dmin, rho, steps):
    """(s, 1/s, the recurrence's state at m = steps) on the circle (dmin, rho)."""
    s, x, inv_s = legendre_start(dmin, rho)
    rec = LEGENDRE_START
    for m in range(1, steps + 1):
        rec = legendre_advance(m, x, inv_s, rec)
    return s, inv_s, rec


@numba.njit(cache=True, error_model="numpy", inline="always")
def circle_from_legendre(dmin, rho, s, k, p_km1, p_km2, p_km3, pow_k):
    """:func:`circle_moments`' (J, U1, U2) from P_{k-1}, P_{k-2}, P_{k-3} and s^-k
    (the differences of the docstring, for dmin <= rho)."""
    j_k = TWO_PI * p_km1 * pow_k
    pow_km1 = pow_k * s  # s^-(k-1)
    j_km1 = TWO_PI * p_km2 * pow_km1 if k >= 2 else TWO_PI
    inv_rho = 1.0 / rho
    u1_k = (j_km1 - dmin * j_k) * inv_rho
    if k >= 2:
        j_km2 = TWO_PI * p_km3 * pow_km1 * s if k >= 3 else TWO_PI
        u1_km1 = (j_km2 - dmin * j_km1) * inv_rho
    else:
        u1_km1 = TWO_PI
    u2_k = (u1_km1 - dmin * u1_k) * inv_rho
    return j_k, u1_k, u2_k


@numba.njit(cache=True, error_model="numpy", fastmath=False)
def circle_moments3(dmin, rho, k):
    """(J, U1, U2, U3) = int (1, u, u^2, u^3) d^-k dphi on the circle, for dmin <= rho.

    The recurrences of :func:`circle_moments` one level further (U3_k = (U2_{k-1} -
    dmin U2_k) / rho).  For derivatives (the implicit stepper's Jacobian), where a
    relative accuracy far below double precision is enough.  Requires k >= 1 and
    0 < dmin <= rho, where each level loses at most a factor 2.
    """
    if not (dmin > 0.0 and rho >= dmin):
        raise ValueError("circle_moments3: needs 0 < dmin <= rho")
    if k < 1:
        raise ValueError("circle_moments3: k must be >= 1")
    # J_m = 2 pi s^-m P_{m-1}(x), J_0 = 2 pi: J_k, ..., J_{k-3} (unused below J_0)
    rec = legendre_run(dmin, rho, k)[2]
    j0, j1, j2, j3 = rec[4], rec[5], rec[6], rec[7]
    return circle3_from(dmin, rho, k, j0, j1, j2, j3)


@numba.njit(cache=True, error_model="numpy", inline="always")
def circle3_from(dmin, rho, k, j0, j1, j2, j3):
    """:func:`circle_moments3` from J_k, J_{k-1}, J_{k-2}, J_{k-3} (the lanes share it)."""
    # U1_m = (J_{m-1} - dmin J_m) / rho, U1_0 = 2 pi; same for U2 (U2_0 = 3 pi), U3 (5 pi)
    inv_rho = 1.0 / rho
    u1_k = (j1 - dmin * j0) * inv_rho
    u1_km1 = (j2 - dmin * j1) * inv_rho if k >= 2 else TWO_PI
    u1_km2 = (j3 - dmin * j2) * inv_rho if k >= 3 else TWO_PI
    u2_k = (u1_km1 - dmin * u1_k) * inv_rho
    u2_km1 = (u1_km2 - dmin * u1_km1) * inv_rho if k >= 2 else _THREE_PI
    u3_k = (u2_km1 - dmin * u2_k) * inv_rho
    return j0, u1_k, u2_k, u3_k
