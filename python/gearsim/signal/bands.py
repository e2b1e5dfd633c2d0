"""Fault frequency bands of a gear mesh and the metrics of a spectrum in them (Rust kernel in
``src/signal/bands.rs``; docs/signal.md §16; MATLAB ``gearMeshFaultBands`` and
``faultBandMetrics``)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["FaultBands", "BandMetrics", "fault_bands"]

#: The units of the bands, from the kernel's option.
DOMAINS = v.OPTIONS["domain"]

#: What each group number stands for (MATLAB's fault groups).
GROUPS = {1: "input shaft Fi", 2: "output shaft Fo", 3: "assembly phase Fa", 4: "mesh Fm, sidebands of Fi",
          5: "mesh Fm, sidebands of Fo"}


def _xarray() -> Any:
    try:
        import xarray as xr
    except ImportError:
        raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
    return xr


@dataclass(frozen=True, eq=False)
class BandMetrics:
    """What an amplitude spectrum holds in each fault band.

    peak_amplitude, peak_frequency
        The largest bin of each band (the spectrum's unit) and where it is (Hz, or orders).
    power
        Each band's power (the unit squared): sum of A_k^2 / 2 over its bins divided by the
        window's noise bandwidth in bins, so a line whose main lobe lies in the band counts its
        mean square A^2 / 2.
    total_power
        The power of all bands together, each bin counted once.
    """

    labels: tuple[str, ...]
    peak_amplitude: np.ndarray
    peak_frequency: np.ndarray
    power: np.ndarray
    total_power: float
    domain: str

    def __repr__(self) -> str:
        return f"BandMetrics({len(self.labels)} bands, total power {self.total_power:.4g})"

    def to_dict(self) -> dict[str, Any]:
        return {"labels": list(self.labels), "peak_amplitude": self.peak_amplitude,
                "peak_frequency": self.peak_frequency, "power": self.power, "total_power": self.total_power,
                "domain": self.domain}

    def to_xarray(self) -> Any:
        """The metrics as an ``xarray.Dataset`` along ``band`` (the labels)."""
        xr = _xarray()
        unit = "Hz" if self.domain == "frequency" else "order"
        ds = xr.Dataset({"peak_amplitude": ("band", self.peak_amplitude),
                         "peak_frequency": ("band", self.peak_frequency, {"units": unit}),
                         "power": ("band", self.power)},
                        coords={"band": np.arange(len(self.labels)), "label": ("band", list(self.labels))},
                        attrs={"total_power": self.total_power, "domain": self.domain})
        return ds


@dataclass(frozen=True, eq=False)
class FaultBands:
    """Frequency bands around the characteristic frequencies of a mesh: ``bands[i]`` =
    [low, high] around ``centers[i]`` (Hz, or orders of the input shaft), named ``labels[i]``
    ("1Fi", "1Fo", "1Fa", "1Fm", "1Fm-2Fi", ...), of group ``groups[i]`` (see :data:`GROUPS`),
    harmonic ``harmonics[i]`` and signed sideband index ``sidebands[i]``."""

    centers: np.ndarray
    bands: np.ndarray
    labels: tuple[str, ...]
    groups: np.ndarray
    harmonics: np.ndarray
    sidebands: np.ndarray
    domain: str

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, rows: Any) -> FaultBands:
        """The bands ``rows`` selects (an index, a slice, indices or a boolean mask), e.g.
        ``bands[bands.groups == 4]``, the mesh lines and their F_i sidebands.

        Examples
        --------
        >>> import gearsim
        >>> b = gearsim.fault_bands(40.0, 25, 30, sidebands=range(3))
        >>> b[(b.groups == 4) & (b.sidebands != 0)].labels
        ('1Fm-2Fi', '1Fm-1Fi', '1Fm+1Fi', '1Fm+2Fi')
        """
        index = np.arange(len(self))[rows]
        index = np.atleast_1d(index)
        if index.size == 0:
            raise ParameterError(f"rows = {rows!r} is out of range: a selection of at least one of the {len(self)} bands")
        return FaultBands(self.centers[index], self.bands[index], tuple(self.labels[i] for i in index),
                          self.groups[index], self.harmonics[index], self.sidebands[index], self.domain)

    def __repr__(self) -> str:
        unit = "Hz" if self.domain == "frequency" else "orders"
        return f"FaultBands({len(self)} bands, {self.bands[:, 0].min():.4g} to {self.bands[:, 1].max():.4g} {unit})"

    def metrics(self, spectrum: Any) -> BandMetrics:
        """Peak amplitude, peak frequency and power of ``spectrum`` in every band.

        ``spectrum`` is a :class:`gearsim.Spectrum` (or any result with ``frequency`` or
        ``order``, ``amplitude``, ``window`` and the sampling rate ``fs``) in this object's
        domain: Hz bands for a spectrum against frequency, order bands for one against order.
        A band that holds no bin of the spectrum is refused (ParameterError naming ``width``).

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> t = np.arange(20000) / 20000.0
        >>> x = np.cos(2 * np.pi * 1000 * t) + 0.1 * np.cos(2 * np.pi * 1040 * t)
        >>> m = gearsim.fault_bands(40.0, 25, 30, sidebands=[0, 1]).metrics(gearsim.spectrum(x, 20000.0))
        >>> [(label, round(float(a), 6)) for label, a in zip(m.labels[3:6], m.peak_amplitude[3:6])]
        [('1Fm-1Fi', 0.0), ('1Fm', 1.0), ('1Fm+1Fi', 0.1)]
        """
        axis = getattr(spectrum, "frequency" if self.domain == "frequency" else "order", None)
        amplitude = getattr(spectrum, "amplitude", None)
        if axis is None or amplitude is None:
            raise ParameterTypeError(f"spectrum must have {'frequency' if self.domain == 'frequency' else 'order'} "
                                     f"and amplitude arrays (a gearsim.Spectrum for {self.domain} bands), got "
                                     f"{type(spectrum).__name__}")
        window = getattr(spectrum, "window", "rectangular")
        axis = np.ascontiguousarray(axis, dtype=float)
        amplitude = np.ascontiguousarray(amplitude, dtype=float)
        # the record length the window spanned: one bin is fs / n
        n = int(round(float(getattr(spectrum, "fs", 1.0)) / (axis[1] - axis[0]))) if axis.size > 1 else 1
        peak, at, power, total = _core.band_metrics(axis, amplitude, np.ascontiguousarray(self.bands[:, 0]),
                                                    np.ascontiguousarray(self.bands[:, 1]), window, max(n, 1))
        return BandMetrics(self.labels, peak, at, power, total, self.domain)

    def to_dict(self) -> dict[str, Any]:
        return {"centers": self.centers, "bands": self.bands, "labels": list(self.labels), "groups": self.groups,
                "harmonics": self.harmonics, "sidebands": self.sidebands, "domain": self.domain}

    def to_xarray(self) -> Any:
        """The bands as an ``xarray.Dataset`` along ``band``: ``center``, ``low``, ``high``."""
        xr = _xarray()
        unit = "Hz" if self.domain == "frequency" else "order"
        return xr.Dataset({"center": ("band", self.centers, {"units": unit}),
                           "low": ("band", self.bands[:, 0], {"units": unit}),
                           "high": ("band", self.bands[:, 1], {"units": unit})},
                          coords={"band": np.arange(len(self)), "label": ("band", list(self.labels)),
                                  "group": ("band", self.groups), "harmonic": ("band", self.harmonics),
                                  "sideband": ("band", self.sidebands)},
                          attrs={"domain": self.domain})

    def plot(self, spectrum: Any = None, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The bands as shaded spans, one colour per group, over ``spectrum`` if given.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import gearsim
        >>> ax = gearsim.fault_bands(40.0, 25, 30, sidebands=range(4)).plot()
        >>> ax.get_xlabel()
        'frequency (Hz)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        order = self.domain == "order"
        if spectrum is not None:
            axis = spectrum.order if order else spectrum.frequency
            keep = axis <= 1.05 * self.bands[:, 1].max()
            ax.plot(axis[keep], spectrum.amplitude[keep], lw=0.8, color="k")
        colours = {g: f"C{g - 1}" for g in GROUPS}
        drawn: set[int] = set()
        for (lo, hi), g in zip(self.bands, self.groups):
            label = GROUPS[int(g)] if int(g) not in drawn else None
            drawn.add(int(g))
            ax.axvspan(lo, hi, color=colours[int(g)], alpha=0.3, lw=0, label=label)
        ax.set_xlabel("order" if order else "frequency (Hz)")
        ax.set_ylabel("amplitude" if spectrum is not None else "")
        ax.legend(fontsize="small")
        return ax


def _orders(name: str, value: Any) -> list[int]:
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return [int(value)]
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ParameterTypeError(f"{name} must be an int or a sequence of ints, got {type(value).__name__} {value!r}")
    return [v.count(name, x) for x in value]


def fault_bands(rotation_frequency: float, teeth_in: int, teeth_out: int, *, harmonics: Any = (1,),
                sidebands: Any = (0,), width: float | None = None, domain: str = "frequency") -> FaultBands:
    """Frequency bands around the characteristic frequencies of a gear mesh, for spectral
    features (MATLAB ``gearMeshFaultBands``; docs/signal.md §16).

    With F_i = ``rotation_frequency`` the input gear's shaft frequency, F_o = F_i N_i / N_o,
    the mesh frequency F_m = F_i N_i and the assembly phase frequency F_a = F_m / gcd(N_i, N_o),
    the rows are h F_i, h F_o, h F_a for every harmonic h, then every h F_m + s F_i, then every
    h F_m + s F_o (s = -k..k over the ``sidebands`` k). The mesh line itself (s = 0) appears
    once in each sideband group, as in MATLAB.

    Parameters
    ----------
    rotation_frequency : float
        Shaft frequency of the input gear (Hz), > 0.
    teeth_in, teeth_out : int
        Teeth of the input gear N_i and of the gear it drives N_o, >= 1.
    harmonics : int or sequence of int
        Harmonics h of every characteristic frequency, each >= 1.
    sidebands : int or sequence of int
        Sideband orders k >= 0 on each side of every mesh harmonic (0: the line itself), below
        min(h) min(N_i, N_o) so that every sideband lies above 0 Hz.
    width : float, optional
        Width of every band (Hz), > 0; default 0.1 F_i. A band that would reach below 0 Hz
        starts at 0.
    domain : {"frequency", "order"}
        Bands in Hz, or in orders of the input shaft (every value divided by F_i).

    Returns
    -------
    FaultBands
        ``.bands`` (n x 2), ``.centers``, ``.labels``, ``.groups``, ``.metrics(spectrum)``.

    Examples
    --------
    >>> import gearsim
    >>> b = gearsim.fault_bands(20.0, 8, 42)   # MATLAB's documented example
    >>> b.labels
    ('1Fi', '1Fo', '1Fa', '1Fm', '1Fm')
    >>> b.bands.round(4).tolist()[:3]
    [[19.0, 21.0], [2.8095, 4.8095], [79.0, 81.0]]
    """
    v.option("domain", domain)
    w = None if width is None else v.number("width", width)
    out = _core.fault_bands(v.number("rotation_frequency", rotation_frequency), v.count("teeth_in", teeth_in),
                            v.count("teeth_out", teeth_out), _orders("harmonics", harmonics),
                            _orders("sidebands", sidebands), w, domain)
    centre, low, high, labels, groups, h, s = out
    return FaultBands(centre, np.column_stack([low, high]), tuple(labels), groups, h, s, domain)
