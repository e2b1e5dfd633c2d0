"""The single-pair stiffness curve the dynamics interpolates, as returned by
:meth:`gearsim.System.pair_stiffness_curve`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PairStiffnessCurve"]


@dataclass(frozen=True, eq=False)
class PairStiffnessCurve:
    """Piecewise Chebyshev interpolant of one pair's stiffness over the path of contact.

    The healthy curve is one piece of degree 40 (it reproduces the quadrature to ~1e-12); a
    stage-1 crack is split where its limit line leaves the load point (a kink). Positions
    outside the path are clamped to its ends, as the locked-mode integrator needs.
    """

    pieces: tuple[tuple[float, float, np.ndarray], ...]

    @property
    def domain(self) -> tuple[float, float]:
        return (self.pieces[0][0], self.pieces[-1][1])

    def __call__(self, s: float | np.ndarray) -> np.ndarray:
        s = np.asarray(np.clip(np.asarray(s, dtype=float), *self.domain))
        his = np.array([hi for _, hi, _ in self.pieces])
        piece = np.minimum(np.searchsorted(his, s, side="left"), len(his) - 1)
        out = np.empty_like(s)
        for i, (lo, hi, c) in enumerate(self.pieces):
            m = piece == i
            out[m] = c[0] if c.size == 1 else np.polynomial.chebyshev.chebval((2 * s[m] - lo - hi) / (hi - lo), c)
        return out
