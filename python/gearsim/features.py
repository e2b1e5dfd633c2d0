"""What a sweep keeps of each simulation: a measurement chain (transfer path, noise) applied
to one signal, then condition indicators, band energies and spectrum lines of the result."""

from __future__ import annotations

import hashlib

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np

from . import _validate as v
from .dynamics.response import SIGNALS, Response
from .errors import ParameterError, ParameterTypeError
from .signal.condition import Indicators, indicators
from .signal.measurement import band_energies, measure, transfer_path
from .signal.spectral import spectrum

__all__ = ["Features", "band_energies", "transfer_path", "measure"]

#: Every scalar condition indicator of :class:`gearsim.Indicators`.
INDICATORS = tuple(f.name for f in fields(Indicators) if f.name != "revolutions")
#: The indicators computed from the time-synchronous average (the rest are of the record).
_SYNCHRONOUS = ("fm0", "fm4", "m6a", "m8a", "na4", "nb4", "energy_ratio", "sideband_energy_ratio")


@dataclass(frozen=True)
class Features:
    """The features a sweep computes from each case, in the worker.

    The chosen ``signal`` first goes through the case's measurement chain (see
    :func:`measure`: a transfer-path resonance and additive noise, when the case sets
    ``transfer_frequency`` or ``noise_level``), then:

    Parameters
    ----------
    signal : str
        A :meth:`gearsim.Response.signal` name, default ``"y_p_acc"`` (pinion acceleration
        along the line of action, m/s^2), the usual accelerometer proxy.
    indicators : sequence of str
        Names of :class:`gearsim.Indicators` fields (default all of them but
        ``revolutions``), computed for the gear ``gear`` turning at its shaft frequency; they
        need at least one revolution of that gear in the record.
    gear : {"pinion", "wheel"}
        Whose revolutions the time-synchronous average uses.
    sidebands : int
        Sidebands of :func:`gearsim.indicators`.
    bands : sequence of (lo, hi)
        Frequency bands (Hz) whose mean-square content (signal unit^2) is kept as
        ``band_energy``: one-sided power of the mean-removed record summed over the FFT bins
        with lo <= f < hi (Parseval: all bands together give the variance).
    lines : sequence of float
        Frequencies (Hz) whose amplitude (Hann-windowed :func:`gearsim.spectrum`, nearest
        bin) is kept as ``line_amplitude``.
    mesh_harmonics : int
        Amplitude at the first ``mesh_harmonics`` multiples of each case's mesh frequency,
        kept as ``mesh_harmonic_amplitude`` (these lines move with the speed).
    custom : callable, optional
        ``custom(x, response) -> dict[str, float]`` on the measured signal ``x``; it must be a
        module-level function for process-based workers (it is pickled).

    Examples
    --------
    >>> import gearsim
    >>> r = gearsim.simulate(gearsim.System.paper(), duration=0.05)
    >>> f = gearsim.Features(indicators=("rms", "kurtosis"), bands=[(0, 1500)], mesh_harmonics=2)
    >>> out = f.compute(r)
    >>> sorted(out)
    ['band_energy', 'kurtosis', 'mesh_harmonic_amplitude', 'rms']
    >>> out["mesh_harmonic_amplitude"].shape  # at 1000 and 2000 Hz
    (2,)
    """

    signal: str = "y_p_acc"
    indicators: tuple[str, ...] = INDICATORS
    gear: Literal["pinion", "wheel"] = "pinion"
    sidebands: int = 1
    bands: tuple[tuple[float, float], ...] = ()
    lines: tuple[float, ...] = ()
    mesh_harmonics: int = 0
    custom: Callable[[np.ndarray, Response], Mapping[str, float]] | None = None

    def __post_init__(self) -> None:
        v.choice("signal", self.signal, SIGNALS)
        if isinstance(self.indicators, str) or not isinstance(self.indicators, Sequence):
            raise ParameterTypeError(f"indicators must be a sequence of names, got {self.indicators!r}")
        for name in self.indicators:
            v.choice("indicators", name, INDICATORS)
        object.__setattr__(self, "indicators", tuple(self.indicators))
        v.option("gear", self.gear)
        v.integer("sidebands", self.sidebands, 1)
        bands = []
        for band in self.bands:
            if not (isinstance(band, Sequence) and len(band) == 2):
                raise ParameterTypeError(f"bands must hold (lo, hi) pairs (Hz), got {band!r}")
            lo, hi = v.real("bands lo", band[0], "a frequency >= 0 (Hz)"), v.real("bands hi", band[1], "a frequency (Hz)")
            if not 0 <= lo < hi:
                raise ParameterError(f"bands = {band!r} is out of range: 0 <= lo < hi (Hz)")
            bands.append((lo, hi))
        object.__setattr__(self, "bands", tuple(bands))
        object.__setattr__(self, "lines", tuple(v.positive("lines", f, "Hz") for f in self.lines))
        v.integer("mesh_harmonics", self.mesh_harmonics, 0)
        if self.custom is not None and not callable(self.custom):
            raise ParameterTypeError(f"custom must be a callable or None, got {type(self.custom).__name__}")

    def to_dict(self) -> dict[str, Any]:
        """The specification as plain values (``custom`` by its qualified name and a hash of its code)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["indicators"] = list(self.indicators)
        out["bands"] = [list(b) for b in self.bands]
        out["lines"] = list(self.lines)
        c = self.custom
        out["custom"] = None if c is None else _fingerprint(c)
        return out

    def rotation_frequency(self, response: Response) -> float:
        s = response.system
        return s.pinion_rotation_frequency if self.gear == "pinion" else s.wheel_rotation_frequency

    def check(self, system: Any, fs: float, samples: int, varying_speed: bool = False) -> None:
        """Raise :class:`~gearsim.errors.ParameterError` when a record of ``samples`` samples
        at ``fs`` cannot give these features (a revolution for the indicators, lines below
        fs/2; with ``varying_speed``, no indicator of the time-synchronous average, which is
        taken at a constant speed)."""
        synchronous = [n for n in self.indicators if n in _SYNCHRONOUS]
        if varying_speed and synchronous:
            raise ParameterError(
                f"indicators = {synchronous!r} come from the time-synchronous average at a constant speed, which a "
                "varying speed profile smears: keep to the record's statistics ('rms', 'peak', 'peak_to_peak', "
                "'crest_factor', 'kurtosis') for such cases (order tracking is not part of gearsim yet)")
        if self.indicators:
            f_rot = system.pinion_rotation_frequency if self.gear == "pinion" else system.wheel_rotation_frequency
            if samples < fs / f_rot - 1e-9:
                raise ParameterError(
                    f"duration = {samples / fs} is out of range: the indicators need one {self.gear} revolution "
                    f"(>= {1 / f_rot:.6g} s)"
                )
        for f in self.lines:
            if f >= fs / 2:
                raise ParameterError(f"lines = {f} is out of range: below fs/2 = {fs / 2} Hz")

    def compute(self, response: Response, x: np.ndarray | None = None) -> dict[str, Any]:
        """The features of ``response`` (of its measured signal ``x`` when given): a float per
        indicator, arrays for ``band_energy``, ``line_amplitude`` and
        ``mesh_harmonic_amplitude``, and the ``custom`` entries."""
        if x is None:
            x = np.asarray(response.signal(self.signal), dtype=float)
        fs = response.fs
        out: dict[str, Any] = {}
        if self.indicators:
            ci = indicators(x, fs, response.system.mesh_frequency, self.rotation_frequency(response), sidebands=self.sidebands)
            out.update({name: float(getattr(ci, name)) for name in self.indicators})
        if self.bands:
            out["band_energy"] = band_energies(x, fs, self.bands)
        if self.lines or self.mesh_harmonics:
            sp = spectrum(x, fs)
            if self.lines:
                out["line_amplitude"] = np.array([sp.at(f) for f in self.lines])
            if self.mesh_harmonics:
                fm = response.system.mesh_frequency
                out["mesh_harmonic_amplitude"] = np.array(
                    [sp.at(k * fm) if k * fm < fs / 2 else math.nan for k in range(1, self.mesh_harmonics + 1)]
                )
        if self.custom is not None:
            for name, value in self.custom(x, response).items():
                out[name] = value if np.ndim(value) else float(value)
        return out


def _fingerprint(f: Callable[..., Any]) -> str:
    """The qualified name of a feature function and a hash of what it computes (its byte code,
    constants, default arguments and closure values), so a store never returns results of an edited function or
    of another lambda with the same name."""
    name = f"{getattr(f, '__module__', '?')}.{getattr(f, '__qualname__', repr(f))}"
    code = getattr(f, "__code__", None)
    if code is None:
        return name
    h = hashlib.sha256()

    def add(co: Any) -> None:  # nested code objects by content: their repr holds an address
        h.update(co.co_code)
        h.update(repr(co.co_names).encode())
        for const in co.co_consts:
            if hasattr(const, "co_code"):
                add(const)
            else:
                h.update(repr(const).encode())

    add(code)
    h.update(repr((getattr(f, "__defaults__", None), getattr(f, "__kwdefaults__", None))).encode())
    for cell in getattr(f, "__closure__", None) or ():
        try:
            h.update(repr(cell.cell_contents).encode())
        except ValueError:  # an empty cell
            pass
    return f"{name}#{h.hexdigest()[:16]}"
