"""The paper, reproduced end to end: every figure (Figs. 3-18), ``summary.json`` and ``report.html``.

Er-raoudi, Diany, Aissaoui & Mabrouki, "Nonlinear dynamic analysis and defect detection of
gears" (JVE 2022). Each of the paper's statements about a figure becomes a :class:`Claim`: the
statement, the number measured here, whether the measurement supports it, and a note where
gearsim's corrected model differs from the printed equations.

Choices (the paper does not give them):

- Operating point: the paper's 2400 rpm (f_mesh = 1000 Hz, f_p = 40 Hz), 20 N m, mu = 0 and
  b = 0 unless a figure varies them; friction runs use mu = 0.06.
- Signals: the pinion's y (line of action) and x (friction direction) accelerations, recorded
  as an anti-aliased 20 kHz acquisition (``output="measured"``): point samples would fold the
  ~13 kHz mesh mode into the band (docs/integrator.md §8).
- Records: whole hunting periods (0.15 s, 0.3 s in the full run) after 0.1 s of transient, so
  40 Hz, 1000 Hz and every sideband k 1000 +- n 40 Hz fall on FFT bins.
- Crack of the detection figures (11-18): pinion tooth 0, 45 deg, q2 = 0.8 mm (the middle of
  the paper's Fig. 4 family). The time-frequency transforms analyse its residual signal
  (mesh harmonics and shaft orders removed), where the once-per-revolution shock stands out.
"""
from __future__ import annotations

import json
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import studies
from ..dynamics.continuation import frequency_response
from ..dynamics.system import System
from ..errors import ValidityWarning
from ..signal.wavelet import cwt
from ..signal.timefrequency import spwvd, stransform
from ..signal.synchronous import residual
from ..stiffness.crack import Crack
from ..stiffness.geometry import GearPair
from ..stiffness.iso6336 import iso6336_stiffness
from ..stiffness.mesh import mesh_stiffness
from ..stiffness.tooth_errors import ToothErrors
from .claims import DETECTION_Q2, FIG4_Q2, FRICTION, _Run

__all__ = ["reproduce"]


def reproduce(out: Path, *, quick: bool = False, log: Callable[[str], None] = print) -> dict[str, Any]:
    """Write Figs. 3-18, ``summary.json`` and ``report.html`` to ``out``; return the summary.

    Parameters
    ----------
    out : Path
        Output directory (created if missing).
    quick : bool
        Shorter records and coarser grids (under a minute on 2 cores); the same claims.
    log : callable
        Progress messages.

    Returns
    -------
    dict
        The content of ``summary.json``: settings, key numbers and the list of claims.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gearsim.paper import reproduce
    >>> out = pathlib.Path(tempfile.mkdtemp())
    >>> summary = reproduce(out, quick=True, log=lambda message: None)
    >>> len(summary["claims"]), (out / "report.html").exists(), (out / "fig18_max_components.png").exists()
    (15, True, True)
    """
    try:
        import matplotlib
    except ImportError:
        raise ImportError("gearsim paper draws figures with matplotlib: pip install 'gearsim[plot]'") from None
    matplotlib.use("Agg")
    from . import figures as figs

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    run = _Run(out=out, quick=quick, log=log)
    t0 = time.perf_counter()
    pair = GearPair.paper()
    system = System.paper()
    duration = 0.15 if quick else 0.3
    common: dict[str, Any] = {"system": system, "duration": duration, "transient": 0.1, "output": "measured",
              "progress": lambda m: log(f"      {m}")}

    run.stage("Figs. 3-4: mesh stiffness, healthy and with a growing crack")
    n = 200 if quick else 1000
    healthy = mesh_stiffness(pair, points_per_mesh=n)
    family = [mesh_stiffness(pair, crack=Crack.stage2(q2), points_per_mesh=n // 2) for q2 in FIG4_Q2]
    figs.stiffness(run, pair, healthy, family, iso6336_stiffness(pair))

    run.stage("Figs. 5-6: healthy pinion response in y")
    growth = studies.crack_growth(None, signal="y_p_acc", keep_responses=True, **common)
    healthy_run = growth.responses[0]
    figs.healthy_response(run, healthy_run, system)

    run.stage("Figs. 7-9: friction (x response, spectrum against mu)")
    mu_values = (0.0, 0.02, 0.04, 0.06, 0.08, 0.1)
    fric = studies.friction(mu_values, signal="x_p_acc", keep_responses=True, **common)
    figs.friction(run, fric, system)

    run.stage("Fig. 10: spectrum against backlash (healthy)")
    back = studies.backlash(studies.BACKLASH_VALUES, signal="y_p_acc", **common)
    figs.backlash_healthy(run, back)

    run.stage("Fig. 11: cracked pinion response and its sidebands")
    detect = 1 + FIG4_Q2.index(DETECTION_Q2)
    cracked = growth.responses[detect]
    figs.cracked_response(run, cracked, healthy_run, growth, detect, system)

    run.stage("Fig. 12: residual signal")
    decomposition = residual(cracked.y_p_acc, cracked.fs, system.mesh_frequency, system.pinion_rotation_frequency)
    figs.residual_signal(run, decomposition)

    run.stage("Figs. 13-14: backlash with the crack")
    crack = Crack.stage2(DETECTION_Q2)
    back_cracked = studies.backlash(studies.BACKLASH_VALUES, signal="y_p_acc", crack=crack, **common)
    figs.backlash_cracked(run, back_cracked)

    run.stage("Figs. 15-18: CWT, SPWVD, S-transform and their maximum components")
    res = decomposition.residual
    fs = cracked.fs
    hop = 5 if quick else 2
    tfrs = [
        cwt(res, fs, np.linspace(250.0, 9000.0, 90 if quick else 176), hop=hop),
        spwvd(res, fs, n_freqs=256, time_window=41, freq_window=127, hop=hop),
        stransform(res, fs, fmin=250.0, fmax=9000.0, hop=hop),
    ]
    figs.time_frequency(run, tfrs, stransform(cracked.y_p_acc, fs, fmin=250.0, fmax=9000.0, hop=hop))

    run.stage("Beyond the paper: indicators as the crack grows")
    figs.crack_growth(run, growth)

    run.stage("Beyond the paper: backlash with manufacturing errors")
    grade, seed = 6, 0
    errors = ToothErrors.iso1328(grade, seed=seed)
    real = GearPair(replace(pair.pinion, errors=errors), replace(pair.wheel, errors=errors))
    with warnings.catch_warnings():
        # the study's first value, b = 0, is the jammed mesh the figure compares the others with
        warnings.filterwarnings("ignore", "backlash = 0.0 with pitch deviations", ValidityWarning)
        back_real = studies.backlash(studies.BACKLASH_VALUES, signal="y_p_acc",
                                     **{**common, "system": System.paper(pair=real)})
    figs.backlash_real_teeth(run, back_real, grade, seed)

    run.stage("Beyond the paper: backlash where the teeth separate (frequency response)")
    grid = np.linspace(22000.0, 38000.0, 17 if quick else 65)
    excited = System.paper(mesh_damping_ratio=0.02, transmission_error=((2.5e-6, 1, 0.0),))
    sweeps = [frequency_response(excited.replace(backlash=b), grid, direction="both", progress=False)
              for b in (20e-6, 0.0)]
    figs.backlash_frequency_response(run, *sweeps)

    run.stage("report")
    summary = {
        "paper": "Er-raoudi, Diany, Aissaoui & Mabrouki, Nonlinear dynamic analysis and defect detection of gears, JVE 2022",
        "settings": {"quick": quick, "pinion_rpm": system.pinion_rpm, "motor_torque_N_m": system.motor_torque,
                     "fs_hz": fs, "record_s": duration, "transient_s": 0.1, "output": "measured",
                     "detection_crack_q2_m": DETECTION_Q2, "friction_runs_mu": FRICTION},
        "contact_ratio": pair.contact_ratio,
        "mesh_frequency_hz": system.mesh_frequency,
        "claims": [asdict(c) for c in run.claims],
        "reproduced": sum(c.reproduced for c in run.claims),
        "differs": [c.id for c in run.claims if not c.reproduced],
        "seconds": time.perf_counter() - t0,
    }
    summary = _jsonable(summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False))
    from .report import write_report

    write_report(out / "report.html", summary)
    log(f"wrote {len(run.claims)} claims ({summary['reproduced']} reproduced) with their figures, summary.json "
        f"and report.html to {out} in {summary['seconds']:.1f} s")
    return summary


def _jsonable(x: Any) -> Any:
    """Plain JSON types; NaN and inf (undefined indicators of an all-zero signal) become None."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x
