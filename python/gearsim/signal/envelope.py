"""Envelope spectrum and spectral kurtosis (Rust kernels in ``src/signal/envelope.rs`` and
``src/signal/kurtosis.rs``; docs/signal.md §12-13)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from statistics import NormalDist
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError
from ._args import _frequencies, _signal
from .spectral import Spectrum

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["envelope_spectrum", "SpectralKurtosis", "spectral_kurtosis", "ENVELOPE_KINDS"]

#: The envelopes an envelope spectrum can analyse, from the kernel's enum.
ENVELOPE_KINDS = v.OPTIONS["kind"]


def _band(band: object) -> tuple[float, float] | None:
    if band is None:
        return None
    if isinstance(band, (str, bytes)) or not isinstance(band, (Sequence, np.ndarray)) or len(band) != 2:
        raise v.ParameterTypeError(f"band must be None or a pair (f1, f2) of frequencies in Hz, got {band!r}")
    return v.number("band[0]", band[0]), v.number("band[1]", band[1])


def _bool(name: str, value: object) -> bool:
    if not isinstance(value, bool):
        raise v.ParameterTypeError(f"{name} must be a bool, got {type(value).__name__} {value!r}")
    return value


def envelope_spectrum(x: np.ndarray, fs: float, *, band: tuple[float, float] | None = None,
                      kind: Literal["squared", "plain"] = "squared",
                      window: Literal["hann", "hamming", "flattop", "rectangular"] = "hann") -> Spectrum:
    """Envelope spectrum: the amplitude spectrum of the mean-removed envelope of the
    band-passed analytic signal (Randall & Antoni 2011; docs/signal.md §12).

    Parameters
    ----------
    x : array_like
        Real signal.
    fs : float
        Sampling frequency (Hz).
    band : (float, float), optional
        Demodulation band [f1, f2] (Hz, both kept): a brick-wall FFT mask with
        0 <= f1 < f2 <= fs/2 and f2 - f1 at least two bins (2 fs/N); a kurtogram cell
        (``Kurtogram.best``) can be passed as it is. Default: the whole
        record (the analytic signal of x).
    kind : {"squared", "plain"}
        Envelope |z|^2 (default: the squared envelope spectrum, SES) or |z|. For
        A (1 + m cos 2 pi a t) cos 2 pi fc t the line at a reads 2 m A^2 (squared) or m A (plain),
        in the signal's unit squared or the signal's unit.
    window : {"hann", "hamming", "flattop", "rectangular"}
        Window of the envelope's spectrum, as :func:`gearsim.spectrum`.

    Returns
    -------
    Spectrum
        Single-sided amplitude spectrum of the envelope (Hz).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> t = np.arange(20000) / 20000.0
    >>> x = 2.0 * (1 + 0.5 * np.cos(2 * np.pi * 40 * t)) * np.cos(2 * np.pi * 3000 * t)
    >>> ses = gearsim.envelope_spectrum(x, 20000.0, band=(2500.0, 3500.0), window="rectangular")
    >>> round(ses.at(40.0), 9), round(ses.at(80.0), 9)   # 2 m A^2 and m^2 A^2 / 2
    (4.0, 0.5)
    """
    x = _signal(x)
    fs, _ = _frequencies(fs)
    band_ = _band(band)
    v.option("kind", kind)
    v.option("window", window)
    f, a = _core.envelope_spectrum(x, fs, band_, kind, window)
    return Spectrum(frequency=f, amplitude=a, fs=fs, window=window)


@dataclass(frozen=True, eq=False)
class SpectralKurtosis:
    """Spectral kurtosis SK(f) = <|X_j(f)|^4> / <|X_j(f)|^2>^2 - 2 over the ``segments``
    STFT segments (Antoni 2006): 0 for stationary Gaussian noise, -1 for a pure tone, large
    positive in a band of repeated transients. Bins 0 and nperseg/2 are NaN unless
    ``correct_bias``, and so is a bin that holds no power in any segment (docs/signal.md §13)."""

    frequency: np.ndarray
    kurtosis: np.ndarray
    segments: int
    effective_segments: float
    fs: float
    nperseg: int
    hop: int
    window: str
    correct_bias: bool

    def threshold(self, p: float = 0.01) -> float:
        """SK level that stationary Gaussian noise exceeds with probability ``p`` in one bin:
        z_(1-p) 2 / sqrt(K_eff), K_eff the effective number of independent segments
        (``effective_segments``; fewer than ``segments`` when they overlap).

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> sk = gearsim.spectral_kurtosis(np.random.default_rng(0).standard_normal(20000), 20000.0, nperseg=256)
        >>> sk.segments, round(sk.threshold(0.01), 3)
        (309, 0.311)
        """
        p = v.number("p", p)
        if not 0.0 < p < 1.0:
            raise ParameterError(f"p = {p!r} is out of range: a false-alarm probability 0 < p < 1")
        return NormalDist().inv_cdf(1.0 - p) * 2.0 / float(np.sqrt(self.effective_segments))

    def to_dict(self) -> dict[str, Any]:
        return {"frequency": self.frequency, "kurtosis": self.kurtosis, "segments": self.segments,
                "effective_segments": self.effective_segments, "fs": self.fs, "nperseg": self.nperseg,
                "hop": self.hop, "window": self.window, "correct_bias": self.correct_bias}

    def to_xarray(self) -> Any:
        """The kurtosis as an ``xarray.DataArray`` along ``frequency`` (Hz), the settings in attrs."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        attrs = {k: (int(val) if isinstance(val, bool) else val) for k, val in self.to_dict().items()
                 if k not in ("frequency", "kurtosis")}
        da = xr.DataArray(self.kurtosis, coords={"frequency": self.frequency}, dims="frequency", name="kurtosis",
                          attrs=attrs)
        da["frequency"].attrs["units"] = "Hz"
        return da

    def plot(self, ax: matplotlib.axes.Axes | None = None, p: float | None = 0.01) -> matplotlib.axes.Axes:
        """SK against frequency, with the false-alarm threshold at ``p`` (None: no line).

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> sk = gearsim.spectral_kurtosis(np.random.default_rng(0).standard_normal(4000), 20000.0, nperseg=64)
        >>> sk.plot().get_xlabel()
        'frequency (Hz)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        ax.plot(self.frequency, self.kurtosis, lw=1.0)
        if p is not None:
            ax.axhline(self.threshold(p), color="k", ls=":", lw=0.8, label=f"Gaussian noise, p = {p:g}")
            ax.legend(loc="upper right")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("spectral kurtosis")
        return ax


def spectral_kurtosis(x: np.ndarray, fs: float, *, nperseg: int, hop: int | None = None,
                      window: Literal["hann", "hamming", "flattop", "rectangular"] = "hann",
                      correct_bias: bool = False) -> SpectralKurtosis:
    """Spectral kurtosis by the STFT estimator (Antoni 2006; docs/signal.md §13).

    Parameters
    ----------
    x : array_like
        Real signal (not detrended).
    fs : float
        Sampling frequency (Hz).
    nperseg : int
        Segment length (samples, 4 to len(x)); the frequency resolution is fs / nperseg.
    hop : int, optional
        Step between segments (samples, 1 to nperseg); default nperseg // 4 (75 % overlap).
    window : {"hann", "hamming", "flattop", "rectangular"}
        Periodic window of each segment.
    correct_bias : bool
        Subtract Antoni's |W2(2f)|^2 / |W2(0)|^2 (W2 the DFT of the squared window): the bias
        of a real signal near 0 and fs/2. Without it those two bins are NaN.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.zeros(400 * 500 + 252)
    >>> x[::500] = 1.0                          # unit impulses every 500 samples
    >>> sk = gearsim.spectral_kurtosis(x, 20000.0, nperseg=256, hop=4)
    >>> round(float(sk.kurtosis[10]), 6)         # 500 sum w^4 / (sum w^2)^2 - 2, flat in f
    1.797743
    """
    x = _signal(x)
    fs, _ = _frequencies(fs)
    n = v.count("nperseg", nperseg)
    h = None if hop is None else v.count("hop", hop)
    v.option("window", window)
    bias = _bool("correct_bias", correct_bias)
    f, k, segments, k_eff = _core.spectral_kurtosis(x, fs, n, h, window, bias)
    return SpectralKurtosis(frequency=f, kurtosis=k, segments=segments, effective_segments=k_eff, fs=fs, nperseg=n,
                            hop=n // 4 if h is None else h, window=window, correct_bias=bias)
