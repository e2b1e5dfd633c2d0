"""Input checks shared by the public wrappers; each raises a :mod:`gearsim.errors` class
whose message names the parameter, its value and the valid range."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ParameterError, ParameterTypeError


def real(name: str, value: object, what: str = "a finite number") -> float:
    """A finite real scalar (bool rejected) as float; ``what`` describes the valid range."""
    if type(value) is float and math.isfinite(value):  # the common case, without the ABC checks
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterTypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"{name} = {v} is out of range: {what}")
    return v


def positive(name: str, value: object, unit: str) -> float:
    if type(value) is float and 0.0 < value < math.inf:  # the common case, no message built
        return value
    what = f"a finite number > 0 ({unit})"
    v = real(name, value, what)
    if not v > 0:
        raise ParameterError(f"{name} = {v} is out of range: {what}")
    return v


def in_open_interval(name: str, value: object, lo: float, hi: float, what: str) -> float:
    v = real(name, value, what)
    if not lo < v < hi:
        raise ParameterError(f"{name} = {v} is out of range: {what}")
    return v


def integer(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer():
            raise ParameterTypeError(f"{name} must be an int, got {type(value).__name__} {value!r}; pass {int(float(value))}")
        raise ParameterTypeError(f"{name} must be an int, got {type(value).__name__} {value!r}")
    v = int(value)
    if v < minimum:
        raise ParameterError(f"{name} = {v} is out of range: an integer >= {minimum}")
    return v


def choice(name: str, value: object, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        raise ParameterError(f"{name} = {value!r} is not one of {', '.join(repr(o) for o in options)}")
    return value


def finite_array(name: str, value: object) -> np.ndarray:
    """A float64 array of any shape (a scalar gives shape ()) with only finite entries."""
    if isinstance(value, (str, bytes)):
        raise ParameterTypeError(f"{name} must be an array of real numbers, got {type(value).__name__}")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterTypeError(f"{name} must be an array of real numbers: {e}") from None
    bad = ~np.isfinite(a)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ParameterError(f"{name}{list(where)} = {a[bad][0]} is out of range: finite numbers")
    return a


def signal(name: str, value: object, min_size: int = 1) -> np.ndarray:
    """A finite, contiguous 1-D float64 signal of at least ``min_size`` samples."""
    a = finite_array(name, value)
    if a.ndim != 1:
        raise ParameterError(f"{name} has shape {a.shape}: expected a 1-D signal")
    if a.size < min_size:
        raise ParameterError(f"{name} = {a.tolist()} is out of range: a signal of at least {min_size} samples")
    return np.ascontiguousarray(a)
