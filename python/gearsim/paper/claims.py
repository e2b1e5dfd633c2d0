"""The paper's statements as :class:`Claim` objects, the settings of the reproduction and the
measurements the claims share (mesh-harmonic share, spectral floor)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..signal.spectral import Spectrum
from ..studies import FIG4_Q2 as _FIG4_Q2

__all__ = ["Claim", "FIG4_Q2", "DETECTION_Q2", "FRICTION", "LINE_OVER_FLOOR", "MATERIAL", "PERIOD_TOLERANCE",
           "harmonic_share", "spectral_floor"]

#: q2 values of the paper's Fig. 4 (m).
FIG4_Q2 = _FIG4_Q2
#: Stage-2 depth of the crack in the detection figures (m).
DETECTION_Q2 = 0.8e-3
#: Friction coefficient of the paper's friction runs (Figs. 7-8).
FRICTION = 0.06


@dataclass
class Claim:
    """One statement of the paper, checked.

    Attributes
    ----------
    id : str
    figures : list of str
        Image files (in the output directory) that show it.
    paper : str
        What the paper says.
    measured : dict
        The numbers measured here (SI units; names say which).
    reproduced : bool
        Whether the measurement supports the statement.
    note : str
        How it was measured, and why gearsim differs where it does.

    Examples
    --------
    >>> from gearsim.paper import Claim
    >>> c = Claim("mesh_line", ["fig06.png"], "The mesh line is at 1000 Hz.", {"line_hz": 1000.0}, True)
    >>> c.reproduced, c.measured["line_hz"]
    (True, 1000.0)
    """

    id: str
    figures: list[str]
    paper: str
    measured: dict[str, Any]
    reproduced: bool
    note: str = ""


#: The stages of a run, as its progress messages count them.
STAGES = 12


@dataclass
class _Run:
    out: Path
    quick: bool
    log: Callable[[str], None]
    claims: list[Claim] = field(default_factory=list)
    step: int = 0

    def stage(self, text: str) -> None:
        self.step += 1
        self.log(f"[{self.step}/{STAGES}] {text}")

    def save(self, fig: Any, name: str) -> str:
        import matplotlib.pyplot as plt

        fig.savefig(self.out / name, dpi=110)
        plt.close(fig)
        return name


#: A mesh-harmonic line counts as present when it stands this far above the spectral floor.
LINE_OVER_FLOOR = 100.0
#: A change counts as material (not round-off or a near tie) above this fraction.
MATERIAL = 0.01
#: Tolerance on a measured shock period against one pinion revolution (s): two samples at
#: the transforms' coarsest hop (5 samples of 50 us).
PERIOD_TOLERANCE = 0.0005


def _on_lines(s: Spectrum, spacing: float) -> np.ndarray:
    """Bins at whole multiples of ``spacing`` (Hz)."""
    return np.isclose(np.mod(s.frequency + spacing / 2, spacing) - spacing / 2, 0.0, atol=1e-6)


def harmonic_share(s: Spectrum, mesh: float) -> float:
    """Fraction of the spectral energy (DC excluded) on the mesh-harmonic bins."""
    power = s.amplitude**2
    power[0] = 0.0
    total = power.sum()
    return float(power[_on_lines(s, mesh)].sum() / total) if total > 0 else 0.0


def spectral_floor(s: Spectrum, rotations: tuple[float, ...]) -> float:
    """Median amplitude of the bins off every shaft order of both gears (Hz)."""
    off = np.ones(s.frequency.size, dtype=bool)
    for f in rotations:
        off &= ~_on_lines(s, f)
    return float(np.median(s.amplitude[off]))


def _increasing(a: np.ndarray) -> bool:
    return bool(np.all(np.diff(a) > 0))
