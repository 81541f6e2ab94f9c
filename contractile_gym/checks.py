"""The one family of value checks of every parameter: run configs, env keywords, models.

Each check takes the value and its key path in the configuration vocabulary
(``body.c1``, ``contact.nu_f``, ...) and returns the value in its canonical type, or
raises :class:`ParameterError` whose message names that path.
"""

from __future__ import annotations

import math
import reprlib
import sys
from collections.abc import Iterable, Mapping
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


def _bound(v: float) -> str:
    return str(v) if isinstance(v, Integral) else f"{v:g}"  # integers in full


def bounds_text(*, gt: float | None = None, ge: float | None = None,
                lt: float | None = None, le: float | None = None) -> str:
    """The bounds of a check as a message writes them: ``>= 0``, ``in (0, 0.1]``, or ''."""
    lower = (">", gt) if gt is not None else (">=", ge) if ge is not None else None
    upper = ("<", lt) if lt is not None else ("<=", le) if le is not None else None
    if lower and upper:
        return (f"in {'(' if lower[0] == '>' else '['}{_bound(lower[1])}, "
                f"{_bound(upper[1])}{')' if upper[0] == '<' else ']'}")
    bound = lower or upper
    return f"{bound[0]} {_bound(bound[1])}" if bound else ""


def number(value: Any, path: str, *, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, le: float | None = None) -> float:
    """A finite real number within the given bounds (``bool`` is not a number)."""
    if isinstance(value, bool) or not isinstance(value, Real):
        bounds = bounds_text(gt=gt, ge=ge, lt=lt, le=le)
        raise ParameterError(f"{path} must be a number{' ' + bounds if bounds else ''}, got "
                             f"{show(value)}")
    fits_float(value, path)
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


def fits_float(value: Any, path: str) -> None:
    """Refuse an integer anywhere in ``value`` (nested mappings and lists included) that no
    float can hold: YAML reads ``1000...0`` as an int, and ``float()`` of one above ~1.8e308
    raises OverflowError far from the key it came from."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            fits_float(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            fits_float(item, f"{path}[{i}]")
    elif isinstance(value, Integral) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            digits = int(int(value).bit_length() * math.log10(2)) + 1
            raise ParameterError(f"{path} is too large: an integer of about {digits} digits "
                                 f"(a number must be below {sys.float_info.max:.3g})") from None


def integer(value: Any, path: str, *, ge: int | None = None, le: int | None = None) -> int:
    """An integer (not a float, not a bool) within the given bounds."""
    bounds = " " + bounds_text(ge=ge, le=le) if ge is not None or le is not None else ""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(f"{path} must be an integer{bounds}, got {show(value)}")
    v = int(value)
    if (ge is not None and v < ge) or (le is not None and v > le):
        raise ParameterError(f"{path} must be an integer{bounds}, got {v}")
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


def text(value: Any, path: str) -> str:
    """A non-empty string."""
    if not isinstance(value, str) or not value:
        raise ParameterError(f"{path} must be a non-empty string, got {show(value)}")
    return value


def mapping(value: Any, path: str, allowed: Iterable[str] | None = None) -> dict:
    """A mapping (``None``: an empty one) whose keys are all in ``allowed`` (when given);
    an unknown key is named by its full path (``path.key``)."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ParameterError(f"{path} must be a mapping, got {show(value)}")
    if allowed is not None:
        allowed = tuple(allowed)
        for key in value:
            if key not in allowed:
                where = f"{path}.{key}" if path else str(key)
                raise ParameterError(f"unknown key {show(where)} (allowed: "
                                     f"{', '.join(allowed)})")
    return dict(value)
