"""Continuous wavelet transform with an analytic wavelet (Morlet or generalised Morse), by
FFT (Rust kernel in ``src/signal/cwt.rs``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from .. import _validate as v
from .._memory import limit_of as _limit
from ..errors import ParameterError
from .timefrequency import TimeFrequency, _signal, _threads

__all__ = ["cwt"]


def cwt(
    x: np.ndarray,
    fs: float,
    freqs: np.ndarray,
    *,
    wavelet: str = "morlet",
    omega0: float | None = None,
    beta: float | None = None,
    gamma: float | None = None,
    normalization: str = "l1",
    hop: int = 1,
    memory_limit: float | None = None,
    n_threads: int | None = None,
    dtype: str = "float64",
) -> TimeFrequency:
    """Continuous wavelet transform with an analytic wavelet (Morlet or generalised Morse),
    computed by FFT.

    Row i uses the scale s = w_p / (2 pi freqs[i]) exactly, w_p being the wavelet's peak
    angular frequency (PyWavelets quantises the centre frequency to 1/16). The record is
    zero-padded to twice its length, so the ends see zeros (cone of influence ~ 3 s).

    Parameters
    ----------
    x : array_like
    fs : float
        Hz.
    freqs : array_like
        Row frequencies (Hz), in (0, fs/2].
    wavelet : {"morlet", "morse"}
        "morlet": psi^(s w) = 2 exp(-(s w - omega0)^2 / 2) for w > 0, w_p = omega0.
        "morse": the generalised Morse wavelet (Olhede & Walden 2002; Lilly & Olhede 2009),
        psi^(s w) = 2 (s w / w_p)^beta exp(-((s w)^gamma - w_p^gamma)) for w > 0, with its
        peak at w_p = (beta / gamma)^(1 / gamma).
    omega0 : float, optional
        Morlet only: centre angular frequency of the mother wavelet (>= 3; default 6).
    beta, gamma : float, optional
        Morse only (dimensionless, > 0): gamma sets the shape (3, the default, is the Airy
        wavelet, nearly symmetric in time and frequency) and beta the decay, with the
        time-bandwidth product sqrt(beta gamma) (beta = 20 by default, MATLAB cwt's
        TimeBandwidth 60). A larger beta narrows the band.
    normalization : {"l1", "l2"}
        "l1": the peak of psi^ is 2, so a cosine of amplitude A gives |W| = A on its row
        (MATLAB cwt, ssqueezepy), for either wavelet.
        "l2": |W| = A sqrt(s fs) / 2, the convention of ``pywt.cwt`` with the equivalent
        complex Morlet ``cmor2.0-<omega0 / 2 pi>`` at scale s fs (samples); the Morse
        wavelet is scaled the same way.
    hop, memory_limit, n_threads, dtype
        As for :func:`stransform`.

    Raises
    ------
    gearsim.errors.ParameterError
        A parameter out of range, or a parameter of the other wavelet (omega0 with
        "morse", beta or gamma with "morlet").

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> x = 2.0 * np.cos(2 * np.pi * 1000.0 * np.arange(4000) / 20000.0)
    >>> w = gearsim.cwt(x, 20000.0, [500.0, 1000.0, 2000.0])
    >>> round(float(np.abs(w.values[1, 2000])), 6)
    2.0
    >>> m = gearsim.cwt(x, 20000.0, [800.0, 1000.0, 1250.0], wavelet="morse", beta=20.0, gamma=3.0)
    >>> np.abs(m.values[:, 2000]).round(6).tolist()   # 2 exp(20/3 (ln q - q + 1)), q = (1000/f)^3
    [0.301752, 2.0, 0.59667]
    """
    x = _signal(x)
    fs = v.positive("fs", fs, "Hz")
    kind = v.option("wavelet", wavelet)
    v.option("normalization", normalization)
    morse: tuple[float, float] | None = None
    if kind == "morlet":
        for name, value in (("beta", beta), ("gamma", gamma)):
            if value is not None:
                raise ParameterError(f"{name} = {value!r} is a Morse wavelet parameter: pass wavelet=\"morse\" (the Morlet wavelet takes omega0)")
        omega0 = 6.0 if omega0 is None else v.real("omega0", omega0, "omega0 >= 3")
        if omega0 < 3:
            raise ParameterError(f"omega0 = {omega0} is out of range: omega0 >= 3 (the wavelet stays analytic)")
        params: dict[str, Any] = {"wavelet": kind, "omega0": omega0}
    else:
        if omega0 is not None:
            raise ParameterError(f"omega0 = {omega0!r} is a Morlet wavelet parameter: the Morse wavelet takes beta and gamma")
        beta = 20.0 if beta is None else v.positive("beta", beta, "dimensionless")
        gamma = 3.0 if gamma is None else v.positive("gamma", gamma, "dimensionless")
        morse = (beta, gamma)
        omega0 = float((beta / gamma) ** (1.0 / gamma))   # only reported: the peak w_p
        params = {"wavelet": kind, "beta": beta, "gamma": gamma, "peak_omega": omega0}
    f = v.finite_array("freqs", freqs)
    f = np.atleast_1d(f)
    if f.ndim != 1 or f.size == 0:
        raise ParameterError(f"freqs has shape {f.shape}: expected a non-empty 1-D array of frequencies (Hz)")
    bad = (f <= 0) | (f > fs / 2)
    if bad.any():
        raise ParameterError(f"freqs = {f[bad][0]} is out of range: 0 < f <= fs/2 = {fs / 2} Hz")
    hop = v.integer("hop", hop, 1)
    limit = _limit(memory_limit)
    single = v.choice("dtype", dtype, ("float64", "float32")) == "float32"
    values = _core.cwt(x, fs, np.ascontiguousarray(f), omega0, normalization, hop, limit, _threads(n_threads), single, morse)
    return TimeFrequency(t=np.arange(0, x.size, hop) / fs, f=f.copy(), values=values, kind="cwt", fs=fs,
                         params={**params, "normalization": normalization, "hop": hop})
