"""Gear sets and helpers shared by the tests."""

import dataclasses

import numpy as np

import gearsim


def gear_sets() -> dict[str, gearsim.GearPair]:
    """Gear sets used across the tests: the paper's, the Tian/Wu benchmark, a fine-pitch set
    and ROSS's regression set (Z >= 42, root circle above the base circle)."""
    g = gearsim.Gear
    return {
        "paper_25_30": gearsim.GearPair.paper(),
        "wu_19_48": gearsim.GearPair(
            g(19, 3.2e-3, 16e-3, bore_radius=10e-3, youngs_modulus=2.068e11),
            g(48, 3.2e-3, 16e-3, bore_radius=30e-3, youngs_modulus=2.068e11),
        ),
        "fine_40_50": gearsim.GearPair(g(40, 1.5e-3, 15e-3, bore_radius=12e-3), g(50, 1.5e-3, 15e-3, bore_radius=15e-3)),
        "ross_62_62": gearsim.GearPair(
            g(62, 2e-3, 20e-3, bore_radius=17.5e-3, youngs_modulus=2.06e11),
            g(62, 2e-3, 20e-3, bore_radius=17.5e-3, youngs_modulus=2.06e11),
        ),
    }


def path_points(pair: gearsim.GearPair, n: int) -> np.ndarray:
    """n contact positions over the whole path, both ends included."""
    return np.linspace(pair.contact_start, pair.contact_end, n)


def with_gears(system=None, *, pinion=None, wheel=None, **changes):
    """``system`` (default the paper's) with gears changed by keyword (modification=, errors=),
    keeping the masses and inertias: dataclasses.replace passes them as given, whereas
    System.replace or System.paper(pair=...) would derive them again, since a modified paper
    gear is no longer the paper's pair."""
    system = system or gearsim.System.paper()
    pair = system.pair
    p = dataclasses.replace(pair.pinion, **(pinion or {}))
    w = dataclasses.replace(pair.wheel, **(wheel or {}))
    return dataclasses.replace(system, pair=gearsim.GearPair(p, w), **changes)
