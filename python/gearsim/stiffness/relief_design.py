"""Tip-relief design: the relief, the same on both gears, that minimises the peak-to-peak
loaded static transmission error at a torque (docs/real_gears.md §7.4)."""

from __future__ import annotations

import numpy as np

from .. import _core
from .. import _validate as v
from ..errors import ParameterTypeError
from .geometry import GearPair
from .mesh import pair_stiffness
from .modification import ReliefShape, ToothModification
from .transmission_error import _span

__all__ = ["design_tip_relief"]

# the search grid: 51 values of each bound, steps of 2 % of the C_a range and 1.8 % of
# g_alpha (2 % of the L_a range)
_GRID = 51
# Nelder-Mead runs from this many of the best grid points
_STARTS = 4


def design_tip_relief(
    pair: GearPair,
    torque: float,
    *,
    shape: ReliefShape = "linear",
    points_per_mesh: int = 200,
) -> ToothModification:
    """The tip relief, the same on both gears, that minimises the peak-to-peak LSTE at a torque.

    The search is over the amount C_a and the length L_a (Harris 1958: relief sized for one
    load flattens the transmission error there):

    1. a grid of 51 x 51 values, C_a in [0, 3 F / k_min] and L_a in [0.1, 1] g_alpha, with
       F = T / r_b1, k_min the smallest single-pair stiffness along the path of contact and
       g_alpha the path of contact (steps of 2 % of the C_a range and 1.8 % of g_alpha);
    2. from each of the four best grid points more than two steps apart (the objective has
       many shallow dents), a 21 x 21 grid over the neighbouring cells, then Nelder-Mead
       (scipy.optimize) within the same bounds from its best point; the best end wins.

    Both stages use the same positions: those of :func:`~gearsim.static_transmission_error` with its
    automatic span, one mesh period of ``points_per_mesh`` points for identical teeth, a
    pinion (wheel) revolution when the pinion's (wheel's) teeth have deviations, the hunting
    period lcm(Z1, Z2) when both have. The objective,
    max - min over the grid, is not smooth, so the optimum is a grid optimum; a finer grid
    moves it slightly (docs/real_gears.md §7.4).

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

    Returns
    -------
    ToothModification
        Tip relief only (no root relief), for both gears.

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
    periods = _span(pair, None)
    path = pair.contact_end - pair.contact_start
    k_min = float(pair_stiffness(pair, np.linspace(pair.contact_start, pair.contact_end, 201)).total.min())
    c_max = 3.0 * t / pair.pinion.base_radius / k_min

    def peak_to_peak(mods: list[ToothModification]) -> np.ndarray:
        return _core.transmission_error_map(pair.pinion, pair.wheel, [t], mods, n, periods, "block")["peak_to_peak"][:, 0]

    # x = (C_a / c_max, L_a / g_alpha): both of order 1 for the simplex
    def relief(x: np.ndarray) -> ToothModification:
        return ToothModification(tip_relief=float(x[0]) * c_max, tip_relief_length=float(x[1]) * path, shape=shape)

    amounts, lengths = np.linspace(0.0, 1.0, _GRID), np.linspace(0.1, 1.0, _GRID)
    grid = np.array([(a, b) for a in amounts for b in lengths])
    ptp = peak_to_peak([relief(x) for x in grid])
    step = np.array([amounts[1], lengths[1] - lengths[0]])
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
    lo, hi = np.array([0.0, 0.1]), np.array([1.0, 1.0])
    local = np.linspace(-1.0, 1.0, 21)
    for x0 in starts:
        # a finer grid over the neighbouring cells finds the deepest dent near the start,
        # then a simplex of a tenth of a cell polishes it
        fine = np.clip([x0 + step * (a, b) for a in local for b in local], lo, hi)
        x1 = fine[int(np.argmin(peak_to_peak([relief(x) for x in fine])))]
        simplex = np.clip([x1, x1 + (0.1 * step[0], 0.0), x1 + (0.0, 0.1 * step[1])], lo, hi)
        result = minimize(lambda x: float(peak_to_peak([relief(x)])[0]), x1, method="Nelder-Mead",
                          bounds=list(zip(lo, hi)),
                          options={"initial_simplex": simplex, "xatol": 1e-6, "fatol": 1e-14, "maxfev": 400})
        if result.fun < best_f:
            best_x, best_f = result.x, float(result.fun)
    x = best_x
    return relief(np.clip(x, [0.0, 0.1], [1.0, 1.0]))
