"""Independent SciPy reference for gearsim's per-pair tooth contact (docs/real_gears.md).

Written from docs/real_gears.md (§1-6) on top of docs/dynamics.md and docs/integrator.md, not
from gearsim's Rust source. It reuses the aggregate reference's pieces that do not depend on
the per-pair model (tests/reference_dynamics.py: parameters, the FastCurve re-expression of
the pair stiffness, the nominal mesh phase and slot numbering, the static start).

Model (SI units)
----------------
The mesh deflection u = R_bp phi_p - R_bg phi_g - y_p + y_g (dynamics.md §3). Pair i entered
contact at mesh count n_i, holds pinion tooth n_i mod Z1 and wheel tooth n_i mod Z2 and sits at
s_i(t) = s_A + V t - n_i p_b (V = R_bp Omega_p). Its no-load separation (e_i > 0 a gap) is

    e_i(t) = e_c(t) + r_i + p_i(s_i)                                       (real_gears.md §1)

* e_c = runout of both gears, e sin(theta + psi) with theta = Omega_p t (pinion) and
  Omega_p t Z1/Z2 (wheel) (§4.3), + the imposed TE sum a sin(k Z1 Omega_p t + phi) (§5);
* r_i = cos(alpha_0) (P_p[n_i mod Z1] - P_w[n_i mod Z2]), P = ``pitch_position`` (§4.2);
* p_i(s) = relief_p(s) + relief_w(s) - (delta_p + delta_w), the relief in closed form (§3)
  from each gear's ``modification`` and the profile deviation
  delta_k(s^) = f_Ha,k (s^ - s^_P) + 1/2 f_fa,k sin(2 pi n_c s^ + phi_k) (§4.1) with
  s^ = (s - s_A)/g_a on the pinion, (s_D - s)/g_a on the wheel, from each gear's
  ``error_table`` (profile_slope, profile_form, form_phase, form_cycles).
* p^c_i = relief_p(s_i) + relief_w(s_i) (the back flank sees the relief only).

Each pair is in state +1 (drive), 0 (open) or -1 (back), locked over a smooth stretch:

    drive: f_i = u - e_i - b         open: f_i = 0        back: f_i = u - e_c - r_i + p^c_i + b
    N_i = k_i(s_i) f_i + c_i w_i [closed],  c_i = C(K_d) k_i / K_d                    (§2.1)

with K_d the stiffness of the closed pairs (all pairs in their window when
``contact_gated_damping=False``, and then the damping acts on open pairs too), C the damping
law of dynamics.md §5, and w_i the rate of the pair's deformation "deflection less separation":
w_i = u' - e_i' = u' - e_c' - p_i'(s_i) V on the drive side and an open pair, and on the back
side the rate of its own deformation u - e_c - r_i + p^c_i, w_i = u' - e_c' + p^c_i'(s_i) V
(``BACK_RATE = "boundary"``). §2.1 writes u' - e_i' for every pair; for a back-side pair that
literal reading (``BACK_RATE = "doc"``) differs only where a flank has a profile deviation or
relief slope, and gearsim follows the back-side rate (3e-3 of the range apart otherwise).
Friction: F_i = -mu |N_i| sgn(s_i - s_P) (``"stiffness"``), ``"equal"`` |N| / n_pairs.
``mesh_stiffness`` = sum of k_i over the closed pairs, ``mesh_force`` = N = sum N_i.

Segments: breakpoints at the pair-set changes and the pitch crossing (integrator.md §5) and at
every relief start (s_D - L_a,p, s_A + L_r,p on the pinion, s_A + L_a,w, s_D - L_r,w on the
wheel, for a relief with an amount, §2.4) in every mesh period. Inside a segment the slot set
is locked (evaluated at its midpoint); inside a sub-segment the pair states are locked too.
Terminal direction-aware events, per pair, on the drive boundary u - e_i - b (drive: falling
-> open; open: rising -> drive) and the back boundary u - e_c - r_i + p^c_i + b (open:
falling -> back; back: rising -> open), located by solve_ivp and, for grazes that a step-end
sign test cannot see, by a scan of the dense output at interior points of every step (brentq
on the dense output). The integration restarts at the event with the pair's new state. At a
breakpoint a pair still in contact keeps its state; a pair entering contact takes the state its
boundaries give at that instant (drive if u - e_i - b > 0, back if the back boundary < 0, else
open); at t = 0 every pair enters.

After an event the pair's boundaries decide as well: when a pair opens where its open zone
(back minus drive boundary, p_i + p^c_i + 2b) has no width (b = 0 without relief: the two
boundaries are one function) or a negative one (plus material beyond the relief and 2b), its
other boundary is already at or past 0 at that instant, so the pair passes straight into the
other contact (two events at one instant, no open stretch). With b = 0 and no relief a pair
therefore never opens, as in the aggregate model with b = 0. Simultaneous crossings (pairs
with the same boundaries, e.g. an imposed TE only) are handled one by one: each restart shifts
an event function that sits on its switching surface ETA onto its near side, so the next pair's
crossing fires at once. ``contact_lost`` is set when every pair is open at once (not for the
instant of such a pass-through), ``back_contact`` when any pair is in back contact, from an
event or at its entry.

The start state is taken from the Response (as tests/reference_dynamics.py does);
:func:`contact_static_state` gives the documented one (§2.5, §6) for a separate check.
"""
from __future__ import annotations

import itertools
import math
import time
from bisect import bisect_right
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import reference_dynamics as rd

DRIVE, OPEN, BACK = 1, 0, -1
STATE_NAMES = rd.STATE_NAMES
ACC_NAMES = rd.ACC_NAMES
ETA = 1e-17          # restart margin of an event function (m of deflection)
N_SCAN = 8           # interior points of the graze scan per step
BACK_RATE = "boundary"  # damping rate of a back-side pair: "boundary" or "doc" (see above)
ZERO_WIDTH = 1e-14   # an open zone (back minus drive boundary) this narrow has no width (m)


# ----------------------------------------------------------------------------- separations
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
        return [rd._frac((s - self.sA) / self.pb) for s in self.relief_starts]


# ----------------------------------------------------------------------------- stiffness curve
class QuickCurve:
    """Faster scalar evaluation of an rd.FastCurve: each piece's Chebyshev series converted to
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
    q = QuickCurve(rd.fast_curve(curve, p.sA, p.sD))
    if key is not None:
        _CURVES[key] = q
    return q


# ----------------------------------------------------------------------------- modes
@dataclass
class Slot:
    n: int                 # mesh count at entry
    offset: float          # s_i(t) = offset + V t
    curve: object
    sgn: float             # friction sign sgn(s_i - s_P) at the segment midpoint
    tp: int
    tw: int
    r: float               # rigid part r_i
    active: tuple = None   # per relief term: reached at the segment midpoint (real_gears.md §2.4)


def breakpoint_fractions(p, sep):
    """Sorted fractions of the mesh period: pair set, pitch crossing, relief starts, with
    fractions within 1e-9 of one another (circularly) merged onto the first one."""
    base = rd.breakpoint_fractions(p)
    out = list(base)
    for f in sep.fractions():
        if all(min(abs(f - g), 1.0 - abs(f - g)) > 1e-9 for g in out):
            out.append(f)
    return sorted(out)


def breakpoints(p, fr, t0, t1, samples=None):
    """Breakpoints strictly inside (t0, t1) for fractions ``fr``, snapped onto sample times
    within 1e-9 T_mesh (the rule of tests/reference_dynamics.py)."""
    T = p.Tmesh
    out = []
    for k in range(math.floor(t0 / T) - 1, math.ceil(t1 / T) + 2):
        for f in fr:
            t = (k + f) * T
            if samples is not None and samples.size:
                i = int(np.searchsorted(samples, t))
                for jj in (i - 1, i):
                    if 0 <= jj < samples.size and abs(samples[jj] - t) <= 1e-9 * T:
                        t = float(samples[jj])
            if t0 < t < t1:
                out.append(t)
    return sorted(set(out))


def slots_at(t, p, sep, curves):
    """The pairs in their window at t (locked mode), newest first."""
    out = []
    for off, curve, sgn, tp, tw in rd.mode_at(t, p, curves):
        n_i = round((p.sA - off) / p.pb)
        assert tp == n_i % p.Z1 and tw == n_i % p.Z2
        out.append(Slot(n_i, off, curve, sgn, tp, tw, sep.rigid(n_i), sep.reached(off + p.V * t)))
    return out


# ----------------------------------------------------------------------------- boundaries
def _u(p, z):
    return p.Rbp * z[1] - p.Rbg * z[2] - z[5] + z[7]


def boundaries(p, sep, sl, t, z):
    """(drive boundary u - e_i - b, back boundary u - e_c - r_i + p^c_i + b) of slot sl."""
    u = _u(p, z)
    s = sl.offset + p.V * t
    ec, _ = sep.common(t)
    pi, _, pc, _ = sep.flank(s, sl.tp, sl.tw, sl.active)
    return u - ec - sl.r - pi - p.b, u - ec - sl.r + pc + p.b


def boundaries_v(p, sep, sl, t, Z):
    """boundaries() on an array of times t with states Z (16, m)."""
    u = p.Rbp * Z[1] - p.Rbg * Z[2] - Z[5] + Z[7]
    ec = sep.common_v(t)
    pi, pc = sep.flank_v(sl.offset + p.V * np.asarray(t, float), sl.tp, sl.tw)
    return u - ec - sl.r - pi - p.b, u - ec - sl.r + pc + p.b


def state_from_boundaries(p, sep, sl, t, z):
    gd, gb = boundaries(p, sep, sl, t, z)
    if gd > 0.0:
        return DRIVE
    if gb < 0.0:
        return BACK
    return OPEN


# ----------------------------------------------------------------------------- right-hand side
def make_rhs(p, sep, slots, states, diag=False):
    """RHS for locked slots and pair states. diag: also (N, F_x, K_closed, N_i list)."""
    Rbp, Rbg, b = p.Rbp, p.Rbg, p.b
    Im, Ip, Ig, Il, mp, mg = p.Im, p.Ip, p.Ig, p.Il, p.mp, p.mg
    kb, cb, kc1, kc2, cc1, cc2 = p.kb, p.cb, p.kc1, p.kc2, p.cc1, p.cc2
    Tm, TL, Omega_g = p.Tm, p.TL, p.Omega_g
    viscous = p.load == "viscous"
    V, sA, sD, L = p.V, p.sA, p.sD, p.L
    mu = p.mu
    equal = p.split == "equal"
    damping = p.damping
    cK = p.cm / p.Kbar if p.Kbar > 0 else 0.0
    cm, two_zeta, me = p.cm, 2.0 * p.zeta, p.me
    gated = p.gated
    pairs = tuple((sl.offset, sl.curve, sl.sgn, sl.tp, sl.tw, sl.r, states[sl.n], sl.active) for sl in slots)
    npairs = len(pairs)
    common, flank = sep.common, sep.flank
    sqrt = math.sqrt
    array = np.array

    def rhs(t, z):
        (pm, pp, pg, pl, xp, yp, xg, yg, vm, vp, vg, vl, vxp, vyp, vxg, vyg) = z.tolist()
        u = Rbp * pp - Rbg * pg - yp + yg
        ud = Rbp * vp - Rbg * vg - vyp + vyg
        ec, ecd = common(t)
        ks, ss, fs, rates, acts = [], [], [], [], []
        Kc = 0.0          # stiffness of the closed pairs
        Kd = 0.0          # stiffness the damping acts on
        for off, curve, _, tp, tw, r, st, reached in pairs:
            s = off + V * t
            sc = max(sA, min(s, sD))
            k = float(curve(sc))
            pi, dpi, pc, dpc = flank(s, tp, tw, reached)
            if st == DRIVE:
                f = u - ec - r - pi - b
            elif st == BACK:
                f = u - ec - r + pc + b
            else:
                f = 0.0
            closed = st != OPEN
            act = closed or not gated
            if closed:
                Kc += k
            if act:
                Kd += k
            ks.append(k)
            ss.append(s)
            fs.append(f)
            if st == BACK and BACK_RATE == "boundary":
                rates.append(ud - ecd + dpc * V)
            else:
                rates.append(ud - ecd - dpi * V)
            acts.append(act)
        if Kd > 0.0:
            if damping == "proportional":
                Cd = cK * Kd
            elif damping == "constant":
                Cd = cm
            else:
                Cd = two_zeta * sqrt(Kd * me)
            cratio = Cd / Kd
        else:
            cratio = 0.0
        Ns = []
        N = 0.0
        for i in range(npairs):
            Ni = ks[i] * fs[i]
            if acts[i]:
                Ni += cratio * ks[i] * rates[i]
            Ns.append(Ni)
            N += Ni
        Fx = Mfp = Mfg = 0.0
        if mu > 0.0:
            aN = abs(N)
            for i in range(npairs):
                Nj = aN / npairs if equal else abs(Ns[i])
                Fj = -mu * Nj * pairs[i][2]
                Fx += Fj
                Mfp += ss[i] * Fj
                Mfg -= (L - ss[i]) * Fj
        Tc1 = kc1 * (pm - pp) + cc1 * (vm - vp)
        Tc2 = kc2 * (pg - pl) + cc2 * (vg - vl)
        Tl = TL * (1.0 + vl / Omega_g) if viscous else TL
        dz = array((vm, vp, vg, vl, vxp, vyp, vxg, vyg,
                    (Tm - Tc1) / Im,
                    (Tc1 - Rbp * N + Mfp) / Ip,
                    (Rbg * N - Tc2 + Mfg) / Ig,
                    (Tc2 - Tl) / Il,
                    (Fx - kb * xp - cb * vxp) / mp,
                    (N - kb * yp - cb * vyp) / mp,
                    (-Fx - kb * xg - cb * vxg) / mg,
                    (-N - kb * yg - cb * vyg) / mg))
        if diag:
            return dz, (N, Fx, Kc, Ns)
        return dz

    return rhs


# ----------------------------------------------------------------------------- events
def make_events(p, sep, slots, states, t_start, y_start):
    """Terminal, direction-aware events leaving each pair's current state.

    Returns [(event_fn, slot_index, new_state)]. An event function that is not strictly on
    its near side at the restart (it just fired, or a pair entered on its boundary) is shifted
    so that it starts ETA on the near side (the rule of tests/reference_dynamics.py).
    """
    out = []
    for i, sl in enumerate(slots):
        st = states[sl.n]
        gd0, gb0 = boundaries(p, sep, sl, t_start, y_start)
        watch = []
        if st == DRIVE:
            watch.append(("drive", -1.0, OPEN, gd0))
        elif st == OPEN:
            watch.append(("drive", +1.0, DRIVE, gd0))
            watch.append(("back", -1.0, BACK, gb0))
        else:
            watch.append(("back", +1.0, OPEN, gb0))
        for kind, direction, new, g0 in watch:
            shift = g0 + direction * ETA if direction * g0 >= -ETA else 0.0

            def ev(t, z, sl=sl, kind=kind, shift=shift):
                gd, gb = boundaries(p, sep, sl, t, z)
                return (gd if kind == "drive" else gb) - shift

            def vec(t, Z, sl=sl, kind=kind, shift=shift):
                gd, gb = boundaries_v(p, sep, sl, t, Z)
                return (gd if kind == "drive" else gb) - shift
            ev.vec = vec
            ev.terminal = True
            ev.direction = direction
            out.append((ev, i, new))
    return out


def _graze(sol, evs, t_lo, t_hi):
    """First exit inside (t_lo, t_hi) that a step-end sign test cannot see (a graze): scan the
    dense output at N_SCAN interior points of every step; (t, event index) or None."""
    st = np.asarray(sol.t)
    ts = np.unique(np.r_[t_lo, st[(st >= t_lo) & (st <= t_hi)], t_hi])
    if ts.size < 2:
        return None
    w = np.arange(1, N_SCAN + 1) / (N_SCAN + 1)
    tf = np.r_[(ts[:-1, None] + np.diff(ts)[:, None] * w[None, :]).ravel(), t_hi]
    Z = sol.sol(tf)
    best = None
    for j, (e, _, _) in enumerate(evs):
        g = e.vec(tf, Z) * e.direction
        idx = np.flatnonzero(g >= 0.0)
        if idx.size == 0:
            continue
        m = int(idx[0])
        a = float(tf[m - 1]) if m > 0 else t_lo
        b_ = float(tf[m])
        if best is not None and a >= best[0]:
            continue

        def h(t, e=e):
            return float(e(t, sol.sol(t)))
        if h(a) * e.direction >= 0.0:
            continue
        te = brentq(h, a, b_, xtol=1e-18, rtol=4 * np.finfo(float).eps)
        if best is None or te < best[0]:
            best = (te, j)
    return best


# ----------------------------------------------------------------------------- driver
@dataclass
class ContactResult:
    t: np.ndarray
    states: np.ndarray
    accelerations: np.ndarray
    mesh_deflection: np.ndarray
    mesh_force: np.ndarray
    friction_force: np.ndarray
    mesh_stiffness: np.ndarray                 # K of the closed pairs
    pair_states: list                          # per sample: ((n_i, state, s_i, k_i, N_i), ...)
    events: list = field(default_factory=list)  # (t, n_i, old, new)
    contact_lost: bool = False
    back_contact: bool = False
    open_while_loaded: int = 0                 # samples with a pair open and another closed
    min_open_width: float = math.inf           # min over samples and pairs of back - drive boundary
    n_segments: int = 0
    n_grazes: int = 0
    nfev: int = 0
    elapsed: float = 0.0
    params: SimpleNamespace | None = None
    separations: Separations | None = None


def reference_contact(response, *, rtol=1e-10, atol=None, system=None, t_final=None):
    """Per-pair reference at ``response.t`` from ``response.system``, ``.initial_state``,
    ``.load_torque``, ``.mean_mesh_stiffness`` (no crack). ``t_final`` (default: the last
    sample) integrates on past the last sample, e.g. to the run's duration, so that the
    event and segment counts cover the same span as the simulation's."""
    if getattr(response, "crack", None) is not None:
        raise NotImplementedError("the per-pair reference has no crack")
    return reference_contact_inputs(
        system=response.system if system is None else system,
        t=np.asarray(response.t, dtype=float),
        initial_state=np.asarray(response.initial_state, dtype=float),
        load_torque=float(response.load_torque),
        mean_mesh_stiffness=float(response.mean_mesh_stiffness),
        rtol=rtol, atol=atol, t_final=t_final)


def reference_contact_inputs(*, system, t, initial_state, load_torque, mean_mesh_stiffness,
                             rtol=1e-10, atol=None, t0=0.0, max_events=1_000_000, t_final=None):
    t_start = time.perf_counter()
    if str(getattr(system, "deadzone_on", "full")) != "full":
        raise NotImplementedError("deadzone_on='torsional' is not in the per-pair reference")
    if str(getattr(system, "radius", "base")) != "base":
        raise NotImplementedError("radius='pitch' is not in the per-pair reference")
    p = rd._params(system, load_torque, mean_mesh_stiffness)
    sep = Separations(system, p)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) <= 0) or t[0] < t0:
        raise ValueError("t must be increasing and >= t0")
    y = np.asarray(initial_state, dtype=float).copy()
    if atol is None:
        atol = rtol * rd.ATOL_SCALE
    healthy = pair_curve(system, p)
    curves = (healthy, healthy, None)
    fr = breakpoint_fractions(p, sep)
    t_end = float(t[-1]) if t_final is None else max(float(t[-1]), float(t_final))
    edges = [float(t0), *breakpoints(p, fr, t0, t_end, t), t_end]
    n = t.size
    Y = np.full((n, 16), np.nan)
    A = np.full((n, 8), np.nan)
    D = np.full((n, 3), np.nan)
    pair_log = [None] * n
    res = ContactResult(t=t, states=Y, accelerations=A, mesh_deflection=None, mesh_force=None,
                        friction_force=None, mesh_stiffness=None, pair_states=pair_log,
                        params=p, separations=sep)
    states = {}
    for iseg, (ta, tb) in enumerate(itertools.pairwise(edges)):
        last = iseg == len(edges) - 2
        slots = slots_at(0.5 * (ta + tb), p, sep, curves)
        res.n_segments += 1
        states = {sl.n: (states[sl.n] if sl.n in states
                         else state_from_boundaries(p, sep, sl, ta, y)) for sl in slots}
        _flags(res, states)
        tc = ta
        while True:
            rhs = make_rhs(p, sep, slots, states)
            evs = make_events(p, sep, slots, states, tc, y)
            sol = solve_ivp(rhs, (tc, tb), y, method="DOP853", rtol=rtol, atol=atol,
                            dense_output=True, events=[e for e, _, _ in evs])
            assert sol.success, sol.message
            res.nfev += sol.nfev
            hit = None
            if sol.status == 1:
                for j in range(len(evs)):
                    if sol.t_events[j].size:
                        tj = float(sol.t_events[j][0])
                        if hit is None or tj < hit[0]:
                            hit = (tj, j)
            graze = _graze(sol, evs, tc, hit[0] if hit is not None else tb)
            if graze is not None and (hit is None or graze[0] < hit[0]):
                hit = graze
                res.n_grazes += 1
            hi = hit[0] if hit is not None else tb
            i0 = int(np.searchsorted(t, tc, side="left"))
            i1 = n if (last and hit is None) else int(np.searchsorted(t, hi, side="left"))
            if i1 > i0:
                Y[i0:i1] = sol.sol(t[i0:i1]).T
                rhs_d = make_rhs(p, sep, slots, states, diag=True)
                for k in range(i0, i1):
                    dz, (N, Fx, Kc, Ns) = rhs_d(float(t[k]), Y[k])
                    A[k] = dz[8:]
                    D[k] = (N, Fx, Kc)
                    log = []
                    for sl, Ni in zip(slots, Ns):
                        gd, gb = boundaries(p, sep, sl, float(t[k]), Y[k])
                        res.min_open_width = min(res.min_open_width, gb - gd)
                        s = sl.offset + p.V * float(t[k])
                        log.append((sl.n, states[sl.n], s,
                                    float(healthy(min(max(s, p.sA), p.sD))), Ni))
                    pair_log[k] = tuple(log)
            if hit is None:
                y = np.asarray(sol.sol(tb) if sol.t[-1] != tb else sol.y[:, -1], float).copy()
                for sl in slots:                      # no exit was missed
                    gd, gb = boundaries(p, sep, sl, tb, y)
                    st = states[sl.n]
                    tol = 1e-12
                    ok = (gd >= -tol if st == DRIVE else gb <= tol if st == BACK
                          else (gd <= tol and gb >= -tol))
                    assert ok, (tb, sl.n, st, gd, gb)
                break
            te, j = hit
            _, i_slot, new = evs[j]
            sl = slots[i_slot]
            res.events.append((te, sl.n, states[sl.n], new))
            if len(res.events) > max_events:
                raise RuntimeError("too many contact events")
            states = dict(states)
            states[sl.n] = new
            y = np.asarray(sol.sol(te), dtype=float).copy()
            if new == OPEN:
                # An open zone of no width (b = 0 and no relief: the drive and back boundaries
                # are one function) or of negative width (plus material beyond the relief and
                # 2 b): the other boundary is crossed at the same instant, so the pair passes
                # straight into the other contact (two events, no open stretch).
                gd, gb = boundaries(p, sep, sl, te, y)
                if gb - gd <= ZERO_WIDTH:
                    other = BACK if res.events[-1][2] == DRIVE else DRIVE
                    res.events.append((te, sl.n, OPEN, other))
                    states[sl.n] = other
            _flags(res, states)
            tc = te
            if tc >= tb:
                break
    assert np.all(np.isfinite(Y)) and np.all(np.isfinite(A))
    res.mesh_deflection = rd.mesh_deflection(p, Y)
    res.mesh_force, res.friction_force, res.mesh_stiffness = D[:, 0], D[:, 1], D[:, 2]
    res.open_while_loaded = sum(
        1 for log in pair_log
        if any(st == OPEN for _, st, *_ in log) and any(st != OPEN for _, st, *_ in log))
    res.elapsed = time.perf_counter() - t_start
    return res


def _flags(res, states):
    if states and all(st == OPEN for st in states.values()):
        res.contact_lost = True
    if any(st == BACK for st in states.values()):
        res.back_contact = True


# ----------------------------------------------------------------------------- quasi-static (§6, §2.5)
def quasi_static_deflection(ks, es, F):
    """Root of g(delta) = sum_i k_i max(delta - e_i, 0) = F (real_gears.md §6).

    Pairs in order of separation: delta_m = (F + sum_{i<=m} k_i e_i) / sum_{i<=m} k_i is the
    root for the first m with delta_m <= e_{m+1}. F = 0 gives min e_i.
    """
    items = sorted((float(e), float(k)) for e, k in zip(es, ks) if k > 0.0)
    if not items:
        return math.inf
    num, den = F, 0.0
    for m, (e, k) in enumerate(items):
        num += k * e
        den += k
        delta = num / den
        if m + 1 == len(items) or delta <= items[m + 1][0]:
            return delta
    return delta


def contact_static_state(system, mean_mesh_stiffness, load_torque):
    """Start state of real_gears.md §2.5: dynamics.md §10's, with u_0 shifted by
    delta(0) - N_0 / K(0) (delta(0) the quasi-static deflection of the pairs at t = 0+)."""
    p = rd._params(system, load_torque, mean_mesh_stiffness)
    sep = Separations(system, p)
    healthy = pair_curve(system, p)
    slots = slots_at(0.0, p, sep, (healthy, healthy, None))
    N0 = p.Tm / p.Rbp
    ec, _ = sep.common(0.0)
    ks, es = [], []
    for sl in slots:
        s = sl.offset
        ks.append(float(healthy(min(max(s, p.sA), p.sD))))
        es.append(ec + sl.r + sep.flank(s, sl.tp, sl.tw)[0])
    du = quasi_static_deflection(ks, es, N0) - N0 / sum(ks)
    z = rd.static_state(system, mean_mesh_stiffness, load_torque)
    z[2] -= du / p.Rbg                 # u = R_bp phi_p - R_bg phi_g - ...: u0 grows by du
    z[3] -= du / p.Rbg                 # phi_l0 = phi_g0 - T_l / k_c2
    return z, du
