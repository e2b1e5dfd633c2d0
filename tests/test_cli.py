"""`gearsim simulate/stiffness CONFIG.toml`: the example configs run and round-trip, and every
kind of bad config gets a one-line error naming the key and exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import gearsim
from gearsim.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_stiffness_example_equals_the_api(tmp_path):
    assert main(["stiffness", str(EXAMPLES / "paper_pair.toml"), "--out", str(tmp_path / "k.npz")]) == 0
    with np.load(tmp_path / "k.npz") as k:
        np.testing.assert_array_equal(k["total"], gearsim.mesh_stiffness(gearsim.GearPair.paper()).total)
        assert json.loads(str(k["meta"]))["root_model"] == "block"


def test_simulate_example_reruns_identically(tmp_path):
    assert main(["simulate", str(EXAMPLES / "cracked_pinion.toml"), "--out", str(tmp_path / "run.npz")]) == 0
    r = gearsim.load(tmp_path / "run.npz")
    assert r.system.pinion_rpm == pytest.approx(3000.0) and r.system.motor_torque == 30.0
    assert r.crack == gearsim.Crack.stage2(0.8e-3)
    assert len(r.t) == 4000 and r.t[0] == pytest.approx(0.1)
    again = gearsim.simulate(r.system, crack=r.crack, duration=0.2, transient=0.1, output="measured")
    np.testing.assert_array_equal(again.y_p_acc, r.y_p_acc)


def test_paper_pair_example_is_the_paper(tmp_path):
    from gearsim.config import load_config

    cfg = load_config(EXAMPLES / "paper_pair.toml")
    assert cfg.system == gearsim.System.paper()
    assert cfg.crack is None


BAD = {
    "unknown key": ("[pinion]\nteth = 25\n", "unknown key [pinion] teth"),
    "unknown section": ("[gear]\nteeth = 25\n", "unknown section [gear]"),
    "wrong type": ('[system]\nmotor_torque = "20"\n', "[system] motor_torque must be a number"),
    "bool for int": ("[crack]\ndepth = 1e-3\ntooth = true\n", "[crack] tooth must be an integer"),
    "out of range": ("[system]\nmesh_damping_ratio = -0.1\n", "[system] mesh_damping_ratio = -0.1 is out of range"),
    "bad choice": ('[simulate]\nduration = 0.01\noutput = "raw"\n', "[simulate] output = 'raw' is not one of"),
    "gear out of range": ("[wheel]\nteeth = 3\nmodule = 2e-3\nface_width = 0.02\nbore_radius = 0.01\n",
                          "[wheel] teeth = 3 is out of range"),
    "missing gear key": ("[wheel]\nteeth = 30\n", "[wheel] missing key module"),
    "crack too deep": ("[crack]\ndepth = 0.05\n", "[crack] "),
    "depth and q2": ("[crack]\ndepth = 1e-3\nq2 = 1e-4\n", "[crack] give exactly one of depth"),
    "not toml": ("[system\n", "not valid TOML"),
    "simulate without duration": ("[system]\nmotor_torque = 10.0\n", "missing key [simulate] duration"),
    "simulate out of range": ("[simulate]\nduration = -1.0\n", "[simulate] duration = -1.0 is out of range"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_one_line_error_naming_the_key(tmp_path, capsys, case):
    text, expected = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["simulate", str(path), "--out", str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gearsim: error: ") and str(path) in err
    assert expected in err
    assert not (tmp_path / "x.npz").exists()


def test_missing_file_exit_status_2_from_the_console(tmp_path):
    out = subprocess.run([sys.executable, "-m", "gearsim", "stiffness", str(tmp_path / "none.toml"), "--out",
                          str(tmp_path / "k.npz")], capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip() == f"gearsim: error: {tmp_path / 'none.toml'}: config file not found"


def test_bad_command_line_exit_status_2():
    out = subprocess.run([sys.executable, "-m", "gearsim", "simulate"], capture_output=True, text=True)
    assert out.returncode == 2 and "config" in out.stderr


def test_ctrl_c_exit_status_130(monkeypatch, capsys):
    import gearsim.paper

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(gearsim.paper, "reproduce", interrupted)
    assert main(["paper", "--quick", "--out", "unused"]) == 130
    assert capsys.readouterr().err == "gearsim: interrupted\n"


def test_stiffness_section_error_and_unwritable_out(tmp_path, capsys):
    bad = tmp_path / "k.toml"
    bad.write_text("[stiffness]\npoints_per_mesh = 0\n")
    assert main(["stiffness", str(bad), "--out", str(tmp_path / "k.npz")]) == 2
    assert "[stiffness] points_per_mesh = 0 is out of range" in capsys.readouterr().err
    out = tmp_path / "missing" / "k.npz"
    assert main(["stiffness", str(EXAMPLES / "paper_pair.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gearsim: error: ") and "missing" in err and err.count("\n") == 1


def test_ctrl_c_in_sweep_exit_status_130(monkeypatch, capsys, tmp_path):
    import gearsim.cli.sweep

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(gearsim.cli.sweep, "main_sweep", interrupted)
    cfg = tmp_path / "s.toml"
    cfg.write_text("[grid]\nduration = 0.01\n")
    assert main(["sweep", str(cfg), "--store", str(tmp_path / "s")]) == 130
    assert capsys.readouterr().err == "gearsim: interrupted\n"
