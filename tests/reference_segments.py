"""The per-pair segment driver shared by the SciPy references of tests/reference_contact.py
(a slot per pair) and tests/reference_faults.py (a slot per strip of a pair).

The rules it carries out are those of tests/reference_contact.py's docstring ("Segments",
"After an event"): the slot set is locked over a segment (read at its midpoint), the slot
states over a sub-segment; terminal events on each slot's two boundaries (and the graze scan)
split a segment, and the integration restarts there with the slot's new state; a slot still in
contact at a breakpoint keeps its state, an entering one takes the state its boundaries give.

What the two references differ in comes in as arguments: the slot factory ``slots_at(t)``
(slots of tests/reference_slots.py, keyed by ``n``: a pair's mesh count, or (mesh count, strip
kind)), the breakpoints (``edges``), the result class and the order of the events.
"""
from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp

from reference_dynamics import breakpoints, samples_in
from reference_eom import ATOL_SCALE, mesh_deflection
from reference_separations import Separations
from reference_slots import BACK, DRIVE, OPEN, _graze, boundaries, make_events, make_rhs, state_from_boundaries

ZERO_WIDTH = 1e-14   # an open zone (back minus drive boundary) this narrow has no width (m)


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

    def sample(self, slot, gd, gb):
        """Take a slot's drive and back boundaries at a sample into the statistics."""
        self.min_open_width = min(self.min_open_width, gb - gd)


def prepare(system, p, t, initial_state, *, rtol, atol, t_final, fractions, name, t0=0.0):
    """The checked inputs: (t, start state, atol, segment edges). ``fractions``: the
    breakpoints' fractions of the mesh period; ``t_final`` (default: the last sample)
    integrates on past the last sample, so that the event and segment counts cover the
    run's span."""
    if str(getattr(system, "deadzone_on", "full")) != "full":
        raise NotImplementedError(f"deadzone_on='torsional' is not in the {name}")
    if str(getattr(system, "radius", "base")) != "base":
        raise NotImplementedError(f"radius='pitch' is not in the {name}")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) <= 0) or t[0] < t0:
        raise ValueError("t must be increasing and >= t0")
    atol = rtol * ATOL_SCALE if atol is None else atol
    t_end = float(t[-1]) if t_final is None else max(float(t[-1]), float(t_final))
    edges = [float(t0), *breakpoints(p, t0, t_end, t, fractions=fractions), t_end]
    return t, np.asarray(initial_state, dtype=float).copy(), atol, edges


def run_segments(*, p, sep, slots_at, t, y, edges, rtol, atol, result=ContactResult, by_side=False,
                 max_events=1_000_000, started=None):
    """Integrate from y over ``edges`` and return ``result(...)`` filled at the samples t.

    ``slots_at(t)``: the slots in contact over the segment holding t; ``by_side``: the event
    order of :func:`reference_slots.make_events`; ``started``: the wall-clock start of the run
    (``elapsed``)."""
    started = time.perf_counter() if started is None else started
    n = t.size
    Y, A, D = np.full((n, 16), np.nan), np.full((n, 8), np.nan), np.full((n, 3), np.nan)
    log = [None] * n
    res = result(t=t, states=Y, accelerations=A, mesh_deflection=None, mesh_force=None,
                 friction_force=None, mesh_stiffness=None, pair_states=log, params=p, separations=sep)
    states = {}
    for iseg, (ta, tb) in enumerate(itertools.pairwise(edges)):
        last = iseg == len(edges) - 2
        slots = slots_at(0.5 * (ta + tb))
        res.n_segments += 1
        states = {sl.n: (states[sl.n] if sl.n in states else state_from_boundaries(p, sep, sl, ta, y))
                  for sl in slots}
        _flags(res, states)
        tc = ta
        while True:
            rhs = make_rhs(p, sep, slots, states)
            evs = make_events(p, sep, slots, states, tc, y, by_side=by_side)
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
            graze = _graze(sol, evs, tc, hit[0] if hit is not None else tb) if evs else None
            if graze is not None and (hit is None or graze[0] < hit[0]):
                hit = graze
                res.n_grazes += 1
            i0, i1 = samples_in(t, tc, hit[0] if hit is not None else tb, last and hit is None)
            if i1 > i0:
                Y[i0:i1] = sol.sol(t[i0:i1]).T
                rhs_d = make_rhs(p, sep, slots, states, diag=True)
                for k in range(i0, i1):
                    tk = float(t[k])
                    dz, (N, Fx, Kc, Ns) = rhs_d(tk, Y[k])
                    A[k] = dz[8:]
                    D[k] = (N, Fx, Kc)
                    entry = []
                    for sl, Ni in zip(slots, Ns):
                        res.sample(sl, *boundaries(p, sep, sl, tk, Y[k]))
                        s = sl.offset + p.V * tk
                        entry.append((sl.n, states[sl.n], s, float(sl.curve(min(max(s, p.sA), p.sD))), Ni))
                    log[k] = tuple(entry)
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
                # 2 b): the other boundary is crossed at the same instant, so the slot passes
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
    res.mesh_deflection = mesh_deflection(p, Y)
    res.mesh_force, res.friction_force, res.mesh_stiffness = D[:, 0], D[:, 1], D[:, 2]
    res.open_while_loaded = sum(
        1 for entry in log
        if any(st == OPEN for _, st, *_ in entry) and any(st != OPEN for _, st, *_ in entry))
    res.elapsed = time.perf_counter() - started
    return res


def _flags(res, states):
    """contact_lost when no slot is closed (an empty set included: a broken tooth alone in the
    mesh; a set of plain pairs is never empty, the contact ratio being > 1), back_contact."""
    if all(st == OPEN for st in states.values()):
        res.contact_lost = True
    if any(st == BACK for st in states.values()):
        res.back_contact = True
