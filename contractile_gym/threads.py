"""Thread counts of numba (the physics kernels) and torch (the policy) for one process.

By default a process uses every core it may run on.  Several processes at once (parallel
jobs, benchmarks beside training) should split the cores instead, e.g. ``--threads 1``
each on a machine with as many cores as jobs; otherwise numba's and torch's threads of
every process compete for the same cores and all of them run slower.
"""

from __future__ import annotations

import argparse
import os

__all__ = ["add_threads_argument", "available_cores", "available_threads", "check_threads",
           "set_threads"]


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # macOS, Windows
        return os.cpu_count() or 1


def available_threads() -> int:
    """Cores this process may run on, at most numba's thread pool size."""
    import numba

    return max(1, min(available_cores(), int(numba.config.NUMBA_NUM_THREADS)))


def check_threads(n: int) -> int:
    """``n`` if it is a valid thread count; ValueError naming ``--threads`` otherwise."""
    available = available_threads()
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= available:
        raise ValueError(f"--threads must be an integer from 1 to {available} (the cores "
                         f"available to this process), got {n!r}")
    return n


def set_threads(n: int | None = None) -> int:
    """Set numba's and torch's thread counts to ``n`` (None: all available cores).

    Returns the count set.  torch is set too when it is installed (it is imported here).
    """
    n = available_threads() if n is None else check_threads(n)
    import numba

    numba.set_num_threads(n)
    try:
        import torch
    except ImportError:  # pragma: no cover - torch is a dependency
        return n
    torch.set_num_threads(n)
    return n


def _threads_type(text: str) -> int:
    from contractile_gym.cli_args import integer

    n = integer(text)
    try:
        return check_threads(n)
    except ValueError as err:  # argparse prefixes "argument --threads: "
        raise argparse.ArgumentTypeError(str(err).removeprefix("--threads ")) from None


def add_threads_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--threads N`` (checked while parsing: 1 <= N <= the available cores)."""
    parser.add_argument(
        "--threads", type=_threads_type, metavar="N", default=None,
        help=f"numba and torch threads of this process (default: all {available_threads()} "
        "available cores; give each of several processes running at once its share, "
        "e.g. --threads 1)")
