"""A block: the step data of W bodies in one float64 array, one row of W numbers a quantity.

Element ``lane`` of row ``row`` is ``block[row * W + lane]``.  The stepper's phases
(:mod:`step_phases`) are written once over such a block: the scalar stepper runs them on a
block of width 1, the lane stepper (speed/lane_stepper.py) on blocks of LANES bodies at
once, where the loops over the lanes are what LLVM vectorizes.

The width W and a body's number of generalized coordinates are compile-time constants of
each compiled phase, carried by the *type* of a token argument: a tuple of W (or ndof)
zeros (:func:`token`), whose length numba compiles as a constant.  One source thus gives a
kernel per width, each cached on disk like any other signature (a closure over the width
would not cache).  :func:`count` also takes a plain integer, for the scalar stepper's
run-time ndof.

The rows here are those the phases read and write: the state the right-hand side is
evaluated at and its outputs, then the step's own rows.  The lane kernels add their scratch
rows after N_STEP_ROWS.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

from contractile_gym.physics.model import layout

# the rows are sized for the largest of the kinds of body (solver/bodies.py checks it)
NM = 25  # a moments tuple flattened (the plane body's: dmin, then 6 of each field)
NQ = layout.NQ  # generalized coordinates
NYB = layout.NY  # a state row
NPB = layout.NP  # float parameters
NDB = layout.ND  # drive parameters


def token(n: int) -> tuple[int, ...]:
    """A width (or ndof) as a type: the tuple of n zeros."""
    return (0,) * n


ONE_LANE = token(1)  # the scalar stepper's width

# --- the right-hand side's rows: its input state and time, parameters, outputs ---------
R_Y = 0  # the state the right-hand side is evaluated at (NY rows)
R_T = R_Y + NYB  # its time
R_P = R_T + 1  # float parameters (NP rows)
R_D = R_P + NPB  # drive parameters (ND rows)
R_YDOT = R_D + NDB  # out: dy/dt (NY rows)
R_MOM = R_YDOT + NYB  # out: the moments (NM rows: dmin, m_rep, m_adh, m_damp, m_fric)

# --- the step's rows -----------------------------------------------------------------
S_Y0 = R_MOM + NM  # the lane's state y at the start of the step (NY rows)
S_F0 = S_Y0 + NYB  # f(y) (NY rows)
S_K = S_F0 + NYB  # the stage increments k_s (4 x NY rows, stage-major)
S_YNEW = S_K + 4 * NYB  # the order-3 solution (NY rows)
S_ATOL = S_YNEW + NYB  # absolute tolerances (NY rows)
S_JAC = S_ATOL + NYB  # d(accelerations)/d(q, qdot), row-major (ndof x 2 ndof rows)
S_SMAT = S_JAC + 2 * NQ * NQ  # the step matrix, LU-factored in place (ndof x ndof)
S_PIV = S_SMAT + NQ * NQ  # its pivot rows, as floats (ndof rows)
S_LIN = S_PIV + NQ  # a stage's uq, uv, rq, rv (4 x ndof rows)
S_TL = S_LIN + 4 * NQ  # the lane's time t
S_HH = S_TL + 1  # the step tried, hh
S_HG = S_HH + 1  # hh gamma
S_OK = S_HG + 1  # 1.0 where the lane's step goes on, else 0.0
S_FOK = S_OK + 1  # out: 1.0 where the step matrix is regular
S_ERR = S_FOK + 1  # out: the error estimate's norm
S_ADM = S_ERR + 1  # out (step_phases.admissible): 1.0 where the right-hand side is admissible
# the step's Jacobian from its parts (step_phases.assemble_jacobian), row-major like S_JAC
S_MOM = S_ADM + 1  # the moments of y (NM rows), which tell whether the contact part matters
S_JC = S_MOM + NM  # the contact part (ndof x 2 ndof rows)
S_JS = S_JC + 2 * NQ * NQ  # the smooth part, the body's jac_smooth
S_SUM = S_JS + 2 * NQ * NQ  # 1.0: the step's Jacobian is assembled from its parts
S_NO_CONTACT = S_SUM + 1  # 1.0: its contact part is zero (in flight), else in S_JC
N_STEP_ROWS = S_NO_CONTACT + 1


def count(n):  # pragma: no cover - replaced in compiled code by the overload below
    """The number a token stands for (its length), or the integer itself."""
    return n if isinstance(n, int) else len(n)


@overload(count, inline="always")
def _count(n):
    if isinstance(n, types.Integer):
        return lambda n: n
    if isinstance(n, types.BaseTuple):
        return lambda n: len(n)
    return None


@njit(cache=True, error_model="numpy", inline="always")
def at(w, row, lane):
    """The index of element ``lane`` of ``row`` in a block of width ``count(w)``."""
    # unsigned: numba adds no negative-index wraparound, whose select would hide from the
    # vectorizer that the rows of a loop do not overlap
    return np.uint64(row * len(w) + lane)


@njit(cache=True, error_model="numpy", inline="always")
def to_rows(w, block, row, lane, v, n):
    """v[:n] into the lane's n rows from ``row``."""
    for i in range(n):
        block[at(w, row + i, lane)] = v[i]


@njit(cache=True, error_model="numpy", inline="always")
def from_rows(w, block, row, lane, v, n):
    """The lane's n rows from ``row`` into v[:n]."""
    for i in range(n):
        v[i] = block[at(w, row + i, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def copy_rows(w, block, src, dst, lane, n):
    for i in range(n):
        block[at(w, dst + i, lane)] = block[at(w, src + i, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def moments_to_rows(w, block, row, lane, moments):
    """A plane body's moments tuple into the lane's NM rows from ``row``."""
    dmin, m_rep, m_adh, m_damp, m_fric = moments
    block[at(w, row, lane)] = dmin
    for i in range(6):
        block[at(w, row + 1 + i, lane)] = m_rep[i]
        block[at(w, row + 7 + i, lane)] = m_adh[i]
        block[at(w, row + 13 + i, lane)] = m_damp[i]
        block[at(w, row + 19 + i, lane)] = m_fric[i]


@njit(cache=True, error_model="numpy", inline="always")
def moments_from_rows(w, block, row, lane):
    """The plane body's moments tuple held in the lane's NM rows from ``row``."""
    return (block[at(w, row, lane)], _six_from_rows(w, block, row + 1, lane),
            _six_from_rows(w, block, row + 7, lane), _six_from_rows(w, block, row + 13, lane),
            _six_from_rows(w, block, row + 19, lane))


@njit(cache=True, error_model="numpy", inline="always")
def _six_from_rows(w, block, row, lane):
    return (block[at(w, row, lane)], block[at(w, row + 1, lane)], block[at(w, row + 2, lane)],
            block[at(w, row + 3, lane)], block[at(w, row + 4, lane)], block[at(w, row + 5, lane)])


@njit(cache=True, error_model="numpy", inline="always")
def jacobian_to_rows(w, block, row, lane, part, ndof):
    """A part of the Jacobian (ndof, 2 ndof) into the lane's rows from ``row``, row-major."""
    for i in range(ndof):
        for j in range(2 * ndof):
            block[at(w, row + i * 2 * ndof + j, lane)] = part[i, j]
