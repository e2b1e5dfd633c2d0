"""The 8-DOF gear-pair system: every parameter of the dynamic model, SI units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np

from .. import _core
from .. import _validate as v
from ..stiffness.crack import Crack
from ..errors import ParameterTypeError
from ..stiffness.geometry import GearPair
from .curve import PairStiffnessCurve

__all__ = ["System"]

#: The string options of System, {field: valid names}, from the kernel's enums.
_CHOICES = {name: v.OPTIONS[name] for name in
            ("mesh_damping", "friction_split", "deadzone_on", "radius", "load", "tvms", "root_model")}


@dataclass(frozen=True)
class System:
    """Every parameter of the 8-DOF model (motor; pinion x, y, theta; wheel x, y, theta; load).

    Defaults are the paper's Tables 1-2 with the corrections of the dynamics specification;
    each is marked paper (as printed), corrected (printed value garbled or swapped) or
    assumed (not in the paper).

    Parameters
    ----------
    pair : GearPair
        The gears; default :meth:`GearPair.paper` (paper, bore radius assumed).
    pinion_mass, wheel_mass : float
        0.3083 / 0.4439 kg (corrected: the paper's Table 2 swaps them; steel discs of the pitch
        radius, 20 mm wide).
    pinion_inertia, wheel_inertia : float
        0.963e-4 / 1.998e-4 kg m^2 (corrected: 1/2 m r^2 of those discs; the paper prints
        0.96e-4 and 2e-3).
    motor_inertia, load_inertia : float
        0.0043 / 0.0045 kg m^2 (assumed: Chaari et al. 2012; not in the paper).
    bearing_stiffness, bearing_damping : float
        6.56e8 N/m and 1.8e3 N s/m for all four bearing directions (paper).
    motor_coupling_stiffness, load_coupling_stiffness : float
        4.4e4 N m/rad (paper).
    motor_coupling_damping, load_coupling_damping : float
        5 N m s/rad (assumed reading of the garbled "5 and 105"; 5e5 is the stiff reading).
    motor_torque : float
        20 N m (assumed; not in the paper).
    pinion_speed : float
        Nominal pinion speed, 2400 rpm = 251.327 rad/s (paper). Use ``System.paper(pinion_rpm=...)``
        or :attr:`pinion_rpm` for rev/min.
    mesh_damping : {"proportional", "constant", "sqrt"}
        C = c_m K(t) / K_mean (default), C = c_m, or C = 2 zeta sqrt(K(t) m_e), with
        c_m = 2 zeta sqrt(K_mean m_e) and the torsional equivalent mass m_e.
    mesh_damping_ratio : float
        zeta = 0.07 (assumed, the literature's usual value).
    friction_coefficient : float
        Sliding friction mu, 0 by default (the paper varies it; 0.06 in its friction runs).
    friction_split : {"stiffness", "equal", "single"}
        Load share of each pair in contact for friction: k_i/K (default), equal, or all on the
        newest pair.
    backlash : float
        Half gap b of the dead zone (m), 0 by default (assumed; the paper does not give it).
    contact_gated_damping : bool
        Switch the mesh damping off while the teeth are separated (default True).
    deadzone_on : {"full", "torsional"}
        Dead zone on the full mesh deflection (default) or, as the paper prints it, on the
        torsional part only.
    radius : {"base", "pitch"}
        Lever radius of the mesh force: base radii (default, correct for a force along the line
        of action) or pitch radii (the paper's printed form).
    load : {"balanced", "viscous"}
        Constant load torque (T_m - Delta T_f) Z2/Z1 that removes the mean friction loss so the
        speed does not drift (default), or a viscous load T_l0 (1 + phi_l'/Omega_g).
    tvms : {"potential_energy", "rectangular", "constant"}
        Pair stiffness from the potential-energy engine (default); constant per pair (the
        square-wave test model: K jumps between one and two pairs); or a constant mesh
        stiffness equal to the healthy potential-energy mean (the linear time-invariant
        reference model).
    rectangular_pair_stiffness : float
        Pair stiffness of the rectangular model, 2.3e8 N/m.
    root_model : {"block", "tian"}
        Root model of the potential-energy TVMS (see :mod:`gearsim.stiffness`).

    Notes
    -----
    The kernel checks every option and range when the system is built
    (:class:`~gearsim.errors.ParameterError` naming the parameter, the value and the range or
    the valid choices; ``_CHOICES`` holds the kernel's names). Values that are valid but
    implausible, most likely a unit slip, raise a :class:`~gearsim.errors.ValidityWarning`
    at the line that builds the system, naming the value and the likely fix:

    - ``backlash`` above one module (real backlash is a few hundredths of a module: 0.05 is
      50 mm, not 50 um);
    - ``pinion_speed`` that runs the pitch line faster than 200 m/s (the fastest turbine
      gears; ``pinion_speed`` is in rad/s, ``System.paper(pinion_rpm=...)`` takes rev/min);
    - ``motor_torque`` that loads the teeth with more than 1e7 N/m of face width (5 times
      what hardened steel carries: a torque in N mm).

    The bounds live in the kernel (``src/dynamics/params.rs``, ``PLAUSIBLE``).

    Examples
    --------
    >>> import gearsim
    >>> s = gearsim.System.paper()
    >>> s.pinion_rpm, s.mesh_frequency
    (2400.0, 1000.0)
    >>> s.replace(friction_coefficient=0.06).friction_coefficient
    0.06
    """

    pair: GearPair = field(default_factory=GearPair.paper)
    pinion_mass: float = 0.3083
    wheel_mass: float = 0.4439
    pinion_inertia: float = 0.963e-4
    wheel_inertia: float = 1.998e-4
    motor_inertia: float = 0.0043
    load_inertia: float = 0.0045
    bearing_stiffness: float = 6.56e8
    bearing_damping: float = 1.8e3
    motor_coupling_stiffness: float = 4.4e4
    load_coupling_stiffness: float = 4.4e4
    motor_coupling_damping: float = 5.0
    load_coupling_damping: float = 5.0
    motor_torque: float = 20.0
    pinion_speed: float = 2400.0 * 2.0 * math.pi / 60.0
    mesh_damping: Literal["proportional", "constant", "sqrt"] = "proportional"
    mesh_damping_ratio: float = 0.07
    friction_coefficient: float = 0.0
    friction_split: Literal["stiffness", "equal", "single"] = "stiffness"
    backlash: float = 0.0
    contact_gated_damping: bool = True
    deadzone_on: Literal["full", "torsional"] = "full"
    radius: Literal["base", "pitch"] = "base"
    load: Literal["balanced", "viscous"] = "balanced"
    tvms: Literal["potential_energy", "rectangular", "constant"] = "potential_energy"
    rectangular_pair_stiffness: float = 2.3e8
    root_model: Literal["block", "tian"] = "block"

    def __post_init__(self) -> None:
        # types here; options, ranges and the implausible values in the kernel
        if not isinstance(self.pair, GearPair):
            raise ParameterTypeError(f"pair must be a gearsim.GearPair, got {type(self.pair).__name__}")
        for f in fields(self):
            if f.name in _CHOICES:
                v.string(f.name, getattr(self, f.name))
            elif f.name not in ("pair", "contact_gated_damping"):
                object.__setattr__(self, f.name, v.number(f.name, getattr(self, f.name)))
        if not isinstance(self.contact_gated_damping, bool):
            raise ParameterTypeError(f"contact_gated_damping must be a bool, got {self.contact_gated_damping!r}")
        v.warn_validity(_core.check_system(self, self.pair.pinion, self.pair.wheel))

    @classmethod
    def paper(cls, *, pinion_rpm: float = 2400.0, **changes: Any) -> System:
        """The paper's system (Tables 1-2, corrected), at ``pinion_rpm`` rev/min, with any
        field changed by keyword."""
        rpm = v.positive("pinion_rpm", pinion_rpm, "rev/min")
        return cls(pinion_speed=rpm * 2.0 * math.pi / 60.0, **changes)

    def replace(self, **changes: Any) -> System:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)

    @property
    def pinion_rpm(self) -> float:
        """Nominal pinion speed in rev/min."""
        return self.pinion_speed * 60.0 / (2.0 * math.pi)

    @property
    def mesh_frequency(self) -> float:
        """Tooth-mesh frequency (Hz)."""
        return self.pair.mesh_frequency(self.pinion_rpm)

    @property
    def pinion_rotation_frequency(self) -> float:
        """Pinion shaft frequency (Hz)."""
        return self.pinion_speed / (2.0 * math.pi)

    @property
    def wheel_rotation_frequency(self) -> float:
        """Wheel shaft frequency (Hz)."""
        return self.pinion_rotation_frequency * self.pair.pinion.teeth / self.pair.wheel.teeth

    def to_dict(self) -> dict[str, Any]:
        """Every parameter as plain Python values (the gear pair as nested dicts)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = value.to_dict() if isinstance(value, GearPair) else value
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> System:
        """Inverse of :meth:`to_dict`."""
        from ..stiffness.geometry import Gear

        d = dict(d)
        pair = d.pop("pair")
        return cls(GearPair(Gear(**pair["pinion"]), Gear(**pair["wheel"])), **d)

    def pair_stiffness_curve(self, crack: Crack | None = None) -> PairStiffnessCurve:
        """The single-pair stiffness k(s) the dynamics interpolates (healthy, or the pair
        holding ``crack``), as a callable of the contact position s (m from N1)."""
        if crack is not None and not isinstance(crack, Crack):
            raise ParameterTypeError(f"crack must be a gearsim.Crack or None, got {type(crack).__name__}")
        if crack is not None:
            crack.check_tooth(self.pair)
        pieces = _core.pair_stiffness_curve(self.pair.pinion, self.pair.wheel, self, crack)
        return PairStiffnessCurve(tuple((lo, hi, np.asarray(c)) for lo, hi, c in pieces))
