"""The stepper of :mod:`integrator` for LANES bodies at once, the step's arithmetic in lanes.

Each lane holds one body and takes its own steps: its own step size, its own accept or
reject, its own Jacobian refreshes, with the same functions as
:func:`integrator.advance_body` in the same order, so every body's result is bit for bit
the one advance_body gives (``tests/physics/test_lane_stepper.py``).  The lanes go in
lockstep through a step, each phase one vectorized call for all of them: the contact
part of the Jacobian and its sum with the smooth part, which each lane keeps in the block
(lane_jacobian.py), the step matrix and its LU factors, the stage increments and values
and the error estimate (solver/step_phases.py at the lanes' width: the very code the
scalar stepper runs at width 1), the right-hand sides at the three stage values
and at the new state and the new state's energy (lanes.py).  The rows of the block hold
each lane's step data between the phases.  What is control (refills, the trial step, the
smooth Jacobian every few steps, accept or reject) runs lane by lane in between.

A lane whose body reaches the end of its interval (or fails) writes it back and takes the
next body from the queue at once, so lanes idle only once the queue is empty; the queue
hands out the bodies likely to take longest first (work_queue.claim_order), so that few of
them are still stepping when it is.  A lane with nothing to do in a phase (its step
already rejected, or no body) is computed too and its result ignored: the vector code
costs the same for all lanes; only when one or two lanes need a right-hand side or a
contact Jacobian are they computed one by one (:func:`dynamics.evaluate`,
:func:`jacobian.contact_jacobian`: the same numbers).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from contractile_gym.physics.model import layout
from contractile_gym.physics.model.drives import MODE_COUPLE, drive_mode
from contractile_gym.physics.model.dynamics import evaluate
from contractile_gym.physics.model.observation import stored_energy
from contractile_gym.physics.solver.block import (
    NM,
    R_D,
    R_MOM,
    R_P,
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
    S_OK,
    S_TL,
    S_Y0,
    S_YNEW,
    copy_rows,
    from_rows,
    jacobian_to_rows,
    moments_to_rows,
    to_rows,
    token,
)
from contractile_gym.physics.solver.borrow import borrowed
from contractile_gym.physics.solver.integrator import (
    COUNT_ACCEPTED,
    COUNT_ENERGY_LIMITED,
    COUNT_ENERGY_REJECTED,
    COUNT_REJECTED,
    H_MIN,
    N_COUNTERS,
    accepted_step,
    begin_call,
    contact_negligible,
    energy_error,
    refresh_smooth_part,
    rejected_step,
    trial_step,
)
from contractile_gym.physics.solver.jacobian import contact_jacobian
from contractile_gym.physics.solver.step_phases import (
    admissible,
    error_estimate,
    factor_step_matrix,
    stage_increment,
    stage_value,
)
from contractile_gym.physics.speed.lane_jacobian import (
    J_MOM0,
    J_NEAR,
    J_NO_CONTACT,
    J_OK,
    J_OUT,
    J_SMOOTH,
    J_SUM,
    N_BLOCK_ROWS,
    NDOF,
    assemble_jacobian_lanes,
    contact_jacobian_lanes,
    y_moments,
)
from contractile_gym.physics.speed.lanes import (
    LANES,
    R_DRIVE_KEY,
    R_E,
    WIDTH,
    evaluate_lanes,
    stored_energy_lanes,
)
from contractile_gym.physics.speed.scalar_rows import failed_count
from contractile_gym.physics.speed.work_queue import claim_body

# a lane's scalars between the phases of a step (columns of `lf` and `li`)
F_T, F_T_END, F_H, F_HH, F_HG, F_E_CUR, F_ECAP, F_EMAG, F_ERR, F_ERR_TEST = range(10)
NF = 10
I_BODY, I_STEPS, I_JUST_REJECTED, I_FRESH, I_LAST, I_OK, I_STATUS, I_CONTACT = range(8)
NIL = 8
NO_BODY = -1
SOFT = token(NDOF)  # a soft body's generalized coordinates, as a type (solver/block.py)


def lanes_fit(iprm: np.ndarray) -> bool:
    """Whether a batch with these integer parameter rows can be stepped in lanes: soft
    disks that share them (exponents and drive kind are constants of a block)."""
    return bool(len(iprm) >= 2 and iprm[0, layout.I_SHAPE] == layout.SHAPE_DISK
                and iprm[0, layout.I_RIGID] == 0 and (iprm == iprm[0]).all())


# each lane's scratch for what stays scalar (the Jacobian's refresh, a right-hand side
# evaluated alone, the energy test): one array per kind with the lane first, so that a
# lane's view is an index, not a reshape; the step's own numbers are rows of the block
@njit(cache=True, error_model="numpy", inline="always")
def _lane_scratch():
    ny = layout.NY
    nq = layout.NQ
    return (np.zeros((LANES, ny)), np.zeros((LANES, ny)), np.zeros((LANES, ny)),
            np.zeros((LANES, ny)), np.zeros((LANES, ny)), np.zeros((LANES, ny)),
            np.zeros((LANES, ny)), np.zeros((LANES, nq, 2 * nq)), np.zeros((LANES, layout.NP)))


@njit(cache=True, error_model="numpy", inline="always")
def _borrow_scratch(sc):
    return (borrowed(sc[0]), borrowed(sc[1]), borrowed(sc[2]), borrowed(sc[3]),
            borrowed(sc[4]), borrowed(sc[5]), borrowed(sc[6]), borrowed(sc[7]),
            borrowed(sc[8]))


@njit(cache=True, error_model="numpy", inline="always")
def _views(sc, lane):
    """(yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free) of a lane."""
    return (sc[0][lane], sc[1][lane], sc[2][lane], sc[3][lane], sc[4][lane], sc[5][lane],
            sc[6][lane], sc[7][lane], sc[8][lane])


@njit(cache=True, error_model="numpy", inline="always")
def _zero_lane(sc, lane):
    for a in (sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], sc[6], sc[8]):
        for i in range(a.shape[1]):
            a[lane, i] = 0.0
    a = sc[7]
    for i in range(a.shape[1]):
        for j in range(a.shape[2]):
            a[lane, i, j] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _mark_open(block, li):
    """S_OK: 1.0 for the lanes whose step goes on (I_OK), for the vector phases' selects."""
    for lane in range(LANES):
        block[S_OK * LANES + lane] = 1.0 if li[lane, I_OK] != 0 else 0.0


@njit(cache=True, error_model="numpy")
def _start(lane, b, t, t_end, state, prm, iprm, verts, drive, tol, h, counters, smooth_age,
           jac_smooth, block, lf, li, ys, counts, ages, sc):
    """Put body b into the lane as advance_body starts it; False if it cannot start
    (its status is then set, as advance_body's would be)."""
    y = ys[lane]
    for i in range(layout.NY):
        y[i] = state[b, i]
    for i in range(N_COUNTERS):
        counts[lane, i] = counters[b, i]
    ages[lane] = smooth_age[b]
    _zero_lane(sc, lane)  # as integrator.scratch gives it
    yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
    li[lane, I_BODY] = b
    lf[lane, F_T] = t[b]
    lf[lane, F_T_END] = t_end[b]
    lf[lane, F_H] = h[b]
    ok, moments, e_cur, ecap, e_mag = begin_call(t[b], t_end[b], h[b], y, prm[b], iprm[b],
                                                 verts[b], drive[b], tol, atol, f0)
    if not ok:
        li[lane, I_STATUS] = layout.STATUS_BAD_INPUT
        return False
    moments_to_rows(WIDTH, block, J_MOM0, lane, moments)
    lf[lane, F_E_CUR] = e_cur
    lf[lane, F_ECAP] = ecap
    lf[lane, F_EMAG] = e_mag
    li[lane, I_STEPS] = 0
    li[lane, I_JUST_REJECTED] = 0
    li[lane, I_FRESH] = 0
    li[lane, I_STATUS] = layout.STATUS_OK
    # the block's per-body rows, and an admissible state for the rounds it sits out
    to_rows(WIDTH, block, R_Y, lane, y, layout.NY)
    block[R_T * LANES + lane] = t[b]
    to_rows(WIDTH, block, S_Y0, lane, y, layout.NY)
    to_rows(WIDTH, block, S_F0, lane, f0, layout.NY)
    to_rows(WIDTH, block, S_ATOL, lane, atol, layout.NY)
    to_rows(WIDTH, block, R_P, lane, prm[b], layout.NP)
    to_rows(WIDTH, block, R_D, lane, drive[b], layout.ND)
    jacobian_to_rows(WIDTH, block, J_SMOOTH, lane, jac_smooth[b], NDOF)
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _finish(lane, t, h, status, state, counters, smooth_age, lf, li, ys, counts, ages):
    """Write the lane's body back (as advance_body's caller does) and free the lane."""
    b = li[lane, I_BODY]
    for i in range(layout.NY):
        state[b, i] = ys[lane, i]
    for i in range(N_COUNTERS):
        counters[b, i] = counts[lane, i]
    smooth_age[b] = ages[lane]
    t[b] = lf[lane, F_T]
    h[b] = lf[lane, F_H]
    status[b] = li[lane, I_STATUS]
    li[lane, I_BODY] = NO_BODY


# below this many lanes to evaluate, one by one is cheaper than all LANES in vectors
FEW_LANES = 2


@njit(cache=True, error_model="numpy")
def _evaluate(block, li, open_lanes, iprm, verts, sc):
    """The right-hand side at the block's states of the lanes whose step goes on (I_OK):
    in vectors for all lanes, or, when only a few need it, lane by lane with
    dynamics.evaluate (the same numbers; the tail of a call, when the queue is empty).
    Returns whether it was in vectors (the block then holds what stored_energy_lanes
    needs)."""
    need = 0
    for lane in range(open_lanes):
        need += li[lane, I_OK] != 0
    if need > FEW_LANES:
        evaluate_lanes(block, iprm[0])
        return True
    for lane in range(open_lanes):
        if li[lane, I_OK] == 0:
            continue
        b = li[lane, I_BODY]
        yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
        for i in range(layout.NY):
            yst[i] = block[(R_Y + i) * LANES + lane]  # (the stage value or the new state)
        _evaluate_one(block, lane, yst, iprm[b], verts[b], f)
    return False


@njit(cache=True, error_model="numpy", inline="always")
def _evaluate_one(block, lane, y, iprm, verts, f):
    o = R_P * LANES + lane
    prm = np.empty(layout.NP)
    drv = np.empty(layout.ND)
    for i in range(layout.NP):
        prm[i] = block[o + i * LANES]
    for i in range(layout.ND):
        drv[i] = block[(R_D + i) * LANES + lane]
    moments = evaluate(block[R_T * LANES + lane], y, prm, iprm, verts, drv, f)
    moments_to_rows(WIDTH, block, R_MOM, lane, moments)
    for i in range(layout.NY):
        block[(R_YDOT + i) * LANES + lane] = f[i]


@njit(cache=True, error_model="numpy")
def _run(next_body, order, fill, t, t_end, state, prm, iprm, verts, drive, tol, h, status, counters,
         max_steps, jac_smooth, smooth_age, block, lf, li, ys, counts, ages, sc):
    """Step bodies from the queue (in ``order``) in the lanes until the queue is empty and
    every lane is done.  ``fill``: how many lanes to fill at the start (the rest as bodies end)."""
    # borrowed: the caller holds all of these for the call (no reference counting)
    order = borrowed(order)
    t = borrowed(t)
    t_end = borrowed(t_end)
    state = borrowed(state)
    prm = borrowed(prm)
    iprm = borrowed(iprm)
    verts = borrowed(verts)
    drive = borrowed(drive)
    h = borrowed(h)
    status = borrowed(status)
    counters = borrowed(counters)
    jac_smooth = borrowed(jac_smooth)
    smooth_age = borrowed(smooth_age)
    block = borrowed(block)
    lf = borrowed(lf)
    li = borrowed(li)
    ys = borrowed(ys)
    counts = borrowed(counts)
    ages = borrowed(ages)
    sc = _borrow_scratch(sc)
    n = state.shape[0]
    ny = layout.NY
    couple = drive_mode(iprm[0, layout.I_DRIVE]) == MODE_COUPLE
    open_lanes = fill  # lanes that may take a body
    for lane in range(LANES):
        li[lane, I_BODY] = NO_BODY
    while True:
        # 1. each lane: the next body where its own is done, then its step up to stage 1
        busy = 0
        contact = 0  # lanes whose Jacobian needs its contact part
        assemble = 0  # lanes whose Jacobian is summed from its parts
        for lane in range(open_lanes):
            while True:
                if li[lane, I_BODY] != NO_BODY:
                    tl = lf[lane, F_T]
                    hl = lf[lane, F_H]
                    if not tl < lf[lane, F_T_END]:
                        li[lane, I_STATUS] = layout.STATUS_OK
                    elif li[lane, I_STEPS] >= max_steps:
                        li[lane, I_STATUS] = layout.STATUS_TOO_MANY_STEPS
                    elif hl < H_MIN * max(1.0, abs(tl)):
                        li[lane, I_STATUS] = layout.STATUS_STEP_TOO_SMALL
                    else:
                        break  # it steps on
                    _finish(lane, t, h, status, state, counters, smooth_age, lf, li, ys,
                            counts, ages)
                b = claim_body(next_body, order)
                while b < n and status[b] != layout.STATUS_OK:
                    b = claim_body(next_body, order)
                if b >= n:
                    break  # the lane stays empty
                if not _start(lane, b, t, t_end, state, prm, iprm, verts, drive, tol, h,
                              counters, smooth_age, jac_smooth, block, lf, li, ys, counts,
                              ages, sc):
                    _finish(lane, t, h, status, state, counters, smooth_age, lf, li, ys,
                            counts, ages)
            b = li[lane, I_BODY]
            li[lane, I_OK] = 0
            if b == NO_BODY:
                continue
            busy += 1
            yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
            tl = lf[lane, F_T]
            hh, last, hg = trial_step(tl, lf[lane, F_T_END], lf[lane, F_H])
            lf[lane, F_HH] = hh
            lf[lane, F_HG] = hg
            li[lane, I_LAST] = last
            block[S_TL * LANES + lane] = tl
            block[S_HH * LANES + lane] = hh
            block[S_HG * LANES + lane] = hg
            li[lane, I_OK] = 1
            li[lane, I_CONTACT] = 0
            block[J_SUM * LANES + lane] = 0.0
            if li[lane, I_FRESH] == 0:  # integrator.refresh_jacobian, in parts
                age = ages[lane]
                refresh_smooth_part(tl, ys[lane], prm[b], iprm[b], verts[b], drive[b], hg,
                                    NDOF, jac_smooth[b], ages[lane:lane + 1], prm_free, fs0,
                                    yst, fs)
                if ages[lane] == 0 and age != 0:  # refreshed
                    jacobian_to_rows(WIDTH, block, J_SMOOTH, lane, jac_smooth[b], NDOF)
                block[J_SUM * LANES + lane] = 1.0
                assemble += 1
                if contact_negligible(ys[lane], prm[b], iprm[b], y_moments(block, lane), hg):
                    block[J_NO_CONTACT * LANES + lane] = 1.0  # in flight
                    li[lane, I_FRESH] = 1
                else:
                    block[J_NO_CONTACT * LANES + lane] = 0.0
                    li[lane, I_CONTACT] = 1
                    contact += 1
        if busy == 0:
            return
        # the contact parts: in lanes near the support (unless only a few lanes need one),
        # else by forward differences, lane by lane; then the sums with the smooth parts
        if contact > 0:
            in_lanes = contact > FEW_LANES
            if in_lanes:
                contact_jacobian_lanes(block, iprm[0])
            for lane in range(open_lanes):
                if li[lane, I_CONTACT] == 0:
                    continue
                if in_lanes and block[J_NEAR * LANES + lane] != 0.0:
                    ok = block[J_OK * LANES + lane] != 0.0
                else:
                    b = li[lane, I_BODY]
                    jac_contact = _views(sc, lane)[7]
                    ok = contact_jacobian(ys[lane], prm[b], iprm[b], verts[b],
                                          y_moments(block, lane), NDOF, jac_contact)
                    jacobian_to_rows(WIDTH, block, J_OUT, lane, jac_contact, NDOF)
                li[lane, I_FRESH] = ok
                li[lane, I_OK] = ok
        if assemble > 0:
            assemble_jacobian_lanes(block)
        # the step matrices, and stage 0 (from f(y)): in lanes
        factor_step_matrix(WIDTH, SOFT, block)
        for lane in range(LANES):
            if block[S_FOK * LANES + lane] == 0.0:
                li[lane, I_OK] = 0
        _mark_open(block, li)
        stage_increment(WIDTH, SOFT, block, 0)
        stage_value(WIDTH, block, 1)
        # 2. stages 1-3: the right-hand sides, then the increments, in lanes
        for s in range(1, 4):
            _evaluate(block, li, open_lanes, iprm, verts, sc)
            admissible(WIDTH, block)
            for lane in range(open_lanes):
                if li[lane, I_OK] != 0:
                    li[lane, I_OK] = block[S_ADM * LANES + lane] != 0.0
            _mark_open(block, li)
            stage_increment(WIDTH, SOFT, block, s)
            if s < 3:
                stage_value(WIDTH, block, s + 1)
        # 3. the error test; where it passes, the new state goes into the block
        error_estimate(WIDTH, block, tol, couple)
        passed = 0
        for lane in range(open_lanes):
            if li[lane, I_BODY] == NO_BODY:
                continue
            lf[lane, F_ERR] = math.inf
            lf[lane, F_ERR_TEST] = math.inf  # err before the energy test (the counters)
            if li[lane, I_OK] == 0:
                continue
            err = block[S_ERR * LANES + lane]
            lf[lane, F_ERR] = err
            ok = math.isfinite(err)
            li[lane, I_OK] = ok
            if ok and err <= 1.0:
                copy_rows(WIDTH, block, S_YNEW, R_Y, lane, ny)
                block[R_T * LANES + lane] = lf[lane, F_T] + lf[lane, F_HH]
                passed += 1
        # the new states' right-hand sides and, in vectors, their energies
        in_lanes = False
        if passed > 0:
            in_lanes = _evaluate(block, li, open_lanes, iprm, verts, sc)
            admissible(WIDTH, block)
            if in_lanes:
                stored_energy_lanes(block, iprm[0])
        # 4. each lane: the new state's energy test, then accept or reject
        for lane in range(open_lanes):
            b = li[lane, I_BODY]
            if b == NO_BODY:
                continue
            y = ys[lane]
            yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
            ok = li[lane, I_OK] != 0
            err = lf[lane, F_ERR]
            err_error_test = lf[lane, F_ERR_TEST]
            hh = lf[lane, F_HH]
            tl = lf[lane, F_T]
            if ok and err <= 1.0:
                ok = block[S_ADM * LANES + lane] != 0.0
                e_cur = lf[lane, F_E_CUR]
                e_new = e_cur
                err_error_test = err
                if ok:
                    from_rows(WIDTH, block, S_YNEW, lane, ynew, ny)
                    if in_lanes:
                        e_new = block[R_E * LANES + lane]
                    else:
                        e_new = stored_energy(tl + hh, ynew, prm[b], iprm[b], verts[b],
                                              drive[b])
                    ok = math.isfinite(e_new)
                if ok:
                    err = energy_error(err, e_new, e_cur, y, ynew, hh, lf[lane, F_ECAP],
                                       lf[lane, F_EMAG])
                if ok and err <= 1.0:
                    copy_rows(WIDTH, block, R_MOM, J_MOM0, lane, NM)
                    lf[lane, F_E_CUR] = e_new
                    li[lane, I_FRESH] = 0
                    ages[lane] += 1
                    last = li[lane, I_LAST] != 0
                    lf[lane, F_T] = lf[lane, F_T_END] if last else tl + hh
                    for i in range(ny):
                        y[i] = ynew[i]
                    to_rows(WIDTH, block, S_Y0, lane, ynew, ny)
                    copy_rows(WIDTH, block, R_YDOT, S_F0, lane, ny)
                    li[lane, I_STEPS] += 1
                    counts[lane, COUNT_ACCEPTED] += 1
                    if err > err_error_test:
                        counts[lane, COUNT_ENERGY_LIMITED] += 1
                    lf[lane, F_H] = accepted_step(err, hh, lf[lane, F_H], last,
                                                  li[lane, I_JUST_REJECTED] != 0)
                    li[lane, I_JUST_REJECTED] = 0
                    continue
            counts[lane, COUNT_REJECTED] += 1
            if ok and err_error_test <= 1.0:
                counts[lane, COUNT_ENERGY_REJECTED] += 1
            li[lane, I_JUST_REJECTED] = 1
            lf[lane, F_H] = rejected_step(ok, err, hh)


@njit(cache=True, error_model="numpy", inline="always")
def advance_in_lanes(next_body, order, fill, t, t_end, state, prm, iprm, verts, drive, tol,
                     h, status, counters, max_steps, jac_smooth, smooth_age):
    """One worker: LANES lanes fed from the queue ``next_body`` (its arrays allocated here,
    so that :func:`_run`'s borrowed views stay valid)."""
    block = np.zeros(N_BLOCK_ROWS * LANES)
    block[R_DRIVE_KEY * LANES:(R_DRIVE_KEY + 1) * LANES] = np.nan  # no drive known yet
    lf = np.zeros((LANES, NF))
    li = np.zeros((LANES, NIL), np.int64)
    ys = np.zeros((LANES, layout.NY))
    counts = np.zeros((LANES, N_COUNTERS), np.int64)
    ages = np.zeros(LANES, np.int64)
    sc = _lane_scratch()
    _run(next_body, order, min(max(fill, 1), LANES), t, t_end, state, prm, iprm, verts, drive, tol,
         h, status, counters, max_steps, jac_smooth, smooth_age, block, lf, li, ys,
         counts, ages, sc)


@njit(cache=True, error_model="numpy", parallel=True)
def advance_lanes(t, t_end, state, prm, iprm, verts, drive, tol, h, status, counters,
                  max_steps, jac_smooth, smooth_age, order, lane_fill):
    """:func:`scalar_rows.advance_parallel` in lanes: every body b from t[b] to t_end[b];
    returns the failed count.  The bodies must fit (:func:`lanes_fit`); they are claimed in
    ``order`` (a permutation: work_queue.claim_order).  ``lane_fill``:
    lanes a worker fills (1..LANES; bodies / threads spreads a small batch over the
    threads)."""
    n = state.shape[0]
    fill = min(max(lane_fill, 1), LANES)
    next_body = np.zeros(1, np.int64)
    # one worker per `fill` bodies: each thread's first worker drains the queue, its others
    # find it empty (the thread count itself is not a constant numba can cache)
    for _ in prange((n + fill - 1) // fill):
        if next_body[0] < n:  # only a shortcut: the queue decides
            advance_in_lanes(next_body, order, fill, t, t_end, state, prm, iprm, verts, drive,
                             tol, h, status, counters, max_steps, jac_smooth, smooth_age)
    return failed_count(status)
