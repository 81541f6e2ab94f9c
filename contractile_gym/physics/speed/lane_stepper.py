"""The stepper: bodies advanced by the ROS34PW2 step of :mod:`integrator`, W at a time.

A worker steps the bodies it takes from a queue in a block of W lanes (solver/block.py),
one body a lane.  Each lane takes its own steps: its own step size, its own accept or
reject, its own Jacobian refreshes.  The lanes go in lockstep through a step, each phase
one call for all of them: the step's Jacobian from its parts, the step matrix and its LU
factors, the stage increments and values, the error estimate (solver/step_phases.py),
the right-hand sides at the three stage values and at the new state and the new state's
energy.  What is control (refills, the trial step, the smooth Jacobian every few steps,
the energy test, accept or reject: the rules of :mod:`integrator`) runs lane by lane in
between.  This one code is compiled for every kind of body (solver/bodies.py: the size
of its state and its model's functions, a constant of each kernel) and for two widths:

* **width 1** (:func:`advance_serial`, :func:`advance_parallel`): any body of any kind
  (a plane disk or polygon, soft or rigid), its right-hand side and contact Jacobian by
  the kind's scalar functions (for the plane body :func:`dynamics.evaluate`,
  :func:`jacobian.contact_jacobian`);
* **width LANES** (:func:`advance_lanes`): soft disks sharing their integer parameters
  (:func:`lanes_fit`), whose right-hand sides, energies and contact Jacobians are computed
  for all lanes at once in SIMD vectors (lanes.py, lane_jacobian.py: the scalar functions'
  numbers, bit for bit), unless only one or two lanes need one: then lane by lane.

Every body's result is therefore the same at either width, bit for bit
(``tests/physics/test_lane_stepper.py``).  A lane whose body reaches the end of its
interval (or fails) writes it back and takes the next body from the queue at once, so
lanes idle only once the queue is empty; the queue hands out the bodies likely to take
longest first (work_queue.claim_order).  A lane with nothing to do in a phase (its step
already rejected, or no body) is computed too and its result ignored: the vector code
costs the same for all lanes.

A body that cannot go on gets a status code (layout.STATUS_*); it never returns garbage.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange, types
from numba.extending import overload

from contractile_gym.physics.model import layout
from contractile_gym.physics.solver import bodies
from contractile_gym.physics.solver.block import (
    N_STEP_ROWS,
    ONE_LANE,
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
    S_JC,
    S_JS,
    S_MOM,
    S_NO_CONTACT,
    S_OK,
    S_SUM,
    S_TL,
    S_Y0,
    S_YNEW,
    at,
    copy_rows,
    count,
    from_rows,
    jacobian_to_rows,
    to_rows,
    token,
)
from contractile_gym.physics.solver.borrow import borrowed
from contractile_gym.physics.solver.integrator import (
    CONTROL_RELAXATION,
    COUNT_ACCEPTED,
    COUNT_ENERGY_LIMITED,
    COUNT_ENERGY_REJECTED,
    COUNT_REJECTED,
    H_MIN,
    N_COUNTERS,
    accepted_step,
    admissible_rhs,
    begin_call,
    contact_negligible,
    energy_error,
    refresh_smooth_part,
    rejected_step,
    relaxation,
    relaxed_state,
    relaxed_time,
    trial_step,
)
from contractile_gym.physics.solver.step_phases import (
    admissible,
    assemble_jacobian,
    error_estimate,
    factor_step_matrix,
    stage_increment,
    stage_value,
)
from contractile_gym.physics.speed.lane_jacobian import (
    J_NEAR,
    J_OK,
    N_BLOCK_ROWS,
    NDOF,
    contact_jacobian_lanes,
)
from contractile_gym.physics.speed.lanes import (
    LANES,
    R_DRIVE_KEY,
    R_E,
    WIDTH,
    evaluate_lanes,
    stored_energy_lanes,
)
from contractile_gym.physics.speed.work_queue import claim_body

# a lane's scalars between the phases of a step (columns of `lf` and `li`)
F_T, F_T_END, F_H, F_HH, F_HG, F_E_CUR, F_ECAP, F_EMAG, F_ERR, F_ERR_TEST = range(10)
NF = 10
(I_BODY, I_STEPS, I_JUST_REJECTED, I_FRESH, I_LAST, I_OK, I_STATUS, I_CONTACT,
 I_NDOF) = range(9)
NIL = 9
NO_BODY = -1
SOFT = token(NDOF)  # a soft body's generalized coordinates, as a type (solver/block.py)
PER_BODY = 0  # the ndof argument at width 1: each body's own (3 rigid, 5 soft)
# below this many lanes needing a right-hand side or a contact Jacobian, one by one is
# cheaper than all LANES in vectors
FEW_LANES = 2


def lanes_fit(iprm: np.ndarray) -> bool:
    """Whether a batch with these integer parameter rows can be stepped in lanes: soft
    disks that share them (exponents and drive kind are constants of a block)."""
    return bool(len(iprm) >= 2 and iprm[0, layout.I_SHAPE] == layout.SHAPE_DISK
                and iprm[0, layout.I_RIGID] == 0 and (iprm == iprm[0]).all())


# --- what only blocks of LANES bodies do, in vectors.  At width 1 these are compiled as
# nothing (an overload chooses by the width's type), so that the scalar kernels neither
# compile nor call the lane kernels.  Only plane bodies have kernels in vectors.

def _new_block(w, kind):  # pragma: no cover - compiled code takes the overload
    raise NotImplementedError


@overload(_new_block, inline="always")
def _new_block_for(w, kind):
    if len(w) == 1:
        return lambda w, kind: np.zeros(N_STEP_ROWS)
    if not bodies.is_kind(kind, bodies.PLANE):
        return None  # no lanes for this kind: a typing error, not wrong numbers

    def lanes_block(w, kind):
        block = np.zeros(N_BLOCK_ROWS * LANES)
        block[R_DRIVE_KEY * LANES:(R_DRIVE_KEY + 1) * LANES] = np.nan  # no drive known yet
        return block
    return lanes_block


def _rhs_in_vectors(w, block, iprm):  # pragma: no cover - compiled code takes the overload
    raise NotImplementedError


@overload(_rhs_in_vectors, inline="always")
def _rhs_in_vectors_for(w, block, iprm):
    if len(w) == 1:
        return lambda w, block, iprm: None
    return lambda w, block, iprm: evaluate_lanes(block, iprm)


def _energy_in_vectors(w, block, iprm):  # pragma: no cover - compiled code takes the overload
    raise NotImplementedError


@overload(_energy_in_vectors, inline="always")
def _energy_in_vectors_for(w, block, iprm):
    if len(w) == 1:
        return lambda w, block, iprm: None
    return lambda w, block, iprm: stored_energy_lanes(block, iprm)


def _contact_in_vectors(w, block, iprm):  # pragma: no cover - compiled code takes the overload
    raise NotImplementedError


@overload(_contact_in_vectors, inline="always")
def _contact_in_vectors_for(w, block, iprm):
    if len(w) == 1:
        return lambda w, block, iprm: None
    return lambda w, block, iprm: contact_jacobian_lanes(block, iprm)


def _step_ndof(nd, li):  # pragma: no cover - compiled code takes the overload
    raise NotImplementedError


@overload(_step_ndof, inline="always")
def _step_ndof_for(nd, li):
    """The ndof the phases are compiled for: the token, or (PER_BODY, width 1) the body's."""
    if isinstance(nd, types.Integer):
        return lambda nd, li: li[0, I_NDOF]
    return lambda nd, li: nd


# each lane's scratch for what stays scalar (the Jacobian's refresh, a right-hand side
# evaluated alone, the energy test): one array per kind with the lane first, so that a
# lane's view is an index, not a reshape; the step's own numbers are rows of the block
@njit(cache=True, error_model="numpy", inline="always")
def _lane_scratch(w, kind):
    n = count(w)
    nq = bodies.sizes(kind)[0]
    # (one allocation: a call of a single body is short)
    rows = np.zeros((7, n, bodies.state_size(kind)))
    return (rows[0], rows[1], rows[2], rows[3], rows[4], rows[5], rows[6],
            np.zeros((n, nq, 2 * nq)), np.zeros((n, bodies.sizes(kind)[2])))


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
def _mark_open(w, block, li):
    """S_OK: 1.0 for the lanes whose step goes on (I_OK), for the phases' selects."""
    for lane in range(count(w)):
        block[at(w, S_OK, lane)] = 1.0 if li[lane, I_OK] != 0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _open_count(li, open_lanes):
    n = 0
    for lane in range(open_lanes):
        n += li[lane, I_OK] != 0
    return n


@njit(cache=True, error_model="numpy")
def _start(w, kind, lane, b, t, t_end, state, prm, iprm, verts, drive, tol, h, counters,
           smooth_age, jac_smooth, block, lf, li, ys, counts, ages, sc):
    """Put body b into the lane at the start of its call; False if it cannot start
    (its status is then set)."""
    ny = bodies.state_size(kind)
    y = ys[lane]
    for i in range(ny):
        y[i] = state[b, i]
    for i in range(N_COUNTERS):
        counts[lane, i] = counters[b, i]
    ages[lane] = smooth_age[b]
    _zero_lane(sc, lane)
    yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
    li[lane, I_BODY] = b
    li[lane, I_NDOF] = bodies.ndof(kind, iprm[b])
    lf[lane, F_T] = t[b]
    lf[lane, F_T_END] = t_end[b]
    lf[lane, F_H] = h[b]
    ok, moments, e_cur, ecap, e_mag = begin_call(kind, t[b], t_end[b], h[b], y, prm[b],
                                                 iprm[b], verts[b], drive[b], tol, atol, f0)
    if not ok:
        li[lane, I_STATUS] = layout.STATUS_BAD_INPUT
        return False
    bodies.moments_to_rows(kind, w, block, S_MOM, lane, moments)
    lf[lane, F_E_CUR] = e_cur
    lf[lane, F_ECAP] = ecap
    lf[lane, F_EMAG] = e_mag
    li[lane, I_STEPS] = 0
    li[lane, I_JUST_REJECTED] = 0
    li[lane, I_FRESH] = 0
    li[lane, I_STATUS] = layout.STATUS_OK
    # the block's per-body rows, and an admissible state for the rounds it sits out
    to_rows(w, block, R_Y, lane, y, ny)
    block[at(w, R_T, lane)] = t[b]
    to_rows(w, block, S_Y0, lane, y, ny)
    to_rows(w, block, S_F0, lane, f0, ny)
    to_rows(w, block, S_ATOL, lane, atol, ny)
    to_rows(w, block, R_P, lane, prm[b], bodies.sizes(kind)[2])
    to_rows(w, block, R_D, lane, drive[b], bodies.sizes(kind)[3])
    jacobian_to_rows(w, block, S_JS, lane, jac_smooth[b], li[lane, I_NDOF])
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _finish(kind, lane, t, h, status, state, counters, smooth_age, lf, li, ys, counts, ages):
    """Write the lane's body back and free the lane."""
    b = li[lane, I_BODY]
    for i in range(bodies.state_size(kind)):
        state[b, i] = ys[lane, i]
    for i in range(N_COUNTERS):
        counters[b, i] = counts[lane, i]
    smooth_age[b] = ages[lane]
    t[b] = lf[lane, F_T]
    h[b] = lf[lane, F_H]
    status[b] = li[lane, I_STATUS]
    li[lane, I_BODY] = NO_BODY


@njit(cache=True, error_model="numpy", inline="always")
def _evaluate(w, kind, block, li, open_lanes, prm, iprm, verts, drive, sc):
    """The right-hand side at the block's states of the lanes whose step goes on (I_OK):
    in vectors for all lanes, or, when only a few need it (always at width 1), lane by lane
    with the kind's right-hand side (the same numbers).  Returns whether it was in vectors (the
    block then holds what stored_energy_lanes needs)."""
    ny = bodies.state_size(kind)
    need = _open_count(li, open_lanes)
    if need > FEW_LANES:  # (never at width 1)
        _rhs_in_vectors(w, block, iprm[0])
        return True
    for lane in range(open_lanes):
        if li[lane, I_OK] == 0:
            continue
        b = li[lane, I_BODY]
        t = block[at(w, R_T, lane)]
        if count(w) == 1:  # the rows are the arrays
            moments = bodies.rhs(kind, t, block[R_Y:R_Y + ny], prm[b], iprm[b], verts[b],
                                 drive[b], block[R_YDOT:R_YDOT + ny])
        else:
            yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
            from_rows(w, block, R_Y, lane, yst, ny)  # (a stage value or the new state)
            moments = bodies.rhs(kind, t, yst, prm[b], iprm[b], verts[b], drive[b], f)
            to_rows(w, block, R_YDOT, lane, f, ny)
        bodies.moments_to_rows(kind, w, block, R_MOM, lane, moments)
    return False


@njit(cache=True, error_model="numpy", inline="always")
def _next_body(w, kind, lane, next_body, order, t, t_end, state, prm, iprm, verts, drive, tol,
               h, status, counters, max_steps, jac_smooth, smooth_age, block, lf, li, ys,
               counts, ages, sc):
    """The lane's body for this step: its own, if it steps on, else the next one from the
    queue (its own written back first); NO_BODY once the queue is empty."""
    n = state.shape[0]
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
                return li[lane, I_BODY]  # it steps on
            _finish(kind, lane, t, h, status, state, counters, smooth_age, lf, li, ys, counts,
                    ages)
        b = claim_body(next_body, order)
        while b < n and status[b] != layout.STATUS_OK:
            b = claim_body(next_body, order)
        if b >= n:
            return NO_BODY  # the lane stays empty
        if not _start(w, kind, lane, b, t, t_end, state, prm, iprm, verts, drive, tol, h,
                      counters, smooth_age, jac_smooth, block, lf, li, ys, counts, ages, sc):
            _finish(kind, lane, t, h, status, state, counters, smooth_age, lf, li, ys, counts,
                    ages)


@njit(cache=True, error_model="numpy")
def _run(w, kind, nd, next_body, order, fill, t, t_end, state, prm, iprm, verts, drive, tol,
         control, h, status, counters, max_steps, jac_smooth, smooth_age, block, lf, li, ys,
         counts, ages, sc):
    """Step bodies of the kind ``kind`` (solver/bodies.py) from the queue (in ``order``) in
    the block's lanes until the queue is empty and every lane is done.  ``fill``: how many
    lanes to fill at the start (the rest as bodies end); ``nd``: the phases' ndof (a token,
    or PER_BODY at width 1)."""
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
    ny = bodies.state_size(kind)
    open_lanes = fill  # lanes that may take a body
    for lane in range(count(w)):
        li[lane, I_BODY] = NO_BODY
    while True:
        # 1. each lane: the next body where its own is done, then its step up to stage 1
        busy = 0
        contact = 0  # lanes whose Jacobian needs its contact part
        assemble = 0  # lanes whose Jacobian is summed from its parts
        couple = False  # the drive mode (one for all lanes that share their iprm)
        for lane in range(open_lanes):
            b = _next_body(w, kind, lane, next_body, order, t, t_end, state, prm, iprm, verts,
                           drive, tol, h, status, counters, max_steps, jac_smooth,
                           smooth_age, block, lf, li, ys, counts, ages, sc)
            li[lane, I_OK] = 0
            if b == NO_BODY:
                continue
            busy += 1
            couple = bodies.couple_driven(kind, iprm[b])
            yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
            ndof = li[lane, I_NDOF]
            tl = lf[lane, F_T]
            hh, last, hg = trial_step(tl, lf[lane, F_T_END], lf[lane, F_H])
            lf[lane, F_HH] = hh
            lf[lane, F_HG] = hg
            li[lane, I_LAST] = last
            block[at(w, S_TL, lane)] = tl
            block[at(w, S_HH, lane)] = hh
            block[at(w, S_HG, lane)] = hg
            li[lane, I_OK] = 1
            li[lane, I_CONTACT] = 0
            block[at(w, S_SUM, lane)] = 0.0
            if li[lane, I_FRESH] == 0:  # the Jacobian at y: its parts, then their sum
                age = ages[lane]
                refresh_smooth_part(kind, tl, ys[lane], prm[b], iprm[b], verts[b], drive[b],
                                    hg, ndof, jac_smooth[b], ages[lane:lane + 1], prm_free,
                                    fs0, yst, fs)
                if ages[lane] == 0 and age != 0:  # refreshed
                    jacobian_to_rows(w, block, S_JS, lane, jac_smooth[b], ndof)
                block[at(w, S_SUM, lane)] = 1.0
                assemble += 1
                if contact_negligible(kind, ys[lane], prm[b], iprm[b],
                                      bodies.moments_from_rows(kind, w, block, S_MOM, lane),
                                      hg):
                    block[at(w, S_NO_CONTACT, lane)] = 1.0  # in flight
                    li[lane, I_FRESH] = 1
                else:
                    block[at(w, S_NO_CONTACT, lane)] = 0.0
                    li[lane, I_CONTACT] = 1
                    contact += 1
        if busy == 0:
            return
        nds = _step_ndof(nd, li)
        # the contact parts: in lanes near the support (unless only a few lanes need one),
        # else by the scalar function, lane by lane; then the sums with the smooth parts
        if contact > 0:
            in_lanes = contact > FEW_LANES  # (never at width 1)
            if in_lanes:
                _contact_in_vectors(w, block, iprm[0])
            for lane in range(open_lanes):
                if li[lane, I_CONTACT] == 0:
                    continue
                if in_lanes and block[at(w, J_NEAR, lane)] != 0.0:
                    ok = block[at(w, J_OK, lane)] != 0.0
                else:
                    b = li[lane, I_BODY]
                    ndof = li[lane, I_NDOF]
                    jac_contact = _views(sc, lane)[7]
                    ok = bodies.contact_jacobian(
                        kind, ys[lane], prm[b], iprm[b], verts[b],
                        bodies.moments_from_rows(kind, w, block, S_MOM, lane), ndof,
                        jac_contact)
                    jacobian_to_rows(w, block, S_JC, lane, jac_contact, ndof)
                li[lane, I_FRESH] = ok
                li[lane, I_OK] = ok
        if assemble > 0:
            assemble_jacobian(w, nds, block)
        # the step matrices, and stage 0 (from f(y))
        factor_step_matrix(w, nds, block)
        for lane in range(count(w)):
            if block[at(w, S_FOK, lane)] == 0.0:
                li[lane, I_OK] = 0
        _mark_open(w, block, li)
        # 2. stages 1-3: the right-hand sides, then the increments
        if _open_count(li, open_lanes) > 0:
            stage_increment(w, kind, nds, block, 0)
            stage_value(w, kind, block, 1)
            for s in range(1, 4):
                _evaluate(w, kind, block, li, open_lanes, prm, iprm, verts, drive, sc)
                admissible(w, kind, block)
                for lane in range(open_lanes):
                    if li[lane, I_OK] != 0:
                        li[lane, I_OK] = block[at(w, S_ADM, lane)] != 0.0
                _mark_open(w, block, li)
                if _open_count(li, open_lanes) == 0:
                    break  # every step here is rejected
                stage_increment(w, kind, nds, block, s)
                if s < 3:
                    stage_value(w, kind, block, s + 1)
        # 3. the error test; where it passes, the new state goes into the block
        error_estimate(w, kind, block, tol, couple)
        passed = 0
        for lane in range(open_lanes):
            if li[lane, I_BODY] == NO_BODY:
                continue
            lf[lane, F_ERR] = math.inf
            lf[lane, F_ERR_TEST] = math.inf  # err before the energy test (the counters)
            if li[lane, I_OK] == 0:
                continue
            err = block[at(w, S_ERR, lane)]
            lf[lane, F_ERR] = err
            ok = math.isfinite(err)
            li[lane, I_OK] = ok
            if ok and err <= 1.0:
                copy_rows(w, block, S_YNEW, R_Y, lane, ny)
                block[at(w, R_T, lane)] = lf[lane, F_T] + lf[lane, F_HH]
                passed += 1
        # the new states' right-hand sides and, in vectors, their energies
        in_lanes = False
        if passed > 0:
            in_lanes = _evaluate(w, kind, block, li, open_lanes, prm, iprm, verts, drive, sc)
            admissible(w, kind, block)
            if in_lanes:
                _energy_in_vectors(w, block, iprm[0])
        # 4. each lane: the new state's energy test, then accept or reject
        for lane in range(open_lanes):
            b = li[lane, I_BODY]
            if b == NO_BODY:
                continue
            _conclude_step(w, kind, lane, b, in_lanes, control, prm, iprm, verts, drive,
                           block, lf, li, ys, counts, ages, sc)


@njit(cache=True, error_model="numpy", inline="always")
def _conclude_step(w, kind, lane, b, in_lanes, control, prm, iprm, verts, drive, block, lf,
                   li, ys, counts, ages, sc):
    """The lane's step after its error test: the new state's energy test (or, with
    CONTROL_RELAXATION, the step relaxed to close its energy balance), then accept (the
    new state and its derivative start the next step) or reject, and the next trial step
    (integrator.accepted_step, rejected_step)."""
    ny = bodies.state_size(kind)
    y = ys[lane]
    yst, f, f0, ynew, fs0, fs, atol, jac_contact, prm_free = _views(sc, lane)
    ok = li[lane, I_OK] != 0
    err = lf[lane, F_ERR]
    err_error_test = lf[lane, F_ERR_TEST]
    hh = lf[lane, F_HH]
    tl = lf[lane, F_T]
    if ok and err <= 1.0:
        # the accepted state must be admissible too
        ok = block[at(w, S_ADM, lane)] != 0.0
        e_cur = lf[lane, F_E_CUR]
        e_new = e_cur
        err_error_test = err
        if ok:
            from_rows(w, block, S_YNEW, lane, ynew, ny)
            if in_lanes:
                e_new = block[at(w, R_E, lane)]
            else:
                e_new = bodies.energy(kind, tl + hh, ynew, prm[b], iprm[b], verts[b], drive[b])
            ok = math.isfinite(e_new)
        last = li[lane, I_LAST] != 0
        t_new = lf[lane, F_T_END] if last else tl + hh
        relaxed = False
        moments = bodies.inadmissible(kind)
        if ok and control == CONTROL_RELAXATION:
            closed, gamma, e_new = relaxation(kind, tl, hh, y, ynew, e_cur, e_new, prm[b],
                                              iprm[b], verts[b], drive[b], lf[lane, F_EMAG],
                                              last, yst)
            if closed and gamma != 1.0:
                t_new = relaxed_time(tl, hh, gamma, lf[lane, F_T_END], last)
                closed = math.isfinite(t_new)
            if not closed:
                err = math.inf  # rejected for its energy: retried at SHRINK_MIN
            elif gamma != 1.0:
                # the relaxed state, and its own derivative for the next step's stage 0
                relaxed = True
                relaxed_state(kind, y, ynew, gamma, ynew)
                moments = bodies.rhs(kind, t_new, ynew, prm[b], iprm[b], verts[b], drive[b], f)
                ok = admissible_rhs(kind, moments, f)
        elif ok:
            err = energy_error(kind, err, e_new, e_cur, y, ynew, hh, lf[lane, F_ECAP],
                               lf[lane, F_EMAG])
        if ok and err <= 1.0:
            if relaxed:
                bodies.moments_to_rows(kind, w, block, S_MOM, lane, moments)
                to_rows(w, block, S_F0, lane, f, ny)
            else:
                copy_rows(w, block, R_MOM, S_MOM, lane, bodies.sizes(kind)[4])
                copy_rows(w, block, R_YDOT, S_F0, lane, ny)
            lf[lane, F_E_CUR] = e_new
            li[lane, I_FRESH] = 0
            ages[lane] += 1
            lf[lane, F_T] = t_new
            for i in range(ny):
                y[i] = ynew[i]
            to_rows(w, block, S_Y0, lane, ynew, ny)
            li[lane, I_STEPS] += 1
            counts[lane, COUNT_ACCEPTED] += 1
            if err > err_error_test:
                counts[lane, COUNT_ENERGY_LIMITED] += 1
            lf[lane, F_H] = accepted_step(err, hh, lf[lane, F_H], last,
                                          li[lane, I_JUST_REJECTED] != 0)
            li[lane, I_JUST_REJECTED] = 0
            return
    counts[lane, COUNT_REJECTED] += 1
    if ok and err_error_test <= 1.0:
        counts[lane, COUNT_ENERGY_REJECTED] += 1
    li[lane, I_JUST_REJECTED] = 1
    lf[lane, F_H] = rejected_step(ok, err, hh)


@njit(cache=True, error_model="numpy", inline="always")
def _worker(w, kind, nd, next_body, order, fill, t, t_end, state, prm, iprm, verts, drive,
            tol, control, h, status, counters, max_steps, jac_smooth, smooth_age):
    """One worker: a block of lanes fed from the queue ``next_body`` (its arrays allocated
    here, so that :func:`_run`'s borrowed views stay valid)."""
    n = count(w)
    block = _new_block(w, kind)
    lf = np.zeros((n, NF))
    li = np.zeros((n, NIL), np.int64)
    ys = np.zeros((n, bodies.state_size(kind)))
    counts = np.zeros((n, N_COUNTERS), np.int64)
    ages = np.zeros(n, np.int64)
    sc = _lane_scratch(w, kind)
    _run(w, kind, nd, next_body, order, min(max(fill, 1), n), t, t_end, state, prm, iprm, verts,
         drive, tol, control, h, status, counters, max_steps, jac_smooth, smooth_age, block, lf,
         li, ys, counts, ages, sc)


@njit(cache=True, error_model="numpy")
def arrays_fit(kind, t, t_end, state, prm, iprm, verts, drive, h, status, counters,
               jac_smooth, smooth_age):
    """Whether a batch's arrays have the shapes the kernels index without bounds checks,
    for bodies of the kind ``kind``."""
    n = state.shape[0]
    nq, ng, n_prm, n_drive, nm = bodies.sizes(kind)
    return (state.shape[1] == bodies.state_size(kind) and prm.shape == (n, n_prm)
            and iprm.shape == (n, layout.NI) and verts.shape[0] == n
            and drive.shape == (n, n_drive) and t.shape[0] == n and t_end.shape[0] == n
            and h.shape[0] == n and status.shape[0] == n
            and counters.shape == (n, N_COUNTERS)
            and jac_smooth.shape == (n, nq, 2 * nq) and smooth_age.shape[0] == n)


@njit(cache=True, error_model="numpy")
def advance_serial(kind, t, t_end, state, prm, iprm, verts, drive, tol, control, h, status,
                   counters, max_steps, jac_smooth, smooth_age):
    """Advance every body b (of the kind ``kind``, a token of solver/bodies.py) from t[b]
    to t_end[b], one at a time (width 1, one thread); returns the failed count (every
    body, untouched, if the arrays do not fit)."""
    n = state.shape[0]
    if not arrays_fit(kind, t, t_end, state, prm, iprm, verts, drive, h, status, counters,
                      jac_smooth, smooth_age):
        return n
    _worker(ONE_LANE, kind, PER_BODY, np.zeros(1, np.int64), np.arange(n), 1, t, t_end, state, prm,
            iprm, verts, drive, tol, control, h, status, counters, max_steps, jac_smooth,
            smooth_age)
    return failed_count(status)


@njit(cache=True, error_model="numpy", parallel=True)
def advance_parallel(kind, t, t_end, state, prm, iprm, verts, drive, tol, control, h, status,
                     counters, max_steps, jac_smooth, smooth_age, order):
    """:func:`advance_serial` over threads: each thread takes the next body from a shared
    counter (work_queue.py) rather than a fixed block of them, since the bodies' step counts
    in a call differ several-fold (an impact takes hundreds of steps), in ``order`` (a
    permutation of the bodies: work_queue.claim_order)."""
    n = state.shape[0]
    if not arrays_fit(kind, t, t_end, state, prm, iprm, verts, drive, h, status, counters,
                      jac_smooth, smooth_age):
        return n
    next_body = np.zeros(1, np.int64)
    # one worker per body: each thread's first worker drains the counter, its others
    # find it empty (the thread count itself is not a constant numba can cache)
    for _ in prange(n):
        if next_body[0] < n:  # only a shortcut: the queue decides
            _worker(ONE_LANE, kind, PER_BODY, next_body, order, 1, t, t_end, state, prm, iprm,
                    verts, drive, tol, control, h, status, counters, max_steps, jac_smooth,
                    smooth_age)
    return failed_count(status)


@njit(cache=True, error_model="numpy", parallel=True)
def advance_lanes(kind, t, t_end, state, prm, iprm, verts, drive, tol, control, h, status,
                  counters, max_steps, jac_smooth, smooth_age, order, lane_fill):
    """:func:`advance_parallel` in blocks of LANES lanes: the bodies must fit
    (:func:`lanes_fit`: plane bodies, the one kind with kernels in vectors).
    ``lane_fill``: lanes a worker fills (1..LANES; bodies / threads spreads a small batch
    over the threads)."""
    n = state.shape[0]
    if not arrays_fit(kind, t, t_end, state, prm, iprm, verts, drive, h, status, counters,
                      jac_smooth, smooth_age):
        return n
    fill = min(max(lane_fill, 1), LANES)
    next_body = np.zeros(1, np.int64)
    # one worker per `fill` bodies: each thread's first worker drains the queue, its others
    # find it empty
    for _ in prange((n + fill - 1) // fill):
        if next_body[0] < n:  # only a shortcut: the queue decides
            _worker(WIDTH, kind, SOFT, next_body, order, fill, t, t_end, state, prm, iprm,
                    verts, drive, tol, control, h, status, counters, max_steps, jac_smooth,
                    smooth_age)
    return failed_count(status)


@njit(cache=True, error_model="numpy")
def failed_count(status):
    """The bodies whose status is not STATUS_OK."""
    n = 0
    for b in range(status.shape[0]):
        if status[b] != layout.STATUS_OK:
            n += 1
    return n
