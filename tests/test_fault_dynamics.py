"""Faults in the dynamics (docs/faults.md): properties that need no reference. The SciPy
reference of the faulty runs is in tests/test_fault_reference.py."""

import warnings

import numpy as np
import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

PAIR = gearsim.GearPair.paper()
SYSTEM = gearsim.System.paper()
FS = 20000.0
Z1 = PAIR.pinion.teeth
#: The note simulate gives with a broken tooth (docs/faults.md §10).
FREE_FLIGHT = r"\(BrokenTooth\) leaves the mesh with no tooth pair in contact over 0\.367 of a base pitch"


def _revolution(**kw):
    # one pinion revolution at 2400 rpm is 0.025 s
    return gearsim.simulate(SYSTEM, duration=0.025, fs=FS, outputs=("mesh_stiffness", "y_p_acc", "mesh_force"), **kw)


def _teeth_in_mesh(t):
    """Which pinion teeth are in contact at times t (rigid kinematics, the kernel's angle
    convention: tooth n enters at pinion angle n 2 pi / Z1 at the start of contact)."""
    travel = PAIR.pinion.base_radius * SYSTEM.pinion_speed * t
    n = np.floor(travel / PAIR.base_pitch).astype(int)
    tau = travel - n * PAIR.base_pitch
    out = []
    for j in range(3):
        s = PAIR.contact_start + tau + j * PAIR.base_pitch
        out.append(np.where(s <= PAIR.contact_end, (n - j) % Z1, -1))
    return np.array(out)


def test_broken_tooth_has_exactly_zero_stiffness_where_it_alone_should_carry():
    healthy = _revolution()
    with pytest.warns(ValidityWarning, match=FREE_FLIGHT):
        broken = _revolution(faults=[gearsim.BrokenTooth(5)])
    teeth = _teeth_in_mesh(broken.t)
    holds = (teeth == 5).any(axis=0)
    alone = holds & ((teeth >= 0).sum(axis=0) == 1)
    assert alone.sum() > 0
    assert np.all(broken.mesh_stiffness[alone] == 0.0)
    assert np.all(broken.mesh_stiffness[~alone] > 0.0)
    # (2 - eps) p_b of each mesh period is single contact: the share of a revolution
    eps = PAIR.contact_ratio
    assert abs(alone.mean() - (2 - eps) / Z1) <= 2.0 / len(broken.t)
    assert broken.contact_lost and not healthy.contact_lost
    # away from the broken tooth's pairs the stiffness is the healthy one, bit for bit
    assert np.array_equal(broken.mesh_stiffness[~holds], healthy.mesh_stiffness[~holds])


@pytest.mark.parametrize("fault", [gearsim.ChippedTooth(1e-3, tooth=7), gearsim.Spall(7.5e-3, 1e-3, 10e-3, 200e-6, tooth=7)])
def test_chip_and_spall_change_the_stiffness_only_where_their_tooth_meshes(fault):
    healthy = _revolution()
    faulty = _revolution(faults=[fault])
    holds = (_teeth_in_mesh(faulty.t) == 7).any(axis=0)
    # K(t) of the other pairs is evaluated by the same code at the same times: bit for bit
    assert np.array_equal(faulty.mesh_stiffness[~holds], healthy.mesh_stiffness[~holds])
    changed = faulty.mesh_stiffness != healthy.mesh_stiffness
    assert changed.any() and np.all(holds[changed])
    assert np.all(faulty.mesh_stiffness[changed] < healthy.mesh_stiffness[changed])


def test_a_deep_half_width_pit_carries_half_the_stiffness_over_its_length():
    pit = gearsim.Spall(7.5e-3, 1e-3, PAIR.pinion.face_width / 2, 500e-6, tooth=3)
    healthy = _revolution()
    faulty = _revolution(faults=[pit])
    teeth = _teeth_in_mesh(faulty.t)
    travel = PAIR.pinion.base_radius * SYSTEM.pinion_speed * faulty.t
    # the position of pinion tooth 3 along the line of action while it meshes
    s = PAIR.contact_start + travel - 3 * PAIR.base_pitch
    s = np.where(s < PAIR.contact_start, s + Z1 * PAIR.base_pitch, s)
    inside = (teeth == 3).any(axis=0) & (s > 7.5e-3) & (s < 8.5e-3)
    single = inside & ((teeth >= 0).sum(axis=0) == 1)
    assert single.sum() >= 3
    # in single contact the pitted pair is the whole mesh: half its stiffness carries
    np.testing.assert_allclose(faulty.mesh_stiffness[single], 0.5 * healthy.mesh_stiffness[single], rtol=1e-12)


def test_a_full_width_pit_opens_the_contact_and_the_teeth_strike_its_edge():
    r = _revolution(faults=[gearsim.Spall(7.5e-3, 1e-3, PAIR.pinion.face_width, 20e-6, tooth=0)])
    assert r.contact_lost
    assert r.stats["events"] >= 2
    assert np.isfinite(r.y_p_acc).all()


@pytest.mark.filterwarnings("ignore:pinion tooth 9 \\(BrokenTooth\\) leaves the mesh:gearsim.errors.ValidityWarning")
def test_faults_combine_with_a_crack_and_go_through_simulate_many():
    crack = gearsim.Crack(1e-3, tooth=2)
    a = gearsim.simulate(SYSTEM, duration=0.01, faults=[crack, gearsim.BrokenTooth(9)])
    b = gearsim.simulate(SYSTEM, duration=0.01, crack=crack, faults=(gearsim.BrokenTooth(9),))
    assert np.array_equal(a.states, b.states) and a.crack == crack and a.faults == (gearsim.BrokenTooth(9),)
    [c] = gearsim.simulate_many([dict(system=SYSTEM, duration=0.01, crack=crack, faults=[gearsim.BrokenTooth(9)])])
    assert np.array_equal(a.states, c.states)
    rerun = gearsim.simulate(**a.rerun_arguments())
    assert np.array_equal(a.states, rerun.states)


def test_no_faults_is_bit_for_bit_the_ideal_run():
    assert np.array_equal(gearsim.simulate(SYSTEM, duration=0.01).states,
                          gearsim.simulate(SYSTEM, duration=0.01, faults=[]).states)


def test_faults_round_trip_through_a_saved_response(tmp_path):
    r = gearsim.simulate(SYSTEM, duration=0.002, faults=[gearsim.ChippedTooth(5e-4, tooth=1)])
    back = gearsim.load(r.save(tmp_path / "r.npz"))
    assert back.faults == r.faults


def test_bad_faults_in_simulate():
    with pytest.raises(ParameterError, match="tooth = 25"):
        gearsim.simulate(SYSTEM, duration=0.001, faults=[gearsim.BrokenTooth(25)])
    with pytest.raises(ParameterTypeError, match=r"faults\[0\]"):
        gearsim.simulate(SYSTEM, duration=0.001, faults=["broken"])
    with pytest.raises(ParameterError, match="2 cracks"):
        gearsim.simulate(SYSTEM, duration=0.001, crack=gearsim.Crack(1e-3), faults=[gearsim.Crack(1e-3, tooth=4)])
    with pytest.raises(ParameterError, match="deadzone_on"):
        gearsim.simulate(SYSTEM.replace(deadzone_on="torsional"), duration=0.001,
                         faults=[gearsim.Spall(7.5e-3, 1e-3, 1e-2, 1e-5)])
    # a chip or a broken tooth keeps the aggregate path, so the paper's form takes them
    with pytest.warns(ValidityWarning, match=FREE_FLIGHT):
        gearsim.simulate(SYSTEM.replace(deadzone_on="torsional"), duration=0.001, faults=[gearsim.BrokenTooth(1)])
    # fault sets the model cannot represent (docs/faults.md §4), refused before the run
    with pytest.raises(ParameterError, match=r"^faults leave the mesh with no tooth pair in contact over 1\.37 base"):
        gearsim.simulate(SYSTEM, duration=0.001, faults=[gearsim.BrokenTooth(5), gearsim.BrokenTooth(6)])
    with pytest.raises(ParameterError, match=r"^faults leave no tooth pair that can carry"):
        gearsim.simulate(SYSTEM, duration=0.001, faults=[gearsim.BrokenTooth(i) for i in range(Z1)])
    with pytest.raises(ParameterError, match=r"^case 0: faults hold 2 BrokenTooth on pinion tooth 5"):
        gearsim.simulate_many([dict(system=SYSTEM, duration=0.001, faults=[gearsim.BrokenTooth(5)] * 2)])
    with pytest.raises(ParameterError, match=r"^faults hold a BrokenTooth on wheel tooth 3, the cracked tooth"):
        gearsim.simulate(SYSTEM, duration=0.001, crack=gearsim.Crack(1e-3, tooth=3, gear="wheel"),
                         faults=[gearsim.BrokenTooth(3, gear="wheel")])


def test_a_stretch_without_contact_gets_a_note_that_the_impact_is_an_upper_bound():
    with pytest.warns(ValidityWarning, match=FREE_FLIGHT + r".*the impact that ends the free flight and its peak "
                                           r"forces are upper bounds") as w:
        gearsim.simulate(SYSTEM, duration=0.001, faults=[gearsim.BrokenTooth(1)])
    assert len(w) == 1 and w[0].filename == __file__ and str(w[0].message).startswith("pinion tooth 1 (BrokenTooth)")
    with pytest.warns(ValidityWarning, match=r"^wheel tooth 2 \(BrokenTooth\) leaves the mesh"):
        gearsim.simulate_many([dict(system=SYSTEM, duration=0.001, faults=[gearsim.BrokenTooth(2, gear="wheel")])])
    # a chip deeper than the overlap of contact (1.6319 mm) also leaves such a stretch
    with pytest.warns(ValidityWarning, match=r"^pinion tooth 4 \(ChippedTooth\) leaves the mesh"):
        gearsim.simulate(SYSTEM, duration=0.001, faults=[gearsim.ChippedTooth(2e-3, tooth=4)])
    # a shallower chip and a pit leave none: no note
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gearsim.simulate(SYSTEM, duration=0.001, faults=[gearsim.ChippedTooth(1e-3, tooth=4),
                                                         gearsim.Spall(7.5e-3, 1e-3, 1e-2, 1e-5, tooth=9)])
