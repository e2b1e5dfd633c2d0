"""Parameter studies on top of :func:`gearsim.simulate`: friction, backlash and crack growth.

Each study runs one simulation per parameter value at the same operating point and returns a
:class:`Study`: the amplitude spectrum of one signal for every value (a waterfall, the paper's
Figs. 9, 10 and 13), the amplitudes of the mesh harmonics and their shaft sidebands, and the
condition indicators, as a tidy table (:meth:`Study.records`) that plots itself.

Records are whole hunting periods (0.15 s at the paper's 2400 rpm: 25 and 30 teeth), so every
kinematic line (40 Hz, 33.3 Hz, 1000 Hz and the sidebands k f_m +- n 40 Hz) sits on an FFT
bin and the rectangular-window spectrum reads line amplitudes without leakage.

Examples
--------
>>> import gearsim
>>> s = gearsim.studies.friction([0.0, 0.04], duration=0.03, transient=0.02)
>>> s.values.tolist(), bool(s.line(1000.0)[0] == 0.0), bool(s.line(1000.0)[1] > 0.0)
([0.0, 0.04], True, True)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _validate as v
from ..stiffness.crack import Crack
from ..dynamics.batch import simulate_many
from ..dynamics.response import SIGNALS, Response
from ..errors import ParameterError, ParameterTypeError
from ..signal.condition import Indicators, indicators
from ..signal.spectral import spectrum
from ..dynamics.system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Study", "friction", "backlash", "crack_growth"]

#: Friction coefficients of the friction study (the paper's Fig. 9 range).
FRICTION_VALUES = (0.0, 0.02, 0.04, 0.06, 0.08, 0.1)
#: Backlash half gaps of the backlash study (m).
BACKLASH_VALUES = (0.0, 10e-6, 25e-6, 50e-6, 100e-6)
#: Stage-2 depths q2 of the paper's Fig. 4 (m); the crack-growth study adds q1_max to each.
FIG4_Q2 = (0.02e-3, 0.4e-3, 0.8e-3, 1.2e-3, 1.6e-3)


@dataclass(frozen=True)
class Study:
    """One signal's spectrum and indicators over a parameter.

    Attributes
    ----------
    parameter : str
        "friction_coefficient" (-), "backlash" (half gap, m) or "crack_length" (m, from the
        root: q1 + q2; 0 is the healthy gear).
    unit : str
        Unit of ``values`` ("" for the friction coefficient).
    values : ndarray
        The parameter values, one per row.
    signal : str
        The analysed signal of the :class:`~gearsim.Response` (e.g. ``"y_p_acc"``).
    frequency : ndarray
        Spectrum frequencies (Hz).
    amplitude : ndarray, shape (len(values), len(frequency))
        Single-sided amplitude spectra (rectangular window; whole hunting periods put the
        kinematic lines on bins), in the unit of the signal.
    indicators : tuple of Indicators
        Of the signal, for the gear under test (``rotation_frequency``: the pinion's, or the
        cracked wheel's in a wheel crack-growth study).
    contact_lost : ndarray of bool
        Whether the teeth separated in each run.
    mesh_frequency, rotation_frequency, fs : float
        Hz.

    Examples
    --------
    >>> import gearsim
    >>> s = gearsim.studies.backlash([0.0, 20e-6], duration=0.05, transient=0.02)
    >>> s.amplitude.shape[0], s.records()[1]["backlash"], s.contact_lost.tolist()
    (2, 2e-05, [False, False])
    """

    parameter: str
    unit: str
    values: np.ndarray
    signal: str
    frequency: np.ndarray
    amplitude: np.ndarray
    indicators: tuple[Indicators, ...]
    contact_lost: np.ndarray
    mesh_frequency: float
    rotation_frequency: float
    fs: float
    responses: tuple[Response, ...] = field(default=(), repr=False)

    def line(self, f: float) -> np.ndarray:
        """Amplitude of the bin nearest ``f`` (Hz) for every value."""
        return self.amplitude[:, int(np.argmin(np.abs(self.frequency - f)))]

    def mesh_harmonics(self, harmonics: int = 3) -> np.ndarray:
        """Amplitudes at k f_mesh, k = 1..harmonics: shape (len(values), harmonics)."""
        return np.stack([self.line(k * self.mesh_frequency) for k in range(1, harmonics + 1)], axis=1)

    def sidebands(self, harmonics: int = 3, order: int = 1) -> np.ndarray:
        """Sum over k = 1..harmonics of the two sidebands k f_mesh +- order f_rot, per value
        (the quantity of the paper's Figs. 11, 13 and 14)."""
        total = np.zeros(len(self.values))
        for k in range(1, harmonics + 1):
            for sign in (-1, 1):
                total += self.line(k * self.mesh_frequency + sign * order * self.rotation_frequency)
        return total

    def records(self) -> list[dict[str, Any]]:
        """One row per value: the parameter, the first three mesh-harmonic amplitudes, the
        first-order sideband sum and every indicator (a tidy table for pandas)."""
        rows = []
        harm = self.mesh_harmonics(3)
        sb = self.sidebands(3)
        for i, value in enumerate(self.values):
            row: dict[str, Any] = {self.parameter: float(value), "contact_lost": bool(self.contact_lost[i])}
            for k in range(3):
                row[f"mesh_harmonic_{k + 1}"] = float(harm[i, k])
            row["sidebands"] = float(sb[i])
            row.update(self.indicators[i].to_dict())
            rows.append(row)
        return rows

    def to_dict(self) -> dict[str, Any]:
        return {"parameter": self.parameter, "unit": self.unit, "values": self.values, "signal": self.signal,
                "frequency": self.frequency, "amplitude": self.amplitude, "contact_lost": self.contact_lost,
                "mesh_frequency": self.mesh_frequency, "rotation_frequency": self.rotation_frequency,
                "fs": self.fs, "records": self.records()}

    def plot(self, ax: matplotlib.axes.Axes | None = None, *, fmax: float | None = None,
             fmin: float = 0.0) -> matplotlib.axes.Axes:
        """Waterfall of the spectra against the parameter (see :func:`gearsim.plot.plot_waterfall`)."""
        from ..plot import plot_waterfall

        return plot_waterfall(self, ax=ax, fmin=fmin, fmax=fmax)


def _label(parameter: str, value: float) -> str:
    if parameter == "friction_coefficient":
        return f"mu = {value:g}"
    if parameter == "backlash":
        return f"b = {value * 1e6:g} um"
    return "healthy" if value == 0 else f"crack {value * 1e3:.3g} mm"


def _run(parameter: str, unit: str, values: Iterable[float], cases: Callable[[float], dict[str, Any]],
         system: System | None, signal: str, duration: float, transient: float, output: str,
         keep_responses: bool, progress: Callable[[str], None] | None, gear: str = "pinion") -> Study:
    if system is None:
        system = System.paper()
    elif not isinstance(system, System):
        raise ParameterTypeError(f"system must be a gearsim.System, got {type(system).__name__}")
    if not isinstance(signal, str):
        raise ParameterTypeError(f"signal must be a str such as 'y_p_acc', got {signal!r}")
    v.choice("signal", signal, SIGNALS)  # before any run, not after all of them
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ParameterTypeError(f"values must be a sequence of numbers, got {type(values).__name__}")
    values = list(values)
    if len(values) == 0:
        raise ParameterError(f"values is empty: give at least one {parameter} value")
    fr = system.pinion_rotation_frequency if gear == "pinion" else system.wheel_rotation_frequency
    if progress is not None:
        progress(f"{parameter}: {len(values)} runs ({', '.join(_label(parameter, x) for x in values)})")
    # one parallel call in the Rust core; bit for bit the records of one-by-one simulate()
    runs = simulate_many([{"system": system, "duration": duration, "transient": transient, "output": output,
                           **cases(value)} for value in values])
    amplitudes, inds, lost = [], [], []
    for r in runs:
        x = r.signal(signal)
        s = spectrum(x, r.fs, window="rectangular")
        amplitudes.append(s.amplitude)
        inds.append(indicators(x, r.fs, system.mesh_frequency, fr))
        lost.append(r.contact_lost)
    responses = runs if keep_responses else []
    return Study(parameter=parameter, unit=unit, values=np.asarray(values, dtype=float), signal=signal,
                 frequency=s.frequency, amplitude=np.asarray(amplitudes), indicators=tuple(inds),
                 contact_lost=np.asarray(lost), mesh_frequency=system.mesh_frequency, rotation_frequency=fr,
                 fs=r.fs, responses=tuple(responses))


def friction(values: Sequence[float] = FRICTION_VALUES, *, system: System | None = None, signal: str = "x_p_acc",
             crack: Crack | None = None, duration: float = 0.15, transient: float = 0.1,
             output: Literal["points", "measured"] = "points", keep_responses: bool = False,
             progress: Callable[[str], None] | None = None) -> Study:
    """The spectrum of the off-line-of-action response against the friction coefficient
    (the paper's Fig. 9: the mesh-harmonic amplitudes of x grow with mu; x = 0 at mu = 0).

    Parameters
    ----------
    values : sequence of float
        Friction coefficients mu (-), each >= 0.
    system : System, optional
        Default :meth:`System.paper`.
    signal : str
        Response signal analysed (default ``"x_p_acc"``, m/s^2).
    crack : Crack, optional
        Run every case with this crack.
    duration, transient : float
        Record length and discarded transient (s); whole hunting periods keep lines on bins.
    output : {"points", "measured"}
        See :func:`gearsim.simulate`.
    keep_responses : bool
        Keep every :class:`~gearsim.Response` in ``Study.responses``.
    progress : callable, optional
        Called with a one-line message before the runs (they run in parallel, in one call of
        :func:`gearsim.simulate_many`).

    Returns
    -------
    Study

    Examples
    --------
    >>> import gearsim
    >>> s = gearsim.studies.friction([0.02, 0.04], duration=0.03, transient=0.02)
    >>> r = s.line(1000.0); round(float(r[1] / r[0]), 1)  # x grows about linearly with mu
    2.0
    """
    return _run("friction_coefficient", "", values, lambda mu: {"friction": mu, "crack": crack}, system,
                signal, duration, transient, output, keep_responses, progress)


def backlash(values: Sequence[float] = BACKLASH_VALUES, *, system: System | None = None, signal: str = "y_p_acc",
             crack: Crack | None = None, duration: float = 0.15, transient: float = 0.1,
             output: Literal["points", "measured"] = "points", keep_responses: bool = False,
             progress: Callable[[str], None] | None = None) -> Study:
    """The spectrum against the backlash half gap b (the paper's Figs. 10, 13 and 14).

    With the dead zone on the full mesh deflection (docs/dynamics.md §4), backlash
    changes the response only when the teeth separate; at the paper's operating point
    (20 N m, 2400 rpm) they never do, so b only shifts the mean deflection and the spectra are
    equal for every b. ``Study.contact_lost`` tells whether separation happened.

    Parameters
    ----------
    values : sequence of float
        Half gaps b (m), each >= 0.
    system, signal, crack, duration, transient, output, keep_responses, progress
        As in :func:`friction`; default signal ``"y_p_acc"`` (m/s^2).

    Returns
    -------
    Study

    Examples
    --------
    >>> import gearsim
    >>> s = gearsim.studies.backlash([0.0, 50e-6], duration=0.03, transient=0.02)
    >>> a = s.line(1000.0); bool(abs(a[1] - a[0]) < 1e-6 * a[0]), s.contact_lost.tolist()
    (True, [False, False])
    """
    return _run("backlash", "m", values, lambda b: {"backlash": b, "crack": crack}, system, signal, duration,
                transient, output, keep_responses, progress)


def crack_growth(lengths: Sequence[float] | None = None, *, system: System | None = None, signal: str = "y_p_acc",
                 angle: float = math.radians(45.0), tooth: int = 0, gear: Literal["pinion", "wheel"] = "pinion",
                 friction: float | None = None, backlash: float | None = None, duration: float = 0.15,
                 transient: float = 0.1, output: Literal["points", "measured"] = "points",
                 keep_responses: bool = False, progress: Callable[[str], None] | None = None) -> Study:
    """The spectrum and indicators as a root crack grows (sidebands at k f_mesh +- n f_rot).

    Parameters
    ----------
    lengths : sequence of float, optional
        Crack lengths from the root (m, q1 + q2; see :class:`~gearsim.Crack`), 0 for the
        healthy gear. Default: healthy, then the paper's Fig. 4 family q1_max + q2 for
        q2 = 0.02, 0.4, 0.8, 1.2, 1.6 mm.
    system, signal, duration, transient, output, keep_responses, progress
        As in :func:`friction`; default signal ``"y_p_acc"`` (m/s^2).
    angle : float
        Crack angle to the tooth centre line (rad).
    tooth : int
        Cracked tooth.
    gear : {"pinion", "wheel"}
        Gear with the crack; the sidebands and the indicators use its rotation frequency
        (40 or 33.3 Hz at 2400 rpm).
    friction, backlash : float, optional
        Override the system's values for every run.

    Returns
    -------
    Study

    Examples
    --------
    >>> import gearsim
    >>> s = gearsim.studies.crack_growth([0.0, 2e-3], duration=0.05, transient=0.02)  # 2 revolutions: 960, 1040 Hz on bins
    >>> sb = s.sidebands(); bool(sb[0] < 1e-4 * sb[1])  # sidebands only with the crack
    True
    """
    if system is None:
        system = System.paper()
    if lengths is not None:
        lengths = list(lengths)
    if lengths is None:
        q1max = Crack.stage2(0.0, angle=angle, tooth=tooth, gear=gear).q1(system.pair)
        lengths = (0.0, *(q1max + q2 for q2 in FIG4_Q2))
    for i, length in enumerate(lengths):
        if v.real(f"lengths[{i}]", length) < 0:
            raise ParameterError(f"lengths[{i}] = {length} is out of range: a crack length >= 0 (m)")

    def case(length: float) -> dict[str, Any]:
        crack = None if length == 0 else Crack(length, angle=angle, tooth=tooth, gear=gear)
        return {"crack": crack, "friction": friction, "backlash": backlash}

    return _run("crack_length", "m", lengths, case, system, signal, duration, transient, output, keep_responses,
                progress, gear=gear)
