"""The phases of a ROS34PW2 step over a block of bodies: one source for every width.

The step's Jacobian from its parts, the step matrix and its LU factors, the stage values
and increments, the error estimate and the admissibility test of a right-hand side, for
every lane of a block (:mod:`block`).  The stepper (speed/lane_stepper.py) runs them on a
block of width 1 for one body at a time and on blocks of LANES soft disks at once; each
lane's numbers are the same either way (``tests/physics/test_step_phases.py``).

Every function takes the block's width ``w``, the kind of body (:mod:`bodies`: the
layout of its state) and the bodies' number of generalized coordinates ``nd`` as tokens
(:func:`block.token`; ``nd`` may also be a plain integer), so that each compiled kernel
has them as constants: the loops over the coordinates then
unroll and the loop over the lanes, innermost, vectorizes.  What makes that possible:

* lanes differ only in their numbers, never in the path: a pivot row is chosen by
  selects (the first largest, as partial pivoting does), rows are swapped by selects,
  and a lane whose matrix is singular (or whose step has already failed) computes on;
  the stepper ignores what such a lane gets;
* short loops of constant length and no calls that stay calls inside a lane loop.

With J = [[0, I], [Jq, Jv]] (qdot = v exactly), each stage's linear system
(I - h gamma J) k = r reduces to the ndof x ndof Schur complement
S = I - h gamma Jv - (h gamma)^2 Jq:  S k_v = r_v + h gamma Jq r_q,  k_q = r_q + h gamma k_v;
the other components (relaxed shape, energy integrals) are explicit: k = h f.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from contractile_gym.physics.solver import bodies
from contractile_gym.physics.solver.block import NQ as NQ_ROWS
from contractile_gym.physics.solver.block import NYB as STAGE_STRIDE
from contractile_gym.physics.solver.block import (
    R_MOM,
    R_T,
    R_Y,
    R_YDOT,
    S_ADM,
    S_ATOL,
    S_ERR,
    S_F0,
    S_FOK,
    S_HG,
    S_HH,
    S_JAC,
    S_JC,
    S_JS,
    S_K,
    S_LIN,
    S_NO_CONTACT,
    S_OK,
    S_PIV,
    S_SMAT,
    S_SUM,
    S_TL,
    S_Y0,
    S_YNEW,
    at,
    count,
)

# ROS34PW2 (Rang & Angermann 2005): 4 stages, order 3, embedded order 2
GAMMA = 0.435866521508459
ALPHA = np.array((
    (0.0, 0.0, 0.0),
    (0.87173304301691801, 0.0, 0.0),
    (0.84457060015369423, -0.11299064236484185, 0.0),
    (0.0, 0.0, 1.0),
))
GAMMAS = np.array((
    (0.0, 0.0, 0.0),
    (-0.87173304301691801, 0.0, 0.0),
    (-0.90338057013044082, 0.054180672388095326, 0.0),
    (0.24212380706095346, -1.2232505839045147, 0.54526025533510214),
))
B = np.array((0.24212380706095346, -1.2232505839045147, 1.5452602553351020, 0.435866521508459))
B_HAT = np.array((0.37810903145819369, -0.096042292212423178, 0.5, 0.2179332607542295))
C = np.array((0.0, 0.87173304301691801, 0.73157995778885238, 1.0))


@njit(cache=True, error_model="numpy")
def assemble_jacobian(w, nd, block):
    """The step's Jacobian S_JAC = its contact part (S_JC, or zeros where S_NO_CONTACT: in
    flight) + its smooth part (S_JS), in the lanes marked S_SUM; the others keep theirs."""
    n = count(nd)
    if len(w) == 1:  # one lane: its flags read once (the same sums)
        if block[S_SUM] != 0.0:
            in_flight = block[S_NO_CONTACT] != 0.0
            for c in range(2 * n * n):
                contact = 0.0 if in_flight else block[S_JC + c]
                block[S_JAC + c] = contact + block[S_JS + c]
        return
    lanes = min(len(w), block.shape[0])  # opaque to the compiler: vector code, not unrolled
    for c in range(2 * n * n):
        for lane in range(lanes):
            in_flight = block[at(w, S_NO_CONTACT, lane)] != 0.0
            contact = 0.0 if in_flight else block[at(w, S_JC + c, lane)]
            total = contact + block[at(w, S_JS + c, lane)]
            keep = block[at(w, S_JAC + c, lane)]
            summed = block[at(w, S_SUM, lane)] != 0.0
            block[at(w, S_JAC + c, lane)] = total if summed else keep


@njit(cache=True, error_model="numpy", inline="always")
def _eliminate(w, block, lane, k, n):
    """Column k of the LU factorization with partial pivoting, for one lane; returns
    whether its pivot is non-zero."""
    # the pivot: the first row of the largest |a[i, k]|, i >= k
    p = float(k)
    big = abs(block[at(w, S_SMAT + k * n + k, lane)])
    for i in range(k + 1, n):
        a = abs(block[at(w, S_SMAT + i * n + k, lane)])
        p = float(i) if a > big else p
        big = a if a > big else big
    block[at(w, S_PIV + k, lane)] = p
    if len(w) == 1:  # one lane: no lanes to keep in step, so only a row that moves is swapped
        if p != float(k):
            pi = int(p)
            for j in range(n):
                akj = block[at(w, S_SMAT + k * n + j, lane)]
                block[at(w, S_SMAT + k * n + j, lane)] = block[at(w, S_SMAT + pi * n + j, lane)]
                block[at(w, S_SMAT + pi * n + j, lane)] = akj
    else:
        for i in range(k + 1, n):  # the swap, by selects
            for j in range(n):
                akj = block[at(w, S_SMAT + k * n + j, lane)]
                aij = block[at(w, S_SMAT + i * n + j, lane)]
                block[at(w, S_SMAT + k * n + j, lane)] = aij if p == float(i) else akj
                block[at(w, S_SMAT + i * n + j, lane)] = akj if p == float(i) else aij
    for i in range(k + 1, n):
        block[at(w, S_SMAT + i * n + k, lane)] /= block[at(w, S_SMAT + k * n + k, lane)]
        for j in range(k + 1, n):
            block[at(w, S_SMAT + i * n + j, lane)] -= (
                block[at(w, S_SMAT + i * n + k, lane)] * block[at(w, S_SMAT + k * n + j, lane)])
    return big > 0.0


@njit(cache=True, error_model="numpy")
def factor_step_matrix(w, nd, block):
    """S = I - hg Jv - hg^2 Jq (from S_JAC and S_HG) into S_SMAT, LU-factored with partial
    pivoting, the pivots into S_PIV, and S_FOK 1.0 where it is regular."""
    n = count(nd)
    for lane in range(len(w)):
        hg = block[at(w, S_HG, lane)]
        for i in range(n):
            for j in range(n):
                block[at(w, S_SMAT + i * n + j, lane)] = (
                    (1.0 if i == j else 0.0) - hg * block[at(w, S_JAC + i * 2 * n + n + j, lane)]
                    - hg * hg * block[at(w, S_JAC + i * 2 * n + j, lane)])
        # the columns one by one, each with its k a constant where n is (no loop left in
        # the lane's)
        regular = _eliminate(w, block, lane, 0, n)
        for k in range(1, NQ_ROWS):
            if k < n:
                regular &= _eliminate(w, block, lane, k, n)
        block[at(w, S_FOK, lane)] = 1.0 if regular else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _solve(w, block, lane, rhs, n):
    """Solve with the lane's S_SMAT and S_PIV (:func:`factor_step_matrix`), in place of its
    n rows from ``rhs``."""
    for k in range(n):
        p = block[at(w, S_PIV + k, lane)]
        if len(w) == 1:  # (see _eliminate)
            if p != float(k):
                pi = int(p)
                bk = block[at(w, rhs + k, lane)]
                block[at(w, rhs + k, lane)] = block[at(w, rhs + pi, lane)]
                block[at(w, rhs + pi, lane)] = bk
            continue
        for i in range(k + 1, n):
            bk = block[at(w, rhs + k, lane)]
            bi = block[at(w, rhs + i, lane)]
            block[at(w, rhs + k, lane)] = bi if p == float(i) else bk
            block[at(w, rhs + i, lane)] = bk if p == float(i) else bi
    for i in range(n):
        acc = block[at(w, rhs + i, lane)]
        for j in range(i):
            acc -= block[at(w, S_SMAT + i * n + j, lane)] * block[at(w, rhs + j, lane)]
        block[at(w, rhs + i, lane)] = acc
    for i in range(n - 1, -1, -1):
        acc = block[at(w, rhs + i, lane)]
        for j in range(i + 1, n):
            acc -= block[at(w, S_SMAT + i * n + j, lane)] * block[at(w, rhs + j, lane)]
        block[at(w, rhs + i, lane)] = acc / block[at(w, S_SMAT + i * n + i, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def _stage_increment(w, kind, nd, block, s, f_row):
    n = count(nd)
    ny = bodies.state_size(kind)
    v0 = bodies.velocity_row(kind)
    uq = S_LIN
    uv = S_LIN + n
    rq = S_LIN + 2 * n
    rv = S_LIN + 3 * n
    for lane in range(len(w)):
        hh = block[at(w, S_HH, lane)]
        hg = block[at(w, S_HG, lane)]
        for i in range(n):
            aq = 0.0
            av = 0.0
            for j in range(s):
                aq += GAMMAS[s, j] * block[at(w, S_K + j * STAGE_STRIDE + i, lane)]
                av += GAMMAS[s, j] * block[at(w, S_K + j * STAGE_STRIDE + v0 + i, lane)]
            block[at(w, uq + i, lane)] = aq
            block[at(w, uv + i, lane)] = av
        for i in range(n):
            acc = block[at(w, f_row + v0 + i, lane)]
            for j in range(n):
                acc += (block[at(w, S_JAC + i * 2 * n + j, lane)] * block[at(w, uq + j, lane)]
                        + block[at(w, S_JAC + i * 2 * n + n + j, lane)]
                        * block[at(w, uv + j, lane)])
            block[at(w, rq + i, lane)] = hh * (block[at(w, f_row + i, lane)]
                                               + block[at(w, uv + i, lane)])
            block[at(w, rv + i, lane)] = hh * acc
        for i in range(n):
            acc = block[at(w, rv + i, lane)]
            for j in range(n):
                acc += hg * block[at(w, S_JAC + i * 2 * n + j, lane)] * block[at(w, rq + j, lane)]
            block[at(w, uv + i, lane)] = acc
        _solve(w, block, lane, uv, n)
        for i in range(ny):
            block[at(w, S_K + s * STAGE_STRIDE + i, lane)] = hh * block[at(w, f_row + i, lane)]
        for i in range(n):
            v = block[at(w, uv + i, lane)]
            block[at(w, S_K + s * STAGE_STRIDE + v0 + i, lane)] = v
            block[at(w, S_K + s * STAGE_STRIDE + i, lane)] = block[at(w, rq + i, lane)] + hg * v


@njit(cache=True, error_model="numpy")
def stage_increment(w, kind, nd, block, s):
    """k_s into S_K from f = f(Y_s) (S_F0 at stage 0, where Y_0 = y; R_YDOT after), the
    Jacobian S_JAC and the factored step matrix:
    (I - h gamma J) k_s = h f + h J sum_j gamma_sj k_j on (q, qdot), k_s = h f elsewhere."""
    # s a constant in each copy: every row index of the lane loop is then a constant
    if s == 0:
        _stage_increment(w, kind, nd, block, 0, S_F0)
    elif s == 1:
        _stage_increment(w, kind, nd, block, 1, R_YDOT)
    elif s == 2:
        _stage_increment(w, kind, nd, block, 2, R_YDOT)
    else:
        _stage_increment(w, kind, nd, block, 3, R_YDOT)


@njit(cache=True, error_model="numpy")
def stage_value(w, kind, block, s):
    """Y_s = y + sum_j alpha_sj k_j into R_Y and its time t + c_s hh into R_T, for every
    lane whose step goes on (S_OK); the other lanes keep theirs (an admissible state to
    evaluate while they wait)."""
    s = min(max(s, 1), 3)
    c = C[s]
    for lane in range(len(w)):
        on = block[at(w, S_OK, lane)] != 0.0
        for i in range(bodies.state_size(kind)):
            acc = block[at(w, S_Y0 + i, lane)]
            for j in range(3):  # j < s: a select, so that the loop has one path
                term = acc + ALPHA[s, j] * block[at(w, S_K + j * STAGE_STRIDE + i, lane)]
                acc = term if j < s else acc
            block[at(w, R_Y + i, lane)] = acc if on else block[at(w, R_Y + i, lane)]
        t_stage = block[at(w, S_TL, lane)] + c * block[at(w, S_HH, lane)]
        block[at(w, R_T, lane)] = t_stage if on else block[at(w, R_T, lane)]


@njit(cache=True, error_model="numpy", inline="always")
def _solution_at(w, block, lane, i):
    """(y_i, ynew_i, its error estimate e); ynew_i into S_YNEW."""
    y = block[at(w, S_Y0 + i, lane)]
    acc = y
    e = 0.0
    for s in range(4):
        ks = block[at(w, S_K + s * STAGE_STRIDE + i, lane)]
        acc += B[s] * ks
        e += (B[s] - B_HAT[s]) * ks
    block[at(w, S_YNEW + i, lane)] = acc
    return y, acc, e


@njit(cache=True, error_model="numpy", inline="always")
def _ratio(w, block, lane, i, tol):
    y, ynew, e = _solution_at(w, block, lane, i)
    return abs(e) / (block[at(w, S_ATOL + i, lane)] + tol * max(abs(y), abs(ynew)))


@njit(cache=True, error_model="numpy", inline="always")
def _energy_ratio(w, block, lane, i, tol):
    """The energy integrals' ratio: relative to this step's increment, never to the
    running total (which would let their error grow with it); and their error estimate."""
    y, ynew, e = _solution_at(w, block, lane, i)
    return abs(e) / (block[at(w, S_ATOL + i, lane)] + tol * abs(ynew - y)), e


@njit(cache=True, error_model="numpy")
def error_estimate(w, kind, block, tol, couple):
    """The order-3 solution into S_YNEW, the weighted norm of its error estimate into
    S_ERR.  (The components in index order, in short loops the compiler unrolls: a loop
    left in the lane loop stops vectorizing.)"""
    zw = bodies.work_row(kind)
    zd = bodies.dissipated_row(kind)
    v0 = bodies.velocity_row(kind)
    g0, g1 = bodies.shape_rows(kind)
    for lane in range(len(w)):
        err = 0.0
        for i in range(v0):
            err = max(err, _ratio(w, block, lane, i, tol))
        for i in range(v0, g0):
            err = max(err, _ratio(w, block, lane, i, tol))
        for i in range(g0, g1):
            # the relaxed shape counts in couple mode only (a select: one path)
            ratio = _ratio(w, block, lane, i, tol)
            err = max(err, ratio) if couple else err
        ratio_d, e_d = _energy_ratio(w, block, lane, zd, tol)
        err = max(err, ratio_d)
        ratio_w, e_w = _energy_ratio(w, block, lane, zw, tol)
        err = max(err, ratio_w)
        e_net = 0.0
        e_net += -e_d
        e_net += e_w
        # work - dissipation, what the balance sees: mu_v |X|^2 is in both and cancels
        # there, so it must not loosen this test
        d_net = ((block[at(w, S_YNEW + zw, lane)] - block[at(w, S_Y0 + zw, lane)])
                 - (block[at(w, S_YNEW + zd, lane)] - block[at(w, S_Y0 + zd, lane)]))
        block[at(w, S_ERR, lane)] = max(err, abs(e_net) / (block[at(w, S_ATOL + zw, lane)]
                                                           + tol * abs(d_net)))


@njit(cache=True, error_model="numpy")
def admissible(w, kind, block):
    """S_ADM 1.0 where the right-hand side in the block is admissible: dmin (R_MOM) > 0
    and every component of dy/dt (R_YDOT) finite (f - f is 0 for a finite f and NaN
    otherwise, so the sum is 0 exactly if all are)."""
    for lane in range(len(w)):
        acc = 0.0
        for i in range(bodies.state_size(kind)):
            f = block[at(w, R_YDOT + i, lane)]
            acc += f - f
        ok = acc == 0.0 and block[at(w, R_MOM, lane)] > 0.0
        block[at(w, S_ADM, lane)] = 1.0 if ok else 0.0
