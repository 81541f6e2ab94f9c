"""The material of :mod:`material` in three dimensions (docs/physics.md, Material; The body
in three dimensions).  Matrices are the row-major 9-tuples of :mod:`linalg3`.

Incompressible viscoelastic neo-Hookean material with contraction, no plane strain (the
third stretch is free).  With F = P G^-1, C = F^T F and det F = det P = det G = 1:

    phi(F) = c1 (tr C - 3) = c1 (|F|^2 - 3),      S_hat = dphi/dF = 2 c1 F.

The viscous stress uses the elastic rate  L_e = dF/dt F^-1 = dP/dt P^-1 - F X F^-1,
X = dG/dt G^-1 (traceless: G is isochoric).  Eq. (24), restricted to its deviatoric part,
dev A = A - tr(A)/3 I:

    mu_v X = dev( mu F^T sym(L_e) F^-T + 2 c1 C + Q ).

In couple mode it is solved for X (:func:`contraction_rate3`); when X is prescribed it
gives the reactive couple (:func:`reactive_couple3`)

    Q = mu_v X - dev( mu F^T sym(L_e) F^-T + 2 c1 C ).

Contracted with the traceless X (dev then drops out) it is the power balance
Q : X = mu_v |X|^2 - (mu F^T sym(L_e) F^-T + 2 c1 C) : X, which with
dphi/dt = 2 c1 F : (L_e F) closes the material part of the energy balance.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from contractile_gym.physics.model.linalg3 import (
    add,
    ddot,
    dev,
    inv,
    mm,
    mtm,
    scale,
    solve8,
    sub,
    sym,
    transpose,
)

# The traceless basis of X: diag(1,-1,0), diag(0,1,-1), then e12, e13, e21, e23, e31, e32.
# Every element is traceless, so every combination of them is (to the round-off of one
# subtraction, see _traceless), and 2 + 6 = 8 is the dimension of the traceless matrices.
_BASIS = (
    (1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0),
    (0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
)


@njit(cache=True, error_model="numpy")
def strain_energy_density3(f, c1):
    """phi(F) per unit relaxed volume, det F = 1."""
    return c1 * (ddot(f, f) - 3.0)


@njit(cache=True, error_model="numpy")
def elastic_rate3(pdot, pinv, f, finv, x):
    """L_e = dP/dt P^-1 - F X F^-1."""
    return sub(mm(pdot, pinv), mm(mm(f, x), finv))


@njit(cache=True, error_model="numpy")
def _pull(f, finv_t, a):
    """F^T a F^-T."""
    return mm(mtm(f, a), finv_t)


@njit(cache=True, error_model="numpy")
def _coordinates(a):
    """Coordinates of a traceless a on _BASIS: a11, -a33 and the off-diagonal entries.

    a22 is not read: for a traceless a it is -(a11 + a33), so the eight numbers fix a.
    """
    return (a[0], -a[8], a[1], a[2], a[3], a[5], a[6], a[7])


@njit(cache=True, error_model="numpy")
def _traceless(c):
    """The matrix sum_k c[k] _BASIS[k]: traceless by construction (X22 = c[1] - c[0] rounds
    once, so tr X is 0 to about eps |X|)."""
    return (c[0], c[2], c[3], c[4], c[1] - c[0], c[5], c[6], c[7], -c[1])


@njit(cache=True, error_model="numpy")
def contraction_rate3(f, lp, q, c1, mu, muv):
    """Solve eq. (24) for the traceless X = dG/dt G^-1 in couple mode.

    ``lp`` is dP/dt P^-1.  The map X -> mu_v X + mu dev(F^T sym(F X F^-1) F^-T) is
    linear; it is assembled on the traceless basis diag(1,-1,0), diag(0,1,-1), e_ij
    (i != j) and the 8x8 system is solved (explicitly when mu = 0).  Only dev Q acts.
    """
    finv = inv(f)
    finv_t = transpose(finv)
    cgreen = mtm(f, f)
    # right-hand side: the known part of (24), mu dev(F^T sym(lp) F^-T) + dev(2 c1 C + Q)
    b = _coordinates(dev(add(add(scale(_pull(f, finv_t, sym(lp)), mu),
                                 scale(cgreen, 2.0 * c1)), q)))
    if mu == 0.0:
        return _traceless((b[0] / muv, b[1] / muv, b[2] / muv, b[3] / muv, b[4] / muv,
                           b[5] / muv, b[6] / muv, b[7] / muv))
    a = np.empty((8, 9))
    # column k: the coordinates of the image of the basis element k
    for k in range(8):
        img = _coordinates(dev(_pull(f, finv_t, sym(mm(mm(f, _BASIS[k]), finv)))))
        for i in range(8):
            a[i, k] = mu * img[i]
        a[k, k] += muv
        a[k, 8] = b[k]
    return _traceless(solve8(a))


@njit(cache=True, error_model="numpy")
def reactive_couple3(f, le, x, c1, mu, muv):
    """Q of eq. (24) when X is prescribed (contraction mode), deviatoric part."""
    finv_t = transpose(inv(f))
    s = dev(_pull(f, finv_t, sym(le)))
    cd = dev(mtm(f, f))
    return sub(sub(scale(x, muv), scale(s, mu)), scale(cd, 2.0 * c1))
