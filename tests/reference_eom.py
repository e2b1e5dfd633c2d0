"""The 8-DOF equations of motion of gearsim's spur-gear dynamics, for the SciPy references.

Written from docs/dynamics.md (sections 1-10), not from gearsim's dynamics source; shared by
the aggregate reference (tests/reference_dynamics.py) and the per-pair one
(tests/reference_contact.py), which differ only in how they compute the mesh forces.

Model (SI units throughout)
---------------------------
State z (16) = [phi_m, phi_p, phi_g, phi_l, x_p, y_p, x_g, y_g, then the 8 rates]; angles are
perturbations of the nominal rotation (theta = Omega t + phi, Omega_g = Omega_p R_bp / R_bg).

* u = R_bp phi_p - R_bg phi_g - y_p + y_g; dead zone f(u) with half gap b.
* k_j = curve(clamp(s_j, s_A, s_D)) with curve = system.pair_stiffness_curve(crack=...).
* Mesh damping "proportional" (C = c_m K / Kbar), "constant" (C = c_m) or "sqrt"
  (C = 2 zeta sqrt(K m_e)), c_m = 2 zeta sqrt(Kbar m_e), m_e torsional; the damping force is
  switched off while |u| <= b when ``contact_gated_damping``.
* Friction per pair: N_j = |N| k_j / K ("stiffness") or |N| / n_pairs ("equal");
  F_j = -mu N_j sgn_j, F_x = sum F_j, M_fp = sum s_j F_j, M_fg = sum (L - s_j)(-F_j).

``static_state``, ``mean_pair_stiffness`` and ``balanced_load_torque`` give the static start of
docs/dynamics.md §10 for self-checks without gearsim's dynamics.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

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



# ----------------------------------------------------------------------------- equations of motion
def damping_law(p):
    """C(K): the mesh damping of the engaged stiffness K (dynamics.md §5)."""
    if p.damping == "proportional":
        cK = p.cm / p.Kbar if p.Kbar > 0 else 0.0
        return lambda K: cK * K
    if p.damping == "constant":
        cm = p.cm
        return lambda K: cm
    two_zeta, me, sqrt = 2.0 * p.zeta, p.me, math.sqrt
    return lambda K: two_zeta * sqrt(K * me)


def motion(p):
    """z' from z (16 floats) and the mesh forces: N along the line of action, the friction
    F_x and its moments M_fp, M_fg on pinion and wheel (dynamics.md §2). The aggregate and
    the per-pair mesh models differ only in how they compute those forces."""
    Rbp, Rbg = p.Rbp, p.Rbg
    Im, Ip, Ig, Il, mp, mg = p.Im, p.Ip, p.Ig, p.Il, p.mp, p.mg
    kb, cb, kc1, kc2, cc1, cc2 = p.kb, p.cb, p.kc1, p.kc2, p.cc1, p.cc2
    Tm, TL, Omega_g = p.Tm, p.TL, p.Omega_g
    viscous = p.load == "viscous"
    array = np.array

    def dz(z, N, Fx, Mfp, Mfg):
        (pm, pp, pg, pl, xp, yp, xg, yg, vm, vp, vg, vl, vxp, vyp, vxg, vyg) = z
        Tc1 = kc1 * (pm - pp) + cc1 * (vm - vp)
        Tc2 = kc2 * (pg - pl) + cc2 * (vg - vl)
        Tl = TL * (1.0 + vl / Omega_g) if viscous else TL
        return array((vm, vp, vg, vl, vxp, vyp, vxg, vyg,
                      (Tm - Tc1) / Im,
                      (Tc1 - Rbp * N + Mfp) / Ip,
                      (Rbg * N - Tc2 + Mfg) / Ig,
                      (Tc2 - Tl) / Il,
                      (Fx - kb * xp - cb * vxp) / mp,
                      (N - kb * yp - cb * vyp) / mp,
                      (-Fx - kb * xg - cb * vxg) / mg,
                      (-N - kb * yg - cb * vyg) / mg))
    return dz


def make_rhs(p, slots, region, diag=False):
    """RHS closure for one locked mode.

    region: None (b == 0: f(u) = u, contact iff u != 0), +1 / 0 / -1 (b > 0, locked), or
    CONTINUOUS (dead zone and contact evaluated from u at every call, no events).
    diag: return (dz, (N, F_x, P_f, K)) with the friction power
    P_f = -sum F_j (theta_p' s_j - theta_g' (L - s_j)) (absolute speeds).
    """
    Rbp, Rbg, b = p.Rbp, p.Rbg, p.b
    Omega_p, Omega_g = p.Omega_p, p.Omega_g
    V, sA, sD, L = p.V, p.sA, p.sD, p.L
    mu = p.mu
    equal = p.split == "equal"
    damping_of = damping_law(p)
    gated = p.gated
    sl = tuple((off, curve, sgn) for off, curve, sgn, _, _ in slots)
    npairs = len(sl)
    accelerate = motion(p)

    def rhs(t, z):
        zl = z.tolist()
        (_, pp, pg, _, _, yp, _, yg, _, vp, vg, _, _, vyp, _, vyg) = zl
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
        C = damping_of(K)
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
        dz = accelerate(zl, N, Fx, Mfp, Mfg)
        if diag:
            return dz, (N, Fx, Pf, K)
        return dz

    return rhs


def mesh_deflection(p, z):
    """u for a state vector or an (n, 16) array."""
    z = np.asarray(z)
    return p.Rbp * z[..., 1] - p.Rbg * z[..., 2] - z[..., 5] + z[..., 7]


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

