"""Time-varying mesh stiffness (TVMS) of a spur pair by the potential-energy method.

One tooth pair is nine springs in series: the Hertzian contact kh once, and for each gear
the bending kb, shear ks and axial compressive ka springs of the tooth as a variable-section
cantilever (Yang & Lin 1987; Tian 2004) and the fillet-foundation spring kf of the gear body
(Sainsot, Velex & Duverger 2004). The mesh stiffness sums the pairs in contact. The
integrals use Gauss-Legendre quadrature (accurate to better than 1e-9 relative against
adaptive quadrature), and are evaluated in the Rust core with the GIL released.

Root models (``root_model``):

``"block"`` (default)
    When the root circle lies below the base circle (Z < 42 at 20 deg), the tooth is the
    involute cantilever on the base circle plus a constant-thickness block down to the root
    circle (Wan et al. 2014); otherwise it is clamped where the involute meets the root circle.
``"tian"``
    Tian's original: clamped at the base circle whatever the root radius (about 19 % stiffer
    than ``"block"`` for the paper's gears; for Z >= 42 it integrates the flank below the root
    circle, so it is softer there).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from .crack import Crack, RootModel
from .faults import Fault, fault_from_dict, split_faults
from .geometry import GearPair

if TYPE_CHECKING:
    import matplotlib.axes

    from .._npz import NpzRecord

__all__ = [
    "MeshStiffness",
    "PairStiffness",
    "mesh_stiffness",
    "pair_stiffness",
]

COMPONENTS = (
    "kh",
    "kb_pinion",
    "ks_pinion",
    "ka_pinion",
    "kf_pinion",
    "kb_wheel",
    "ks_wheel",
    "ka_wheel",
    "kf_wheel",
)


def _check_common(pair: object, crack: object, root_model: object,
                  faults: object = ()) -> tuple[Crack | None, tuple[Fault, ...]]:
    """Checks the common arguments; returns the crack (``crack=`` or the one in ``faults``)
    and the other faults, each checked on the pair."""
    if not isinstance(pair, GearPair):
        raise ParameterTypeError(f"pair must be a gearsim.GearPair, got {type(pair).__name__}")
    if crack is not None and not isinstance(crack, Crack):
        raise ParameterTypeError(f"crack must be a gearsim.Crack or None, got {type(crack).__name__}")
    crack, others = split_faults(faults, crack, pair)
    if crack is not None:
        crack.check_tooth(pair)
    v.option("root_model", root_model)
    return crack, others


@dataclass(frozen=True, eq=False)
class PairStiffness:
    """The nine springs of one tooth pair and their series total (N/m) at contact positions.

    Attributes
    ----------
    contact_position : ndarray
        Positions along the line of action, from N1 (m).
    kh : ndarray
        Hertzian contact stiffness (constant along the path).
    kb_pinion, ks_pinion, ka_pinion, kf_pinion, kb_wheel, ks_wheel, ka_wheel, kf_wheel : ndarray
        Bending, shear, axial compressive and fillet-foundation stiffness of each gear.
    total : ndarray
        1 / (1/kh + sum of the other eight compliances).
    cracked : bool
        Whether the pair holds the cracked tooth.
    """

    contact_position: np.ndarray
    kh: np.ndarray
    kb_pinion: np.ndarray
    ks_pinion: np.ndarray
    ka_pinion: np.ndarray
    kf_pinion: np.ndarray
    kb_wheel: np.ndarray
    ks_wheel: np.ndarray
    ka_wheel: np.ndarray
    kf_wheel: np.ndarray
    total: np.ndarray
    cracked: bool = False

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in (*COMPONENTS, "total", "contact_position"):
            raise KeyError(name)
        return getattr(self, name)

    def to_dict(self) -> dict[str, Any]:
        """Every array by name, plus ``cracked``."""
        return {k: getattr(self, k) for k in ("contact_position", *COMPONENTS, "total", "cracked")}

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """Each spring and the total against contact position (log scale)."""
        from ..plot import plot_pair_stiffness

        return plot_pair_stiffness(self, ax=ax)


@dataclass(frozen=True, eq=False)
class MeshStiffness:
    """Time-varying mesh stiffness on a uniform grid of pinion angle.

    Attributes
    ----------
    angle : ndarray, shape (n,)
        Pinion angle (rad) from 0, when tooth 0 of each gear enters contact; endpoint
        excluded, so the record is periodic: one mesh period when healthy, one revolution of
        the cracked gear (its tooth count times the mesh period) when cracked, and with
        faults the period after which they all repeat (:attr:`mesh_periods`).
    total : ndarray, shape (n,)
        Mesh stiffness, the sum over the pairs in contact (N/m).
    per_pair : ndarray, shape (slots, n)
        Stiffness of each pair in contact (N/m): row j is the pair that entered contact j
        mesh periods before the newest one; 0 when out of contact. A pair with a faulty tooth
        has its no-load contact stiffness (docs/faults.md §5): k times the part of the face
        width that touches, exactly 0.0 outside a chipped tooth's window or for a broken
        tooth. A pit's strip does not touch at no load; how it closes under load is the
        business of :func:`~gearsim.static_transmission_error` and :func:`~gearsim.simulate`.
    contact_position : ndarray, shape (slots, n)
        That pair's contact position from N1 (m); 0 where the slot is out of the mesh
        (``pinion_tooth`` -1).
    in_contact : ndarray of bool, shape (slots, n)
        Whether the pair touches at no load: False out of the mesh, and for a faulty pair
        wherever ``per_pair`` is 0 (its position and teeth are still given there).
    pinion_tooth, wheel_tooth : ndarray of int, shape (slots, n)
        Tooth indices of each slot's pair; -1 when out of the mesh.
    pair, crack, root_model, points_per_mesh
        The inputs (``crack``: the one given as ``crack=`` or in ``faults``).
    faults : tuple of Spall, ChippedTooth, BrokenTooth
        The other faults.
    """

    angle: np.ndarray
    total: np.ndarray
    per_pair: np.ndarray
    contact_position: np.ndarray
    in_contact: np.ndarray
    pinion_tooth: np.ndarray
    wheel_tooth: np.ndarray
    pair: GearPair = field(repr=False)
    crack: Crack | None
    root_model: str
    points_per_mesh: int
    faults: tuple[Fault, ...] = ()

    def __repr__(self) -> str:
        # a summary: the arrays hold thousands of points
        faults = f", faults={self.faults!r}" if self.faults else ""
        return (f"MeshStiffness({self.angle.size} points over {self.mesh_periods:g} mesh periods, min {self.min:.4g}, "
                f"mean {self.mean:.4g}, max {self.max:.4g} N/m, crack={self.crack!r}{faults}, "
                f"root_model={self.root_model!r})")

    @property
    def mean(self) -> float:
        """Mean mesh stiffness over the record (N/m)."""
        return float(self.total.mean())

    @property
    def min(self) -> float:
        """Minimum mesh stiffness (N/m)."""
        return float(self.total.min())

    @property
    def max(self) -> float:
        """Maximum mesh stiffness (N/m)."""
        return float(self.total.max())

    @property
    def mesh_periods(self) -> int:
        """Mesh periods the record spans: 1 when healthy, the cracked gear's tooth count when
        cracked; with faults, their gear's tooth count, lcm(Z1, Z2) with faults on both gears,
        and the least common multiple of that and the crack's gear's with a crack."""
        return self.angle.size // self.points_per_mesh

    def tile(self, repeats: int) -> MeshStiffness:
        """The record repeated ``repeats`` times along the angle (it is periodic): the angle
        continues and the tooth indices advance one tooth per mesh period, so a healthy record
        tiled ``pair.pinion.teeth`` times covers a pinion revolution like a cracked one.

        Examples
        --------
        >>> import gearsim
        >>> k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), points_per_mesh=10).tile(25)
        >>> k.mesh_periods, round(float(k.angle[-1] + k.angle[1]), 6)  # one pinion revolution, 2 pi
        (25, 6.283185)
        """
        n = v.integer("repeats", repeats, 1)
        if n * self.angle.size > 10_000_000:
            raise ParameterError(f"repeats = {n} is out of range: at most {10_000_000 // self.angle.size} for a "
                                 f"record of {self.angle.size} points (10 million points in all)")
        periods = self.mesh_periods
        step = periods * 2 * np.pi / self.pair.pinion.teeth  # the record's angle span
        shift = np.repeat(np.arange(n), self.angle.size)

        def teeth(a: np.ndarray, z: int) -> np.ndarray:
            t = np.tile(a, n)
            return np.where(t >= 0, (t + periods * shift) % z, -1)

        return MeshStiffness(
            angle=np.tile(self.angle, n) + step * shift, total=np.tile(self.total, n),
            per_pair=np.tile(self.per_pair, n), contact_position=np.tile(self.contact_position, n),
            in_contact=np.tile(self.in_contact, n), pinion_tooth=teeth(self.pinion_tooth, self.pair.pinion.teeth),
            wheel_tooth=teeth(self.wheel_tooth, self.pair.wheel.teeth), pair=self.pair, crack=self.crack,
            root_model=self.root_model, points_per_mesh=self.points_per_mesh, faults=self.faults)

    def time(self, pinion_rpm: float) -> np.ndarray:
        """The angle grid as time (s) at a constant pinion speed in rev/min."""
        omega = v.positive("pinion_rpm", pinion_rpm, "rev/min") * 2.0 * np.pi / 60.0
        return self.angle / omega

    def to_dict(self) -> dict[str, Any]:
        """Arrays and inputs as plain Python/NumPy objects."""
        return {
            "angle": self.angle,
            "total": self.total,
            "per_pair": self.per_pair,
            "contact_position": self.contact_position,
            "in_contact": self.in_contact,
            "pinion_tooth": self.pinion_tooth,
            "wheel_tooth": self.wheel_tooth,
            "pair": self.pair.to_dict(),
            "crack": None if self.crack is None else self.crack.to_dict(),
            "faults": [f.to_dict() for f in self.faults],
            "root_model": self.root_model,
            "points_per_mesh": self.points_per_mesh,
        }

    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` with every array and the inputs (the format ``gearsim stiffness``
        writes); :func:`gearsim.load` reads it back as a :class:`MeshStiffness`. Returns the
        file written (``.npz`` appended when missing).

        Examples
        --------
        >>> import tempfile, gearsim
        >>> k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), crack=gearsim.Crack(1e-3), points_per_mesh=20)
        >>> back = gearsim.load(k.save(tempfile.mkdtemp() + "/k"))
        >>> back.crack == k.crack, bool((back.per_pair == k.per_pair).all())
        (True, True)
        """
        from .._npz import save_npz

        return save_npz(path, self.to_dict(), kind="mesh_stiffness")

    @classmethod
    def _from_record(cls, rec: NpzRecord) -> MeshStiffness:
        """The inverse of :meth:`save`, from :func:`gearsim._npz.read_npz`'s record."""
        meta, arrays = rec.meta, rec.arrays
        try:
            pair = GearPair.from_dict(meta["pair"])
            crack = None if meta["crack"] is None else Crack(**meta["crack"])
            # files written before the fault library have no "faults"
            faults = tuple(fault_from_dict(f) for f in meta.get("faults", []))
            return cls(pair=pair, crack=crack, root_model=meta["root_model"], points_per_mesh=meta["points_per_mesh"],
                       faults=faults, **{k: arrays[k] for k in _ARRAYS})
        except KeyError as e:
            raise rec.fail(f"it lacks the entry {e.args[0]!r}") from None
        except (TypeError, ValueError) as e:  # a gear or crack the current classes refuse
            raise rec.fail(f"its parameters do not build a MeshStiffness ({e})") from None

    def plot(self, ax: matplotlib.axes.Axes | None = None, **kwargs: Any) -> matplotlib.axes.Axes:
        """Total (and per-pair) stiffness against pinion angle; see :func:`gearsim.plot.plot_mesh_stiffness`."""
        from ..plot import plot_mesh_stiffness

        return plot_mesh_stiffness(self, ax=ax, **kwargs)


_ARRAYS = ("angle", "total", "per_pair", "contact_position", "in_contact", "pinion_tooth", "wheel_tooth")


def mesh_stiffness(
    pair: GearPair,
    *,
    crack: Crack | None = None,
    faults: Sequence[Crack | Fault] = (),
    points_per_mesh: int = 500,
    root_model: RootModel = "block",
) -> MeshStiffness:
    """Time-varying mesh stiffness over one mesh period, or the period of a crack or faults.

    Rigid kinematics: the pinion angle advances the contact point along the line of action
    by r_b1 per radian. A crack lowers only the pair holding the cracked tooth, over its whole
    contact (double, single, double contact), once per revolution of the cracked gear. The
    other faults (docs/faults.md) change only the pairs holding their tooth: a spall takes
    its width out of the contact over its extent, a chip cuts the contact short, a broken
    tooth leaves its pairs at exactly 0.

    Parameters
    ----------
    pair : GearPair
    crack : Crack, optional
        A crack on one tooth of the pinion or of the wheel.
    faults : list or tuple, default ()
        :class:`~gearsim.Spall`, :class:`~gearsim.ChippedTooth`, :class:`~gearsim.BrokenTooth`,
        on any teeth of either gear, and at most one :class:`~gearsim.Crack` (which then
        acts as ``crack=``; not both). The record spans the period after which they all
        repeat: the faulty gear's revolution, the hunting period lcm(Z1, Z2) with faults on
        both gears, or the least common multiple of that and the cracked gear's revolution.
    points_per_mesh : int, default 500
        Grid points per mesh period (2 pi / Z1 of pinion rotation), 2 to 100000, and with
        faults at most 10 million points in the record.
    root_model : {"block", "tian"}
        See the module docstring.

    Returns
    -------
    MeshStiffness

    Raises
    ------
    gearsim.errors.ParameterError
        A fault on a tooth the gear does not have or off the active flank, a chip deeper than
        the active profile, a grid out of range.
    gearsim.errors.ParameterTypeError
        ``faults`` not a list or tuple of gearsim faults.

    Examples
    --------
    >>> import gearsim
    >>> k = gearsim.mesh_stiffness(gearsim.GearPair.paper())
    >>> round(k.mean / 1e8, 2), k.per_pair.shape
    (3.81, (2, 500))
    >>> k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), crack=gearsim.Crack(1e-3), points_per_mesh=100)
    >>> k.angle.shape  # one pinion revolution: 25 mesh periods
    (2500,)
    >>> k = gearsim.mesh_stiffness(gearsim.GearPair.paper(), faults=[gearsim.BrokenTooth(3, gear="wheel")],
    ...                            points_per_mesh=200)
    >>> k.mesh_periods, int((k.total == 0.0).sum())  # a wheel revolution; alone over (2 - eps) p_b
    (30, 73)
    """
    crack, others = _check_common(pair, crack, root_model, faults)
    n = v.integer("points_per_mesh", points_per_mesh, 2)
    if n > 100_000:
        raise ParameterError(f"points_per_mesh = {n} is out of range: 2 <= points_per_mesh <= 100000")
    out = _core.mesh_stiffness(pair.pinion, pair.wheel, n, root_model, crack, list(others))
    return MeshStiffness(pair=pair, crack=crack, root_model=root_model, points_per_mesh=n, faults=others, **out)


def pair_stiffness(
    pair: GearPair,
    contact_position: float | np.ndarray,
    *,
    crack: Crack | None = None,
    root_model: RootModel = "block",
) -> PairStiffness:
    """The nine springs of one tooth pair at positions along the line of action.

    Parameters
    ----------
    pair : GearPair
    contact_position : float or array_like
        Distance from N1, the pinion's base tangency point, along the line of action (m);
        within ``[pair.contact_start, pair.contact_end]``.
    crack : Crack, optional
        When given, the pair holding the cracked tooth (whatever its index).
    root_model : {"block", "tian"}

    Returns
    -------
    PairStiffness
        Arrays of the same shape as ``contact_position`` (N/m); 0-d for a scalar.

    Examples
    --------
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> k = gearsim.pair_stiffness(pair, pair.pitch_point)
    >>> round(float(k.total) / 1e8, 3), round(float(k.kh) / 1e9, 4)
    (2.613, 3.4523)
    """
    _check_common(pair, crack, root_model)
    s = v.finite_array("contact_position", contact_position)
    lo, hi = pair.contact_start, pair.contact_end
    tol = 1e-9 * pair.base_pitch
    outside = (s < lo - tol) | (s > hi + tol)
    if outside.any():
        bad = s[outside][0]
        raise ParameterError(
            f"contact_position = {bad} is out of range: within the path of contact [{lo:.9e}, {hi:.9e}] m from N1"
        )
    flat = np.ascontiguousarray(np.clip(s, lo, hi).ravel())
    out = _core.pair_stiffness(pair.pinion, pair.wheel, flat, root_model, crack)
    shaped = {k: a.reshape(s.shape) for k, a in out.items()}
    return PairStiffness(contact_position=s, cracked=crack is not None, **shaped)
