"""The 8-DOF gear-pair system: every parameter of the dynamic model, SI units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np

from .. import _core
from .. import _validate as v
from ..stiffness.crack import Crack
from ..errors import ParameterError, ParameterTypeError
from ..stiffness.geometry import GearPair
from .curve import PairStiffnessCurve
from .masses import MASS_FIELDS, STEEL_DENSITY, check_density, resolve_masses

__all__ = ["System"]

#: Default of the mass and inertia fields: derived from the pair (see :mod:`.masses`).
_DERIVED: Any = None
_SOURCES = ("given", "paper", "derived")
#: The fields that are sequences of triples, with the name and unit of each element.
_TRIPLES = {"transmission_error": ("amplitude_m", "harmonic", "phase_rad"),
            "torque_fluctuation": ("amplitude_Nm", "frequency_Hz", "phase_rad")}

#: The string options of System, {field: valid names}, from the kernel's enums.
_CHOICES = {name: v.OPTIONS[name] for name in
            ("mesh_damping", "friction_split", "deadzone_on", "radius", "load", "tvms", "root_model")}


def _with_pinion_rpm(pinion_rpm: Any, changes: dict[str, Any]) -> dict[str, Any]:
    """``changes`` with ``pinion_rpm`` (rev/min) turned into ``pinion_speed`` (rad/s): the one
    place the rule lives, for :meth:`System.paper`, the TOML readers and the sweep cases, so
    that a bad value is reported the same way, under the name the user wrote."""
    if pinion_rpm is None:
        return changes
    if "pinion_speed" in changes:
        raise ParameterError(f"pinion_rpm = {pinion_rpm!r} and pinion_speed = {changes['pinion_speed']!r} "
                             f"are both given: give one (rev/min or rad/s)")
    return {**changes, "pinion_speed": v.positive("pinion_rpm", pinion_rpm, "rev/min") * 2.0 * math.pi / 60.0}


@dataclass(frozen=True)
class System:
    """Every parameter of the 8-DOF model (motor; pinion x, y, theta; wheel x, y, theta; load).

    Defaults are the paper's Tables 1-2 as corrected in docs/dynamics.md §11; each is marked
    paper (as printed), corrected (printed value garbled or swapped) or assumed (not in the
    paper).

    Parameters
    ----------
    pair : GearPair
        The gears; default :meth:`GearPair.paper` (paper, bore radius assumed).
    pinion_mass, wheel_mass : float, optional
        Gear masses (kg). Not given (None, the default): for the paper's pair in steel the paper's 0.3083 / 0.4439
        kg (corrected: its Table 2 swaps them; solid steel discs of the pitch radius, 20 mm
        wide); for any other pair or density **derived from the geometry**: each gear a disc
        of its pitch radius r with its bore r_b, m = density pi (r^2 - r_b^2) b
        (:func:`gearsim.dynamics.masses.gear_body`). For the paper's pair that rule gives
        0.2589 / 0.3946 kg, 16 % / 11 % below the paper's, whose discs have no bore.
    pinion_inertia, wheel_inertia : float, optional
        Polar moments of inertia (kg m^2). Not given (None): the paper's 0.963e-4 / 1.998e-4 kg m^2
        (corrected: 1/2 m r^2 of those discs; the paper prints 0.96e-4 and 2e-3) for its pair
        in steel, otherwise derived, J = m (r^2 + r_b^2) / 2 (0.9387e-4 / 1.9729e-4 kg m^2
        for the paper's pair, 2.5 % / 1.3 % below the paper's). A given mass does not change
        the derived inertia: give both to scale a gear.
    density : float
        Density of both gear bodies (kg/m^3), 7850 (steel); only used for derived masses and
        inertias. Must be > 0; outside 800-23000 kg/m^3 (a density in g/cm^3?) a
        :class:`~gearsim.errors.ValidityWarning`.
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
    transmission_error : sequence of (amplitude, harmonic, phase), default ()
        An imposed transmission error e = sum a sin(k Z1 Theta + phi) (Kahraman and Singh
        1990): amplitude a in m along the line of action (e > 0 is a gap), harmonic k > 0 of
        the mesh frequency, phase phi in rad, with Theta the nominal pinion angle (pinion
        tooth 0 enters contact at Theta = 0, t = 0). It acts on every tooth pair as u - e, so
        the teeth can separate; at constant speed it is sum a sin(2 pi k f_mesh t + phi).
    torque_fluctuation : sequence of (amplitude, frequency, phase), default ()
        A fluctuating motor torque T_m(t) = motor_torque + sum A sin(2 pi f t + phi): amplitude
        A >= 0 in N m, frequency f > 0 in Hz, phase phi in rad, t in s from the start of the
        run (motor torque ripple, a firing engine). The load torque stays constant (the
        ``"balanced"`` load does not follow the fluctuation). The default start adds the
        rigid-body motion of the drive line that keeps it on the nominal rotation on average
        (docs/dynamics.md §17); an ``initial_state`` given to :func:`gearsim.simulate` is used as
        given.

    Attributes
    ----------
    mass_source : str
        Where the masses and inertias come from, shown in the repr: ``"paper"``,
        ``"derived"``, ``"given"``, or per field when they differ (``"pinion_mass given;
        wheel_mass, pinion_inertia, wheel_inertia derived"``); :attr:`mass_sources` per field.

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

    - ``friction_coefficient`` above 0.3 (dry steel on steel; lubricated teeth run at
      0.02-0.1): the friction moments can make the response grow without bound;
    - ``torque_fluctuation`` amplitudes adding up to more than ``motor_torque`` (the drive
      torque reverses: a unit slip, or a reversing drive that makes the teeth separate), or a
      frequency above 10 times the mesh frequency (a frequency in rad/s or rev/min?).

    The bounds live in the kernel (``src/dynamics/params.rs``, ``PLAUSIBLE``).

    Examples
    --------
    >>> import gearsim
    >>> s = gearsim.System.paper()
    >>> s.pinion_rpm, s.mesh_frequency, s.pinion_mass, s.mass_source
    (2400.0, 1000.0, 0.3083, 'paper')
    >>> s.replace(friction_coefficient=0.06).friction_coefficient
    0.06
    >>> g = dict(module=3e-3, face_width=25e-3)
    >>> pair = gearsim.GearPair(gearsim.Gear(20, bore_radius=10e-3, **g), gearsim.Gear(40, bore_radius=20e-3, **g))
    >>> own = gearsim.System.paper(pair=pair, pinion_rpm=3000)
    >>> round(own.pinion_mass, 4), round(own.wheel_mass, 4), own.mass_source
    (0.4932, 1.9729, 'derived')
    >>> own.replace(wheel_mass=2.0).mass_source
    'wheel_mass given; pinion_mass, pinion_inertia, wheel_inertia derived'
    >>> ripple = s.replace(torque_fluctuation=[(2.0, 40.0, 0.0)])  # 2 N m at 40 Hz
    >>> ripple.torque_fluctuation
    ((2.0, 40.0, 0.0),)
    """

    pair: GearPair = field(default_factory=GearPair.paper)
    pinion_mass: float = _DERIVED
    wheel_mass: float = _DERIVED
    pinion_inertia: float = _DERIVED
    wheel_inertia: float = _DERIVED
    density: float = STEEL_DENSITY
    mass_source: str = field(init=False, compare=False)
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
    transmission_error: tuple[tuple[float, float, float], ...] = ()
    torque_fluctuation: tuple[tuple[float, float, float], ...] = ()
    _mass_sources: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # types here; options, ranges and the implausible values in the kernel
        if not isinstance(self.pair, GearPair):
            raise ParameterTypeError(f"pair must be a gearsim.GearPair, got {type(self.pair).__name__}")
        object.__setattr__(self, "density", check_density(self.density))
        masses, sources = resolve_masses(self.pair, self.density, {n: getattr(self, n) for n in MASS_FIELDS})
        for name, value in masses.items():
            object.__setattr__(self, name, value)
        self._set_mass_sources(sources)
        for f in fields(self):
            if f.name in _CHOICES:
                v.string(f.name, getattr(self, f.name))
            elif f.name not in ("pair", "contact_gated_damping", "density", "mass_source", "_mass_sources",
                                *_TRIPLES):
                object.__setattr__(self, f.name, v.number(f.name, getattr(self, f.name)))
        for name, labels in _TRIPLES.items():
            object.__setattr__(self, name, _triples(name, getattr(self, name), labels))
        if not isinstance(self.contact_gated_damping, bool):
            raise ParameterTypeError(f"contact_gated_damping must be a bool, got {self.contact_gated_damping!r}")
        v.warn_validity(_core.check_system(self, self.pair.pinion, self.pair.wheel))

    def _set_mass_sources(self, sources: dict[str, str]) -> None:
        object.__setattr__(self, "_mass_sources", tuple(sources[n] for n in MASS_FIELDS))
        kinds = [k for k in _SOURCES if k in sources.values()]
        summary = "; ".join(
            f"{', '.join(n for n in MASS_FIELDS if sources[n] == kind)} {kind}" for kind in kinds
        ) if len(kinds) > 1 else kinds[0]
        object.__setattr__(self, "mass_source", summary)

    @property
    def mass_sources(self) -> dict[str, str]:
        """Source of each mass and inertia: ``"given"``, ``"paper"`` or ``"derived"``."""
        return dict(zip(MASS_FIELDS, self._mass_sources))

    @classmethod
    def paper(cls, *, pinion_rpm: float | None = None, **changes: Any) -> System:
        """The paper's system (Tables 1-2, corrected), with any field changed by keyword.

        Parameters
        ----------
        pinion_rpm : float, optional
            Pinion speed in rev/min (2400 by default); or give ``pinion_speed`` in rad/s,
            not both.
        **changes
            Any field of :class:`System` (``pair``, ``pinion_speed``, ``motor_torque``, ...).
            A ``pair`` other than the paper's gets derived masses and inertias.

        Examples
        --------
        >>> import gearsim
        >>> gearsim.System.paper(pinion_rpm=3000).mesh_frequency
        1250.0
        >>> round(gearsim.System.paper(pinion_speed=100.0).pinion_rpm, 3)
        954.93
        """
        return cls(**_with_pinion_rpm(pinion_rpm, changes))

    def replace(self, *, pinion_rpm: float | None = None, **changes: Any) -> System:
        """A copy with some fields changed (``dataclasses.replace``).

        Masses and inertias that were not given are derived again from the new pair and
        density (use this rather than ``dataclasses.replace``, which would pass them on as
        given).

        Parameters
        ----------
        pinion_rpm : float, optional
            The new pinion speed in rev/min, as for :meth:`paper`; or give ``pinion_speed``
            in rad/s, not both.
        **changes
            Any field of :class:`System`.

        Examples
        --------
        >>> import gearsim
        >>> g = dict(module=3e-3, face_width=25e-3)
        >>> pair = gearsim.GearPair(gearsim.Gear(20, bore_radius=10e-3, **g), gearsim.Gear(40, bore_radius=20e-3, **g))
        >>> s = gearsim.System.paper().replace(pair=pair)
        >>> round(s.pinion_mass, 4), s.mass_source
        (0.4932, 'derived')
        >>> s.replace(pinion_rpm=3000).mesh_frequency
        1000.0
        """
        changes = _with_pinion_rpm(pinion_rpm, changes)
        for name, source in self.mass_sources.items():
            if source != "given":
                changes.setdefault(name, None)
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
        """Every parameter as plain Python values (the gear pair as nested dicts), and the
        source of each mass and inertia as ``mass_sources``."""
        out: dict[str, Any] = {}
        for f in fields(self):
            if f.init:
                value = getattr(self, f.name)
                out[f.name] = value.to_dict() if isinstance(value, GearPair) else value
        for name in _TRIPLES:
            out[name] = [list(h) for h in getattr(self, name)]
        out["mass_sources"] = self.mass_sources
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> System:
        """Inverse of :meth:`to_dict`: the stored masses and inertias as they are, with their
        sources (a dict without ``mass_sources`` gives them as given)."""
        d = dict(d)
        pair = d.pop("pair")
        sources = d.pop("mass_sources", None)
        d.pop("mass_source", None)
        system = cls(GearPair.from_dict(pair), **d)
        if sources is not None:
            if not isinstance(sources, dict) or set(sources) != set(MASS_FIELDS) or not all(
                    s in _SOURCES for s in sources.values()):
                raise ParameterError(f"mass_sources = {sources!r} is out of range: a dict of {', '.join(MASS_FIELDS)} "
                                     f"to one of {', '.join(_SOURCES)}")
            system._set_mass_sources(sources)
        return system

    def pair_stiffness_curve(self, crack: Crack | None = None) -> PairStiffnessCurve:
        """The single-pair stiffness k(s) the dynamics interpolates (healthy, or the pair
        holding ``crack``), as a callable of the contact position s (m from N1)."""
        if crack is not None and not isinstance(crack, Crack):
            raise ParameterTypeError(f"crack must be a gearsim.Crack or None, got {type(crack).__name__}")
        if crack is not None:
            crack.check_tooth(self.pair)
        pieces = _core.pair_stiffness_curve(self.pair.pinion, self.pair.wheel, self, crack)
        return PairStiffnessCurve(tuple((lo, hi, np.asarray(c)) for lo, hi, c in pieces))


def _triples(name: str, value: Any, labels: tuple[str, str, str]) -> tuple[tuple[float, float, float], ...]:
    """A ``transmission_error`` or ``torque_fluctuation`` value as a tuple of float triples
    (types only: the kernel checks the ranges)."""
    what = f"({', '.join(labels)})"
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError
        items = list(value)
    except TypeError:
        raise ParameterTypeError(f"{name} must be a sequence of {what} triples, got {type(value).__name__}") from None
    out = []
    for i, h in enumerate(items):
        try:
            x = tuple(h)
        except TypeError:
            x = ()
        if isinstance(h, (str, bytes)) or len(x) != 3:
            raise ParameterTypeError(f"{name}[{i}] must be an {what} triple, got {h!r}") from None
        a, b, c = (v.number(f"{name}[{i}] {label.rsplit('_', 1)[0]}", e) for label, e in zip(labels, x))
        out.append((a, b, c))
    return tuple(out)
