"""A step's linear algebra and error estimate for LANES bodies at once, in SIMD lanes.

The lane stepper (lane_stepper.py) keeps each lane's step data in rows of the block of
:mod:`lanes` (``block[row * LANES + lane]``), after the right-hand side's rows: the state
at the start of the step, its derivative, the stage increments, the Jacobian, the step
matrix and its pivots.  The functions here are :mod:`integrator`'s phases of a step for
every lane, with the loops over the lanes innermost so that LLVM vectorizes them; each
does a lane's operations in the order of the scalar function it names, so the results are
bit for bit the same (``tests/physics/test_lane_algebra.py``).

Lanes differ only in their numbers, never in the path: a pivot row is chosen by selects
(the first largest, as :func:`integrator._lu_factor`), rows are swapped by selects, and a
lane whose matrix is singular (or whose step has already failed) computes on; the
stepper ignores what such a lane gets.  Only soft disks take lanes (ndof = 5).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from contractile_gym.physics.model import layout
from contractile_gym.physics.solver.integrator import ALPHA, B_HAT, GAMMAS, B, C
from contractile_gym.physics.speed.lanes import LANES, N_ROWS, R_MOM, R_T, R_Y, R_YDOT

NDOF = 5  # a soft body's generalized coordinates
NYL = layout.NY

# --- the stepper's rows, after the right-hand side's ------------------------------------
S_Y0 = N_ROWS  # the lane's state y at the start of the step (NY rows)
S_F0 = S_Y0 + NYL  # f(y) (NY rows)
S_K = S_F0 + NYL  # the stage increments k_s (4 x NY rows, stage-major)
S_YNEW = S_K + 4 * NYL  # the order-3 solution (NY rows)
S_ATOL = S_YNEW + NYL  # absolute tolerances (NY rows)
S_JAC = S_ATOL + NYL  # d(accelerations)/d(q, qdot), row-major (NDOF x 2 NDOF rows)
S_SMAT = S_JAC + 2 * NDOF * NDOF  # the step matrix, LU-factored in place (NDOF x NDOF)
S_PIV = S_SMAT + NDOF * NDOF  # its pivot rows, as floats (NDOF rows)
S_LIN = S_PIV + NDOF  # a stage's uq, uv, rq, rv (4 x NDOF rows)
S_TL = S_LIN + 4 * NDOF  # the lane's time t
S_HH = S_TL + 1  # the step tried, hh
S_HG = S_HH + 1  # hh gamma
S_OK = S_HG + 1  # 1.0 where the lane's step goes on, else 0.0
S_FOK = S_OK + 1  # out: 1.0 where the step matrix is regular
S_BIG = S_FOK + 1  # scratch of the pivot search
S_ACC = S_BIG + 1  # scratch of a stage value
S_ERR = S_ACC + 1  # out: the error estimate's norm
S_ADM = S_ERR + 1  # out (admissible_lanes): 1.0 where the right-hand side is admissible
N_STEP_ROWS = S_ADM + 1


@njit(cache=True, error_model="numpy", inline="always")
def _at(row, lane):
    # unsigned: numba adds no negative-index wraparound, whose select would hide from the
    # vectorizer that the rows of a loop do not overlap
    return np.uint64(row * LANES + lane)


@njit(cache=True, error_model="numpy", inline="always")
def _eliminate(block, lane, k):
    """Column k of :func:`integrator._lu_factor` for one lane; returns whether its pivot
    is non-zero."""
    n = NDOF
    # the pivot: the first row of the largest |a[i, k]|, i >= k
    p = float(k)
    big = abs(block[_at(S_SMAT + k * n + k, lane)])
    for i in range(k + 1, n):
        a = abs(block[_at(S_SMAT + i * n + k, lane)])
        p = float(i) if a > big else p
        big = a if a > big else big
    block[_at(S_PIV + k, lane)] = p
    for i in range(k + 1, n):  # the swap, by selects
        for j in range(n):
            akj = block[_at(S_SMAT + k * n + j, lane)]
            aij = block[_at(S_SMAT + i * n + j, lane)]
            block[_at(S_SMAT + k * n + j, lane)] = aij if p == float(i) else akj
            block[_at(S_SMAT + i * n + j, lane)] = akj if p == float(i) else aij
    for i in range(k + 1, n):
        block[_at(S_SMAT + i * n + k, lane)] /= block[_at(S_SMAT + k * n + k, lane)]
        for j in range(k + 1, n):
            block[_at(S_SMAT + i * n + j, lane)] -= (
                block[_at(S_SMAT + i * n + k, lane)] * block[_at(S_SMAT + k * n + j, lane)])
    return big > 0.0


@njit(cache=True, error_model="numpy")
def factor_step_matrix_lanes(block):
    """:func:`integrator.factor_step_matrix` (ndof 5) for every lane: S = I - hg Jv - hg^2 Jq
    into S_SMAT, LU-factored with partial pivoting as :func:`integrator._lu_factor`, the
    pivots into S_PIV, and S_FOK 1.0 where it is regular."""
    n = NDOF
    for lane in range(LANES):
        hg = block[_at(S_HG, lane)]
        for i in range(n):
            for j in range(n):
                block[_at(S_SMAT + i * n + j, lane)] = (
                    (1.0 if i == j else 0.0) - hg * block[_at(S_JAC + i * 2 * n + n + j, lane)]
                    - hg * hg * block[_at(S_JAC + i * 2 * n + j, lane)])
        # the columns one by one, each with its k a constant (no loop left in the lane's)
        regular = _eliminate(block, lane, 0)
        regular &= _eliminate(block, lane, 1)
        regular &= _eliminate(block, lane, 2)
        regular &= _eliminate(block, lane, 3)
        regular &= _eliminate(block, lane, 4)
        block[_at(S_FOK, lane)] = 1.0 if regular else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _solve_lane(block, lane, rhs):
    """:func:`integrator._lu_solve` with the lane's S_SMAT and S_PIV, in place of its NDOF
    rows from ``rhs``."""
    n = NDOF
    for k in range(n):
        p = block[_at(S_PIV + k, lane)]
        for i in range(k + 1, n):
            bk = block[_at(rhs + k, lane)]
            bi = block[_at(rhs + i, lane)]
            block[_at(rhs + k, lane)] = bi if p == float(i) else bk
            block[_at(rhs + i, lane)] = bk if p == float(i) else bi
    for i in range(n):
        acc = block[_at(rhs + i, lane)]
        for j in range(i):
            acc -= block[_at(S_SMAT + i * n + j, lane)] * block[_at(rhs + j, lane)]
        block[_at(rhs + i, lane)] = acc
    for i in range(n - 1, -1, -1):
        acc = block[_at(rhs + i, lane)]
        for j in range(i + 1, n):
            acc -= block[_at(S_SMAT + i * n + j, lane)] * block[_at(rhs + j, lane)]
        block[_at(rhs + i, lane)] = acc / block[_at(S_SMAT + i * n + i, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def _stage_increment(block, s, f_row):
    n = NDOF
    uq = S_LIN
    uv = S_LIN + n
    rq = S_LIN + 2 * n
    rv = S_LIN + 3 * n
    for lane in range(LANES):
        hh = block[_at(S_HH, lane)]
        hg = block[_at(S_HG, lane)]
        for i in range(n):
            aq = 0.0
            av = 0.0
            for j in range(s):
                aq += GAMMAS[s, j] * block[_at(S_K + j * NYL + layout.Q_X + i, lane)]
                av += GAMMAS[s, j] * block[_at(S_K + j * NYL + layout.V_X + i, lane)]
            block[_at(uq + i, lane)] = aq
            block[_at(uv + i, lane)] = av
        for i in range(n):
            acc = block[_at(f_row + layout.V_X + i, lane)]
            for j in range(n):
                acc += (block[_at(S_JAC + i * 2 * n + j, lane)] * block[_at(uq + j, lane)]
                        + block[_at(S_JAC + i * 2 * n + n + j, lane)] * block[_at(uv + j, lane)])
            block[_at(rq + i, lane)] = hh * (block[_at(f_row + layout.Q_X + i, lane)]
                                             + block[_at(uv + i, lane)])
            block[_at(rv + i, lane)] = hh * acc
        for i in range(n):
            acc = block[_at(rv + i, lane)]
            for j in range(n):
                acc += hg * block[_at(S_JAC + i * 2 * n + j, lane)] * block[_at(rq + j, lane)]
            block[_at(uv + i, lane)] = acc
        _solve_lane(block, lane, uv)
        for i in range(NYL):
            block[_at(S_K + s * NYL + i, lane)] = hh * block[_at(f_row + i, lane)]
        for i in range(n):
            v = block[_at(uv + i, lane)]
            block[_at(S_K + s * NYL + layout.V_X + i, lane)] = v
            block[_at(S_K + s * NYL + layout.Q_X + i, lane)] = block[_at(rq + i, lane)] + hg * v


@njit(cache=True, error_model="numpy")
def stage_increment_lanes(block, s):
    """:func:`integrator.stage_increment` (ndof 5) for every lane: k_s into S_K from
    f = f(Y_s) (S_F0 at stage 0, where Y_0 = y; R_YDOT after), the Jacobian S_JAC and
    the factored step matrix."""
    # s a constant in each copy: every row index of the lane loop is then a constant
    if s == 0:
        _stage_increment(block, 0, S_F0)
    elif s == 1:
        _stage_increment(block, 1, R_YDOT)
    elif s == 2:
        _stage_increment(block, 2, R_YDOT)
    else:
        _stage_increment(block, 3, R_YDOT)


@njit(cache=True, error_model="numpy")
def stage_value_lanes(block, s):
    """:func:`integrator.stage_value` for every lane whose step goes on (S_OK): Y_s into
    R_Y and its time t + c_s hh into R_T; the other lanes keep theirs (an admissible
    state to evaluate while they wait)."""
    s = min(max(s, 1), 3)
    c = C[s]
    for lane in range(LANES):
        on = block[_at(S_OK, lane)] != 0.0
        for i in range(NYL):
            acc = block[_at(S_Y0 + i, lane)]
            for j in range(3):  # j < s: a select, so that the loop has one path
                term = acc + ALPHA[s, j] * block[_at(S_K + j * NYL + i, lane)]
                acc = term if j < s else acc
            block[_at(R_Y + i, lane)] = acc if on else block[_at(R_Y + i, lane)]
        t_stage = block[_at(S_TL, lane)] + c * block[_at(S_HH, lane)]
        block[_at(R_T, lane)] = t_stage if on else block[_at(R_T, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def _solution_at(block, lane, i):
    """(y_i, ynew_i, its error estimate e); ynew_i into S_YNEW."""
    y = block[_at(S_Y0 + i, lane)]
    acc = y
    e = 0.0
    for s in range(4):
        ks = block[_at(S_K + s * NYL + i, lane)]
        acc += B[s] * ks
        e += (B[s] - B_HAT[s]) * ks
    block[_at(S_YNEW + i, lane)] = acc
    return y, acc, e


@njit(cache=True, error_model="numpy", inline="always")
def _ratio(block, lane, i, tol):
    y, ynew, e = _solution_at(block, lane, i)
    return abs(e) / (block[_at(S_ATOL + i, lane)] + tol * max(abs(y), abs(ynew)))


@njit(cache=True, error_model="numpy", inline="always")
def _energy_ratio(block, lane, i, tol):
    """The energy integrals' ratio: relative to this step's increment, never to the
    running total; and their error estimate."""
    y, ynew, e = _solution_at(block, lane, i)
    return abs(e) / (block[_at(S_ATOL + i, lane)] + tol * abs(ynew - y)), e


@njit(cache=True, error_model="numpy")
def error_estimate_lanes(block, tol, couple):
    """:func:`integrator.error_estimate` for every lane: the order-3 solution into S_YNEW,
    the weighted norm of its error estimate into S_ERR.  (The components in index order,
    in short loops the compiler unrolls: a loop left in the lane loop stops vectorizing.)"""
    w = layout.Z_WORK
    d = layout.Z_DISSIPATED
    for lane in range(LANES):
        err = 0.0
        for i in range(layout.V_X):
            err = max(err, _ratio(block, lane, i, tol))
        for i in range(layout.V_X, layout.G_TH):
            err = max(err, _ratio(block, lane, i, tol))
        for i in range(layout.G_TH, layout.G_CH + 1):
            # the relaxed shape counts in couple mode only (a select: one path)
            ratio = _ratio(block, lane, i, tol)
            err = max(err, ratio) if couple else err
        ratio_d, e_d = _energy_ratio(block, lane, d, tol)
        err = max(err, ratio_d)
        ratio_w, e_w = _energy_ratio(block, lane, w, tol)
        err = max(err, ratio_w)
        e_net = 0.0
        e_net += -e_d
        e_net += e_w
        d_net = ((block[_at(S_YNEW + w, lane)] - block[_at(S_Y0 + w, lane)])
                 - (block[_at(S_YNEW + d, lane)] - block[_at(S_Y0 + d, lane)]))
        block[_at(S_ERR, lane)] = max(err, abs(e_net) / (block[_at(S_ATOL + w, lane)]
                                                         + tol * abs(d_net)))


@njit(cache=True, error_model="numpy")
def admissible_lanes(block):
    """S_ADM 1.0 where the right-hand side in the block is admissible: dmin > 0 and every
    component of dy/dt finite (the stepper's test after each evaluation, for all lanes;
    f - f is 0 for a finite f and NaN otherwise, so the sum is 0 exactly if all are)."""
    for lane in range(LANES):
        acc = 0.0
        for i in range(NYL):
            f = block[_at(R_YDOT + i, lane)]
            acc += f - f
        ok = acc == 0.0 and block[_at(R_MOM, lane)] > 0.0
        block[_at(S_ADM, lane)] = 1.0 if ok else 0.0
