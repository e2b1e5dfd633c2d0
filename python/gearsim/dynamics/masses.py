"""Masses and polar moments of inertia of the two gear bodies, from the gear geometry.

:class:`gearsim.System` calls :func:`resolve_masses` for the masses and inertias it is not
given. The rule (docs/dynamics.md §11):

- the paper's pair (:meth:`GearPair.paper`) in steel (``density`` = 7850 kg/m^3) keeps the
  paper's Table 2 values, 0.3083 / 0.4439 kg and 0.963e-4 / 1.998e-4 kg m^2 (un-swapped);
- any other pair, or another density, gets each gear as a disc of its **pitch radius** r,
  face width b and bore radius r_b: m = rho pi (r^2 - r_b^2) b, J = m (r^2 + r_b^2) / 2.

Why the pitch radius: the paper's values are exactly solid discs of the pitch radius
(7850 kg/m^3, 20 mm wide, no bore: 0.30827 / 0.44391 kg, 0.9633e-4 / 1.9976e-4 kg m^2), so
the derived rule follows the paper's convention and adds only the bore. The teeth fill about
half of the annulus between the root and tip circles; a disc of the equivalent radius
sqrt((r_f^2 + r_a^2) / 2) (24.85 mm for the paper's pinion against r = 25 mm) would be 1.4 %
lighter, well inside the uncertainty of the hub and web shape, which the model does not know.

For the paper's pair the derived values (with its assumed 10 mm bores) are 0.2589 / 0.3946 kg
and 0.9387e-4 / 1.9729e-4 kg m^2: the masses 16.0 % / 11.1 % and the inertias 2.5 % / 1.3 %
below the paper's.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache
from typing import Any

from .. import _validate as v
from ..errors import ParameterTypeError
from ..stiffness.geometry import Gear, GearPair

__all__ = ["STEEL_DENSITY", "PLAUSIBLE_DENSITY", "PAPER_MASSES", "MASS_FIELDS", "check_density", "gear_body", "resolve_masses"]

#: Density of steel (kg/m^3), the default of :class:`gearsim.System`.
STEEL_DENSITY = 7850.0
#: Densities (kg/m^3) outside which :class:`gearsim.System` warns: from polymer gears
#: (polyethylene about 950, nylon 1140) to tungsten alloys (19300) with a margin.
PLAUSIBLE_DENSITY = (800.0, 23000.0)
#: The paper's Table 2 values, un-swapped (docs/dynamics.md §11): kg and kg m^2.
PAPER_MASSES = {"pinion_mass": 0.3083, "wheel_mass": 0.4439, "pinion_inertia": 0.963e-4, "wheel_inertia": 1.998e-4}
#: The fields :func:`resolve_masses` fills in, in this order.
MASS_FIELDS = tuple(PAPER_MASSES)


@cache
def _paper_pair() -> GearPair:
    return GearPair.paper()


def check_density(density: object) -> float:
    """``density`` (kg/m^3) as float: :class:`~gearsim.errors.ParameterError` unless finite
    and > 0, a :class:`~gearsim.errors.ValidityWarning` outside :data:`PLAUSIBLE_DENSITY`.

    Examples
    --------
    >>> from gearsim.dynamics.masses import check_density
    >>> check_density(7850)
    7850.0
    """
    rho = v.positive("density", density, "kg/m^3")
    lo, hi = PLAUSIBLE_DENSITY
    if not lo <= rho <= hi:
        hint = f"; a density in g/cm^3? {rho:g} g/cm^3 = {rho * 1e3:g} kg/m^3" if rho < lo else ""
        v.warn_validity([f"density = {rho:g} kg/m^3 is implausible for a gear: expected {lo:g} to {hi:g} kg/m^3 "
                         f"(steel 7850){hint}"])
    return rho


def gear_body(gear: Gear, density: float = STEEL_DENSITY) -> tuple[float, float]:
    """Mass (kg) and polar moment of inertia (kg m^2) of ``gear`` as a disc of its pitch radius
    r with its bore r_b and face width b: m = rho pi (r^2 - r_b^2) b, J = m (r^2 + r_b^2) / 2.

    Parameters
    ----------
    gear : Gear
    density : float
        rho (kg/m^3), 7850 (steel) by default.

    Examples
    --------
    >>> import gearsim
    >>> from gearsim.dynamics.masses import gear_body
    >>> m, j = gear_body(gearsim.Gear(20, module=3e-3, face_width=25e-3, bore_radius=10e-3))
    >>> round(m, 4), round(j * 1e4, 4)
    (0.4932, 2.4662)
    """
    if not isinstance(gear, Gear):
        raise ParameterTypeError(f"gear must be a gearsim.Gear, got {type(gear).__name__}")
    return _disc(gear, check_density(density))


def _disc(gear: Gear, rho: float) -> tuple[float, float]:
    r, rb, b = gear.pitch_radius, gear.bore_radius, gear.face_width
    mass = rho * math.pi * (r * r - rb * rb) * b
    return mass, mass * (r * r + rb * rb) / 2.0


def _blanks(pair: GearPair) -> GearPair:
    """The pair without tooth modifications or deviations: micrometres of relief or error do
    not change a gear's mass, so the paper's pair with relief keeps the paper's masses."""
    if all(g.modification is None and g.errors is None for g in (pair.pinion, pair.wheel)):
        return pair
    return GearPair(replace(pair.pinion, modification=None, errors=None), replace(pair.wheel, modification=None, errors=None))


def resolve_masses(pair: GearPair, density: float, given: dict[str, Any]) -> tuple[dict[str, Any], dict[str, str]]:
    """The four values of :data:`MASS_FIELDS` and where each comes from.

    ``given`` maps each field to its value or None (not given). Returns the values (the given
    ones unchanged, for :class:`System` to validate) and their sources, each ``"given"``,
    ``"paper"`` (the paper's pair in steel: :data:`PAPER_MASSES`) or ``"derived"``
    (:func:`gear_body` of each gear). ``density`` (kg/m^3) must be > 0; its plausibility is
    :func:`check_density`'s.

    Examples
    --------
    >>> import gearsim
    >>> from gearsim.dynamics.masses import resolve_masses
    >>> values, sources = resolve_masses(gearsim.GearPair.paper(), 7850.0, {"pinion_mass": 0.5})
    >>> values["pinion_mass"], values["wheel_mass"], sources["pinion_mass"], sources["wheel_mass"]
    (0.5, 0.4439, 'given', 'paper')
    """
    rho = v.positive("density", density, "kg/m^3")  # System has warned for it (check_density)
    missing = [name for name in MASS_FIELDS if given.get(name) is None]
    values = {name: given.get(name) for name in MASS_FIELDS}
    sources = dict.fromkeys(MASS_FIELDS, "given")
    if not missing:
        return values, sources
    if rho == STEEL_DENSITY and _blanks(pair) == _paper_pair():
        derived, source = dict(PAPER_MASSES), "paper"
    else:
        (mp, jp), (mg, jg) = _disc(pair.pinion, rho), _disc(pair.wheel, rho)
        derived, source = {"pinion_mass": mp, "wheel_mass": mg, "pinion_inertia": jp, "wheel_inertia": jg}, "derived"
    for name in missing:
        values[name], sources[name] = derived[name], source
    return values, sources
