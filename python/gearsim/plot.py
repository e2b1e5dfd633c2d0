"""Plots of gearsim results (matplotlib, imported only when a plot is drawn).

Every function takes an optional ``ax`` and returns the Axes it drew on.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import gearsim
>>> ax = gearsim.mesh_stiffness(gearsim.GearPair.paper()).plot()
>>> ax.get_ylabel()
'mesh stiffness (N/m)'
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _validate as v
from .errors import ParameterError

if TYPE_CHECKING:
    import matplotlib.axes

    from .dynamics.response import Response
    from .signal.filterbank import Kurtogram
    from .signal.peaks import MaxComponent
    from .signal.spectral import Spectrum
    from .signal.timefrequency import TimeFrequency
    from .signal.synchronous import Decomposition
    from .stiffness.mesh import MeshStiffness, PairStiffness
    from .stiffness.transmission_error import HarrisMap, TransmissionError
    from .studies import Study

__all__ = ["SCALES", "plot_kurtogram", "plot_mesh_stiffness", "plot_crack_family", "plot_pair_stiffness", "plot_transmission_error",
           "plot_harris_map", "plot_response", "plot_spectrum",
           "plot_waterfall", "plot_time_frequency", "plot_max_components", "plot_residual"]

_SIGNAL_UNITS = {"": ("displacement", "m"), "_vel": ("velocity", "m/s"), "_acc": ("acceleration", "m/s$^2$")}


def _axes(ax: matplotlib.axes.Axes | None) -> matplotlib.axes.Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    return ax


#: The abscissas of the plots against pinion rotation.
_ANGLE_AXES = ("angle", "mesh_periods")


def _angle_axis(ax: matplotlib.axes.Axes, angle: np.ndarray, teeth: int, x: str) -> np.ndarray:
    """The abscissa ``x`` of a plot against pinion rotation, labelled on ``ax``: the angle in
    rad, or in mesh periods (angle * Z1 / 2 pi)."""
    if x not in _ANGLE_AXES:
        raise ParameterError(f"x = {x!r} is not one of {', '.join(map(repr, _ANGLE_AXES))}")
    if x == "mesh_periods":
        ax.set_xlabel("pinion rotation (mesh periods)")
        return angle * teeth / (2 * np.pi)
    ax.set_xlabel("pinion angle (rad)")
    return angle


def plot_mesh_stiffness(
    k: MeshStiffness,
    ax: matplotlib.axes.Axes | None = None,
    *,
    per_pair: bool = True,
    x: str = "angle",
    label: str | None = None,
    **line_kwargs: Any,
) -> matplotlib.axes.Axes:
    """Mesh stiffness against pinion angle (the paper's Figs. 3 and 4).

    Parameters
    ----------
    k : MeshStiffness
    ax : matplotlib Axes, optional
    per_pair : bool, default True
        Also draw each tooth pair's share (thin dashed lines).
    x : {"angle", "mesh_periods"}
        Abscissa: pinion angle in rad, or in mesh periods (angle * Z1 / 2 pi).
    label : str, optional
        Legend label of the total.
    """
    ax = _axes(ax)
    xs = _angle_axis(ax, k.angle, k.pair.pinion.teeth, x)
    if per_pair:
        for row, mask in zip(k.per_pair, k.in_contact):
            ax.plot(xs, np.where(mask, row, np.nan), lw=0.8, ls="--", color="0.55")
    ax.plot(xs, k.total, label=label, **{"lw": 1.6, **line_kwargs})
    ax.set_ylabel("mesh stiffness (N/m)")
    ax.set_xlim(xs[0], xs[-1])
    ax.grid(alpha=0.3)
    return ax


def plot_crack_family(
    results: Sequence[MeshStiffness],
    labels: Sequence[str],
    ax: matplotlib.axes.Axes | None = None,
    *,
    x: str = "angle",
) -> matplotlib.axes.Axes:
    """Several mesh-stiffness records on one axes, e.g. a growing crack (the paper's Fig. 4).

    Records shorter than the longest (a healthy one spans one mesh period, a cracked one a
    revolution of the cracked gear) are repeated (:meth:`~gearsim.MeshStiffness.tile`) to
    cover it, so every curve spans the same angle range.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> healthy = gearsim.mesh_stiffness(pair, points_per_mesh=20)
    >>> cracked = gearsim.mesh_stiffness(pair, crack=gearsim.Crack(1e-3), points_per_mesh=20)
    >>> ax = gearsim.plot.plot_crack_family([healthy, cracked], ["healthy", "1 mm"])
    >>> [line.get_xdata().size for line in ax.lines]  # both over one pinion revolution
    [500, 500]
    """
    import matplotlib.pyplot as plt

    if len(results) != len(labels):
        raise ParameterError(f"labels has {len(labels)} entries for {len(results)} records: give one label per record")
    ax = _axes(ax)
    longest = max((k.mesh_periods for k in results), default=0)
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.9, len(results)))
    for k, lab, c in zip(results, labels, colours):
        if k.mesh_periods < longest:
            k = k.tile(-(-longest // k.mesh_periods))  # ceil: a record that does not divide overshoots, cut by xlim
        plot_mesh_stiffness(k, ax, per_pair=False, x=x, label=lab, color=c, lw=1.1)
    if results:
        k0 = results[0]
        span = longest * (1.0 if x == "mesh_periods" else 2 * np.pi / k0.pair.pinion.teeth)
        ax.set_xlim(0.0, span)
    ax.legend(fontsize="small", ncols=2)
    return ax


def plot_pair_stiffness(p: PairStiffness, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
    """The nine springs and the pair total against contact position, on a log axis."""
    from .stiffness.mesh import COMPONENTS

    ax = _axes(ax)
    s = p.contact_position * 1e3
    for name in COMPONENTS:
        ax.plot(s, p[name], lw=1.0, ls="-" if name.endswith("pinion") or name == "kh" else "--", label=name)
    ax.plot(s, p.total, lw=2.0, color="k", label="pair total")
    ax.set_yscale("log")
    ax.set_xlabel("contact position from N1 (mm)")
    ax.set_ylabel("stiffness (N/m)")
    ax.legend(fontsize="x-small", ncols=3)
    ax.grid(alpha=0.3, which="both")
    return ax


def plot_transmission_error(
    te: TransmissionError,
    ax: matplotlib.axes.Axes | None = None,
    *,
    x: str = "angle",
    label: str | None = None,
    **line_kwargs: Any,
) -> matplotlib.axes.Axes:
    """Loaded static transmission error (um) against pinion angle, or mesh periods with
    ``x="mesh_periods"``; unloaded positions (no pair in contact, TE NaN) are left as gaps.
    Each curve is labelled (``label``, default its torque and peak-to-peak) in a legend, so
    curves drawn on one ``ax`` tell themselves apart.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import gearsim
    >>> ax = gearsim.static_transmission_error(gearsim.GearPair.paper(), 20.0, points_per_mesh=20).plot()
    >>> ax.get_ylabel(), ax.get_legend().get_texts()[0].get_text()
    ('transmission error (um)', '20 N m: 1.45 um p-p')
    """
    ax = _axes(ax)
    xs = _angle_axis(ax, te.angle, te.pair.pinion.teeth, x)
    if label is None:
        label = f"{te.torque:g} N m: {te.peak_to_peak * 1e6:.3g} um p-p"
    ax.plot(xs, np.where(te.unloaded, np.nan, te.te) * 1e6, label=label, **{"lw": 1.4, **line_kwargs})
    ax.set_ylabel("transmission error (um)")
    lo, hi = xs[0], xs[-1]
    if len(ax.lines) > 1:  # curves drawn before on this ax keep their span
        lo, hi = min(lo, ax.get_xlim()[0]), max(hi, ax.get_xlim()[1])
    ax.set_xlim(lo, hi)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_harris_map(h: HarrisMap, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
    """The Harris map: peak-to-peak transmission error (um) against torque (N m), one line
    per tooth modification.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> h = gearsim.harris_map(pair, [0.0, 20.0, 40.0], [None, gearsim.ToothModification.long(pair, 3e-6)],
    ...                        points_per_mesh=20)
    >>> [t.get_text() for t in gearsim.plot.plot_harris_map(h).get_legend().get_texts()]
    ['unmodified', 'linear tip 3 um over 3.73 mm']
    """
    ax = _axes(ax)
    for row, lab in zip(h.peak_to_peak, h.labels):
        ax.plot(h.torque, row * 1e6, marker="o", ms=3, lw=1.3, label=lab)
    ax.set_xlabel("pinion torque (N m)")
    ax.set_ylabel("peak-to-peak transmission error (um)")
    ax.set_xlim(h.torque.min(), h.torque.max())
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def _signal_label(name: str) -> str:
    base = name.removesuffix("_vel").removesuffix("_acc")
    suffix = name[len(base):]
    what, unit = _SIGNAL_UNITS[suffix]
    if base.startswith("theta"):
        unit = {"m": "rad", "m/s": "rad/s", "m/s$^2$": "rad/s$^2$"}[unit]
    if base in ("dte", "mesh_deflection"):
        return f"{base.replace('_', ' ')} (m)"
    if base in ("mesh_force", "friction_force"):
        return f"{base.replace('_', ' ')} (N)"
    if base == "mesh_stiffness":
        return "mesh stiffness (N/m)"
    return f"{base} {what} ({unit})"


def plot_response(
    r: Response, signal: str = "y_p_acc", ax: matplotlib.axes.Axes | None = None, **line_kwargs: Any
) -> matplotlib.axes.Axes:
    """A signal of a :class:`~gearsim.Response` against time (the paper's Figs. 5, 7, 11).

    ``signal`` is a coordinate (``"y_p"``), its ``_vel`` or ``_acc``, or ``"dte"``,
    ``"mesh_force"``, ``"friction_force"``, ``"mesh_stiffness"``.
    """
    ax = _axes(ax)
    ax.plot(r.t, r.signal(signal), **{"lw": 0.8, **line_kwargs})
    ax.set_xlabel("time (s)")
    ax.set_ylabel(_signal_label(signal))
    ax.set_xlim(r.t[0], r.t[-1])
    ax.grid(alpha=0.3)
    return ax


SCALES = ("linear", "db")


def plot_spectrum(
    s: Spectrum | np.ndarray,
    fs: float | None = None,
    ax: matplotlib.axes.Axes | None = None,
    *,
    mesh_frequency: float | None = None,
    sideband_spacing: float | None = None,
    fmin: float = 0.0,
    fmax: float | None = None,
    scale: str = "linear",
    reference: float | None = None,
    dynamic_range: float = 100.0,
    unit: str = "",
    **line_kwargs: Any,
) -> matplotlib.axes.Axes:
    """A :class:`~gearsim.Spectrum` (single-sided amplitude spectrum) with optional markers at
    the mesh harmonics and their sidebands (the paper's Figs. 6, 8, 11).

    Draws the spectrum's amplitudes as they are; a raw signal with ``fs`` is first turned into
    one by :func:`gearsim.spectrum` (periodic Hann window, amplitude-corrected), so a figure
    and a number read off ``gearsim.spectrum`` are the same.

    Parameters
    ----------
    s : Spectrum or array_like
        The spectrum, or a real signal (its unit in ``unit`` for the axis label).
    fs : float, optional
        Sampling frequency (Hz) of a raw signal; not with a Spectrum (it has its own).
    mesh_frequency : float, optional
        Draw dotted lines at its harmonics (Hz).
    sideband_spacing : float, optional
        Also mark the first sidebands k f_mesh +- this spacing (Hz; e.g. the pinion's 40 Hz).
    fmin, fmax : float
        Frequency band shown (Hz), default 0 to fs / 2; the amplitude axis is scaled to the
        largest amplitude in this band, not in the whole spectrum.
    scale : {"linear", "db"}
        Amplitude in the signal's unit, or in dB: 20 log10(A / A_ref).
    reference : float, optional
        A_ref of the dB scale, in the signal's unit (e.g. 1.0 for dB re 1 m/s^2); default the
        largest amplitude in the band, so the strongest line shown reads 0 dB.
    dynamic_range : float
        dB scale only: the axis spans this many dB (> 0) below the band's largest amplitude,
        so round-off bins (-200 dB and below) do not squash the lines.
    unit : str
        Unit of the signal, for the axis label.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np, gearsim
    >>> t = np.arange(3000) / 20000.0
    >>> x = np.sin(2 * np.pi * 1000.0 * t) + 1e-3 * np.sin(2 * np.pi * 1040.0 * t)
    >>> s = gearsim.spectrum(x, 20000.0)
    >>> ax = gearsim.plot.plot_spectrum(s, mesh_frequency=1000.0, fmax=2000.0, scale="db")
    >>> ax.get_ylabel(), round(float(ax.get_ylim()[1]), 1)
    ('amplitude (dB re band maximum)', 5.0)
    >>> bool(np.array_equal(ax.lines[0].get_ydata(), 20 * np.log10(s.amplitude / s.amplitude.max())))
    True
    """
    from .signal.spectral import Spectrum, spectrum

    if isinstance(s, Spectrum):
        if fs is not None:
            raise ParameterError(f"fs = {fs!r} is not accepted with a Spectrum: it has its own (fs = {s.fs} Hz)")
    else:
        if fs is None:
            raise ParameterError("fs is missing: a raw signal needs its sampling frequency (Hz); or pass a "
                                 "gearsim.Spectrum")
        s = spectrum(s, fs)
    v.choice("scale", scale, SCALES)
    lo = v.real("fmin", fmin, "a frequency >= 0 (Hz)")
    top = s.fs / 2 if fmax is None else v.positive("fmax", fmax, "Hz")
    if not 0 <= lo < top:
        raise ParameterError(f"fmin = {fmin!r} is out of range: 0 <= fmin < fmax = {top} Hz")
    band = (s.frequency >= lo) & (s.frequency <= top)
    peak = float(s.amplitude[band].max()) if band.any() else 0.0
    ax = _axes(ax)
    if scale == "db":
        ref = peak if reference is None else v.positive("reference", reference, "the signal's unit")
        span = v.positive("dynamic_range", dynamic_range, "dB")
        if ref <= 0:
            raise ParameterError("scale = 'db' needs a positive reference: the band holds only zeros; pass reference=")
        y = s.db(ref)  # a zero bin is -inf dB, which matplotlib leaves out
        ytop = 20.0 * np.log10(peak / ref) if peak > 0 else 0.0
        ylim = (ytop - span, ytop + 5.0)
        label = "amplitude (dB re band maximum)" if reference is None else f"amplitude (dB re {ref:g}{f' {unit}' if unit else ''})"
    else:
        y = s.amplitude
        ylim = (0.0, 1.05 * peak if peak > 0 else 1.0)
        label = f"amplitude{f' ({unit})' if unit else ''}"
    ax.plot(s.frequency, y, **{"lw": 0.8, **line_kwargs})
    if mesh_frequency:
        for k in range(1, int(top // mesh_frequency) + 1):
            if k * mesh_frequency >= lo:
                ax.axvline(k * mesh_frequency, color="C3", lw=0.6, ls=":", alpha=0.7)
            if sideband_spacing:
                for sgn in (-1, 1):
                    f = k * mesh_frequency + sgn * sideband_spacing
                    if lo <= f <= top:
                        ax.axvline(f, color="C2", lw=0.5, ls=":", alpha=0.6)
    ax.set_xlim(lo, top)
    ax.set_ylim(*ylim)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    return ax


def _panels(axes: Sequence[matplotlib.axes.Axes] | None, n: int, height: float) -> tuple[Any, list[Any]]:
    """The given Axes (checked for count) or a new figure with ``n`` rows."""
    if axes is not None:
        panels = list(axes)
        if len(panels) != n:
            raise ParameterError(f"axes has {len(panels)} Axes; this plot needs exactly {n}")
        return panels[0].figure, panels
    import matplotlib.pyplot as plt

    fig, grid = plt.subplots(n, 1, figsize=(7.0, height * n), layout="constrained", squeeze=False)
    return fig, list(grid[:, 0])


def _study_label(study: Study, value: float) -> str:
    from .studies import _label

    return _label(study.parameter, value)


def plot_waterfall(
    study: Study,
    ax: matplotlib.axes.Axes | None = None,
    *,
    fmin: float = 0.0,
    fmax: float | None = None,
    offset: float | None = None,
) -> matplotlib.axes.Axes:
    """Spectra of a :class:`~gearsim.studies.Study` stacked against its parameter (the
    paper's Figs. 9, 10 and 13): row i is drawn ``i * offset`` higher and labelled with its
    value.

    Parameters
    ----------
    study : Study
    fmin, fmax : float
        Frequency range shown (Hz); default up to fs / 2.
    offset : float, optional
        Vertical step between rows, in the signal's unit; default 0.8 x the largest amplitude
        shown, so the rows overlap a little, like a waterfall.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import gearsim
    >>> ax = gearsim.studies.friction([0.0, 0.05], duration=0.03, transient=0.02).plot(fmax=5000.0)
    >>> len(ax.get_yticks())
    2
    """
    ax = _axes(ax)
    f = study.frequency
    top = fmax if fmax is not None else study.fs / 2
    band = (f >= fmin) & (f <= top)
    peak = float(study.amplitude[:, band].max()) if band.any() else 0.0
    step = offset if offset is not None else (0.8 * peak if peak > 0 else 1.0)
    for i, (value, a) in enumerate(zip(study.values, study.amplitude)):
        ax.plot(f[band], a[band] + i * step, lw=0.7, color=f"C{i % 10}")
    ax.set_yticks([i * step for i in range(len(study.values))],
                  [_study_label(study, value) for value in study.values])
    for k in range(1, int(top // study.mesh_frequency) + 1):
        if k * study.mesh_frequency >= fmin:
            ax.axvline(k * study.mesh_frequency, color="0.6", lw=0.5, ls=":")
    ax.set_xlim(fmin, top)
    ax.set_ylim(-0.05 * step, (len(study.values) - 1) * step + max(peak, step) * 1.05)
    ax.set_xlabel("frequency (Hz)")
    ax.set_title(f"{study.signal} spectrum against {study.parameter.replace('_', ' ')}")
    ax.grid(alpha=0.3, axis="x")
    return ax


def plot_time_frequency(
    tfrs: Sequence[TimeFrequency],
    *,
    shared_scale: bool = True,
    fmax: float | None = None,
    cmap: str = "viridis",
    axes: Sequence[matplotlib.axes.Axes] | None = None,
) -> Any:
    """Images of several time-frequency representations, one per row (the paper's Figs.
    15-17), each normalised to its own maximum so CWT, SPWVD and S-transform share one colour
    scale (0-1) when ``shared_scale`` (their absolute units differ).

    Parameters
    ----------
    tfrs : sequence of TimeFrequency
    shared_scale : bool
        Normalise each to its maximum and draw all on 0-1.
    fmax : float, optional
        Top of the frequency axis (Hz).
    axes : sequence of Axes, optional
        One per transform; default a new figure with one row each.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np, gearsim
    >>> x = np.zeros(1000); x[[250, 750]] = 1.0
    >>> st = gearsim.stransform(x, 20000.0, fmax=5000.0, hop=5)
    >>> fig = gearsim.plot.plot_time_frequency([st, gearsim.spwvd(x, 20000.0, hop=5)])
    >>> len(fig.axes)  # two images and their colour bars
    4
    """
    fig, panels = _panels(axes, len(tfrs), 2.6)
    for ax, tfr in zip(panels, tfrs):
        m = tfr.magnitude
        if shared_scale:
            m = m / m.max() if m.max() > 0 else m
        mesh = ax.pcolormesh(tfr.t, tfr.f, m, shading="nearest", cmap=cmap,
                             vmin=0.0 if shared_scale else None, vmax=1.0 if shared_scale else None)
        fig.colorbar(mesh, ax=ax, label="|TFR| / max" if shared_scale else "|TFR|")
        ax.set_ylabel("frequency (Hz)")
        ax.set_title({"cwt": "CWT", "spwvd": "SPWVD", "stransform": "S-transform"}.get(tfr.kind, tfr.kind))
        if fmax is not None:
            ax.set_ylim(tfr.f[0], fmax)
    panels[-1].set_xlabel("time (s)")
    return fig


def plot_max_components(
    components: Sequence[MaxComponent],
    *,
    expected_period: float | None = None,
    axes: Sequence[matplotlib.axes.Axes] | None = None,
) -> Any:
    """The maximum over frequency of each TFR against time with its peaks (the paper's Fig.
    18), one panel per transform, with dotted lines every ``expected_period`` (s) from the
    first peak (0.025 s: one revolution of the cracked pinion at 2400 rpm). ``axes``: one per
    component, default a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np, gearsim
    >>> x = np.zeros(2000); x[[250, 750, 1250, 1750]] = 1.0
    >>> m = gearsim.max_component(gearsim.stransform(x, 20000.0, fmax=5000.0, hop=5))
    >>> fig = gearsim.plot.plot_max_components([m], expected_period=0.025)
    >>> fig.axes[0].get_ylabel()
    'max |stransform|'
    """
    fig, panels = _panels(axes, len(components), 2.2)
    for ax, m in zip(panels, components):
        m.plot(ax=ax, expected_period=expected_period)
        ax.set_ylabel(f"max |{m.kind}|")
        ax.set_xlabel("")
    panels[-1].set_xlabel("time (s)")
    return fig


def plot_residual(
    d: Decomposition,
    *,
    rotation_frequency: float | None = None,
    fmax: float | None = None,
    unit: str = "",
    axes: Sequence[matplotlib.axes.Axes] | None = None,
) -> Any:
    """The residual signal of :func:`gearsim.residual` in time and frequency (the paper's
    Fig. 12), with dotted lines once per revolution when ``rotation_frequency`` (Hz) is given.
    ``axes``: two Axes (time, frequency), default a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np, gearsim
    >>> t = np.arange(2000) / 20000.0
    >>> x = np.sin(2 * np.pi * 1000 * t); x[[250, 750, 1250, 1750]] += 1.0
    >>> d = gearsim.residual(x, 20000.0, 1000.0, 40.0)
    >>> fig = gearsim.plot.plot_residual(d, rotation_frequency=40.0, unit="m/s$^2$")
    >>> fig.axes[0].get_ylabel()
    'residual (m/s$^2$)'
    """
    fig, (a0, a1) = _panels(axes, 2, 2.5)
    t = d.t
    a0.plot(t, d.residual, lw=0.7)
    if rotation_frequency:
        for k in range(int(t[-1] * rotation_frequency) + 1):
            a0.axvline(k / rotation_frequency, color="0.6", lw=0.5, ls=":")
    a0.set_xlabel("time (s)")
    a0.set_ylabel(f"residual{f' ({unit})' if unit else ''}")
    a0.grid(alpha=0.3)
    plot_spectrum(d.spectrum("residual"), ax=a1, fmax=fmax, unit=unit)
    return fig


def plot_kurtogram(k: Kurtogram, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
    """A fast kurtogram: kurtosis by level (rows) and frequency (Hz), the best cell outlined.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np, gearsim
    >>> ax = gearsim.kurtogram(np.random.default_rng(0).standard_normal(4096), 20000.0).plot()
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('frequency (Hz)', 'level')
    """
    import matplotlib.patches

    ax = _axes(ax)
    rows = k.kurtosis.shape[0]
    mesh = ax.pcolormesh(np.linspace(0.0, k.fs / 2, k.kurtosis.shape[1] + 1), np.arange(rows + 1), k.kurtosis,
                         cmap="viridis", shading="flat")
    ax.figure.colorbar(mesh, ax=ax, label="spectral kurtosis")
    ax.set_yticks(np.arange(rows) + 0.5, [f"{x:.3g}" for x in k.level])
    ax.invert_yaxis()
    fc, bw, level = k.best
    row = int(np.argmin(np.abs(k.level - level)))
    ax.add_patch(matplotlib.patches.Rectangle((fc - bw / 2, row), bw, 1.0, fill=False, ec="r", lw=1.5))
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("level")
    ax.set_title(f"best: {fc:.6g} Hz, bandwidth {bw:.4g} Hz, level {level:.3g}")
    return ax
