"""Maps of a gear pair over speed (rpm) and backlash (um), and `geardyn summary`."""

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_units import assert_one_line_error

from geardyn.analyses.attractor import find_attractor
from geardyn.cli import main
from geardyn.physical.gearfile import read_pair
from geardyn.cli.mapaxes import prepare_map
from geardyn.store.mapstore import load_map
from geardyn.physical.summary import runs, summary_text

PAIR = Path(__file__).parents[1] / "examples" / "pair.toml"


@pytest.fixture(scope="module")
def physical_map(tmp_path_factory):
    store = tmp_path_factory.mktemp("map") / "pair.zarr"
    argv = ["map", "--gear", str(PAIR), "--speed-rpm", "3000:4500:4", "--backlash", "0:17.5um:3",
            "--out", str(store), "--workers", "1", "--no-plot"]
    assert main(argv) == 0
    return store


def test_physical_map_coordinates_and_attributes(physical_map, capsys):
    ds = load_map(physical_map)
    pair = read_pair(PAIR)
    sc = pair.scales()
    np.testing.assert_allclose(ds["speed_rpm"].values, [3000, 3500, 4000, 4500], rtol=1e-14)
    np.testing.assert_allclose(ds["backlash_um"].values, [0, 8.75, 17.5], rtol=1e-14, atol=1e-13)
    np.testing.assert_allclose(ds["omega"].values, ds["speed_rpm"].values * sc.mesh_frequency_per_rpm / sc.omega_n,
                               rtol=1e-14)
    np.testing.assert_allclose(ds["b"].values * sc.length * 1e6, ds["backlash_um"].values, rtol=1e-14)
    assert json.loads(ds.attrs["scales"]) == pytest.approx(sc.as_dict(), rel=1e-15)
    assert json.loads(ds.attrs["gear"])["mesh"]["stiffness"] == pytest.approx(pair.mesh.stiffness, rel=1e-15)
    assert "params" in ds.attrs and "omega_grid" in ds.attrs     # the map's own attributes are kept
    # resume on the finished store: nothing to do, and the store still knows its units
    argv = ["map", "--gear", str(PAIR), "--speed-rpm", "3000:4500:4", "--backlash", "0:17.5um:3",
            "--out", str(physical_map), "--workers", "1", "--no-plot", "--resume"]
    assert main(argv) == 0
    assert "speed_rpm" in load_map(physical_map).coords
    capsys.readouterr()


@pytest.mark.parametrize("j, i", [(0, 0), (1, 2), (2, 1)])
def test_physical_map_pixels_match_single_points(physical_map, j, i):
    """Three pixels against the same gear pair computed point by point in physical units."""
    ds = load_map(physical_map)
    pair = read_pair(PAIR)
    backlash = float(ds["backlash_um"].values[j]) * 1e-6
    params = pair.replace(mesh=dataclasses.replace(pair.mesh, backlash=backlash)).params(
        float(ds["speed_rpm"].values[i]))
    att = find_attractor(params)
    px = ds.isel(sweep=0, b=j, omega=i)
    assert str(px["label"].values) == att.label
    assert float(px["dlc"]) == pytest.approx(att.metrics.dlc, rel=1e-6)
    assert float(px["rms"]) == pytest.approx(att.metrics.rms, rel=1e-6)


def test_runs():
    assert runs(np.array([0, 1, 1, 0, 1, 0, 0, 1], bool)) == [(1, 2), (4, 4), (7, 7)]
    assert runs(np.zeros(3, bool)) == []
    assert runs(np.ones(3, bool)) == [(0, 2)]


def synthetic_map():
    """A 3 x 5 map whose impact states and DLC are known by construction."""
    impact = np.array([[0, 2, 2, 0, 0],
                       [0, 1, 2, 1, 0],
                       [0, 1, 1, 1, 0]])
    dlc = np.array([[1.1, 3.5, 2.5, 1.2, 1.0],
                    [1.1, 2.2, 3.9, 2.1, 1.0],
                    [1.1, 1.5, 2.4, 1.9, 1.0]])
    ds = xr.Dataset({"impact": (("sweep", "b", "omega"), impact[None]),
                     "dlc": (("sweep", "b", "omega"), dlc[None]),
                     "done": (("sweep", "b"), np.ones((1, 3), bool))},
                    coords={"sweep": ["up"], "b": [0.0, 0.1, 0.2], "omega": [1.0, 1.1, 1.2, 1.3, 1.4],
                            "speed_rpm": ("omega", [1000.0, 1100, 1200, 1300, 1400]),
                            "backlash_um": ("b", [0.0, 5.0, 10.0])},
                    attrs={"physical_axes": json.dumps({"omega": ["speed_rpm", "rpm"],
                                                        "b": ["backlash_um", "um"]})})
    return ds


def test_summary_sentences_from_a_known_map():
    text = summary_text(synthetic_map(), "x.zarr")
    lines = text.splitlines()
    assert lines[0] == ("geardyn summary   x.zarr: speed 1000 .. 1400 rpm (5 points) x half backlash 0 .. 10 um "
                        "(3 points)")
    assert ("    the teeth separate (single-sided impact): 1100 .. 1300 rpm (half backlash 5 .. 10 um; "
            "worst DLC 2.4 at 1200 rpm, 10 um)") in lines
    assert ("    the back flank is hit (double-sided impact): 1100 .. 1200 rpm (half backlash 0 .. 5 um; "
            "worst DLC 3.9 at 1200 rpm, 5 um)") in lines
    # DLC 1.1 at every backlash of 1000 rpm: the worst is that whole run, not one of its points
    assert ("    the teeth stay in contact (no impact): 1000 rpm (half backlash 0 .. 10 um; worst DLC 1.1 at "
            "1000 rpm, 0 .. 10 um); 1300 .. 1400 rpm (half backlash 0 .. 10 um; worst DLC 1.2 at 1300 rpm, 0 um)"
            ) in lines
    assert ("    the back flank is hit (double-sided impact): 0 .. 5 um (speed 1100 .. 1200 rpm; "
            "worst DLC 3.9 at 1200 rpm, 5 um)") in lines
    assert "  the dynamic load exceeds 2x static at speed 1100 .. 1300 rpm (half backlash 0 .. 10 um)" in lines
    assert "  the dynamic load exceeds 3x static at speed 1100 .. 1200 rpm (half backlash 0 .. 5 um)" in lines


def test_summary_of_a_dimensionless_map_uses_omega_and_b():
    ds = synthetic_map().drop_vars(["speed_rpm", "backlash_um"])
    text = summary_text(ds, "y.zarr")
    assert "Omega 1 .. 1.4 (5 points) x b 0 .. 0.2 (3 points)" in text
    assert "the teeth separate (single-sided impact): 1.1 .. 1.3 (b 0.1 .. 0.2; worst DLC 2.4 at 1.2, 0.2)" in text


def test_summary_command(physical_map, capsys):
    assert main(["summary", str(physical_map)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"geardyn summary   {physical_map}: speed 3000 .. 4500 rpm (4 points)")
    assert "along half backlash:" in out


@pytest.mark.parametrize("text", ["0:17.5um:3", "0um:0.0175 mm:3", "0:1.75e-5 m:3"])
def test_backlash_grid_forms(text):
    args = argparse.Namespace(gear=str(PAIR), speed_rpm=None, backlash=text, omega=None, b=None)
    prepare_map(args)
    lo, hi, n = args.b.split(":")
    assert (float(lo), float(hi), int(n)) == pytest.approx((0.0, 0.5, 3), rel=1e-14)
    assert args.map_axes == ("omega", "b")


def test_gear_map_is_the_dimensionless_map_bit_for_bit(physical_map):
    """The conversion changes the labels of the axes, never the numbers computed."""
    from geardyn.batch.maps import compute_map
    pair = read_pair(PAIR)
    sc = pair.scales()
    omega = (sc.omega(3000.0), sc.omega(4500.0), 4)
    b = (0.0, 17.5e-6 / sc.length, 3)
    plain = compute_map(pair.params(), omega, b, workers=1, progress=False)
    ds = load_map(physical_map)
    np.testing.assert_array_equal(plain["omega"].values, ds["omega"].values)
    np.testing.assert_array_equal(plain["b"].values, ds["b"].values)
    for f in ("label", "impact", "period", "dc1", "dc2", "dlc", "rms"):
        np.testing.assert_array_equal(plain[f].values, ds[f].values, err_msg=f)


@pytest.fixture(scope="module")
def torque_map(tmp_path_factory):
    store = tmp_path_factory.mktemp("torque") / "torque.zarr"
    argv = ["map", "--gear", str(PAIR), "--x", "speed_rpm=3000:4500:4", "--y", "torque=200:600Nm:3",
            "--out", str(store), "--workers", "1", "--figures", str(store.parent / "fig")]
    assert main(argv) == 0
    return store


def test_torque_map_axes_coordinates_and_figures(torque_map, capsys):
    ds = load_map(torque_map)
    pair = read_pair(PAIR)
    assert ds["dlc"].dims == ("sweep", "fm", "omega")
    np.testing.assert_allclose(ds["torque_nm"].values, [200, 400, 600], rtol=1e-14)
    np.testing.assert_allclose(ds["fm"].values, ds["torque_nm"].values / pair.pinion.base_radius
                               / pair.scales().force, rtol=1e-14)
    np.testing.assert_allclose(ds["speed_rpm"].values, [3000, 3500, 4000, 4500], rtol=1e-14)
    assert json.loads(ds.attrs["physical_axes"]) == {"fm": ["torque_nm", "N m"], "omega": ["speed_rpm", "rpm"]}
    assert ds.attrs["x_axis"] == "omega" and ds.attrs["y_axis"] == "fm"
    # the SI variables use each row's own load: peak force = DLC x T1 / r1
    np.testing.assert_allclose(ds["mesh_force_max"].values,
                               ds["dlc"].values * (ds["torque_nm"].values / pair.pinion.base_radius)[None, :, None],
                               rtol=1e-12)
    np.testing.assert_allclose(ds["kv"].values, ds["dlc"].values, rtol=1e-12)
    assert sorted(p.name for p in (torque_map.parent / "fig").iterdir()) == [
        "dc1.png", "dc2.png", "dlc.png", "dte_pp.png", "ip.png", "mesh_force_max.png", "rms.png"]
    assert main(["summary", str(torque_map)]) == 0
    assert "x torque 200 .. 600 N m (3 points)" in capsys.readouterr().out
    # --resume alone finishes a store on its own axes (here omega and fm)
    before = load_map(torque_map)
    assert main(["map", "--resume", "--out", str(torque_map), "--gear", str(PAIR), "--workers", "1",
                 "--no-plot"]) == 0
    np.testing.assert_array_equal(load_map(torque_map)["dlc"].values, before["dlc"].values)


@pytest.mark.parametrize("j, i", [(0, 0), (1, 1), (2, 3)])   # 1/1, 1/2 and 0/1
def test_torque_map_pixels_match_single_points(torque_map, j, i):
    """A physical y axis: each pixel is the pair with that torque at that speed, computed alone."""
    ds = load_map(torque_map)
    pair = read_pair(PAIR).replace(torque=float(ds["torque_nm"].values[j]))
    att = find_attractor(pair.params(float(ds["speed_rpm"].values[i])))
    px = ds.isel(sweep=0, fm=j, omega=i)
    assert str(px["label"].values) == att.label
    assert float(px["dlc"]) == pytest.approx(att.metrics.dlc, rel=1e-6)
    assert float(px["rms"]) == pytest.approx(att.metrics.rms, rel=1e-6)


def test_dimensionless_y_axis_from_the_command_line(tmp_path):
    store = tmp_path / "z33.zarr"
    assert main(["map", "--x", "omega=1.2:1.4:2", "--y", "z33=0.04:0.06:2", "--b", "0.1", "--out", str(store),
                 "--workers", "1", "--no-plot"]) == 0
    ds = load_map(store)
    assert ds["dlc"].dims == ("sweep", "z33", "omega") and '"b": 0.1' in ds.attrs["params"]
    np.testing.assert_allclose(ds["z33"].values, [0.04, 0.06])


@pytest.mark.parametrize("argv, message", [
    (["map", "--y", "alpha=0:0.3:3"], "--y: 'alpha' is not a scalar parameter"),
    (["map", "--y", "torque=1:2Nm:3"], "--y: the physical axis torque needs --gear FILE"),
    (["map", "--gear", "PAIR", "--speed-rpm", "1:2:3", "--x", "omega=1:2:3"], "--speed-rpm and --x both set"),
    (["map", "--x", "omega1:2:3"], "--x: expected NAME=START:STOP:COUNT, got 'omega1:2:3'"),
    (["map", "--x", "fm=0.1:0.3:3", "--y", "fm=0.1:0.2:3"], "x and y are both 'fm'"),
    (["map", "--y", "fm=0.1:0.3:3", "--b", "0:0.5:11"], "got ranges for b, fm"),
    (["map", "--gear", "PAIR", "--y", "torque=1:2kg:3"], "--y torque = '1 kg': expected a torque"),
    (["map", "--speed-rpm", "1:2:3"], "--speed-rpm: the physical axis speed_rpm needs --gear FILE"),
    (["map", "--gear", "PAIR", "--backlash", "0:17.5um"], "--backlash: expected START:STOP:COUNT"),
    (["map", "--gear", "PAIR", "--backlash", "0:17.5kg:3"], "--backlash = '0 kg': expected a length, got a mass"),
    (["map", "--gear", "PAIR", "--backlash", "0:1.75e-5:3"], "--backlash: '0:1.75e-5:3' has no unit"),
    (["summary", "nowhere.zarr"], "no such map store 'nowhere.zarr'"),
])
def test_map_mistakes_are_one_line(capsys, argv, message):
    assert_one_line_error(capsys, argv, message)


def test_figures_use_the_physical_coordinates(physical_map, torque_map):
    from geardyn.plots.maps import map_axes
    assert map_axes(load_map(physical_map)) == [("speed_rpm", "pinion speed (rpm)"),
                                                ("backlash_um", "half backlash (µm)")]
    assert map_axes(load_map(torque_map))[1] == ("torque_nm", "pinion torque (N m)")
    assert map_axes(synthetic_map().drop_vars(["speed_rpm", "backlash_um"]))[0] == (
        "omega", r"mesh frequency ratio $\Omega$")
