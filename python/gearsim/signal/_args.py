"""Argument checks shared by the signal functions: a 1-D finite signal, a sampling rate and
frequencies below Nyquist, a record of at least one revolution."""

from __future__ import annotations

import numpy as np

from .. import _validate as v
from ..errors import ParameterError


def _signal(x: object) -> np.ndarray:
    return v.signal("x", x)


def _one_revolution(x: np.ndarray, fs: float, rotation_frequency: float) -> None:
    need = fs / rotation_frequency
    if x.size < need - 1e-9:
        raise ParameterError(f"x has {x.size} samples: at least one revolution ({need:g} samples) is needed")


def _frequencies(fs: object, **named: object) -> tuple[float, dict[str, float]]:
    fs = v.positive("fs", fs, "Hz")
    out = {}
    for name, value in named.items():
        f = v.positive(name, value, "Hz")
        if f >= fs / 2:
            raise ParameterError(f"{name} = {f} is out of range: below fs/2 = {fs / 2} Hz")
        out[name] = f
    return fs, out
