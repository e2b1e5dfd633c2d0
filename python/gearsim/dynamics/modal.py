"""Natural frequencies, mode shapes and damped eigenvalues of the 8-DOF model linearised with
the teeth in contact, and its Campbell diagram (kernel ``src/dynamics/modal.rs``;
docs/dynamics.md §18)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from .system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["Modes", "modes", "Campbell", "campbell", "DOFS"]

#: The degrees of freedom, in the order of the shapes' rows (angles in rad, positions in m).
DOFS = ("phi_m", "phi_p", "phi_g", "phi_l", "x_p", "y_p", "x_g", "y_g")


def _xarray() -> Any:
    try:
        import xarray as xr
    except ImportError:
        raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
    return xr


def _match(shapes: np.ndarray, mass: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Which undamped mode each damped eigenvector belongs to: the largest modal assurance
    criterion |phi^T M v|^2 / (phi^T M phi v^H M v) on the displacement part, two eigenvalues
    per mode (a complex pair, or two real ones of an overdamped mode)."""
    disp = vectors[:8]
    overlap = np.abs(shapes.T @ mass @ disp) ** 2
    norm = np.real(np.einsum("ij,ik,kj->j", disp.conj(), mass, disp))
    mac = overlap / np.where(norm > 0, norm, 1.0)
    owner = np.full(vectors.shape[1], -1)
    free = np.full(8, 2)
    for flat in np.argsort(-mac, axis=None):
        mode, eig = divmod(int(flat), vectors.shape[1])
        if owner[eig] < 0 and free[mode] > 0:
            owner[eig] = mode
            free[mode] -= 1
    return owner


@dataclass(frozen=True, eq=False)
class Modes:
    """The modes of the linearised 8-DOF model.

    frequencies
        Undamped natural frequencies (Hz), ascending; the rigid-body rotation first, at 0.
    shapes
        Mass-normalised mode shapes, one column per mode (phi^T M phi = 1), rows in the order of
        :data:`DOFS` (angles in rad, positions in m, per sqrt(kg m^2)).
    mesh_energy, coupling_energy, bearing_energy
        Share of each mode's strain energy in the mesh spring, the two couplings and the four
        bearings (they add up to 1; 0 for the rigid mode).
    damping_ratios
        Of each mode, from the damped eigenvalues lambda it owns (matched by the shapes): a
        complex pair gives -Re lambda / |lambda|, an overdamped mode's two real eigenvalues
        -(l1 + l2) / (2 sqrt(l1 l2)) >= 1; the rigid mode has none (NaN, by definition).
    eigenvalues
        The 16 eigenvalues of the damped first-order system (1/s), with ``owner`` the mode each
        belongs to.
    mesh_stiffness, mesh_damping
        The linearisation's mesh stiffness (N/m) and damping (N s/m).
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    mesh_energy: np.ndarray
    coupling_energy: np.ndarray
    bearing_energy: np.ndarray
    damping_ratios: np.ndarray
    eigenvalues: np.ndarray
    owner: np.ndarray
    mesh_stiffness: float
    mesh_damping: float
    teeth: int

    def __repr__(self) -> str:
        rows = [f"Modes at K = {self.mesh_stiffness:.4g} N/m (mesh damping {self.mesh_damping:.4g} N s/m):",
                "  f (Hz)     mesh  coupling bearing  zeta"]
        for f, e, c, b, z in zip(self.frequencies, self.mesh_energy, self.coupling_energy, self.bearing_energy,
                                 self.damping_ratios):
            rows.append(f"  {f:9.1f}  {e:5.3f}  {c:5.3f}   {b:5.3f}   {z:5.3f}")
        return "\n".join(rows)

    @property
    def mesh_mode(self) -> int:
        """Index of the mode with the largest mesh strain-energy share."""
        return int(np.argmax(self.mesh_energy))

    def to_dict(self) -> dict[str, Any]:
        return {"frequencies": self.frequencies, "shapes": self.shapes, "mesh_energy": self.mesh_energy,
                "coupling_energy": self.coupling_energy, "bearing_energy": self.bearing_energy,
                "damping_ratios": self.damping_ratios, "eigenvalues": self.eigenvalues, "owner": self.owner,
                "mesh_stiffness": self.mesh_stiffness, "mesh_damping": self.mesh_damping, "dofs": list(DOFS)}

    def to_xarray(self) -> Any:
        """The modes as an ``xarray.Dataset`` along ``mode`` (and ``dof`` for the shapes)."""
        xr = _xarray()
        return xr.Dataset(
            {"frequency": ("mode", self.frequencies, {"units": "Hz"}),
             "shape": (("dof", "mode"), self.shapes),
             "mesh_energy": ("mode", self.mesh_energy), "coupling_energy": ("mode", self.coupling_energy),
             "bearing_energy": ("mode", self.bearing_energy), "damping_ratio": ("mode", self.damping_ratios)},
            coords={"mode": np.arange(8), "dof": list(DOFS)},
            attrs={"mesh_stiffness": self.mesh_stiffness, "mesh_damping": self.mesh_damping})

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """The mode shapes (each normalised to its largest entry) against the degrees of
        freedom, one line per elastic mode, labelled with its frequency and mesh share.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import gearsim
        >>> ax = gearsim.modes(gearsim.System.paper()).plot()
        >>> len(ax.get_legend().get_texts()), ax.get_xlabel()   # one line per elastic mode
        (7, 'degree of freedom')
        """
        from ..plot import _axes

        ax = _axes(ax)
        for i in range(1, 8):
            phi = self.shapes[:, i]
            ax.plot(DOFS, phi / np.abs(phi).max(), marker="o", lw=1.0,
                    label=f"{self.frequencies[i]:.0f} Hz, mesh {self.mesh_energy[i]:.2f}")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("degree of freedom")
        ax.set_ylabel("shape (normalised per mode)")
        ax.legend(fontsize="small", ncol=2)
        return ax


def _mesh_stiffness(value: Any) -> float | None:
    if isinstance(value, str):
        if value != "mean":
            raise ParameterError(f"mesh_stiffness = {value!r} is out of range: \"mean\" or a finite stiffness > 0 (N/m)")
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterTypeError(f"mesh_stiffness must be \"mean\" or a number (N/m), got {type(value).__name__} {value!r}")
    return float(value)


def modes(system: System, *, mesh_stiffness: float | str = "mean") -> Modes:
    """Natural frequencies, mass-normalised mode shapes, strain-energy shares and damping
    ratios of the 8-DOF model linearised about its nominal rotation (docs/dynamics.md §18).

    The teeth are in contact (backlash plays no part), friction is off, and the mesh is one
    spring of stiffness ``mesh_stiffness`` along the line of action with the damping the
    system's law gives at that stiffness.

    Parameters
    ----------
    system : System
        The model; its speed does not enter (the linearisation has no gyroscopic terms).
    mesh_stiffness : "mean" or float
        "mean": the healthy mesh stiffness averaged over a mesh period (as the simulation's
        damping law uses); or a stiffness (N/m), > 0.

    Returns
    -------
    Modes
        ``.frequencies`` (Hz), ``.shapes`` (8 x 8), ``.mesh_energy``, ``.damping_ratios``, ...

    Examples
    --------
    >>> import gearsim
    >>> m = gearsim.modes(gearsim.System.paper())
    >>> [round(float(f)) for f in m.frequencies]   # Hz
    [0, 461, 2840, 5385, 6118, 6794, 7342, 13121]
    >>> m.mesh_mode, round(float(m.mesh_energy[m.mesh_mode]), 2)
    (7, 0.83)
    """
    if not isinstance(system, System):
        raise ParameterTypeError(f"system must be a gearsim.System, got {type(system).__name__}")
    lin = _core.linear_model(system.pair.pinion, system.pair.wheel, system, _mesh_stiffness(mesh_stiffness))
    mass = lin["mass"]
    stiffness = lin["mesh"] + lin["coupling"] + lin["bearing"]
    root = 1.0 / np.sqrt(np.diag(mass))
    omega2, vectors = np.linalg.eigh(root[:, None] * stiffness * root[None, :])
    shapes = root[:, None] * vectors
    # the rigid rotation's eigenvalue is round-off about 0
    omega2 = np.where(np.arange(8) == 0, np.maximum(omega2, 0.0), omega2)
    shapes = shapes * np.sign(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(8)])
    strain = np.einsum("ij,ik,kj->j", shapes, stiffness, shapes)
    share = {}
    for part in ("mesh", "coupling", "bearing"):
        e = np.einsum("ij,ik,kj->j", shapes, lin[part], shapes)
        share[part] = np.where(np.arange(8) == 0, 0.0, e / np.where(strain > 0, strain, 1.0))
    inv = 1.0 / np.diag(mass)
    state = np.block([[np.zeros((8, 8)), np.eye(8)], [-inv[:, None] * stiffness, -inv[:, None] * lin["damping"]]])
    lam, vec = np.linalg.eig(state)
    owner = _match(shapes, mass, vec)
    zeta = np.full(8, np.nan)
    for i in range(1, 8):
        own = lam[owner == i]
        if own.size == 2 and np.all(np.abs(own.imag) > 0):
            zeta[i] = float(-own[0].real / abs(own[0]))
        elif own.size == 2:
            a, b = own.real
            zeta[i] = float(-(a + b) / (2.0 * np.sqrt(a * b)))
    order = np.argsort(lam.imag, kind="stable")
    return Modes(frequencies=np.sqrt(omega2) / (2 * np.pi), shapes=shapes, mesh_energy=share["mesh"],
                 coupling_energy=share["coupling"], bearing_energy=share["bearing"], damping_ratios=zeta,
                 eigenvalues=lam[order], owner=owner[order], mesh_stiffness=float(lin["mesh_stiffness"]),
                 mesh_damping=float(lin["mesh_damping"]), teeth=system.pair.pinion.teeth)


@dataclass(frozen=True, eq=False)
class Campbell:
    """The mesh-harmonic excitation lines h Z1 n / 60 (Hz) against the natural frequencies,
    over pinion speeds ``rpm`` (rev/min)."""

    rpm: np.ndarray
    modes: Modes
    harmonics: tuple[int, ...]

    def lines(self) -> np.ndarray:
        """Excitation frequency (Hz) of each harmonic (rows) at each speed (columns)."""
        return np.array(self.harmonics, dtype=float)[:, None] * self.modes.teeth * self.rpm[None, :] / 60.0

    def critical_speeds(self, harmonics: Any = (1, 2, 3), min_mesh_energy: float = 0.1) -> list[dict[str, Any]]:
        """Pinion speeds (rev/min) at which mesh harmonic h excites mode i, n = 60 f_i / (h Z1),
        for the modes with at least ``min_mesh_energy`` of their strain energy in the mesh
        (the mesh excites through the deflection only), sorted by speed; each a dict of
        ``rpm``, ``harmonic``, ``mode``, ``frequency`` (Hz), ``mesh_energy`` and whether it
        lies in the diagram's speed range.

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> c = gearsim.campbell(gearsim.System.paper(), np.linspace(0, 40000, 81))
        >>> [(round(s["rpm"]), s["harmonic"]) for s in c.critical_speeds()]
        [(10497, 3), (15745, 2), (31490, 1)]
        """
        hs = [v.integer("harmonics", h, 1) for h in (harmonics if not isinstance(harmonics, int) else (harmonics,))]
        floor = v.real("min_mesh_energy", min_mesh_energy, "a share between 0 and 1")
        if not 0.0 <= floor <= 1.0:
            raise ParameterError(f"min_mesh_energy = {min_mesh_energy} is out of range: a share between 0 and 1")
        m = self.modes
        out = []
        for i in range(1, 8):
            if m.mesh_energy[i] < floor:
                continue
            for h in hs:
                rpm = 60.0 * m.frequencies[i] / (h * m.teeth)
                out.append({"rpm": float(rpm), "harmonic": h, "mode": i, "frequency": float(m.frequencies[i]),
                            "mesh_energy": float(m.mesh_energy[i]),
                            "in_range": bool(self.rpm.min() <= rpm <= self.rpm.max())})
        return sorted(out, key=lambda s: s["rpm"])

    def to_dict(self) -> dict[str, Any]:
        return {"rpm": self.rpm, "harmonics": list(self.harmonics), "lines": self.lines(),
                "frequencies": self.modes.frequencies, "mesh_energy": self.modes.mesh_energy}

    def to_xarray(self) -> Any:
        """The excitation lines as an ``xarray.DataArray`` (harmonic x rpm), the modes in attrs."""
        xr = _xarray()
        return xr.DataArray(self.lines(), dims=("harmonic", "rpm"),
                            coords={"harmonic": list(self.harmonics), "rpm": self.rpm}, name="excitation_frequency",
                            attrs={"units": "Hz", "natural_frequencies": self.modes.frequencies.tolist(),
                                   "mesh_energy": self.modes.mesh_energy.tolist()})

    def plot(self, ax: matplotlib.axes.Axes | None = None, min_mesh_energy: float = 0.0) -> matplotlib.axes.Axes:
        """Mesh-harmonic lines against speed, the natural frequencies as horizontal lines (darker
        the larger their mesh share), and the critical speeds of the modes with at least
        ``min_mesh_energy`` of mesh strain energy marked.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> ax = gearsim.campbell(gearsim.System.paper(), np.linspace(0, 40000, 81)).plot()
        >>> ax.get_xlabel()
        'pinion speed (rpm)'
        """
        from ..plot import _axes

        ax = _axes(ax)
        for h, line in zip(self.harmonics, self.lines()):
            ax.plot(self.rpm, line, lw=1.0, label=f"{h} x mesh")
        for f, e in zip(self.modes.frequencies[1:], self.modes.mesh_energy[1:]):
            ax.axhline(f, color="k", lw=0.6 + 1.5 * e, alpha=0.25 + 0.75 * e)
        for s in self.critical_speeds(self.harmonics, max(min_mesh_energy, 0.1)):
            if s["in_range"]:
                ax.plot(s["rpm"], s["frequency"], "ro", ms=5)
        ax.set_xlim(self.rpm.min(), self.rpm.max())
        ax.set_ylim(0.0, 1.1 * max(self.lines().max(), self.modes.frequencies.max()))
        ax.set_xlabel("pinion speed (rpm)")
        ax.set_ylabel("frequency (Hz)")
        ax.legend(fontsize="small")
        return ax


def campbell(system: System, rpm: Any, *, harmonics: Any = (1, 2, 3, 4, 5), mesh_stiffness: float | str = "mean"
             ) -> Campbell:
    """The Campbell diagram of the linearised model: the mesh harmonics h Z1 n / 60 (Hz)
    against the natural frequencies of :func:`modes`, over pinion speeds ``rpm`` (rev/min,
    >= 0, increasing).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> c = gearsim.campbell(gearsim.System.paper(), np.linspace(0, 40000, 81))
    >>> c.lines().shape
    (5, 81)
    """
    speeds = np.asarray(rpm, dtype=float) if not isinstance(rpm, (str, bytes)) else None
    if speeds is None or speeds.ndim != 1 or speeds.size < 2:
        raise ParameterTypeError(f"rpm must be a 1-D array of at least 2 pinion speeds (rev/min), got {rpm!r}")
    if not (np.all(np.isfinite(speeds)) and speeds[0] >= 0 and np.all(np.diff(speeds) > 0)):
        raise ParameterError(f"rpm = {speeds.tolist()!r} is out of range: finite speeds >= 0 rev/min, increasing")
    hs = tuple(v.integer("harmonics", h, 1) for h in (harmonics if not isinstance(harmonics, int) else (harmonics,)))
    if not hs:
        raise ParameterError("harmonics = () is out of range: at least one mesh harmonic >= 1")
    return Campbell(speeds, modes(system, mesh_stiffness=mesh_stiffness), hs)
