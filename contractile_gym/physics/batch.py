"""A batch of bodies advanced together: the Python face of the compiled core.

>>> batch = BodyBatch([model] * 64, np.stack([state] * 64))
>>> batch.advance(0.02)          # one compiled call moves all 64 bodies by 0.02 s
>>> obs = batch.observe()        # energies, P, G, Q, ... one row per body
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator, Sequence

import numba
import numpy as np

from contractile_gym.physics.model import layout, limits
from contractile_gym.physics.model.observation import observe_parallel, observe_serial
from contractile_gym.physics.model.params import BodyModel
from contractile_gym.physics.solver.bodies import PLANE
from contractile_gym.physics.solver.integrator import (
    CONTROLS,
    COUNT_ACCEPTED,
    COUNT_REJECTED,
    N_COUNTERS,
    SMOOTH_FORCE,
)
from contractile_gym.physics.speed import compile_ahead
from contractile_gym.physics.speed.lane_stepper import (
    LANES,
    advance_lanes,
    advance_parallel,
    advance_serial,
    lanes_fit,
)
from contractile_gym.physics.speed.thread_governor import ThreadGovernor
from contractile_gym.physics.speed.work_queue import claim_order

# env episodes at 1e-3: energy residual within ~1e-3 of the mechanical energy for any action
# pattern (benchmarks/energy_audit.py); use 1e-4..1e-6 for physics
DEFAULT_TOL = 1e-3
DEFAULT_ENERGY_CONTROL = "energy_test"
DEFAULT_MAX_STEPS = 10_000_000
FIRST_TRIAL_STEP = 1e-4  # s; the controller adapts it within a few steps
ADHESION_RAMP_PIECES = 10  # steps in which ramp_adhesion spreads a change of beta_a
# the threaded kernels from this many bodies on (and when numba has more than one thread):
# a body's step is long enough for threads to pay from 2 bodies; the much cheaper
# observation only from 8 (docs/speed_history.md)
PARALLEL_MIN_BODIES = 2
PARALLEL_MIN_OBSERVE = 8
# the stepper in lanes from this many bodies a thread (2 blocks of lanes): with one block
# a thread the lanes only break even with the threaded kernel (docs/speed_history.md)
LANES_MIN_PER_THREAD = 2 * LANES
# "0": every call uses numba's thread count as set (no ThreadGovernor), e.g. to time it
ADAPTIVE_THREADS = "CONTRACTILE_GYM_ADAPTIVE_THREADS"
# the stepping kernels by name (the names compile_ahead.py's helper is given)
KERNELS = {"advance_serial": advance_serial, "advance_parallel": advance_parallel,
           "advance_lanes": advance_lanes}

STATUS_MESSAGES = {
    layout.STATUS_STEP_TOO_SMALL: "the step size underflowed (the tolerance cannot be met "
    "without reaching the support)",
    layout.STATUS_TOO_MANY_STEPS: "the step budget (max_steps) was exhausted",
    layout.STATUS_NONFINITE: "the state became non-finite",
    layout.STATUS_BAD_INPUT: "the input state or drive is non-finite or inadmissible",
}


class IntegrationError(RuntimeError):
    """Raised when a body cannot be advanced; its state is left at the last good time."""


class BodyBatch:
    """N bodies, each with its own parameters, state, drive and clock."""

    def __init__(
        self,
        models: Sequence[BodyModel],
        states: np.ndarray,
        t0: float | np.ndarray = 0.0,
        tol: float = DEFAULT_TOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        energy_control: str = DEFAULT_ENERGY_CONTROL,
    ) -> None:
        tol = limits.check_tol(tol)
        if energy_control not in CONTROLS:
            raise ValueError(f"energy_control must be one of {sorted(CONTROLS)}, "
                             f"got {energy_control!r}")
        n = len(models)
        states = np.array(states, dtype=float, ndmin=2)
        if states.shape != (n, layout.NY):
            raise ValueError(f"states must have shape ({n}, {layout.NY}), got {states.shape}")
        packed = [m.pack() for m in models]
        self.models = list(models)
        self.prm = np.stack([p[0] for p in packed])
        self.iprm = np.stack([p[1] for p in packed])
        self.verts = np.stack([p[2] for p in packed])
        self.drive = np.stack([p[3] for p in packed])
        self.state = states
        self.t = np.broadcast_to(np.asarray(t0, dtype=float), (n,)).copy()
        self.tol = float(tol)
        # how each step's energy balance is held: the energy test, or relaxation
        # (integrator.py); read on every call
        self.energy_control = energy_control
        self.max_steps = int(max_steps)
        self.h = np.full(n, FIRST_TRIAL_STEP)  # afterwards the last accepted step
        self.status = np.zeros(n, dtype=np.int64)
        # accepted, rejected steps, and of them those the energy test decided (integrator.COUNT_*)
        self.counters = np.zeros((n, N_COUNTERS), dtype=np.int64)
        self._kernels: dict[int, str] = {}  # thread count -> stepping kernel
        compile_ahead.announce_compile(advance_serial)
        # a cold cache: a helper compiles the kernels meanwhile (the fallbacks first), for
        # one thread (where the governor starts) and for numba's count
        counts = dict.fromkeys((1, numba.get_num_threads()))
        compile_ahead.start({name: KERNELS[name] for name in dict.fromkeys(
            [kernel_name(n, self.iprm, lanes=False, threads=c) for c in counts]
            + [kernel_name(n, self.iprm, threads=c) for c in counts])})
        # the stepper's cache: the smooth part of each body's Jacobian and its age (steps)
        self.jac_smooth = np.zeros((n, layout.NQ, 2 * layout.NQ))
        self.jac_age = np.full(n, SMOOTH_FORCE, dtype=np.int64)
        self._t_end = np.empty(n)
        # numba's threads or one, call by call, whichever is faster (thread_governor.py)
        self.adaptive_threads = os.environ.get(ADAPTIVE_THREADS, "1") != "0"
        self.governor = ThreadGovernor(numba.get_num_threads())
        self._cycle_start: float | None = None  # the last stepping call's start, its steps
        self._cycle_steps = 0

    def __len__(self) -> int:
        return self.state.shape[0]

    def advance(self, duration: float | np.ndarray, raise_on_failure: bool = True) -> np.ndarray:
        """Advance every body by ``duration`` seconds (scalar or per body) in one call.

        Returns the status per body (0 = ok).  Bodies that failed earlier stay put.
        """
        threads = self._call_threads()
        name = self.stepping_kernel(threads)
        if compile_ahead.busy(name):  # the lanes still compile: the same steps without them
            name = kernel_name(len(self), self.iprm, lanes=False, threads=threads)
        compile_ahead.wait(name, warm=self.observe)  # the observation compiles meanwhile
        failed = self._step_with(name, duration, threads)
        if failed and raise_on_failure:
            bad = np.flatnonzero(self.status != layout.STATUS_OK)
            b = int(bad[0])
            raise IntegrationError(
                f"{len(bad)} of {len(self)} bodies could not be advanced; body {b} stopped at "
                f"t = {self.t[b]:.6g} s: {STATUS_MESSAGES[int(self.status[b])]}")
        return self.status

    def stepping_kernel(self, threads: int | None = None) -> str:
        """The name of the kernel (a key of KERNELS) that steps this batch on ``threads``
        threads (None: numba's count), once its kernels are compiled."""
        threads = numba.get_num_threads() if threads is None else threads
        if threads not in self._kernels:
            self._kernels[threads] = kernel_name(len(self), self.iprm, threads=threads)
        return self._kernels[threads]

    def _step_with(self, name: str, duration: float | np.ndarray,
                   threads: int | None = None) -> int:
        """Advance by ``duration`` with stepping kernel ``name`` on ``threads`` threads
        (None: numba's count); the number failed."""
        if isinstance(duration, (float, int)):
            np.add(self.t, duration, out=self._t_end)
        else:
            np.add(self.t, np.broadcast_to(np.asarray(duration, dtype=float), self.t.shape),
                   out=self._t_end)
        args = (PLANE, self.t, self._t_end, self.state, self.prm, self.iprm, self.verts, self.drive,
                self.tol, CONTROLS[self.energy_control], self.h, self.status, self.counters,
                self.max_steps, self.jac_smooth,
                self.jac_age)
        steps = self._steps_so_far()
        if name == "advance_serial":
            failed = advance_serial(*args)
        else:
            order = claim_order(self.state, self.prm)  # the likely longest bodies first
            with self._numba_threads(threads) as count:
                if name == "advance_parallel":
                    failed = advance_parallel(*args, order)
                else:
                    fill = min(LANES, -(-len(self) // count))  # spread over the threads
                    failed = advance_lanes(*args, order, fill)
        self._cycle_steps = self._steps_so_far() - steps
        return failed

    def _steps_so_far(self) -> int:
        return int(self.counters[:, COUNT_ACCEPTED:COUNT_REJECTED + 1].sum())

    def _record_cycle(self) -> None:
        """Give the governor the last call's cycle: the wall time from its start to this
        one's, with the integrator steps it made.  A cycle holds what the caller did in
        between (the env's own work, a policy), which idle threads that keep spinning can
        slow as much as the call itself.  (The steps are counted around the call: a reset
        in between zeroes a body's counters.)"""
        now = time.perf_counter()
        if self._cycle_start is not None:
            self.governor.record(now - self._cycle_start, self._cycle_steps)
        self._cycle_start = now

    def _call_threads(self) -> int:
        """The thread count of the next stepping call: the governor's choice, told first
        how the last call's cycle went (numba's count as set when ``adaptive_threads`` is
        off)."""
        threads = numba.get_num_threads()
        if not self.adaptive_threads:
            return threads
        if self.governor.options[0] != threads:  # the caller changed numba's count
            self.governor = ThreadGovernor(threads)
            self._cycle_start = None
        self._record_cycle()
        return self.governor.next_threads()

    @contextlib.contextmanager
    def _numba_threads(self, threads: int | None) -> Iterator[int]:
        """numba's thread count set to ``threads`` for one call (None: as it is), and
        restored afterwards."""
        previous = numba.get_num_threads()
        if threads is None or threads == previous:
            yield previous
            return
        numba.set_num_threads(threads)
        try:
            yield threads
        finally:
            numba.set_num_threads(previous)

    def reset_body(self, body: int, state: np.ndarray, t: float = 0.0) -> None:
        """Restart one body from ``state`` at time ``t``: fresh step size, status,
        counters and stepper cache, so its run does not depend on what it did before."""
        self.state[body] = state
        self.t[body] = t
        self.h[body] = FIRST_TRIAL_STEP
        self.status[body] = layout.STATUS_OK
        self.counters[body] = 0
        self.jac_age[body] = SMOOTH_FORCE

    def set_model(self, body: int, model: BodyModel,
                  packed: tuple[np.ndarray, ...] | None = None) -> None:
        """Give one body another model (its prm, iprm, verts and drive rows; ``packed`` is
        ``model.pack()`` when the caller has it); follow with :meth:`reset_body`, since
        the state of the old body need not suit the new one."""
        prm, iprm, verts, drive = model.pack() if packed is None else packed
        self.models[body] = model
        self._kernels = {}  # the kernel may change with the integer parameters
        self.prm[body] = prm
        self.iprm[body] = iprm
        self.verts[body] = verts
        self.drive[body] = drive
        self.jac_age[body] = SMOOTH_FORCE  # the mass and stiffness changed

    def observe(self) -> np.ndarray:
        """Observation rows (N, layout.NO): energies, P, dP/dt, G, Q, power, contact force
        (columns ``layout.O_*``; by name: :meth:`observe_named`)."""
        args = (self.t, self.state, self.prm, self.iprm, self.verts, self.drive)
        if len(self) < PARALLEL_MIN_OBSERVE:
            return observe_serial(*args)
        threads = self.governor.next_threads() if self.adaptive_threads else None
        with self._numba_threads(threads):  # as many as the steps have
            return observe_parallel(*args)

    def observe_named(self) -> dict[str, np.ndarray]:
        """The observation rows by name (``layout.OBSERVATION_COLUMNS``): energies (N,),
        ``P``, ``Pdot``, ``G``, ``Q`` (N, 2, 2), ``contact_force`` (N, 2), ..."""
        return named_columns(self.observe())

    def set_density(self, body: int, density: float) -> None:
        """Change one body's density (the paper's detachment "trick"), velocities kept.

        The jump of kinetic and gravity energy this causes is booked as external work,
        so the energy balance stays exact.
        """
        if not density > 0:
            raise ValueError(f"density must be > 0, got {density!r}")
        before = self.observe()[body]
        ratio = density / self.prm[body, layout.P_RHO]
        for idx in (layout.P_RHO, layout.P_MASS, layout.P_E11, layout.P_E12, layout.P_E22):
            self.prm[body, idx] *= ratio
        self.jac_age[body] = SMOOTH_FORCE  # the mass changed
        after = self.observe()[body]
        self.state[body, layout.Z_WORK] += (after[layout.O_KINETIC] + after[layout.O_GRAVITY]
                                       - before[layout.O_KINETIC] - before[layout.O_GRAVITY])

    def set_adhesion(self, beta_a: np.ndarray | float, bodies=None) -> np.ndarray:
        """Set the attractive adhesion coefficient beta_a (Pa m^nu_a) of ``bodies`` (an
        index array or mask; None: all), as a cell makes or releases its adhesions.

        At fixed state this changes the contact potential by
        dW = -(beta_a_new - beta_a_old) int d^(1 - nu_a) dA / (nu_a - 1); that jump is
        booked as external work (as :meth:`set_density` does), so the energy balance stays
        exact.  Returns dW per selected body (J per m depth).  An env with controllable
        adhesion passes ``level * beta_a_max``, level in [0, 1] (docs/physics.md).
        """
        idx = np.arange(len(self)) if bodies is None else np.arange(len(self))[bodies]
        idx = np.atleast_1d(idx)
        new = np.broadcast_to(np.asarray(beta_a, dtype=float), idx.shape)
        if not np.all(np.isfinite(new) & (new >= 0.0)):
            raise ValueError(f"beta_a must be finite and >= 0, got {beta_a!r}")
        nu = self.iprm[idx]
        if np.any((new > 0.0) & (nu[:, layout.I_NU_A] >= nu[:, layout.I_NU_R])):
            raise ValueError("beta_a > 0 needs nu_a < nu_r (repulsion must win as d -> 0)")
        before = self._contact_potential(idx)
        self.prm[idx, layout.P_BETA_A] = new
        dw = self._contact_potential(idx) - before
        # booked as the observed difference, so the balance sees exactly what it books;
        # not finite only for a body already at the support (its step would have failed)
        self.state[idx, layout.Z_WORK] += dw
        # The stepper's smooth Jacobian cache (jac_smooth, jac_age) is contact-free
        # (jacobian.contact_free zeroes beta_a) and the contact part is rebuilt every step,
        # so unlike set_density there is nothing to refresh: a run in which beta_a does
        # not change stays bit for bit the same.
        return dw

    def ramp_adhesion(self, beta_a: np.ndarray, bodies: np.ndarray, duration,
                      pieces: int = ADHESION_RAMP_PIECES) -> np.ndarray:
        """Advance every body by ``duration`` while beta_a of the ``bodies`` (a mask) moves
        linearly to ``beta_a`` (N,), in ``pieces`` equal steps (each booked as work by
        :meth:`set_adhesion`) at the starts of equal sub-intervals.  Spread out, the
        release of a deep well lets the body follow its equilibrium; a single jump frees
        the repulsion the well compresses at once and throws the body off (docs/physics.md).
        Returns the status per body; a body that failed in one piece stays put after it."""
        idx = np.flatnonzero(bodies)
        old = self.prm[idx, layout.P_BETA_A].copy()
        target = np.asarray(beta_a, dtype=float)[idx]
        part = np.asarray(duration, dtype=float) / pieces
        for j in range(1, pieces + 1):
            self.set_adhesion(old + (target - old) * (j / pieces), idx)
            self.advance(part if part.ndim else float(part), raise_on_failure=False)
        return self.status

    def _contact_potential(self, idx: np.ndarray) -> np.ndarray:
        """W of the bodies ``idx`` (the same kernel as observe's O_CONTACT)."""
        rows = observe_serial(self.t[idx], self.state[idx], self.prm[idx], self.iprm[idx],
                              self.verts[idx], self.drive[idx])
        return rows[:, layout.O_CONTACT]


def kernel_name(bodies: int, iprm: np.ndarray | None = None, lanes: bool = True,
                threads: int | None = None) -> str:
    """The stepping kernel of a batch of ``bodies`` (a key of KERNELS) with integer
    parameter rows ``iprm`` (None: the envs' soft disks) on ``threads`` threads (None:
    numba's count); ``lanes=False``: the kernel without lanes (the same results, bit for
    bit: the one used while the lanes compile)."""
    if threads is None:
        threads = numba.get_num_threads()
    if lanes and bodies >= LANES_MIN_PER_THREAD * threads and (iprm is None or lanes_fit(iprm)):
        return "advance_lanes"
    threaded = bodies >= PARALLEL_MIN_BODIES and threads > 1
    return "advance_parallel" if threaded else "advance_serial"


def compile_ahead_for(bodies: int) -> None:
    """Have a helper process compile the stepping kernels of an env of ``bodies`` bodies
    (if the cache is cold; see compile_ahead.py): the serial one, which settles its rest
    state, and its batch's.  Returns at once."""
    # in this order: the rest state, then the batch's kernels, the lanes last (the batch
    # steps without them until they are cached)
    compile_ahead.announce_compile(advance_serial)
    counts = dict.fromkeys((1, numba.get_num_threads()))  # the governor's two choices
    names = dict.fromkeys(["advance_serial"]
                          + [kernel_name(bodies, lanes=False, threads=c) for c in counts]
                          + [kernel_name(bodies, threads=c) for c in counts])
    compile_ahead.start({name: KERNELS[name] for name in names})


def named_columns(rows: np.ndarray) -> dict[str, np.ndarray]:
    """Observation rows (..., layout.NO) as named views (see ``BodyBatch.observe_named``)."""
    out = {}
    for name, (col, size) in layout.OBSERVATION_COLUMNS.items():
        block = rows[..., col:col + size]
        out[name] = block[..., 0] if size == 1 else (
            block.reshape(*rows.shape[:-1], 2, 2) if size == 4 else block)
    return out
