"""The measurement chain applied to a simulated signal (a resonant transfer path to the
accelerometer, then noise), and band energies of a record."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import _validate as v
from ..errors import ParameterError

__all__ = ["band_energies", "transfer_path", "measure"]


def band_energies(x: np.ndarray, fs: float, bands: Sequence[tuple[float, float]]) -> np.ndarray:
    """Mean-square content (signal unit^2) of ``x`` in each band lo <= f < hi (Hz).

    Examples
    --------
    >>> import numpy as np
    >>> from gearsim.signal import band_energies
    >>> t = np.arange(2000) / 20000.0
    >>> x = 2.0 * np.sin(2 * np.pi * 1000.0 * t) + np.sin(2 * np.pi * 3000.0 * t)
    >>> band_energies(x, 20000.0, [(500.0, 1500.0), (2500.0, 3500.0)]).round(6).tolist()  # A^2 / 2
    [2.0, 0.5]
    """
    n = len(x)
    spec = np.fft.rfft(x - x.mean())
    power = np.abs(spec) ** 2 / n**2
    power[1 : (n + 1) // 2] *= 2  # one-sided: the negative frequencies (not DC, not Nyquist)
    f = np.fft.rfftfreq(n, 1 / fs)
    return np.array([power[(f >= lo) & (f < hi)].sum() for lo, hi in bands])


def transfer_path(x: np.ndarray, fs: float, frequency: float, damping: float = 0.05) -> np.ndarray:
    """A second-order resonance band-pass, the path from the mesh to an accelerometer:
    H(s) = 2 zeta w s / (s^2 + 2 zeta w s + w^2), w = 2 pi ``frequency``, unit gain at the
    resonance, discretised by the bilinear transform pre-warped at the resonance and run
    causally from rest.

    Examples
    --------
    >>> import numpy as np
    >>> from gearsim.signal import transfer_path
    >>> fs = 20000.0
    >>> t = np.arange(20000) / fs
    >>> gain = lambda f: np.std(transfer_path(np.sin(2 * np.pi * f * t), fs, 3000.0)[5000:]) * np.sqrt(2)
    >>> round(float(gain(3000.0)), 3), bool(gain(300.0) < 0.05)
    (1.0, True)
    """
    fs = v.positive("fs", fs, "Hz")
    frequency = v.positive("transfer_frequency", frequency, "Hz")
    if frequency >= fs / 2:
        raise ParameterError(f"transfer_frequency = {frequency} is out of range: below fs/2 = {fs / 2} Hz")
    zeta = v.positive("transfer_damping", damping, "dimensionless")
    w = 2 * math.pi * frequency
    c = w / math.tan(w / (2 * fs))  # pre-warped bilinear constant: exact at the resonance
    a0 = c * c + 2 * zeta * w * c + w * w
    b0, b2 = 2 * zeta * w * c / a0, -2 * zeta * w * c / a0
    a1, a2 = 2 * (w * w - c * c) / a0, (c * c - 2 * zeta * w * c + w * w) / a0
    # Direct form II transposed; a Python loop is fine for the record lengths of a sweep.
    y = np.empty(len(x))
    s1 = s2 = 0.0
    for k, xk in enumerate(np.asarray(x, dtype=float).tolist()):
        yk = b0 * xk + s1
        s1 = s2 - a1 * yk
        s2 = b2 * xk - a2 * yk
        y[k] = yk
    return y


def measure(x: np.ndarray, fs: float, *, transfer_frequency: float | None = None, transfer_damping: float = 0.05,
            noise_level: float = 0.0, noise_seed: int = 0) -> np.ndarray:
    """The measured signal: ``x`` through :func:`transfer_path` (when ``transfer_frequency``
    is given, Hz), plus white Gaussian noise of standard deviation ``noise_level`` times the
    RMS of the filtered signal, drawn from ``numpy.random.default_rng(noise_seed)``.

    Examples
    --------
    >>> import numpy as np
    >>> from gearsim.signal import measure
    >>> x = np.sin(np.arange(1000) * 0.3)
    >>> y = measure(x, 20000.0, noise_level=0.5, noise_seed=1)
    >>> ratio = np.std(y - x) / np.sqrt(np.mean(x**2))  # about the noise level
    >>> bool(0.45 < ratio < 0.55), bool(np.array_equal(y, measure(x, 20000.0, noise_level=0.5, noise_seed=1)))
    (True, True)
    """
    y = np.asarray(x, dtype=float)
    if transfer_frequency is not None:
        y = transfer_path(y, fs, transfer_frequency, transfer_damping)
    level = v.real("noise_level", noise_level, "a finite number >= 0")
    if level < 0:
        raise ParameterError(f"noise_level = {level} is out of range: a finite number >= 0")
    if level > 0:
        rms = float(np.sqrt(np.mean(y**2)))
        y = y + np.random.default_rng(v.integer("noise_seed", noise_seed, 0)).normal(0.0, level * rms, size=y.shape)
    return y
