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

from ._core import __version__
from .dynamics import PairStiffnessCurve, Response, SpeedProfile, System, load, simulate, simulate_many
from .errors import GearsimError
from .features import Features
from .signal import (
    Cepstrum,
    Decomposition,
    Indicators,
    Kurtogram,
    MaxComponent,
    OrderSpectrum,
    OrderTracked,
    SpectralKurtosis,
    SpeedEstimate,
    Spectrum,
    TimeFrequency,
    TimeSynchronousAverage,
    analytic_signal,
    cepstrum,
    cwt,
    envelope_spectrum,
    estimate_speed,
    indicators,
    istransform,
    kurtogram,
    max_component,
    order_spectrum,
    order_track,
    prewhiten,
    residual,
    spectral_kurtosis,
    spectrum,
    spwvd,
    stransform,
    tsa,
)
from .stiffness import (
    BrokenTooth,
    ChippedTooth,
    Crack,
    CrackGeometry,
    ErrorTable,
    Gear,
    GearPair,
    Iso1328Tolerances,
    HarrisMap,
    Iso6336Stiffness,
    MeshStiffness,
    PairStiffness,
    Spall,
    ToothModification,
    ToothErrors,
    iso1328_tolerances,
    TransmissionError,
    design_tip_relief,
    harris_map,
    iso6336_stiffness,
    mesh_stiffness,
    pair_stiffness,
    static_transmission_error,
)
from .sweep import open_sweep, sweep

# The documented modules, importable as attributes (gearsim.plot imports matplotlib lazily).
from . import datasets, errors, plot, studies, timefrequency

__all__ = [
    "__version__",
    "errors",
    "datasets",
    "plot",
    "studies",
    "timefrequency",
    "GearsimError",
    "Gear",
    "GearPair",
    "Crack",
    "CrackGeometry",
    "Spall",
    "ChippedTooth",
    "BrokenTooth",
    "MeshStiffness",
    "PairStiffness",
    "Iso6336Stiffness",
    "mesh_stiffness",
    "pair_stiffness",
    "iso6336_stiffness",
    "ToothModification",
    "ToothErrors",
    "ErrorTable",
    "Iso1328Tolerances",
    "iso1328_tolerances",
    "TransmissionError",
    "HarrisMap",
    "static_transmission_error",
    "design_tip_relief",
    "harris_map",
    "System",
    "SpeedProfile",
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
    "kurtogram",
    "Kurtogram",
    "order_track",
    "OrderTracked",
    "order_spectrum",
    "OrderSpectrum",
    "estimate_speed",
    "SpeedEstimate",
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
    "envelope_spectrum",
    "spectral_kurtosis",
    "SpectralKurtosis",
    "cepstrum",
    "Cepstrum",
    "prewhiten",
]
