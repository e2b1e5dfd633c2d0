"""The no-load separations of docs/real_gears.md §3-5 in closed form, for the per-pair
SciPy references (tests/reference_contact.py, tests/reference_faults.py).

Written from docs/real_gears.md, not from gearsim's Rust source: it reads only the inputs
(each gear's ``modification`` and ``error_table``, the system's ``transmission_error``). The
formulas are those of tests/reference_contact.py's docstring: e_i = e_c + r_i + p_i(s_i) on the
drive flank, the relief p^c_i alone on the back flank.
"""
from __future__ import annotations

import math

import numpy as np

from reference_dynamics import _frac


def _ramp(x, n):
    """(<x>^n, d<x>^n/dx) with <x> = min(max(x, 0), 1)."""
    if x <= 0.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    if n == 1:
        return x, 1.0
    return x * x, 2.0 * x


class Separations:
    """The no-load separations of docs/real_gears.md §3-5 for one system, in closed form.

    Reads ``pair.pinion/wheel.modification`` (ToothModification or None),
    ``pair.pinion/wheel.error_table`` (None or an object with profile_slope, profile_form,
    form_phase (arrays of Z, m / rad), form_cycles, pitch_position (array of Z, m), runout (m),
    runout_phase (rad)) and ``system.transmission_error``.
    """

    def __init__(self, system, p):
        pair = system.pair
        self.sA, self.sD, self.sP, self.pb = p.sA, p.sD, p.sP, p.pb
        self.ga = p.sD - p.sA
        self.V = p.V
        self.Z1, self.Z2 = p.Z1, p.Z2
        self.Omega_p = p.Omega_p
        self.cos_a0 = math.cos(float(pair.pinion.pressure_angle))
        # relief terms: (amount, start, length, sign, n): relief = C <sign (s - start)/L>^n ...
        self.relief_terms = []
        self.relief_starts = []
        for gear, name in ((pair.pinion, "pinion"), (pair.wheel, "wheel")):
            m = getattr(gear, "modification", None)
            if m is None:
                continue
            n = {"linear": 1, "parabolic": 2}[str(m.shape)]
            Ca, La = float(m.tip_relief), float(m.tip_relief_length)
            Cr, Lr = float(m.root_relief), float(m.root_relief_length)
            if name == "pinion":
                # tip: C_a <(s - s_D + L_a)/L_a>^n ; root: C_r <(s_A + L_r - s)/L_r>^n
                tip = (Ca, p.sD - La, La, +1.0, n)
                root = (Cr, p.sA + Lr, Lr, -1.0, n)
            else:
                # tip: C_a <(s_A + L_a - s)/L_a>^n ; root: C_r <(s - s_D + L_r)/L_r>^n
                tip = (Ca, p.sA + La, La, -1.0, n)
                root = (Cr, p.sD - Lr, Lr, +1.0, n)
            for term in (tip, root):
                if term[0] > 0.0 and term[2] > 0.0:
                    self.relief_terms.append(term)
                    self.relief_starts.append(term[1])
        # profile deviations: per gear (table, orientation, s^_P)
        self.profiles = []
        self.P_p = self.P_w = None
        self.runouts = []
        for gear, name in ((pair.pinion, "pinion"), (pair.wheel, "wheel")):
            tab = getattr(gear, "error_table", None)
            if tab is None:
                continue
            Z = int(gear.teeth)
            slope = np.asarray(tab.profile_slope, float).reshape(-1)
            form = np.asarray(tab.profile_form, float).reshape(-1)
            phase = np.asarray(tab.form_phase, float).reshape(-1)
            pitch = np.asarray(tab.pitch_position, float).reshape(-1)
            for arr in (slope, form, phase, pitch):
                assert arr.shape == (Z,), (name, arr.shape, Z)
            if name == "pinion":
                sign, sP_hat = +1.0, (p.sP - p.sA) / self.ga
                self.P_p = pitch
                omega = p.Omega_p
            else:
                sign, sP_hat = -1.0, (p.sD - p.sP) / self.ga
                self.P_w = pitch
                omega = p.Omega_p * p.Z1 / p.Z2
            if np.any(slope != 0.0) or np.any(form != 0.0):
                self.profiles.append((name, sign, sP_hat, [float(v) for v in slope],
                                      [float(v) for v in form], [float(v) for v in phase],
                                      float(tab.form_cycles)))
            if float(tab.runout) != 0.0:
                self.runouts.append((float(tab.runout), omega, float(tab.runout_phase)))
        self.te = [(float(a), float(k) * p.Z1 * p.Omega_p, float(phi))
                   for a, k, phi in getattr(system, "transmission_error", ())]

    @property
    def any(self):
        return bool(self.relief_terms or self.profiles or self.runouts or self.te
                    or (self.P_p is not None and np.any(self.P_p != 0.0))
                    or (self.P_w is not None and np.any(self.P_w != 0.0)))

    # -- parts
    def common(self, t):
        """(e_c, e_c') at time t: runout of both gears + imposed TE."""
        e = ed = 0.0
        for a, w, phi in self.runouts:
            x = w * t + phi
            e += a * math.sin(x)
            ed += a * w * math.cos(x)
        for a, w, phi in self.te:
            x = w * t + phi
            e += a * math.sin(x)
            ed += a * w * math.cos(x)
        return e, ed

    def rigid(self, n_i):
        """r_i of the pair that entered at mesh count n_i."""
        Pp = 0.0 if self.P_p is None else float(self.P_p[n_i % self.Z1])
        Pw = 0.0 if self.P_w is None else float(self.P_w[n_i % self.Z2])
        return self.cos_a0 * (Pp - Pw)

    def reached(self, s):
        """Per relief term, whether position s lies past its start."""
        return tuple(sign * (s - start) / L > 0.0 for C, start, L, sign, n in self.relief_terms)

    def relief(self, s, active=None):
        """(relief of both gears at s, d/ds). ``active`` (from :meth:`reached` at a segment
        midpoint) locks which reliefs are reached over the segment: at a segment end, where
        a relief starts, it gives the limit from inside the segment (its slope included)."""
        r = rd_ = 0.0
        for k, (C, start, L, sign, n) in enumerate(self.relief_terms):
            x = sign * (s - start) / L
            if active is None:
                v, dv = _ramp(x, n)
            elif not active[k]:
                v, dv = 0.0, 0.0
            elif x >= 1.0:
                v, dv = 1.0, 0.0
            else:
                v, dv = (x, 1.0) if n == 1 else (x * x, 2.0 * x)
            r += C * v
            rd_ += C * dv * sign / L
        return r, rd_

    def flank(self, s, tp, tw, active=None):
        """(p_i, dp_i/ds, p^c_i, dp^c_i/ds) at contact position s, pinion tooth tp, wheel tooth tw."""
        r, dr = self.relief(s, active)
        p, dp = r, dr
        for name, sign, sP_hat, slope, form, phase, nc in self.profiles:
            k = tp if name == "pinion" else tw
            sh = (s - self.sA) / self.ga if sign > 0 else (self.sD - s) / self.ga
            x = 2.0 * math.pi * nc * sh + phase[k]
            delta = slope[k] * (sh - sP_hat) + 0.5 * form[k] * math.sin(x)
            ddelta = (slope[k] + 0.5 * form[k] * 2.0 * math.pi * nc * math.cos(x)) * sign / self.ga
            p -= delta
            dp -= ddelta
        return p, dp, r, dr

    # -- vectorised twins (the graze scan); checked against the scalar forms in the tests
    def common_v(self, t):
        t = np.asarray(t, float)
        e = np.zeros_like(t)
        for a, w, phi in self.runouts + self.te:
            e = e + a * np.sin(w * t + phi)
        return e

    def flank_v(self, s, tp, tw):
        """(p_i, p^c_i) on an array of positions."""
        s = np.asarray(s, float)
        r = np.zeros_like(s)
        for C, start, L, sign, n in self.relief_terms:
            r = r + C * np.clip(sign * (s - start) / L, 0.0, 1.0) ** n
        p = r.copy()
        for name, sign, sP_hat, slope, form, phase, nc in self.profiles:
            k = tp if name == "pinion" else tw
            sh = (s - self.sA) / self.ga if sign > 0 else (self.sD - s) / self.ga
            p = p - (slope[k] * (sh - sP_hat) + 0.5 * form[k] * np.sin(2.0 * np.pi * nc * sh + phase[k]))
        return p, r

    def fractions(self):
        """Mesh-period fractions of the relief starts (real_gears.md §2.4)."""
        return [_frac((s - self.sA) / self.pb) for s in self.relief_starts]
