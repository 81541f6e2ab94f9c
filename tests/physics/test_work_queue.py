"""The shared counter that spreads a batch's bodies over threads (physics/speed/work_queue.py)."""

import numpy as np
from numba import njit, prange

from contractile_gym.physics.speed.work_queue import claim_next


@njit(parallel=True)
def _claim_all(n, repeat):
    """Every worker claims indices until none is left, marking each one it got."""
    claims = np.zeros(n, np.int64)
    counter = np.zeros(1, np.int64)
    for _ in prange(n):
        i = claim_next(counter)
        while i < n:
            for _k in range(repeat):  # some work, so that the threads overlap
                claims[i] += 1
            i = claim_next(counter)
    return claims, counter


def test_each_index_is_claimed_by_exactly_one_worker():
    n, repeat = 5000, 200
    claims, counter = _claim_all(n, repeat)
    np.testing.assert_array_equal(claims, np.full(n, repeat))
    # one claim per index, plus the one that finds the counter empty for each worker
    assert counter[0] == n + n


def test_claim_returns_the_value_before_the_increment():
    counter = np.array([41], np.int64)

    @njit
    def twice(c):
        return claim_next(c), claim_next(c)

    assert twice(counter) == (41, 42)
    assert counter[0] == 43


def test_other_counters_are_refused():
    import pytest
    from numba.core.errors import TypingError

    @njit
    def claim(c):
        return claim_next(c)

    with pytest.raises(TypingError):
        claim(np.zeros(1, np.int32))


def test_claim_body_follows_the_order_then_says_none_is_left():
    from contractile_gym.physics.speed.work_queue import claim_body

    @njit
    def claim_all(order):
        c = np.zeros(1, np.int64)
        return [claim_body(c, order) for _ in range(order.shape[0] + 2)]

    assert claim_all(np.array([2, 0, 3, 1], np.int64)) == [2, 0, 3, 1, 4, 4]


def test_claim_order_puts_the_fastest_toward_the_support_first():
    from contractile_gym.physics.model import layout
    from contractile_gym.physics.speed.work_queue import claim_order

    state = np.zeros((5, layout.NY))
    prm = np.zeros((5, layout.NP))
    prm[:, layout.P_NY] = 1.0  # a floor
    prm[4, [layout.P_NX, layout.P_NY]] = (-1.0, 0.0)  # a wall on the right
    state[:, layout.V_Y] = [-1.0, 2.0, -3.0, np.nan, 0.0]
    state[4, layout.V_X] = 5.0  # toward its wall, fastest of all
    order = claim_order(state, prm)
    assert order.dtype == np.int64
    np.testing.assert_array_equal(order, [4, 2, 0, 1, 3])  # a non-finite body last
