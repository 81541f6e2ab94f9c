"""3x3 matrix algebra on tuples, for numba: the 3-D counterpart of :mod:`linalg2`.

A matrix is the row-major 9-tuple ``(a11, a12, a13, a21, a22, a23, a31, a32, a33)``
(index ``3 i + j`` for row i, column j, from 0); a vector is the 3-tuple ``(v1, v2, v3)``.
Tuples live in registers inside compiled code, so the hot loops allocate nothing.

Conventions:

* ``ddot(a, b) = a : b = tr(a^T b)``, the Frobenius product;
* ``hat(w)`` is the skew matrix with ``hat(w) v = w x v``,

      hat(w) = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]],

  and ``vee`` its inverse: ``vee(a) = vee(skew(a))``, exact on skew matrices;
* ``inv(a) = adj(a) / det(a)`` with ``adj(a) = cofactor(a)^T`` (Cramer: accurate to
  about cond(a) eps, which is what an LU solve gives too; no pivoting, no branches).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "IDENTITY3", "ZERO3", "ZERO_VECTOR3",
    "mm", "mtm", "mmt", "mv", "mtv", "transpose", "add", "sub", "scale", "ddot",
    "trace", "det", "cofactor", "inv", "sym", "skew", "dev", "hat", "vee", "outer",
    "cross", "dot", "norm", "vadd", "vsub", "vscale",
]

IDENTITY3 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
ZERO3 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
ZERO_VECTOR3 = (0.0, 0.0, 0.0)


@njit(cache=True, error_model="numpy")
def mm(a, b):
    """Matrix product a b."""
    return (
        a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
        a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
        a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
        a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    )


@njit(cache=True, error_model="numpy")
def mtm(a, b):
    """a^T b."""
    return (
        a[0] * b[0] + a[3] * b[3] + a[6] * b[6],
        a[0] * b[1] + a[3] * b[4] + a[6] * b[7],
        a[0] * b[2] + a[3] * b[5] + a[6] * b[8],
        a[1] * b[0] + a[4] * b[3] + a[7] * b[6],
        a[1] * b[1] + a[4] * b[4] + a[7] * b[7],
        a[1] * b[2] + a[4] * b[5] + a[7] * b[8],
        a[2] * b[0] + a[5] * b[3] + a[8] * b[6],
        a[2] * b[1] + a[5] * b[4] + a[8] * b[7],
        a[2] * b[2] + a[5] * b[5] + a[8] * b[8],
    )


@njit(cache=True, error_model="numpy")
def mmt(a, b):
    """a b^T."""
    return (
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
        a[0] * b[3] + a[1] * b[4] + a[2] * b[5],
        a[0] * b[6] + a[1] * b[7] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[1] + a[5] * b[2],
        a[3] * b[3] + a[4] * b[4] + a[5] * b[5],
        a[3] * b[6] + a[4] * b[7] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[1] + a[8] * b[2],
        a[6] * b[3] + a[7] * b[4] + a[8] * b[5],
        a[6] * b[6] + a[7] * b[7] + a[8] * b[8],
    )


@njit(cache=True, error_model="numpy")
def mv(a, v):
    """a v."""
    return (
        a[0] * v[0] + a[1] * v[1] + a[2] * v[2],
        a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
        a[6] * v[0] + a[7] * v[1] + a[8] * v[2],
    )


@njit(cache=True, error_model="numpy")
def mtv(a, v):
    """a^T v."""
    return (
        a[0] * v[0] + a[3] * v[1] + a[6] * v[2],
        a[1] * v[0] + a[4] * v[1] + a[7] * v[2],
        a[2] * v[0] + a[5] * v[1] + a[8] * v[2],
    )


@njit(cache=True, error_model="numpy")
def transpose(a):
    return (a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8])


@njit(cache=True, error_model="numpy")
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5],
            a[6] + b[6], a[7] + b[7], a[8] + b[8])


@njit(cache=True, error_model="numpy")
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3], a[4] - b[4], a[5] - b[5],
            a[6] - b[6], a[7] - b[7], a[8] - b[8])


@njit(cache=True, error_model="numpy")
def scale(a, s):
    """s a."""
    return (s * a[0], s * a[1], s * a[2], s * a[3], s * a[4], s * a[5], s * a[6], s * a[7],
            s * a[8])


@njit(cache=True, error_model="numpy")
def ddot(a, b):
    """Frobenius product a : b = tr(a^T b)."""
    return (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4]
            + a[5] * b[5] + a[6] * b[6] + a[7] * b[7] + a[8] * b[8])


@njit(cache=True, error_model="numpy")
def trace(a):
    return a[0] + a[4] + a[8]


@njit(cache=True, error_model="numpy")
def det(a):
    """Cofactor expansion along the first row."""
    return (a[0] * (a[4] * a[8] - a[5] * a[7])
            - a[1] * (a[3] * a[8] - a[5] * a[6])
            + a[2] * (a[3] * a[7] - a[4] * a[6]))


@njit(cache=True, error_model="numpy")
def cofactor(a):
    """The cofactor matrix: cof(a) = det(a) a^-T, the derivative of det at a."""
    return (
        a[4] * a[8] - a[5] * a[7],
        a[5] * a[6] - a[3] * a[8],
        a[3] * a[7] - a[4] * a[6],
        a[2] * a[7] - a[1] * a[8],
        a[0] * a[8] - a[2] * a[6],
        a[1] * a[6] - a[0] * a[7],
        a[1] * a[5] - a[2] * a[4],
        a[2] * a[3] - a[0] * a[5],
        a[0] * a[4] - a[1] * a[3],
    )


@njit(cache=True, error_model="numpy")
def inv(a):
    """a^-1 = cof(a)^T / det(a); the determinant reuses the cofactors of row 1."""
    c = cofactor(a)
    k = 1.0 / (a[0] * c[0] + a[1] * c[1] + a[2] * c[2])
    return (k * c[0], k * c[3], k * c[6], k * c[1], k * c[4], k * c[7], k * c[2], k * c[5],
            k * c[8])


@njit(cache=True, error_model="numpy")
def sym(a):
    """(a + a^T) / 2."""
    o01 = 0.5 * (a[1] + a[3])
    o02 = 0.5 * (a[2] + a[6])
    o12 = 0.5 * (a[5] + a[7])
    return (a[0], o01, o02, o01, a[4], o12, o02, o12, a[8])


@njit(cache=True, error_model="numpy")
def skew(a):
    """(a - a^T) / 2."""
    o01 = 0.5 * (a[1] - a[3])
    o02 = 0.5 * (a[2] - a[6])
    o12 = 0.5 * (a[5] - a[7])
    return (0.0, o01, o02, -o01, 0.0, o12, -o02, -o12, 0.0)


@njit(cache=True, error_model="numpy")
def dev(a):
    """The deviatoric (traceless) part a - tr(a)/3 I."""
    h = (a[0] + a[4] + a[8]) / 3.0
    return (a[0] - h, a[1], a[2], a[3], a[4] - h, a[5], a[6], a[7], a[8] - h)


@njit(cache=True, error_model="numpy")
def hat(w):
    """The skew matrix with hat(w) v = w x v."""
    return (0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)


@njit(cache=True, error_model="numpy")
def vee(a):
    """The axial vector of skew(a): the inverse of hat, exactly, on skew matrices."""
    return (0.5 * (a[7] - a[5]), 0.5 * (a[2] - a[6]), 0.5 * (a[3] - a[1]))


@njit(cache=True, error_model="numpy")
def outer(u, v):
    """u v^T."""
    return (u[0] * v[0], u[0] * v[1], u[0] * v[2], u[1] * v[0], u[1] * v[1], u[1] * v[2],
            u[2] * v[0], u[2] * v[1], u[2] * v[2])


@njit(cache=True, error_model="numpy")
def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


@njit(cache=True, error_model="numpy")
def dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(cache=True, error_model="numpy")
def norm(v):
    """Euclidean length |v| (no scaling against overflow: the physics stays far from it)."""
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@njit(cache=True, error_model="numpy")
def vadd(u, v):
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


@njit(cache=True, error_model="numpy")
def vsub(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


@njit(cache=True, error_model="numpy")
def vscale(v, s):
    """s v."""
    return (s * v[0], s * v[1], s * v[2])


@njit(cache=True, error_model="numpy")
def solve8(a):
    """x with A x = b for the augmented 8x9 array a = [A | b], overwritten.

    Gaussian elimination with partial pivoting: the one small dense solve of the 3-D
    model (eq. (24) on the traceless directions, material3.contraction_rate3, where for
    mu >> mu_v a diagonal entry can be small beside its column; the soft body's mass
    matrix, dynamics3.soft_rhs3).  It runs on an array because the pivot rows are chosen
    at run time, which immutable tuples can only express by rebuilding the whole matrix
    at every step; the price is one small heap allocation per call.
    """
    n = 8
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        if p != k:
            for j in range(k, n + 1):
                t = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = t
        for i in range(k + 1, n):
            m = a[i, k] / a[k, k]
            for j in range(k + 1, n + 1):
                a[i, j] -= m * a[k, j]
    for k in range(n - 1, -1, -1):
        s = a[k, n]
        for j in range(k + 1, n):
            s -= a[k, j] * a[j, n]
        a[k, n] = s / a[k, k]
    return (a[0, n], a[1, n], a[2, n], a[3, n], a[4, n], a[5, n], a[6, n], a[7, n])
