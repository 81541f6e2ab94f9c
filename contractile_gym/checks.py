"""The one family of value checks of every parameter: run configs, env keywords, models.

Each check takes the value and its key path in the configuration vocabulary
(``body.c1``, ``contact.nu_f``, ...) and returns the value in its canonical type, or
raises :class:`ParameterError` whose message names that path.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Iterable
from numbers import Integral, Real
from typing import Any

MAX_EXPONENT = 24  # contact exponents nu: d^-nu beyond this underflows near d0


class ParameterError(ValueError):
    """A parameter that cannot be used; the message names its key path."""


_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 6
_REPR.maxlevel = 3


def show(value: Any) -> str:
    """A short repr of a value for a message (long or nested values are abbreviated, so
    a message costs little whatever the input)."""
    return _REPR.repr(value)


def number(value: Any, path: str, *, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, le: float | None = None) -> float:
    """A finite real number within the given bounds (``bool`` is not a number)."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(f"{path} must be a number, got {show(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"{path} must be finite, got {show(value)}")
    if gt is not None and not v > gt:
        raise ParameterError(f"{path} must be > {gt:g}, got {v:g}")
    if ge is not None and not v >= ge:
        raise ParameterError(f"{path} must be >= {ge:g}, got {v:g}")
    if lt is not None and not v < lt:
        raise ParameterError(f"{path} must be < {lt:g}, got {v:g}")
    if le is not None and not v <= le:
        raise ParameterError(f"{path} must be <= {le:g}, got {v:g}")
    return v


def integer(value: Any, path: str, *, ge: int | None = None, le: int | None = None) -> int:
    """An integer (not a float, not a bool) within the given bounds."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(f"{path} must be an integer, got {show(value)}")
    v = int(value)
    if (ge is not None and v < ge) or (le is not None and v > le):
        lo = "-inf" if ge is None else str(ge)
        hi = "inf" if le is None else str(le)
        raise ParameterError(f"{path} must be an integer in [{lo}, {hi}], got {v}")
    return v


def exponent(value: Any, path: str, minimum: int) -> int:
    """A contact exponent nu in [minimum, MAX_EXPONENT]."""
    return integer(value, path, ge=minimum, le=MAX_EXPONENT)


def boolean(value: Any, path: str) -> bool:
    if not isinstance(value, bool):
        raise ParameterError(f"{path} must be true or false, got {show(value)}")
    return value


def choice(value: Any, path: str, options: Iterable[str]) -> str:
    options = tuple(options)
    if not isinstance(value, str) or value not in options:
        raise ParameterError(f"{path} must be one of {', '.join(options)}, got {show(value)}")
    return value


def vector(value: Any, path: str, n: int) -> tuple[float, ...]:
    """A list of n finite numbers; for n = 4 a 2x2 nested list (row-major) is accepted."""
    if n == 4 and isinstance(value, (list, tuple)) and len(value) == 2 and all(
            isinstance(row, (list, tuple)) for row in value):
        value = [c for row in value for c in row]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()  # a numpy array
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise ParameterError(f"{path} must be a list of {n} numbers, got {show(value)}")
    return tuple(number(c, f"{path}[{i}]") for i, c in enumerate(value))
