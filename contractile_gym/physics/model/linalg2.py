"""2x2 matrix algebra on tuples, for numba.

A matrix is the row-major tuple ``(a11, a12, a21, a22)``; a vector is ``(v1, v2)``.
Tuples live in registers inside compiled code, so the hot loops allocate nothing.
This module (with :mod:`kinematics`) is where the plane (2-D) restriction lives.
"""

from __future__ import annotations

import math

from numba import njit

IDENTITY = (1.0, 0.0, 0.0, 1.0)
ROT90 = (0.0, -1.0, 1.0, 0.0)  # J: rotation by +pi/2, the generator of rotations


@njit(cache=True, error_model="numpy")
def mm(a, b):
    """Matrix product a b."""
    return (
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    )


@njit(cache=True, error_model="numpy")
def mtm(a, b):
    """a^T b."""
    return (
        a[0] * b[0] + a[2] * b[2],
        a[0] * b[1] + a[2] * b[3],
        a[1] * b[0] + a[3] * b[2],
        a[1] * b[1] + a[3] * b[3],
    )




@njit(cache=True, error_model="numpy")
def transpose(a):
    return (a[0], a[2], a[1], a[3])


@njit(cache=True, error_model="numpy")
def inv(a):
    d = a[0] * a[3] - a[1] * a[2]
    return (a[3] / d, -a[1] / d, -a[2] / d, a[0] / d)



@njit(cache=True, error_model="numpy")
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3])




@njit(cache=True, error_model="numpy")
def ddot(a, b):
    """Frobenius product a . b = tr(a^T b)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


@njit(cache=True, error_model="numpy")
def sym(a):
    o = 0.5 * (a[1] + a[2])
    return (a[0], o, o, a[3])


@njit(cache=True, error_model="numpy")
def dev(a):
    h = 0.5 * (a[0] + a[3])
    return (a[0] - h, a[1], a[2], a[3] - h)



@njit(cache=True, error_model="numpy")
def mtv(a, v):
    """a^T v."""
    return (a[0] * v[0] + a[2] * v[1], a[1] * v[0] + a[3] * v[1])



@njit(cache=True, error_model="numpy")
def rot(theta):
    c = math.cos(theta)
    s = math.sin(theta)
    return (c, -s, s, c)


@njit(cache=True, error_model="numpy", inline="always")
def cosh_sinh_small(r):
    """(cosh r, sinh r) for 2**-28 <= r < 0.5 ln 2 from one expm1: the formulas that
    fdlibm's cosh and sinh (glibc's among them) use in this range, so the bits of
    math.cosh and math.sinh with one library call instead of two, each of which calls
    expm1 itself (tests/physics/test_linalg2.py compares them)."""
    t = math.expm1(r)
    w = 1.0 + t
    return 1.0 + (t * t) / (w + w), 0.5 * (2.0 * t - t * t / (t + 1.0))


@njit(cache=True, error_model="numpy")
def expm_traceless(x, s):
    """exp(s X) for a traceless X, exactly: X^2 = -det(X) I (Cayley-Hamilton)."""
    delta = -(x[0] * x[3] - x[1] * x[2]) * s * s  # (sX)^2 = delta I
    if delta > 0.01:  # one exp for cosh and sinh (no cancellation for r > 0.1)
        r = math.sqrt(delta)
        e = math.exp(r)
        c = 0.5 * (e + 1.0 / e)
        f = 0.5 * (e - 1.0 / e) / r
    elif delta > 1e-8:
        r = math.sqrt(delta)
        c, sh = cosh_sinh_small(r)
        f = sh / r
    elif delta < -1e-8:
        r = math.sqrt(-delta)
        c = math.cos(r)
        f = math.sin(r) / r
    else:  # Taylor series, exact to round-off for |delta| < 1e-8
        c = 1.0 + delta / 2.0 + delta * delta / 24.0
        f = 1.0 + delta / 6.0 + delta * delta / 120.0
    f *= s
    return (c + f * x[0], f * x[1], f * x[2], c + f * x[3])


@njit(cache=True, error_model="numpy")
def log_unimodular(m):
    """The principal logarithm of a real 2x2 matrix with det 1 (traceless), in closed form.

    With t = tr(M)/2, Cayley-Hamilton gives M = t I + N with N^2 = (t^2 - 1) I, so
    log M = f N with f = acosh(t)/sinh(acosh t) (t > 1), acos(t)/sin(acos t) (|t| < 1),
    1 at t = 1.  Defined for t > -1 (no eigenvalue on the negative real axis); returns
    NaN entries otherwise.  det M is renormalised to 1 first (round-off).
    """
    d = m[0] * m[3] - m[1] * m[2]
    if not d > 0.0:
        return (math.nan, math.nan, math.nan, math.nan)
    k = 1.0 / math.sqrt(d)
    a, b, c, e = m[0] * k, m[1] * k, m[2] * k, m[3] * k
    t = 0.5 * (a + e)
    if t <= -1.0:
        return (math.nan, math.nan, math.nan, math.nan)
    u = t * t - 1.0
    if u > 1e-8:
        r = math.acosh(t)
        f = r / math.sinh(r)
    elif u < -1e-8:
        r = math.acos(t)
        f = r / math.sin(r)
    else:  # Taylor series of r / sinh(r) in u = sinh(r)^2, exact to round-off here
        f = 1.0 - u / 6.0 + 3.0 * u * u / 40.0
    return (f * (a - t), f * b, f * c, f * (e - t))
