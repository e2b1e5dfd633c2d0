"""Studies on top of :func:`gearsim.simulate` and :func:`gearsim.sweep`: the parameter studies
(friction, backlash and crack growth, :mod:`gearsim.studies.parametric`) and the detection
benchmark (:func:`detection`, :mod:`gearsim.studies.benchmark`)."""

from __future__ import annotations

from .benchmark import DEPTHS, FEATURES, ORIENTATION, Detection, detection
from .parametric import BACKLASH_VALUES, FIG4_Q2, FRICTION_VALUES, Study, _label, backlash, crack_growth, friction

__all__ = ["Study", "friction", "backlash", "crack_growth", "FRICTION_VALUES", "BACKLASH_VALUES", "FIG4_Q2",
           "Detection", "detection", "FEATURES", "ORIENTATION", "DEPTHS"]
