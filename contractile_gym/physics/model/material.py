"""Incompressible viscoelastic neo-Hookean material with contraction (docs/physics.md, Material).

Plane strain: phi(F) = c1 (|F|^2 + 1 - 3), elastic Piola stress 2 c1 F, det F = 1.
The viscous stress uses the elastic rate  L_e = dF/dt F^-1 = dP/dt P^-1 - F X F^-1,
X = dG/dt G^-1.  Eq. (24), restricted to its deviatoric part (isochoric G):

    mu_v X = dev( mu F^T sym(L_e) F^-T + 2 c1 C + Q ).
"""

from __future__ import annotations

from numba import njit

from contractile_gym.physics.model.linalg2 import ddot, dev, inv, mm, mtm, sub, sym, transpose


@njit(cache=True, error_model="numpy")
def strain_energy_density(f, c1):
    """phi(F) per unit relaxed volume, plane strain, det F = 1."""
    return c1 * (ddot(f, f) - 2.0)


@njit(cache=True, error_model="numpy")
def elastic_rate(pdot, pinv, f, finv, x):
    """L_e = dP/dt P^-1 - F X F^-1."""
    return sub(mm(pdot, pinv), mm(mm(f, x), finv))


@njit(cache=True, error_model="numpy")
def _pull(f, finv_t, a):
    """F^T a F^-T."""
    return mm(mtm(f, a), finv_t)


# inlined: the lane kernels need the right-hand side without calls (lanes.py)
@njit(cache=True, error_model="numpy", inline="always")
def contraction_rate(f, lp, q, c1, mu, muv):
    """Solve eq. (24) for the traceless X = dG/dt G^-1 in couple mode.

    ``lp`` is dP/dt P^-1.  The map X -> mu_v X + mu dev(F^T sym(F X F^-1) F^-T) is
    linear; it is assembled on the traceless basis (X11, X12, X21) and solved.
    """
    finv = inv(f)
    finv_t = transpose(finv)
    cgreen = mtm(f, f)
    rhs = dev(_pull(f, finv_t, sym(lp)))
    b = (
        mu * rhs[0] + 2.0 * c1 * 0.5 * (cgreen[0] - cgreen[3]) + 0.5 * (q[0] - q[3]),
        mu * rhs[1] + 2.0 * c1 * cgreen[1] + q[1],
        mu * rhs[2] + 2.0 * c1 * cgreen[2] + q[2],
    )
    if mu == 0.0:
        return (b[0] / muv, b[1] / muv, b[2] / muv, -b[0] / muv)
    # columns: images of the traceless basis diag(1,-1), e12, e21
    i0 = dev(_pull(f, finv_t, sym(mm(mm(f, (1.0, 0.0, 0.0, -1.0)), finv))))
    i1 = dev(_pull(f, finv_t, sym(mm(mm(f, (0.0, 1.0, 0.0, 0.0)), finv))))
    i2 = dev(_pull(f, finv_t, sym(mm(mm(f, (0.0, 0.0, 1.0, 0.0)), finv))))
    x = solve3(
        (muv + mu * i0[0], mu * i1[0], mu * i2[0]),
        (mu * i0[1], muv + mu * i1[1], mu * i2[1]),
        (mu * i0[2], mu * i1[2], muv + mu * i2[2]),
        b,
    )
    return (x[0], x[1], x[2], -x[0])


@njit(cache=True, error_model="numpy")
def reactive_couple(f, le, x, c1, mu, muv):
    """Q of eq. (24) when X is prescribed (contraction mode), deviatoric part."""
    finv_t = transpose(inv(f))
    cgreen = mtm(f, f)
    s = dev(_pull(f, finv_t, sym(le)))
    cd = dev(cgreen)
    return (
        muv * x[0] - mu * s[0] - 2.0 * c1 * cd[0],
        muv * x[1] - mu * s[1] - 2.0 * c1 * cd[1],
        muv * x[2] - mu * s[2] - 2.0 * c1 * cd[2],
        muv * x[3] - mu * s[3] - 2.0 * c1 * cd[3],
    )


@njit(cache=True, error_model="numpy")
def inverse3(r0, r1, r2):
    """Rows of the inverse of the 3x3 matrix with rows r0, r1, r2 (cofactors)."""
    a00, a01, a02 = r0
    a10, a11, a12 = r1
    a20, a21, a22 = r2
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    s = 1.0 / (a00 * c00 + a01 * c01 + a02 * c02)
    return (
        (c00 * s, (a02 * a21 - a01 * a22) * s, (a01 * a12 - a02 * a11) * s),
        (c01 * s, (a00 * a22 - a02 * a20) * s, (a02 * a10 - a00 * a12) * s),
        (c02 * s, (a01 * a20 - a00 * a21) * s, (a00 * a11 - a01 * a10) * s),
    )


@njit(cache=True, error_model="numpy")
def solve3(r0, r1, r2, b):
    """x with A x = b for a well-conditioned 3x3 matrix A given by its rows."""
    m = inverse3(r0, r1, r2)
    return (
        m[0][0] * b[0] + m[0][1] * b[1] + m[0][2] * b[2],
        m[1][0] * b[0] + m[1][1] * b[1] + m[1][2] * b[2],
        m[2][0] * b[0] + m[2][1] * b[1] + m[2][2] * b[2],
    )
