"""Tooth faults besides the root crack: a spall on a flank, a chipped tip and a broken tooth
(docs/faults.md). Each acts only on the tooth pairs that hold its tooth."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any, ClassVar, Literal

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError

if TYPE_CHECKING:
    from .geometry import GearPair

__all__ = ["Spall", "ChippedTooth", "BrokenTooth", "Fault"]


class _Fault:
    """What the three faults share: the tooth, its gear and the checks on a pair."""

    kind: ClassVar[str]
    tooth: int
    gear: Literal["pinion", "wheel"]

    def _check_types(self, sizes: tuple[str, ...]) -> None:
        for name in sizes:
            object.__setattr__(self, name, v.number(f"{type(self).__name__} {name}", getattr(self, name)))
        object.__setattr__(self, "tooth", v.count("tooth", self.tooth))
        v.string("gear", self.gear)
        v.warn_validity(_core.check_fault(self))

    def check_on(self, pair: GearPair) -> None:
        """Raise :class:`~gearsim.errors.ParameterError` unless the fault fits ``pair``: its
        tooth exists and, for a spall or a chip, it lies on the active flank. Warns
        (:class:`~gearsim.errors.ValidityWarning`) when a size looks like a unit slip."""
        v.warn_validity(_core.check_fault(self, pair.pinion, pair.wheel))

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain values, with ``"fault"``: the class name, so that
        :func:`fault_from_dict` builds it again."""
        out: dict[str, Any] = {"fault": type(self).__name__}
        out.update({f.name: getattr(self, f.name) for f in fields(self)})  # type: ignore[arg-type]
        return out


@dataclass(frozen=True)
class Spall(_Fault):
    """A spall (pit) on the loaded flank of one tooth.

    Over ``[position, position + length]`` along the line of action, the pit takes ``width``
    of the face width out of the contact and its flank lies ``depth`` below the intact one
    (flat-bottomed): the intact strip carries k(s)(1 - width/L) from the pair's no-load
    separation, the pit strip k(s) width/L once the teeth have closed ``depth`` more. A deep
    pit never closes and only narrows the contact (Chaari et al. 2008); a full-width pit
    (``width`` = L) makes the teeth lose contact over it and strike its far edge
    (Luo et al. 2019). Edge contact is not modelled. Both edges are breakpoints of
    :func:`~gearsim.simulate`. On a chipped tooth the pit must lie on the flank the chip
    left; the same pit given twice, or a pit on a broken tooth, is refused (docs/faults.md §4).

    Parameters
    ----------
    position : float
        Start of the pit along the line of action, in m from N1 (the pinion's base-circle
        tangency point): the coordinate of ``MeshStiffness.contact_position``, valid from the
        start to the end of active contact (3.669-13.308 mm for the paper's pair).
    length : float
        Extent along the line of action (m), > 0 and within the path of contact.
    width : float
        Part of the face width the pit takes (m), 0 < width <= face width.
    depth : float
        Depth of the pit normal to the flank (m), 0 < depth <= the module (typically
        10-500 um; above a quarter of the module it warns of a unit slip).
    tooth : int, default 0
        Index of the pitted tooth (teeth are numbered in the order they enter the mesh).
    gear : {"pinion", "wheel"}, default "pinion"

    Examples
    --------
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> pit = gearsim.Spall(7.5e-3, 1e-3, width=10e-3, depth=50e-6, tooth=2)
    >>> pit.check_on(pair)
    >>> pit.to_dict()["fault"]
    'Spall'
    """

    position: float
    length: float
    width: float
    depth: float
    tooth: int = 0
    gear: Literal["pinion", "wheel"] = "pinion"
    kind: ClassVar[str] = "spall"

    def __post_init__(self) -> None:
        self._check_types(("position", "length", "width", "depth"))


@dataclass(frozen=True)
class ChippedTooth(_Fault):
    """A tooth whose tip broke off down to ``height`` below the tip circle.

    The tip radius of that tooth becomes r_a - height, so its pairs' contact ends (pinion)
    or starts (wheel) earlier along the line of action, where that circle meets it. Below the
    chip the tooth is unchanged: the potential-energy cantilever stores no energy above the
    load point, so k(s) is the healthy one wherever the chipped tooth still touches; what is
    lost is the soft end of its contact, which the neighbouring pairs take over. Edge contact
    at the chip is not modelled. One chip per tooth: a second one on it, or a broken tooth
    there, is refused (docs/faults.md §4).

    Parameters
    ----------
    height : float
        Radial depth of the chip from the tip circle (m), > 0 and short of the start of the
        active profile (deeper: use :class:`BrokenTooth`).
    tooth : int, default 0
    gear : {"pinion", "wheel"}, default "pinion"

    Examples
    --------
    >>> import gearsim
    >>> gearsim.ChippedTooth(0.5e-3, tooth=4).check_on(gearsim.GearPair.paper())
    """

    height: float
    tooth: int = 0
    gear: Literal["pinion", "wheel"] = "pinion"
    kind: ClassVar[str] = "chipped_tooth"

    def __post_init__(self) -> None:
        self._check_types(("height",))


@dataclass(frozen=True)
class BrokenTooth(_Fault):
    """A tooth broken off at the root: its pairs never touch, so the mesh stiffness is
    exactly 0 wherever that tooth alone should carry the load, and
    :func:`~gearsim.simulate` goes through the free flight and the impact of the next pair
    with events (``Response.contact_lost``).

    The next pair meets only on its line of action, from the start of active contact: the
    contact of its tip corner before that point, which a real gear makes once the pinion has
    run ahead by more than the tip's clearance, is not modelled. The free flight therefore
    lasts the whole single-contact stretch, and the impact it ends with is an upper bound: on
    a heavily loaded pair the pinion runs ahead by a good part of a base pitch (a 23/61 pair
    at 150 N m: 0.47 mm, mesh force peaks 24 times the static one).
    :func:`~gearsim.simulate` says so in a :class:`~gearsim.errors.ValidityWarning`.

    Refused (:class:`~gearsim.errors.ParameterError`): a second fault on the broken tooth
    (another BrokenTooth, a spall, a chip, the crack), and broken teeth that leave the mesh
    without contact for more than a base pitch: with a contact ratio below 2, two
    consecutive broken teeth of one gear, or a pinion and a wheel tooth whose pairs follow
    each other in the mesh (docs/faults.md §4).

    Parameters
    ----------
    tooth : int, default 0
    gear : {"pinion", "wheel"}, default "pinion"

    Examples
    --------
    >>> import gearsim
    >>> gearsim.BrokenTooth(tooth=24).check_on(gearsim.GearPair.paper())
    """

    tooth: int = 0
    gear: Literal["pinion", "wheel"] = "pinion"
    kind: ClassVar[str] = "broken_tooth"

    def __post_init__(self) -> None:
        self._check_types(())


Fault = Spall | ChippedTooth | BrokenTooth
_CLASSES = {c.__name__: c for c in (Spall, ChippedTooth, BrokenTooth)}


def fault_from_dict(d: dict[str, Any]) -> Spall | ChippedTooth | BrokenTooth:
    """The fault :meth:`to_dict` described.

    Examples
    --------
    >>> import gearsim
    >>> from gearsim.stiffness.faults import fault_from_dict
    >>> fault_from_dict(gearsim.BrokenTooth(3).to_dict())
    BrokenTooth(tooth=3, gear='pinion')
    """
    fields = dict(d)
    name = fields.pop("fault", None)
    if name not in _CLASSES:
        v.choice("fault", name, tuple(_CLASSES))
    return _CLASSES[name](**fields)


def split_faults(faults: Any, crack: Any, pair: GearPair) -> tuple[Any, tuple[Spall | ChippedTooth | BrokenTooth, ...]]:
    """``faults`` (a sequence of :class:`~gearsim.Crack`, :class:`Spall`,
    :class:`ChippedTooth`, :class:`BrokenTooth`) and ``crack`` as the kernels take them: the
    one crack (or None) and the other faults, each checked on ``pair``."""
    from .crack import Crack

    if faults is None:
        faults = ()
    if isinstance(faults, (_Fault, Crack)) or not isinstance(faults, (list, tuple)):
        raise ParameterTypeError(f"faults must be a list or tuple of gearsim faults (Crack, Spall, ChippedTooth, "
                                   f"BrokenTooth), got {type(faults).__name__}")
    cracks = [crack] if crack is not None else []
    others: list[Spall | ChippedTooth | BrokenTooth] = []
    for i, f in enumerate(faults):
        if isinstance(f, Crack):
            cracks.append(f)
        elif isinstance(f, (Spall, ChippedTooth, BrokenTooth)):
            f.check_on(pair)
            others.append(f)
        else:
            raise ParameterTypeError(f"faults[{i}] must be a gearsim.Crack, Spall, ChippedTooth or BrokenTooth, "
                                     f"got {type(f).__name__}")
    if len(cracks) > 1:
        raise ParameterError(f"faults hold {len(cracks)} cracks (crack= included): the crack model takes one "
                             "cracked tooth per run; the other faults combine (docs/faults.md §7)")
    return (cracks[0] if cracks else None), tuple(others)
