"""The argument checks of the package, each rule once: a bad value is a ``ValueError`` of the
form ``"{name}={value!r} is invalid: {rule}"``, naming the argument and quoting the value given.

Numbers: :func:`finite` accepts Python and NumPy ints and floats (and returns a Python float)
and rejects bools, complex numbers, strings and everything else; :func:`positive`,
:func:`non_negative` and :func:`bounded` add a range, :func:`pair` reads a ``(low, high)`` pair.

Imports only ``math`` and ``numpy``, so that :mod:`rover_env.terramechanics` (pure numpy) can use
it too.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["invalid", "is_real", "is_int", "finite", "positive", "non_negative", "bounded", "pair"]

_REAL_TYPES = (int, float, np.integer, np.floating)


def invalid(name: str, value: Any, rule: str) -> ValueError:
    """The ValueError of an invalid argument: ``"{name}={value!r} is invalid: {rule}"``."""
    return ValueError(f"{name}={value!r} is invalid: {rule}")


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number: a Python or NumPy int or float, not a bool."""
    return isinstance(value, _REAL_TYPES) and not isinstance(value, (bool, np.bool_))


def finite(name: str, value: Any) -> float:
    """``value`` as a Python float, or ValueError naming the argument if it is not a finite real
    number."""
    if not is_real(value):
        raise invalid(name, value, "must be a real number")
    number = float(value)
    if not math.isfinite(number):
        raise invalid(name, value, "must be finite")
    return number


def positive(name: str, value: Any) -> float:
    """A finite float > 0."""
    number = finite(name, value)
    if number <= 0.0:
        raise invalid(name, value, "must be > 0")
    return number


def non_negative(name: str, value: Any) -> float:
    """A finite float >= 0."""
    number = finite(name, value)
    if number < 0.0:
        raise invalid(name, value, "must be >= 0")
    return number


def bounded(name: str, value: Any, low: float, high: float, unit: str = "",
            low_open: bool = False, high_open: bool = False) -> float:
    """A finite float in [low, high] (open at an end with ``low_open`` / ``high_open``); the
    message names the interval, e.g. ``must be in (0, 45] m`` (``unit`` with its space)."""
    number = finite(name, value)
    above = low < number if low_open else low <= number
    below = number < high if high_open else number <= high
    if not (above and below):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise invalid(name, value, f"must be in {interval}{unit}")
    return number


def pair(name: str, value: Any) -> tuple[float, float]:
    """A (low, high) pair of finite floats with low <= high."""
    try:
        low, high = value
    except (TypeError, ValueError):
        raise invalid(name, value, "must be a pair (low, high)") from None
    low, high = finite(name, low), finite(name, high)
    if low > high:
        raise invalid(name, value, "low must be <= high")
    return low, high


def is_int(value: Any) -> bool:
    """Whether ``value`` is a Python or NumPy int, not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
