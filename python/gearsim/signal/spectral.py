"""Amplitude spectrum and analytic signal (Rust kernels in ``src/signal``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError
from ._args import _frequencies, _signal

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Spectrum", "spectrum", "analytic_signal", "WINDOWS"]

#: The spectral windows, from the kernel's enum.
WINDOWS = v.OPTIONS["window"]


@dataclass(frozen=True, eq=False)
class Spectrum:
    """Single-sided amplitude spectrum: ``amplitude[k]`` at ``frequency[k]`` (Hz), in the unit of
    the signal; a sine of amplitude A on an exact bin reads A."""

    frequency: np.ndarray
    amplitude: np.ndarray
    fs: float
    window: str

    def at(self, f: float) -> float:
        """Amplitude of the bin nearest to ``f`` (Hz)."""
        return float(self.amplitude[int(np.argmin(np.abs(self.frequency - f)))])

    def db(self, reference: float | None = None) -> np.ndarray:
        """Amplitudes in dB: 20 log10(amplitude / ``reference``), the reference in the signal's
        unit (e.g. 1.0 for dB re 1 m/s^2); default the largest amplitude (0 dB). A zero bin is
        -inf dB.

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> t = np.arange(2000) / 20000.0
        >>> s = gearsim.spectrum(10.0 * np.sin(2 * np.pi * 1000.0 * t) + 0.1 * np.sin(2 * np.pi * 3000.0 * t), 20000.0)
        >>> round(float(s.db()[300]), 6), round(float(s.db(reference=1.0)[100]), 6)  # 3000 Hz re max, 1000 Hz re 1
        (-40.0, 20.0)
        """
        if reference is None:
            ref = float(self.amplitude.max()) if self.amplitude.size else 0.0
            if not ref > 0:
                raise ParameterError("reference is needed: the spectrum holds only zeros, so it has no maximum to "
                                     "refer dB to")
        else:
            ref = v.positive("reference", reference, "the signal's unit")
        with np.errstate(divide="ignore"):
            out: np.ndarray = 20.0 * np.log10(self.amplitude / ref)
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"frequency": self.frequency, "amplitude": self.amplitude, "fs": self.fs, "window": self.window}

    def plot(self, ax: matplotlib.axes.Axes | None = None, **kwargs: Any) -> matplotlib.axes.Axes:
        """Amplitude against frequency; keyword arguments as :func:`gearsim.plot.plot_spectrum`
        (``mesh_frequency=``, ``sideband_spacing=``, ``fmin=``, ``fmax=``, ``scale="db"``, ...).

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> s = gearsim.spectrum(np.sin(2 * np.pi * 1000.0 * np.arange(2000) / 20000.0), 20000.0)
        >>> [float(f) for f in s.plot(fmax=3000.0).get_xlim()]
        [0.0, 3000.0]
        """
        from ..plot import plot_spectrum

        return plot_spectrum(self, ax=ax, **kwargs)


def spectrum(x: np.ndarray, fs: float, *, window: str = "hann", detrend: bool = True) -> Spectrum:
    """Single-sided amplitude spectrum of a real signal.

    Parameters
    ----------
    x : array_like
        Real signal.
    fs : float
        Sampling frequency (Hz).
    window : {"hann", "hamming", "flattop", "rectangular"}
        Periodic window, amplitude-corrected (divided by its sum), so a sine of amplitude A on
        an exact bin reads A; "flattop" reads A within 0.2 % (0.01 dB) between bins too.
    detrend : bool
        Remove the mean first.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> t = np.arange(2000) / 20000.0
    >>> s = gearsim.spectrum(3.0 * np.sin(2 * np.pi * 1000.0 * t), 20000.0)
    >>> round(s.at(1000.0), 12)
    3.0
    """
    x = _signal(x)
    fs, _ = _frequencies(fs)
    v.option("window", window)
    if not isinstance(detrend, bool):
        raise v.ParameterTypeError(f"detrend must be a bool, got {detrend!r}")
    f, a = _core.amplitude_spectrum(x, fs, window, detrend)
    return Spectrum(frequency=f, amplitude=a, fs=fs, window=window)


def analytic_signal(x: np.ndarray) -> np.ndarray:
    """Analytic signal x + i H[x], the ``scipy.signal.hilbert`` convention (FFT, doubled
    positive bins, zeroed negative bins).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> z = gearsim.analytic_signal(np.cos(2 * np.pi * np.arange(64) / 16))
    >>> bool(np.allclose(np.abs(z), 1.0))
    True
    """
    return _core.analytic_signal(_signal(x))
