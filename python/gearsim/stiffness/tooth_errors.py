# TEMPORARY local stand-in until the helper's module lands (not committed)
from __future__ import annotations
from dataclasses import dataclass
import numpy as np

@dataclass(frozen=True)
class ErrorTable:
    profile_slope: np.ndarray
    profile_form: np.ndarray
    form_phase: np.ndarray
    form_cycles: float
    pitch_position: np.ndarray
    runout: float
    runout_phase: float

@dataclass(frozen=True, eq=False)
class ToothErrors:
    profile_slope: object = 0.0
    profile_form: object = 0.0
    single_pitch: object = 0.0
    runout: object = 0.0
    seed: int = 0
    def table(self, gear):
        z = gear.teeth
        a = lambda x: np.broadcast_to(np.asarray(x, float), (z,)).copy()
        p = a(self.single_pitch)
        return ErrorTable(a(self.profile_slope), a(self.profile_form), np.zeros(z), 2.5, np.cumsum(p) - p[0], float(self.runout), 0.0)
    def to_dict(self):
        return {}
    @classmethod
    def from_dict(cls, d):
        return cls(**d)
