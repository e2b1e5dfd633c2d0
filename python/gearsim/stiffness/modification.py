"""Tip and root relief of a spur gear's teeth (docs/real_gears.md §3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from .. import _core
from .. import _validate as v

if TYPE_CHECKING:
    from .geometry import GearPair

__all__ = ["ToothModification"]

ReliefShape = Literal["linear", "parabolic"]  # a hint; the kernel's names are v.OPTIONS["shape"]


@dataclass(frozen=True)
class ToothModification:
    """Tip and root relief of one gear's teeth, the same on every tooth.

    A relief removes material from the involute, so the pair it belongs to stands open by
    that amount along the line of action until the load closes it. The tip relief of this
    gear grows from 0 at ``tip_relief_length`` before its tip to ``tip_relief`` at the tip;
    the root relief from 0 at ``root_relief_length`` past the start of active profile to
    ``root_relief`` there. Between, the amount grows as (x / L)^n, n = 1 (``"linear"``) or 2
    (``"parabolic"``), with x the distance along the line of action from the start of the
    relief (Harris 1958). Attach it with ``Gear(..., modification=...)``.

    Parameters
    ----------
    tip_relief : float, default 0
        Amount C_a at the tip (m, along the profile normal, i.e. the line of action).
    tip_relief_length : float, default 0
        Length L_a of the contact path it covers (m, along the line of action, not a
        radius or a roll angle). Tip plus root length at most the path of contact g_alpha.
    root_relief, root_relief_length : float, default 0
        The same at the start of the active profile (m).
    shape : {"linear", "parabolic"}
        How the relief grows.

    Notes
    -----
    The kernel checks the ranges (amounts and lengths finite and >= 0, a length for every
    amount; against the gear pair, lengths within the path of contact) and warns about an
    amount above 5 % of the module, most likely mm given for m. "Long" relief covers
    (eps - 1) p_b, from the highest point of single contact to the tip; "short" half of it
    (:meth:`long`, :meth:`short`).

    Examples
    --------
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> m = gearsim.ToothModification.long(pair, 3e-6)
    >>> round(m.tip_relief_length * 1e3, 4)
    3.7349
    >>> g = gearsim.Gear(25, module=2e-3, face_width=0.02, bore_radius=0.01, modification=m)
    >>> g.modification.shape
    'linear'
    """

    tip_relief: float = 0.0
    tip_relief_length: float = 0.0
    root_relief: float = 0.0
    root_relief_length: float = 0.0
    shape: ReliefShape = "linear"

    def __post_init__(self) -> None:
        for name in ("tip_relief", "tip_relief_length", "root_relief", "root_relief_length"):
            object.__setattr__(self, name, v.number(name, getattr(self, name)))
        v.string("shape", self.shape)
        _core.check_modification(self)

    @classmethod
    def long(cls, pair: GearPair, tip_relief: float, shape: ReliefShape = "linear") -> ToothModification:
        """Tip relief over (eps - 1) p_b of ``pair``'s path: it starts at the highest point of
        single-tooth contact (pinion) or ends at the lowest (wheel), so the single-contact
        zone is untouched."""
        return cls(tip_relief=tip_relief, tip_relief_length=(pair.contact_ratio - 1.0) * pair.base_pitch, shape=shape)

    @classmethod
    def short(cls, pair: GearPair, tip_relief: float, shape: ReliefShape = "linear") -> ToothModification:
        """Tip relief over half of (eps - 1) p_b of ``pair``'s path."""
        return cls(tip_relief=tip_relief, tip_relief_length=0.5 * (pair.contact_ratio - 1.0) * pair.base_pitch,
                   shape=shape)

    @property
    def is_none(self) -> bool:
        """True when no relief is applied."""
        return self.tip_relief == 0.0 and self.root_relief == 0.0

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (m)."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}
