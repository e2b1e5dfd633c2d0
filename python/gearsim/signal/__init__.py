"""Signal processing for crack detection: spectrum, analytic signal, time-synchronous
average, regular/residual/difference signals, gear condition indicators, the SPWVD, CWT and
S-transform, the shock contrast of a time-frequency map, peak picking, the fault bands of a mesh, the
envelope spectrum, spectral kurtosis, the cepstrum and prewhitening, NA4 over a history, ROC statistics
of a detection score, order tracking at varying speed and the order spectrum, the speed without a
tachometer, and the measurement chain (transfer path, noise) applied to a simulated signal.

Works on any 1-D signal sampled at ``fs`` (Hz); the kernels run in Rust (``src/signal``) with
the GIL released. Definitions follow Lebold et al. (2000) and the MATLAB Predictive
Maintenance Toolbox (``tsa``, ``tsaregular``, ``tsaresidual``, ``tsadifference``);
kurtosis-type indicators use the Pearson convention (3 for Gaussian noise). See
``docs/signal.md``.
"""

from __future__ import annotations

from .wavelet import cwt
from .bands import BandMetrics, FaultBands, fault_bands
from .cepstral import Cepstrum, cepstrum, prewhiten
from .envelope import SpectralKurtosis, envelope_spectrum, spectral_kurtosis
from .condition import Indicators, indicators, na4_history, tsa_residual
from .contrast import shock_contrast
from .filterbank import Kurtogram, KurtogramCell, kurtogram
from .measurement import band_energies, measure, transfer_path
from .discrimination import ROC, compare_aucs, roc
from .peaks import MaxComponent, max_component, peak_times, shock_times
from .spectral import Spectrum, analytic_signal, spectrum
from .timefrequency import TimeFrequency, istransform, spwvd, stransform
from .synchronous import Decomposition, TimeSynchronousAverage, residual, tsa
from .order import OrderSpectrum, OrderTracked, order_spectrum, order_track
from .speed import SpeedEstimate, estimate_speed

__all__ = ["Spectrum", "spectrum", "analytic_signal", "TimeSynchronousAverage", "tsa", "Decomposition", "residual",
           "Indicators", "indicators", "TimeFrequency", "spwvd", "stransform", "istransform", "cwt", "MaxComponent",
           "max_component", "peak_times", "shock_times", "band_energies", "transfer_path", "measure",
           "envelope_spectrum", "SpectralKurtosis", "spectral_kurtosis", "Cepstrum", "cepstrum", "prewhiten", "Kurtogram",
           "KurtogramCell", "kurtogram", "FaultBands", "BandMetrics", "fault_bands", "na4_history", "tsa_residual",
           "shock_contrast", "ROC", "roc", "compare_aucs",
           "OrderTracked", "order_track", "OrderSpectrum", "order_spectrum", "SpeedEstimate",
           "estimate_speed"]
