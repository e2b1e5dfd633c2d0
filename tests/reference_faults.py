"""Independent SciPy reference for gearsim's tooth faults: spall, chipped and broken teeth.

Written from the fault model (the docstrings of ``gearsim.Spall``, ``ChippedTooth`` and
``BrokenTooth``, docs/real_gears.md §1-6, docs/dynamics.md, docs/integrator.md), not from
gearsim's Rust source. It reuses the per-pair reference (tests/reference_separations.py,
the slots of tests/reference_slots.py, the segment driver of tests/reference_segments.py, the
quasi-static deflection of tests/reference_contact.py) and tests/reference_dynamics.py
(parameters, the aggregate right-hand side and backlash events); what is left here is the
fault geometry and the strips it makes.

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
e_i + d, i.e. with the rigid part r_i + d; on the back side it is the intact one. A strip is a
slot of tests/reference_slots.py with ``depth`` d (its drive boundary uses r_i + d, its back
boundary r_i), so that the per-pair boundaries, right-hand side, events and driver are used
unchanged. The driver orders a strip set's events drive side first (``by_side``).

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

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

import reference_dynamics as rd
from reference_contact import quasi_static_deflection
from reference_curves import pair_curve
from reference_eom import ACC_NAMES, STATE_NAMES  # noqa: F401  (the names the tests read off rf)
from reference_segments import ContactResult, prepare, run_segments
from reference_separations import Separations
from reference_slots import BACK, DRIVE, OPEN, Slot, breakpoint_fractions, slots_at  # noqa: F401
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
    """The per-pair breakpoint fractions plus the fault edges, merged within EDGE_MERGE."""
    out = list(breakpoint_fractions(p, sep))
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
class Strip(Slot):
    kind: str = INTACT
    fraction: float = 1.0
    pair_n: int = 0          # mesh count of the strip's pair (``n`` is the strip key)


def strips_at(t, p, sep, table, healthy):
    """The strips in contact at t (locked over a segment), newest pair first."""
    out = []
    for sl in slots_at(t, p, sep, (healthy, healthy, None)):
        s = sl.offset + p.V * t
        for kind, w, d in table.strips(sl.tp, sl.tw, s):
            out.append(Strip(n=(sl.n, kind), offset=sl.offset, curve=Scaled(healthy, w), sgn=sl.sgn,
                             tp=sl.tp, tw=sl.tw, r=sl.r, active=sl.active, depth=d, kind=kind, fraction=w,
                             pair_n=sl.n))
    return out


# ----------------------------------------------------------------------------- drivers
@dataclass
class FaultResult(ContactResult):
    path: str = ""                          # "strips" or "aggregate"
    table: FaultTable | None = None
    min_pit_margin: float = math.inf        # pit strips: min over samples of |drive boundary|

    def sample(self, slot, gd, gb):
        super().sample(slot, gd, gb)
        if slot.kind == PIT:
            self.min_pit_margin = min(self.min_pit_margin, abs(gd))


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
    sep = Separations(system, p)
    table = FaultTable(system, faults)
    if p.mu > 0.0 and p.split != "stiffness" and table.faults:
        # |N| / n_pairs or |N| on the newest pair: not defined for a pair that carries nothing
        raise NotImplementedError("friction_split other than 'stiffness' with faults")
    if path is None:
        path = "strips" if (table.has_pits or sep.any) else "aggregate"
    fn = reference_faults_strips if path == "strips" else reference_faults_aggregate
    return fn(system=system, table=table, p=p, sep=sep, t=t, initial_state=initial_state,
              rtol=rtol, atol=atol, t_final=t_final)


def reference_faults_strips(*, system, table, p, sep, t, initial_state, rtol=1e-10, atol=None,
                            t_final=None):
    """Per-pair (strip) reference: the per-pair driver over the strips."""
    started = time.perf_counter()
    healthy = pair_curve(system, p)
    t, y, atol, edges = prepare(system, p, t, initial_state, rtol=rtol, atol=atol, t_final=t_final,
                                fractions=fault_fractions(p, sep, table), name="fault reference")

    def result(**kw):
        return FaultResult(path="strips", table=table, **kw)
    return run_segments(p=p, sep=sep, slots_at=lambda tm: strips_at(tm, p, sep, table, healthy), t=t, y=y,
                        edges=edges, rtol=rtol, atol=atol, result=result, by_side=True, started=started)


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
    healthy = pair_curve(system, p)
    t, y, atol, edges = prepare(system, p, t, initial_state, rtol=rtol, atol=atol, t_final=t_final,
                                fractions=fault_fractions(p, sep, table), name="fault reference")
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
            hit, grazed = rd.first_exit(sol, evs, tc, tb)
            res.n_grazes += grazed
            i0, i1 = rd.samples_in(t, tc, hit[0] if hit is not None else tb, last and hit is None)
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
    sep = Separations(system, p)
    table = FaultTable(system, faults)
    healthy = pair_curve(system, p)
    N0 = p.Tm / p.Rbp
    ec, _ = sep.common(0.0)
    ks, es = [], []
    K0 = 0.0
    for sl in slots_at(0.0, p, sep, (healthy, healthy, None)):
        s = sl.offset
        k = float(healthy(min(max(s, p.sA), p.sD)))
        K0 += k
        e = ec + sl.r + sep.flank(s, sl.tp, sl.tw)[0]
        for _, w, d in table.strips(sl.tp, sl.tw, s):
            ks.append(k * w)
            es.append(e + d)
    delta = quasi_static_deflection(ks, es, N0)
    du = delta - N0 / K0 if math.isfinite(delta) else 0.0
    z = rd.static_state(system, mean_mesh_stiffness, load_torque)
    z[2] -= du / p.Rbg
    z[3] -= du / p.Rbg
    return z, du
