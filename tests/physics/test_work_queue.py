"""The shared counter that spreads a batch's bodies over threads (physics/work_queue.py)."""

import numpy as np
from numba import njit, prange

from contractile_gym.physics.work_queue import claim_next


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
