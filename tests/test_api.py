"""The public contract: dataclasses, result objects, plots, the CLI, stubs and threads."""

import dataclasses
import pickle
import subprocess
from pathlib import Path
import sys
from concurrent.futures import ThreadPoolExecutor

import matplotlib
import numpy as np
import pytest

import gearsim

matplotlib.use("Agg")


def test_gear_is_frozen_and_round_trips(paper_pair):
    g = paper_pair.pinion
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.teeth = 26
    assert gearsim.Gear(**g.to_dict()) == g
    assert pickle.loads(pickle.dumps(paper_pair)) == paper_pair
    assert paper_pair.to_dict()["wheel"]["teeth"] == 30
    assert g.to_dict()["bore_radius"] == 10e-3  # the paper's assumed bore


def test_mesh_stiffness_result(paper_pair):
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=100)
    assert k.angle.shape == k.total.shape == (100,)
    assert k.per_pair.shape == k.in_contact.shape == k.pinion_tooth.shape == (2, 100)
    assert k.angle[0] == 0 and k.angle[-1] < paper_pair.mesh_angle
    assert k.time(2400.0)[-1] == pytest.approx(99 / 100 * 1e-3)  # one mesh period is 1 ms
    d = k.to_dict()
    assert d["root_model"] == "block" and d["crack"] is None and d["pair"]["pinion"]["teeth"] == 25
    assert k.min <= k.mean <= k.max


def test_results_come_from_rust_without_a_copy(paper_pair):
    # rust-numpy hands over the Rust buffer: the array does not own its data
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=100)
    assert not k.total.flags.owndata and k.total.base is not None
    assert k.total.dtype == np.float64 and k.pinion_tooth.dtype == np.int64


def test_pair_stiffness_result(paper_pair):
    s = np.linspace(paper_pair.contact_start, paper_pair.contact_end, 12).reshape(3, 4)
    p = gearsim.pair_stiffness(paper_pair, s)
    assert p.total.shape == p.kb_wheel.shape == (3, 4)
    assert set(p.to_dict()) >= {"kh", "kb_pinion", "kf_wheel", "total"}
    compliance = sum(1 / p[name] for name in gearsim.stiffness.COMPONENTS)
    np.testing.assert_allclose(p.total, 1 / compliance, rtol=1e-14)
    scalar = gearsim.pair_stiffness(paper_pair, paper_pair.pitch_point)
    assert scalar.total.shape == ()


def test_plots_return_axes_and_draw(paper_pair, tmp_path):
    k = gearsim.mesh_stiffness(paper_pair, points_per_mesh=100)
    ax = k.plot()
    assert ax.get_xlabel() == "pinion angle (rad)" and ax.get_ylabel() == "mesh stiffness (N/m)"
    assert len(ax.lines) == 3  # two pairs + the total
    import matplotlib.pyplot as plt

    fig, ax2 = plt.subplots()
    assert k.plot(ax=ax2, x="mesh_periods") is ax2
    cracked = [gearsim.mesh_stiffness(paper_pair, crack=gearsim.Crack.stage2(q), points_per_mesh=20) for q in (0.1e-3, 1e-3)]
    ax3 = gearsim.plot.plot_crack_family(cracked, ["0.1 mm", "1 mm"])
    assert len(ax3.get_legend().get_texts()) == 2
    ax4 = gearsim.pair_stiffness(paper_pair, np.linspace(paper_pair.contact_start, paper_pair.contact_end, 9)).plot()
    assert ax4.get_yscale() == "log"
    ax4.figure.savefig(tmp_path / "pair.png")
    assert (tmp_path / "pair.png").stat().st_size > 1000
    plt.close("all")


def test_importing_gearsim_does_not_import_matplotlib():
    code = "import sys, gearsim; gearsim.mesh_stiffness(gearsim.GearPair.paper()); print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_concurrent_calls_match_serial(paper_pair):
    # the kernels release the GIL; threads must see exactly the serial results
    cracks = [gearsim.Crack(d) for d in np.linspace(0, 4e-3, 8)]
    serial = [gearsim.mesh_stiffness(paper_pair, crack=c, points_per_mesh=50).total for c in cracks]
    with ThreadPoolExecutor(4) as ex:
        threaded = list(ex.map(lambda c: gearsim.mesh_stiffness(paper_pair, crack=c, points_per_mesh=50).total, cracks))
    for a, b in zip(serial, threaded):
        assert np.array_equal(a, b)


def test_stubs_match_the_compiled_module():
    out = subprocess.run([sys.executable, "-m", "mypy.stubtest", "gearsim._core"], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_package_type_checks_against_its_stubs():
    # py.typed promises users typed signatures; the package must type-check with them itself
    package = Path(gearsim.__file__).parent
    out = subprocess.run([sys.executable, "-m", "mypy", "--ignore-missing-imports", str(package)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_version_and_build_profile():
    assert gearsim.__version__ == "0.1.0"
    assert gearsim._core.build_profile() in ("release", "debug")
