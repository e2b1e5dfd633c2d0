"""Tip-relief design: the relief, the same on both gears, that minimises the peak-to-peak
loaded static transmission error at a torque (docs/real_gears.md §7.4)."""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from .. import _validate as v
from .._progress import bar as _bar
from ..errors import ParameterTypeError
from .geometry import GearPair
from .mesh import pair_stiffness
from .modification import ReliefShape, ToothModification

__all__ = ["design_tip_relief"]

# the search grid: 51 values of each bound, steps of 2 % of the C_a range and 1.8 % of
# g_alpha (2 % of the L_a range)
_GRID = 51
# Nelder-Mead runs from this many of the best grid points
_STARTS = 4
# each of them evaluates at most this many reliefs
_MAXFEV = 400
# a progress bar appears once a search has run this long (s)
_PROGRESS_DELAY = 1.0


def _bounds(pair: GearPair, max_length: object, max_relief: object) -> tuple[float, float | None]:
    """The largest relief length (m; default the long relief (eps_alpha - 1) p_b) and amount
    (m, or None: no cap) the search may return, checked by the kernel."""
    length = None if max_length is None else v.number("max_length", max_length)
    amount = None if max_relief is None else v.number("max_relief", max_relief)
    length, amount, warnings = _core.relief_design_bounds(pair.pinion, pair.wheel, length, amount)
    v.warn_validity(warnings)
    return length, amount


def _unique(points: np.ndarray) -> np.ndarray:
    """The rows of ``points`` once each, in the order of their first occurrence (so the first
    best of a tie is the one the full list would give): clipping at a bound repeats them."""
    _, first = np.unique(points, axis=0, return_index=True)
    return points[np.sort(first)]


def design_tip_relief(
    pair: GearPair,
    torque: float,
    *,
    shape: ReliefShape = "linear",
    points_per_mesh: int = 200,
    max_length: float | None = None,
    max_relief: float | None = None,
    progress: bool = True,
) -> ToothModification:
    """The tip relief, the same on both gears, that minimises the peak-to-peak LSTE at a torque.

    The search is over the amount C_a and the length L_a (Harris 1958: relief sized for one
    load flattens the transmission error there), C_a in [0, C_max], C_max = 3 F / k_min or
    ``max_relief`` if smaller, and L_a in [0.1 g_alpha, ``max_length``], with F = T / r_b1,
    k_min the smallest single-pair stiffness along the path of contact and g_alpha the path
    of contact:

    1. a grid of 51 values of C_a (steps of 2 % of C_max) by the lengths 0.1 g_alpha,
       0.118 g_alpha, ... (steps of 1.8 % of g_alpha) up to ``max_length``, and
       ``max_length`` itself;
    2. from each of the four best grid points more than two steps apart (the objective has
       many shallow dents), a 21 x 21 grid over the neighbouring cells, then Nelder-Mead
       (scipy.optimize) within the same bounds from its best point; the best end wins.

    Both stages use the same positions: those of :func:`~gearsim.static_transmission_error`
    with its automatic span, one mesh period of ``points_per_mesh`` points for identical
    teeth, a pinion (wheel) revolution when the pinion's (wheel's) teeth have deviations, the
    hunting period lcm(Z1, Z2) when both have. The objective, max - min over the grid, is
    not smooth, so the optimum is a grid optimum; a finer grid moves it slightly
    (docs/real_gears.md §7.4).

    Parameters
    ----------
    pair : GearPair
        Its deviations are kept; its own modifications are ignored. The relief is designed for
        sound teeth: there is no ``faults=`` (check a design on a faulty pair with
        :func:`harris_map`).
    torque : float
        Design pinion torque (N m), finite and > 0.
    shape : {"linear", "parabolic"}
    points_per_mesh : int, default 200
    max_length : float, optional
        Longest relief the search may return (m, along the line of action), 0 < max_length
        <= g_alpha. Default: the long relief (eps_alpha - 1) p_b, which ends at the highest
        (pinion) or lowest (wheel) point of single-tooth contact. A longer relief reaches
        into single contact, where one pair carries the whole load: it flattens the LSTE at
        the design torque a little more (at high torque the unbounded optimum runs far into
        single contact) at the price of a shorter loaded profile, a larger transmission error
        away from the design torque and more material removed, which designers do not accept.
        Pass ``pair.contact_end - pair.contact_start`` for the unbounded search. Below
        0.1 g_alpha only ``max_length`` itself is tried.
    max_relief : float, optional
        Largest relief amount C_a (m), > 0; warns above 5 % of the module (mm given for m?).
        Default 3 F / k_min, three times the single-pair deflection at the softest point.
    progress : bool, default True
        Show a tqdm bar (on a terminal, when tqdm is installed) counting the reliefs solved,
        once the search has run for a second.

    Returns
    -------
    ToothModification
        Tip relief only (no root relief), for both gears.

    Raises
    ------
    gearsim.errors.ParameterError
        A torque not finite and > 0, ``max_length`` or ``max_relief`` out of range, a bad
        ``shape`` or grid.
    gearsim.errors.ParameterTypeError
        A parameter of the wrong type (``progress`` not a bool).

    Warns
    -----
    gearsim.errors.ValidityWarning
        A torque in N mm (see :func:`static_transmission_error`), ``max_relief`` above 5 % of
        the module.

    Examples
    --------
    >>> import gearsim
    >>> pair = gearsim.GearPair.paper()
    >>> m = gearsim.design_tip_relief(pair, 20.0)
    >>> round(m.tip_relief * 1e6, 2), round(m.tip_relief_length * 1e3, 2)  # um, mm
    (3.99, 3.02)
    >>> h = gearsim.harris_map(pair, [20.0], [m])
    >>> bool(h.peak_to_peak[0, 0] < 0.25e-6)
    True
    >>> m = gearsim.design_tip_relief(pair, 20.0, max_length=2e-3, max_relief=3e-6)
    >>> round(m.tip_relief * 1e6, 2), round(m.tip_relief_length * 1e3, 2)  # um, mm: both capped
    (3.0, 2.0)
    """
    try:
        from scipy.optimize import minimize
    except ImportError:
        raise ImportError("design_tip_relief needs scipy (its Nelder-Mead search): pip install scipy") from None
    if not isinstance(pair, GearPair):
        raise ParameterTypeError(f"pair must be a gearsim.GearPair, got {type(pair).__name__}")
    t = v.number("torque", torque)
    _core.check_design_torque(t)
    v.warn_validity(_core.check_torque(pair.pinion, pair.wheel, "torque", t))
    v.option("shape", shape)
    n = v.count("points_per_mesh", points_per_mesh)
    length, amount = _bounds(pair, max_length, max_relief)
    if not isinstance(progress, bool):
        raise ParameterTypeError(f"progress must be a bool, got {type(progress).__name__} {progress!r}")
    path = pair.contact_end - pair.contact_start
    k_min = float(pair_stiffness(pair, np.linspace(pair.contact_start, pair.contact_end, 201)).total.min())
    c_max = 3.0 * t / pair.pinion.base_radius / k_min
    if amount is not None:
        c_max = min(c_max, amount)

    def peak_to_peak(mods: list[ToothModification]) -> np.ndarray:
        # revolution None: the span after which the pair's deviations repeat
        out = _core.transmission_error_map(pair.pinion, pair.wheel, [t], mods, n, None, "block")["peak_to_peak"][:, 0]
        bar.update(len(mods))
        return out

    # x = (C_a / c_max, L_a / g_alpha): both of order 1 for the simplex
    def relief(x: np.ndarray) -> ToothModification:
        return ToothModification(tip_relief=float(x[0]) * c_max, tip_relief_length=float(x[1]) * path, shape=shape)

    top = length / path
    lo, hi = np.array([0.0, min(0.1, top)]), np.array([1.0, top])
    amounts, lengths = np.linspace(0.0, 1.0, _GRID), np.linspace(0.1, 1.0, _GRID)
    step = np.array([amounts[1], lengths[1] - lengths[0]])
    # the grid lines of the unbounded search up to the cap, and the cap itself (at high load
    # the best relief runs into it)
    lengths = lengths[lengths <= top * (1.0 + 1e-12)]
    if lengths.size == 0 or not math.isclose(lengths[-1], top, rel_tol=1e-12):
        lengths = np.append(lengths, top)
    grid = np.array([(a, b) for a in amounts for b in lengths])
    local = np.linspace(-1.0, 1.0, 21)
    bar = _bar(progress, grid.shape[0] + _STARTS * (local.size ** 2 + _MAXFEV), desc="gearsim design_tip_relief",
               unit="relief", delay=_PROGRESS_DELAY)
    try:
        ptp = peak_to_peak([relief(x) for x in grid])
        # The objective is jagged (each grid position that changes its active pair set makes a
        # kink), so Nelder-Mead stops in the first dent it finds: start it from the best grid
        # points that are more than two steps apart, and keep the best end.
        starts: list[np.ndarray] = []
        for i in np.argsort(ptp, kind="stable"):
            if all(np.any(np.abs(grid[i] - s0) > 2.0 * step) for s0 in starts):
                starts.append(grid[i])
            if len(starts) == _STARTS:
                break
        best_x, best_f = grid[int(np.argmin(ptp))], float(ptp.min())
        free = hi > lo  # the length is fixed when max_length is below 0.1 g_alpha
        for x0 in starts:
            # a finer grid over the neighbouring cells finds the deepest dent near the start,
            # then a simplex of a tenth of a cell polishes it
            fine = _unique(np.clip([x0 + step * (a, b) for a in local for b in local], lo, hi))
            bar.update(local.size ** 2 - fine.shape[0])
            x1 = fine[int(np.argmin(peak_to_peak([relief(x) for x in fine])))]

            def at(z: np.ndarray, x1: np.ndarray = x1) -> np.ndarray:
                x = x1.copy()
                x[free] = z
                return x

            simplex = np.clip([x1, x1 + (0.1 * step[0], 0.0), x1 + (0.0, 0.1 * step[1])], lo, hi)[: free.sum() + 1, free]
            result = minimize(lambda z: float(peak_to_peak([relief(at(z))])[0]), x1[free], method="Nelder-Mead",
                              bounds=list(zip(lo[free], hi[free])),
                              options={"initial_simplex": simplex, "xatol": 1e-6, "fatol": 1e-14, "maxfev": _MAXFEV})
            bar.update(max(_MAXFEV - result.nfev, 0))
            if result.fun < best_f:
                best_x, best_f = at(result.x), float(result.fun)
    finally:
        bar.close()
    return relief(np.clip(best_x, lo, hi))
