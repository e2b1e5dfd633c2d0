"""The 8-DOF dynamic model: its parameters (:class:`System`), the stiffness curve it
interpolates, :func:`simulate` and :func:`simulate_many`, the :class:`Response`, and the
linearised model's :func:`modes` and :func:`campbell` diagram
(Rust kernels in ``src/dynamics`` and ``src/ode``)."""

from __future__ import annotations

from .batch import simulate_many
from .curve import PairStiffnessCurve
from .intervals import ContactIntervals
from .modal import Campbell, Modes, campbell, modes
from .response import COORDINATES, SIGNALS, Response, load
from .simulation import simulate
from .speed import SpeedProfile
from .system import System

__all__ = ["System", "SpeedProfile", "PairStiffnessCurve", "simulate", "simulate_many", "Response", "ContactIntervals", "load",
           "COORDINATES", "SIGNALS", "Modes", "modes", "Campbell", "campbell"]
