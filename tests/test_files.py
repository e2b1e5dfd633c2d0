"""`gearsim.load`: the two kinds of gearsim file round-trip, and every file it cannot read
(damaged, truncated, foreign, text, newer) raises FileFormatError saying what it is."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gearsim
from gearsim._npz import FORMAT_VERSION, save_npz
from gearsim.cli import main
from gearsim.errors import FileFormatError, GearsimError

EXPECTED = "expected a gearsim .npz"


@pytest.fixture(scope="module")
def response():
    return gearsim.simulate(gearsim.System.paper(), duration=0.005, crack=gearsim.Crack(1e-3), friction=0.02)


@pytest.fixture(scope="module")
def stiffness():
    return gearsim.mesh_stiffness(gearsim.GearPair.paper(), crack=gearsim.Crack.stage2(0.4e-3), points_per_mesh=40)


def test_file_format_error_is_a_gearsim_value_error():
    assert issubclass(FileFormatError, GearsimError) and issubclass(FileFormatError, ValueError)
    assert "FileFormatError" in gearsim.errors.__all__


def test_response_round_trip_unchanged(tmp_path, response):
    back = gearsim.load(response.save(tmp_path / "run.npz"))
    assert isinstance(back, gearsim.Response)
    for name in ("t", "states", "accelerations", "mesh_force", "friction_force", "mesh_stiffness", "mesh_deflection",
                 "atol", "initial_state"):
        np.testing.assert_array_equal(getattr(back, name), getattr(response, name))
    assert back.system == response.system and back.crack == response.crack and back.stats == response.stats
    with np.load(tmp_path / "run.npz") as z:
        meta = json.loads(str(z["meta"]))
    assert meta["kind"] == "response" and meta["format_version"] == FORMAT_VERSION
    assert meta["written_by"] == f"gearsim {gearsim.__version__}"


def test_stiffness_round_trip(tmp_path, stiffness):
    path = stiffness.save(tmp_path / "k")
    assert path.name == "k.npz"
    back = gearsim.load(path)
    assert isinstance(back, gearsim.MeshStiffness)
    for name in ("angle", "total", "per_pair", "contact_position", "in_contact", "pinion_tooth", "wheel_tooth"):
        np.testing.assert_array_equal(getattr(back, name), getattr(stiffness, name))
        assert getattr(back, name).dtype == getattr(stiffness, name).dtype
    assert back.pair == stiffness.pair and back.crack == stiffness.crack
    assert (back.root_model, back.points_per_mesh) == (stiffness.root_model, stiffness.points_per_mesh)


def test_cli_stiffness_output_loads_as_mesh_stiffness(tmp_path):
    # it used to raise a bare KeyError: 'system'
    config = tmp_path / "pair.toml"
    config.write_text("[stiffness]\npoints_per_mesh = 30\n")
    assert main(["stiffness", str(config), "--out", str(tmp_path / "k.npz")]) == 0
    back = gearsim.load(tmp_path / "k.npz")
    assert isinstance(back, gearsim.MeshStiffness)
    np.testing.assert_array_equal(back.total, gearsim.mesh_stiffness(gearsim.GearPair.paper(), points_per_mesh=30).total)


def _without_marker(path, content):
    """A file in the layout written before the kind marker existed."""
    arrays = {k: v for k, v in content.items() if isinstance(v, np.ndarray)}
    meta = {k: v for k, v in content.items() if not isinstance(v, np.ndarray)}
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)


def test_files_written_before_the_marker_still_load(tmp_path, response, stiffness):
    _without_marker(tmp_path / "k.npz", stiffness.to_dict())
    np.testing.assert_array_equal(gearsim.load(tmp_path / "k.npz").total, stiffness.total)
    content = response.to_dict()
    content.update(duration=0.005, transient=0.0)
    del content["open_intervals"]  # recorded since; files of that time have none
    _without_marker(tmp_path / "run.npz", content)
    old = gearsim.load(tmp_path / "run.npz")
    np.testing.assert_array_equal(old.states, response.states)
    assert len(old.open_intervals) == 0 and old.open_intervals.t_open.dtype == np.float64


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.5, 0.9, 0.999])
def test_truncated_file(tmp_path, response, fraction):
    data = response.save(tmp_path / "run.npz").read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: int(fraction * len(data))])
    with pytest.raises(FileFormatError, match=r"cut\.npz: (an empty file|a damaged or truncated \.npz archive)") as e:
        gearsim.load(cut)
    assert EXPECTED in str(e.value)


def test_corrupted_bytes(tmp_path, stiffness):
    data = bytearray(stiffness.save(tmp_path / "k.npz").read_bytes())
    for i in range(200, 400):
        data[i] ^= 0xFF
    (tmp_path / "bad.npz").write_bytes(bytes(data))
    with pytest.raises(FileFormatError, match=r"bad\.npz: a damaged or truncated \.npz archive"):
        gearsim.load(tmp_path / "bad.npz")


def test_foreign_npz(tmp_path):
    np.savez(tmp_path / "other.npz", x=np.arange(3), y=np.ones(2))
    with pytest.raises(FileFormatError, match=r"other\.npz: an \.npz archive without gearsim's metadata \(arrays x, y\)"):
        gearsim.load(tmp_path / "other.npz")


def test_npz_with_a_foreign_meta_entry(tmp_path):
    np.savez(tmp_path / "a.npz", meta=np.arange(3))
    with pytest.raises(FileFormatError, match="'meta' entry is not gearsim's JSON metadata"):
        gearsim.load(tmp_path / "a.npz")
    np.savez(tmp_path / "b.npz", meta=np.array(json.dumps({"unit": "m"})))
    with pytest.raises(FileFormatError, match="neither a simulated record nor a mesh stiffness"):
        gearsim.load(tmp_path / "b.npz")


@pytest.mark.parametrize("content, kind", [(b"time,y\n0,1\n", "text"), (b"\x93NUMPY", "npy")])
def test_text_and_npy_files(tmp_path, content, kind):
    path = tmp_path / "data.npz"
    path.write_bytes(content)
    expected = "not a NumPy .npz archive" if kind == "text" else "a single-array .npy file"
    with pytest.raises(FileFormatError, match=rf"data\.npz: {expected}.*{EXPECTED}"):
        gearsim.load(path)


def test_real_npy_file(tmp_path):
    np.save(tmp_path / "x.npy", np.arange(4))
    with pytest.raises(FileFormatError, match="a single-array .npy file"):
        gearsim.load(tmp_path / "x.npy")


def test_missing_file_stays_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        gearsim.load(tmp_path / "missing.npz")


def test_newer_format_is_refused(tmp_path, stiffness):
    path = stiffness.save(tmp_path / "k.npz")
    with np.load(path) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {k: z[k] for k in z.files if k != "meta"}
    meta["format_version"] = FORMAT_VERSION + 1
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
    with pytest.raises(FileFormatError, match=rf"file format {FORMAT_VERSION + 1} \(by a newer gearsim\).*up to "
                                              rf"{FORMAT_VERSION}"):
        gearsim.load(path)


@pytest.mark.parametrize("version", [-1, "1", 1.5])
def test_bad_format_version(tmp_path, version):
    np.savez(tmp_path / "v.npz", meta=np.array(json.dumps({"kind": "response", "format_version": version})))
    with pytest.raises(FileFormatError, match=r"format_version = .* is not a gearsim format version"):
        gearsim.load(tmp_path / "v.npz")


def test_unknown_kind(tmp_path):
    np.savez(tmp_path / "u.npz", meta=np.array(json.dumps({"kind": "sweep", "format_version": 1})))
    with pytest.raises(FileFormatError, match="of kind 'sweep', which this gearsim does not know"):
        gearsim.load(tmp_path / "u.npz")


def test_incomplete_gearsim_files(tmp_path, response, stiffness):
    content = stiffness.to_dict()
    del content["total"]
    save_npz(tmp_path / "k.npz", content, kind="mesh_stiffness")
    with pytest.raises(FileFormatError, match=r"a gearsim mesh_stiffness file, but it lacks the entry 'total'"):
        gearsim.load(tmp_path / "k.npz")
    content = response.to_dict()
    del content["fs"]
    save_npz(tmp_path / "r.npz", content, kind="response")
    with pytest.raises(FileFormatError, match=r"a gearsim response file, but it lacks the entry 'fs'"):
        gearsim.load(tmp_path / "r.npz")
    content = stiffness.to_dict()
    content["pair"]["pinion"]["teeth"] = -3
    save_npz(tmp_path / "g.npz", content, kind="mesh_stiffness")
    with pytest.raises(FileFormatError, match="its parameters do not build a MeshStiffness"):
        gearsim.load(tmp_path / "g.npz")


def test_save_npz_refuses_reserved_keys_and_unknown_kinds(tmp_path):
    with pytest.raises(ValueError, match="reserved metadata key 'kind'"):
        save_npz(tmp_path / "x.npz", {"kind": "mine"}, kind="response")
    with pytest.raises(ValueError, match="kind = 'sweep' is not one of"):
        save_npz(tmp_path / "x.npz", {}, kind="sweep")
