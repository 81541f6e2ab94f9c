"""A batch's bodies stepped one at a time by the scalar stepper, on one thread or spread
over threads (a body per claim from the shared counter of :mod:`work_queue`)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from contractile_gym.physics.model import layout
from contractile_gym.physics.solver.integrator import N_COUNTERS, advance_body, scratch
from contractile_gym.physics.speed.work_queue import claim_body


# inlined into both kernels: as a function of its own, each level of calls re-links and
# re-optimizes the whole stepper (about 1.5 s of a cold start)
@njit(cache=True, error_model="numpy", inline="always")
def _advance_row(b, t, t_end, state, prm, iprm, verts, drive, tol, h, status, counters, max_steps,
                 jac_smooth, smooth_age, own_copies):
    work = scratch()  # allocated here, so that the call's borrowed views stay valid
    y = state[b]
    count = counters[b]
    age = smooth_age[b:b + 1]
    if own_copies:
        # the body's own copies of what every step writes, for the threaded kernel:
        # neighbouring bodies' rows share cache lines, which two threads writing them each
        # step would pass back and forth (copied by loops: numba's array copy and slice
        # assignment add ~2 s to a cold start)
        y = np.empty(layout.NY)
        count = np.empty(N_COUNTERS, np.int64)
        age = np.empty(1, np.int64)
        for i in range(layout.NY):
            y[i] = state[b, i]
        for i in range(N_COUNTERS):
            count[i] = counters[b, i]
        age[0] = smooth_age[b]
    tb, hb, sb = advance_body(
        t[b], t_end[b], y, prm[b], iprm[b], verts[b], drive[b], tol, h[b], max_steps,
        count, jac_smooth[b], age, work,
    )
    if own_copies:
        for i in range(layout.NY):
            state[b, i] = y[i]
        for i in range(N_COUNTERS):
            counters[b, i] = count[i]
        smooth_age[b] = age[0]
    t[b] = tb
    h[b] = hb
    status[b] = sb


@njit(cache=True, error_model="numpy")
def advance_serial(t, t_end, state, prm, iprm, verts, drive, tol, h, status, counters, max_steps,
                   jac_smooth, smooth_age):
    """Advance every body b from t[b] to t_end[b] (one thread); returns the failed count."""
    for b in range(state.shape[0]):
        if status[b] == layout.STATUS_OK:
            _advance_row(b, t, t_end, state, prm, iprm, verts, drive, tol, h, status, counters,
                         max_steps, jac_smooth, smooth_age, False)
    return failed_count(status)


@njit(cache=True, error_model="numpy", parallel=True)
def advance_parallel(t, t_end, state, prm, iprm, verts, drive, tol, h, status, counters,
                     max_steps, jac_smooth, smooth_age, order):
    """Advance every body b from t[b] to t_end[b], bodies spread over threads.

    Each thread takes the next body from a shared counter (work_queue.py) rather than a
    fixed block of them: the bodies' step counts in a call differ several-fold (an impact
    takes hundreds of steps), in ``order`` (a permutation of the bodies:
    work_queue.claim_order).  Each body is advanced by the same code either way.
    """
    n = state.shape[0]
    next_body = np.zeros(1, np.int64)
    # one worker per body: each thread's first worker drains the counter, its others
    # find it empty (the thread count itself is not a constant numba can cache)
    for _ in prange(n):
        b = claim_body(next_body, order)
        while b < n:
            if status[b] == layout.STATUS_OK:
                _advance_row(b, t, t_end, state, prm, iprm, verts, drive, tol, h, status,
                             counters, max_steps, jac_smooth, smooth_age, True)
            b = claim_body(next_body, order)
    return failed_count(status)


@njit(cache=True, error_model="numpy")
def failed_count(status):
    """The bodies whose status is not STATUS_OK."""
    n = 0
    for b in range(status.shape[0]):
        if status[b] != layout.STATUS_OK:
            n += 1
    return n
