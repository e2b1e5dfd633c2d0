"""A straight tooth-root crack, in the limit-line model of Tian (2004) and Wu, Zuo & Parey
(2008), with a second stage beyond the tooth centre line."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from .. import _core
from .. import _validate as v

if TYPE_CHECKING:
    from .geometry import GearPair

__all__ = ["Crack", "CrackGeometry"]

RootModel = Literal["block", "tian"]  # a hint; tests check it against v.OPTIONS
ROOT_MODELS = v.OPTIONS["root_model"]


@dataclass(frozen=True)
class CrackGeometry:
    """A crack resolved on its tooth (all lengths in m).

    Attributes
    ----------
    q1, q2 : float
        Stage-1 depth (root to centre line) and stage-2 depth (beyond the centre line).
    q1_max : float
        Stage-1 depth at which the tip reaches the centre line, h_c / sin(angle).
    h_c : float
        Half thickness of the crack-start section.
    h_q : float
        Signed offset of the crack tip from the centre line (negative in stage 2).
    y_c : float
        Centre-line height of the crack-start section, from the gear centre.
    """

    q1: float
    q2: float
    q1_max: float
    h_c: float
    h_q: float
    y_c: float

    @property
    def stage(self) -> int:
        """1 while the tip has not crossed the centre line, 2 after."""
        return 2 if self.q2 > 0 else 1


@dataclass(frozen=True)
class Crack:
    """A straight crack at the root of one tooth.

    The crack starts at the clamp section of the tooth model (the root circle for
    ``root_model="block"``, the base circle for ``"tian"``) on the loaded (tension) side and
    runs at ``angle`` to the tooth centre line. Stage 1 lasts until the tip reaches the
    centre line (q1 = q1_max = h_c / sin(angle)); the crack then continues as q2, "symmetric to
    q1" (the paper), until q2 = q1_max, where it would cross the whole root.

    Only the bending, shear and axial springs of the cracked tooth change; the Hertzian and
    fillet-foundation springs do not (the classical model the paper uses).

    Stage-2 rule (gearsim's decision; the paper's formula is garbled): the limit line pivots
    about the point where the centre line meets the tip circle, ``x_lim(y) = -q2 sin(angle)
    (r_a - y) / (r_a - y_c)``. It equals the stage-1 line at q2 = 0 (stiffness continuous at
    q1_max), moves towards the uncracked flank at every height as q2 grows (stiffness falls
    monotonically), and leaves a positive ligament in every section until q2 = q1_max. The
    literal parallel line would leave no ligament at the pinion tip beyond q2 = 1.02 mm at
    45 deg, short of the paper's Fig. 4 range (1.6 mm). See ``src/stiffness/crack.rs``.

    Parameters
    ----------
    depth : float
        Crack length along its path (m), from the root (q1 + q2) or, with
        ``measured_from="centre_line"``, from the centre line (q2, with q1 at its maximum).
    angle : float, default 45 deg
        Angle between the crack and the tooth centre line (the paper's beta), in (0, pi/2) rad.
    tooth : int, default 0
        Index of the cracked tooth; teeth are numbered in the order they enter the mesh, and
        tooth 0 of both gears enters at pinion angle 0.
    gear : {"pinion", "wheel"}
        The gear carrying the cracked tooth.
    measured_from : {"root", "centre_line"}, default "root"
        Where ``depth`` starts (see above); :meth:`Crack.stage2` sets "centre_line".

    Examples
    --------
    >>> import gearsim, numpy as np
    >>> pair = gearsim.GearPair.paper()
    >>> crack = gearsim.Crack(1.0e-3, angle=np.deg2rad(45))
    >>> round(crack.q1(pair) * 1e3, 3), crack.q2(pair)
    (1.0, 0.0)
    >>> round(gearsim.Crack.stage2(0.5e-3).q1(pair) * 1e3, 3)  # q1 at its maximum
    2.58
    """

    depth: float
    angle: float = math.radians(45.0)
    tooth: int = 0
    gear: Literal["pinion", "wheel"] = "pinion"
    measured_from: Literal["root", "centre_line"] = field(default="root", kw_only=True)

    def __post_init__(self) -> None:
        # types here, options and ranges in the kernel
        object.__setattr__(self, "depth", v.number("depth", self.depth))
        object.__setattr__(self, "angle", v.number("angle", self.angle))
        object.__setattr__(self, "tooth", v.count("tooth", self.tooth))
        v.string("gear", self.gear)
        v.string("measured_from", self.measured_from)
        _core.check_crack(self)

    @classmethod
    def stage2(
        cls,
        q2: float,
        angle: float = math.radians(45.0),
        tooth: int = 0,
        gear: Literal["pinion", "wheel"] = "pinion",
    ) -> Crack:
        """A crack past the centre line: q1 at its maximum plus ``q2`` (m), the parameter of
        the paper's Fig. 4 (q2 from 0.02 to 1.6 mm).

        Examples
        --------
        >>> import gearsim
        >>> gearsim.Crack.stage2(0.8e-3).measured_from
        'centre_line'
        """
        return cls(q2, angle, tooth, gear, measured_from="centre_line")

    def resolve(self, pair: GearPair, root_model: RootModel = "block") -> CrackGeometry:
        """q1, q2 and the crack-tip offset on ``pair`` (they depend on the tooth's root
        thickness, hence on the gear and the root model)."""
        v.option("root_model", root_model)
        self.check_tooth(pair)
        return CrackGeometry(**_core.crack_geometry(pair.pinion, pair.wheel, root_model, self))

    def q1(self, pair: GearPair, root_model: RootModel = "block") -> float:
        """Stage-1 depth on ``pair`` (m)."""
        return self.resolve(pair, root_model).q1

    def q2(self, pair: GearPair, root_model: RootModel = "block") -> float:
        """Stage-2 depth on ``pair`` (m); 0 while in stage 1."""
        return self.resolve(pair, root_model).q2

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain values; ``Crack(**d)`` builds it again."""
        return {"depth": self.depth, "angle": self.angle, "tooth": self.tooth, "gear": self.gear,
                "measured_from": self.measured_from}

    def check_tooth(self, pair: GearPair) -> None:
        """Raise :class:`~gearsim.errors.ParameterError` unless the tooth exists on its gear."""
        _core.check_crack(self, pair.pinion, pair.wheel)
