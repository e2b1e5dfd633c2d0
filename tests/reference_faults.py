"""Independent SciPy reference for gearsim's tooth faults: spall, chipped and broken teeth.

Written from the fault model (the docstrings of ``gearsim.Spall``, ``ChippedTooth`` and
``BrokenTooth``, docs/real_gears.md §1-6, docs/dynamics.md, docs/integrator.md), not from
gearsim's Rust source. It reuses tests/reference_contact.py (separations, per-pair contact
boundaries, right-hand side, events, graze scan, quasi-static deflection) and
tests/reference_dynamics.py (parameters, the aggregate right-hand side and backlash events).

Fault model (SI units; positions s along the line of action from N1)
--------------------------------------------------------------------
Pair i entered at mesh count n_i and holds pinion tooth n_i mod Z1 and wheel tooth
n_i mod Z2 (real_gears.md §1). A fault acts on every pair that holds its tooth:

* ``ChippedTooth(h)``: the tooth's tip circle becomes r_a - h. On the pinion the pair's contact
  window [s_A, s_D] ends at sqrt((r_a - h)^2 - r_b^2) (the roll length of the pinion flank
  point at radius r_a - h), on the wheel it starts at L - sqrt((r_aw - h)^2 - r_bw^2)
  (L = N1N2, the wheel's roll length being L - s). Outside its window the pair's k = 0.
* ``BrokenTooth``: an empty window, k = 0 over the whole contact.
* ``Spall(position, length, width w, depth d)``: over [position, position + length] the
  pair is two parallel strips (the potential-energy springs all scale with the face width in
  compliance, so a strip of width w is k(s) w / L_face):

      intact strip  k(s)(1 - w/L_face) at the pair's separation e_i,
      pit strip     k(s) w/L_face      at e_i + d on the drive side.

  The pit lies d below the drive flank; the back flank is intact, so the pit strip's back
  boundary is the intact one's. A strip of zero width (w = L_face: no intact strip) does not
  exist. Each strip is a contact element of docs/real_gears.md §2 on its own: its own state
  (drive / open / back), events on its own two boundaries, damping share c_i = C(K_d) k_i/K_d
  on its own deformation rate, friction from its own force |N_i|.

Paths. With a spall (or with any separation: relief, deviations, imposed TE) the run is the
per-pair model over the strips (:func:`reference_faults_strips`); with only chipped and broken
teeth it is the aggregate model of dynamics.md §4, N = K(t) f(u) + C(K) u' H, with
K = sum_j k_j [s_j in the window of pair j] (:func:`reference_faults_aggregate`). In the
aggregate model the teeth do not touch where K = 0 (no pair carries): there f and the damping
are 0 whatever the backlash region (no damping across the free flight, for every damping law).

Breakpoints: those of reference_contact (pair set, pitch crossing, relief starts) plus the fault
edges, each chip window end and pit edge inside (s_A, s_D), in every mesh period. The window
of each pair and its strips are locked per segment (read at the midpoint). At a breakpoint a
strip still in contact keeps its state; a strip entering (a pair entering, a pit starting or
ending) takes the state its boundaries give at that instant. A strip is identified by its pair
(n_i) and its kind (intact / pit): the intact strip of a pitted pair is the pair's one strip
before and after the pit, with a smaller k over it.

How the pit depth enters: on the drive side a pit strip is the intact one with its separation
e_i + d, i.e. with the rigid part r_i + d; on the back side it is the intact one. The reference
evaluates a strip through two views of a reference_contact Slot (``drive_view`` with r + d,
``back_view`` with r), so that reference_contact's boundaries, right-hand side and events are
used unchanged.

Friction: ``friction_split="stiffness"`` only (each strip's |N_i|; aggregate |N| k_j/K, 0 for
a pair that carries nothing). ``"equal"`` and ``"single"`` share |N| among the pairs that
carry (docs/faults.md); the reference leaves them out and test_fault_reference.py holds the
two kernel paths equal on them instead.

``contact_lost``: some instant at which no strip is closed (an empty strip set included: a
broken tooth alone in the mesh); aggregate path: a segment with K = 0, or the backlash region
left. ``back_contact``: some strip on its back flank; aggregate path without backlash (no
events): u < 0 at a sample.

The start state is taken from the Response (as reference_contact does); :func:`fault_static_state`
gives the documented one (real_gears.md §2.5: dynamics.md §10 shifted by delta(0) - N0/K(0),
delta(0) the quasi-static deflection of the strips at t = 0 with separations e_i (+ d), K(0)
the stiffness of ideal teeth) for a separate check.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

import reference_contact as rc
import reference_dynamics as rd

DRIVE, OPEN, BACK = rc.DRIVE, rc.OPEN, rc.BACK
STATE_NAMES, ACC_NAMES = rc.STATE_NAMES, rc.ACC_NAMES
INTACT, PIT = "intact", "pit"
EDGE_MERGE = 1e-9        # fault-edge fractions this close to another breakpoint are merged


# ----------------------------------------------------------------------------- the faults
class FaultTable:
    """The faults of a run resolved on the pair, from the fault model's equations."""

    def __init__(self, system, faults):
        pair = system.pair
        self.sA, self.sD = float(pair.contact_start), float(pair.contact_end)
        self.L = float(pair.line_of_action_length)
        self.face = min(float(pair.pinion.face_width), float(pair.wheel.face_width))
        self.Z = {"pinion": int(pair.pinion.teeth), "wheel": int(pair.wheel.teeth)}
        self.windows = {}            # (gear, tooth) -> (lo, hi)
        self.pits = {}               # (gear, tooth) -> [(a, b, width fraction, depth)]
        self.faults = tuple(faults)
        edges = set()
        for f in self.faults:
            name = type(f).__name__
            gear = str(f.gear)
            key = (gear, int(f.tooth) % self.Z[gear])
            lo, hi = self.windows.get(key, (self.sA, self.sD))
            if name == "BrokenTooth":
                lo, hi = math.inf, -math.inf
            elif name == "ChippedTooth":
                g = pair.pinion if gear == "pinion" else pair.wheel
                roll = math.sqrt((float(g.tip_radius) - float(f.height)) ** 2 - float(g.base_radius) ** 2)
                if gear == "pinion":
                    hi = min(hi, roll)
                    edges.add(roll)
                else:
                    lo = max(lo, self.L - roll)
                    edges.add(self.L - roll)
            elif name == "Spall":
                a, b = float(f.position), float(f.position) + float(f.length)
                self.pits.setdefault(key, []).append((a, b, float(f.width) / self.face, float(f.depth)))
                edges.update((a, b))
            else:
                raise NotImplementedError(f"fault {name} is not in the reference")
            self.windows[key] = (lo, hi)
        self.edges = sorted(x for x in edges if self.sA < x < self.sD)

    @property
    def has_pits(self):
        return bool(self.pits)

    def _keys(self, tp, tw):
        return (("pinion", tp % self.Z["pinion"]), ("wheel", tw % self.Z["wheel"]))

    def window(self, tp, tw):
        lo, hi = self.sA, self.sD
        for key in self._keys(tp, tw):
            a, b = self.windows.get(key, (self.sA, self.sD))
            lo, hi = max(lo, a), min(hi, b)
        return lo, hi

    def carries(self, tp, tw, s):
        lo, hi = self.window(tp, tw)
        return lo <= s <= hi

    def strips(self, tp, tw, s):
        """[(kind, width fraction, depth)] of the pair (tp, tw) at s (a segment midpoint)."""
        if not self.carries(tp, tw, s):
            return []
        over = [(w, d) for key in self._keys(tp, tw) for a, b, w, d in self.pits.get(key, ())
                if a <= s <= b]
        if not over:
            return [(INTACT, 1.0, 0.0)]
        if len(over) > 1:
            raise NotImplementedError("two pits on one pair at one position")
        w, d = over[0]
        out = [(INTACT, 1.0 - w, 0.0)] if w < 1.0 else []
        return out + [(PIT, w, d)]

    def fractions(self, pb):
        """Mesh-period fractions of the fault edges."""
        return [rd._frac((s - self.sA) / pb) for s in self.edges]


def fault_fractions(p, sep, table):
    """reference_contact's breakpoint fractions plus the fault edges, merged within EDGE_MERGE."""
    out = list(rc.breakpoint_fractions(p, sep))
    for f in table.fractions(p.pb):
        if all(min(abs(f - g), 1.0 - abs(f - g)) > EDGE_MERGE for g in out):
            out.append(f)
    return sorted(out)


# ----------------------------------------------------------------------------- strips
class Scaled:
    """k(s) times a width fraction."""

    def __init__(self, curve, fraction):
        self.curve, self.fraction = curve, fraction

    def __call__(self, s):
        return self.curve(s) * self.fraction


@dataclass
class Strip(rc.Slot):
    kind: str = INTACT
    fraction: float = 1.0
    depth: float = 0.0
    pair_n: int = 0          # mesh count of the strip's pair (``n`` is the strip key)

    def drive_view(self):
        """The strip as a reference_contact slot for its drive boundary: e_i + d."""
        return dataclasses.replace(self, r=self.r + self.depth) if self.depth else self

    def back_view(self):
        return self


def strips_at(t, p, sep, table, healthy):
    """The strips in contact at t (locked over a segment), newest pair first."""
    out = []
    for sl in rc.slots_at(t, p, sep, (healthy, healthy, None)):
        s = sl.offset + p.V * t
        for kind, w, d in table.strips(sl.tp, sl.tw, s):
            out.append(Strip(n=(sl.n, kind), offset=sl.offset, curve=Scaled(healthy, w), sgn=sl.sgn,
                             tp=sl.tp, tw=sl.tw, r=sl.r, active=sl.active, kind=kind, fraction=w,
                             depth=d, pair_n=sl.n))
    return out


def strip_boundaries(p, sep, st, t, z):
    """(drive boundary u - e_i - d - b, back boundary u - e_c - r_i + p^c_i + b)."""
    return (rc.boundaries(p, sep, st.drive_view(), t, z)[0],
            rc.boundaries(p, sep, st.back_view(), t, z)[1])


def state_from_boundaries(p, sep, st, t, z):
    gd, gb = strip_boundaries(p, sep, st, t, z)
    return DRIVE if gd > 0.0 else (BACK if gb < 0.0 else OPEN)


def make_strip_rhs(p, sep, strips, states, diag=False):
    """reference_contact's right-hand side over the strips: each in the view of the side it
    touches (the rate of an open strip does not involve r)."""
    views = [st.back_view() if states[st.n] == BACK else st.drive_view() for st in strips]
    return rc.make_rhs(p, sep, views, states, diag=diag)


_DRIVE_MOVES = {(DRIVE, OPEN), (OPEN, DRIVE)}


def make_strip_events(p, sep, strips, states, t_start, y_start):
    """reference_contact's events: the drive-boundary ones from the drive views, the
    back-boundary ones from the back views. [(event, strip index, new state)]."""
    out = []
    for views, drive_side in (([st.drive_view() for st in strips], True),
                              ([st.back_view() for st in strips], False)):
        for ev, i, new in rc.make_events(p, sep, views, states, t_start, y_start):
            if ((states[strips[i].n], new) in _DRIVE_MOVES) == drive_side:
                out.append((ev, i, new))
    return out


# ----------------------------------------------------------------------------- drivers
@dataclass
class FaultResult(rc.ContactResult):
    path: str = ""                          # "strips" or "aggregate"
    table: FaultTable | None = None
    min_pit_margin: float = math.inf        # pit strips: min over samples of |drive boundary|


def reference_faults(response, *, rtol=1e-10, atol=None, t_final=None, faults=None):
    """Reference at ``response.t`` for ``response.system`` with ``response.faults`` (or
    ``faults``), from ``response.initial_state``; the path as gearsim chooses it."""
    if getattr(response, "crack", None) is not None:
        raise NotImplementedError("the fault reference has no crack")
    return reference_faults_inputs(
        system=response.system, faults=response.faults if faults is None else faults,
        t=np.asarray(response.t, dtype=float), initial_state=np.asarray(response.initial_state, float),
        load_torque=float(response.load_torque), mean_mesh_stiffness=float(response.mean_mesh_stiffness),
        rtol=rtol, atol=atol, t_final=t_final)


def reference_faults_inputs(*, system, faults, t, initial_state, load_torque, mean_mesh_stiffness,
                            rtol=1e-10, atol=None, t_final=None, path=None):
    p = rd._params(system, load_torque, mean_mesh_stiffness)
    sep = rc.Separations(system, p)
    table = FaultTable(system, faults)
    if p.mu > 0.0 and p.split != "stiffness" and table.faults:
        # |N| / n_pairs or |N| on the newest pair: not defined for a pair that carries nothing
        raise NotImplementedError("friction_split other than 'stiffness' with faults")
    if path is None:
        path = "strips" if (table.has_pits or sep.any) else "aggregate"
    fn = reference_faults_strips if path == "strips" else reference_faults_aggregate
    return fn(system=system, table=table, p=p, sep=sep, t=t, initial_state=initial_state,
              rtol=rtol, atol=atol, t_final=t_final)


def _setup(system, p, t, initial_state, rtol, atol, t_final, fr):
    if str(getattr(system, "deadzone_on", "full")) != "full":
        raise NotImplementedError("deadzone_on='torsional' is not in the fault reference")
    if str(getattr(system, "radius", "base")) != "base":
        raise NotImplementedError("radius='pitch' is not in the fault reference")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) <= 0) or t[0] < 0.0:
        raise ValueError("t must be increasing and >= 0")
    atol = rtol * rd.ATOL_SCALE if atol is None else atol
    t_end = float(t[-1]) if t_final is None else max(float(t[-1]), float(t_final))
    edges = [0.0, *rc.breakpoints(p, fr, 0.0, t_end, t), t_end]
    return t, np.asarray(initial_state, float).copy(), atol, edges


def reference_faults_strips(*, system, table, p, sep, t, initial_state, rtol=1e-10, atol=None,
                            t_final=None):
    """Per-pair (strip) reference: reference_contact's driver over the strips."""
    t0_wall = time.perf_counter()
    healthy = rc.pair_curve(system, p)
    t, y, atol, edges = _setup(system, p, t, initial_state, rtol, atol, t_final,
                               fault_fractions(p, sep, table))
    n = t.size
    Y, A, D = np.full((n, 16), np.nan), np.full((n, 8), np.nan), np.full((n, 3), np.nan)
    log = [None] * n
    res = FaultResult(t=t, states=Y, accelerations=A, mesh_deflection=None, mesh_force=None,
                      friction_force=None, mesh_stiffness=None, pair_states=log, params=p,
                      separations=sep, path="strips", table=table)
    states = {}
    for iseg, (ta, tb) in enumerate(itertools.pairwise(edges)):
        last = iseg == len(edges) - 2
        strips = strips_at(0.5 * (ta + tb), p, sep, table, healthy)
        res.n_segments += 1
        states = {st.n: (states[st.n] if st.n in states else state_from_boundaries(p, sep, st, ta, y))
                  for st in strips}
        _flags(res, states)
        tc = ta
        while True:
            rhs = make_strip_rhs(p, sep, strips, states)
            evs = make_strip_events(p, sep, strips, states, tc, y)
            sol = solve_ivp(rhs, (tc, tb), y, method="DOP853", rtol=rtol, atol=atol,
                            dense_output=True, events=[e for e, _, _ in evs] or None)
            assert sol.success, sol.message
            res.nfev += sol.nfev
            hit = None
            if sol.status == 1:
                for j in range(len(evs)):
                    if sol.t_events[j].size:
                        tj = float(sol.t_events[j][0])
                        if hit is None or tj < hit[0]:
                            hit = (tj, j)
            graze = rc._graze(sol, evs, tc, hit[0] if hit is not None else tb) if evs else None
            if graze is not None and (hit is None or graze[0] < hit[0]):
                hit = graze
                res.n_grazes += 1
            hi = hit[0] if hit is not None else tb
            i0 = int(np.searchsorted(t, tc, side="left"))
            i1 = n if (last and hit is None) else int(np.searchsorted(t, hi, side="left"))
            if i1 > i0:
                Y[i0:i1] = sol.sol(t[i0:i1]).T
                rhs_d = make_strip_rhs(p, sep, strips, states, diag=True)
                for k in range(i0, i1):
                    dz, (N, Fx, Kc, Ns) = rhs_d(float(t[k]), Y[k])
                    A[k] = dz[8:]
                    D[k] = (N, Fx, Kc)
                    entry = []
                    for st, Ni in zip(strips, Ns):
                        s = st.offset + p.V * float(t[k])
                        if st.kind == PIT:
                            gd, _ = strip_boundaries(p, sep, st, float(t[k]), Y[k])
                            res.min_pit_margin = min(res.min_pit_margin, abs(gd))
                        entry.append((st.n, states[st.n], s, float(st.curve(min(max(s, p.sA), p.sD))), Ni))
                    log[k] = tuple(entry)
            if hit is None:
                y = np.asarray(sol.sol(tb) if sol.t[-1] != tb else sol.y[:, -1], float).copy()
                for st in strips:                         # no exit was missed
                    gd, gb = strip_boundaries(p, sep, st, tb, y)
                    s_ = states[st.n]
                    tol = 1e-12
                    ok = (gd >= -tol if s_ == DRIVE else gb <= tol if s_ == BACK
                          else (gd <= tol and gb >= -tol))
                    assert ok, (tb, st.n, s_, gd, gb)
                break
            te, j = hit
            _, i_strip, new = evs[j]
            st = strips[i_strip]
            res.events.append((te, st.n, states[st.n], new))
            states = dict(states)
            states[st.n] = new
            y = np.asarray(sol.sol(te), dtype=float).copy()
            if new == OPEN:
                # an open zone of no width (or negative): straight into the other contact
                gd, gb = strip_boundaries(p, sep, st, te, y)
                if gb - gd <= rc.ZERO_WIDTH:
                    other = BACK if res.events[-1][2] == DRIVE else DRIVE
                    res.events.append((te, st.n, OPEN, other))
                    states[st.n] = other
            _flags(res, states)
            tc = te
            if tc >= tb:
                break
    assert np.all(np.isfinite(Y)) and np.all(np.isfinite(A))
    res.mesh_deflection = rd.mesh_deflection(p, Y)
    res.mesh_force, res.friction_force, res.mesh_stiffness = D[:, 0], D[:, 1], D[:, 2]
    res.open_while_loaded = sum(
        1 for entry in log
        if any(s_ == OPEN for _, s_, *_ in entry) and any(s_ != OPEN for _, s_, *_ in entry))
    res.elapsed = time.perf_counter() - t0_wall
    return res


def _flags(res, states):
    """contact_lost when no strip is closed (none at all included), back_contact."""
    if all(s_ == OPEN for s_ in states.values()):
        res.contact_lost = True
    if any(s_ == BACK for s_ in states.values()):
        res.back_contact = True


class _Zero:
    def __call__(self, s):
        return 0.0


ZERO = _Zero()


def aggregate_slots_at(t, p, table, healthy):
    """reference_dynamics slots (offset, curve, sgn, tp, tw), k = 0 outside a pair's window."""
    out = []
    for off, curve, sgn, tp, tw in rd.mode_at(t, p, (healthy, healthy, None)):
        out.append((off, curve if table.carries(tp, tw, off + p.V * t) else ZERO, sgn, tp, tw))
    return out


def reference_faults_aggregate(*, system, table, p, sep, t, initial_state, rtol=1e-10, atol=None,
                               t_final=None):
    """Aggregate reference: reference_dynamics' model with the windowed K(t); where K = 0 no
    tooth touches (f = 0, no damping when gated), the backlash region still switches."""
    t0_wall = time.perf_counter()
    if table.has_pits or sep.any:
        raise ValueError("a spall or a separation runs the per-pair model")
    healthy = rc.pair_curve(system, p)
    t, y, atol, edges = _setup(system, p, t, initial_state, rtol, atol, t_final,
                               fault_fractions(p, sep, table))
    n = t.size
    Y, A, D = np.full((n, 16), np.nan), np.full((n, 8), np.nan), np.full((n, 3), np.nan)
    log = [None] * n
    res = FaultResult(t=t, states=Y, accelerations=A, mesh_deflection=None, mesh_force=None,
                      friction_force=None, mesh_stiffness=None, pair_states=log, params=p,
                      separations=sep, path="aggregate", table=table)
    if p.b > 0.0:
        u0 = float(rd.mesh_deflection(p, y))
        region = 1 if u0 > p.b else (-1 if u0 < -p.b else 0)
    else:
        region = None
    for iseg, (ta, tb) in enumerate(itertools.pairwise(edges)):
        last = iseg == len(edges) - 2
        slots = aggregate_slots_at(0.5 * (ta + tb), p, table, healthy)
        carrying = any(c is not ZERO for _, c, *_ in slots)
        res.n_segments += 1
        if not carrying or region in (0, -1):
            res.contact_lost = True
        tc = ta
        while True:
            rhs_region = region if carrying else 0
            rhs = rd.make_rhs(p, slots, rhs_region)
            evs = rd._events_for(p, region, y) if region is not None else []
            sol = solve_ivp(rhs, (tc, tb), y, method="DOP853", rtol=rtol, atol=atol,
                            dense_output=True, events=[e for e, _ in evs] or None)
            assert sol.success, sol.message
            res.nfev += sol.nfev
            hit = None
            if sol.status == 1:
                for i, (e, new) in enumerate(evs):
                    if sol.t_events[i].size:
                        hit = (float(sol.t_events[i][0]), sol.y_events[i][0], new)
                        break
            if evs:
                missed = rd._missed_exit(sol, evs, tc, hit[0] if hit is not None else tb)
                if missed is not None:
                    hit = missed
                    res.n_grazes += 1
            hi = hit[0] if hit is not None else tb
            i0 = int(np.searchsorted(t, tc, side="left"))
            i1 = n if (last and hit is None) else int(np.searchsorted(t, hi, side="left"))
            if i1 > i0:
                Y[i0:i1] = sol.sol(t[i0:i1]).T
                rhs_d = rd.make_rhs(p, slots, rhs_region, diag=True)
                for k in range(i0, i1):
                    dz, (N, Fx, _, K) = rhs_d(float(t[k]), Y[k])
                    A[k] = dz[8:]
                    D[k] = (N, Fx, K)
                    log[k] = tuple((round((p.sA - off) / p.pb), region, off + p.V * float(t[k]),
                                    float(c(min(max(off + p.V * float(t[k]), p.sA), p.sD))))
                                   for off, c, *_ in slots)
            if hit is None:
                y = sol.y[:, -1].copy()
                break
            te, ye, new = hit
            res.events.append((te, None, region, new))
            y = np.array(ye, dtype=float)
            region = new
            if region != 1:
                res.contact_lost = True
            if region == -1:
                res.back_contact = True
            tc = te
            if tc >= tb:
                break
    assert np.all(np.isfinite(Y)) and np.all(np.isfinite(A))
    res.mesh_deflection = rd.mesh_deflection(p, Y)
    if region is None:
        # no gap, no events: the back flanks carry where u < 0 (checked at the samples)
        res.back_contact = bool((res.mesh_deflection < 0).any())
    res.mesh_force, res.friction_force, res.mesh_stiffness = D[:, 0], D[:, 1], D[:, 2]
    res.elapsed = time.perf_counter() - t0_wall
    return res


# ----------------------------------------------------------------------------- start state
def fault_static_state(system, faults, mean_mesh_stiffness, load_torque):
    """Start state of real_gears.md §2.5 with faults: dynamics.md §10's with u_0 shifted by
    delta(0) - N0/K(0): delta(0) the quasi-static deflection (§6) of the strips (aggregate
    path: the windowed pairs) at t = 0 with separations e_i (+ d for a pit strip), K(0) the
    stiffness of ideal teeth at t = 0 (every pair in its window)."""
    p = rd._params(system, load_torque, mean_mesh_stiffness)
    sep = rc.Separations(system, p)
    table = FaultTable(system, faults)
    healthy = rc.pair_curve(system, p)
    N0 = p.Tm / p.Rbp
    ec, _ = sep.common(0.0)
    ks, es = [], []
    K0 = 0.0
    for sl in rc.slots_at(0.0, p, sep, (healthy, healthy, None)):
        s = sl.offset
        k = float(healthy(min(max(s, p.sA), p.sD)))
        K0 += k
        e = ec + sl.r + sep.flank(s, sl.tp, sl.tw)[0]
        for _, w, d in table.strips(sl.tp, sl.tw, s):
            ks.append(k * w)
            es.append(e + d)
    delta = rc.quasi_static_deflection(ks, es, N0)
    du = delta - N0 / K0 if math.isfinite(delta) else 0.0
    z = rd.static_state(system, mean_mesh_stiffness, load_torque)
    z[2] -= du / p.Rbg
    z[3] -= du / p.Rbg
    return z, du
