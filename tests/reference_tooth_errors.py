"""Independent reference for the ISO 1328-1:2013 tolerances and the per-tooth error draws,
written from docs/manufacturing_errors.md §2-4 and ISO 1328-1:2013 clause 5 without calling
the kernel.

- The tolerances are evaluated in exact decimal arithmetic (40 digits), so a decimal tie such
  as 4.85 um is a tie and rounds half up by ``decimal`` itself, not by a tolerance on a double.
- The generator and the draws repeat the documented operations in the documented order in
  Python floats (IEEE doubles, as in the kernel). The logarithm in the normal's tails is the
  correctly rounded one, from ``decimal``: the documented property of the kernel's ``ln``.
- Sums are explicit left-to-right loops: Python >= 3.12's ``sum`` of floats is compensated.
"""

from __future__ import annotations

import math
from decimal import ROUND_HALF_UP, Context, Decimal, localcontext

# ---- ISO 1328-1:2013 (docs/manufacturing_errors.md §2) -----------------------------------

_CTX = Context(prec=40)


def iso_tolerances(teeth: int, module_mm: str, face_width_mm: str, grade: int, rounded: bool = True) -> dict[str, Decimal]:
    """Spur-gear tolerances in um as Decimals; lengths in mm given as decimal strings."""
    with localcontext(_CTX):
        m, b = Decimal(module_mm), Decimal(face_width_mm)
        d = m * teeth
        k = grade - 5
        step = Decimal(2).sqrt() ** k if k % 2 else Decimal(2) ** (k // 2)
        sd, sb = d.sqrt(), b.sqrt()
        f_ha, f_fa = Decimal("0.4") * m + Decimal("0.001") * d + 4, Decimal("0.55") * m + 5
        f_pt5 = Decimal("0.001") * d + Decimal("0.4") * m + 5
        big_f_pt5 = Decimal("0.002") * d + Decimal("0.55") * sd + Decimal("0.7") * m + 12
        class5 = {
            "single_pitch": f_pt5,
            "total_pitch": big_f_pt5,
            "profile_slope": f_ha,
            "profile_form": f_fa,
            "total_profile": (f_ha * f_ha + f_fa * f_fa).sqrt(),
            "runout": Decimal("0.9") * big_f_pt5,
            "helix_slope": Decimal("0.05") * sd + Decimal("0.35") * sb + 4,
            "helix_form": Decimal("0.07") * sd + Decimal("0.45") * sb + 4,
        }
        out = {name: v * step for name, v in class5.items()}
        return {name: iso_round(v) for name, v in out.items()} if rounded else out


def iso_round(um: Decimal) -> Decimal:
    """Clause 5.2.3: above 10 um to 1 um, 5 to 10 um to 0.5 um, below 5 um to 0.1 um, half up."""
    if um > 10:
        return um.quantize(Decimal(1), rounding=ROUND_HALF_UP)
    if um >= 5:
        return (um * 2).quantize(Decimal(1), rounding=ROUND_HALF_UP) / 2
    return um.quantize(Decimal("0.1"), rounding=ROUND_HALF_UP)


def metres(um: Decimal) -> float:
    """The double nearest a tolerance given in um."""
    return float(um.scaleb(-6))


# ---- generator (docs §3) -----------------------------------------------------------------

M64 = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
LOW52 = (1 << 52) - 1
SLOPE_SETTING, SLOPE, FORM, FORM_PHASE, PITCH, RUNOUT, RUNOUT_PHASE = range(7)


def mix64(z: int) -> int:
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return z ^ (z >> 31)


def splitmix(key: int, n: int) -> int:
    return mix64((key + GOLDEN * (n + 1)) & M64)


def random_bits(seed: int, gear: int, quantity: int, index: int) -> int:
    return splitmix(splitmix(splitmix(seed, gear), quantity), index)


def uniform(bits: int) -> float:
    return (bits >> 11) * 2.0**-53


_LN = Context(prec=50)
LN_CALLS = [0]


def ln(x: float) -> float:
    LN_CALLS[0] += 1
    return float(Decimal(x).ln(_LN))


# Wichura (1988), AS 241 PPND16, constant term first; denominators start with 1.
A = [3.3871328727963666080e0, 1.3314166789178437745e2, 1.9715909503065514427e3, 1.3731693765509461125e4,
     4.5921953931549871457e4, 6.7265770927008700853e4, 3.3430575583588128105e4, 2.5090809287301226727e3]
B = [1.0, 4.2313330701600911252e1, 6.8718700749205790830e2, 5.3941960214247511077e3,
     2.1213794301586595867e4, 3.9307895800092710610e4, 2.8729085735721942674e4, 5.2264952788528545610e3]
C = [1.42343711074968357734e0, 4.63033784615654529590e0, 5.76949722146069140550e0, 3.64784832476320460504e0,
     1.27045825245236838258e0, 2.41780725177450611770e-1, 2.27238449892691845833e-2, 7.74545014278341407640e-4]
D = [1.0, 2.05319162663775882187e0, 1.67638483018380384940e0, 6.89767334985100004550e-1,
     1.48103976427480074590e-1, 1.51986665636164571966e-2, 5.47593808499534494600e-4, 1.05075007164441684324e-9]
E = [6.65790464350110377720e0, 5.46378491116411436990e0, 1.78482653991729133580e0, 2.96560571828504891230e-1,
     2.65321895265761230930e-2, 1.24266094738807843860e-3, 2.71155556874348757815e-5, 2.01033439929228813265e-7]
F = [1.0, 5.99832206555887937690e-1, 1.36929880922735805310e-1, 1.48753612908506148525e-2,
     7.86869131145613259100e-4, 1.84631831751005468180e-5, 1.42151175831644588870e-7, 2.04426310338993978564e-15]


def horner(c: list[float], x: float) -> float:
    acc = c[7]
    for k in range(6, -1, -1):
        acc = acc * x + c[k]
    return acc


def lower_quantile(p: float) -> float:
    q = p - 0.5
    if abs(q) <= 0.425:
        r = 0.180625 - q * q
        return q * horner(A, r) / horner(B, r)
    r = math.sqrt(-ln(p))
    if r <= 5.0:
        r = r - 1.6
        return -(horner(C, r) / horner(D, r))
    r = r - 5.0
    return -(horner(E, r) / horner(F, r))


def normal(bits: int) -> float:
    p = (((bits >> 11) & LOW52) + 0.5) * 2.0**-53
    z = lower_quantile(p)
    return -z if bits >> 63 else z


PHI_MINUS_3 = 0.0013498980316300946


def truncated_normal(bits: int) -> float:
    v = (((bits >> 11) & LOW52) + 0.5) * 2.0**-52
    p = PHI_MINUS_3 + v * (0.5 - PHI_MINUS_3)
    z = max(lower_quantile(p), -3.0)
    return -z if bits >> 63 else z


# ---- the draws (docs §4) -------------------------------------------------------------------


def _mean(v: list[float]) -> float:
    acc = 0.0
    for x in v:
        acc += x
    return acc / len(v)


def _running_sum(f: list[float]) -> list[float]:
    out, acc = [0.0], 0.0
    for x in f[1:]:
        acc += x
        out.append(acc)
    return out


def table(z: int, seed: int, gear: int, slope, form, pitch, runout, total_pitch: float | None = None) -> dict:
    """The error table of a gear of z teeth. ``slope``, ``form``, ``pitch``: a tolerance (float)
    or a list of per-tooth values; ``runout``: a tolerance or a (F_r, phase) pair;
    ``total_pitch``: F_pT for ISO errors, None otherwise."""
    def bits(q: int, k: int) -> int:
        return random_bits(seed, gear, q, k)

    if isinstance(slope, float):
        setting = 2.0 * uniform(bits(SLOPE_SETTING, 0)) - 1.0
        slope = [slope * min(max(0.5 * setting + normal(bits(SLOPE, k)) / 6.0, -1.0), 1.0) for k in range(z)]
    if isinstance(form, float):
        form = [form * min(max(0.5 + normal(bits(FORM, k)) / 6.0, 0.0), 1.0) for k in range(z)]
    phase = [math.tau * uniform(bits(FORM_PHASE, k)) for k in range(z)]
    if isinstance(pitch, float):
        g = [truncated_normal(bits(PITCH, k)) / 3.0 for k in range(z)]
        m = _mean(g)
        g = [x - m for x in g]
        largest = max(abs(x) for x in g)
        if largest > 1.0:
            g = [x / largest for x in g]
        q = _running_sum(g)
        spread = max(q) - min(q)
        scale = pitch
        if total_pitch is not None and pitch * spread > total_pitch:
            scale = total_pitch / spread
        single, position = [scale * x for x in g], [scale * x for x in q]
    else:
        m = _mean(pitch)
        single = [x - m for x in pitch]
        position = _running_sum(single)
    if isinstance(runout, float):
        e_c = 0.5 * runout * (0.5 + 0.5 * uniform(bits(RUNOUT, 0)))
        psi = math.tau * uniform(bits(RUNOUT_PHASE, 0))
    else:
        e_c, psi = 0.5 * runout[0], runout[1]
    return {"profile_slope": slope, "profile_form": form, "form_phase": phase, "form_cycles": 3.5 if z >= 20 else 2.5,
            "single_pitch": single, "pitch_position": position, "runout": e_c, "runout_phase": psi}
