"""Gear condition indicators (FM0, FM4, M6A, M8A, NA4, NB4, SER, ...) of one record; the
kurtosis-type indicators use the Pearson convention (3 for Gaussian noise)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as v
from ._args import _frequencies, _one_revolution, _signal

__all__ = ["Indicators", "indicators"]


@dataclass(frozen=True)
class Indicators:
    """Gear condition indicators of one record (signal spec 8.2).

    rms, peak, peak_to_peak, crest_factor, kurtosis
        Of the raw signal; peak = max |x|, crest factor = peak / RMS, Pearson kurtosis.
    fm0
        Peak-to-peak of the TSA over the sum of its mesh-harmonic amplitudes (Stewart 1977).
    fm4, m6a, m8a
        Normalised 4th, 6th and 8th moments of the difference signal (Stewart 1977; Martin
        1989): about 3, 15 and 105 for a healthy gear.
    na4
        Kurtosis of the residual signal, normalised by ``baseline_variance`` when given
        (Zakrajsek, Townsend & Decker 1993; the trended form uses the healthy run's variance).
    nb4
        Kurtosis of the envelope of the TSA band-passed to orders Z/2..3Z/2 around the mesh
        frequency (Zakrajsek, Handschuh & Decker 1994).
    energy_ratio
        RMS of the difference signal over RMS of the regular signal (Swansson 1980).
    sideband_energy_ratio
        Sum of the first six shaft sidebands on each side of the mesh line over the mesh line.
    revolutions
        Revolutions averaged.
    """

    rms: float
    peak: float
    peak_to_peak: float
    crest_factor: float
    kurtosis: float
    fm0: float
    fm4: float
    m6a: float
    m8a: float
    na4: float
    nb4: float
    energy_ratio: float
    sideband_energy_ratio: float
    revolutions: int

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def indicators(
    x: np.ndarray,
    fs: float,
    mesh_frequency: float,
    rotation_frequency: float,
    *,
    sidebands: int = 1,
    baseline_variance: float | None = None,
) -> Indicators:
    """Condition indicators of a record for the gear turning at ``rotation_frequency``.

    The TSA over the complete revolutions feeds FM0, FM4, M6A, M8A, NA4, NB4, the energy
    ratio and the sideband energy ratio; RMS, peak, crest factor and kurtosis are of ``x``.

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.random.default_rng(1).normal(size=200_000)
    >>> ci = gearsim.indicators(x, 20000.0, 1000.0, 40.0)
    >>> round(ci.kurtosis, 1)
    3.0
    """
    x = _signal(x)
    fs, f = _frequencies(fs, mesh_frequency=mesh_frequency, rotation_frequency=rotation_frequency)
    _one_revolution(x, fs, f["rotation_frequency"])
    bv = None if baseline_variance is None else v.positive("baseline_variance", baseline_variance, "signal unit^2")
    out = _core.indicators(x, fs, f["mesh_frequency"], f["rotation_frequency"], v.integer("sidebands", sidebands, 1), bv)
    return Indicators(**out)
