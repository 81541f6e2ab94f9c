"""How many threads a batch's next call gets: one, or all of numba's where that is faster.

Threads pay when they have cores to themselves.  When another process (a learner's
gradient steps, a second job) takes a core, a thread that has claimed a body can be
descheduled for a whole time slice while the others wait for it at the end of the call,
and a call can take ten times as long as with one thread.  Nothing outside tells which
case holds, and it changes while a process runs, so the governor measures: it runs the
batch with the current count, and now and then a few calls with the other one, comparing
the wall time per integrator step of a call's whole cycle, from its start to the
next call's (a measure the physics of the moment barely moves; the cycle includes what the
caller does in between, which threads that spin after a call slow too).

It starts with one thread, the count that cannot collapse, and takes the other only after
it has won two probes in a row (one lucky window must not cost a whole gap of collapsed
calls).  A probe that loses makes the next one wait four times as long, and one that loses
clearly after a few calls (a collapse costs several times) ends there, so that probing
costs a short run on a shared machine little (two probes in its first 600 calls).

The results do not depend on the choice: every body is stepped by the same code whatever
thread takes it (the stepper's bit-for-bit tests), so only the speed does.
"""

from __future__ import annotations

__all__ = ["ThreadGovernor"]

WARMUP_CALLS = 3  # not measured: the first calls compile and fill caches
WINDOW = 32  # calls measured per count before a comparison
FIRST_GAP = WINDOW  # calls before the first probe of the other count
MAX_GAP = 4096  # a probe that keeps losing comes back at least this often
BACKOFF = 4  # a losing probe multiplies the gap before the next one by this
MARGIN = 0.1  # the other count must be this much faster per step to be taken
EARLY_CALLS = 4  # a probe this long that is already CLEAR_LOSS slower ends at once
CLEAR_LOSS = 1.3  # slower per step than this many times the current count: a clear loss
WINS_TO_SWITCH = 2  # probes in a row the other count must win to be taken


class ThreadGovernor:
    """Chooses between 1 and ``threads`` for each call of one batch (see the module)."""

    def __init__(self, threads: int) -> None:
        if threads < 1:
            raise ValueError(f"threads must be >= 1, got {threads!r}")
        self.options = (threads, 1)
        self.current = 1
        self.gap = FIRST_GAP
        self._calls = 0  # measured calls since the last comparison (or the start)
        self._probing = False
        self._warmup = WARMUP_CALLS
        self._own: list[tuple[float, int]] = []  # the current count's last WINDOW calls
        self._probe: list[tuple[float, int]] = []
        self._wins = 0  # probes in a row the other count has won
        self.switches = 0

    @property
    def active(self) -> bool:
        """Whether there is a choice at all (more than one thread)."""
        return self.options[0] > 1

    @property
    def other(self) -> int:
        return self.options[1] if self.current == self.options[0] else self.options[0]

    def next_threads(self) -> int:
        """The thread count of the next call."""
        return self.other if self._probing else self.current

    def record(self, seconds: float, steps: int) -> None:
        """The wall time and the integrator steps (all bodies) of the call just made with
        :meth:`next_threads` (its cycle, up to the next call)."""
        if not self.active:
            return
        if self._warmup > 0:
            self._warmup -= 1
            return
        if steps <= 0 or not seconds >= 0.0:  # nothing stepped: nothing learnt
            return
        if self._probing:
            self._probe.append((seconds, steps))
            if len(self._probe) >= WINDOW or self._clearly_losing():
                self._compare()
            return
        self._own.append((seconds, steps))
        del self._own[:-WINDOW]
        self._calls += 1
        if self._calls >= self.gap and len(self._own) == WINDOW:
            self._probing = True

    def _clearly_losing(self) -> bool:
        return (len(self._probe) >= EARLY_CALLS
                and _per_step(self._probe) > CLEAR_LOSS * _per_step(self._own))

    def _compare(self) -> None:
        own, probe = _per_step(self._own), _per_step(self._probe)
        won = len(self._probe) >= WINDOW and probe < (1.0 - MARGIN) * own
        self._wins = self._wins + 1 if won else 0
        if self._wins >= WINS_TO_SWITCH:
            self.current = self.other
            self._own = self._probe
            self._wins = 0
            self.switches += 1  # the gap is kept: a lucky window must not start a flip-flop
        elif not won:
            self.gap = min(BACKOFF * self.gap, MAX_GAP)
        self._probe = []
        self._probing = False
        # after a first win the confirming probe comes as soon as the own count has a
        # fresh window
        self._calls = self.gap - WINDOW if self._wins else 0


def _per_step(calls: list[tuple[float, int]]) -> float:
    """Wall time per step over the calls, the longest one left out: a cycle that held
    something else (a learner's gradient steps between two rollouts) does not decide, but
    the stalls of a descheduled thread, which come often, do (a median would hide them)."""
    kept = sorted(calls)[:-1] if len(calls) > 2 else calls
    return sum(s for s, _ in kept) / sum(n for _, n in kept)
