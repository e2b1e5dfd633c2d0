"""Real cepstrum and cepstral prewhitening (Rust kernel in ``src/signal/cepstrum.rs``;
docs/signal.md §14)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ._args import _frequencies, _signal

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Cepstrum", "cepstrum", "prewhiten"]


@dataclass(frozen=True, eq=False)
class Cepstrum:
    """Real cepstrum ``cepstrum[n]`` at quefrency ``quefrency[n]`` = n / fs (s), n = 0..N-1
    (dimensionless: the IFFT of a natural log). A family of lines spaced df Hz gives
    rahmonics at multiples of 1 / df s."""

    quefrency: np.ndarray
    cepstrum: np.ndarray
    fs: float

    def to_dict(self) -> dict[str, Any]:
        return {"quefrency": self.quefrency, "cepstrum": self.cepstrum, "fs": self.fs}

    def to_xarray(self) -> Any:
        """The cepstrum as an ``xarray.DataArray`` along ``quefrency`` (s)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        da = xr.DataArray(self.cepstrum, coords={"quefrency": self.quefrency}, dims="quefrency", name="cepstrum",
                          attrs={"fs": self.fs})
        da["quefrency"].attrs["units"] = "s"
        return da

    def plot(self, ax: matplotlib.axes.Axes | None = None, qmin: float | None = None,
             qmax: float | None = None) -> matplotlib.axes.Axes:
        """The cepstrum from ``qmin`` (default one sample, past the large c[0]) to ``qmax``
        (default half the record: the rest mirrors it), quefrencies in s.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> c = gearsim.cepstrum(np.random.default_rng(0).standard_normal(2000), 20000.0)
        >>> c.plot(qmax=0.03).get_xlabel()
        'quefrency (s)'
        """
        from ..plot import _axes

        lo = 1.0 / self.fs if qmin is None else v.number("qmin", qmin)
        hi = self.quefrency.size / (2.0 * self.fs) if qmax is None else v.number("qmax", qmax)
        keep = (self.quefrency >= lo) & (self.quefrency <= hi)
        ax = _axes(ax)
        ax.plot(self.quefrency[keep], self.cepstrum[keep], lw=1.0)
        ax.set_xlabel("quefrency (s)")
        ax.set_ylabel("real cepstrum")
        return ax


def cepstrum(x: np.ndarray, fs: float) -> Cepstrum:
    """Real cepstrum c = Re IFFT(log|FFT(x)|) (MATLAB ``rceps``; Randall, Sawalhi & Coats
    2011; docs/signal.md §14).

    |X| is floored at 2.2e-16 (machine epsilon) times max|X| before the log, so bins that are
    FFT round-off of the strongest line, or exact zeros, give a finite value instead of
    -inf. An all-zero signal has no cepstrum (ParameterError).

    Parameters
    ----------
    x : array_like
        Real signal.
    fs : float
        Sampling frequency (Hz); sets the quefrency axis (s).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> s = np.random.default_rng(0).standard_normal(20000)
    >>> x = s + 0.5 * np.roll(s, 500)           # an echo 25 ms later: rahmonics at 25, 50, ... ms
    >>> d = gearsim.cepstrum(x, 20000.0).cepstrum - gearsim.cepstrum(s, 20000.0).cepstrum
    >>> [round(float(d[k * 500]), 6) for k in (1, 2, 3)]   # (-1)^(k+1) 0.5^k / (2k)
    [0.25, -0.0625, 0.020833]
    """
    x = _signal(x)
    fs, _ = _frequencies(fs)
    c = _core.cepstrum(x)
    return Cepstrum(quefrency=np.arange(c.size) / fs, cepstrum=c, fs=fs)


def prewhiten(x: np.ndarray, *, eps: float = 1e-10) -> np.ndarray:
    """Cepstral prewhitening Re IFFT(X / |X|) (Sawalhi & Randall 2011; Borghesani et al.
    2013; docs/signal.md §14): every bin of the spectrum set to unit magnitude, its phase
    kept, which levels the mesh and shaft lines against the impulsive content.

    Bins with |X| <= ``eps`` max|X| are set to zero: their phase is round-off. Lines and
    sidebands all read one afterwards, so never feed the result to FM0, SER or sideband
    indicators.

    Parameters
    ----------
    x : array_like
        Real signal.
    eps : float
        Relative magnitude below which a bin is dropped, 0 <= eps < 1.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> y = gearsim.prewhiten(np.random.default_rng(0).standard_normal(1000))
    >>> bool(np.allclose(np.abs(np.fft.fft(y)), 1.0))
    True
    """
    x = _signal(x)
    return _core.prewhiten(x, v.number("eps", eps))
