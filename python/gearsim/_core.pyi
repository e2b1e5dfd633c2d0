"""Type stubs of the compiled core (hand-written; checked by mypy.stubtest in the tests)."""

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "amplitude_spectrum",
    "analytic_signal",
    "envelope_spectrum",
    "spectral_kurtosis",
    "cepstrum",
    "prewhiten",
    "cwt",
    "decompose",
    "indicators",
    "istransform",
    "spwvd",
    "stransform",
    "tsa",
    "build_profile",
    "check_crack",
    "check_fault",
    "check_frequencies",
    "check_gear",
    "check_modification",
    "check_option",
    "check_system",
    "options",
    "crack_geometry",
    "gear_geometry",
    "iso6336",
    "iso1328",
    "check_tooth_errors",
    "tooth_error_table",
    "mesh_stiffness",
    "pair_geometry",
    "pair_stiffness",
    "pair_stiffness_curve",
    "check_case",
    "case_notes",
    "check_speed",
    "speed_profile_at",
    "speed_time_at",
    "simulate",
    "simulate_many",
    "linear_model",
    "kurtogram",
    "kurtogram_cell",
    "fault_bands",
    "band_metrics",
    "order_track",
    "check_order",
    "estimate_speed",
    "check_design_torque",
    "check_torque",
    "relief_design_bounds",
    "iso_minimum_backlash",
    "static_transmission_error",
    "transmission_error_map",
]

__version__: str

# Read-only members: the Python classes are frozen dataclasses.
class _ModificationLike(Protocol):
    @property
    def tip_relief(self) -> float: ...
    @property
    def tip_relief_length(self) -> float: ...
    @property
    def root_relief(self) -> float: ...
    @property
    def root_relief_length(self) -> float: ...
    @property
    def shape(self) -> str: ...

class _ErrorTableLike(Protocol):
    @property
    def profile_slope(self) -> npt.ArrayLike: ...
    @property
    def profile_form(self) -> npt.ArrayLike: ...
    @property
    def form_phase(self) -> npt.ArrayLike: ...
    @property
    def form_cycles(self) -> float: ...
    @property
    def pitch_position(self) -> npt.ArrayLike: ...
    @property
    def runout(self) -> float: ...
    @property
    def runout_phase(self) -> float: ...

class _GearLike(Protocol):
    @property
    def teeth(self) -> int: ...
    @property
    def module(self) -> float: ...
    @property
    def face_width(self) -> float: ...
    @property
    def bore_radius(self) -> float: ...
    @property
    def pressure_angle(self) -> float: ...
    @property
    def youngs_modulus(self) -> float: ...
    @property
    def poisson_ratio(self) -> float: ...
    @property
    def addendum_coefficient(self) -> float: ...
    @property
    def dedendum_coefficient(self) -> float: ...
    @property
    def tip_radius_coefficient(self) -> float: ...
    @property
    def modification(self) -> _ModificationLike | None: ...
    @property
    def error_table(self) -> _ErrorTableLike | None: ...

class _CrackLike(Protocol):
    @property
    def depth(self) -> float: ...
    @property
    def angle(self) -> float: ...
    @property
    def tooth(self) -> int: ...
    @property
    def gear(self) -> str: ...
    @property
    def measured_from(self) -> str: ...

class _FaultLike(Protocol):
    # a Spall, ChippedTooth or BrokenTooth; the sizes a kind does not have are absent
    @property
    def kind(self) -> str: ...
    @property
    def tooth(self) -> int: ...
    @property
    def gear(self) -> str: ...

class _SystemLike(Protocol):
    @property
    def pinion_mass(self) -> float: ...
    @property
    def wheel_mass(self) -> float: ...
    @property
    def pinion_inertia(self) -> float: ...
    @property
    def wheel_inertia(self) -> float: ...
    @property
    def motor_inertia(self) -> float: ...
    @property
    def load_inertia(self) -> float: ...
    @property
    def bearing_stiffness(self) -> float: ...
    @property
    def bearing_damping(self) -> float: ...
    @property
    def motor_coupling_stiffness(self) -> float: ...
    @property
    def load_coupling_stiffness(self) -> float: ...
    @property
    def motor_coupling_damping(self) -> float: ...
    @property
    def load_coupling_damping(self) -> float: ...
    @property
    def motor_torque(self) -> float: ...
    @property
    def pinion_speed(self) -> float: ...
    @property
    def mesh_damping(self) -> str: ...
    @property
    def mesh_damping_ratio(self) -> float: ...
    @property
    def friction_coefficient(self) -> float: ...
    @property
    def friction_split(self) -> str: ...
    @property
    def backlash(self) -> float: ...
    @property
    def contact_gated_damping(self) -> bool: ...
    @property
    def deadzone_on(self) -> str: ...
    @property
    def radius(self) -> str: ...
    @property
    def load(self) -> str: ...
    @property
    def tvms(self) -> str: ...
    @property
    def rectangular_pair_stiffness(self) -> float: ...
    @property
    def root_model(self) -> str: ...
    @property
    def transmission_error(self) -> tuple[tuple[float, float, float], ...]: ...
    @property
    def torque_fluctuation(self) -> tuple[tuple[float, float, float], ...]: ...

def build_profile() -> str: ...
def options() -> dict[str, tuple[str, ...]]: ...  # every string option: {parameter: valid names}
def check_option(name: str, value: str) -> None: ...  # raises ParameterError naming the choices
def check_frequencies(fs: float, mesh_frequency: float | None = None, rotation_frequency: float | None = None) -> None: ...
def check_gear(gear: _GearLike) -> list[str]: ...  # raises on a bad range; returns warnings
def check_modification(modification: _ModificationLike) -> None: ...  # raises on a bad range or shape
def check_crack(crack: _CrackLike, pinion: _GearLike | None = None, wheel: _GearLike | None = None) -> None: ...
def check_fault(
    fault: _FaultLike, pinion: _GearLike | None = None, wheel: _GearLike | None = None
) -> list[str]: ...  # raises on a bad range; returns warnings
def check_system(
    system: _SystemLike,
    pinion: _GearLike,
    wheel: _GearLike,
    crack: _CrackLike | None = None,
    faults: Sequence[_FaultLike] = ...,
) -> list[str]: ...  # raises on a bad option or range; returns warnings

class _SamplingLike(Protocol):
    @property
    def fs(self) -> float: ...
    @property
    def first(self) -> int: ...
    @property
    def count(self) -> int: ...

class _OutputsLike(Protocol):
    @property
    def states(self) -> tuple[int, ...]: ...
    @property
    def accelerations(self) -> tuple[int, ...]: ...
    @property
    def mesh(self) -> tuple[int, ...]: ...

# One simulation, read by attribute (gearsim.dynamics.simulation._Job).
class _CaseLike(Protocol):
    @property
    def pinion(self) -> _GearLike: ...
    @property
    def wheel(self) -> _GearLike: ...
    @property
    def system(self) -> _SystemLike: ...
    @property
    def crack(self) -> _CrackLike | None: ...
    @property
    def faults(self) -> Sequence[_FaultLike]: ...
    @property
    def sampling(self) -> _SamplingLike: ...
    @property
    def count(self) -> int: ...
    @property
    def decimation(self) -> int: ...
    @property
    def rtol(self) -> float: ...
    @property
    def atol(self) -> npt.NDArray[np.float64]: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def initial_state(self) -> npt.NDArray[np.float64] | None: ...
    @property
    def method(self) -> str: ...
    @property
    def outputs(self) -> _OutputsLike | None: ...
    @property
    def memory_limit(self) -> float: ...
    @property
    def speed(self) -> _SpeedLike | None: ...

# gearsim.SpeedProfile: its kind and parameters in rev/min, s and Hz.
class _SpeedLike(Protocol):
    @property
    def kind(self) -> str: ...
    @property
    def rpm(self) -> tuple[float, ...]: ...
    @property
    def times(self) -> tuple[float, ...]: ...
    @property
    def frequency(self) -> float: ...

def check_speed(speed: _SpeedLike) -> None: ...  # raises on a bad range, naming the parameter
def speed_profile_at(
    speed: _SpeedLike | None, pinion_speed: float, t: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...  # Theta(t) (rad), Omega(t) (rad/s)
def speed_time_at(speed: _SpeedLike | None, pinion_speed: float, angles: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
def check_case(case: _CaseLike) -> float: ...
def case_notes(case: _CaseLike) -> list[str]: ...  # the model limits the run meets, as warnings
def simulate(case: _CaseLike) -> dict[str, Any]: ...
def simulate_many(cases: list[_CaseLike], n_threads: int | None = None) -> list[dict[str, Any] | BaseException]: ...
def pair_stiffness_curve(
    pinion: _GearLike, wheel: _GearLike, system: _SystemLike, crack: _CrackLike | None = None
) -> list[tuple[float, float, npt.NDArray[np.float64]]]: ...
def gear_geometry(gear: _GearLike) -> dict[str, Any]: ...  # floats, and fillet_coefficients: list[float]
def pair_geometry(pinion: _GearLike, wheel: _GearLike) -> dict[str, Any]: ...
def pair_stiffness(
    pinion: _GearLike,
    wheel: _GearLike,
    positions: npt.NDArray[np.float64],
    root_model: str,
    crack: _CrackLike | None = None,
) -> dict[str, npt.NDArray[np.float64]]: ...
def mesh_stiffness(
    pinion: _GearLike,
    wheel: _GearLike,
    points_per_mesh: int,
    root_model: str,
    crack: _CrackLike | None = None,
    faults: Sequence[_FaultLike] = ...,
) -> dict[str, npt.NDArray[Any]]: ...
def crack_geometry(pinion: _GearLike, wheel: _GearLike, root_model: str, crack: _CrackLike) -> dict[str, float]: ...
def iso6336(pinion: _GearLike, wheel: _GearLike) -> dict[str, float]: ...
def analytic_signal(x: npt.NDArray[np.float64]) -> npt.NDArray[np.complex128]: ...
def amplitude_spectrum(
    x: npt.NDArray[np.float64], fs: float, window: str, detrend: bool
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def envelope_spectrum(
    x: npt.NDArray[np.float64], fs: float, band: tuple[float, float] | None, kind: str, window: str
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def spectral_kurtosis(
    x: npt.NDArray[np.float64], fs: float, nperseg: int, hop: int | None, window: str, correct_bias: bool
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], int, float]: ...
def cepstrum(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def prewhiten(x: npt.NDArray[np.float64], eps: float) -> npt.NDArray[np.float64]: ...
def tsa(x: npt.NDArray[np.float64], fs: float, rotation_frequency: float) -> tuple[npt.NDArray[np.float64], int, bool]: ...
def decompose(
    x: npt.NDArray[np.float64],
    fs: float,
    mesh_frequency: float,
    rotation_frequency: float,
    harmonics: int,
    shaft_harmonics: int,
    sidebands: int,
) -> dict[str, Any]: ...
def indicators(
    x: npt.NDArray[np.float64],
    fs: float,
    mesh_frequency: float,
    rotation_frequency: float,
    sidebands: int,
    baseline_variance: float | None = None,
) -> dict[str, Any]: ...  # floats, and revolutions: int
def spwvd(
    x: npt.NDArray[np.float64],
    fs: float,
    g: npt.NDArray[np.float64],
    h: npt.NDArray[np.float64],
    n_freqs: int,
    hop: int,
    first_row: int,
    last_row: int,
    memory_limit: float,
    n_threads: int | None = None,
    single: bool = False,
) -> tuple[npt.NDArray[np.float64] | npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.uintp]]: ...
def stransform(
    x: npt.NDArray[np.float64],
    lo: int,
    hi: int,
    gamma: float,
    hop: int,
    memory_limit: float,
    n_threads: int | None = None,
    single: bool = False,
) -> npt.NDArray[np.complex128] | npt.NDArray[np.complex64]: ...
def cwt(
    x: npt.NDArray[np.float64],
    fs: float,
    freqs: npt.NDArray[np.float64],
    omega0: float,
    normalization: str,
    hop: int,
    memory_limit: float,
    n_threads: int | None = None,
    single: bool = False,
    morse: tuple[float, float] | None = None,
) -> npt.NDArray[np.complex128] | npt.NDArray[np.complex64]: ...
def istransform(values: npt.NDArray[np.complex128], n: int) -> npt.NDArray[np.float64]: ...

# Read-only members of gearsim.ToothErrors (a frozen dataclass).
class _ToothErrorsLike(Protocol):
    @property
    def profile_slope(self) -> float | tuple[float, ...]: ...
    @property
    def profile_form(self) -> float | tuple[float, ...]: ...
    @property
    def single_pitch(self) -> float | tuple[float, ...]: ...
    @property
    def runout(self) -> float | tuple[float, float]: ...
    @property
    def seed(self) -> int: ...
    @property
    def grade(self) -> int | None: ...
    @property
    def rounded(self) -> bool: ...

def iso1328(teeth: int, module: float, face_width: float, grade: int, helix_angle: float, rounded: bool) -> dict[str, Any]: ...
def check_tooth_errors(errors: _ToothErrorsLike) -> None: ...  # raises on a bad range
def tooth_error_table(
    errors: _ToothErrorsLike, teeth: int, module: float, face_width: float, gear_index: int
) -> dict[str, Any]: ...  # arrays (m, rad), floats, and tolerances: dict or None
# The loaded static transmission error (docs/real_gears.md §7).
def static_transmission_error(
    pinion: _GearLike,
    wheel: _GearLike,
    torque: float,
    points_per_mesh: int,
    revolution: bool | str | None,
    root_model: str,
    crack: _CrackLike | None = None,
    faults: Sequence[_FaultLike] = ...,
) -> dict[str, Any]: ...  # arrays per position and (positions, slots), force: float, warnings: list[str]
def transmission_error_map(
    pinion: _GearLike,
    wheel: _GearLike,
    torques: Sequence[float],
    modifications: Sequence[_ModificationLike | None],
    points_per_mesh: int,
    revolution: bool | str | None,
    root_model: str,
    crack: _CrackLike | None = None,
    faults: Sequence[_FaultLike] = ...,
) -> dict[str, Any]: ...  # peak_to_peak, mean: (modifications, torques) arrays; warnings: list[str]
def linear_model(
    pinion: _GearLike, wheel: _GearLike, system: _SystemLike, mesh_stiffness: float | None = None
) -> dict[str, Any]: ...  # mass, damping, mesh, coupling, bearing (8 x 8), mesh_direction, mesh_stiffness, mesh_damping
def check_design_torque(torque: float) -> None: ...
def relief_design_bounds(
    pinion: _GearLike, wheel: _GearLike, max_length: float | None, max_relief: float | None
) -> tuple[float, float | None, list[str]]: ...  # m, m, warnings
def iso_minimum_backlash(pinion: _GearLike, wheel: _GearLike) -> float: ...  # m, the whole gap
def check_torque(pinion: _GearLike, wheel: _GearLike, name: str, torque: float) -> list[str]: ...  # N mm warnings
def kurtogram(
    x: npt.NDArray[np.float64], levels: int | None = None, clip: bool = True
) -> tuple[int, npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...  # levels, level per row, (rows, 3 2^levels)
def kurtogram_cell(
    x: npt.NDArray[np.float64], levels: int, row: int, cell: int
) -> tuple[npt.NDArray[np.complex128], int, float]: ...  # values, decimation factor, input index of output 0
def fault_bands(
    rotation_frequency: float,
    teeth_in: int,
    teeth_out: int,
    harmonics: Sequence[int],
    sidebands: Sequence[int],
    width: float | None,
    domain: str,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    list[str],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
]: ...  # centres, lows, highs, labels, groups, harmonics, signed sidebands
def band_metrics(
    frequency: npt.NDArray[np.float64],
    amplitude: npt.NDArray[np.float64],
    low: npt.NDArray[np.float64],
    high: npt.NDArray[np.float64],
    window: str,
    n: int,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], float]: ...
def order_track(
    x: npt.NDArray[np.float64],
    fs: float,
    speed: npt.NDArray[np.float64] | None,
    tacho: npt.NDArray[np.float64] | None,
    pulses_per_revolution: int,
    samples_per_revolution: int | None,
    memory_limit: float,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], int, int, float]: ...  # values, time s, first step, spr, min cut-off Hz
def check_order(order: float, samples_per_revolution: int) -> None: ...
def estimate_speed(
    x: npt.NDArray[np.float64],
    fs: float,
    order: float,
    band: tuple[float, float] | None,
    initial_rpm: float | None,
    rpm_range: tuple[float, float] | None,
    memory_limit: float,
) -> dict[str, Any]: ...  # rpm, valid, ridge_time, ridge_rpm, band, nperseg, taps
