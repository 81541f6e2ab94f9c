"""The thread governor takes the faster of numba's thread count and one thread, probes the
other now and then, and never changes a result."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from contractile_gym.paper import fig9_crawler
from contractile_gym.physics.batch import BodyBatch
from contractile_gym.physics.speed import thread_governor
from contractile_gym.physics.speed.thread_governor import ThreadGovernor


def _drive(governor: ThreadGovernor, cost: dict[int, float], calls: int) -> list[int]:
    """Feed ``calls`` calls whose wall time per step is ``cost[threads]``; the counts used."""
    used = []
    for _ in range(calls):
        t = governor.next_threads()
        used.append(t)
        governor.record(cost[t] * 100, 100)
    return used


def _probes(used: list[int], probed: int) -> list[int]:
    """The lengths of the runs of ``probed`` in ``used``."""
    other = "1" if probed == 2 else "2"
    return [len(r) for r in "".join(map(str, used)).split(other) if r]


def test_it_starts_with_one_thread_and_keeps_it_where_that_is_faster():
    g = ThreadGovernor(2)
    used = _drive(g, {2: 3.0, 1: 1.0}, 3000)
    assert g.current == 1 and g.switches == 0
    first_probe = used.index(2)
    assert first_probe == thread_governor.WARMUP_CALLS + thread_governor.FIRST_GAP
    assert used[:first_probe] == [1] * first_probe
    assert used.count(2) < 0.02 * len(used)  # the probes cost little


def test_two_threads_are_taken_after_two_winning_probes():
    g = ThreadGovernor(2)
    used = _drive(g, {2: 1.0, 1: 1.6}, 3000)
    assert g.current == 2 and g.switches == 1
    window = thread_governor.WINDOW
    # a probe (a window of 2), a fresh window of 1, the confirming probe, then 2 stays
    first = used.index(2)
    assert used[first:first + window] == [2] * window
    assert used[first + window:first + 2 * window] == [1] * window
    after = used[first + 2 * window:]
    assert after[:window] == [2] * window and after.count(1) < 0.05 * len(after)


def test_a_losing_probe_comes_back_less_often():
    g = ThreadGovernor(2)
    used = _drive(g, {2: 1.2, 1: 1.0}, 20000)
    assert g.current == 1 and g.switches == 0
    starts = [i for i in range(1, len(used)) if used[i] == 2 and used[i - 1] == 1]
    gaps = np.diff(starts)
    assert len(starts) >= 4 and np.all(gaps[1:] >= gaps[:-1])
    # each losing probe multiplies the gap (up to MAX_GAP), the probe's own calls aside
    grown = gaps[1:] / gaps[:-1]
    assert grown[0] > 0.8 * thread_governor.BACKOFF and gaps[-1] >= thread_governor.MAX_GAP
    assert used.count(2) < 0.02 * len(used)


def test_a_clearly_losing_probe_ends_after_a_few_calls():
    """A collapse (2 threads three times slower) is seen in a few calls, and the probe
    ends there rather than after a whole window; a close loss still gets the window."""
    g = ThreadGovernor(2)
    probes = _probes(_drive(g, {2: 3.0, 1: 1.0}, 3000), 2)
    assert probes and set(probes) == {thread_governor.EARLY_CALLS}
    g = ThreadGovernor(2)
    probes = _probes(_drive(g, {2: 1.2, 1: 1.0}, 3000), 2)
    assert set(probes) == {thread_governor.WINDOW}


def test_one_lucky_window_does_not_switch():
    """A probe that wins once and loses its confirmation leaves the count as it was."""
    g = ThreadGovernor(2)
    costs = iter([1.0] * 10_000)
    used = []
    probe_calls = 0
    for _ in range(2000):
        t = g.next_threads()
        used.append(t)
        if t == 2:
            probe_calls += 1
            cost = 0.5 if probe_calls <= thread_governor.WINDOW else 3.0  # lucky, then not
        else:
            cost = next(costs)
        g.record(cost * 100, 100)
    assert g.switches == 0 and g.current == 1


def test_it_follows_a_change_of_the_machine():
    """Cores taken by another process, and given back: the governor moves both ways."""
    g = ThreadGovernor(2)
    _drive(g, {2: 1.0, 1: 1.7}, 300)
    assert g.current == 2
    _drive(g, {2: 5.0, 1: 1.7}, 5000)
    assert g.current == 1
    _drive(g, {2: 1.0, 1: 1.7}, 5000)
    assert g.current == 2


def test_noise_within_the_margin_does_not_switch():
    g = ThreadGovernor(2)
    rng = np.random.default_rng(0)
    for _ in range(3000):
        g.next_threads()
        g.record((1.0 + 0.03 * rng.standard_normal()) * 100, 100)
    assert g.switches == 0


def test_one_thread_has_no_choice_and_bad_records_are_ignored():
    g = ThreadGovernor(1)
    assert not g.active and _drive(g, {1: 1.0}, 100) == [1] * 100
    g = ThreadGovernor(2)
    for _ in range(500):
        g.record(1.0, 0)  # nothing stepped
        g.record(float("nan"), 10)
    assert g.next_threads() == 1 and g.switches == 0
    with pytest.raises(ValueError, match="threads"):
        ThreadGovernor(0)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 threads")
def test_switching_threads_call_by_call_changes_no_bit(monkeypatch):
    """The same 20 bodies with threads switched on every call, and with numba's count
    fixed: the same states, bit for bit (threaded kernel; lanes from 16 a thread)."""
    crawler, y0 = fig9_crawler()

    def run(adaptive: bool) -> np.ndarray:
        batch = BodyBatch([crawler] * 20, np.stack([y0] * 20))
        batch.adaptive_threads = adaptive
        if adaptive:
            flips = iter(range(10**6))
            monkeypatch.setattr(batch.governor, "next_threads",
                                lambda: 1 + next(flips) % 2)
        for _ in range(12):
            batch.advance(0.02)
        batch.observe()
        return batch.state.copy()

    np.testing.assert_array_equal(run(True), run(False))
