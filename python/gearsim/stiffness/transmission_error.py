"""Loaded static transmission error (LSTE) and the Harris map (docs/real_gears.md §7; the
tip-relief design is in :mod:`gearsim.stiffness.relief_design`).

At each pinion angle of a uniform grid, the tooth pairs in contact (the pairs of
:func:`~gearsim.mesh_stiffness`, with its grid and tooth numbering) each have their
single-pair stiffness k_i and their no-load separation e_i along the line of action (relief,
profile and pitch deviations of both teeth, runout of both gears; docs/real_gears.md §1-4).
The quasi-static deflection delta solves

    sum_i k_i max(delta - e_i, 0) = F,    F = T / r_b1,

exactly, by taking the pairs in order of separation (the kernel's ``static_deflection``): the
loaded static transmission error along the line of action, with rigid kinematics and without
the backlash. Each pair carries k_i max(delta - e_i, 0) / F of the load. A pair holding a
faulty tooth (docs/faults.md §6) enters the sum as its slices: its intact face width at e_i
and a pit's width at e_i plus the pit's depth, and it carries the sum of their loads. The Rust
kernel is ``src/stiffness/transmission.rs``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from .crack import Crack, RootModel
from .faults import Fault
from .geometry import GearPair
from .mesh import _check_common
from .modification import ToothModification

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["TransmissionError", "HarrisMap", "static_transmission_error", "harris_map"]

Span = bool | Literal["hunting"] | None

def _xarray() -> Any:
    try:
        import xarray
    except ImportError:
        raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
    return xarray


def _revolution(revolution: object) -> Span:
    """``revolution`` with its type checked; the kernel checks the name and sets the span
    (None: the period after which every deviating or faulty tooth has met the mesh in every
    pairing that matters, docs/real_gears.md §7.1; an explicit span shorter than that warns)."""
    if revolution is None or isinstance(revolution, (bool, str)):
        return revolution  # type: ignore[return-value]
    raise ParameterTypeError(f"revolution must be None, a bool or 'hunting', got {type(revolution).__name__} {revolution!r}")


def _modification(name: str, m: object) -> ToothModification | None:
    if m is None or isinstance(m, ToothModification):
        return m
    raise ParameterTypeError(f"{name} must be a gearsim.ToothModification or None, got {type(m).__name__}")


@dataclass(frozen=True, eq=False)
class TransmissionError:
    """Loaded static transmission error on a uniform grid of pinion angle.

    Attributes
    ----------
    angle : ndarray, shape (n,)
        Pinion angle (rad) from 0, when tooth 0 of each gear enters contact; endpoint
        excluded: one mesh period, a pinion revolution or the hunting period.
    te : ndarray, shape (n,)
        Deflection along the line of action (m), backlash excluded; NaN where no pair can
        carry load (:attr:`unloaded`: a broken tooth, or a chip deeper than the overlap of
        contact, leaves no tooth touching there, and no static deflection carries the load;
        :func:`static_transmission_error` warns).
    load_share : ndarray, shape (n, slots)
        Share of the mesh force that each pair carries (sums to 1 over a row where loaded; 0
        for a pair out of contact or standing open; a faulty pair's share is the sum of its
        slices', docs/faults.md §6). Column j is the pair that entered
        contact j mesh periods before the newest one, as row j of
        :attr:`MeshStiffness.per_pair <gearsim.MeshStiffness.per_pair>`. At zero torque, the
        limit of a vanishing load: the pairs at the smallest separation in proportion to their
        stiffness.
    contact_position : ndarray, shape (n, slots)
        Each pair's contact position from N1 (m); 0 out of contact.
    pinion_tooth, wheel_tooth : ndarray of int, shape (n, slots)
        Each pair's teeth; -1 out of contact.
    unloaded : ndarray of bool, shape (n,)
        Positions where no pair can carry load (no tooth touches, whatever the deflection);
        :attr:`peak_to_peak`, :attr:`mean`, :attr:`min` and :attr:`max` skip them.
    torque : float
        Pinion torque (N m).
    force : float
        Mesh force F = T / r_b1 along the line of action (N).
    pair, points_per_mesh, revolution, crack, root_model
        The inputs (``crack``: the one given as ``crack=`` or in ``faults``; ``revolution``
        None when automatic: :attr:`mesh_periods` gives the span).
    faults : tuple of Spall, ChippedTooth, BrokenTooth
        The other faults.
    """

    angle: np.ndarray
    te: np.ndarray
    load_share: np.ndarray
    contact_position: np.ndarray
    pinion_tooth: np.ndarray
    wheel_tooth: np.ndarray
    unloaded: np.ndarray
    torque: float
    force: float
    pair: GearPair = field(repr=False)
    points_per_mesh: int
    revolution: Span
    crack: Crack | None
    root_model: str
    faults: tuple[Fault, ...] = ()

    def __repr__(self) -> str:
        # a summary: the arrays hold thousands of points
        faults = f", faults={self.faults!r}" if self.faults else ""
        return (f"TransmissionError({self.angle.size} points over {self.mesh_periods} mesh periods at {self.torque:g} N m, "
                f"peak-to-peak {self.peak_to_peak:.4g} m, mean {self.mean:.4g} m, crack={self.crack!r}{faults})")

    @property
    def _loaded(self) -> np.ndarray:
        return self.te[~self.unloaded]

    @property
    def position(self) -> np.ndarray:
        """Contact position of the newest pair in contact (column 0), from N1 (m): it runs
        from the start of active contact over one base pitch in every mesh period."""
        return self.contact_position[:, 0]

    @property
    def peak_to_peak(self) -> float:
        """max - min of :attr:`te` over the loaded positions (m); NaN when none is loaded."""
        t = self._loaded
        return float(t.max() - t.min()) if t.size else math.nan

    @property
    def mean(self) -> float:
        """Mean of :attr:`te` over the loaded grid positions (m): a grid mean, which depends on
        where the samples fall on the stiffness jumps (docs/real_gears.md §7.3)."""
        t = self._loaded
        return float(t.mean()) if t.size else math.nan

    @property
    def max(self) -> float:
        """Largest finite transmission error (m)."""
        t = self._loaded
        return float(t.max()) if t.size else math.nan

    @property
    def min(self) -> float:
        """Smallest transmission error (m)."""
        t = self._loaded
        return float(t.min()) if t.size else math.nan

    @property
    def mesh_periods(self) -> int:
        """Mesh periods the record spans."""
        return self.angle.size // self.points_per_mesh

    def to_dict(self) -> dict[str, Any]:
        """Arrays, statistics and inputs as plain Python/NumPy objects."""
        return {
            "angle": self.angle,
            "te": self.te,
            "load_share": self.load_share,
            "contact_position": self.contact_position,
            "pinion_tooth": self.pinion_tooth,
            "wheel_tooth": self.wheel_tooth,
            "unloaded": self.unloaded,
            "torque": self.torque,
            "force": self.force,
            "peak_to_peak": self.peak_to_peak,
            "mean": self.mean,
            "pair": self.pair.to_dict(),
            "points_per_mesh": self.points_per_mesh,
            "revolution": self.revolution,
            "crack": None if self.crack is None else self.crack.to_dict(),
            "faults": [f.to_dict() for f in self.faults],
            "root_model": self.root_model,
        }

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` on dimensions ``angle`` (rad) and ``pair`` (slot), with the
        statistics and inputs as attributes (the pair and crack as JSON text)."""
        xr = _xarray()
        per_pair = ("angle", "pair")
        data = {
            "te": ("angle", self.te, {"units": "m", "long_name": "loaded static transmission error"}),
            "unloaded": ("angle", self.unloaded),
            "load_share": (per_pair, self.load_share, {"units": "1"}),
            "contact_position": (per_pair, self.contact_position, {"units": "m", "long_name": "contact position from N1"}),
            "pinion_tooth": (per_pair, self.pinion_tooth),
            "wheel_tooth": (per_pair, self.wheel_tooth),
        }
        attrs = {"torque": self.torque, "force": self.force, "peak_to_peak": self.peak_to_peak, "mean": self.mean,
                 "points_per_mesh": self.points_per_mesh, "revolution": str(self.revolution), "root_model": self.root_model,
                 "pair": json.dumps(self.pair.to_dict()),
                 "crack": "null" if self.crack is None else json.dumps(self.crack.to_dict()),
                 "faults": json.dumps([f.to_dict() for f in self.faults])}
        coords = {"angle": ("angle", self.angle, {"units": "rad"}), "pair": np.arange(self.load_share.shape[1])}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self, ax: matplotlib.axes.Axes | None = None, **kwargs: Any) -> matplotlib.axes.Axes:
        """The transmission error against pinion angle; see :func:`gearsim.plot.plot_transmission_error`."""
        from ..plot import plot_transmission_error

        return plot_transmission_error(self, ax=ax, **kwargs)


def static_transmission_error(
    pair: GearPair,
    torque: float,
    *,
    points_per_mesh: int = 200,
    faults: Sequence[Crack | Fault] = (),
    revolution: Span = None,
    root_model: RootModel = "block",
    crack: Crack | None = None,
) -> TransmissionError:
    """Loaded static transmission error of a gear pair under a pinion torque.

    Each gear's modification and deviations (``Gear(modification=, errors=)``) set the pairs'
    separations; the potential-energy engine sets their stiffness (with the cracked tooth's
    own curve when ``crack`` is given), and the faults the part of it that carries
    (docs/faults.md §6).

    Parameters
    ----------
    pair : GearPair
    torque : float
        Pinion torque T (N m), finite and >= 0; the mesh force is F = T / r_b1. At 0 the
        result is the no-load transmission error, the smallest separation.
    points_per_mesh : int, default 200
        Grid points per mesh period (2 pi / Z1 of pinion rotation), 2 to 100000, and at most
        10 million positions in the whole record.
    faults : list or tuple, default ()
        :class:`~gearsim.Spall`, :class:`~gearsim.ChippedTooth`, :class:`~gearsim.BrokenTooth`
        and at most one :class:`~gearsim.Crack` (which then acts as ``crack=``; not both).
        A pair holding a faulty tooth carries with its slices: the intact face width at its
        separation e, a pit's width once the deflection passes e plus the pit's depth, nothing
        outside a chip's window or for a broken tooth. Where no pair can carry, ``te`` is NaN
        and a :class:`~gearsim.errors.ValidityWarning` says at how many positions.
    revolution : None, bool or "hunting", default None
        The span of the record, from pinion angle 0 (pinion tooth 0 and wheel tooth 0
        entering, the pair behind them leaving). None (automatic): the period after which
        the mesh repeats, so that every faulty or deviating tooth meets the mesh with every
        tooth it can: one mesh period when the teeth of both gears are identical; Z1 mesh
        periods (a pinion revolution) when only the pinion's teeth differ (tooth errors, a
        crack or fault on the pinion); Z2 (a wheel revolution) when only the wheel's do;
        lcm(Z1, Z2) (the hunting period) when both do. Explicit: False, one mesh period; True,
        a pinion revolution; "hunting", lcm(Z1, Z2). With spalls, chipped or broken teeth
        the kernel stretches an explicit span to the least common multiple of it and their
        period (as :func:`~gearsim.mesh_stiffness`); a record that still does not cover the
        automatic period (a crack or tooth errors with False, wheel errors with True) warns.
    root_model : {"block", "tian"}
        Tooth root model of the stiffness (see :mod:`gearsim.stiffness.mesh`).
    crack : Crack, optional
        A crack on one tooth; its pairs have the cracked stiffness.

    Returns
    -------
    TransmissionError

    Raises
    ------
    gearsim.errors.ParameterError
        A torque below 0 or not finite, a grid out of range, a fault on a tooth the gear does
        not have or off the active flank, a relief longer than the path of contact.
    gearsim.errors.ParameterTypeError
        ``faults`` not a list or tuple of gearsim faults, ``revolution`` not None, a bool or
        "hunting".

    Warns
    -----
    gearsim.errors.ValidityWarning
        Where no tooth pair is in contact (a broken tooth, a deep chip): the transmission
        error is undefined there. An explicit ``revolution`` whose record is shorter than
        the period the faults and tooth errors need (it may miss them). A torque that loads the teeth with more than 1e7 N/m of face width (5 times what
        hardened steel carries): most likely a torque in N mm (20000 for 20 N m).

    Examples
    --------
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> te = gearsim.static_transmission_error(pair, 20.0)
    >>> round(te.peak_to_peak * 1e6, 3), round(te.mean * 1e6, 3)  # um
    (1.458, 2.396)
    >>> from dataclasses import replace
    >>> m = gearsim.ToothModification.long(pair, 3e-6)          # 3 um over (eps - 1) p_b
    >>> relieved = gearsim.GearPair(replace(pair.pinion, modification=m), replace(pair.wheel, modification=m))
    >>> round(gearsim.static_transmission_error(relieved, 20.0).peak_to_peak * 1e6, 3)
    0.177
    >>> chipped = gearsim.static_transmission_error(pair, 20.0, faults=[gearsim.ChippedTooth(0.5e-3)])
    >>> chipped.mesh_periods, round(chipped.max * 1e6, 3)  # a pinion revolution; um
    (25, 3.489)
    >>> cracked = gearsim.static_transmission_error(pair, 20.0, crack=gearsim.Crack(1e-3, tooth=12))
    >>> cracked.mesh_periods, round(cracked.peak_to_peak * 1e6, 3)  # the cracked tooth's revolution; um
    (25, 1.757)
    """
    crack, others = _check_common(pair, crack, root_model, faults)
    t = v.number("torque", torque)
    n = v.count("points_per_mesh", points_per_mesh)
    span = _revolution(revolution)
    v.warn_validity(_core.check_torque(pair.pinion, pair.wheel, "torque", t))
    out = _core.static_transmission_error(pair.pinion, pair.wheel, t, n, span, root_model, crack, list(others))
    v.warn_validity(out.pop("warnings"))
    return TransmissionError(torque=t, pair=pair, points_per_mesh=n, revolution=revolution, crack=crack,
                             root_model=root_model, faults=others, **out)


@dataclass(frozen=True, eq=False)
class HarrisMap:
    """Peak-to-peak loaded static transmission error against torque for several tooth
    modifications (Harris 1958).

    Attributes
    ----------
    torque : ndarray, shape (m,)
        Pinion torques (N m).
    peak_to_peak, mean : ndarray, shape (len(modifications), m)
        Peak-to-peak and grid mean of the transmission error (m) of each modification (row)
        at each torque (column).
    modifications : tuple of ToothModification or None
        Each applied to both gears in place of their own (None: unmodified).
    pair, points_per_mesh, revolution, root_model, crack, faults
        The inputs (``crack``: the one in ``faults``; ``faults``: the others; ``revolution``
        None when automatic).
    """

    torque: np.ndarray
    peak_to_peak: np.ndarray
    mean: np.ndarray
    modifications: tuple[ToothModification | None, ...]
    pair: GearPair = field(repr=False)
    points_per_mesh: int
    revolution: Span
    root_model: str
    crack: Crack | None = None
    faults: tuple[Fault, ...] = ()

    @property
    def labels(self) -> list[str]:
        """A legend label per modification: its shape, amount (um) and length (mm)."""
        out = []
        for m in self.modifications:
            if m is None or m.is_none:
                out.append("unmodified")
                continue
            parts = []
            if m.tip_relief:
                parts.append(f"tip {m.tip_relief * 1e6:.3g} um over {m.tip_relief_length * 1e3:.3g} mm")
            if m.root_relief:
                parts.append(f"root {m.root_relief * 1e6:.3g} um over {m.root_relief_length * 1e3:.3g} mm")
            out.append(f"{m.shape} " + ", ".join(parts))
        return out

    def to_dict(self) -> dict[str, Any]:
        """Arrays and inputs as plain Python/NumPy objects (modifications as dicts)."""
        return {
            "torque": self.torque,
            "peak_to_peak": self.peak_to_peak,
            "mean": self.mean,
            "modifications": [None if m is None else m.to_dict() for m in self.modifications],
            "labels": self.labels,
            "pair": self.pair.to_dict(),
            "points_per_mesh": self.points_per_mesh,
            "revolution": self.revolution,
            "root_model": self.root_model,
            "crack": None if self.crack is None else self.crack.to_dict(),
            "faults": [f.to_dict() for f in self.faults],
        }

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` on dimensions ``modification`` (labelled) and ``torque`` (N m)."""
        xr = _xarray()
        dims = ("modification", "torque")
        data = {"peak_to_peak": (dims, self.peak_to_peak, {"units": "m"}), "mean": (dims, self.mean, {"units": "m"})}
        coords = {"modification": self.labels, "torque": ("torque", self.torque, {"units": "N m"})}
        attrs = {"points_per_mesh": self.points_per_mesh, "revolution": str(self.revolution), "root_model": self.root_model,
                 "pair": json.dumps(self.pair.to_dict()),
                 "modifications": json.dumps([None if m is None else m.to_dict() for m in self.modifications])}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The Harris map: peak-to-peak against torque, one line per modification; see
        :func:`gearsim.plot.plot_harris_map`."""
        from ..plot import plot_harris_map

        return plot_harris_map(self, ax=ax)


def harris_map(
    pair: GearPair,
    torques: Sequence[float] | np.ndarray,
    modifications: Sequence[ToothModification | None],
    *,
    points_per_mesh: int = 200,
    revolution: Span = None,
    root_model: RootModel = "block",
    faults: Sequence[Crack | Fault] = (),
) -> HarrisMap:
    """Peak-to-peak LSTE against torque for each modification: the Harris map.

    Parameters
    ----------
    pair : GearPair
        Its deviations are kept; its own modifications are replaced by each of
        ``modifications`` in turn.
    torques : array_like
        Pinion torques (N m), each finite and >= 0.
    modifications : sequence of ToothModification or None
        Each applied to both gears (None: unmodified teeth).
    points_per_mesh, revolution, root_model, faults
        As for :func:`static_transmission_error` (a crack goes in ``faults``): by default
        the record spans the period the faults and the pair's tooth errors need, and
        positions where a fault leaves no pair carrying are skipped, as there.

    Returns
    -------
    HarrisMap

    Raises
    ------
    gearsim.errors.ParameterError
        No torque or no modification (an empty map), a torque below 0 or not finite, a grid
        out of range, a relief longer than the path of contact.

    Warns
    -----
    gearsim.errors.ValidityWarning
        The largest torque loads the teeth with more than 1e7 N/m of face width (a torque in
        N mm?), or an explicit ``revolution`` is shorter than the period the faults and tooth
        errors need, as for :func:`static_transmission_error`.

    Examples
    --------
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> h = gearsim.harris_map(pair, [0.0, 10.0, 20.0], [None, gearsim.ToothModification.long(pair, 3e-6)])
    >>> (h.peak_to_peak * 1e6).round(3)  # um: relief cuts the LSTE near its design load only
    array([[0.   , 0.729, 1.458],
           [1.494, 0.801, 0.177]])
    """
    crack, others = _check_common(pair, None, root_model, faults)
    try:
        t = np.array(torques, dtype=float, ndmin=1)
    except (TypeError, ValueError):
        t = np.empty((0, 0))
    if t.ndim != 1 or isinstance(torques, (str, bytes)):
        raise ParameterTypeError(f"torques must be a 1-D sequence of numbers (N m), got {type(torques).__name__} {torques!r}")
    if isinstance(modifications, ToothModification) or not isinstance(modifications, Sequence):
        raise ParameterTypeError("modifications must be a sequence of gearsim.ToothModification or None, "
                                 f"got {type(modifications).__name__}")
    mods = tuple(_modification(f"modifications[{i}]", m) for i, m in enumerate(modifications))
    n = v.count("points_per_mesh", points_per_mesh)
    span = _revolution(revolution)
    if t.size and np.all(np.isfinite(t)):
        v.warn_validity(_core.check_torque(pair.pinion, pair.wheel, "max(torques)", float(t.max())))
    out = _core.transmission_error_map(pair.pinion, pair.wheel, [float(x) for x in t], list(mods), n, span, root_model,
                                       crack, list(others))
    v.warn_validity(out.pop("warnings"))
    return HarrisMap(torque=t, modifications=mods, pair=pair, points_per_mesh=n, revolution=revolution,
                     root_model=root_model, crack=crack, faults=others, **out)
