"""Borrowed array views (physics/solver/borrow.py): same memory, no owner, no leaks."""

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError
from numba.core.runtime import _nrt_python, rtsys

from contractile_gym import paper
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.solver.bodies import PLANE
from contractile_gym.physics.solver.borrow import borrowed


@njit(cache=False)
def _borrow(a):
    # returned only so that the test can look at it while x holds the memory
    return borrowed(a)


@njit(cache=False)
def _sum_through_borrowed(a):
    b = borrowed(a)
    s = 0.0
    for i in range(b.shape[0]):
        for j in range(b.shape[1]):
            s += b[i, j]
    b[0, 0] = -1.0
    return s


@pytest.mark.parametrize("make", [
    lambda: np.arange(5.0),
    lambda: np.arange(12.0).reshape(3, 4),
    lambda: np.arange(24.0).reshape(4, 6)[1:, ::2],  # strided, not contiguous
])
def test_a_borrowed_view_is_the_same_array_without_an_owner(make):
    x = make()
    v = _borrow(x)
    assert v.base is None and not v.flags.owndata  # no owner: reference counting skips it
    assert v.shape == x.shape and v.strides == x.strides
    assert np.shares_memory(v, x)
    np.testing.assert_array_equal(v, x)
    v[(0,) * x.ndim] = 42.0
    assert x[(0,) * x.ndim] == 42.0  # writes go through


def test_borrowed_reads_and_writes_inside_a_compiled_function():
    x = np.arange(12.0).reshape(3, 4)
    assert _sum_through_borrowed(x) == 66.0
    assert x[0, 0] == -1.0


def test_borrowed_refuses_what_is_not_an_array():
    with pytest.raises(TypingError):
        _borrow(1.0)


def test_the_stepper_frees_what_it_allocates():
    """The stepper borrows its arguments and scratch: every allocation is freed once."""
    model, y0 = paper.fig9_crawler()
    batch = BodyBatch([model] * 2, np.stack([y0, y0]))
    batch.advance(0.01)  # compiled, and any lazily allocated state made
    _nrt_python.memsys_enable_stats()
    try:
        before = rtsys.get_allocation_stats()
        for _ in range(5):
            batch.advance(0.01)
        after = rtsys.get_allocation_stats()
    finally:
        _nrt_python.memsys_disable_stats()
    allocs = after.alloc - before.alloc
    frees = after.free - before.free
    assert allocs > 0  # the scratch of each body and call
    assert frees == allocs
    assert after.mi_alloc - before.mi_alloc == after.mi_free - before.mi_free
    assert np.isfinite(batch.state).all()


def test_the_stepping_kernels_refuse_arrays_that_do_not_fit():
    """The kernels index a batch's arrays without bounds checks: arrays of the wrong
    shape are refused (every body failed) and nothing is written."""
    from contractile_gym.physics.batch import KERNELS
    from contractile_gym.physics.speed.work_queue import claim_order

    model, y0 = paper.fig9_crawler()
    batch = BodyBatch([model] * 2, np.stack([y0] * 2))
    order = claim_order(batch.state, batch.prm)
    extra = {"advance_serial": (), "advance_parallel": (order,),
             "advance_lanes": (order, 2)}
    for name, kernel in KERNELS.items():
        for bad in ("counters", "jac_smooth", "h"):
            arrays = {"counters": batch.counters, "jac_smooth": batch.jac_smooth,
                      "h": batch.h}
            arrays[bad] = arrays[bad][:1]
            state = batch.state.copy()
            failed = kernel(PLANE, batch.t, batch.t + 0.01, state, batch.prm, batch.iprm,
                            batch.verts, batch.drive, batch.tol, 0, arrays["h"], batch.status,
                            arrays["counters"], batch.max_steps, arrays["jac_smooth"],
                            batch.jac_age, *extra[name])
            assert failed == 2, (name, bad)
            np.testing.assert_array_equal(state, batch.state)  # untouched
    assert KERNELS["advance_serial"](PLANE, batch.t, batch.t + 0.01, batch.state, batch.prm,
                                     batch.iprm, batch.verts, batch.drive, batch.tol, 0, batch.h,
                                     batch.status, batch.counters, batch.max_steps,
                                     batch.jac_smooth, batch.jac_age) == 0
