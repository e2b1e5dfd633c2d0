"""Draws docs/fig_kurtogram.png (docs/signal.md §15) with gearsim's own plot code: the fast
kurtogram of a measured record of the paper pair with a 2 mm root crack on a pinion tooth
(through a 3.5 kHz transfer path, with white noise of half its RMS), and the squared envelope
spectrum of the best band, where the pinion's 40 Hz and its harmonics stand out.

    python docs/make_fig_kurtogram.py
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend, on purpose)
import numpy as np  # noqa: E402

import gearsim  # noqa: E402
from gearsim.signal import measure  # noqa: E402

OUT = Path(__file__).with_name("fig_kurtogram.png")


def main() -> None:
    run = gearsim.simulate(gearsim.System.paper(), crack=gearsim.Crack(2e-3), duration=1.0, transient=0.1,
                           output="measured")
    x = measure(run.y_p_acc, run.fs, transfer_frequency=3500.0, noise_level=0.5, noise_seed=1)
    k = gearsim.kurtogram(x, run.fs)
    fc, bw, _ = k.best
    ses = gearsim.envelope_spectrum(x, run.fs, band=(fc - bw / 2, fc + bw / 2))
    fig, (left, right) = plt.subplots(1, 2, figsize=(12.0, 4.0), layout="constrained")
    k.plot(ax=left)
    keep = ses.frequency <= 400.0
    right.plot(ses.frequency[keep], ses.amplitude[keep], lw=0.9)
    for h in range(1, 11):
        right.axvline(40.0 * h, color="r", lw=0.5, ls=":")
    right.set(xlabel="frequency (Hz)", ylabel="squared envelope spectrum ((m/s^2)^2)",
              title=f"best band [{fc - bw / 2:.0f}, {fc + bw / 2:.0f}] Hz: the pinion orders (red) stand out")
    fig.savefig(OUT, dpi=100)
    ratio = ses.at(40.0) / np.median(ses.amplitude[(ses.frequency > 0) & (ses.frequency < bw / 2)])
    print(f"wrote {OUT}; best cell {fc:.1f} Hz, {bw:.1f} Hz wide; 40 Hz line {ratio:.1f} x the median")


if __name__ == "__main__":
    main()
