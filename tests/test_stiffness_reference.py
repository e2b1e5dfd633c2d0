"""gearsim TVMS vs the independent quad reference (tests/reference_stiffness.py).

Part 1 checks the reference itself against the reference numbers of docs/geometry.md, docs/stiffness.md and docs/crack.md
(runs without gearsim). Part 2 compares gearsim with the reference at rtol = 1e-6: both
evaluate the same closed model, the reference with adaptive quad at epsrel = 1e-12, so
1e-6 leaves room only for gearsim's quadrature error (docs/stiffness.md §7: < 1e-6).
"""
import math

import numpy as np
import pytest

import reference_stiffness as ref

import gearsim

RTOL = 1e-6
DEG45 = math.radians(45.0)
ROOT_MODELS, MM = ("block", "tian"), 1e-3

# --------------------------------------------------------------------------- gear sets (SI)
_paper = dict(module=2 * MM, face_width=20 * MM, bore_radius=10 * MM)
_g1948 = dict(module=3.2 * MM, face_width=16 * MM, youngs_modulus=2.068e11)
_g4050 = dict(module=1.5 * MM, dedendum_coefficient=1.4, tip_radius_coefficient=0.39)
_g2235 = dict(module=2.5 * MM, face_width=20 * MM, pressure_angle=math.radians(25.0),
              tip_radius_coefficient=0.3)
_g6262 = dict(teeth=62, module=2 * MM, face_width=20 * MM, bore_radius=17.5 * MM,
              youngs_modulus=2.06e11)
GEAR_SETS = {
    # the paper set (docs/geometry.md §1), both gears root below base circle (block model)
    "paper_25_30": (dict(teeth=25, **_paper), dict(teeth=30, **_paper)),
    # Tian/Wu benchmark; Z2 = 48 >= 42 -> root-circle clamp; bores keep h_f = r_f/r_int
    # within the Sainsot fit (no ValidityWarning)
    "wu_19_48": (dict(teeth=19, bore_radius=10 * MM, **_g1948),
                 dict(teeth=48, bore_radius=30 * MM, **_g1948)),
    # unequal widths (L = min), dissimilar materials (Hertz, ISO mean E), rack type D (h_f = 1.4)
    "mixed_40_50": (dict(teeth=40, face_width=15 * MM, bore_radius=15 * MM, youngs_modulus=2.1e11, **_g4050),
                    dict(teeth=50, face_width=18 * MM, bore_radius=15 * MM, youngs_modulus=1.1e11,
                         poisson_ratio=0.34, **_g4050)),
    # 25 deg pressure angle; wheel root above base circle (Z2 = 35 > 26.7)
    "alpha25_22_35": (dict(teeth=22, bore_radius=10 * MM, **_g2235),
                      dict(teeth=35, bore_radius=17 * MM, **_g2235)),
    # ROSS test set (docs/stiffness.md §10): both gears Z >= 42
    "ross_62_62": (_g6262, _g6262),
}
SET_IDS = list(GEAR_SETS)


def ref_set(name):
    return tuple(ref.gear_dict(**kw) for kw in GEAR_SETS[name])


def gs_gear(kw):
    kw = dict(kw)
    return gearsim.Gear(kw.pop("teeth"), kw.pop("module"), kw.pop("face_width"), **kw)


def gs_set(name):
    return gearsim.GearPair(*(gs_gear(kw) for kw in GEAR_SETS[name]))


def positions(g1, g2, n=50):
    """n uniform points over [s_start, s_end] (both ends included) plus points 1e-6 of
    the contact length inside each end, the pitch point and the single-zone limits."""
    s0, s1 = ref.contact_limits(g1, g2)
    span, pb = s1 - s0, ref.base_pitch(g1)
    extra = [s0 + 1e-6 * span, s1 - 1e-6 * span, ref.pitch_point(g1), s1 - pb, s0 + pb]
    return np.unique(np.concatenate([np.linspace(s0, s1, n), extra]))


def reference_table(g1, g2, s, **kw):
    rows = [ref.pair_stiffness(g1, g2, x, **kw) for x in s]
    return {k: np.array([r[k] for r in rows]) for k in ref.KEYS}


def assert_all_components(result, expected):
    for key in ref.KEYS:
        got = np.asarray(getattr(result, key))
        assert got.shape == expected[key].shape, key
        np.testing.assert_allclose(got, expected[key], rtol=RTOL, atol=0, err_msg=key)


def assert_same_gears(got_pair, expected_pair):
    for got, exp in zip(got_pair, expected_pair, strict=True):
        for key in ("Z", "m", "b", "r_int", "a0", "E", "nu", "ha", "hf", "rho"):
            assert got[key] == pytest.approx(exp[key], rel=1e-12), key


def assert_printed(value, printed):
    """value agrees with a published reference number to the digits printed (half a unit of the last digit)."""
    mant, _, exp = printed.lower().partition("e")
    decimals, exp = len(mant.partition(".")[2]), int(exp or 0)
    half_unit = 0.5 * 10.0 ** (exp - decimals) * (1 + 1e-9)
    assert abs(value - float(printed)) <= half_unit, f"{value!r} vs printed {printed}"


def assert_printed_all(values, printed):
    for value, p in zip(values, printed, strict=True):
        assert_printed(value, p)


# =========================================================================== part 1: reference
def test_ref_paper_geometry():
    g1, g2 = ref.paper_set()
    s0, s1 = ref.contact_limits(g1, g2)
    assert_printed(ref.contact_ratio(g1, g2), "1.6326")
    assert_printed(s0 / g1["rb"], "0.1561836")  # tan alpha_s1, docs/geometry.md §5
    assert_printed(s1 / g1["rb"], "0.566496")  # 0.566493 in a hand table is a slip: sqrt(27^2-r_b^2)/r_b
    assert_printed(ref.contact_ratio(g1, g2) * 2 * math.pi / g1["Z"], "0.41031")
    assert_printed(g1["alpha2"], "0.077736")
    assert_printed(g2["alpha2"], "0.067264")


def test_ref_paper_pitch_point_components():
    """docs/stiffness.md §8 table, to the printed digits."""
    g1, g2 = ref.paper_set()
    k = ref.pair_stiffness(g1, g2, ref.pitch_point(g1))
    assert_printed_all([k[key] for key in ref.KEYS],
                       ("3.4523e9", "5.899e9", "1.950e9", "7.02e10", "9.85e8",  # kh, pinion kb ks ka kf
                        "6.756e9", "2.004e9", "6.69e10", "8.59e8", "2.613e8"))  # wheel kb ks ka kf, total
    s0, s1 = ref.contact_limits(g1, g2)
    assert_printed(ref.pair_stiffness(g1, g2, s0)["total"], "1.810e8")  # entry
    assert_printed(ref.pair_stiffness(g1, g2, s1)["total"], "1.804e8")  # exit


@pytest.mark.parametrize("root_model, spec", [("block", ("2.565e8", "4.576e8", "3.808e8")),
                                              ("tian", ("3.015e8", "5.446e8", "4.518e8"))])
def test_ref_paper_mesh_statistics(root_model, spec):
    """docs/stiffness.md §8 k_m min/max/mean. The max (smooth, double zone) must match to the printed
    digits. min and mean get rtol 1e-3: the table took them from a sampled k_m, and k_m jumps by
    ~2e8 N/m twice a period, so a few-hundred-point grid biases the mean by O(jump/n) ~ 5e-4
    and misses the true infimum at the single-zone end (exact here: 2.5645e8, mean 3.8063e8)."""
    g1, g2 = ref.paper_set()
    kmin, kmax, kmean = ref.mesh_statistics(
        g1, g2, lambda s: ref.pair_stiffness(g1, g2, s, root_model=root_model)["total"])
    assert_printed(kmax, spec[1])
    assert kmin == pytest.approx(float(spec[0]), rel=1e-3)
    assert kmean == pytest.approx(float(spec[2]), rel=1e-3)
    # sampled version: two jumps of ~0.47 k_mean per period bound the grid bias by ~1/n
    n = 400
    _, km, _ = ref.mesh_stiffness(g1, g2, n, root_model=root_model)
    assert km.mean() == pytest.approx(kmean, rel=1.0 / n)
    assert kmin <= km.min() and km.max() <= kmax * (1 + 1e-12)


def test_ref_other_spec_sets():
    """docs/stiffness.md §10: ROSS set (contact ratio, Hertz as published by ROSS to 11 digits; TVMS
    min/max/mean to the printed digits) and Wu 19/48 7-spring with the Z1 root block."""
    g = ref.gear_dict(**_g6262)
    assert ref.contact_ratio(g, g) == pytest.approx(1.7897798668, rel=1e-10)
    assert ref.hertz_stiffness(g, g) == pytest.approx(3.5558686079e9, rel=1e-10)
    assert_printed_all(ref.mesh_statistics(g, g), ("2.38e8", "4.35e8", "3.88e8"))
    g1, g2 = (ref.gear_dict(z, bore_radius=1.0, **_g1948) for z in (19, 48))

    def seven_springs(s):
        k = ref.pair_stiffness(g1, g2, s)
        return 1.0 / sum(1.0 / k[n] for n in ref.KEYS[:-1] if not n.startswith("kf"))
    assert_printed(ref.contact_ratio(g1, g2), "1.6456")
    assert_printed_all(ref.mesh_statistics(g1, g2, seven_springs), ("4.90e8", "8.16e8", "6.95e8"))

    # The "Tian original" 19/48 numbers of docs/stiffness.md §10 (6.54e8 / 1.160e9 / 9.79e8) are reproduced only with
    # a base-circle clamp for Z1 = 19 but the root-circle clamp for Z2 = 48; root_model="tian"
    # (base-circle clamp for every Z, as decided) gives a softer wheel: 5.79e8 / 1.055e9 / 8.85e8.
    def spec_tian(s):
        a1p, a1g = ref.load_angles(g1, g2, s)
        c = sum(ref.tooth_compliances(g1, a1p, g1["b"], "tian")) + sum(
            ref.tooth_compliances(g2, a1g, g2["b"], "block"))
        return 1.0 / (1.0 / ref.hertz_stiffness(g1, g2) + c)
    assert_printed_all(ref.mesh_statistics(g1, g2, spec_tian), ("6.54e8", "1.160e9", "9.79e8"))


# docs/crack.md §7: (v deg, q1 mm) -> drops in % at entry, mid single-tooth zone, exit, and cases
DROP_TABLE = [
    (45, 0.5, -0.7, -2.7, -7.1, "AAB"), (45, 1.0, -1.7, -6.5, -17.8, "AAB"),
    (45, 1.5, -2.9, -11.6, -31.2, "AAB"), (45, 2.0, -4.7, -18.7, -46.6, "AAA"),
    (45, 2.5, -7.5, -28.6, -62.6, "AAA"), (70, 0.5, -1.0, -3.8, -10.3, "AAB"),
    (70, 1.0, -2.4, -9.7, -26.3, "AAB"), (70, 1.5, -4.7, -18.6, -46.4, "AAA"),
]


@pytest.mark.parametrize("v, q1, d_entry, d_mid, d_exit, cases", DROP_TABLE)
def test_ref_stage1_drop_table(v, q1, d_entry, d_mid, d_exit, cases):
    """Drops printed to 0.1 %: allow 0.05 percentage points (+1e-9)."""
    g1, g2 = ref.paper_set()
    s0, s1 = ref.contact_limits(g1, g2)
    crack = dict(gear="pinion", angle=math.radians(v), depth=q1 * MM)
    state = ref.crack_state(g1, crack)
    for s, drop, case in zip((s0, 0.5 * (s0 + s1), s1), (d_entry, d_mid, d_exit), cases, strict=True):
        healthy = ref.pair_stiffness(g1, g2, s)["total"]
        cracked = ref.pair_stiffness(g1, g2, s, crack=crack)["total"]
        assert 100 * (cracked / healthy - 1) == pytest.approx(drop, abs=0.05 + 1e-9)
        assert ref.crack_case(g1, ref.load_angles(g1, g2, s)[0], state) == case


def test_ref_crack_geometry_and_stage2():
    g1, g2 = ref.paper_set()
    assert_printed(ref.crack_state(g1, dict(angle=DEG45, depth=0))["h_c"] / MM, "1.8244")
    assert_printed(ref.crack_state(g1, dict(angle=DEG45, depth=0))["q1max"] / MM, "2.580")
    assert_printed(ref.crack_state(g1, dict(angle=math.radians(70), depth=0))["q1max"] / MM, "1.941")
    mid = 0.5 * sum(ref.contact_limits(g1, g2))
    healthy = ref.pair_stiffness(g1, g2, mid)["total"]
    q1max = ref.crack_state(g1, dict(angle=DEG45, depth=0))["q1max"]
    for frac, drop in zip((0.25, 0.5, 0.75, 1.0), (-3.7, -9.3, -17.6, -30.5), strict=True):
        k = ref.pair_stiffness(g1, g2, mid, crack=dict(gear="pinion", angle=DEG45, depth=frac * q1max))
        assert 100 * (k["total"] / healthy - 1) == pytest.approx(drop, abs=0.05 + 1e-9)
    # stage 2: continuous with stage 1 at q2 = 0 (same limit line), positive, decreasing to 1.6 mm
    for s in ref.contact_limits(g1, g2) + (mid,):
        end1 = ref.pair_stiffness(g1, g2, s, crack=dict(gear="pinion", angle=DEG45, depth=q1max))
        k2 = [ref.pair_stiffness(g1, g2, s, crack=dict(gear="pinion", angle=DEG45, q2=q * MM))["total"]
              for q in (0.0, 1e-6, 0.02, 0.5, 1.0, 1.6)]
        assert k2[0] == pytest.approx(end1["total"], rel=1e-12)
        assert k2[1] == pytest.approx(k2[0], rel=1e-5)
        assert np.all(np.diff(k2) < 0) and k2[-1] > 0


@pytest.mark.parametrize("e_pa, hf, spec", [(206e9, 1.25, ("2.514e8", "3.707e8")),
                                            (200e9, 1.25, ("2.441e8", "3.599e8")),
                                            (200e9, 1.2, ("2.504e8", "3.691e8"))])
def test_ref_iso6336_paper(e_pa, hf, spec):
    """docs/stiffness.md §9 table (epsilon fixed by the 1.25 geometry, as there)."""
    g1, g2 = ref.paper_set()
    g1 = dict(g1, E=e_pa, hf=hf)
    g2 = dict(g2, E=e_pa, hf=hf)
    iso = ref.iso6336(g1, g2)
    assert_printed(iso["c_prime_b"], spec[0])
    assert_printed(iso["c_gamma_alpha_b"], spec[1])


# =========================================================================== part 2: gearsim
@pytest.mark.parametrize("name", SET_IDS)
def test_parameters_and_contact(name):
    """gearsim stores what it was given (and the same defaults); closed-form contact data
    must agree to rounding (rtol 1e-10)."""
    pair = gs_set(name)
    assert_same_gears(ref.from_gearsim(pair), ref_set(name))
    g1, g2 = ref_set(name)
    s0, s1 = ref.contact_limits(g1, g2)
    assert pair.contact_ratio == pytest.approx(ref.contact_ratio(g1, g2), rel=1e-10)
    assert pair.contact_start == pytest.approx(s0, rel=1e-10)
    assert pair.contact_end == pytest.approx(s1, rel=1e-10)


def test_paper_pair_is_the_spec_set():
    assert_same_gears(ref.from_gearsim(gearsim.GearPair.paper()), ref.paper_set())
    iso = gearsim.iso6336_stiffness(gearsim.GearPair.paper())  # docs/stiffness.md §9, E = 200 GPa row
    assert_printed_all((float(iso.single_pair), float(iso.mesh)), ("2.441e8", "3.599e8"))


@pytest.mark.parametrize("root_model", ROOT_MODELS)
@pytest.mark.parametrize("name", SET_IDS)
def test_healthy_components(name, root_model):
    g1, g2 = ref_set(name)
    s = positions(g1, g2)
    assert len(s) >= 50
    result = gearsim.pair_stiffness(gs_set(name), s, root_model=root_model)
    assert_all_components(result, reference_table(g1, g2, s, root_model=root_model))


def test_default_root_model_is_block():
    g1, g2 = ref.paper_set()
    s = positions(g1, g2, 8)  # no root_model argument
    assert_all_components(gearsim.pair_stiffness(gs_set("paper_25_30"), s), reference_table(g1, g2, s))


def test_output_shape_follows_contact_position():
    """Contract: attributes have the shape of contact_position (scalar -> 0-d, 2-D -> 2-D)."""
    g1, g2 = ref.paper_set()
    s = positions(g1, g2, 6)[:6].reshape(2, 3)
    exp = {k: v.reshape(2, 3) for k, v in reference_table(g1, g2, s.ravel()).items()}
    assert_all_components(gearsim.pair_stiffness(gs_set("paper_25_30"), s), exp)
    scalar = gearsim.pair_stiffness(gs_set("paper_25_30"), float(s[0, 0]))
    assert np.shape(scalar.total) == ()
    assert float(scalar.total) == pytest.approx(exp["total"][0, 0], rel=RTOL)


STAGE1 = [("paper_25_30", 45, 0.25), ("paper_25_30", 45, 1.0), ("paper_25_30", 45, 2.0),
          ("paper_25_30", 70, 1.0), ("ross_62_62", 45, 0.5), ("ross_62_62", 30, 1.5),
          ("wu_19_48", 45, 1.0)]


@pytest.mark.parametrize("root_model", ROOT_MODELS)
@pytest.mark.parametrize("gear", ("pinion", "wheel"))
@pytest.mark.parametrize("name, v, q1", STAGE1)
def test_cracked_stage1(name, v, q1, gear, root_model):
    """Every component with a stage-1 crack; positions cover Case A and (for small cracks)
    Case B, which occurs near the cracked tooth's tip (pinion: exit, wheel: entry)."""
    g1, g2 = ref_set(name)
    s = positions(g1, g2, 24)
    crack = dict(gear=gear, angle=math.radians(v), depth=q1 * MM)
    g, idx = (g1, 0) if gear == "pinion" else (g2, 1)
    state = ref.crack_state(g, crack, root_model)
    assert state["stage"] == 1
    cases = {ref.crack_case(g, ref.load_angles(g1, g2, x)[idx], state) for x in s}
    if q1 <= 1.0 and v == 45:
        assert cases == {"A", "B"}
    gs_crack = gearsim.Crack(q1 * MM, angle=math.radians(v), gear=gear)
    result = gearsim.pair_stiffness(gs_set(name), s, crack=gs_crack, root_model=root_model)
    assert_all_components(result, reference_table(g1, g2, s, crack=crack, root_model=root_model))


@pytest.mark.parametrize("root_model", ROOT_MODELS)
@pytest.mark.parametrize("gear", ("pinion", "wheel"))
@pytest.mark.parametrize("q2_mm", (0.02, 0.5, 1.0, 1.6))
@pytest.mark.parametrize("name", ("paper_25_30", "ross_62_62"))
def test_cracked_stage2(name, q2_mm, gear, root_model):
    g1, g2 = ref_set(name)
    s = positions(g1, g2, 16)
    gs_crack = gearsim.Crack.stage2(q2_mm * MM, angle=DEG45, gear=gear)
    result = gearsim.pair_stiffness(gs_set(name), s, crack=gs_crack, root_model=root_model)
    crack = dict(gear=gear, angle=DEG45, q2=q2_mm * MM)
    assert_all_components(result, reference_table(g1, g2, s, crack=crack, root_model=root_model))


@pytest.mark.parametrize("gear", ("pinion", "wheel"))
def test_crack_depth_runs_into_stage2(gear):
    """Depth d along the path: q1 = min(d, q1max), q2 = d - q1max beyond (brief's model)."""
    g1, g2 = ref.paper_set()
    s = positions(g1, g2, 12)
    q1max = ref.crack_state(g1 if gear == "pinion" else g2, dict(angle=DEG45, depth=0))["q1max"]
    for depth in (q1max, q1max + 0.7 * MM):
        crack = dict(gear=gear, angle=DEG45, depth=depth)
        result = gearsim.pair_stiffness(gs_set("paper_25_30"), s,
                                        crack=gearsim.Crack(depth, angle=DEG45, gear=gear))
        assert_all_components(result, reference_table(g1, g2, s, crack=crack))


@pytest.mark.parametrize("root_model", ROOT_MODELS)
@pytest.mark.parametrize("name", SET_IDS)
def test_mesh_stiffness(name, root_model):
    """Healthy k_m(psi) and per_pair over one period at every 10th of 200 points."""
    g1, g2 = ref_set(name)
    n = 200
    mesh = gearsim.mesh_stiffness(gs_set(name), points_per_mesh=n, root_model=root_model)
    psi, total, per_pair = (np.asarray(x) for x in (mesh.angle, mesh.total, mesh.per_pair))
    assert psi.shape == total.shape == (n,) and per_pair.ndim == 2 and per_pair.shape[1] == n
    assert psi[0] == 0.0 and np.all(np.diff(psi) > 0) and psi[-1] < 2 * math.pi / g1["Z"]
    np.testing.assert_allclose(per_pair.sum(axis=0), total, rtol=1e-12)
    s0, s1 = ref.contact_limits(g1, g2)
    pb, rows = ref.base_pitch(g1), int(math.floor(ref.contact_ratio(g1, g2))) + 1
    assert per_pair.shape[0] >= rows and not np.any(per_pair[rows:])
    for i in range(0, n, 10):
        s = s0 + g1["rb"] * psi[i] + pb * np.arange(rows)
        if np.any(np.abs(s - s1) < 1e-9 * pb):  # a pair leaves exactly here: ambiguous
            continue
        expected = [ref.pair_stiffness(g1, g2, x, root_model=root_model)["total"] if x <= s1 else 0.0
                    for x in s]
        np.testing.assert_allclose(per_pair[:rows, i], expected, rtol=RTOL, atol=0)
        assert total[i] == pytest.approx(sum(expected), rel=RTOL)


@pytest.mark.parametrize("gear", ("pinion", "wheel"))
def test_cracked_mesh_values(gear):
    """Semantics-light: with a crack, every nonzero per_pair entry is the healthy or the cracked
    reference pair stiffness at its position (psi taken modulo the mesh period, so the test holds
    whether gearsim returns one period or a whole revolution), and the cracked value occurs."""
    g1, g2 = ref.paper_set()
    crack = dict(gear=gear, angle=DEG45, depth=1.0 * MM)
    mesh = gearsim.mesh_stiffness(gs_set("paper_25_30"), points_per_mesh=100,
                                  crack=gearsim.Crack(1.0 * MM, angle=DEG45, gear=gear))
    psi, per_pair = np.asarray(mesh.angle), np.asarray(mesh.per_pair)
    np.testing.assert_allclose(per_pair.sum(axis=0), np.asarray(mesh.total), rtol=1e-12)
    (s0, s1), pb, period = ref.contact_limits(g1, g2), ref.base_pitch(g1), 2 * math.pi / g1["Z"]
    n_cracked = 0
    for i in range(0, len(psi), max(1, len(psi) // 200)):
        for j in range(per_pair.shape[0]):
            s = s0 + g1["rb"] * (psi[i] % period) + j * pb
            if abs(s - s1) < 1e-9 * pb or s > s1:
                continue
            healthy = ref.pair_stiffness(g1, g2, s)["total"]
            cracked = ref.pair_stiffness(g1, g2, s, crack=crack)["total"]
            dev_h, dev_c = abs(per_pair[j, i] / healthy - 1), abs(per_pair[j, i] / cracked - 1)
            assert min(dev_h, dev_c) < RTOL, (i, j)
            n_cracked += dev_c < RTOL
    assert n_cracked > 0


@pytest.mark.parametrize("name", SET_IDS)
def test_iso6336(name):
    iso = gearsim.iso6336_stiffness(gs_set(name))
    exp = ref.iso6336(*ref_set(name))
    assert float(iso.single_pair) == pytest.approx(exp["c_prime_b"], rel=1e-10)
    assert float(iso.mesh) == pytest.approx(exp["c_gamma_alpha_b"], rel=1e-10)
