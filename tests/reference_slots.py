"""The contact elements of the per-pair SciPy references: slots, their two contact boundaries,
the right-hand side over them and the events that switch their states.

A slot is a pair of teeth in its contact window (tests/reference_contact.py: the model, from
docs/real_gears.md §1-2), or one strip of such a pair (tests/reference_faults.py: a spall
makes a pair two parallel strips). Each slot is in state DRIVE, OPEN or BACK, locked over a
smooth stretch; its drive boundary u - e_c - r_drive - p_i - b and its back boundary
u - e_c - r + p^c_i + b decide the state. ``r_drive`` is the rigid part r_i plus the slot's
``depth`` (a pit lies that far below the drive flank; the back flank is intact), so for a
plain pair both boundaries use r_i.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

import reference_dynamics as rd
from reference_eom import damping_law, motion

DRIVE, OPEN, BACK = 1, 0, -1
ETA = 1e-17          # restart margin of an event function (m of deflection)
N_SCAN = 8           # interior points of the graze scan per step
BACK_RATE = "boundary"  # damping rate of a back-side pair: "boundary" or "doc" (tests/reference_contact.py)


# ----------------------------------------------------------------------------- slots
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
    depth: float = 0.0     # how far the drive flank lies below the intact one (a pit)
    r_drive: float = field(init=False, repr=False)   # rigid part on the drive side

    def __post_init__(self):
        self.r_drive = self.r + self.depth if self.depth else self.r


def breakpoint_fractions(p, sep):
    """Sorted fractions of the mesh period: pair set, pitch crossing, relief starts, with
    fractions within 1e-9 of one another (circularly) merged onto the first one."""
    base = rd.breakpoint_fractions(p)
    out = list(base)
    for f in sep.fractions():
        if all(min(abs(f - g), 1.0 - abs(f - g)) > 1e-9 for g in out):
            out.append(f)
    return sorted(out)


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
    """(drive boundary u - e_i - b, back boundary u - e_c - r_i + p^c_i + b) of slot sl
    (e_i with r_drive: + depth for a pit strip)."""
    u = _u(p, z)
    s = sl.offset + p.V * t
    ec, _ = sep.common(t)
    pi, _, pc, _ = sep.flank(s, sl.tp, sl.tw, sl.active)
    return u - ec - sl.r_drive - pi - p.b, u - ec - sl.r + pc + p.b


def boundaries_v(p, sep, sl, t, Z):
    """boundaries() on an array of times t with states Z (16, m)."""
    u = p.Rbp * Z[1] - p.Rbg * Z[2] - Z[5] + Z[7]
    ec = sep.common_v(t)
    pi, pc = sep.flank_v(sl.offset + p.V * np.asarray(t, float), sl.tp, sl.tw)
    return u - ec - sl.r_drive - pi - p.b, u - ec - sl.r + pc + p.b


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
    V, sA, sD, L = p.V, p.sA, p.sD, p.L
    mu = p.mu
    equal = p.split == "equal"
    damping_of = damping_law(p)
    gated = p.gated
    pairs = tuple((sl.offset, sl.curve, sl.sgn, sl.tp, sl.tw, sl.r, sl.r_drive, states[sl.n], sl.active)
                  for sl in slots)
    npairs = len(pairs)
    common, flank = sep.common, sep.flank
    accelerate = motion(p)

    def rhs(t, z):
        zl = z.tolist()
        (_, pp, pg, _, _, yp, _, yg, _, vp, vg, _, _, vyp, _, vyg) = zl
        u = Rbp * pp - Rbg * pg - yp + yg
        ud = Rbp * vp - Rbg * vg - vyp + vyg
        ec, ecd = common(t)
        ks, ss, fs, rates, acts = [], [], [], [], []
        Kc = 0.0          # stiffness of the closed pairs
        Kd = 0.0          # stiffness the damping acts on
        for off, curve, _, tp, tw, r, r_drive, st, reached in pairs:
            s = off + V * t
            sc = max(sA, min(s, sD))
            k = float(curve(sc))
            pi, dpi, pc, dpc = flank(s, tp, tw, reached)
            if st == DRIVE:
                f = u - ec - r_drive - pi - b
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
            cratio = damping_of(Kd) / Kd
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
        dz = accelerate(zl, N, Fx, Mfp, Mfg)
        if diag:
            return dz, (N, Fx, Kc, Ns)
        return dz

    return rhs


# ----------------------------------------------------------------------------- events
def make_events(p, sep, slots, states, t_start, y_start, by_side=False):
    """Terminal, direction-aware events leaving each pair's current state.

    Returns [(event_fn, slot_index, new_state)], slot by slot, or with ``by_side`` the
    drive-boundary events of all slots before the back-boundary ones (the fault reference's
    order: where slots cross at one instant, the order decides which one switches first). An
    event function that is not strictly on its near side at the restart (it just fired, or a
    pair entered on its boundary) is shifted so that it starts ETA on the near side (the rule
    of tests/reference_dynamics.py).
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
            ev.kind = kind
            out.append((ev, i, new))
    if by_side:
        out.sort(key=lambda item: item[0].kind != "drive")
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
