"""Independent SciPy reference for gearsim's 8-DOF spur-gear dynamics.

Written from the model of docs/dynamics.md (sections 1-10, 14) and docs/integrator.md (5-7, 10) and the equations fixed in
the test brief, without looking at gearsim's dynamics source. Pure Python floats in the
right-hand side, ``scipy.integrate.solve_ivp(method="DOP853")`` segment by segment.

The state, the equations of motion with the aggregate mesh model and the static start are in
tests/reference_eom.py, the scalar-fast stiffness curve in tests/reference_curves.py; this
module holds the segments and the driver.

Segments
--------
* Nominal mesh phase: travel = R_bp Omega_p t; breakpoints t = (k + f) T_mesh,
  f in sorted unique {0, frac(eps), frac((s_P - s_A)/p_b)}, T_mesh = p_b / (R_bp Omega_p).
* Discrete mode locked per segment (evaluated at the midpoint): n = floor(travel/p_b),
  slot j at s_j(t) = s_A + travel(t) - (n - j) p_b, in contact iff s_j(mid) <= s_D, pinion tooth
  (n - j) mod Z1, wheel tooth (n - j) mod Z2, friction sign sgn(s_j(mid) - s_P).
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
The sibling modules are imported by name: tests/ must be on sys.path (pytest's ``pythonpath``;
benchmarks/bench_dynamics.py adds it).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from reference_curves import FastCurve, chebyshev_callable, constant_total_curve, fast_curve  # noqa: F401
from reference_eom import (  # noqa: F401  (the aggregate reference's names, as the tests use them)
    ACC_NAMES, ATOL_SCALE, CONTINUOUS, STATE_NAMES, _params, balanced_load_torque, friction_torque_loss,
    make_rhs, mean_pair_stiffness, mesh_deflection, static_state)


# ----------------------------------------------------------------------------- segments
def _frac(x):
    return x - math.floor(x)


def breakpoint_fractions(p):
    """Sorted unique fractions of the mesh period at which the discrete mode changes."""
    fr = sorted({0.0, _frac(p.eps), _frac(p.fP)})
    return fr


def breakpoints(p, t0, t1, samples=None, fractions=None):
    """Breakpoints strictly inside (t0, t1) at the mesh-period ``fractions`` (default: where
    the discrete mode changes), optionally snapped onto nearby sample times."""
    fr = breakpoint_fractions(p) if fractions is None else fractions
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


def samples_in(t, t_lo, t_hi, to_end):
    """[i0, i1) of the samples t that the (sub-)segment [t_lo, t_hi) holds: a sample on its
    end belongs to the next one (right-hand limit), except at the end of the run (``to_end``:
    the last sub-segment holds every sample left)."""
    i0 = int(np.searchsorted(t, t_lo, side="left"))
    i1 = t.size if to_end else int(np.searchsorted(t, t_hi, side="left"))
    return i0, i1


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


# ----------------------------------------------------------------------------- backlash events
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


def first_exit(sol, evs, t_lo, t_hi):
    """(exit, grazed): the first exit of the region in (t_lo, t_hi] as (t, state, new region)
    or None, from solve_ivp's events or else (``grazed``) from the interior scan."""
    hit = None
    if sol.status == 1:
        for i, (e, new) in enumerate(evs):
            if sol.t_events[i].size:
                hit = (float(sol.t_events[i][0]), sol.y_events[i][0], new)
                break
    if evs:
        missed = _missed_exit(sol, evs, t_lo, hit[0] if hit is not None else t_hi)
        if missed is not None:
            return missed, True
    return hit, False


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
            hit, grazed = first_exit(sol, evs, tc, tb)
            n_grazes += grazed
            i0, i1 = samples_in(t, tc, hit[0] if hit is not None else tb, last and hit is None)
            if i1 > i0:
                Y[i0:i1] = sol.sol(t[i0:i1]).T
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
