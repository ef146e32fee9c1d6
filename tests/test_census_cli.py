"""geardyn point --all, geardyn basins and census maps from the command line."""

import json

import pytest

from geardyn.cli import main


def test_point_all_json_lists_every_attractor_with_its_basin_fraction(capsys):
    assert main(["point", "--all", "--samples", "4", "--b", "0.1", "--omega", "1.0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["label"] == "0/1" and out["samples"] == 4 and out["failed"] == 0
    (att,) = out["attractors"]
    assert att["label"] == "0/1" and att["basin_fraction"] == 1.0 and att["hits"] == 4
    assert att["state"] == out["state"] and len(att["section_points"]) == 1


@pytest.mark.parametrize("argv, fragment", [
    (["--all", "--samples", "0"], "--samples must be >= 1, got 0"),
    (["--all", "--period", "2"], "--all finds every attractor"),
])
def test_point_all_mistakes_are_one_line(capsys, argv, fragment):
    assert main(["point", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and fragment in err and err.count("\n") == 1


def test_basins_writes_the_dataset_and_the_figure(tmp_path, capsys):
    import xarray as xr
    out, fig = tmp_path / "b.nc", tmp_path / "b.png"
    assert main(["basins", "--b", "0.1", "--omega", "1.0", "--grid", "4x3", "--samples", "4",
                 "--workers", "1", "--out", str(out), "--plot", str(fig)]) == 0
    assert "0/1 100.0%" in capsys.readouterr().out and fig.stat().st_size > 0
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds["basin"].dims == ("x6", "x5") and ds["basin"].shape == (3, 4)
    assert (ds["basin"].values == 0).all() and list(ds["att_label"].values) == ["0/1"]


@pytest.mark.parametrize("argv, fragment", [
    (["--plane", "x5,y"], "--plane"), (["--out", "b.txt"], "--out: use a .nc or .zarr"),
    (["--grid", "ax3"], "--grid"), (["--samples", "0"], "--samples")])
def test_basins_mistakes_are_one_line(capsys, argv, fragment):
    assert main(["basins", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and fragment in err and err.count("\n") == 1
