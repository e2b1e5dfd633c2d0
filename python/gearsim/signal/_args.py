"""Argument checks shared by the signal functions: a 1-D finite signal, a sampling rate and
frequencies below Nyquist, a record of at least one revolution."""

from __future__ import annotations

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError


def _signal(x: object) -> np.ndarray:
    return v.signal("x", x)


def _one_revolution(x: np.ndarray, fs: float, rotation_frequency: float) -> None:
    need = fs / rotation_frequency
    if x.size < need - 1e-9:
        raise ParameterError(f"x has {x.size} samples: at least one revolution ({need:g} samples) is needed")


def _frequencies(fs: object, **named: object) -> tuple[float, dict[str, float]]:
    """``fs`` and the named frequencies (``mesh_frequency``, ``rotation_frequency``) as
    floats; the kernel checks their ranges (> 0, below fs/2)."""
    rate = v.number("fs", fs)
    out = {name: v.number(name, value) for name, value in named.items()}
    _core.check_frequencies(rate, **out)
    return rate, out
