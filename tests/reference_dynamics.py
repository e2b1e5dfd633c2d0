"""Independent SciPy reference for gearsim's 8-DOF spur-gear dynamics.

Written from the model of docs/dynamics.md (sections 1-10, 14) and docs/integrator.md (5-7, 10) and the equations fixed in
the test brief, without looking at gearsim's dynamics source. Pure Python floats in the
right-hand side, ``scipy.integrate.solve_ivp(method="DOP853")`` segment by segment.

Model (SI units throughout)
---------------------------
State z (16) = [phi_m, phi_p, phi_g, phi_l, x_p, y_p, x_g, y_g, then the 8 rates]; angles are
perturbations of the nominal rotation (theta = Omega t + phi, Omega_g = Omega_p R_bp / R_bg).

* u = R_bp phi_p - R_bg phi_g - y_p + y_g; dead zone f(u) with half gap b.
* Nominal mesh phase: travel = R_bp Omega_p t; breakpoints t = (k + f) T_mesh,
  f in sorted unique {0, frac(eps), frac((s_P - s_A)/p_b)}, T_mesh = p_b / (R_bp Omega_p).
* Discrete mode locked per segment (evaluated at the midpoint): n = floor(travel/p_b),
  slot j at s_j(t) = s_A + travel(t) - (n - j) p_b, in contact iff s_j(mid) <= s_D, pinion tooth
  (n - j) mod Z1, wheel tooth (n - j) mod Z2, friction sign sgn(s_j(mid) - s_P).
* k_j = curve(clamp(s_j, s_A, s_D)) with curve = system.pair_stiffness_curve(crack=...).
* Mesh damping "proportional" (C = c_m K / Kbar), "constant" (C = c_m) or "sqrt"
  (C = 2 zeta sqrt(K m_e)), c_m = 2 zeta sqrt(Kbar m_e), m_e torsional; the damping force is
  switched off while |u| <= b when ``contact_gated_damping``.
* Friction per pair: N_j = |N| k_j / K ("stiffness") or |N| / n_pairs ("equal");
  F_j = -mu N_j sgn_j, F_x = sum F_j, M_fp = sum s_j F_j, M_fg = sum (L - s_j)(-F_j).
* Backlash (b > 0): the contact region (+1: u > b, 0: |u| <= b, -1: u < -b) is locked per
  sub-segment and terminal events on u - b and u + b (direction-aware, only the exits of the
  current region) split the segment; the integration restarts in the new region.

Samples t_k are taken from the dense output of the (sub-)segment containing them; a sample that
coincides with a breakpoint belongs to the later segment (right-hand limit). Breakpoints that
lie within 1e-9 T_mesh of a sample time are snapped onto the sample time so that round-off in
(k + f) T_mesh cannot put the sample on the wrong side.

Entry points
------------
``reference_simulate(response)`` reads ``response.system``, ``.crack``, ``.t``,
``.initial_state``, ``.load_torque``, ``.mean_mesh_stiffness`` (a gearsim Response or any object
with these fields) and returns a :class:`ReferenceResult` with ``states`` (n, 16) and
``accelerations`` (n, 8) at ``response.t``. ``reference_simulate_inputs`` takes the same
inputs as keywords. ``static_state``, ``mean_pair_stiffness``, ``balanced_load_torque`` and
``standin_system`` support self-checks without gearsim's dynamics (docs/dynamics.md §10).
"""
from __future__ import annotations

import math
import time
from bisect import bisect_right
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

CONTINUOUS = 2          # region sentinel: dead zone evaluated from u (no events)
ATOL_SCALE = np.r_[[1e-3] * 4, [1e-5] * 4, [1.0] * 4, [1e-2] * 4]
STATE_NAMES = ("phi_m", "phi_p", "phi_g", "phi_l", "x_p", "y_p", "x_g", "y_g",
               "dphi_m", "dphi_p", "dphi_g", "dphi_l", "dx_p", "dy_p", "dx_g", "dy_g")
ACC_NAMES = ("ddphi_m", "ddphi_p", "ddphi_g", "ddphi_l", "ddx_p", "ddy_p", "ddx_g", "ddy_g")


# ----------------------------------------------------------------------------- parameters
def _params(system, load_torque, mean_mesh_stiffness):
    pair = system.pair
    Rbp = float(pair.pinion.base_radius)
    Rbg = float(pair.wheel.base_radius)
    Ip, Ig = float(system.pinion_inertia), float(system.wheel_inertia)
    Omega_p = float(system.pinion_speed)
    p = SimpleNamespace(
        Rbp=Rbp, Rbg=Rbg,
        Z1=int(pair.pinion.teeth), Z2=int(pair.wheel.teeth),
        pb=float(pair.base_pitch), sA=float(pair.contact_start), sD=float(pair.contact_end),
        sP=float(pair.pitch_point), L=float(pair.line_of_action_length),
        Im=float(system.motor_inertia), Ip=Ip, Ig=Ig, Il=float(system.load_inertia),
        mp=float(system.pinion_mass), mg=float(system.wheel_mass),
        kb=float(system.bearing_stiffness), cb=float(system.bearing_damping),
        kc1=float(system.motor_coupling_stiffness), kc2=float(system.load_coupling_stiffness),
        cc1=float(system.motor_coupling_damping), cc2=float(system.load_coupling_damping),
        Tm=float(system.motor_torque), Omega_p=Omega_p, Omega_g=Omega_p * Rbp / Rbg,
        damping=str(system.mesh_damping), zeta=float(system.mesh_damping_ratio),
        mu=float(system.friction_coefficient), split=str(system.friction_split),
        b=float(system.backlash), gated=bool(system.contact_gated_damping),
        load=str(system.load), TL=float(load_torque), Kbar=float(mean_mesh_stiffness),
        me=Ip * Ig / (Ip * Rbg ** 2 + Ig * Rbp ** 2),
    )
    p.V = Rbp * Omega_p                      # travel speed along the line of action
    p.Tmesh = p.pb / p.V
    p.eps = (p.sD - p.sA) / p.pb
    p.fP = (p.sP - p.sA) / p.pb
    p.cm = 2.0 * p.zeta * math.sqrt(p.Kbar * p.me)
    if p.damping not in ("proportional", "constant", "sqrt"):
        raise ValueError(f"unknown mesh_damping {p.damping!r}")
    if p.split not in ("stiffness", "equal"):
        raise NotImplementedError(f"friction_split {p.split!r} not in the reference")
    if p.load not in ("balanced", "viscous"):
        raise ValueError(f"unknown load {p.load!r}")
    return p


def _frac(x):
    return x - math.floor(x)


def breakpoint_fractions(p):
    """Sorted unique fractions of the mesh period at which the discrete mode changes."""
    fr = sorted({0.0, _frac(p.eps), _frac(p.fP)})
    return fr


def breakpoints(p, t0, t1, samples=None):
    """Breakpoints strictly inside (t0, t1), optionally snapped onto nearby sample times."""
    fr = breakpoint_fractions(p)
    T = p.Tmesh
    k0 = math.floor(t0 / T) - 1
    k1 = math.ceil(t1 / T) + 1
    out = []
    for k in range(k0, k1 + 1):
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


def mode_at(t, p, curves):
    """Locked discrete mode at time t: list of (offset, curve, sgn, pinion_tooth, wheel_tooth).

    s_j(t) = offset + V t. ``curves`` = (healthy, cracked, crack) with crack possibly None.
    """
    healthy, cracked, crack = curves
    travel = p.V * t
    n = math.floor(travel / p.pb)
    slots = []
    j = 0
    while True:
        offset = p.sA - (n - j) * p.pb
        s = offset + travel
        if s > p.sD:
            break
        tp, tw = (n - j) % p.Z1, (n - j) % p.Z2
        curve = healthy
        if crack is not None:
            if crack.gear == "pinion" and tp == int(crack.tooth) % p.Z1:
                curve = cracked
            elif crack.gear == "wheel" and tw == int(crack.tooth) % p.Z2:
                curve = cracked
        sgn = 1.0 if s > p.sP else (-1.0 if s < p.sP else 0.0)
        slots.append((offset, curve, sgn, tp, tw))
        j += 1
    return slots


# ----------------------------------------------------------------------------- stiffness curve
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


# ----------------------------------------------------------------------------- right-hand side
def make_rhs(p, slots, region, diag=False):
    """RHS closure for one locked mode.

    region: None (b == 0: f(u) = u, contact iff u != 0), +1 / 0 / -1 (b > 0, locked), or
    CONTINUOUS (dead zone and contact evaluated from u at every call, no events).
    diag: return (dz, (N, F_x, P_f, K)) with the friction power
    P_f = -sum F_j (theta_p' s_j - theta_g' (L - s_j)) (absolute speeds).
    """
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
    sl = tuple((off, curve, sgn) for off, curve, sgn, _, _ in slots)
    npairs = len(sl)
    sqrt = math.sqrt
    array = np.array
    Omega_p = p.Omega_p

    def rhs(t, z):
        (pm, pp, pg, pl, xp, yp, xg, yg, vm, vp, vg, vl, vxp, vyp, vxg, vyg) = z.tolist()
        K = 0.0
        ks = []
        ss = []
        for off, curve, _ in sl:
            s = off + V * t
            sc = sA if s < sA else (sD if s > sD else s)
            k = float(curve(sc))
            ks.append(k)
            ss.append(s)
            K += k
        u = Rbp * pp - Rbg * pg - yp + yg
        ud = Rbp * vp - Rbg * vg - vyp + vyg
        if region is None:
            f = u
            contact = u != 0.0
        elif region == CONTINUOUS:
            if u > b:
                f, contact = u - b, True
            elif u < -b:
                f, contact = u + b, True
            else:
                f, contact = 0.0, False
        elif region > 0:
            f = u - b
            contact = True
        elif region < 0:
            f = u + b
            contact = True
        else:
            f = 0.0
            contact = False
        if damping == "proportional":
            C = cK * K
        elif damping == "constant":
            C = cm
        else:
            C = two_zeta * sqrt(K * me)
        N = K * f
        if contact or not gated:
            N += C * ud
        Fx = Mfp = Mfg = Pf = 0.0
        if mu > 0.0 and K > 0.0:
            aN = abs(N)
            for i in range(npairs):
                Nj = aN / npairs if equal else aN * ks[i] / K
                Fj = -mu * Nj * sl[i][2]
                Fx += Fj
                Mfp += ss[i] * Fj
                Mfg -= (L - ss[i]) * Fj
                if diag:
                    Pf -= Fj * ((Omega_p + vp) * ss[i] - (Omega_g + vg) * (L - ss[i]))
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
            return dz, (N, Fx, Pf, K)
        return dz

    return rhs


def mesh_deflection(p, z):
    """u for a state vector or an (n, 16) array."""
    z = np.asarray(z)
    return p.Rbp * z[..., 1] - p.Rbg * z[..., 2] - z[..., 5] + z[..., 7]


def _events_for(p, region, y_start):
    """Terminal events leaving the locked region; list of (event, new_region).

    Only the exits of the current region are watched (direction-aware). solve_ivp detects a
    crossing from the signs at step ends, (g_old <= 0 <= g_new) for an upward crossing: right
    after a restart at a crossing, g(start) is ~0 with either sign from round-off, and a sign on
    the wrong side would hide a re-crossing inside the first step (grazing). So if g(start) is
    not strictly on the near side, the event function is shifted by g(start) plus a margin
    1e-12 b (moves the event by ~1e-17 m of deflection).
    """
    Rbp, Rbg, b = p.Rbp, p.Rbg, p.b
    u_start = Rbp * y_start[1] - Rbg * y_start[2] - y_start[5] + y_start[7]
    eta = 1e-12 * b

    def ev(level, direction):
        g0 = u_start - level
        shift = g0 + direction * eta if direction * g0 >= -eta else 0.0
        c = level + shift

        def e(t, z):
            return Rbp * z[1] - Rbg * z[2] - z[5] + z[7] - c
        e.terminal = True
        e.direction = direction
        return e

    if region > 0:
        return [(ev(b, -1.0), 0)]
    if region < 0:
        return [(ev(-b, 1.0), 0)]
    return [(ev(b, 1.0), 1), (ev(-b, -1.0), -1)]


def _missed_exit(sol, evs, t_lo, t_hi, n_interior=8):
    """Exit of the region inside a step that solve_ivp's step-end sign test cannot see.

    A graze (u dips through +-b and back within one step) leaves equal signs at both step ends.
    Scan the dense output at n_interior points per step in (t_lo, t_hi); return the first
    crossing as (t, state, new_region) or None.
    """
    st = np.asarray(sol.t)  # scipy >= 1.17 returns a list after a terminal event
    ts = st[(st >= t_lo) & (st <= t_hi)]
    ts = np.unique(np.r_[t_lo, ts, t_hi])
    if ts.size < 2:
        return None
    w = (np.arange(1, n_interior + 1) / (n_interior + 1))
    tf = (ts[:-1, None] + np.diff(ts)[:, None] * w[None, :]).ravel()
    Z = sol.sol(tf)
    best = None
    for e, new in evs:
        g = e(tf, Z) * e.direction
        idx = np.flatnonzero(g >= 0.0)
        if idx.size == 0:
            continue
        i = int(idx[0])
        a = tf[i - 1] if i > 0 else t_lo
        b_ = tf[i]
        if best is not None and a >= best[0]:
            continue

        def h(t, e=e):
            return float(e(t, sol.sol(t)))
        if h(a) * e.direction >= 0.0:          # already crossed at a (only if a == t_lo)
            continue
        te = brentq(h, a, b_, xtol=1e-18, rtol=4 * np.finfo(float).eps)
        best = (te, new)
    if best is None:
        return None
    te, new = best
    return (float(te), sol.sol(te), new)


# ----------------------------------------------------------------------------- driver
@dataclass
class ReferenceResult:
    t: np.ndarray
    states: np.ndarray
    accelerations: np.ndarray
    mesh_deflection: np.ndarray
    mesh_force: np.ndarray                          # N at the samples
    friction_force: np.ndarray                      # F_x on the pinion
    friction_power: np.ndarray                      # P_f (W), >= 0 away from pitch crossings
    mesh_stiffness: np.ndarray                      # K at the samples
    events: list = field(default_factory=list)      # (t, old_region, new_region)
    n_segments: int = 0
    nfev: int = 0
    elapsed: float = 0.0
    min_gap_margin: float = math.inf                # min over samples of |u| - b
    n_grazes: int = 0                               # exits found only by the interior scan
    params: SimpleNamespace | None = None

    @property
    def separated(self):
        """True if the teeth left contact (|u| <= b) at some instant."""
        return any(new == 0 for _, _, new in self.events) or self.min_gap_margin <= 0.0


def reference_simulate(response, *, rtol=1e-10, atol=None, system=None, crack="from_response",
                       backlash_mode="events"):
    """Reference states/accelerations at ``response.t`` for the inputs of a gearsim Response."""
    return reference_simulate_inputs(
        system=response.system if system is None else system,
        crack=response.crack if crack == "from_response" else crack,
        t=np.asarray(response.t, dtype=float),
        initial_state=np.asarray(response.initial_state, dtype=float),
        load_torque=float(response.load_torque),
        mean_mesh_stiffness=float(response.mean_mesh_stiffness),
        rtol=rtol, atol=atol, backlash_mode=backlash_mode,
    )


def reference_simulate_inputs(*, system, t, initial_state, load_torque, mean_mesh_stiffness,
                              crack=None, rtol=1e-10, atol=None, t0=0.0,
                              backlash_mode="events"):
    """Integrate from ``t0`` (default 0) with ``initial_state`` and sample at ``t``.

    backlash_mode: "events" (default: locked contact region, terminal events at u = +-b) or
    "continuous" (cross-check only: f(u) and the damping gate from u at every RHS call; the
    RHS then has kinks/jumps inside steps, so it is less accurate per step).
    """
    t_start = time.perf_counter()
    p = _params(system, load_torque, mean_mesh_stiffness)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) <= 0) or t[0] < t0:
        raise ValueError("t must be increasing and >= t0")
    y = np.asarray(initial_state, dtype=float).copy()
    if y.shape != (16,):
        raise ValueError("initial_state must have shape (16,)")
    if atol is None:
        atol = rtol * ATOL_SCALE
    healthy = fast_curve(system.pair_stiffness_curve(crack=None), p.sA, p.sD)
    cracked = (fast_curve(system.pair_stiffness_curve(crack=crack), p.sA, p.sD)
               if crack is not None else healthy)
    curves = (healthy, cracked, crack)

    t_end = float(t[-1])
    edges = [float(t0), *breakpoints(p, t0, t_end, t), t_end]
    n = t.size
    Y = np.full((n, 16), np.nan)
    A = np.full((n, 8), np.nan)
    D = np.full((n, 4), np.nan)
    if backlash_mode not in ("events", "continuous"):
        raise ValueError(f"unknown backlash_mode {backlash_mode!r}")
    if p.b > 0.0 and backlash_mode == "continuous":
        region = CONTINUOUS
    elif p.b > 0.0:
        u0 = float(mesh_deflection(p, y))
        region = 1 if u0 > p.b else (-1 if u0 < -p.b else 0)
    else:
        region = None
    events = []
    n_grazes = 0
    nfev = 0
    n_seg = 0
    for iseg, (ta, tb) in enumerate(zip(edges[:-1], edges[1:])):
        last = iseg == len(edges) - 2
        slots = mode_at(0.5 * (ta + tb), p, curves)
        n_seg += 1
        tc = ta
        while True:
            rhs = make_rhs(p, slots, region)
            if region is None or region == CONTINUOUS:
                evs = []
            else:
                evs = _events_for(p, region, y)
            sol = solve_ivp(rhs, (tc, tb), y, method="DOP853", rtol=rtol, atol=atol,
                            dense_output=True, events=[e for e, _ in evs] or None)
            assert sol.success, sol.message
            nfev += sol.nfev
            hit = None
            if sol.status == 1:
                for i, (e, new) in enumerate(evs):
                    if sol.t_events[i].size:
                        hit = (float(sol.t_events[i][0]), sol.y_events[i][0], new)
                        break
            if evs:
                missed = _missed_exit(sol, evs, tc, hit[0] if hit is not None else tb)
                if missed is not None:
                    hit = missed
                    n_grazes += 1
            hi = hit[0] if hit is not None else tb
            i0 = int(np.searchsorted(t, tc, side="left"))
            i1 = n if (last and hit is None) else int(np.searchsorted(t, hi, side="left"))
            if i1 > i0:
                Yi = sol.sol(t[i0:i1]).T
                Y[i0:i1] = Yi
                rhs_d = make_rhs(p, slots, region, diag=True)
                for k in range(i0, i1):
                    dz, dg = rhs_d(float(t[k]), Y[k])
                    A[k] = dz[8:]
                    D[k] = dg
            if hit is None:
                y = sol.y[:, -1].copy()
                if evs:                                 # consistency: no exit was missed
                    ue = float(mesh_deflection(p, y))
                    tol = 1e-9 * p.b
                    ok = (ue >= p.b - tol if region > 0 else ue <= -p.b + tol if region < 0
                          else abs(ue) <= p.b + tol)
                    assert ok, (tb, region, ue)
                break
            te, ye, new = hit
            events.append((te, region, new))
            if len(events) > 10_000_000:
                raise RuntimeError("too many backlash events")
            y = np.array(ye, dtype=float)
            region = new
            tc = te
            if tc >= tb:
                break
    u = mesh_deflection(p, Y)
    margin = float(np.min(np.abs(u) - p.b)) if p.b > 0 else math.inf
    assert np.all(np.isfinite(Y)) and np.all(np.isfinite(A))
    return ReferenceResult(t=t, states=Y, accelerations=A, mesh_deflection=u, mesh_force=D[:, 0],
                           friction_force=D[:, 1], friction_power=D[:, 2],
                           mesh_stiffness=D[:, 3], events=events,
                           n_segments=n_seg, nfev=nfev, elapsed=time.perf_counter() - t_start,
                           min_gap_margin=margin, n_grazes=n_grazes, params=p)


# ----------------------------------------------------------------------------- static start helpers (docs/dynamics.md §10)
def mean_pair_stiffness(system, crack=None, n=20001):
    """Kbar = (1/p_b) int_{s_A}^{s_D} k(s) ds (healthy curve unless a crack is given)."""
    pair = system.pair
    s = np.linspace(pair.contact_start, pair.contact_end, n)
    k = np.asarray(system.pair_stiffness_curve(crack=crack)(s), dtype=float)
    return float(np.trapezoid(k, s) / pair.base_pitch)


def friction_torque_loss(system, n=20001):
    """Quasi-static Delta T_f = mu (1 + rho) <sum_i |N_i| |s_i - s_P|> (docs/dynamics.md §6)."""
    pair = system.pair
    mu = float(system.friction_coefficient)
    if mu == 0.0:
        return 0.0
    Rbp, Rbg = pair.pinion.base_radius, pair.wheel.base_radius
    N0 = system.motor_torque / Rbp
    curve = system.pair_stiffness_curve(crack=None)
    pb, sA, sD, sP = pair.base_pitch, pair.contact_start, pair.contact_end, pair.pitch_point
    tau = (np.arange(n) + 0.5) / n * pb
    K = np.zeros(n)
    acc = np.zeros(n)
    ks = []
    for j in range(int(math.ceil((sD - sA) / pb)) + 1):
        s = sA + tau + j * pb
        inside = s <= sD
        k = np.where(inside, curve(np.clip(s, sA, sD)), 0.0)
        ks.append((s, k))
        K += k
    for s, k in ks:
        if system.friction_split == "equal":
            npairs = sum((kk > 0).astype(float) for _, kk in ks)
            share = np.where(k > 0, 1.0 / npairs, 0.0)
        else:
            share = k / K
        acc += N0 * share * np.abs(s - sP)
    return float(mu * (1.0 + Rbp / Rbg) * acc.mean())


def balanced_load_torque(system):
    pair = system.pair
    rho = pair.pinion.base_radius / pair.wheel.base_radius
    return float((system.motor_torque - friction_torque_loss(system)) / rho)


def static_state(system, mean_mesh_stiffness, load_torque):
    """Static start of docs/dynamics.md §10, literally: frictionless equilibrium with Kbar, and
    phi_l0 = phi_g0 - T_l / k_c2 with the given (balanced, friction-corrected) load torque.

    With friction this twist differs from the frictionless R_bg N0 / k_c2 by
    Delta T_f (R_bg/R_bp) / k_c2 (5e-6 rad at mu = 0.06): a small start transient.
    """
    pair = system.pair
    Rbp, Rbg = pair.pinion.base_radius, pair.wheel.base_radius
    N0 = system.motor_torque / Rbp
    z = np.zeros(16)
    yp, yg = N0 / system.bearing_stiffness, -N0 / system.bearing_stiffness
    u0 = system.backlash + N0 / mean_mesh_stiffness
    pp = 0.0
    pg = (Rbp * pp - yp + yg - u0) / Rbg
    z[0] = pp + system.motor_torque / system.motor_coupling_stiffness
    z[1] = pp
    z[2] = pg
    z[3] = pg - load_torque / system.load_coupling_stiffness
    z[5], z[7] = yp, yg
    return z


# ----------------------------------------------------------------------------- stand-ins
class StandInSystem(SimpleNamespace):
    """Duck-typed stand-in for gearsim.System (paper defaults of docs/dynamics.md §11).

    ``curve`` (optional): a callable k(s) used for every pair (healthy and cracked), e.g. a
    constant-total trapezoid; otherwise the potential-energy pair stiffness of gearsim's
    stiffness API (``gearsim.pair_stiffness``) on a 2001-point grid, as a degree-40 Chebyshev
    fit (``curve_kind="chebyshev"``, smooth: DOP853 keeps its order) or linearly interpolated
    (``curve_kind="linear"``: kinks every grid cell, ~10x more RHS evaluations).
    """

    def pair_stiffness_curve(self, crack=None):
        if getattr(self, "curve", None) is not None:
            return self.curve
        if self.tvms == "rectangular":
            k0 = float(self.rectangular_pair_stiffness)
            if crack is not None:
                k0 *= 1.0 - float(getattr(crack, "loss", 0.2))

            def rect(s, k0=k0):
                return k0 + 0.0 * np.asarray(s, dtype=float)
            return rect
        import gearsim
        key = ("_grid", None if crack is None else id(crack))
        cache = self.__dict__.setdefault("_cache", {})
        if key not in cache:
            pair = self.pair
            s = np.linspace(pair.contact_start, pair.contact_end, 2001)
            k = np.asarray(gearsim.pair_stiffness(pair, s, crack=crack,
                                                  root_model=self.root_model).total, float)
            cache[key] = (s, k)
        s_grid, k_grid = cache[key]
        if getattr(self, "curve_kind", "chebyshev") == "linear":
            def interp(s, s_grid=s_grid, k_grid=k_grid):
                return np.interp(s, s_grid, k_grid)
            return interp
        return chebyshev_callable(s_grid, k_grid)


def standin_system(**overrides):
    import gearsim
    fields = dict(
        pair=gearsim.GearPair.paper(),
        pinion_mass=0.3083, wheel_mass=0.4439,
        pinion_inertia=0.963e-4, wheel_inertia=1.998e-4,
        motor_inertia=0.0043, load_inertia=0.0045,
        bearing_stiffness=6.56e8, bearing_damping=1.8e3,
        motor_coupling_stiffness=4.4e4, load_coupling_stiffness=4.4e4,
        motor_coupling_damping=5.0, load_coupling_damping=5.0,
        motor_torque=20.0, pinion_speed=2400.0 * 2.0 * math.pi / 60.0,
        mesh_damping="proportional", mesh_damping_ratio=0.07,
        friction_coefficient=0.0, friction_split="stiffness",
        backlash=0.0, contact_gated_damping=True, load="balanced",
        tvms="potential_energy", rectangular_pair_stiffness=2.3e8, root_model="block",
        curve=None, curve_kind="chebyshev",
    )
    unknown = set(overrides) - set(fields)
    if unknown:
        raise TypeError(f"unknown fields {sorted(unknown)}")
    fields.update(overrides)
    return StandInSystem(**fields)


def standin_response(system, *, duration, fs=20000.0, crack=None, initial_state=None,
                     mean_mesh_stiffness=None, load_torque=None):
    """A SimpleNamespace with the Response fields reference_simulate reads."""
    if mean_mesh_stiffness is None:
        mean_mesh_stiffness = mean_pair_stiffness(system)
    if load_torque is None:
        load_torque = balanced_load_torque(system)
    if initial_state is None:
        initial_state = static_state(system, mean_mesh_stiffness, load_torque)
    t = np.arange(int(round(duration * fs)) + 1) / fs
    return SimpleNamespace(system=system, crack=crack, t=t, initial_state=initial_state,
                           load_torque=load_torque, mean_mesh_stiffness=mean_mesh_stiffness)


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
