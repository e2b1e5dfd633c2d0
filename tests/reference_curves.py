"""Scalar-fast re-expressions of a pair stiffness curve k(s), for the SciPy references.

gearsim's ``pair_stiffness_curve`` is vectorised but costs ~1 ms per call, far too slow for a
Python right-hand side: :class:`FastCurve` re-expresses it exactly (piecewise Chebyshev) and
:class:`QuickCurve` evaluates that faster still (Horner). The references take k(s) from
gearsim as an input and nothing else of its stiffness code. The stand-in curves at the end
(:func:`constant_total_curve`, :func:`chebyshev_callable`) serve the self-checks.
"""
from __future__ import annotations

from bisect import bisect_right

import numpy as np


class FastCurve:
    """Scalar-fast, exact re-expression of a pair stiffness callable on [s_A, s_D].

    gearsim's curve is vectorised but costs ~1 ms per call, far too slow for a Python RHS.
    If the callable exposes ``pieces`` ((lo, hi, coeffs), ...) it is taken to be a polynomial of
    degree len(coeffs) - 1 on each piece (any basis): sampling it at that many + 1 Chebyshev
    nodes per piece (one vectorised call) and interpolating reproduces it to round-off without
    assuming the basis. Otherwise 256 pieces of degree 12. The result is validated against the
    callable on a dense grid (``max_rel_error``); ``__call__`` accepts floats (and arrays).
    """

    def __init__(self, curve, sA, sD, *, tol=1e-11):
        pieces = getattr(curve, "pieces", None)
        if pieces:
            spec = [(float(lo), float(hi), len(c) - 1) for lo, hi, c in pieces]
        else:
            edges = np.linspace(sA, sD, 257)
            spec = [(float(a), float(b), 12) for a, b in zip(edges[:-1], edges[1:])]
        spec.sort()
        nodes, owners = [], []
        for i, (lo, hi, d) in enumerate(spec):
            x = np.cos(np.pi * (np.arange(d + 1) + 0.5) / (d + 1))
            nodes.append(0.5 * (lo + hi) + 0.5 * (hi - lo) * x)
            owners.append(x)
        vals = np.asarray(curve(np.concatenate(nodes)), dtype=float)
        if np.all(vals == vals[0]):                   # constant (rectangular TVMS): exact
            spec = [(float(sA), float(sD), 0)]
            owners = [np.zeros(1)]
            vals = vals[:1]
        self.los = [lo for lo, _, _ in spec]
        self.mid = [0.5 * (lo + hi) for lo, hi, _ in spec]
        self.inv_half = [2.0 / (hi - lo) for lo, hi, _ in spec]
        self.coef = []
        j = 0
        for (lo, hi, d), x in zip(spec, owners):
            v = vals[j:j + d + 1]
            j += d + 1
            c = np.polynomial.chebyshev.chebfit(x, v, d)
            self.coef.append((float(c[0]), [float(a) for a in c[:0:-1]]))
        self.n = len(spec)
        self.sA, self.sD = float(sA), float(sD)
        grid = np.unique(np.r_[np.linspace(sA, sD, 20001), [lo for lo, _, _ in spec],
                               [hi for _, hi, _ in spec]])
        grid = grid[(grid >= sA) & (grid <= sD)]
        ref = np.asarray(curve(grid), dtype=float)
        mine = np.array([self(float(g)) for g in grid])
        scale = max(float(np.max(np.abs(ref))), 1e-300)
        self.max_rel_error = float(np.max(np.abs(mine - ref)) / scale)
        if not self.max_rel_error <= tol:
            raise AssertionError(f"FastCurve does not reproduce the curve: {self.max_rel_error:.3g}")

    def __call__(self, s):
        if np.ndim(s):
            return np.array([self(float(v)) for v in np.ravel(s)]).reshape(np.shape(s))
        i = bisect_right(self.los, s) - 1
        if i < 0:
            i = 0
        elif i >= self.n:
            i = self.n - 1
        x = (s - self.mid[i]) * self.inv_half[i]
        c0, rev = self.coef[i]
        x2 = 2.0 * x
        b1 = b2 = 0.0
        for c in rev:
            b1, b2 = c + x2 * b1 - b2, b1
        return c0 + x * b1 - b2


def fast_curve(curve, sA, sD):
    return curve if isinstance(curve, FastCurve) else FastCurve(curve, sA, sD)


class QuickCurve:
    """Faster scalar evaluation of a FastCurve: each piece's Chebyshev series converted to
    powers of the local variable (Horner) and, for equal pieces, the piece found by
    arithmetic instead of bisection. Checked against the FastCurve to 1e-13 of its maximum."""

    def __init__(self, fc):
        self.fc = fc
        self.n = fc.n
        self.los = list(fc.los)
        self.mid = list(fc.mid)
        self.inv_half = list(fc.inv_half)
        self.poly = []
        for c0, rev in fc.coef:
            cheb = [c0] + list(reversed(rev))
            mono = np.polynomial.chebyshev.cheb2poly(cheb)
            self.poly.append(tuple(float(v) for v in mono[::-1]))      # highest power first
        widths = [2.0 / h for h in self.inv_half]
        self.uniform = self.n > 1 and max(widths) - min(widths) <= 1e-12 * max(widths)
        self.lo0 = self.los[0]
        self.inv_w = 0.5 * self.inv_half[0] if self.uniform else 0.0
        self.sA, self.sD = fc.sA, fc.sD
        grid = np.linspace(fc.sA, fc.sD, 4001)
        a = np.array([fc(float(g)) for g in grid])
        b = np.array([self(float(g)) for g in grid])
        self.max_rel_error = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
        assert self.max_rel_error < 1e-13, self.max_rel_error

    def __call__(self, s):
        if self.uniform:
            i = int((s - self.lo0) * self.inv_w)
            if i < 0:
                i = 0
            elif i >= self.n:
                i = self.n - 1
            if s < self.los[i]:                   # round-off at a piece edge
                i -= 1 if i > 0 else 0
            elif i + 1 < self.n and s >= self.los[i + 1]:
                i += 1
        else:
            i = bisect_right(self.los, s) - 1
            i = 0 if i < 0 else (self.n - 1 if i >= self.n else i)
        x = (s - self.mid[i]) * self.inv_half[i]
        c = self.poly[i]
        v = c[0]
        for a in c[1:]:
            v = v * x + a
        return v


_CURVES = {}


def pair_curve(system, p):
    """QuickCurve of the healthy pair stiffness, cached per set of pieces."""
    curve = system.pair_stiffness_curve(crack=None)
    pieces = getattr(curve, "pieces", None)
    key = None
    if pieces:
        key = tuple((float(lo), float(hi), np.asarray(c, float).tobytes()) for lo, hi, c in pieces)
        if key in _CURVES:
            return _CURVES[key]
    q = QuickCurve(fast_curve(curve, p.sA, p.sD))
    if key is not None:
        _CURVES[key] = q
    return q


# ----------------------------------------------------------------------------- stand-in curves
class _PiecewiseLinear:
    """Vectorised piecewise-linear k(s) exposing ``pieces`` like gearsim's curve object."""

    def __init__(self, knots, values):
        self.knots = np.asarray(knots, float)
        self.values = np.asarray(values, float)
        self.pieces = tuple((float(self.knots[i]), float(self.knots[i + 1]),
                             np.zeros(2)) for i in range(self.knots.size - 1))

    def __call__(self, s):
        return np.interp(s, self.knots, self.values)


def constant_total_curve(pair, K):
    """Trapezoid pair curve whose pair sum is K at every mesh phase (needs 1 < eps < 2).

    Ramps 0 -> K over the double-contact zone seen by the entering pair [s_A, s_D - p_b],
    K over the single zone, K -> 0 over [s_A + p_b, s_D]: k(s) + k(s + p_b) = K.
    """
    sA, sD, pb = pair.contact_start, pair.contact_end, pair.base_pitch
    w = sD - pb - sA
    if not (0.0 < w < pb):
        raise ValueError("needs 1 < contact ratio < 2")
    return _PiecewiseLinear([sA, sA + w, sA + pb, sD], [0.0, K, K, 0.0])


def chebyshev_callable(s_grid, k_grid, deg=40):
    """Smooth scalar-fast callable fitted to (s_grid, k_grid); Clenshaw in Python floats."""
    ch = np.polynomial.Chebyshev.fit(s_grid, k_grid, deg)
    coef = [float(c) for c in ch.coef]
    a, b = (float(v) for v in ch.domain)
    scl, off = 2.0 / (b - a), -(a + b) / (b - a)
    rev = coef[:0:-1]
    c0 = coef[0]

    def curve(s):
        if np.ndim(s):
            return np.polynomial.chebyshev.chebval(off + scl * np.asarray(s, float), coef)
        x = off + scl * s
        x2 = 2.0 * x
        b1 = b2 = 0.0
        for c in rev:
            b1, b2 = c + x2 * b1 - b2, b1
        return c0 + x * b1 - b2
    curve.fit_error = float(np.max(np.abs(curve(s_grid) - k_grid)) / np.max(np.abs(k_grid)))
    return curve
