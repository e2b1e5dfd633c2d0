"""ISO 6336-1:2006 method B single and mesh stiffness of a spur pair: the standard's
estimate, an independent check of the potential-energy curve of :mod:`gearsim.stiffness.mesh`."""

from __future__ import annotations

from dataclasses import dataclass

from .. import _core
from .geometry import GearPair
from .mesh import _check_common

__all__ = ["Iso6336Stiffness", "iso6336_stiffness"]

@dataclass(frozen=True)
class Iso6336Stiffness:
    """ISO 6336-1:2006 method B stiffness of a spur pair.

    Attributes
    ----------
    c_prime_theoretical, c_prime, c_gamma_alpha : float
        Theoretical single stiffness, single stiffness and mesh stiffness per unit face width
        (N/m per m of face width; multiply by 1e-9 for N/(mm um)).
    single_pair : float
        c' times the face width: the maximum single-pair stiffness (N/m).
    mesh : float
        c_gamma_alpha times the face width: the mean mesh stiffness (N/m).
    """

    c_prime_theoretical: float
    c_prime: float
    c_gamma_alpha: float
    face_width: float

    @property
    def single_pair(self) -> float:
        return self.c_prime * self.face_width

    @property
    def mesh(self) -> float:
        return self.c_gamma_alpha * self.face_width


def iso6336_stiffness(pair: GearPair) -> Iso6336Stiffness:
    """ISO 6336-1 (method B) single stiffness c' and mesh stiffness c_gamma_alpha.

    Solid discs (C_M = 0.8, C_R = 1), basic rack dedendum h_fP = h_f* m and pressure angle of
    the gears (C_B), E correction E / 206 GPa with E = 2 E1 E2 / (E1 + E2), no load correction
    (F_t K_A / b >= 100 N/mm), c_gamma_alpha = c' (0.75 eps_alpha + 0.25), valid for
    eps_alpha >= 1.2. Formulas as quoted from ISO 6336-1:2006 in gfsReboucas/Drivetrain and
    efirvida/python-gearbox, checked against the ISO/TR 6336-30 example there.

    Examples
    --------
    >>> import gearsim
    >>> iso = gearsim.iso6336_stiffness(gearsim.GearPair.paper())
    >>> round(iso.c_prime * 1e-9, 3), round(iso.mesh / 1e8, 3)
    (12.205, 3.599)
    """
    _check_common(pair, None, "block")
    out = _core.iso6336(pair.pinion, pair.wheel)
    return Iso6336Stiffness(face_width=min(pair.pinion.face_width, pair.wheel.face_width), **out)
