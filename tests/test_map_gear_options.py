"""`geardyn map` with --gear: no option ignored, no dimensionless default, errors in the user's words,
a resumed map finished in its units, and `geardyn summary`'s grid values and mode wording.

Each case gave a wrong answer with exit 0 (or named the wrong option) before.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from geardyn.cli import main

PAIR = str(Path(__file__).resolve().parent.parent / "examples" / "pair.toml")
GEAR = ["map", "--gear", PAIR, "--workers", "1"]


def _error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("argv, message", [
    # 1: an axis option and the dimensionless option it converts into, both typed
    (["--speed-rpm", "2400:6000:5", "--omega", "0.5:1:5", "--backlash", "0:10um:2"],
     "--speed-rpm and --omega both set omega (the x axis), '2400:6000:5' and '0.5:1:5'; give one"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "0:10um:2", "--b", "0:0.5:3"],
     "--backlash and --b both set b (the y axis), '0:10um:2' and '0:0.5:3'; give one"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "10um", "--b", "0.1"], "--backlash and --b both set b"),
    (["--speed-rpm", "2400:6000:5", "--y", "backlash=0:10um:2", "--b", "0.1"], "--y backlash and --b both set b"),
    (["--speed-rpm", "2400:6000:5", "--y", "total_backlash=0:10um:2", "--b", "0.1"],
     "--y total_backlash and --b both set b"),
    (["--speed-rpm", "2400:6000:5", "--y", "torque=100:400Nm:2", "--fm", "0.2"], "--y torque and --fm both set fm"),
    (["--x", "speed_rpm=2400:6000:5", "--omega", "1:2:3", "--backlash", "0:10um:2"],
     "--x speed_rpm and --omega both set omega"),
    (["--x", "omega=1:2:3", "--omega", "1:1.5:3", "--backlash", "0:10um:2"], "--x omega and --omega both set omega"),
    # 3: no dimensionless default grid for a real pair
    (["--speed-rpm", "2400:6000:5"], "give the half backlash grid with a unit, --backlash START:STOP:COUNT "
                                     "(e.g. --backlash 0:20um:21, up to twice the file's 10 um)"),
    (["--omega", "1:2:3"], "give the half backlash grid with a unit"),
    # 4: the option typed, with the values typed
    (["--speed-rpm", "6000:2400:5", "--backlash", "0:10um:2"], "--speed-rpm: need START < STOP, got '6000:2400:5'"),
    (["--speed-rpm", "2400:6000:1", "--backlash", "0:10um:2"],
     "--speed-rpm: COUNT must be >= 2, got 1 in '2400:6000:1'"),
    (["--x", "speed_rpm=6000:2400:5", "--backlash", "0:10um:2"], "--x speed_rpm: need START < STOP, got '6000:2400:5'"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "10um:0:5"], "--backlash: need START < STOP, got '10um:0:5'"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "10um:10um:5"], "--backlash: need START < STOP, got '10um:10um:5'"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "0:10um:1"], "--backlash: COUNT must be >= 2, got 1 in '0:10um:1'"),
    (["--speed-rpm", "2400:6000:5", "--y", "torque=400Nm:100:3"], "--y torque: need START < STOP, got '400Nm:100:3'"),
    # 5: --no-plot and a figure option
    (["--speed-rpm", "2400:6000:5", "--backlash", "0:10um:2", "--no-plot", "--figures", "figs"],
     "--no-plot and --figures figs contradict each other"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "0:10um:2", "--no-plot", "--format", "pdf"],
     "--no-plot and --format pdf contradict each other"),
])
def test_map_refuses_what_it_would_ignore_or_guess(argv, message, tmp_path, capsys):
    assert main([*GEAR, *argv, "--out", str(tmp_path / "m.zarr")]) == 2
    assert message in _error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_no_plot_with_figure_options_is_refused_without_gear_too(tmp_path, capsys):
    assert main(["map", "--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--no-plot", "--format", "svg",
                 "--out", str(tmp_path / "m.zarr")]) == 2
    assert "--no-plot and --format svg contradict each other" in _error(capsys)


def test_a_unit_on_start_alone_is_the_unit_of_stop_too(tmp_path, capsys):
    # "60um:0:5" said "has no unit" before; a unit on START now counts for STOP as on STOP for START
    from geardyn.cli.mapaxes import _to_dimensionless
    from geardyn.physical.gearfile import read_pair

    pair = read_pair(PAIR)
    assert _to_dimensionless("--backlash", "backlash", "0um:17.5:3", pair) == \
        _to_dimensionless("--backlash", "backlash", "0:17.5um:3", pair)


# -- 2: --resume --out STORE finishes a --gear map in its units ----------------------------------
CUT_AXES = ["--speed-rpm", "2400:2700:3", "--backlash", "0:10um:2"]     # cheap no-impact lines


@pytest.fixture(scope="module")
def cut_and_whole(tmp_path_factory):
    """The same map computed in one go, and interrupted by SIGINT after one line (the test hook of
    parallel/lines.py) then finished with ``--resume --out STORE`` alone."""
    root = tmp_path_factory.mktemp("resume")
    whole, cut = root / "whole.zarr", root / "cut.zarr"
    (root / "fw").mkdir()
    (root / "fc").mkdir()
    assert main([*GEAR, *CUT_AXES, "--out", str(whole), "--figures", str(root / "fw")]) == 0
    env = {**os.environ, "GEARDYN_TEST_SIGNAL_AFTER": "1:SIGINT", "GEARDYN_PROGRESS_EVERY": "3600"}
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", *GEAR, *CUT_AXES, "--out", str(cut),
                        "--figures", str(root / "fc")], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 130, r.stderr
    assert r.stderr.endswith(f"1 of 2 lines are saved in {str(cut)!r}, finish them with "
                             f"geardyn map --resume --out {cut}\n"), r.stderr
    assert sorted(p.name for p in (root / "fc").iterdir()) == []
    return root, whole, cut, r


def test_resume_alone_finishes_a_gear_map_as_the_uninterrupted_run(cut_and_whole, capsys):
    root, whole, cut, _ = cut_and_whole
    assert main(["map", "--resume", "--workers", "1", "--out", str(cut)]) == 0     # the hint, word for word
    a, b = xr.open_zarr(whole).load(), xr.open_zarr(cut).load()
    assert set(a.variables) == set(b.variables)
    for name in ("speed_rpm", "backlash_um", "mesh_force_max", "kv", "dte_pp", "dte_rms"):
        assert name in b.variables, name
    for name in a.variables:
        assert a[name].equals(b[name]), name
    for key in ("gear", "scales", "physical_axes", "gear_file", "params", "omega_grid", "b_grid"):
        assert a.attrs[key] == b.attrs[key], key
    figures = sorted(p.name for p in (root / "fc").iterdir())
    assert figures == sorted(p.name for p in (root / "fw").iterdir()) and "mesh_force_max.png" in figures
    capsys.readouterr()
    for store in (whole, cut):
        assert main(["summary", str(store)]) == 0
    first, second = capsys.readouterr().out.split("geardyn summary")[1:]
    assert "rpm" in second and first.replace(str(whole), str(cut)) == second


def test_resume_with_another_pair_is_refused(cut_and_whole, tmp_path, capsys):
    _, _, cut, _ = cut_and_whole
    other = tmp_path / "other.toml"
    other.write_text(Path(PAIR).read_text().replace('mass = "10 kg"', 'mass = "11 kg"'))
    assert main(["map", "--resume", "--gear", str(other), "--out", str(cut), "--no-plot"]) == 2
    err = _error(capsys)
    assert f"--gear {other}: not the pair {str(cut)!r} was begun with" in err and "pinion.mass" in err
    assert main(["map", "--resume", "--gear", PAIR, "--out", str(cut), "--no-plot", "--workers", "1"]) == 0


def test_a_store_records_its_pair_from_the_start_and_gives_it_back_to_the_bit(tmp_path):
    from geardyn.cli.mapaxes import recorded_pair
    from geardyn.physical.gearfile import read_pair

    pair = read_pair(PAIR)
    store = tmp_path / "m.zarr"
    assert main([*GEAR, "--speed-rpm", "2400:2500:2", "--backlash", "5um", "--out", str(store), "--no-plot"]) == 0
    back, file = recorded_pair(store)
    assert file == PAIR and back.as_dict() == pair.as_dict() and back.scales() == pair.scales()
    assert recorded_pair(tmp_path / "none.zarr") == (None, None)


# -- 6: geardyn summary: grid values as the grid's, the mesh mode named as convert names it --------
def _speed_map(speeds):
    n = len(speeds)
    impact = np.zeros((1, 1, n), int)
    impact[0, 0, n // 2:] = 1
    return xr.Dataset({"impact": (("sweep", "b", "omega"), impact),
                       "dlc": (("sweep", "b", "omega"), np.linspace(1, 2, n)[None, None]),
                       "done": (("sweep", "b"), np.ones((1, 1), bool))},
                      coords={"sweep": ["up"], "b": [0.1], "omega": np.linspace(1, 2, n),
                              "speed_rpm": ("omega", speeds), "backlash_um": ("b", [4.0])},
                      attrs={"physical_axes": json.dumps({"omega": ["speed_rpm", "rpm"],
                                                          "b": ["backlash_um", "um"]})})


def test_summary_prints_the_grid_values():
    from geardyn.physical.summary import summary_text

    # the trial's grid as stored (Omega times the rpm per Omega): 12074.999... for 12075
    speeds = np.linspace(6000, 15000, 41) - 1e-9
    text = summary_text(_speed_map(speeds), "s.zarr")
    starts = [f"{v:g}" for v in np.linspace(6000, 15000, 41)]
    assert "speed 6000 .. 15000 rpm (41 points)" in text
    assert f"separate (single-sided impact): {starts[20]} .. 15000 rpm" in text          # 10500
    assert "12070" not in text and "10270" not in text
    # a fine grid keeps its neighbours apart
    fine = summary_text(_speed_map(np.linspace(3000, 3000.5, 11)), "s.zarr")
    assert "speed 3000 .. 3000.5 rpm" in fine and "(single-sided impact): 3000.25 .. 3000.5 rpm" in fine


def test_summary_names_the_rigid_bearing_mesh_mode_and_the_pairs_own(cut_and_whole, capsys):
    from geardyn.physical.derived import derived
    from geardyn.physical.gearfile import read_pair

    _, whole, _, _ = cut_and_whole
    capsys.readouterr()
    assert main(["summary", str(whole)]) == 0
    out = capsys.readouterr().out
    d = derived(read_pair(PAIR))
    modes = d["contact_modes"]
    k = modes["mesh_mode"] - 1
    assert "resonance (Omega = 1)" not in out
    assert (f"Omega = 1 at {d['omega_1_speed_rpm']:.1f} rpm: sqrt(k_m / m_e) / 2 pi = "
            f"{d['natural_frequency_rigid_bearings_hz']:.1f} Hz, the mesh mode with rigid bearings") in out
    assert (f"the pair's mesh mode on its bearings: {modes['frequency_hz'][k]:.5g} Hz (Omega "
            f"{modes['omega'][k]:.4g}, mode {k + 1} of {len(modes['omega'])} in contact), met by the mesh "
            f"frequency at {modes['speed_rpm'][k]:.5g} rpm") in out


def test_summary_gives_the_whole_run_where_the_worst_dlc_is_taken_at_every_backlash():
    """A motion without impact does not depend on the backlash: its worst DLC is taken at every
    backlash of its speed, and the summary says so instead of naming one backlash picked by rounding."""
    from geardyn.physical.summary import summary_text

    b = np.linspace(0.0, 0.5, 5)
    dlc = np.tile(np.array([1.0, 1.5, 1.7, 1.2]), (5, 1))
    dlc[3, 2] = 1.7 * (1 - 1e-13)                    # the rounding that used to pick a backlash
    dlc[:, 3] = [1.1, 1.9, 1.2, 1.3, 1.0]            # impacts: one backlash is the worst
    impact = np.zeros((1, 5, 4), int)
    impact[0, :, 3] = 1
    ds = xr.Dataset({"impact": (("sweep", "b", "omega"), impact),
                     "dlc": (("sweep", "b", "omega"), dlc[None]),
                     "done": (("sweep", "b"), np.ones((1, 5), bool))},
                    coords={"sweep": ["up"], "b": b, "omega": np.linspace(1, 2, 4),
                            "speed_rpm": ("omega", np.linspace(3000, 6000, 4)),
                            "backlash_um": ("b", b * 10)},
                    attrs={"physical_axes": json.dumps({"omega": ["speed_rpm", "rpm"],
                                                        "b": ["backlash_um", "um"]})})
    text = summary_text(ds, "s.zarr")
    assert "worst DLC 1.7 at 5000 rpm, 0 .. 5 um)" in text
    assert "worst DLC 1.9 at 6000 rpm, 1.25 um)" in text
