"""Borrowed array views (physics/solver/borrow.py): same memory, no owner, no leaks."""

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError
from numba.core.runtime import _nrt_python, rtsys

from contractile_gym import paper
from contractile_gym.physics.batch import BodyBatch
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


def test_the_stepper_refuses_scratch_too_short_for_it():
    """advance_body writes its scratch without bounds checks: a short one is bad input."""
    from contractile_gym.physics.model import layout
    from contractile_gym.physics.solver import integrator

    model, y0 = paper.fig9_crawler()
    prm, iprm, verts, drv = model.pack()
    work = integrator.scratch()
    for bad in ({"work": work[:-1]}, {"counters": np.zeros(integrator.N_COUNTERS - 1, np.int64)}):
        args = {"work": work, "counters": np.zeros(integrator.N_COUNTERS, np.int64)} | bad
        y = y0.copy()
        t, _, status = integrator.advance_body(
            0.0, 0.01, y, prm, iprm, verts, drv, 1e-3, 1e-4, 10**5, args["counters"],
            np.zeros((layout.NQ, 2 * layout.NQ)), np.full(1, integrator.SMOOTH_FORCE),
            args["work"])
        assert status == layout.STATUS_BAD_INPUT and t == 0.0
        np.testing.assert_array_equal(y, y0)  # untouched
    y = y0.copy()
    t, _, status = integrator.advance_body(
        0.0, 0.01, y, prm, iprm, verts, drv, 1e-3, 1e-4, 10**5,
        np.zeros(integrator.N_COUNTERS, np.int64), np.zeros((layout.NQ, 2 * layout.NQ)),
        np.full(1, integrator.SMOOTH_FORCE), work)
    assert status == layout.STATUS_OK and t == 0.01
