"""Gear condition indicators (FM0, FM4, M6A, M8A, NA4, NB4, SER, ...) of one record; the
kurtosis-type indicators use the Pearson convention (3 for Gaussian noise). Definitions and
sources: docs/signal.md §5.

The healthy values (FM4 and NA4 about 3, M6A 15, M8A 105) assume a Gaussian background in the
difference and residual signals: measurement noise. A noise-free simulated record has none:
its time-synchronous average is an exact comb, the difference signal of a healthy gear is FFT
round-off (RMS ~1e-10 m/s^2 on a signal of RMS ~140 m/s^2), and FM4 is the kurtosis of that
round-off (4.6 for the paper pair's measured y acceleration), meaningless as a healthy
baseline (docs/signal.md §6). Healthy baselines need the measurement chain,
:func:`gearsim.features.measure` (a transfer path and seeded Gaussian noise). Crack-induced
values are far above round-off and mean something without noise.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError, ValidityWarning
from ._args import _frequencies, _one_revolution, _signal

__all__ = ["Indicators", "indicators", "na4_history", "tsa_residual"]


@dataclass(frozen=True)
class Indicators:
    """Gear condition indicators of one record (definitions: docs/signal.md §5).

    rms, peak, peak_to_peak, crest_factor, kurtosis
        Of the raw signal; peak = max |x|, crest factor = peak / RMS, Pearson kurtosis.
    fm0
        Peak-to-peak of the TSA over the sum of its mesh-harmonic amplitudes (Stewart 1977).
    fm4, m6a, m8a
        Normalised 4th, 6th and 8th moments of the difference signal (Stewart 1977; Martin
        1989): about 3, 15 and 105 for a healthy gear in Gaussian noise. FM4 of n noise
        samples spreads about 3 with standard deviation ~sqrt(24 / n) (0.22 for one 500-point
        revolution). On a noise-free simulated record the difference signal of a healthy gear
        is round-off and these are its moments, not 3, 15 and 105 (docs/signal.md §6):
        measure healthy records through :func:`gearsim.features.measure`.
    na4
        Kurtosis of the residual signal, normalised by ``baseline_variance`` when given
        (Zakrajsek, Townsend & Decker 1993; the trended form uses the healthy run's variance);
        about 3 for a healthy gear in Gaussian noise, with the same caveat as FM4.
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
    Give a simulated record the measurement chain first (:func:`gearsim.features.measure`):
    without noise the healthy FM4 and NA4 are kurtosis of round-off (see :class:`Indicators`).

    Parameters
    ----------
    x : array_like
        The record (any unit; e.g. m/s^2), at least one revolution long.
    fs, mesh_frequency, rotation_frequency : float
        Sampling, mesh and shaft frequency of the gear under test (Hz); the mesh frequency a
        whole multiple of the rotation frequency.
    sidebands : int
        Shaft-order sidebands on each side of every mesh harmonic removed from the difference
        signal (>= 1).
    baseline_variance : float, optional
        The healthy run's residual variance (signal unit^2) for the trended NA4.

    Examples
    --------
    Gaussian noise has kurtosis 3:

    >>> import numpy as np, gearsim
    >>> x = np.random.default_rng(1).normal(size=200_000)
    >>> ci = gearsim.indicators(x, 20000.0, 1000.0, 40.0)
    >>> round(ci.kurtosis, 1)
    3.0

    A healthy and a cracked pinion through the measurement chain (a 5 kHz transfer path, noise
    of 10 % of the RMS): the healthy FM4 is near 3, the cracked one far above.

    >>> system = gearsim.System.paper()
    >>> def fm4(crack):
    ...     r = gearsim.simulate(system, duration=0.15, transient=0.1, output="measured", crack=crack)
    ...     x = gearsim.features.measure(r.y_p_acc, r.fs, transfer_frequency=5000.0, noise_level=0.1, noise_seed=1)
    ...     return gearsim.indicators(x, r.fs, 1000.0, 40.0).fm4
    >>> round(fm4(None), 1), round(fm4(gearsim.Crack.stage2(0.8e-3)), 1)
    (2.8, 23.6)
    """
    x = _signal(x)
    fs, f = _frequencies(fs, mesh_frequency=mesh_frequency, rotation_frequency=rotation_frequency)
    _one_revolution(x, fs, f["rotation_frequency"])
    bv = None if baseline_variance is None else v.positive("baseline_variance", baseline_variance, "signal unit^2")
    out = _core.indicators(x, fs, f["mesh_frequency"], f["rotation_frequency"], v.integer("sidebands", sidebands, 1), bv)
    return Indicators(**out)


def tsa_residual(x: np.ndarray, fs: float, mesh_frequency: float, rotation_frequency: float) -> np.ndarray:
    """The residual signal NA4 is computed from, exactly as :func:`indicators` takes it: the
    time-synchronous average of ``x`` (one revolution, resampled when fs / rotation_frequency
    is not a whole number of samples) less its mean, first three shaft orders and every mesh
    harmonic (docs/signal.md §5), one revolution long (signal unit).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = np.random.default_rng(0).normal(size=4000)
    >>> r = gearsim.tsa_residual(x, 20000.0, 1000.0, 40.0)
    >>> r.shape, bool(abs(gearsim.na4_history([r])[0] - gearsim.indicators(x, 20000.0, 1000.0, 40.0).na4) < 1e-12)
    ((500,), True)
    """
    x = _signal(x)
    fs, f = _frequencies(fs, mesh_frequency=mesh_frequency, rotation_frequency=rotation_frequency)
    _one_revolution(x, fs, f["rotation_frequency"])
    avg, _, _ = _core.tsa(x, fs, f["rotation_frequency"])
    # the averaged revolution sampled at avg.size points per revolution: one whole revolution
    fs_avg = avg.size * f["rotation_frequency"]
    out = _core.decompose(avg, fs_avg, f["mesh_frequency"], f["rotation_frequency"], 0, 3, 1)
    return np.asarray(out["residual"])


def na4_history(residuals: Any, *, baseline: str | int = "running") -> np.ndarray:
    """NA4 over a run of records: each record's residual kurtosis over the squared mean of the
    residual variances of the run so far (Zakrajsek, Townsend & Decker 1993; MATLAB's
    ``gearConditionMetrics``).

    NA4_M = N sum_i (r_Mi - mean r_M)^4 / [(1/M) sum_j sum_i (r_ji - mean r_j)^2]^2 for records
    j = 1..M in time order, each of N samples: as damage grows, the record's fourth moment is
    set against the variance of the run, not its own inflated one, so NA4 keeps rising where
    the single-record kurtosis (:attr:`Indicators.na4`, the M = 1 case) adapts back to 3.

    Parameters
    ----------
    residuals : sequence of array_like, or 2-D array (records x samples)
        The residual signal of each record, in time order, all of one length; take them as
        :func:`indicators` does with :func:`tsa_residual` (signal unit).
    baseline : "running" or int
        "running": the denominator averages the variances of records 1..M. An int k >= 1
        freezes it after k records (the mean variance of records 1..k, e.g. the healthy
        run-in), an NA4*-like trend.

    Returns
    -------
    ndarray
        NA4 of each record (dimensionless; about 3 for a steady healthy gear in Gaussian noise).
        NaN, with a :class:`~gearsim.errors.ValidityWarning`, while the baseline variance is 0
        (residuals of exact zeros: noise-free records, docs/signal.md §6).

    Examples
    --------
    >>> import gearsim
    >>> r1 = [1.0, -1.0, 1.0, -1.0]
    >>> gearsim.na4_history([r1, [2 * a for a in r1], r1]).round(6).tolist()
    [1.0, 2.56, 0.25]
    >>> gearsim.na4_history([r1, [2 * a for a in r1], r1], baseline=1).round(6).tolist()
    [1.0, 16.0, 1.0]
    """
    if isinstance(residuals, (str, bytes)) or not isinstance(residuals, (Sequence, np.ndarray)):
        raise ParameterTypeError(f"residuals must be a sequence of residual signals or a 2-D array, "
                                 f"got {type(residuals).__name__}")
    rows = [v.signal(f"residuals[{j}]", r, min_size=2) for j, r in enumerate(residuals)]
    if not rows:
        raise ParameterError("residuals is empty: give at least one record's residual")
    lengths = {r.size for r in rows}
    if len(lengths) > 1:
        raise ParameterError(f"residuals have lengths {sorted(lengths)}: one length for every record (samples)")
    if isinstance(baseline, str):
        v.choice("baseline", baseline, ("running",))
        frozen = None
    else:
        frozen = v.integer("baseline", baseline, 1)
        if frozen > len(rows):
            raise ParameterError(f"baseline = {frozen} is out of range: 1 .. {len(rows)} records (or 'running')")
    r = np.stack(rows)
    centred = r - r.mean(axis=1, keepdims=True)
    variance = (centred**2).mean(axis=1)
    fourth = (centred**4).mean(axis=1)
    running = np.cumsum(variance) / np.arange(1, len(rows) + 1)
    if frozen is not None:
        running[frozen - 1 :] = running[frozen - 1]
    out = np.full(len(rows), math.nan)
    good = running > 0
    out[good] = fourth[good] / running[good] ** 2
    if not good.all():
        warnings.warn(f"na4_history: the baseline variance is 0 up to record {int(np.flatnonzero(~good)[-1])} "
                      "(residuals of exact zeros, e.g. noise-free records): NA4 is NaN there", ValidityWarning,
                      stacklevel=v._caller_stacklevel())
    return out
