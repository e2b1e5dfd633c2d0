"""Manufacturing errors of gear teeth: the ISO 1328-1:2013 tolerances of a gear, and per-tooth
profile, pitch and runout errors drawn reproducibly from a seed (docs/manufacturing_errors.md;
Rust kernels ``src/stiffness/iso1328.rs``, ``draws.rs`` and ``random.rs``).

This module reads a gear by its ``teeth``, ``module`` and ``face_width`` only, so that
:mod:`gearsim.stiffness.geometry` can attach a :class:`ToothErrors` to a ``Gear`` without an
import cycle.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError

__all__ = ["Iso1328Tolerances", "iso1328_tolerances", "ToothErrors", "ErrorTable"]


class _GearLike(Protocol):
    @property
    def teeth(self) -> int: ...
    @property
    def module(self) -> float: ...
    @property
    def face_width(self) -> float: ...


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterTypeError(f"{name} must be a bool, got {type(value).__name__} {value!r}")
    return bool(value)


@dataclass(frozen=True)
class Iso1328Tolerances:
    """The ISO 1328-1:2013 flank tolerances of one gear in one class (m).

    Attributes
    ----------
    grade : int
        Tolerance class A, 1 (finest) to 11; each class is sqrt(2) times the one below.
    reference_diameter : float
        d = m_n z / cos(beta), the size the formulas take (m).
    single_pitch : float
        f_pT, single pitch tolerance.
    total_pitch : float
        F_pT, total cumulative pitch tolerance.
    profile_slope : float
        f_HalphaT, profile slope tolerance (the deviation is allowed on either side: +-).
    profile_form : float
        f_falphaT, profile form tolerance.
    total_profile : float
        F_alphaT = sqrt(f_HalphaT^2 + f_falphaT^2) from the unrounded parts.
    runout : float
        F_rT = 0.9 F_pT, radial runout tolerance (the range of a radial probe: twice the
        eccentricity).
    helix_slope, helix_form : float
        f_HbetaT and f_fbetaT, helix slope and form tolerances.
    rounded : bool
        Rounded per clause 5.2.3 (above 10 um to 1 um, 5-10 um to 0.5 um, below 5 um to
        0.1 um, halves up), or the formulas' exact values.

    Examples
    --------
    >>> import gearsim
    >>> t = gearsim.iso1328_tolerances(25, 2e-3, 20e-3, grade=6)
    >>> t.single_pitch, t.total_pitch, t.total_profile
    (8.5e-06, 2.5e-05, 1.1e-05)
    """

    grade: int
    reference_diameter: float
    single_pitch: float
    total_pitch: float
    profile_slope: float
    profile_form: float
    total_profile: float
    runout: float
    helix_slope: float
    helix_form: float
    rounded: bool

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain values; ``Iso1328Tolerances(**d)`` builds it again."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def iso1328_tolerances(
    teeth: int,
    module: float,
    face_width: float,
    grade: int,
    *,
    helix_angle: float = 0.0,
    rounded: bool = True,
) -> Iso1328Tolerances:
    """ISO 1328-1:2013 flank tolerances of a gear (docs/manufacturing_errors.md §2).

    Parameters
    ----------
    teeth : int
        Number of teeth z, 5 to 1000.
    module : float
        Normal module m_n (m), 0.5 to 70 mm.
    face_width : float
        Face width b (m), 4 to 1200 mm.
    grade : int
        Tolerance class, 1 to 11.
    helix_angle : float, default 0
        Helix angle beta (rad), at most 45 deg; 0 for a spur gear.
    rounded : bool, default True
        Round per clause 5.2.3; False gives the formulas' exact values.

    Returns
    -------
    Iso1328Tolerances

    Raises
    ------
    gearsim.errors.ParameterError
        Outside the standard's scope (clause 1; no extrapolation), naming the parameter: also
        the reference diameter m_n z / cos(beta), which must lie within 5 mm to 15 m.

    Examples
    --------
    >>> import gearsim
    >>> t = gearsim.iso1328_tolerances(25, 2e-3, 20e-3, grade=5)
    >>> t.profile_slope  # 4.85 um, half up
    4.9e-06
    >>> round(gearsim.iso1328_tolerances(25, 2e-3, 20e-3, grade=5, rounded=False).total_pitch * 1e6, 3)
    17.389
    """
    teeth = v.count("teeth", teeth)
    module = v.number("module", module)
    face_width = v.number("face_width", face_width)
    grade = v.count("grade", grade)
    helix_angle = v.number("helix_angle", helix_angle)
    return Iso1328Tolerances(**_core.iso1328(teeth, module, face_width, grade, helix_angle, _flag("rounded", rounded)))


@dataclass(frozen=True, eq=False)
class ErrorTable:
    """Per-tooth manufacturing errors of one gear (m, rad), tooth k in entry order
    (docs/geometry.md §6).

    Attributes
    ----------
    profile_slope : ndarray, shape (Z,)
        f_Halpha,k (m): the slope part of tooth k's profile deviation is
        ``f_Halpha,k * (s_hat - s_hat_P)``, where s_hat in [0, 1] is the normalised roll
        position over the active profile, root to tip, and s_hat_P the pitch point's; positive
        is plus material.
    profile_form : ndarray, shape (Z,)
        f_falpha,k >= 0 (m): peak-to-valley amplitude of the form part
        ``(f_falpha,k / 2) sin(2 pi form_cycles s_hat + form_phase[k])``.
    form_phase : ndarray, shape (Z,)
        phi_k in [0, 2 pi) (rad).
    form_cycles : float
        n_c, the form part's cycles over the roll range: 3.5 for Z >= 20, else 2.5.
    single_pitch : ndarray, shape (Z,)
        f_pt,k (m): deviation of the pitch from flank k - 1 to flank k along the reference
        circle (f_pt,0 closes the circle from flank Z - 1); they sum to 0.
    pitch_position : ndarray, shape (Z,)
        P_k (m): cumulative pitch deviation, the position of flank k along the reference
        circle from nominal, relative to flank 0 (P_0 = 0, P_k = P_(k-1) + f_pt,k); positive is
        further along the circle than nominal.
    runout : float
        e_c (m): eccentricity, half the radial runout.
    runout_phase : float
        psi in [0, 2 pi) (rad): the eccentricity's projection on the line of action is
        ``e_c sin(theta + psi)``, theta the gear's nominal rotation angle (0 when its tooth 0
        enters contact).
    tolerances : Iso1328Tolerances or None
        The ISO tolerances the draws were scaled by, for :meth:`ToothErrors.iso1328`.
    """

    profile_slope: np.ndarray
    profile_form: np.ndarray
    form_phase: np.ndarray
    form_cycles: float
    single_pitch: np.ndarray
    pitch_position: np.ndarray
    runout: float
    runout_phase: float
    tolerances: Iso1328Tolerances | None = None

    @property
    def teeth(self) -> int:
        return len(self.profile_slope)

    def to_dict(self) -> dict[str, Any]:
        """The arrays and floats by name; ``tolerances`` as a dict or None."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "tolerances"}
        d["tolerances"] = None if self.tolerances is None else self.tolerances.to_dict()
        return d


def _amplitude(name: str, value: object) -> float | tuple[float, ...]:
    """A tolerance as float or per-tooth values as a tuple of floats (hashable, immutable)."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return v.number(name, value)
    if value is None or isinstance(value, (bool, str, bytes)):
        raise ParameterTypeError(f"{name} must be a tolerance (m) or one value per tooth, got {type(value).__name__} {value!r}")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterTypeError(f"{name} must be a tolerance (m) or one value per tooth: {e}") from None
    if a.ndim == 0:
        return float(a)
    if a.ndim != 1:
        raise ParameterError(f"{name} has shape {a.shape}: expected a tolerance (m) or one value per tooth")
    return tuple(a.tolist())


def _runout(value: object) -> float | tuple[float, float]:
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return v.number("runout", value)
    what = "a tolerance F_r (m) or a (runout F_r (m), phase (rad)) pair"
    try:
        pair: tuple[object, ...] = tuple(value)  # type: ignore[arg-type]
    except TypeError:
        raise ParameterTypeError(f"runout must be {what}, got {type(value).__name__} {value!r}") from None
    if isinstance(value, (str, bytes)) or len(pair) != 2:
        raise ParameterTypeError(f"runout must be {what}, got {type(value).__name__} {value!r}")
    return (v.number("runout", pair[0]), v.number("runout phase", pair[1]))


@dataclass(frozen=True)
class ToothErrors:
    """Manufacturing errors of a gear's teeth, drawn per tooth from a seed or given per tooth
    (docs/manufacturing_errors.md §4).

    Each amplitude is either a scalar tolerance, from which per-tooth values are drawn as from
    the ISO tolerance it stands for, or one exact value per tooth. The draws are reproducible
    (the same seed gives bit-identical tables on every platform) and use common random
    numbers: the standard variates do not depend on the amplitudes, so two ``ToothErrors``
    with one seed differ only in scale.

    Parameters
    ----------
    profile_slope : float or sequence of float
        Profile slope tolerance f_HalphaT (m): f_Halpha,k = f_HalphaT clip(0.5 u_g + z_k / 6,
        -1, 1), u_g ~ U(-1, 1) per gear (the machine setting), z_k ~ N(0, 1) per tooth; or
        f_Halpha,k per tooth (any sign).
    profile_form : float or sequence of float
        Profile form tolerance f_falphaT (m): f_falpha,k = f_falphaT clip(0.5 + z_k / 6, 0, 1);
        or f_falpha,k >= 0 per tooth. The phases are drawn from the seed in both cases.
    single_pitch : float or sequence of float
        Single pitch tolerance f_pT (m): f_pt,k = f_pT z_k / 3 with z_k a normal truncated to
        |z_k| <= 3, closed (mean removed) and shrunk if any |f_pt,k| exceeds f_pT; or f_pt,k
        per tooth, closed by removing their mean (metrology refers them to the mean pitch). A
        scalar bounds the cumulative pitch only through f_pT: the range of the positions is
        limited by F_pT only with :meth:`iso1328`.
    runout : float or (float, float)
        Radial runout tolerance F_r (m), the range of a radial probe: the eccentricity
        e_c = (F_r / 2)(0.5 + 0.5 u) and its phase are drawn; or ``(F_r, phase)``, exact:
        e_c = F_r / 2 at ``phase`` (rad).
    seed : int
        0 <= seed < 2**64.
    grade : int or None
        Set by :meth:`iso1328`: the amplitudes come from the ISO 1328-1:2013 tolerances of the
        gear the errors are attached to, and the four above must be 0.
    rounded : bool, default True
        With ``grade``: use the rounded tolerances (clause 5.2.3), else the exact ones.

    Examples
    --------
    >>> import gearsim
    >>> pinion = gearsim.GearPair.paper().pinion
    >>> t = gearsim.ToothErrors.iso1328(6, seed=1).table(pinion)
    >>> t.profile_slope.shape, bool(abs(t.single_pitch.sum()) < 1e-18)
    ((25,), True)
    >>> e = gearsim.ToothErrors(single_pitch=3e-6, runout=(10e-6, 0.0), seed=2)
    >>> e.table(pinion).runout
    5e-06
    """

    profile_slope: float | tuple[float, ...] = 0.0
    profile_form: float | tuple[float, ...] = 0.0
    single_pitch: float | tuple[float, ...] = 0.0
    runout: float | tuple[float, float] = 0.0
    seed: int = 0
    grade: int | None = field(default=None, kw_only=True)
    rounded: bool = field(default=True, kw_only=True)

    def __post_init__(self) -> None:
        # types and shapes here, ranges in the kernel (one owner, one message)
        for name in ("profile_slope", "profile_form", "single_pitch"):
            object.__setattr__(self, name, _amplitude(name, getattr(self, name)))
        object.__setattr__(self, "runout", _runout(self.runout))
        object.__setattr__(self, "seed", v.count("seed", self.seed))
        if self.grade is not None:
            object.__setattr__(self, "grade", v.count("grade", self.grade))
        object.__setattr__(self, "rounded", _flag("rounded", self.rounded))
        _core.check_tooth_errors(self)

    @classmethod
    def iso1328(cls, grade: int, seed: int = 0, *, rounded: bool = True) -> ToothErrors:
        """Errors drawn at the ISO 1328-1:2013 tolerances of class ``grade`` (1-11) of the gear
        they are attached to: f_HalphaT, f_falphaT, f_pT (with the cumulative positions kept
        within F_pT) and F_rT.

        Examples
        --------
        >>> import gearsim
        >>> pinion = gearsim.GearPair.paper().pinion
        >>> t = gearsim.ToothErrors.iso1328(6, seed=0).table(pinion)
        >>> t.tolerances.profile_slope, bool(abs(t.profile_slope).max() <= 7e-6)
        (7e-06, True)
        """
        return cls(seed=seed, grade=grade, rounded=rounded)

    def table(self, gear: _GearLike, gear_index: int = 0) -> ErrorTable:
        """The per-tooth errors on ``gear`` (anything with ``teeth``, ``module`` and
        ``face_width``, e.g. a :class:`~gearsim.Gear`).

        ``gear_index`` is the gear's place in the pair, 0 for the pinion and 1 for the wheel:
        it enters the generator's key, so one seed on both gears draws independent errors.
        Per-tooth arrays must have ``gear.teeth`` values.

        Examples
        --------
        >>> import gearsim
        >>> pair = gearsim.GearPair.paper()
        >>> e = gearsim.ToothErrors(profile_form=2e-6, seed=3)
        >>> a, b = e.table(pair.pinion), e.table(pair.wheel, gear_index=1)
        >>> a.teeth, b.teeth, a.form_cycles
        (25, 30, 3.5)
        """
        try:
            teeth, module, face_width = gear.teeth, gear.module, gear.face_width
        except AttributeError:
            raise ParameterTypeError(f"gear must have teeth, module and face_width (a gearsim.Gear), "
                                     f"got {type(gear).__name__}") from None
        d = _core.tooth_error_table(self, v.count("teeth", teeth), v.number("module", module),
                                    v.number("face_width", face_width), v.count("gear_index", gear_index))
        for name in ("profile_slope", "profile_form", "form_phase", "single_pitch", "pitch_position"):
            d[name].setflags(write=False)
        tolerances = d.pop("tolerances")
        return ErrorTable(**d, tolerances=None if tolerances is None else Iso1328Tolerances(**tolerances))

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain values (tuples as lists); :meth:`from_dict` builds it again."""
        def plain(x: object) -> object:
            return list(x) if isinstance(x, tuple) else x

        return {"profile_slope": plain(self.profile_slope), "profile_form": plain(self.profile_form),
                "single_pitch": plain(self.single_pitch), "runout": plain(self.runout), "seed": self.seed,
                "grade": self.grade, "rounded": self.rounded}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ToothErrors:
        """Inverse of :meth:`to_dict`."""
        return cls(**d)
