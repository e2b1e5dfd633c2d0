"""The 8-DOF dynamic model: its parameters (:class:`System`), the stiffness curve it
interpolates, :func:`simulate` and :func:`simulate_many`, the :class:`Response`, and the
linearised model's :func:`modes` and :func:`campbell` diagram, and the
:func:`frequency_response` by continuation in speed, Poincaré sections,
bifurcation diagrams and periodic orbits with their Floquet multipliers
(Rust kernels in ``src/dynamics`` and ``src/ode``)."""

from __future__ import annotations

from .batch import simulate_many
from .continuation import FrequencyResponse, frequency_response
from .curve import PairStiffnessCurve
from .intervals import ContactIntervals
from .modal import Campbell, Modes, campbell, modes
from .response import COORDINATES, SIGNALS, Response, load
from .section import Bifurcation, PoincareSection, bifurcation, poincare
from .shooting import PeriodicOrbit, periodic_orbit
from .simulation import simulate
from .speed import SpeedProfile
from .system import System

__all__ = ["System", "SpeedProfile", "PairStiffnessCurve", "simulate", "simulate_many", "Response", "ContactIntervals", "load",
           "COORDINATES", "SIGNALS", "Modes", "modes", "Campbell", "campbell",
           "FrequencyResponse", "frequency_response", "PoincareSection", "poincare", "Bifurcation", "bifurcation",
           "PeriodicOrbit", "periodic_orbit"]
