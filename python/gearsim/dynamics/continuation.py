"""Frequency response of the 8-DOF model by continuation in speed: each speed starts from the
previous one's end state, as in a run-up or run-down test, so that jumps and hysteresis of the
backlash nonlinearity appear (docs/dynamics.md §19)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _progress
from .. import _validate as v
from ..errors import ParameterError, ParameterTypeError
from .modal import lever_radii, modes
from .response import _STATES
from .simulation import simulate
from .system import System

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["FrequencyResponse", "frequency_response"]

#: The quantities of each speed, with their units.
QUANTITIES = {"dte_rms": "m", "dte_peak_to_peak": "m", "dte_mean": "m", "dynamic_factor": "1",
              "contact_loss_fraction": "1", "back_contact_fraction": "1"}
_DIRECTIONS = ("up", "down", "both")


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """The steady response at each pinion speed ``rpm`` (rev/min, ascending) of one sweep
    direction, or of both (``direction="both"``: then every quantity has shape (2, n), rows
    up and down, and ``.up`` / ``.down`` hold the two branches).

    dte_rms, dte_peak_to_peak, dte_mean
        Of the dynamic transmission error u (the mesh deflection, m) over the recorded
        revolutions: the RMS of u minus its mean, its peak-to-peak and its mean.
    dynamic_factor
        Largest mesh force over the static one T_m / r_p (the lever radius).
    contact_loss_fraction, back_contact_fraction
        Share of the samples with the teeth apart (|u| <= b) and on their back flanks
        (u < -b), at ``samples_per_mesh`` samples a mesh period.
    """

    rpm: np.ndarray
    direction: str
    dte_rms: np.ndarray
    dte_peak_to_peak: np.ndarray
    dte_mean: np.ndarray
    dynamic_factor: np.ndarray
    contact_loss_fraction: np.ndarray
    back_contact_fraction: np.ndarray
    settle_revolutions: np.ndarray
    record_revolutions: int
    samples_per_mesh: int
    up: FrequencyResponse | None = field(default=None, repr=False)
    down: FrequencyResponse | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        peak = self.dte_rms if self.dte_rms.ndim == 1 else self.dte_rms.max(axis=0)
        i = int(np.argmax(peak))
        return (f"FrequencyResponse({self.direction}, {self.rpm.size} speeds {self.rpm[0]:.0f}-{self.rpm[-1]:.0f} rpm; "
                f"DTE RMS peak {peak[i] * 1e6:.3f} um at {self.rpm[i]:.0f} rpm)")

    def jumps(self, tolerance: float = 0.05) -> list[dict[str, Any]]:
        """Where the response jumps.

        For ``direction="both"``: the speeds where the up and down branches differ, their DTE
        RMS by more than ``tolerance`` of the larger one (hysteresis), each with ``rpm``,
        ``up``, ``down`` (m) and the relative ``size``. For one direction: the neighbouring
        speeds between which the DTE RMS changes by more than 4 ``tolerance`` relative and
        by more than 5 times what a quadratic through the three speeds before predicts, or the
        contact regime changes (teeth apart at one speed, never at the other), each with
        ``rpm`` (the pair of speeds), ``before``, ``after`` and ``size``.

        Examples
        --------
        >>> import numpy as np, gearsim
        >>> s = gearsim.System.paper(mesh_damping_ratio=0.02, backlash=20e-6, transmission_error=((2.5e-6, 1, 0.0),))
        >>> fr = gearsim.frequency_response(s, np.arange(24000.0, 27001.0, 1000.0), direction="both")
        >>> [j["rpm"] for j in fr.jumps()]     # up and down differ: hysteresis
        [25000.0]
        """
        tol = v.real("tolerance", tolerance, "a relative tolerance > 0")
        if not tol > 0:
            raise ParameterError(f"tolerance = {tolerance} is out of range: a relative tolerance > 0")
        if self.up is not None and self.down is not None:
            a, b = self.up.dte_rms, self.down.dte_rms
            size = np.abs(a - b) / np.maximum(np.maximum(a, b), 1e-300)
            return [{"rpm": float(r), "up": float(x), "down": float(y), "size": float(s)}
                    for r, x, y, s in zip(self.rpm, a, b, size) if s > tol]
        order = np.arange(self.rpm.size) if self.direction == "up" else np.arange(self.rpm.size)[::-1]
        out = []
        y, n, lost = self.dte_rms[order], self.rpm[order], self.contact_loss_fraction[order] > 0
        for i in range(y.size - 1):
            change = abs(y[i + 1] - y[i]) / max(abs(y[i]), 1e-300)
            if i >= 2:
                predicted = np.polyval(np.polyfit(n[i - 2:i + 1], y[i - 2:i + 1], 2), n[i + 1])
                smooth = abs(y[i + 1] - predicted) <= 5 * abs(predicted - y[i])
            else:
                smooth = False
            if (change > 4 * tol and not smooth) or lost[i] != lost[i + 1]:
                out.append({"rpm": (float(n[i]), float(n[i + 1])), "before": float(y[i]), "after": float(y[i + 1]),
                            "size": float(change)})
        return out

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"rpm": self.rpm, "direction": self.direction}
        d.update({q: getattr(self, q) for q in QUANTITIES})
        d.update(settle_revolutions=self.settle_revolutions, record_revolutions=self.record_revolutions,
                 samples_per_mesh=self.samples_per_mesh)
        return d

    def to_xarray(self) -> Any:
        """The quantities as an ``xarray.Dataset`` along ``rpm`` (and ``branch`` for both
        directions), units in attrs."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        dims: tuple[str, ...] = ("rpm",) if self.dte_rms.ndim == 1 else ("branch", "rpm")
        coords: dict[str, Any] = {"rpm": self.rpm}
        if len(dims) == 2:
            coords["branch"] = ["up", "down"]
        ds = xr.Dataset({q: (dims, getattr(self, q), {"units": u}) for q, u in QUANTITIES.items()}, coords=coords,
                        attrs={"direction": self.direction, "record_revolutions": self.record_revolutions,
                               "samples_per_mesh": self.samples_per_mesh})
        ds["rpm"].attrs["units"] = "rev/min"
        return ds

    def plot(self, quantity: str = "dte_rms", ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """``quantity`` (default the DTE RMS, in um) against speed, both branches when swept
        both ways (up solid, down dashed), the jumps marked.

        Examples
        --------
        >>> import matplotlib
        >>> matplotlib.use("Agg")
        >>> import numpy as np, gearsim
        >>> fr = gearsim.frequency_response(gearsim.System.paper(), np.linspace(20000, 36000, 5))
        >>> fr.plot().get_ylabel()
        'dte_rms (um)'
        """
        from ..plot import _axes

        v.choice("quantity", quantity, tuple(QUANTITIES))
        scale, unit = (1e6, " (um)") if QUANTITIES[quantity] == "m" else (1.0, "")
        ax = _axes(ax)
        branches = [self] if self.up is None or self.down is None else [self.up, self.down]
        for b, style in zip(branches, ("-o", "--s")):
            ax.plot(b.rpm, getattr(b, quantity) * scale, style, ms=3, lw=1.0, label=f"sweep {b.direction}")
        for j in self.jumps():
            ax.axvline(j["rpm"] if not isinstance(j["rpm"], tuple) else sum(j["rpm"]) / 2, color="r", lw=0.6, ls=":")
        ax.set_xlabel("pinion speed (rpm)")
        ax.set_ylabel(quantity + unit)
        ax.legend(fontsize="small")
        return ax


def _grid(rpm: Any) -> np.ndarray:
    if isinstance(rpm, (str, bytes)) or not isinstance(rpm, (Sequence, np.ndarray)):
        raise ParameterTypeError(f"rpm must be a 1-D array of pinion speeds (rev/min), got {type(rpm).__name__} {rpm!r}")
    grid = np.asarray(rpm, dtype=float)
    if grid.ndim != 1 or grid.size < 2:
        raise ParameterError(f"rpm = {grid.tolist()!r} is out of range: at least 2 pinion speeds (rev/min)")
    if not (np.all(np.isfinite(grid)) and grid[0] > 0 and np.all(np.diff(grid) > 0)):
        raise ParameterError(f"rpm = {grid.tolist()!r} is out of range: finite speeds > 0 rev/min, strictly increasing")
    return grid


def _forcing_period(system: System, crack: Any, faults: Sequence[Any]) -> int:
    """Mesh periods after which the forcing repeats tooth for tooth: 1 for ideal teeth, the
    hunting period lcm(Z1, Z2) when a crack, a fault or a tooth's own errors single teeth out."""
    pair = system.pair
    specific = crack is not None or len(faults) > 0 or pair.pinion.errors is not None or pair.wheel.errors is not None
    return math.lcm(pair.pinion.teeth, pair.wheel.teeth) if specific else 1


def _branch(system: System, grid: np.ndarray, direction: str, settle: float | None, turns_given: int | None,
            record: int, spm: int, crack: Any, faults: tuple[Any, ...], period: int, bar: Any) -> FrequencyResponse:
    z1 = system.pair.pinion.teeth
    static_force = system.motor_torque / lever_radii(system)[0]
    speeds = grid if direction == "up" else grid[::-1]
    rows: list[tuple[float, ...]] = []
    settled = []
    state = None
    previous = 0.0
    for i, rpm in enumerate(speeds):
        fm = z1 * rpm / 60.0
        # whole forcing periods of settling (twice as long from the static start), then the record
        wanted = turns_given * z1 if turns_given is not None else (settle or 0.0) * fm
        periods = max(1, math.ceil(wanted * (2.0 if state is None else 1.0) / period)) * period
        n_record = record * z1
        fs = spm * fm
        if state is not None:
            state = state.copy()
            state[8:] *= rpm / previous  # the relative rates keep their shape in mesh-phase time
        r = simulate(system.replace(pinion_rpm=float(rpm)), duration=(n_record * spm + 1) / fs, fs=fs,
                     transient=periods / fm, initial_state=state, crack=crack, faults=faults,
                     outputs=_STATES + ("mesh_force", "mesh_deflection"))
        u = r.mesh_deflection[:-1]
        b = r.system.backlash
        rows.append((float(np.sqrt(np.mean((u - u.mean()) ** 2))), float(u.max() - u.min()), float(u.mean()),
                     float(r.mesh_force[:-1].max() / static_force), float(np.mean(np.abs(u) <= b)) if b > 0 else 0.0,
                     float(np.mean(u < -b))))
        settled.append(periods / z1)
        state, previous = r.states[-1], rpm
        bar.update(1)
    table = np.array(rows if direction == "up" else rows[::-1]).T
    turns = np.array(settled if direction == "up" else settled[::-1])
    return FrequencyResponse(grid, direction, dte_rms=table[0], dte_peak_to_peak=table[1], dte_mean=table[2],
                             dynamic_factor=table[3], contact_loss_fraction=table[4], back_contact_fraction=table[5],
                             settle_revolutions=turns, record_revolutions=record, samples_per_mesh=spm)


def frequency_response(system: System, rpm: Any, *, direction: str = "up", settle_revolutions: int | None = None,
                       record_revolutions: int | None = None, samples_per_mesh: int = 64, crack: Any = None,
                       faults: Sequence[Any] = (), client: Any = None, progress: bool = True) -> FrequencyResponse:
    """The steady response over a grid of pinion speeds by continuation (docs/dynamics.md §19).

    The first speed starts from the static equilibrium; each next speed starts from the state
    the previous one ended in, its positions kept and its rates scaled by the speed ratio. Each
    run settles for whole forcing periods (mesh periods, or hunting periods when a crack, a
    fault or per-tooth errors make the forcing tooth-specific), so that it ends at mesh phase 0
    where the next run starts, then records ``record_revolutions`` pinion revolutions. Sweeping
    up and down (``direction="both"``) shows the hysteresis of the backlash nonlinearity.

    Parameters
    ----------
    system : System
        The model; its own speed is replaced by each grid speed.
    rpm : array_like
        Pinion speeds (rev/min), > 0, strictly increasing (``"down"`` runs them in reverse).
    direction : {"up", "down", "both"}
    settle_revolutions : int, optional
        Pinion revolutions of settling at each speed (>= 1), rounded up to whole forcing
        periods; default ten time constants of the slowest elastic mode of
        :func:`gearsim.modes` (25 ms for the paper pair, 10 revolutions at 24 krpm). The
        first speed, which starts from the static equilibrium, settles twice as long.
    record_revolutions : int, optional
        Pinion revolutions recorded at each speed (>= 1); default one hunting period,
        lcm(Z1, Z2) / Z1 revolutions (6 for 25/30).
    samples_per_mesh : int
        Samples per mesh period of the record (>= 8).
    crack, faults
        As for :func:`gearsim.simulate`.
    client : dask.distributed.Client, optional
        With ``direction="both"``, runs the two branches as two tasks on the cluster.
    progress : bool
        A progress bar over the speeds (tqdm, when installed and on a terminal).

    Examples
    --------
    >>> import numpy as np, gearsim
    >>> fr = gearsim.frequency_response(gearsim.System.paper(), [24000.0, 27500.0, 31500.0, 38000.0])
    >>> (fr.dte_rms * 1e6).round(2).tolist()     # DTE RMS (um): the mesh resonance near 28 krpm
    [0.93, 1.11, 0.95, 0.51]
    """
    if not isinstance(system, System):
        raise ParameterTypeError(f"system must be a gearsim.System, got {type(system).__name__}")
    grid = _grid(rpm)
    v.choice("direction", direction, _DIRECTIONS)
    spm = v.integer("samples_per_mesh", samples_per_mesh, 8)
    settle = None
    turns = None if settle_revolutions is None else v.integer("settle_revolutions", settle_revolutions, 1)
    if turns is None:
        settle = modes(system).settling_time
    period = _forcing_period(system, crack, faults)
    z1 = system.pair.pinion.teeth
    record = math.lcm(z1, system.pair.wheel.teeth) // z1 if record_revolutions is None else \
        v.integer("record_revolutions", record_revolutions, 1)
    if period > 1 and (record * z1) % period:
        raise ParameterError(f"record_revolutions = {record} is out of range: a multiple of "
                             f"{period // math.gcd(period, z1)} revolutions (the hunting period), as the forcing "
                             f"repeats only after it")
    faults = tuple(faults)
    branches = ("up", "down") if direction == "both" else (direction,)
    if client is not None and len(branches) == 2:
        futures = [client.submit(_branch, system, grid, d, settle, turns, record, spm, crack, faults, period,
                                 _progress.bar(False, 0, desc="", unit=""), pure=False) for d in branches]
        results = client.gather(futures)
    else:
        bar = _progress.bar(progress, grid.size * len(branches), desc="frequency response", unit="speed", delay=1.0)
        try:
            results = [_branch(system, grid, d, settle, turns, record, spm, crack, faults, period, bar) for d in branches]
        finally:
            bar.close()
    if len(results) == 1:
        return results[0]
    up, down = results
    stack = {q: np.vstack([getattr(up, q), getattr(down, q)]) for q in QUANTITIES}
    return FrequencyResponse(grid, "both", settle_revolutions=np.vstack([up.settle_revolutions, down.settle_revolutions]),
                             record_revolutions=record, samples_per_mesh=spm, up=up, down=down, **stack)
