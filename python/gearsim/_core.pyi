"""Type stubs of the compiled core (hand-written; checked by mypy.stubtest in the tests)."""

from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "amplitude_spectrum",
    "analytic_signal",
    "cwt",
    "decompose",
    "indicators",
    "istransform",
    "spwvd",
    "stransform",
    "tsa",
    "build_profile",
    "crack_geometry",
    "gear_geometry",
    "iso6336",
    "mesh_stiffness",
    "pair_geometry",
    "pair_stiffness",
    "pair_stiffness_curve",
    "simulate",
]

__version__: str

class _GearLike(Protocol):
    teeth: int
    module: float
    face_width: float
    bore_radius: float
    pressure_angle: float
    youngs_modulus: float
    poisson_ratio: float
    addendum_coefficient: float
    dedendum_coefficient: float
    tip_radius_coefficient: float

class _CrackLike(Protocol):
    depth: float
    angle: float
    tooth: int
    gear: str
    measured_from: str

class _SystemLike(Protocol):
    pinion_mass: float
    wheel_mass: float
    pinion_inertia: float
    wheel_inertia: float
    motor_inertia: float
    load_inertia: float
    bearing_stiffness: float
    bearing_damping: float
    motor_coupling_stiffness: float
    load_coupling_stiffness: float
    motor_coupling_damping: float
    load_coupling_damping: float
    motor_torque: float
    pinion_speed: float
    mesh_damping: str
    mesh_damping_ratio: float
    friction_coefficient: float
    friction_split: str
    backlash: float
    contact_gated_damping: bool
    deadzone_on: str
    radius: str
    load: str
    tvms: str
    rectangular_pair_stiffness: float
    root_model: str

def build_profile() -> str: ...
def simulate(
    pinion: _GearLike,
    wheel: _GearLike,
    system: _SystemLike,
    crack: _CrackLike | None,
    fs: float,
    first: int,
    count: int,
    rtol: float,
    atol: npt.NDArray[np.float64] | None = None,
    max_steps: int = 100000000,
    initial_state: npt.NDArray[np.float64] | None = None,
    method: str = "auto",
) -> dict[str, Any]: ...
def pair_stiffness_curve(
    pinion: _GearLike, wheel: _GearLike, system: _SystemLike, crack: _CrackLike | None = None
) -> list[tuple[float, float, npt.NDArray[np.float64]]]: ...
def gear_geometry(gear: _GearLike) -> dict[str, float]: ...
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
) -> dict[str, npt.NDArray[Any]]: ...
def crack_geometry(pinion: _GearLike, wheel: _GearLike, root_model: str, crack: _CrackLike) -> dict[str, float]: ...
def iso6336(pinion: _GearLike, wheel: _GearLike) -> dict[str, float]: ...
def analytic_signal(x: npt.NDArray[np.float64]) -> npt.NDArray[np.complex128]: ...
def amplitude_spectrum(
    x: npt.NDArray[np.float64], fs: float, window: str, detrend: bool
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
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
) -> dict[str, float]: ...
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
