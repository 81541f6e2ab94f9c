"""Compile the stepper in a helper process while this process compiles the rest.

With an empty numba cache, the first environment spends about three quarters of its
compile time on one call tree, the stepper (``lane_stepper.advance_serial``: ~16 s of ~22 s
on a 2-core machine), and numba compiles one function at a time under a process-wide
lock.  So on a machine with a second core, :func:`start` has a helper process compile the
stepping kernels into numba's on-disk cache, while this process goes on with the
calibration, the model checks and the observation kernel; the first
:meth:`BodyBatch.advance <contractile_gym.physics.batch.BodyBatch.advance>` then waits for
the helper (:func:`wait`) and numba loads the kernel from the cache.  Before it blocks,
the wait compiles the observation kernel and whatever the caller registered with
:func:`meanwhile` (an env: the kernels of its step).  numba looks in its
cache before it compiles any function, so each process also picks up what the other has
cached first (the contact moments, the right-hand side), and the loaded machine code is
the one this process would have compiled: results are bit for bit the same.

Nothing is started when the kernel is already compiled here or has an entry in the cache
(a warm start), when numba's cache is off or not writable, when numba's JIT is disabled,
on one CPU, in an app that embeds Python (``sys.executable`` is not a Python
interpreter), or with ``CONTRACTILE_GYM_COMPILE_AHEAD=0``.  If the helper fails or takes
longer than :data:`WAIT_LIMIT_S`, this process compiles the kernel itself, as it would have
without the helper.  A forked child does not wait for its parent's helper, and at exit a
helper nobody waited for is ended.
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import os
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path

import numba

from contractile_gym.threads import available_cores

SWITCH = "CONTRACTILE_GYM_COMPILE_AHEAD"  # "0": never start a helper
WAIT_LIMIT_S = 600.0  # then compile here (a cold compile takes ~20 s on 2 cores)

log = logging.getLogger(__name__)


class _Helper:
    """A helper process and the kernels it has reported cached (one line per kernel)."""

    def __init__(self, names: list[str]) -> None:
        env = dict(os.environ, **{SWITCH: "0"})  # the helper itself starts none
        if numba.config.CACHE_DIR:  # it may have been set here in code
            env["NUMBA_CACHE_DIR"] = os.path.abspath(numba.config.CACHE_DIR)
        # the folder that holds this package goes first on the helper's path, so that it
        # imports this very package; it runs in our working directory, where numba reads
        # a .numba_config.yaml
        root = str(Path(__file__).resolve().parents[3])
        code = (f"import sys; sys.path.insert(0, {root!r}); "
                "from contractile_gym.physics.speed.compile_helper import main; "
                "sys.exit(main(sys.argv[1:]))")
        self.proc = subprocess.Popen(
            [sys.executable, "-c", code, *names], env=env, text=True,
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self.ready = {name: threading.Event() for name in names}
        self.reader = threading.Thread(target=self._read, daemon=True,
                                       name="contractile_gym compile-ahead reader")
        self.reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        with self.proc.stdout:
            for line in self.proc.stdout:
                event = self.ready.get(line.strip())
                if event is not None:
                    event.set()
        rc = self.proc.wait()
        if rc:
            log.debug("compile-ahead helper exited with %s; compiling here instead", rc)
        for event in self.ready.values():  # ended: nobody waits for it any longer
            event.set()

    def stop(self) -> None:
        """End the process (if it still runs) and its reader."""
        if self.proc.poll() is None:
            self.proc.terminate()
        self.reader.join(10)


_helpers: dict[str, _Helper] = {}  # kernel name -> the helper compiling it


def _forget_helpers() -> None:
    """In a forked child: the helpers are the parent's, and their reader threads are not
    in the child, so nobody would report to it; it loads or compiles kernels itself."""
    _helpers.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_helpers)


@atexit.register
def _stop_helpers() -> None:
    """At exit, end the helpers nobody waited for: no helper outlives its process."""
    for helper in set(_helpers.values()):
        helper.stop()
    _helpers.clear()


def _is_python(executable: str) -> bool:
    """Whether ``executable`` is a Python interpreter (not an app that embeds one)."""
    return Path(executable).name.lower().startswith(("python", "pypy"))


def _worth_a_helper(kernel) -> bool:
    """Whether ``kernel`` (a numba dispatcher) is neither compiled here nor cached, and
    numba would cache what a helper compiles for it."""
    if (kernel.overloads or os.environ.get(SWITCH, "1") == "0" or numba.config.DISABLE_JIT
            or not _is_python(sys.executable)):
        return False
    if available_cores() < 2:
        return False
    try:  # numba's cache internals; anything unexpected: no helper
        cache = kernel._cache._cache_file
        if os.path.exists(cache._index_path):
            return False
        os.makedirs(cache._cache_path, exist_ok=True)
        return os.access(cache._cache_path, os.W_OK)
    except (AttributeError, OSError):
        return False


def _cache_folder(kernel) -> str | None:
    """Where numba caches ``kernel``, if it is not compiled here nor cached there yet."""
    if kernel.overloads or numba.config.DISABLE_JIT:
        return None
    try:  # numba's cache internals; anything unexpected: say nothing
        cache = kernel._cache._cache_file
        return None if os.path.exists(cache._index_path) else str(cache._cache_path)
    except AttributeError:
        return None


_announced = False


def announce_compile(kernel) -> None:
    """Say on stderr, once per process, that the core is being compiled when ``kernel``
    (the stepper) is neither compiled nor cached: a cold start takes a minute or more
    with nothing else to show for it."""
    global _announced
    folder = None if _announced else _cache_folder(kernel)
    if folder is None:
        return
    _announced = True
    log.warning("contractile_gym: compiling the numba core (once: about 30 s on 2 cores, "
                "longer on a busy machine; then cached in %s)", folder)


def start(kernels: Mapping[str, object]) -> None:
    """Start a helper that compiles ``kernels`` ({name in batch.KERNELS: dispatcher}) into
    the cache, those worth it (see the module docstring); returns at once."""
    names = [n for n, k in kernels.items() if n not in _helpers and _worth_a_helper(k)]
    if not names:
        return
    try:
        helper = _Helper(names)
    except OSError as err:  # cannot start a process: compile here
        log.debug("compile-ahead helper not started: %s", err)
        return
    _helpers.update(dict.fromkeys(names, helper))


_meanwhile: list[Callable[[], object]] = []  # the work of the open meanwhile blocks


@contextlib.contextmanager
def meanwhile(work: Callable[[], object]) -> Iterator[None]:
    """Within the block, the first :func:`wait` that waits for a helper calls ``work``
    first (once): what the caller will compile next anyway, compiled during the wait.
    Without a helper to wait for (a warm cache), ``work`` is never called."""
    _meanwhile.append(work)
    try:
        yield
    finally:
        if work in _meanwhile:
            _meanwhile.remove(work)


def wait(name: str, warm: Callable[[], object] | None = None) -> None:
    """If a helper compiles kernel ``name``: call ``warm`` and the work of the open
    :func:`meanwhile` blocks (to compile something else here meanwhile), then wait until
    the helper has cached the kernel, has ended, or WAIT_LIMIT_S has passed."""
    helper = _helpers.pop(name, None)
    if helper is None:
        return
    if warm is not None:
        warm()
    while _meanwhile:
        _meanwhile.pop(0)()
    if not helper.ready[name].wait(WAIT_LIMIT_S):
        log.debug("compile-ahead helper still busy after %g s; compiling here", WAIT_LIMIT_S)


def busy(name: str) -> bool:
    """Whether a helper is still compiling kernel ``name`` (a caller that has another
    kernel for the same work can use that one meanwhile)."""
    helper = _helpers.get(name)
    return helper is not None and not helper.ready[name].is_set()


def pending() -> tuple[str, ...]:
    """The kernels a helper is compiling that nobody has waited for yet."""
    return tuple(_helpers)
