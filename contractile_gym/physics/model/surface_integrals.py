"""Exact moments of inverse-power contact tractions over the boundary surface of a 3-D body.

The 3-D analogue of :mod:`boundary_integrals`.  A boundary point with reference position ``r``
(relative to the barycenter) lies at distance ``d(r) = dc + a . r`` from the support plane, and
the contact code needs, for integer ``k >= 1``, the moments over the reference surface

    I0 = int d^-k dA,   I1 = int d^-k r dA,   I2 = int d^-k r (x) r dA,

returned as the 10-tuple ``(I0, I1x, I1y, I1z, I2xx, I2xy, I2xz, I2yy, I2yz, I2zz)``.

Sphere -- :func:`sphere_moments`
    Reference sphere ``|r| = R``.  With ``e = -a / |a|`` (the reference direction nearest the
    support), ``rho = R |a|`` and ``dmin = dc - rho``, measure the polar angle ``theta`` from
    ``e`` and write ``c = cos(theta)``, ``u = 1 - c`` in [0, 2].  Then ``d = dmin + rho u``
    depends on ``u`` alone and ``dA = R^2 du dphi`` (Archimedes), so with

        U_m = int_0^2 u^m d^-k du = 2^(m+1) M_m,
        (M0, M1, M2) = edge_moments(dmin, dmin + 2 rho, k)

    (the substitution ``u = 2 s``; exact and cancellation-free for any ``k`` and tiny ``dmin``)
    and ``r = R (c e + sin(theta) (cos(phi) f1 + sin(phi) f2))``, the ``phi`` integrals leave

        I0 = 2 pi R^2 U0,                  I1 = 2 pi R^3 W1 e,
        I2 = A_par e (x) e + A_perp (I - e (x) e),
        A_par = 2 pi R^4 W2,               A_perp = pi R^4 (2 U1 - U2),

    with ``W1 = int c d^-k du = U0 - U1`` and ``W2 = int c^2 d^-k du = U0 - 2 U1 + U2``
    (``1 - c^2 = 2u - u^2``).  ``d^-k`` decreases in ``u`` and is convex, so ``W2 >= U0 / 3``
    and ``U2 <= 2 U1``: W2 and ``2 U1 - U2`` lose at most a small constant factor.  ``W1``
    is a difference whose terms nearly cancel for a distant sphere (``W1 / U0 ~ k rho / (3 dc)``),
    so for ``dmin > SPHERE_ODD_RATIO * rho`` it is instead the Gauss-Legendre sum of

        W1 = int_0^1 c (d(c)^-k - d(-c)^-k) dc,
        d(c)^-k - d(-c)^-k = d(c)^-k (-expm1(-2k atanh(x)))

    (``d(c) = dc - rho c``, ``x = rho c / dc``): positive terms, and the integrand's poles at
    ``c = +-(1 + dmin / rho)`` lie >= 4 interval lengths away, so 16 nodes are exact to
    round-off.  ``a == 0`` (``d = dc``) is the isotropic closed form.  Diagonal entries of
    ``I2`` are evaluated as ``A_par e_i^2 + A_perp (e_j^2 + e_l^2)`` (positive terms).

Box -- :func:`box_moments`
    Surface of ``[-hx, hx] x [-hy, hy] x [-hz, hz]``; six rectangular faces on each of which ``d``
    is affine in the two face coordinates.

    *Near the support* (``spread = 2 sum_i |a_i| h_i > BOX_FAR_RATIO * d_corner``) every face is
    integrated from its nearest corner: with face coordinates ``s`` in [0, Ls], ``t`` in
    [0, Lt] oriented so that ``d = d0 + gs s + gt t`` with ``gs, gt >= 0`` and the ``s``
    direction the one with the larger variation ``gs Ls >= gt Lt`` (fewest intervals in t),

        F_pq = int_0^Lt t^q G_p(t) dt,   G_p(t) = Ls^(p+1) edge_moments(D, D + gs Ls, k)[p],
        D(t) = d0 + gt t,

    i.e. exact in ``s`` (:func:`edge_moments`) and Gauss-Legendre in ``t``.  ``G_p`` is analytic
    except for ``D`` in [-gs Ls, 0], i.e. ``t <= -tau``, ``tau = d0 / gt``, so ``[0, Lt]`` is
    cut geometrically toward ``t = 0``: ``t_j = tau expm1(j lam)`` with ``lam`` chosen such
    that every interval is at most ``BOX_GRADE_RATIO = 1/2`` times its distance from the
    singularity -- the regime in which :func:`edge_moments` itself trusts 16 Gauss-Legendre
    nodes; there are ``ceil(log1p(Lt / tau) / log1p(1/2))`` intervals (35 at
    ``d0 / (gt Lt) = 1e-6``), one if ``gt Lt <= d0 / 2`` (a face parallel to the support).
    All terms are positive.  For ``k >= 2`` the sum stops once the rigorous tail bound
    ``int_{t_j}^inf G_0 dt <= min(Ls D_j^(1-k) / (k-1), D_j^(2-k) / ((k-1)(k-2) gs)) / gt``,
    weighted by ``((hn + Ls + Lt) / hn)^2`` (the ``r`` weights relative to the normal one),
    is below ``2^-60 F_00``: at ``d0 / size = 1e-6`` after 6 of 33 intervals for ``k = 24``,
    12 for ``k = 12``, none early for ``k <= 5``.  The centred moments follow by the shift
    ``u = eta (s - h)``: ``int u = eta (F10 - h F00)``, ``int u^2 = (F20 - h F10) - h (F10 -
    h F00)``: bounded cancellation relative to the face's moment of the same order (the normal
    coordinate ``r_n = +-hn`` contributes ``hn F00``, ``hn^2 F00``).

    Why this route (a tensor product) rather than reducing each face to its four edges by the
    divergence theorem (``d^-k = div(g d^(1-k)) / ((1-k) |g|^2)``, ``g`` the in-face gradient):
    that form divides by ``|g|^2``, its edge terms cancel when ``g`` is small (a face nearly
    parallel to the support), it needs its own forms for k = 1 and for the ``r`` weights, and
    it has no positive-term evaluation, so it would need a quadrature fallback anyway; the
    tensor product is one positive-term code path for every orientation.

    *Far from the support* (``spread <= BOX_FAR_RATIO * d_corner``, ``BOX_FAR_RATIO = 1/2``) the
    first moment of the whole box is small against those of its faces (``|I1| ~ k (h / dc)
    h I0``), so summing faces would amplify rounding by about ``dc / (k h)``.  The box is
    centrally symmetric, so with ``x = a . r``

        int f(r) dA = int_{faces r_n = +hn} (f(r) + f(-r)) dA,
        d(r)^-k - d(-r)^-k = (dc - x)^-k expm1(-2k atanh(x / dc)),
        d(r)^-k + d(-r)^-k = (dc - x)^-k (2 + expm1(-2k atanh(x / dc))),

    the odd part (for ``I1``) and the even part (for ``I0``, ``I2``) are evaluated without
    cancellation, by a 16 x 16 Gauss-Legendre rule on each of the three faces (the poles are
    >= 2 face widths away along every line, as in the nearly parallel regime of
    :func:`edge_moments`).

    Accuracy, per component relative to the largest component of the same order (I0, I1, I2),
    measured against the brute-force references of tests/physics/test_surface_integrals.py
    (graded surface quadratures; 30-digit mpmath far away), k = 1, 2, 3, 5, 12, 24:

        sphere, dmin / R = 1e-6 .. 10                       <= 9e-15  (worst at 3.99)
        sphere, dmin / R = 1e3                              <= 2e-15
        box, corner, edge or face at 1e-6 .. 1e-2 of the edge (random and Fig. 2 (a)-(c)
            orientations, cube and brick), up to 3 edges away and across BOX_FAR_RATIO
                                                            <= 8e-15
        box, d0 / edge = 1e3                                <= 1e-15

    The per-order measure matters: a component much smaller than the largest of its order
    (zero by symmetry, or a part of I1 orthogonal to a) is accurate to ~1e-15 of that scale,
    not of itself.

Distances of the nearest boundary point: :func:`sphere_min_distance`, :func:`box_min_distance`.
"""

import math

import numba
import numpy as np

from contractile_gym.physics.model.boundary_integrals import edge_moments

__all__ = ["sphere_moments", "box_moments", "sphere_min_distance", "box_min_distance"]

# Gauss-Legendre rule on [-1, 1] and mapped to [0, 1]; numba freezes global arrays as constants.
_GL_ORDER = 16
_gl_x, _gl_w = np.polynomial.legendre.leggauss(_GL_ORDER)
_GL_X = np.ascontiguousarray(_gl_x)
_GL_W = np.ascontiguousarray(_gl_w)
_GL01_X = np.ascontiguousarray(0.5 * (_gl_x + 1.0))
_GL01_W = np.ascontiguousarray(0.5 * _gl_w)
del _gl_x, _gl_w

# Sphere: W1 by the odd-part quadrature when dmin > SPHERE_ODD_RATIO * rho.
SPHERE_ODD_RATIO = 4.0
# Box: whole-box even/odd quadrature when spread <= BOX_FAR_RATIO * d_corner.
BOX_FAR_RATIO = 0.5
# Box faces: each t-interval at most BOX_GRADE_RATIO times its distance from the singularity.
BOX_GRADE_RATIO = 0.5
_LOG_GRADE = math.log1p(BOX_GRADE_RATIO)
# Box faces: relative size of the neglected tail of the t-integral.
_TAIL_TOL = 2.0**-60

TWO_PI = 2.0 * math.pi
FOUR_PI = 4.0 * math.pi


@numba.njit(cache=True, error_model="numpy")
def _norm3(ax, ay, az):
    """|a|, scaled by the largest component so that no square underflows or overflows."""
    m = max(abs(ax), abs(ay), abs(az))
    if not (m > 0.0 and m < math.inf):
        return m
    x = ax / m
    y = ay / m
    z = az / m
    return m * math.sqrt(x * x + y * y + z * z)


@numba.njit(cache=True, error_model="numpy")
def sphere_min_distance(radius, dc, ax, ay, az):
    """Distance from the support of the sphere's point nearest to it: dc - radius |a|."""
    return dc - radius * _norm3(ax, ay, az)


@numba.njit(cache=True, error_model="numpy")
def box_min_distance(hx, hy, hz, dc, ax, ay, az):
    """Distance from the support of the box's corner nearest to it."""
    return dc - (abs(ax) * hx + abs(ay) * hy + abs(az) * hz)


@numba.njit(cache=True, error_model="numpy")
def _sphere_odd(dmid, rho, k):
    """W1 = int_{-1}^{1} c (dmid - rho c)^-k dc as a sum of positive terms (dmid >> rho)."""
    fk = -float(k)
    acc = 0.0
    for i in range(_GL01_X.shape[0]):
        c = _GL01_X[i]
        x = rho * c
        # 1 - (d(c) / d(-c))^k with d(c) / d(-c) = exp(-2 atanh(x / dmid)): no cancellation
        odd = -math.expm1(2.0 * fk * math.atanh(x / dmid))
        acc += _GL01_W[i] * c * math.pow(dmid - x, fk) * odd
    return acc


@numba.njit(cache=True, error_model="numpy")
def sphere_moments(radius, dc, ax, ay, az, k):
    """(I0, I1x, I1y, I1z, I2xx, I2xy, I2xz, I2yy, I2yz, I2zz) of d^-k over the sphere |r| = radius.

    Requires the sphere clear of the support (dc > radius |a|) and integer k >= 1 (raises
    ValueError otherwise).
    """
    if k < 1:
        raise ValueError("sphere_moments: k must be >= 1")
    na = _norm3(ax, ay, az)
    rho = radius * na
    dmin = dc - rho
    if not dmin > 0.0:
        raise ValueError("sphere_moments: the sphere must be clear of the support")
    r2 = radius * radius
    if na == 0.0:  # d = dc everywhere: int r (x) r dA = (4 pi / 3) R^4 I
        p = math.pow(dc, -float(k))
        c = FOUR_PI / 3.0 * r2 * r2 * p
        return FOUR_PI * r2 * p, 0.0, 0.0, 0.0, c, 0.0, 0.0, c, 0.0, c
    ex = -ax / na
    ey = -ay / na
    ez = -az / na
    m0, m1, m2 = edge_moments(dmin, dmin + 2.0 * rho, k)
    u0 = 2.0 * m0
    u1 = 4.0 * m1
    u2 = 8.0 * m2
    if dmin > SPHERE_ODD_RATIO * rho:
        w1 = _sphere_odd(dmin + rho, rho, k)
    else:
        w1 = u0 - u1
    w2 = (u0 - u1) - (u1 - u2)
    wperp = u1 + (u1 - u2)
    i0 = TWO_PI * r2 * u0
    s1 = TWO_PI * r2 * radius * w1
    apar = TWO_PI * r2 * r2 * w2
    aperp = math.pi * r2 * r2 * wperp
    diff = apar - aperp
    return (
        i0,
        s1 * ex,
        s1 * ey,
        s1 * ez,
        apar * ex * ex + aperp * (ey * ey + ez * ez),
        diff * ex * ey,
        diff * ex * ez,
        apar * ey * ey + aperp * (ex * ex + ez * ez),
        diff * ey * ez,
        apar * ez * ez + aperp * (ex * ex + ey * ey),
    )


@numba.njit(cache=True, error_model="numpy")
def _face_tensor(d0, gs, ls, gt, lt, k, wfac):
    """(F00, F10, F01, F20, F11, F02), F_pq = int_0^lt int_0^ls s^p t^q (d0 + gs s + gt t)^-k,
    for gs ls >= gt lt, gs, gt >= 0: exact in s, graded Gauss-Legendre in t (module docstring).
    wfac: weight of the tail bound (the r weights relative to the normal coordinate's)."""
    if gt * lt <= BOX_GRADE_RATIO * d0:
        n = 1
        tau = 0.0
        lam = 0.0
    else:
        tau = d0 / gt
        big = math.log1p(lt / tau)
        n = int(math.ceil(big / _LOG_GRADE))
        lam = big / n
    ls2 = ls * ls
    ls3 = ls2 * ls
    f00 = f10 = f01 = f20 = f11 = f02 = 0.0
    ta = 0.0
    for j in range(n):
        tb = lt if j == n - 1 else tau * math.expm1((j + 1) * lam)
        h = tb - ta
        for i in range(_GL01_X.shape[0]):
            t = ta + h * _GL01_X[i]
            w = h * _GL01_W[i]
            dd = d0 + gt * t
            m0, m1, m2 = edge_moments(dd, dd + gs * ls, k)
            g0 = w * ls * m0
            g1 = w * ls2 * m1
            g2 = w * ls3 * m2
            f00 += g0
            f10 += g1
            f20 += g2
            f01 += t * g0
            f11 += t * g1
            f02 += t * t * g0
        ta = tb
        if k >= 2 and j < n - 1:  # gt > 0 here, and gs >= gt lt / ls > 0
            db = d0 + gt * tb
            tail = ls * math.pow(db, 1.0 - k) / (k - 1.0)
            if k >= 3:
                tail = min(tail, math.pow(db, 2.0 - k) / ((k - 1.0) * (k - 2.0) * gs))
            if tail / gt * wfac <= _TAIL_TOL * f00:
                break
    return f00, f10, f01, f20, f11, f02


@numba.njit(cache=True, error_model="numpy")
def _face_pair(hn, hu, hv, dc, an, au, av, k):
    """(I0, I1n, I1u, I1v, I2nn, I2nu, I2nv, I2uu, I2uv, I2vv) of the faces r_n = +-hn, in
    the face's axes (n, u, v), each face integrated from its nearest corner."""
    gu = abs(au)
    gv = abs(av)
    eu = 1.0 if au >= 0.0 else -1.0  # d grows along eu; the nearest corner is at u = -eu hu
    ev = 1.0 if av >= 0.0 else -1.0
    lu = 2.0 * hu
    lv = 2.0 * hv
    wfac = (hn + lu + lv) / hn
    wfac *= wfac
    i0 = i1n = i1u = i1v = i2nn = i2nu = i2nv = i2uu = i2uv = i2vv = 0.0
    for side in range(2):
        rn = hn if side == 1 else -hn
        d0 = (dc + an * rn) - (gu * hu + gv * hv)
        if gu * lu >= gv * lv:
            f00, fu, fv, fuu, fuv, fvv = _face_tensor(d0, gu, lu, gv, lv, k, wfac)
        else:
            f00, fv, fu, fvv, fuv, fuu = _face_tensor(d0, gv, lv, gu, lu, k, wfac)
        # centred coordinates u = eu (s - hu), v = ev (t - hv) about the face's centre
        cu = fu - hu * f00
        cv = fv - hv * f00
        mu = eu * cu
        mv = ev * cv
        i0 += f00
        i1n += rn * f00
        i1u += mu
        i1v += mv
        i2nn += hn * hn * f00
        i2nu += rn * mu
        i2nv += rn * mv
        i2uu += (fuu - hu * fu) - hu * cu
        i2uv += eu * ev * ((fuv - hu * fv) - hv * cu)
        i2vv += (fvv - hv * fv) - hv * cv
    return i0, i1n, i1u, i1v, i2nn, i2nu, i2nv, i2uu, i2uv, i2vv


@numba.njit(cache=True, error_model="numpy")
def _face_pair_far(hn, hu, hv, dc, an, au, av, k):
    """:func:`_face_pair`'s tuple for a box far from the support, from the even and odd parts
    of d^-k under r -> -r on the face r_n = +hn (module docstring)."""
    fk = -float(k)
    i0 = i1n = i1u = i1v = i2nu = i2nv = i2uu = i2uv = i2vv = 0.0
    xn = an * hn
    for i in range(_GL_X.shape[0]):
        u = hu * _GL_X[i]
        wu = hu * _GL_W[i]
        for j in range(_GL_X.shape[0]):
            v = hv * _GL_X[j]
            w = wu * hv * _GL_W[j]
            x = xn + au * u + av * v
            pm = w * math.pow(dc - x, fk)
            em = math.expm1(2.0 * fk * math.atanh(x / dc))
            even = pm * (2.0 + em)
            odd = pm * em
            i0 += even
            i1n += odd
            i1u += odd * u
            i1v += odd * v
            i2nu += even * u
            i2nv += even * v
            i2uu += even * u * u
            i2uv += even * u * v
            i2vv += even * v * v
    return i0, i1n * hn, i1u, i1v, i0 * hn * hn, i2nu * hn, i2nv * hn, i2uu, i2uv, i2vv


@numba.njit(cache=True, error_model="numpy")
def box_moments(hx, hy, hz, dc, ax, ay, az, k):
    """(I0, I1x, I1y, I1z, I2xx, I2xy, I2xz, I2yy, I2yz, I2zz) of d^-k over the surface of
    the box [-hx, hx] x [-hy, hy] x [-hz, hz].

    Requires the box clear of the support (nearest corner at d > 0) and integer k >= 1
    (raises ValueError otherwise).
    """
    if k < 1:
        raise ValueError("box_moments: k must be >= 1")
    d0 = box_min_distance(hx, hy, hz, dc, ax, ay, az)
    if not d0 > 0.0:
        raise ValueError("box_moments: the box must be clear of the support")
    spread = 2.0 * (abs(ax) * hx + abs(ay) * hy + abs(az) * hz)
    if spread <= BOX_FAR_RATIO * d0:
        fx = _face_pair_far(hx, hy, hz, dc, ax, ay, az, k)  # (n, u, v) = (x, y, z)
        fy = _face_pair_far(hy, hx, hz, dc, ay, ax, az, k)  # (y, x, z)
        fz = _face_pair_far(hz, hx, hy, dc, az, ax, ay, k)  # (z, x, y)
    else:
        fx = _face_pair(hx, hy, hz, dc, ax, ay, az, k)
        fy = _face_pair(hy, hx, hz, dc, ay, ax, az, k)
        fz = _face_pair(hz, hx, hy, dc, az, ax, ay, k)
    return (
        fx[0] + fy[0] + fz[0],
        fx[1] + fy[2] + fz[2],
        fx[2] + fy[1] + fz[3],
        fx[3] + fy[3] + fz[1],
        fx[4] + fy[7] + fz[7],
        fx[5] + fy[5] + fz[8],
        fx[6] + fy[8] + fz[5],
        fx[7] + fy[4] + fz[9],
        fx[8] + fy[6] + fz[6],
        fx[9] + fy[9] + fz[4],
    )
