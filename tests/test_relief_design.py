"""design_tip_relief's bounds (docs/real_gears.md §7.4): the relief length capped by default at
the long relief (eps_alpha - 1) p_b, ``max_length`` and ``max_relief``, and its progress bar."""

from __future__ import annotations

import math
import sys
import types
import warnings

import pytest

import gearsim
from gearsim.errors import ParameterError, ParameterTypeError, ValidityWarning

PAPER = gearsim.GearPair.paper()
PATH = PAPER.contact_end - PAPER.contact_start
UM = 1e-6


def long_relief(pair: gearsim.GearPair) -> float:
    return (pair.contact_ratio - 1.0) * pair.base_pitch


@pytest.fixture(scope="module")
def heavy_pair() -> gearsim.GearPair:
    # the new user's 21/63 pair, at whose 150 N m the unbounded optimum ran deep into single contact
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)  # the 21-tooth bore is outside Sainsot's fit
        g = dict(module=2.5e-3, face_width=25e-3)
        return gearsim.GearPair(gearsim.Gear(21, bore_radius=10e-3, **g), gearsim.Gear(63, bore_radius=30e-3, **g))


def test_the_default_length_stops_at_the_long_relief(heavy_pair):
    path = heavy_pair.contact_end - heavy_pair.contact_start
    capped = gearsim.design_tip_relief(heavy_pair, 150.0)
    free = gearsim.design_tip_relief(heavy_pair, 150.0, max_length=path)
    assert 0.1 * path <= capped.tip_relief_length <= long_relief(heavy_pair) * (1 + 1e-12)
    assert free.tip_relief_length > 1.5 * long_relief(heavy_pair)  # the finding: 8.4 of 12.4 mm
    h = gearsim.harris_map(heavy_pair, [150.0], [capped, free]).peak_to_peak[:, 0]
    # the unbounded search may only do better at its own load, and here by little (docs: 0.8 %)
    assert h[1] <= h[0] < 1.02 * h[1]
    assert capped.tip_relief < free.tip_relief


def test_the_paper_design_is_the_unbounded_one_and_meets_the_target():
    m = gearsim.design_tip_relief(PAPER, 20.0)
    assert m == gearsim.design_tip_relief(PAPER, 20.0, max_length=PATH)  # its optimum lies within the cap
    assert m.tip_relief_length < long_relief(PAPER)
    assert gearsim.harris_map(PAPER, [20.0], [m]).peak_to_peak[0, 0] < 0.25 * UM  # the target


def test_max_relief_and_max_length_bound_the_result():
    m = gearsim.design_tip_relief(PAPER, 20.0, max_length=2e-3, max_relief=3e-6)
    assert m.tip_relief <= 3e-6 * (1 + 1e-12) and m.tip_relief_length <= 2e-3 * (1 + 1e-12)
    # below 0.1 g_alpha the length is the cap itself
    short = gearsim.design_tip_relief(PAPER, 20.0, max_length=0.5e-3)
    assert short.tip_relief_length == pytest.approx(0.5e-3, rel=1e-12)


def test_progress_counts_the_reliefs_solved_and_needs_no_tqdm(monkeypatch):
    bars = []

    class FakeBar:
        def __init__(self, total, initial=0, **kw):
            self.total, self.n, self.closed, self.kw = total, initial, False, kw
            bars.append(self)

        def update(self, n):
            assert n >= 0
            self.n += n

        def close(self):
            self.closed = True

    with monkeypatch.context() as m:
        m.setitem(sys.modules, "tqdm", types.SimpleNamespace(tqdm=FakeBar))
        gearsim.design_tip_relief(PAPER, 20.0, points_per_mesh=20)
        gearsim.design_tip_relief(PAPER, 20.0, points_per_mesh=20, progress=False)
    assert len(bars) == 1
    b = bars[0]
    assert b.closed and b.n == b.total and b.kw["delay"] == 1.0 and b.kw["unit"] == "relief"
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "tqdm", None)  # not installed: silently no bar
        gearsim.design_tip_relief(PAPER, 20.0, points_per_mesh=20)


@pytest.mark.parametrize("kw, error, match", [
    ({"max_length": 0.0}, ParameterError,
     r"^max_length = 0\.0 is out of range: a length 0 < max_length <= g_alpha = 0\.0096392 m \(the path of contact"),
    ({"max_length": -1e-3}, ParameterError, r"^max_length = -0\.001 is out of range: a length 0 < max_length"),
    ({"max_length": math.nan}, ParameterError, r"^max_length = nan is out of range"),
    ({"max_length": math.inf}, ParameterError, r"^max_length = inf is out of range"),
    ({"max_length": 3.0}, ParameterError, r"^max_length = 3\.0 is out of range: .* <= g_alpha = 0\.0096392 m"),  # mm for m
    ({"max_length": "3e-3"}, ParameterTypeError, r"^max_length must be a real number, got str '3e-3'$"),
    ({"max_length": True}, ParameterTypeError, r"^max_length must be a real number, got bool True$"),
    ({"max_relief": 0.0}, ParameterError, r"^max_relief = 0\.0 is out of range: a finite number > 0 \(m\)$"),
    ({"max_relief": -2e-6}, ParameterError, r"^max_relief = -2e-06 is out of range: a finite number > 0 \(m\)$"),
    ({"max_relief": math.nan}, ParameterError, r"^max_relief = nan is out of range: a finite number > 0 \(m\)$"),
    ({"max_relief": [3e-6]}, ParameterTypeError, r"^max_relief must be a real number, got list \[3e-06\]$"),
    ({"progress": "yes"}, ParameterTypeError, r"^progress must be a bool, got str 'yes'$"),
    ({"progress": 1}, ParameterTypeError, r"^progress must be a bool, got int 1$"),
])
def test_bad_bounds_are_refused(kw, error, match):
    with pytest.raises(error, match=match):
        gearsim.design_tip_relief(PAPER, 20.0, **kw)


def test_a_max_relief_in_mm_warns():
    with pytest.warns(ValidityWarning, match=r"^max_relief = 0\.005 m is more than 5 % of the module \(0\.002 m\)"):
        m = gearsim.design_tip_relief(PAPER, 20.0, points_per_mesh=20, max_relief=5e-3)
    assert m.tip_relief < 20 * UM  # 5 mm is no cap: 3 F / k_min (14 um) bounds the search
