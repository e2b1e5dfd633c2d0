"""The paper, reproduced end to end (``gearsim paper``): every figure (Figs. 3-18),
``summary.json`` and ``report.html``, each of the paper's statements checked as a
:class:`Claim`."""

from __future__ import annotations

from ..signal.peaks import shock_times
from .claims import DETECTION_Q2, FIG4_Q2, FRICTION, Claim
from .run import reproduce

__all__ = ["Claim", "reproduce", "shock_times", "FIG4_Q2", "DETECTION_Q2", "FRICTION"]
