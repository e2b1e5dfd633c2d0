"""The band and transform features of the detection benchmark, computed blind, with fixed
parameters, in the sweep's workers (docs/detection.md §4): the power in the shaft sidebands of
the mesh harmonics over the mesh lines' (fault bands), the fast kurtogram's largest kurtosis,
the squared-envelope spectrum of its best band at the first shaft orders, and the shock
contrast of the CWT, S-transform and SPWVD maps of the residual signal."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..dynamics.response import Response
from ..signal.bands import fault_bands
from ..signal.contrast import shock_contrast
from ..signal.envelope import envelope_spectrum
from ..signal.filterbank import kurtogram
from ..signal.spectral import spectrum
from ..signal.synchronous import residual
from ..signal.timefrequency import spwvd, stransform
from ..signal.wavelet import cwt

#: Rows of every map, as fractions of fs (500 Hz .. 9 kHz at 20 kHz): above the shaft and first
#: mesh orders' region where the residual holds little, below the anti-alias roll-off.
BAND = (0.025, 0.45)
#: Columns kept (every HOP-th sample): 100 or more per revolution below 3000 rev/min at 20 kHz.
HOP = 4
#: Angle bins per revolution of the shock contrast.
BINS = 50
#: Rows of the CWT (log-spaced over BAND) and frequency bins of the SPWVD (over 0 .. fs/2).
CWT_ROWS = 48
SPWVD_FREQS = 256
#: Shaft orders read on the squared-envelope spectrum.
SES_ORDERS = (1, 2, 3)
#: Mesh harmonics and shaft-order sidebands of the fault-band feature; bands half a shaft order
#: wide (a hunting period's spectrum resolves a sixth of one).
BAND_HARMONICS, BAND_SIDEBANDS, BAND_WIDTH = (1, 2, 3), (1, 2, 3), 0.5

#: The features this module computes, in order.
NAMES = ("fault_band_ratio", "kurtogram_max",) + tuple(f"ses_{k}x" for k in SES_ORDERS) + ("sc_cwt", "sc_stransform", "sc_spwvd")
#: Those that need the residual's time-frequency maps (the costly part).
MAPS = ("sc_cwt", "sc_stransform", "sc_spwvd")


@dataclass(frozen=True)
class TransformFeatures:
    """``Features.custom`` of the benchmark: ``names`` (a subset of :data:`NAMES`) of the
    measured record ``x`` of ``response``. A frozen dataclass, so it pickles to the workers and
    its repr (which a sweep store keys on) says what it computes."""

    names: tuple[str, ...] = NAMES

    def __call__(self, x: np.ndarray, response: Response) -> Mapping[str, float]:
        fs = response.fs
        system = response.system
        fr, fm = system.pinion_rotation_frequency, system.mesh_frequency
        out: dict[str, float] = {}
        if "fault_band_ratio" in self.names:
            pinion, wheel = system.pair.pinion.teeth, system.pair.wheel.teeth
            bands = fault_bands(fr, pinion, wheel, harmonics=BAND_HARMONICS, sidebands=(0,) + BAND_SIDEBANDS,
                                width=BAND_WIDTH * fr)
            mesh = bands[bands.groups == 4]  # the mesh lines and their input-shaft sidebands
            power = mesh.metrics(spectrum(x, fs)).power
            # each mesh line once (a band table may repeat it per sideband group)
            lines = sum(power[(mesh.sidebands == 0) & (mesh.harmonics == h)][0] for h in BAND_HARMONICS)
            out["fault_band_ratio"] = float(power[mesh.sidebands != 0].sum() / lines)
        if any(n == "kurtogram_max" or n.startswith("ses_") for n in self.names):
            k = kurtogram(x, fs)
            out["kurtogram_max"] = float(np.nanmax(k.kurtosis))
            fc, bw, _ = k.best
            lo, hi = max(fc - bw / 2, fs / x.size * 2), min(fc + bw / 2, fs / 2 - fs / x.size * 2)
            ses = envelope_spectrum(x, fs, band=(lo, hi))
            # each order's line over the RMS of the whole SES: scale-free, whatever the load and path gain
            scale = math.sqrt(float(np.mean(ses.amplitude[1:] ** 2)))
            for order in SES_ORDERS:
                out[f"ses_{order}x"] = ses.at(order * fr) / scale if scale > 0 else math.nan
        if any(n in MAPS for n in self.names):
            r = residual(x, fs, fm, fr).residual
            lo, hi = BAND[0] * fs, BAND[1] * fs
            maps = {
                "sc_cwt": lambda: cwt(r, fs, np.geomspace(lo, hi, CWT_ROWS), hop=HOP),
                "sc_stransform": lambda: stransform(r, fs, fmin=lo, fmax=hi, hop=HOP),
                "sc_spwvd": lambda: spwvd(r, fs, n_freqs=SPWVD_FREQS, hop=HOP, fmin=lo, fmax=hi),
            }
            for name, make in maps.items():
                if name in self.names:
                    out[name] = shock_contrast(make(), rotation_frequency=fr, bins=BINS)
        return {n: out[n] for n in self.names}


def describe() -> dict[str, Any]:
    """The fixed parameters, for the result's attributes."""
    return {"fault_band_harmonics": list(BAND_HARMONICS), "fault_band_sidebands": list(BAND_SIDEBANDS),
            "fault_band_width_orders": BAND_WIDTH, "band_fraction_of_fs": list(BAND), "hop": HOP, "bins": BINS, "cwt_rows": CWT_ROWS,
            "spwvd_freqs": SPWVD_FREQS, "ses_orders": list(SES_ORDERS)}
