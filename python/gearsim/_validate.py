"""Input checks shared by the public wrappers; each raises a :mod:`gearsim.errors` class
whose message names the parameter, its value and the valid range.

The parameter dataclasses (``Gear``, ``Crack``, ``System``) check only types here
(:func:`number`, :func:`count`, :func:`string`) and leave every range and every option to the
Rust kernel (``_core.check_gear``/``check_crack``/``check_system``, :func:`option`), so each
rule has one owner and one message. :data:`OPTIONS` is the kernel's table of string options.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import re
import sys
import types
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from . import _core
from .errors import GearsimError, ParameterError, ParameterTypeError, ValidityWarning

#: Every string option, {parameter: valid names}, from the Rust enums that own them.
OPTIONS: dict[str, tuple[str, ...]] = dict(_core.options())


def number(name: str, value: object) -> float:
    """A real scalar (bool rejected) as float, NaN and inf included: the kernel checks ranges."""
    if type(value) is float:
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterTypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    return float(value)


def count(name: str, value: object) -> int:
    """An integer (bool rejected) as int, any sign: the kernel checks ranges."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and float(value).is_integer():
            raise ParameterTypeError(f"{name} must be an int, got {type(value).__name__} {value!r}; pass {int(float(value))}")
        raise ParameterTypeError(f"{name} must be an int, got {type(value).__name__} {value!r}")
    return int(value)


def string(name: str, value: object) -> str:
    """A str, for an option whose names the kernel checks."""
    if not isinstance(value, str):
        raise ParameterTypeError(f"{name} must be a str (one of {', '.join(map(repr, OPTIONS.get(name, ())))}), "
                                 f"got {type(value).__name__} {value!r}")
    return value


def option(name: str, value: object) -> str:
    """One of the names of the kernel's option ``name`` (a key of :data:`OPTIONS`)."""
    _core.check_option(name, string(name, value))
    return value  # type: ignore[return-value]


_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep
_DATACLASSES = os.path.abspath(dataclasses.__file__)


def _caller_stacklevel() -> int:
    """The ``stacklevel`` of the first frame outside gearsim: a warning raised while a
    dataclass is built points at the user's line, not at ``__post_init__``, the generated
    ``__init__`` (``<string>``) or ``dataclasses.replace``."""
    frame: types.FrameType | None = sys._getframe(2)
    level = 2
    while frame is not None:
        path = frame.f_code.co_filename
        generated_init = path == "<string>" and frame.f_code.co_name == "__init__"
        if not (generated_init or path.startswith(_PACKAGE) or os.path.abspath(path) == _DATACLASSES):
            break
        frame, level = frame.f_back, level + 1
    return level


def warn_validity(messages: list[str]) -> None:
    """Emits each kernel warning as a :class:`~gearsim.errors.ValidityWarning` at the
    caller's line."""
    if messages:
        level = _caller_stacklevel()
        for message in messages:
            warnings.warn(message, ValidityWarning, stacklevel=level)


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
    """One of ``options``, for the options that exist only in Python (``output``, ``dtype``,
    feature names); the kernel's own options go through :func:`option`."""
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


@contextmanager
def named(names: dict[str, str]) -> Iterator[None]:
    """Re-raise a kernel error with its parameters under the caller's names ({kernel's:
    caller's}): the kernel owns the ranges and their text, but a sweep case says ``iso_grade``
    where ``ToothErrors.iso1328`` says ``grade``.

    Examples
    --------
    >>> import gearsim
    >>> from gearsim import _validate as v
    >>> try:
    ...     with v.named({"grade": "iso_grade"}):
    ...         gearsim.ToothErrors.iso1328(12)
    ... except gearsim.errors.ParameterError as e:
    ...     print(e)
    iso_grade = 12 is out of range: an integer 1 <= iso_grade <= 11 (the ISO 1328-1:2013 tolerance classes)
    """
    try:
        yield
    except GearsimError as e:
        message = str(e)
        for old, new in names.items():
            message = re.sub(rf"(?<![\w.]){old}(?!\w)", new, message)
        raise type(e)(message) from e
