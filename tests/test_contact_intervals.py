"""Response.open_intervals (docs/real_gears.md §2.6) checked against the kinematics and the
run's own counters, and the chatter cap's error class.

The separating case is the paper pair with ISO 1328 grade 6 deviations on both gears at
20 N m: pairs open and close several times a mesh period, some touch their back flanks, and
at moments every pair is open (contact_lost). The pitch-only case (10 um single pitch
deviations, 0.5 um half backlash, 5 N m) separates too, with an open zone of width 2b
everywhere, so that every event changes a state."""
import dataclasses
import hashlib
import pickle

import numpy as np
import pytest

import gearsim
from gearsim.dynamics.batch import _with_case
from gearsim.dynamics.intervals import FIELDS, ContactIntervals
from gearsim.errors import ContactChatter, SolverError

# the separating case runs grade 6 pitch deviations without backlash on purpose, so that pairs
# touch their back flanks (test_real_gears_inputs.py), and a broken tooth's free flight is
# warned about (test_fault_dynamics.py): both warnings are expected here
pytestmark = [
    pytest.mark.filterwarnings("ignore:backlash = 0.0 with pitch deviations:gearsim.errors.ValidityWarning"),
    pytest.mark.filterwarnings("ignore:.* leaves the mesh with no tooth pair in contact:gearsim.errors.ValidityWarning"),
]

PAIR = gearsim.GearPair.paper()
Z1, Z2 = PAIR.pinion.teeth, PAIR.wheel.teeth
DURATION = 0.03
NONE = -10**9


def _graded(grade=6, modification=None):
    s = gearsim.System.paper()
    kw = {"errors": gearsim.ToothErrors.iso1328(grade, seed=0)}
    if modification is not None:
        kw["modification"] = modification
    pair = gearsim.GearPair(dataclasses.replace(s.pair.pinion, **kw), dataclasses.replace(s.pair.wheel, **kw))
    return dataclasses.replace(s, pair=pair)


@pytest.fixture(scope="module")
def separating():
    return gearsim.simulate(_graded(), duration=DURATION)


@pytest.fixture(scope="module")
def pitch_only():
    s = gearsim.System.paper(motor_torque=5.0, backlash=0.5e-6)
    e = gearsim.ToothErrors(single_pitch=10e-6, seed=0)
    pair = gearsim.GearPair(dataclasses.replace(s.pair.pinion, errors=e), dataclasses.replace(s.pair.wheel, errors=e))
    return gearsim.simulate(dataclasses.replace(s, pair=pair), duration=DURATION)


def _mesh_time(system):
    """Time per mesh period (s): the contact travels p_b along the line in it."""
    return system.pair.base_pitch / (system.pair.pinion.base_radius * system.pinion_speed)


def _counts(iv, system):
    """Mesh count c of each interval's pair: c mod Z1, c mod Z2 are its teeth and the pair
    meshes from c T to (c + eps) T; NONE if no pair with these teeth meshes over the interval."""
    T, eps = _mesh_time(system), PAIR.contact_ratio
    slack = 1e-9
    out = []
    for t0, t1, tp, tw in zip(iv.t_open, iv.t_close, iv.pinion_tooth, iv.wheel_tooth):
        c = [c for c in range(-3, int(t1 / T) + 2)
             if c % Z1 == tp and c % Z2 == tw and c * T - slack <= t0 and t1 <= (c + eps) * T + slack]
        out.append(c[0] if len(c) == 1 else NONE)
    return np.array(out)


@pytest.mark.parametrize("case", ["separating", "pitch_only"])
def test_intervals_lie_in_the_record_and_on_the_pairs_in_mesh(case, request):
    r = request.getfixturevalue(case)
    iv = r.open_intervals
    assert r.contact_lost and r.back_contact and len(iv) > 50
    assert iv.back.any() and (~iv.back).any() and not iv.pit.any()
    assert np.all(iv.t_open < iv.t_close)
    assert np.all(iv.t_open >= r.t[0]) and np.all(iv.t_close <= r.t[0] + DURATION)
    assert np.all(np.diff(iv.t_open) >= 0)
    assert np.array_equal(iv.still_open, iv.t_close == r.t[0] + DURATION)
    counts = _counts(iv, r.system)
    assert np.all(counts != NONE), np.flatnonzero(counts == NONE)
    # one strip's intervals follow each other without overlap
    for c in np.unique(counts):
        mine = counts == c
        assert np.all(iv.t_open[mine][1:] >= iv.t_close[mine][:-1]), c
    assert {f.name for f in dataclasses.fields(ContactIntervals)} == set(FIELDS)
    assert iv.pinion_tooth.dtype == np.int64 and iv.t_open.dtype == np.float64 and iv.back.dtype == bool


def _state_changes(r):
    """The events the intervals account for. Each event is one boundary crossed
    (docs/real_gears.md §2.3): leaving drive contact for open starts an interval (1), for the
    back flank a back-contact one (2: through the open zone); an open/back pass ends one
    interval where the next starts (1); coming back ends one (1 or 2). Entering and leaving
    the path of contact are no events."""
    iv = r.open_intervals
    counts = _counts(iv, r.system)
    T, eps = _mesh_time(r.system), PAIR.contact_ratio
    events = 0
    for c in np.unique(counts):
        mine = np.flatnonzero(counts == c)
        for n, i in enumerate(mine):
            weight = 2 if iv.back[i] else 1
            entering = abs(iv.t_open[i] - c * T) < 1e-12
            continues = n > 0 and iv.t_open[i] == iv.t_close[mine[n - 1]]
            if not (entering or continues):
                events += weight
            leaving = abs(iv.t_close[i] - (c + eps) * T) < 1e-12 or iv.still_open[i]
            if n + 1 < len(mine) and iv.t_open[mine[n + 1]] == iv.t_close[i]:
                events += 1  # open <-> back: one boundary
            elif not leaving:
                events += weight
    return events


def test_interval_ends_account_for_every_event(separating, pitch_only):
    assert _state_changes(pitch_only) == pitch_only.stats["events"] > 50
    # profile deviations make the open zone negative in places (plus material): there the
    # back boundary is crossed in drive contact, an event that changes no state
    assert 0.5 * separating.stats["events"] < _state_changes(separating) <= separating.stats["events"]


@pytest.mark.parametrize("case", ["separating", "pitch_only"])
def test_contact_lost_is_every_pair_open_at_once(case, request):
    r = request.getfixturevalue(case)
    iv = r.open_intervals
    T, eps = _mesh_time(r.system), PAIR.contact_ratio
    times = np.unique(np.r_[iv.t_open, iv.t_close, np.arange(0, DURATION / T + 1) * T,
                            (np.arange(-2, DURATION / T + 1) + eps) * T])
    mids = 0.5 * (times[1:] + times[:-1])
    mids = mids[mids < DURATION]

    def all_open(t):
        in_mesh = [c for c in range(int(t / T) - 2, int(t / T) + 1) if c * T < t < (c + eps) * T]
        gap = ~iv.back & (iv.t_open < t) & (t < iv.t_close)
        return all(((iv.pinion_tooth == c % Z1) & (iv.wheel_tooth == c % Z2) & gap).any() for c in in_mesh)

    lost = [t for t in mids if all_open(t)]
    assert len(lost) > 0 and r.contact_lost
    # and a run that never loses contact has no such instant
    relieved = gearsim.simulate(_graded(modification=gearsim.ToothModification.long(PAIR, 3e-6)), duration=0.02)
    assert not relieved.contact_lost and len(relieved.open_intervals) > 0
    iv = relieved.open_intervals
    assert not any(all_open(t) for t in mids[mids < 0.02])


def test_a_transient_keeps_the_intervals_of_the_record_only(separating):
    late = gearsim.simulate(_graded(), duration=DURATION - 0.01, transient=0.01)
    assert late.t[0] == 0.01
    want = separating.open_intervals.clipped(0.01, DURATION)
    assert len(want) < len(separating.open_intervals)
    for k in FIELDS:
        np.testing.assert_array_equal(getattr(late.open_intervals, k), getattr(want, k), err_msg=k)
    # the flags still cover the whole run
    assert late.stats["events"] == separating.stats["events"]


def test_a_measured_record_cuts_them_to_its_span():
    r = gearsim.simulate(_graded(), duration=0.01, transient=0.005, output="measured")
    iv = r.open_intervals
    assert len(iv) > 0
    assert np.all(iv.t_open >= r.t[0]) and np.all(iv.t_close <= r.t[0] + 0.01) and np.all(iv.t_open < iv.t_close)
    assert iv.still_open.any() or iv.t_close.max() < r.t[0] + 0.01


def test_they_survive_save_load_rerun_and_batches(separating, tmp_path):
    r = separating
    d = r.to_dict()["open_intervals"]
    assert set(d) == set(FIELDS) and np.array_equal(d["t_close"], r.open_intervals.t_close)
    back = gearsim.load(r.save(tmp_path / "run.npz"))
    again = gearsim.simulate(**back.rerun_arguments())
    (many,) = gearsim.simulate_many([back.rerun_arguments()])
    for other in (back, again, many):
        for k in FIELDS:
            a, b = getattr(r.open_intervals, k), getattr(other.open_intervals, k)
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), k


def test_per_pair_totals_repr_and_xarray_summarise_the_arrays(separating):
    iv = separating.open_intervals
    totals = iv.per_pair()
    # each pair's total is the sum of its intervals' durations, longest first; all pairs counted
    for (p, w), seconds in totals.items():
        mine = (iv.pinion_tooth == p) & (iv.wheel_tooth == w)
        assert seconds == pytest.approx(iv.duration[mine].sum(), rel=1e-12, abs=0.0)
    assert list(totals.values()) == sorted(totals.values(), reverse=True)
    assert sum(mine.sum() for mine in [(iv.pinion_tooth == p) & (iv.wheel_tooth == w) for p, w in totals]) == len(iv)
    text = repr(iv)
    assert text.startswith(f"ContactIntervals({len(iv)} intervals on {len(totals)} tooth pairs") and len(text) < 200
    assert f"{int(iv.back.sum())} on the back flanks" in text
    ds = iv.to_xarray()
    assert dict(ds.sizes) == {"interval": len(iv)} and np.array_equal(ds["wheel_tooth"].values, iv.wheel_tooth)
    assert np.array_equal(ds["duration"].values, iv.duration) and ds["t_open"].attrs["units"] == "s"
    assert ContactIntervals.empty().per_pair() == {} and "0 intervals on 0 tooth pairs" in repr(ContactIntervals.empty())


def test_the_aggregate_path_has_none():
    # a broken tooth alone in the mesh: the aggregate path loses contact, per pair it has no state
    r = gearsim.simulate(gearsim.System.paper(), duration=0.01, faults=[gearsim.BrokenTooth(5)])
    assert r.contact_lost and len(r.open_intervals) == 0
    assert r.open_intervals.t_open.dtype == np.float64


def test_a_normal_per_pair_run_is_unchanged_and_far_from_the_cap():
    """ISO grade 6 deviations with long relief: the record main's build gave (sha256 of its
    arrays and times, taken before the intervals and the cap existed), bit for bit."""
    r = gearsim.simulate(_graded(modification=gearsim.ToothModification.long(PAIR, 3e-6)), duration=0.02)
    digest = hashlib.sha256(b"".join(r.arrays[k].tobytes() for k in sorted(r.arrays)) + r.t.tobytes()).hexdigest()
    assert digest == "09efabbbcd536a91388659f67a704b8ab402f6338e39a5388e6f112e00f75243"
    assert r.stats == {"rhs_evaluations": 27859, "accepted_steps": 1898, "rejected_steps": 266, "segments": 60, "events": 99}
    # 99 events over 20 mesh periods and ~1.6 strips: a few per strip and period, the cap is 64
    assert r.stats["events"] / 20 < 64 / 8


def test_an_imposed_transmission_error_of_high_harmonic_is_no_chatter():
    # a harmonic-20 error that takes every pair through its open zone to the back flank and
    # back opens or closes each pair 4 times a cycle, 80 a mesh period: above the bare cap of
    # 64, within the cap that allows what the excitation explains (docs/real_gears.md §2.6)
    s = gearsim.System.paper(transmission_error=((15e-6, 20, 0.0),), backlash=5e-6)
    r = gearsim.simulate(s, duration=0.004, fs=100000.0)
    iv = r.open_intervals
    T = _mesh_time(s)
    # openings and closings of the pair that entered at mesh count 1, in its first mesh period
    mine = (iv.pinion_tooth == 1) & ~iv.back & (iv.t_open > T) & (iv.t_close < 2 * T)
    assert 2 * mine.sum() > 64 and r.contact_lost and r.back_contact


def test_contact_chatter_is_a_solver_error_that_keeps_its_fields():
    e = ContactChatter("contact chatter at t = 0.1 s", 0.1, 3, 7, False, 65)
    assert isinstance(e, SolverError) and isinstance(e, gearsim.errors.GearsimError)
    assert (e.time, e.pinion_tooth, e.wheel_tooth, e.pit, e.events) == (0.1, 3, 7, False, 65)
    copy = pickle.loads(pickle.dumps(e))
    assert type(copy) is ContactChatter and str(copy) == str(e) and copy.events == 65
    tagged = _with_case(e, 4)
    assert type(tagged) is ContactChatter and str(tagged).startswith("case 4: contact chatter")
    assert (tagged.time, tagged.pinion_tooth, tagged.wheel_tooth) == (0.1, 3, 7)
    assert "ContactChatter" in gearsim.errors.__all__
