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
(``reference_slots.BACK_RATE = "boundary"``). §2.1 writes u' - e_i' for every pair; for a
back-side pair that literal reading (``BACK_RATE = "doc"``) differs only where a flank has a profile deviation or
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

Modules: the separations in tests/reference_separations.py, the slots (boundaries, right-hand
side, events) in tests/reference_slots.py, the segment driver in tests/reference_segments.py
(shared with tests/reference_faults.py), the stiffness curve in tests/reference_curves.py.
"""
from __future__ import annotations

import math
import time

import numpy as np

import reference_dynamics as rd
from reference_curves import pair_curve
from reference_eom import ACC_NAMES, STATE_NAMES  # noqa: F401  (the names the tests read off rc)
from reference_segments import prepare, run_segments
from reference_separations import Separations
from reference_slots import BACK, DRIVE, OPEN, boundaries, breakpoint_fractions, slots_at  # noqa: F401


# ----------------------------------------------------------------------------- entry points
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
    started = time.perf_counter()
    p = rd._params(system, load_torque, mean_mesh_stiffness)
    sep = Separations(system, p)
    t, y, atol, edges = prepare(system, p, t, initial_state, rtol=rtol, atol=atol, t_final=t_final,
                                fractions=breakpoint_fractions(p, sep), name="per-pair reference", t0=t0)
    healthy = pair_curve(system, p)
    curves = (healthy, healthy, None)
    return run_segments(p=p, sep=sep, slots_at=lambda tm: slots_at(tm, p, sep, curves), t=t, y=y,
                        edges=edges, rtol=rtol, atol=atol, max_events=max_events, started=started)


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
