"""Per-tooth manufacturing errors (docs/manufacturing_errors.md §3-4): bit-for-bit against the
independent reference in reference_tooth_errors.py, reproducibility, common random numbers
across ISO classes, the bounds of every draw, given per-tooth values, and bad input."""

import dataclasses
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

import gearsim
from gearsim import ToothErrors
from gearsim.errors import ParameterError, ParameterTypeError
import reference_tooth_errors as ref

MM = 1e-3
U = 2.0**-53
PAIR = gearsim.GearPair.paper()
ARRAYS = ("profile_slope", "profile_form", "form_phase", "single_pitch", "pitch_position")
FLOATS = ("form_cycles", "runout", "runout_phase")


def gear(teeth, module=2 * MM, face_width=20 * MM):
    return SimpleNamespace(teeth=teeth, module=module, face_width=face_width)


def assert_bitwise(table, want):
    for name in ARRAYS:
        got = getattr(table, name)
        assert got.dtype == np.float64 and got.shape == (table.teeth,)
        assert got.tobytes() == np.array(want[name], dtype=np.float64).tobytes(), name
    for name in FLOATS:
        assert getattr(table, name) == want[name], name


def iso_reference(g, grade, seed, index):
    mm = {"module": f"{g.module / MM:g}", "width": f"{g.face_width / MM:g}"}
    t = {k: ref.metres(um) for k, um in ref.iso_tolerances(g.teeth, mm["module"], mm["width"], grade).items()}
    return t, ref.table(g.teeth, seed, index, t["profile_slope"], t["profile_form"], t["single_pitch"], t["runout"],
                        total_pitch=t["total_pitch"])


def test_the_reference_generator_is_splitmix64():
    assert [ref.splitmix(0, n) for n in range(3)] == [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F]


@pytest.mark.parametrize("grade", range(1, 12))
@pytest.mark.parametrize("seed", [0, 1, 12345, 2**64 - 1])
def test_iso_tables_match_the_reference_bit_for_bit(grade, seed):
    for index, g in enumerate((PAIR.pinion, PAIR.wheel)):
        table = ToothErrors.iso1328(grade, seed).table(g, gear_index=index)
        tolerances, want = iso_reference(g, grade, seed, index)
        assert_bitwise(table, want)
        assert {k: getattr(table.tolerances, k) for k in tolerances} == tolerances


@pytest.mark.parametrize("teeth, seed", [(6, 3), (19, 4), (97, 5), (400, 6), (3000, 7)])
def test_scalar_tables_match_the_reference_bit_for_bit(teeth, seed):
    errors = ToothErrors(profile_slope=2e-6, profile_form=3e-6, single_pitch=4e-6, runout=5e-6, seed=seed)
    calls = ref.LN_CALLS[0]
    for index in (0, 1, 7):
        assert_bitwise(errors.table(gear(teeth), gear_index=index), ref.table(teeth, seed, index, 2e-6, 3e-6, 4e-6, 5e-6))
    if teeth == 3000:  # the tails, where the logarithm is taken, are well covered
        assert ref.LN_CALLS[0] - calls > 2000


def test_same_seed_gives_bit_identical_tables_and_different_seeds_differ():
    a = ToothErrors.iso1328(7, seed=11).table(PAIR.pinion)
    b = ToothErrors.iso1328(7, seed=11).table(PAIR.pinion)
    for name in ARRAYS:
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes()
    c = ToothErrors.iso1328(7, seed=12).table(PAIR.pinion)
    d = ToothErrors.iso1328(7, seed=11).table(PAIR.pinion, gear_index=1)
    for other in (c, d):
        for name in ("profile_slope", "profile_form", "form_phase", "pitch_position"):
            assert not np.any(getattr(other, name)[1:] == getattr(a, name)[1:]), name
        assert other.runout != a.runout and other.runout_phase != a.runout_phase


@pytest.mark.parametrize("index, g", [(0, PAIR.pinion), (1, PAIR.wheel)])
def test_classes_4_to_9_scale_one_draw_by_their_tolerances(index, g):
    tables = {a: ToothErrors.iso1328(a, seed=5).table(g, gear_index=index) for a in range(4, 10)}
    base = tables[4]
    t4 = base.tolerances
    for a, t in tables.items():
        tol = t.tolerances
        # same standard variates: phases identical, each amplitude one product away from the
        # base draw rescaled by the ratio of the tolerances
        assert t.form_phase.tobytes() == base.form_phase.tobytes() and t.runout_phase == base.runout_phase
        np.testing.assert_allclose(t.profile_slope * t4.profile_slope, base.profile_slope * tol.profile_slope, rtol=4 * U, atol=0)
        np.testing.assert_allclose(t.profile_form * t4.profile_form, base.profile_form * tol.profile_form, rtol=4 * U, atol=0)
        assert t.runout * t4.runout == pytest.approx(base.runout * tol.runout, rel=4 * U)
        # pitch: one shape, scaled by f_pT or, where the range would exceed F_pT, by F_pT / range
        k = int(np.argmax(np.abs(base.pitch_position)))
        ratio = t.pitch_position[k] / base.pitch_position[k]
        np.testing.assert_allclose(t.pitch_position, ratio * base.pitch_position, rtol=4 * U, atol=4 * U * np.ptp(t.pitch_position))
        np.testing.assert_allclose(t.single_pitch, ratio * base.single_pitch, rtol=4 * U, atol=4 * U * tol.single_pitch)
    # so every error grows with the class
    for name in ("profile_slope", "profile_form", "pitch_position"):
        sizes = [np.abs(getattr(tables[a], name)).max() for a in range(4, 10)]
        assert all(x < y for x, y in zip(sizes, sizes[1:])), name


@pytest.mark.parametrize("grade", [4, 6, 9])
def test_every_draw_keeps_its_bounds(grade):
    for seed in range(60):
        for index, g in enumerate((PAIR.pinion, PAIR.wheel)):
            t = ToothErrors.iso1328(grade, seed).table(g, gear_index=index)
            tol, z = t.tolerances, g.teeth
            # closure: each of the z subtractions of the mean and the scaling rounds once, and
            # |z_k / 3| <= 1 bounds every step before closure by f_pT
            assert abs(math.fsum(t.single_pitch)) <= (z + 3) * U * z * tol.single_pitch
            assert t.pitch_position[0] == 0.0
            # positions: the scale F_pT / range, each product and the difference round once
            assert np.ptp(t.pitch_position) <= tol.total_pitch * (1 + 4 * U)
            # every bound below is exact: rounding is monotonic and the bounds are doubles
            assert np.all(np.abs(t.single_pitch) <= tol.single_pitch)
            assert np.all(np.abs(t.profile_slope) <= tol.profile_slope)
            assert np.all((t.profile_form >= 0) & (t.profile_form <= tol.profile_form))
            assert tol.runout / 4 <= t.runout <= tol.runout / 2
            assert np.all((t.form_phase >= 0) & (t.form_phase < 2 * math.pi))
            assert 0 <= t.runout_phase < 2 * math.pi
            assert t.form_cycles == 3.5


def test_the_drawn_distributions_have_their_documented_moments():
    # 3000 teeth: slope mean 0.5 u_g f_HalphaT with scatter f_HalphaT/6, pitch sigma f_pT/3
    t = ToothErrors(profile_slope=6e-6, profile_form=6e-6, single_pitch=3e-6, seed=9).table(gear(3000))
    u_g = 2 * ref.uniform(ref.random_bits(9, 0, ref.SLOPE_SETTING, 0)) - 1
    se = 1e-6 / math.sqrt(3000)  # standard error of a mean of scatter 1e-6
    assert abs(t.profile_slope.mean() - 3e-6 * u_g) < 5 * se
    assert abs(t.profile_form.mean() - 3e-6) < 5 * se and abs(t.profile_form.std() - 1e-6) < 0.1e-6
    assert abs(t.single_pitch.std() - 1e-6) < 0.1e-6  # truncation at 3 sigma costs 1.3 %
    assert ToothErrors(profile_form=1e-6).table(gear(19)).form_cycles == 2.5


def test_a_new_tooth_or_quantity_shifts_no_other_draw():
    e = ToothErrors(profile_slope=1e-6, profile_form=2e-6, single_pitch=3e-6, runout=4e-6, seed=1)
    a, b = e.table(gear(25)), e.table(gear(40))
    for name in ("profile_slope", "profile_form", "form_phase"):
        assert getattr(a, name).tobytes() == getattr(b, name)[:25].tobytes()
    no_form = dataclasses.replace(e, profile_form=0.0).table(gear(25))
    assert no_form.profile_slope.tobytes() == a.profile_slope.tobytes()
    assert no_form.pitch_position.tobytes() == a.pitch_position.tobytes()
    assert not no_form.profile_form.any()


def test_given_values_are_used_as_they_are():
    f = [1e-6, -2e-6, 4e-6, 0.5e-6, 0.0, -1e-6]
    e = ToothErrors(profile_slope=np.full(6, -1e-6), profile_form=[2e-6] * 6, single_pitch=f, runout=(3e-6, 1.0), seed=4)
    t = e.table(gear(6))
    assert t.profile_slope.tolist() == [-1e-6] * 6 and t.profile_form.tolist() == [2e-6] * 6
    assert (t.runout, t.runout_phase) == (1.5e-6, 1.0)
    want = ref.table(6, 4, 0, [-1e-6] * 6, [2e-6] * 6, f, (3e-6, 1.0))
    assert_bitwise(t, want)
    assert abs(math.fsum(t.single_pitch)) <= 8 * U * sum(map(abs, f))
    np.testing.assert_allclose(t.single_pitch, np.array(f) - np.mean(f), rtol=0, atol=8 * U * 4e-6)


def test_errors_are_frozen_hashable_and_round_trip():
    cases = [ToothErrors(), ToothErrors.iso1328(6, seed=3), ToothErrors.iso1328(11, 2**64 - 1, rounded=False),
             ToothErrors(profile_slope=[1e-6, -1e-6] * 3, profile_form=1e-6, single_pitch=(0.0,) * 6, runout=(2e-6, -0.5), seed=8)]
    for e in cases:
        d = e.to_dict()
        assert ToothErrors.from_dict(json.loads(json.dumps(d))) == e == ToothErrors(**d)
        assert hash(ToothErrors.from_dict(d)) == hash(e)
        a, b = e.table(gear(6)), ToothErrors.from_dict(d).table(gear(6))
        assert all(getattr(a, n).tobytes() == getattr(b, n).tobytes() for n in ARRAYS)
    e = cases[3]
    assert e.profile_slope == (1e-6, -1e-6) * 3 and e.runout == (2e-6, -0.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        e.seed = 1
    table = e.table(gear(6))
    with pytest.raises(ValueError):
        table.profile_slope[0] = 0.0
    assert set(table.to_dict()) == set(ARRAYS) | set(FLOATS) | {"tolerances"}
    assert ToothErrors.iso1328(6).table(PAIR.pinion).to_dict()["tolerances"]["grade"] == 6


def test_public_names():
    assert gearsim.ToothErrors is gearsim.stiffness.ToothErrors is gearsim.stiffness.tooth_errors.ToothErrors
    assert gearsim.iso1328_tolerances is gearsim.stiffness.iso1328_tolerances
    assert {"ToothErrors", "ErrorTable", "Iso1328Tolerances", "iso1328_tolerances"} <= set(gearsim.__all__)


@pytest.mark.parametrize("kw, match", [
    (dict(profile_slope=-1e-6), r"^profile_slope = -1e-06 is out of range: a finite tolerance >= 0 \(m\)$"),
    (dict(profile_form=math.nan), r"^profile_form = nan is out of range: a finite tolerance >= 0 \(m\)$"),
    (dict(single_pitch=math.inf), r"^single_pitch = inf is out of range"),
    (dict(runout=-2e-6), r"^runout = -2e-06 is out of range: a finite tolerance >= 0 \(m\)$"),
    (dict(runout=(-2e-6, 0.0)), r"^runout = -2e-06 is out of range: a finite runout F_r >= 0 \(m\)"),
    (dict(runout=(2e-6, math.nan)), r"^runout phase = nan is out of range: a finite angle \(rad\)"),
    (dict(profile_form=[1e-6, -1e-6]), r"^profile_form = -1e-06 is out of range: finite per-tooth amplitudes >= 0 \(m\) \(tooth 1 is not\)$"),
    (dict(profile_slope=[0.0, math.nan]), r"^profile_slope = nan is out of range: finite per-tooth values \(m\) \(tooth 1 is not\)$"),
    (dict(single_pitch=[]), r"^single_pitch = 0 values is out of range: a tolerance or one value per tooth$"),
    (dict(profile_slope=np.zeros((2, 3))), r"^profile_slope has shape \(2, 3\): expected a tolerance"),
    (dict(seed=-1), r"^seed = -1 is out of range: an integer 0 <= seed <= 18446744073709551615 \(2\*\*64 - 1\)$"),
    (dict(seed=2**64), r"^seed = 18446744073709551616 is out of range"),
    (dict(seed=2**200), r"^seed = 1606938044\d+ is out of range"),
    (dict(grade=0), r"^grade = 0 is out of range: an integer 1 <= grade <= 11"),
    (dict(grade=12), r"^grade = 12 is out of range"),
    (dict(grade=6, profile_slope=1e-6), r"^profile_slope = 1e-06 is out of range: 0 when grade = 6 is given"),
    (dict(grade=6, single_pitch=[0.0] * 6), r"^single_pitch = 6 values is out of range: 0 when grade = 6"),
    (dict(grade=6, runout=(1e-6, 0.0)), r"^runout = \(1e-06, 0\.0\) is out of range: 0 when grade = 6"),
])
def test_bad_values_name_the_parameter(kw, match):
    with pytest.raises(ParameterError, match=match):
        ToothErrors(**kw)


@pytest.mark.parametrize("kw, match", [
    (dict(seed=1.5), r"^seed must be an int, got float 1\.5$"),
    (dict(seed=2.0), r"^seed must be an int, got float 2\.0; pass 2$"),
    (dict(seed=True), r"^seed must be an int, got bool True"),
    (dict(seed="0"), r"^seed must be an int"),
    (dict(grade=2.5), r"^grade must be an int, got float 2\.5$"),
    (dict(profile_slope="1e-6"), r"^profile_slope must be a tolerance \(m\) or one value per tooth, got str"),
    (dict(profile_form=None), r"^profile_form must be a tolerance"),
    (dict(single_pitch=["a", "b"]), r"^single_pitch must be a tolerance \(m\) or one value per tooth"),
    (dict(runout=(1e-6, 0.0, 0.0)), r"^runout must be a tolerance F_r \(m\) or a \(runout F_r \(m\), phase \(rad\)\) pair"),
    (dict(runout="1e-6"), r"^runout must be a tolerance"),
    (dict(rounded=1), r"^rounded must be a bool, got int 1$"),
])
def test_bad_types_name_the_parameter(kw, match):
    with pytest.raises(ParameterTypeError, match=match):
        ToothErrors(**kw)


def test_iso_classmethod_refuses_bad_grades():
    with pytest.raises(ParameterError, match=r"^grade = 0 is out of range"):
        ToothErrors.iso1328(0)
    with pytest.raises(ParameterTypeError, match=r"^grade must be an int"):
        ToothErrors.iso1328(6.5)
    with pytest.raises(ParameterError, match=r"^seed = -3 is out of range"):
        ToothErrors.iso1328(6, seed=-3)


@pytest.mark.parametrize("name", ["profile_slope", "profile_form", "single_pitch"])
def test_per_tooth_arrays_must_match_the_gear(name):
    e = ToothErrors(**{name: [1e-6] * 24})
    with pytest.raises(ParameterError, match=rf"^{name} = 24 values is out of range: one value per tooth, 25 for this gear$"):
        e.table(PAIR.pinion)
    assert e.table(gear(24)).teeth == 24


def test_the_table_refuses_a_gear_it_cannot_use():
    e = ToothErrors.iso1328(6)
    with pytest.raises(ParameterTypeError, match=r"^gear must have teeth, module and face_width"):
        e.table(object())
    with pytest.raises(ParameterError, match=r"^gear_index = -1 is out of range: an integer >= 0"):
        e.table(PAIR.pinion, gear_index=-1)
    with pytest.raises(ParameterTypeError, match=r"^gear_index must be an int"):
        e.table(PAIR.pinion, gear_index=0.0)
    with pytest.raises(ParameterError, match=r"^teeth = 3 is out of range: an integer >= 6$"):
        ToothErrors(profile_slope=1e-6).table(gear(3))
    # the ISO scope is the gear's: a module beyond 70 mm has no tolerance
    with pytest.raises(ParameterError, match=r"^module = 0\.08 is out of range"):
        e.table(gear(25, module=80 * MM))
    # amplitudes given as scalars need no ISO scope
    assert ToothErrors(profile_slope=1e-6).table(gear(25, module=80 * MM)).teeth == 25
