"""Independent reference for the potential-energy TVMS of a spur gear pair.

Pure numpy/scipy (adaptive ``scipy.integrate.quad``), written from
the equations of docs/geometry.md, docs/stiffness.md and docs/crack.md and the papers they cite, without looking at gearsim.
Interface in SI units (m, Pa, N/m); the internals are unit-agnostic.

Model (derivations in docs/stiffness.md):
* tooth = variable-section cantilever, section t(y) at centre-line height y,
  1/kb = int (r_b - y cos a1)^2/(E I) dy, 1/ks = int 1.2 cos^2 a1/(G A) dy,
  1/ka = int sin^2 a1/(E A) dy, I = t^3 L/12, A = t L, from load point to clamp;
* root model "block": constant half-thickness block r_b sin a2 from the root
  circle to the base circle when r_f < r_b, root-circle clamp otherwise;
  "tian": base-circle clamp always;
* Sainsot 2004 fillet foundation, Hertz once per pair, 9 springs in series;
* crack: limit line x_lim(y), section t = h_x + min(h_x, x_lim(y)).
"""
import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

DEG20 = math.radians(20.0)
QUAD = dict(epsabs=0.0, epsrel=1e-12, limit=200)
COMPONENTS = ("kb", "ks", "ka")
KEYS = ("kh",) + tuple(f"{k}_{g}" for g in ("pinion", "wheel") for k in COMPONENTS + ("kf",)) + ("total",)

# Sainsot, Velex & Duverger 2004 coefficients (docs/stiffness.md §5): X -> (A, B, C, D, E, F)
SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}


# ----------------------------------------------------------------------------- geometry
def gear_dict(teeth, module, face_width, bore_radius, pressure_angle=DEG20,
              youngs_modulus=2e11, poisson_ratio=0.3, addendum_coefficient=1.0,
              dedendum_coefficient=1.25, tip_radius_coefficient=0.38):
    z, m, a0 = int(teeth), float(module), float(pressure_angle)
    rp = m * z / 2.0
    return dict(
        Z=z, m=m, b=float(face_width), r_int=float(bore_radius), a0=a0,
        E=float(youngs_modulus), nu=float(poisson_ratio), ha=float(addendum_coefficient),
        hf=float(dedendum_coefficient), rho=float(tip_radius_coefficient),
        rp=rp, rb=rp * math.cos(a0), ra=rp + addendum_coefficient * m,
        rf=rp - dedendum_coefficient * m,
        alpha2=math.pi / (2 * z) + math.tan(a0) - a0,
    )


def from_gearsim(pair):
    def one(g):
        return gear_dict(g.teeth, g.module, g.face_width, g.bore_radius, g.pressure_angle,
                         g.youngs_modulus, g.poisson_ratio, g.addendum_coefficient,
                         g.dedendum_coefficient, g.tip_radius_coefficient)
    return one(pair.pinion), one(pair.wheel)


def _line_of_action(g1, g2):
    return (g1["rp"] + g2["rp"]) * math.sin(g1["a0"])  # N1N2 = a sin a0


def contact_limits(g1, g2):
    s_start = _line_of_action(g1, g2) - math.sqrt(g2["ra"] ** 2 - g2["rb"] ** 2)
    s_end = math.sqrt(g1["ra"] ** 2 - g1["rb"] ** 2)
    return s_start, s_end


def base_pitch(g1):
    return math.pi * g1["m"] * math.cos(g1["a0"])


def contact_ratio(g1, g2):
    s0, s1 = contact_limits(g1, g2)
    return (s1 - s0) / base_pitch(g1)


def load_angles(g1, g2, s):
    """alpha1 of the pinion and of the wheel for contact position s (from N1)."""
    a1p = s / g1["rb"] - g1["alpha2"]
    a1g = (_line_of_action(g1, g2) - s) / g2["rb"] - g2["alpha2"]
    return a1p, a1g


def half_thickness(g, a):
    return g["rb"] * (math.sin(a) + (g["alpha2"] - a) * math.cos(a))


def centre_height(g, a):
    return g["rb"] * (math.cos(a) - (g["alpha2"] - a) * math.sin(a))


def root_geometry(g, root_model="block"):
    """Upper involute limit alpha_top, optional block (y0, y1, h_b), clamp height y_c, h_c."""
    rb, rf, a2 = g["rb"], g["rf"], g["alpha2"]
    if root_model == "tian" or (root_model == "block" and rf < rb):
        block = None
        if root_model == "block":
            a3 = math.asin(rb * math.sin(a2) / rf)
            block = (rf * math.cos(a3), rb * math.cos(a2), rb * math.sin(a2))
        y_c = block[0] if block else centre_height(g, a2)
        return dict(alpha_top=a2, block=block, y_c=y_c, h_c=rb * math.sin(a2))
    if root_model != "block":
        raise ValueError(f"unknown root_model {root_model!r}")
    a5 = a2 - math.sqrt((rf / rb) ** 2 - 1.0)  # involute radius = r_f at alpha5
    return dict(alpha_top=a5, block=None, y_c=centre_height(g, a5), h_c=half_thickness(g, a5))


# ----------------------------------------------------------------------------- crack
def crack_state(g, crack, root_model="block"):
    """Limit line for a crack dict(angle=v, depth=d) or dict(angle=v, q2=q2)."""
    geo = root_geometry(g, root_model)
    v, h_c = float(crack["angle"]), geo["h_c"]
    if not 0.0 < v < math.pi / 2:
        raise ValueError("crack angle must be in (0, 90 deg)")
    q1max = h_c / math.sin(v)
    if "q2" in crack:
        q1, q2 = q1max, float(crack["q2"])
    else:
        d = float(crack["depth"])
        q1, q2 = min(d, q1max), max(d - q1max, 0.0)
    if not (q1 >= 0.0 and 0.0 <= q2 < q1max):
        raise ValueError("crack outside the model range (need q2 < q1max)")
    if q2 == 0.0:
        h_q = h_c - q1 * math.sin(v)
        xlim = lambda y: h_q  # noqa: E731
    else:
        h_q = -q2 * math.sin(v)
        y_a, y_c = g["ra"], geo["y_c"]
        xlim = lambda y: h_q * (y_a - y) / (y_a - y_c)  # noqa: E731
    return dict(stage=1 if q2 == 0.0 else 2, q1=q1, q2=q2, q1max=q1max, h_c=h_c, h_q=h_q, xlim=xlim)


def crack_case(g, alpha1, state):
    """'A' if every section is reduced (h_q <= load-point half thickness), else 'B'."""
    if state["stage"] == 2:
        return "A"
    return "A" if state["h_q"] <= half_thickness(g, -alpha1) else "B"


def _kink(g, alpha1, state, alpha_top):
    """alpha_g with h_x(alpha_g) = h_q inside (-alpha1, alpha_top), stage 1 Case B only."""
    if state is None or crack_case(g, alpha1, state) == "A":
        return None
    hi = min(0.0, alpha_top)  # h_x increases on [-alpha1, 0] and h_x >= h_c beyond
    f = lambda a: half_thickness(g, a) - state["h_q"]  # noqa: E731
    if not -alpha1 < hi or f(hi) < 0.0:
        return None
    return brentq(f, -alpha1, hi, xtol=1e-16, rtol=4 * np.finfo(float).eps, maxiter=200)


# ----------------------------------------------------------------------------- springs
def tooth_compliances(g, alpha1, L, root_model="block", state=None):
    """(1/kb, 1/ks, 1/ka) of one tooth, load angle alpha1, effective width L."""
    rb, a2, E = g["rb"], g["alpha2"], g["E"]
    G = E / (2.0 * (1.0 + g["nu"]))
    c1, s1 = math.cos(alpha1), math.sin(alpha1)
    geo = root_geometry(g, root_model)
    xlim = state["xlim"] if state is not None else None

    def section(h, y):
        return 2.0 * h if xlim is None else h + min(h, xlim(y))

    def density(y, t, k):  # compliance per unit height
        if k == 0:
            return 12.0 * (rb - y * c1) ** 2 / (E * L * t ** 3)
        if k == 1:
            return 1.2 * c1 * c1 / (G * L * t)
        return s1 * s1 / (E * L * t)

    def involute(a, k):
        h, y = half_thickness(g, a), centre_height(g, a)
        return density(y, section(h, y), k) * rb * (a2 - a) * math.cos(a)

    def block(y, k):
        return density(y, section(geo["block"][2], y), k)

    kink = _kink(g, alpha1, state, geo["alpha_top"])
    points = [kink] if kink is not None else None
    out = []
    for k in range(3):
        c = quad(involute, -alpha1, geo["alpha_top"], args=(k,), points=points, **QUAD)[0]
        if geo["block"] is not None:
            y0, y1, _ = geo["block"]
            c += quad(block, y0, y1, args=(k,), **QUAD)[0]
        out.append(c)
    return tuple(out)


def fillet_compliance(g, alpha1, L):
    """1/kf, Sainsot, Velex & Duverger 2004 with u_f = r_b/cos a1 - r_f."""
    hfr = g["rf"] / g["r_int"]
    thf = (math.pi / 2 + 2 * (g["hf"] - g["rho"]) * math.tan(g["a0"])
           + 2 * g["rho"] / math.cos(g["a0"])) / g["Z"]
    X = {n: A / thf ** 2 + B * hfr ** 2 + C * hfr / thf + D / thf + Ec * hfr + F
         for n, (A, B, C, D, Ec, F) in SAINSOT.items()}
    uf_sf = (g["rb"] / math.cos(alpha1) - g["rf"]) / (2 * g["rf"] * thf)
    return math.cos(alpha1) ** 2 / (g["E"] * L) * (
        X["L"] * uf_sf ** 2 + X["M"] * uf_sf + X["P"] * (1 + X["Q"] * math.tan(alpha1) ** 2))


def hertz_stiffness(g1, g2):
    L = min(g1["b"], g2["b"])
    return math.pi * L / (2 * ((1 - g1["nu"] ** 2) / g1["E"] + (1 - g2["nu"] ** 2) / g2["E"]))


def pair_stiffness(g1, g2, s, crack=None, root_model="block"):
    """All springs (N/m) of one tooth pair at contact position s (m from N1)."""
    L = min(g1["b"], g2["b"])
    a1p, a1g = load_angles(g1, g2, float(s))
    out = {"kh": hertz_stiffness(g1, g2)}
    inv_total = 1.0 / out["kh"]
    for name, g, a1 in (("pinion", g1, a1p), ("wheel", g2, a1g)):
        state = None
        if crack is not None and crack.get("gear", "pinion") == name:
            state = crack_state(g, crack, root_model)
        comp = tooth_compliances(g, a1, L, root_model, state) + (fillet_compliance(g, a1, L),)
        for key, c in zip(COMPONENTS + ("kf",), comp, strict=True):
            out[f"{key}_{name}"] = 1.0 / c
            inv_total += c
    out["total"] = 1.0 / inv_total
    return out


def mesh_stiffness(g1, g2, points_per_mesh, root_model="block"):
    """(psi, k_m, per_pair) over one mesh period, psi = 0 when a pair enters."""
    s0, s1 = contact_limits(g1, g2)
    pb = base_pitch(g1)
    rows = int(math.floor((s1 - s0) / pb)) + 1
    psi = np.arange(points_per_mesh) * (2 * math.pi / g1["Z"]) / points_per_mesh
    per_pair = np.zeros((rows, points_per_mesh))
    for j in range(rows):
        for i, p in enumerate(psi):
            s = s0 + g1["rb"] * p + j * pb
            if s <= s1:
                per_pair[j, i] = pair_stiffness(g1, g2, s, root_model=root_model)["total"]
    return psi, per_pair.sum(axis=0), per_pair


def mesh_statistics(g1, g2, kpair=None, n=401):
    """Grid-free (min, max, mean) of k_m for 1 < eps < 2.

    kpair(s) defaults to the healthy block-model pair stiffness. mean is the exact
    period average (1/p_b) int k_pair ds; min is taken over the single-contact zone
    [s_end - p_b, s_start + p_b] including its ends (the infimum of k_m), max over
    the double-contact zone k(s) + k(s + p_b), s in [s_start, s_end - p_b] (grid, then refined)."""
    kpair = kpair or (lambda s: pair_stiffness(g1, g2, s)["total"])
    s0, s1 = contact_limits(g1, g2)
    pb = base_pitch(g1)
    assert pb < s1 - s0 < 2 * pb, "mesh_statistics needs 1 < contact ratio < 2"
    single = [kpair(s) for s in np.linspace(s1 - pb, s0 + pb, n)]
    grid = np.linspace(s0, s1 - pb, n)
    i = int(np.argmax([kpair(s) + kpair(s + pb) for s in grid]))  # then refine the maximum
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n - 1)]
    res = minimize_scalar(lambda s: -(kpair(s) + kpair(s + pb)), bounds=(lo, hi), method="bounded",
                          options=dict(xatol=1e-12 * pb))
    kmax = max(-res.fun, kpair(grid[i]) + kpair(grid[i] + pb))
    mean = quad(kpair, s0, s1, epsabs=0.0, epsrel=1e-10, limit=200)[0] / pb
    return min(single), kmax, mean


# ----------------------------------------------------------------------------- ISO 6336
def iso6336(g1, g2):
    """ISO 6336-1 method B, spur, x = 0, solid discs: c'*b and c_gamma_alpha*b in N/m."""
    C = (0.04723, 0.15551, 0.25791)
    q = C[0] + C[1] / g1["Z"] + C[2] / g2["Z"]  # mm um / N
    c_th = 1.0 / q
    c_b = (1 + 0.5 * (1.2 - g1["hf"])) * (1 - 0.02 * (20.0 - math.degrees(g1["a0"])))
    e_mpa = 2 * g1["E"] * g2["E"] / (g1["E"] + g2["E"]) / 1e6
    c_prime = c_th * 0.8 * 1.0 * c_b * e_mpa / 206000.0  # N/(mm um)
    b_mm = min(g1["b"], g2["b"]) * 1e3
    cpb = c_prime * b_mm * 1e6  # N/um -> N/m
    return dict(c_prime_b=cpb, c_gamma_alpha_b=cpb * (0.75 * contact_ratio(g1, g2) + 0.25))


# ----------------------------------------------------------------------------- sets
def paper_set(r_int=0.010):
    g = dict(module=2e-3, face_width=20e-3, bore_radius=r_int, youngs_modulus=2e11, poisson_ratio=0.3)
    return gear_dict(25, **g), gear_dict(30, **g)


def pitch_point(g1):
    return g1["rb"] * math.tan(g1["a0"])


if __name__ == "__main__":  # self-check printout
    g1, g2 = paper_set()
    print("contact ratio", contact_ratio(g1, g2), "limits", contact_limits(g1, g2))
    for k, v in pair_stiffness(g1, g2, pitch_point(g1)).items():
        print(f"  {k:10s} {v:.4e}")
    for rm in ("block", "tian"):
        _, km, _ = mesh_stiffness(g1, g2, 400, root_model=rm)
        print(rm, "k_m min/max/mean %.4e %.4e %.4e" % (km.min(), km.max(), km.mean()))
    print("ISO", iso6336(g1, g2))
