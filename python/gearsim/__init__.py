"""gearsim: spur-gear vibration simulation and tooth-crack detection, with a Rust core.

Reproduces and extends Er-raoudi, Diany, Aissaoui & Mabrouki, "Nonlinear dynamic analysis
and defect detection of gears" (JVE, 2022). SI units throughout (m, Pa, N/m, kg, rad, s, Hz).

Examples
--------
>>> import gearsim
>>> pair = gearsim.GearPair.paper()
>>> k = gearsim.mesh_stiffness(pair)
>>> k.total.shape
(500,)
"""

from __future__ import annotations

from . import datasets, errors, plot, studies
from ._core import __version__
from .crack import Crack, CrackGeometry
from .batch import simulate_many
from .dynamics import Response, load, simulate
from .errors import GearsimError
from .features import Features
from .gears import Gear, GearPair
from .signal import (
    Decomposition,
    Indicators,
    Spectrum,
    TimeSynchronousAverage,
    analytic_signal,
    indicators,
    residual,
    spectrum,
    tsa,
)
from .system import PairStiffnessCurve, System
from .timefrequency import MaxComponent, TimeFrequency, cwt, istransform, max_component, spwvd, stransform
from .sweep import open_sweep, sweep
from .stiffness import (
    Iso6336Stiffness,
    MeshStiffness,
    PairStiffness,
    iso6336_stiffness,
    mesh_stiffness,
    pair_stiffness,
)

__all__ = [
    "__version__",
    "errors",
    "datasets",
    "plot",
    "studies",
    "GearsimError",
    "Gear",
    "GearPair",
    "Crack",
    "CrackGeometry",
    "MeshStiffness",
    "PairStiffness",
    "Iso6336Stiffness",
    "mesh_stiffness",
    "pair_stiffness",
    "iso6336_stiffness",
    "System",
    "PairStiffnessCurve",
    "simulate",
    "simulate_many",
    "sweep",
    "open_sweep",
    "Features",
    "Response",
    "load",
    "spectrum",
    "Spectrum",
    "analytic_signal",
    "tsa",
    "TimeSynchronousAverage",
    "residual",
    "Decomposition",
    "indicators",
    "Indicators",
    "TimeFrequency",
    "MaxComponent",
    "spwvd",
    "stransform",
    "istransform",
    "cwt",
    "max_component",
]
