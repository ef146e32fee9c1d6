"""Issue 16, "nothing silent, nothing lost": each case through the command line.

Every case here gave a wrong answer with exit 0, or wrote or replaced something the user did
not name; each is now refused in one line (exit 2) or done as the user asked.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from geardyn.cli import main

TINY = ["--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--workers", "1"]
PAIR = str(Path(__file__).resolve().parent.parent / "examples" / "pair.toml")


def _error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("store") / "m.zarr"
    assert main(["map", *TINY, "--out", str(path), "--no-plot"]) == 0
    return path


# -- 4: curves needs two ranges ---------------------------------------------------------
@pytest.mark.parametrize("argv", [["--omega", "1.5", "--b", "0:0.5"], ["--b", "0.2"],
                                  ["--fm", "0.1:0.3"]])
def test_curves_refuses_a_scalar_axis(argv, capsys):
    assert main(["curves", *argv]) == 2
    assert "geardyn diagram is the one-parameter tool" in _error(capsys)


# -- 6 and 7: --resume ------------------------------------------------------------------
def test_resume_draws_where_and_as_the_store_was_begun(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    out, figs = tmp_path / "zoom.zarr", tmp_path / "out"
    assert main(["map", *TINY, "--out", str(out), "--figures", str(figs), "--format", "pdf"]) == 0
    first = sorted(p.name for p in figs.iterdir())
    assert first and all(name.endswith(".pdf") for name in first)
    for p in figs.iterdir():
        p.unlink()
    capsys.readouterr()
    assert main(["map", "--resume", "--out", str(out), "--workers", "1"]) == 0
    assert sorted(p.name for p in figs.iterdir()) == first      # the store's folder and format
    assert not (tmp_path / "figures").exists()                    # never the default folder
    assert f"figures written to {figs}/" in capsys.readouterr().out
    # told otherwise, it draws there
    assert main(["map", "--resume", "--out", str(out), "--workers", "1", "--figures", "other",
                 "--format", "svg"]) == 0
    assert sorted(p.suffix for p in (tmp_path / "other").iterdir()) == [".svg"] * len(first)
    # geardyn plot draws where and as the store was begun too (--resume above did not change that)
    for p in figs.iterdir():
        p.unlink()
    capsys.readouterr()
    assert main(["plot", str(out)]) == 0
    assert sorted(p.name for p in figs.iterdir()) == first and not (tmp_path / "figures").exists()
    assert f"figures written to {figs}/" in capsys.readouterr().out
    # ... unless told otherwise, each option on its own
    assert main(["plot", str(out), "--format", "png"]) == 0
    assert sorted(p.name for p in figs.iterdir() if p.suffix == ".png") == [n[:-4] + ".png" for n in first]
    assert main(["plot", str(out), "--figures", "third"]) == 0
    assert sorted(p.name for p in (tmp_path / "third").iterdir()) == first


def test_resume_of_a_store_begun_without_figures_draws_none(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "m.zarr"
    assert main(["map", *TINY, "--out", str(out), "--no-plot"]) == 0
    assert main(["map", "--resume", "--out", str(out), "--workers", "1"]) == 0
    assert "no figures: " in capsys.readouterr().out and not (tmp_path / "figures").exists()
    # asked for figures, such a store draws them into figures/ as PNG
    assert main(["plot", str(out)]) == 0
    assert {p.suffix for p in (tmp_path / "figures").iterdir()} == {".png"}


def test_resume_of_a_missing_store_is_refused(tmp_path, capsys):
    typo = tmp_path / "mpa.zarr"
    assert main(["map", "--resume", "--out", str(typo), "--figures", str(tmp_path / "f")]) == 2
    assert f"no map store at {str(typo)!r}; leave out --resume to start one" in _error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_resume_or_start_starts_then_resumes(tmp_path, capsys):
    out = tmp_path / "m.zarr"
    argv = ["map", *TINY, "--out", str(out), "--no-plot", "--resume-or-start"]
    assert main(argv) == 0 and out.is_dir()
    first = capsys.readouterr().out
    assert main(argv) == 0                                    # the second time it resumes
    assert capsys.readouterr().out == first
    assert main([*argv[:-1], "--b", "0.1:0.3:2", "--resume-or-start"]) == 2   # and refuses to mix
    assert "was computed with other settings" in _error(capsys)
    assert main([*argv, "--overwrite"]) == 2
    assert "exclude each other" in _error(capsys)


# -- 8: export --overwrite replaces only a NetCDF file geardyn wrote ------------------------
def test_export_overwrite_replaces_only_geardyns_netcdf(store, tmp_path, capsys):
    import xarray as xr

    foreign = tmp_path / "theirs.nc"
    xr.Dataset({"t": ("x", np.arange(3.0))}, attrs={"title": "someone's data"}).to_netcdf(
        foreign, engine="h5netcdf")
    before = foreign.read_bytes()
    assert main(["export", str(store), str(foreign), "--overwrite"]) == 2
    assert "was not written by geardyn; nothing was changed" in _error(capsys)
    assert foreign.read_bytes() == before
    ours = tmp_path / "ours.nc"
    assert main(["export", str(store), str(ours)]) == 0
    assert main(["export", str(store), str(ours), "--overwrite"]) == 0     # ours: replaced
    text = tmp_path / "notes.nc"
    text.write_text("not even NetCDF")
    assert main(["export", str(store), str(text), "--overwrite"]) == 2
    assert text.read_text() == "not even NetCDF"


def test_overwrite_of_a_basins_zarr_replaces_only_geardyns(tmp_path, capsys):
    theirs = tmp_path / "theirs.zarr"
    theirs.mkdir()
    (theirs / "thesis.tex").write_text("years of work")
    assert main(["basins", "--out", str(theirs), "--overwrite", "--plot", str(tmp_path / "b.png")]) == 2
    assert "was not written by geardyn" in _error(capsys)
    assert (theirs / "thesis.tex").read_text() == "years of work"


# -- 10: a missing parent directory is refused, for every output ---------------------------
MISSING = [
    ["map", *TINY, "--out", "{m}/m.zarr", "--no-plot"],
    ["map", *TINY, "--out", "{t}/m.zarr", "--figures", "{m}/figs"],
    ["point", "--plot", "{m}/p.png"],
    ["diagram", "--omega", "1.4:1.5", "--plot", "{m}/d.png"],
    ["diagram", "--omega", "1.4:1.5", "--plot", "{t}/d.png", "--out", "{m}/d.nc"],
    ["curves", "--out", "{m}/c.nc"],
    ["curves", "--plot", "{m}/c.png"],
    ["basins", "--out", "{m}/b.nc", "--plot", "{t}/b.png"],
    ["basins", "--out", "{t}/b.nc", "--plot", "{m}/b.png"],
    ["export", "{store}", "{m}/m.nc"],
    ["plot", "{store}", "--figures", "{m}/figs"],
]


@pytest.mark.parametrize("argv", MISSING, ids=[" ".join(a[:1] + a[-3:]) for a in MISSING])
def test_a_missing_parent_directory_is_refused_everywhere(argv, store, tmp_path, capsys):
    missing = tmp_path / "no" / "such"
    args = [a.format(m=missing, t=tmp_path, store=store) for a in argv]
    assert main(args) == 2
    err = _error(capsys)
    assert f"no directory {str(missing)!r}" in err and "create it first" in err, err
    assert not (tmp_path / "no").exists()
    assert [p.name for p in tmp_path.iterdir()] == []


def test_the_default_outputs_work_in_a_fresh_directory(tmp_path, monkeypatch, capsys):
    """`results/`, where the defaults write, is the one folder geardyn makes; a typed one is not."""
    monkeypatch.chdir(tmp_path)
    assert main(["basins", "--b", "0.2", "--omega", "1.36", "--grid", "3x3", "--plot", "b.png"]) == 0
    assert (tmp_path / "results" / "basins.nc").is_file()
    capsys.readouterr()
    assert main(["basins", "--grid", "3x3", "--out", "other/b.nc", "--plot", "c.png"]) == 2
    assert "no directory 'other'" in _error(capsys)
    assert not (tmp_path / "other").exists()


# -- 1: a physical axis or option needs its unit, and what a gear pair can be ---------------
def _gear_map(tmp_path, *axes):
    return ["map", "--gear", PAIR, *axes, "--out", str(tmp_path / "p.zarr"), "--workers", "1", "--no-plot"]


@pytest.mark.parametrize("axes, fragment", [
    (["--speed-rpm", "2400:6000:5", "--backlash", "0:10:2"], "--backlash: '0:10:2' has no unit"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "0:10mm:2"],
     "--backlash = '10mm': outside the plausible range 0 .. 2e+03 um of a gear pair's half backlash"),
    (["--speed-rpm", "2400:6000:5", "--backlash", "10"], "--backlash: '10' has no unit"),
    (["--speed-rpm", "2400:6000:5", "--y", "torque=100:600:3"], "--y torque: '100:600:3' has no unit"),
    (["--speed-rpm", "2400:6000:5", "--y", "torque=100:600MNm:3"], "outside the plausible range"),
    (["--speed-rpm", "2400:60000:5", "--backlash", "0:10um:2"], "60000 rpm gives Omega = 20.06"),
    (["--x", "speed_rpm=0.1:6000:5", "--backlash", "0:10um:2"],
     "--x speed_rpm = '0.1 rpm': outside the plausible range 1 .. 1e+05 rpm"),
])
def test_physical_axes_are_refused_without_unit_or_outside_a_gear_pair(axes, fragment, tmp_path, capsys):
    assert main(_gear_map(tmp_path, *axes)) == 2
    assert fragment in _error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_a_one_value_physical_axis_makes_a_one_line_map(tmp_path):
    from geardyn.store.mapstore import load_map

    assert main(_gear_map(tmp_path, "--speed-rpm", "3000:4000:3", "--backlash", "10um")) == 0
    ds = load_map(tmp_path / "p.zarr")
    assert ds.sizes["b"] == 1 and ds["backlash_um"].values.tolist() == pytest.approx([10.0], rel=1e-12)
    assert ds["b"].values[0] == pytest.approx(10 / 35, rel=1e-12)     # b = b_h / L, L = 35 um


def test_total_backlash_axis_is_halved(tmp_path):
    from geardyn.store.mapstore import load_map

    assert main(_gear_map(tmp_path, "--speed-rpm", "3000:4000:3", "--y", "total_backlash=0:20um:2")) == 0
    ds = load_map(tmp_path / "p.zarr")
    np.testing.assert_allclose(ds["backlash_um"].values, [0.0, 10.0], rtol=1e-12)
    assert ds["backlash_um"].attrs["long_name"] == "half backlash along the line of action"


# -- 2: the file's values against the same plausibility table -------------------------------
def _pair_file(tmp_path, table, key, value):
    text = Path(PAIR).read_text()
    lines, section, done = [], None, False
    for line in text.splitlines():
        if line.startswith("["):
            if section == table and not done:
                lines.append(f"{key} = {value}")
                done = True
            section = line.strip("[] ")
        elif section == table and line.split("=")[0].strip() == key:
            line, done = f"{key} = {value}", True
        lines.append(line)
    if not done:
        lines.append(f"{key} = {value}")
    path = tmp_path / "pair.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("table, key, value, fragment", [
    ("mesh", "module", "2", "mesh.module = 2 (2000 mm): outside the plausible range 0.2 .. 50 mm"),
    ("mesh", "face_width", "40", "mesh.face_width = 40 (40000 mm): outside the plausible range"),
    ("mesh", "backlash", '"10 mm"', "mesh.backlash = '10 mm': outside the plausible range 0 .. 2e+03 um"),
    ("mesh", "stiffness", '"1e9 N/mm"', "mesh.stiffness = '1e9 N/mm': outside the plausible range"),
    ("pinion", "base_radius", "56", "pinion.base_radius = 56 (56000 mm)"),
    ("pinion", "tip_diameter", "45.6", "pinion.tip_diameter = 45.6 (45600 mm): outside the plausible range "
                                       "1 .. 1.2e+04 mm of a gear pair's tip diameter (a plain number is in "
                                       "SI units, m)"),
    ("gear", "tip_diameter", '"80 um"', "gear.tip_diameter = '80 um': outside the plausible range 1 .. 1.2e+04 mm"),
    ("gear", "web_thickness", "20", "gear.web_thickness = 20 (20000 mm): outside the plausible range "
                                    "0.1 .. 2e+03 mm of a gear pair's web thickness"),
    ("gear", "rim_thickness", '"6 um"', "gear.rim_thickness = '6 um': outside the plausible range "
                                        "0.1 .. 1e+03 mm of a gear pair's rim thickness"),
    ("pinion", "mass", '"1000 t"', "pinion.mass = '1000 t'"),
    ("gear", "inertia", '"0.13 g mm^2"', "gear.inertia = '0.13 g mm^2'"),
    ("gear", "bearing_stiffness", '"2e9 N/mm"', "gear.bearing_stiffness = '2e9 N/mm'"),
    ("load", "torque", '"400 MN m"', "load.torque = '400 MN m'"),
    ("load", "speed", '"0.2 rpm"', "load.speed = '0.2 rpm'"),
])
def test_implausible_file_values_are_refused_naming_key_value_and_range(table, key, value, fragment,
                                                                       tmp_path, capsys):
    path = _pair_file(tmp_path, table, key, value)
    assert main(["convert", "--gear", str(path)]) == 2
    err = _error(capsys)
    assert fragment in err and "plausible range" in err, err


def test_total_and_circumferential_backlash_keys_convert_to_the_half_backlash(tmp_path, capsys):
    import math

    bs = {}
    for key, value in (("backlash", '"10 um"'), ("total_backlash", '"20 um"'),
                       ("circumferential_backlash", '"20 um"')):
        text = Path(PAIR).read_text().replace('backlash = "10 um"', f"{key} = {value}")
        (tmp_path / "p.toml").write_text(text)
        assert main(["convert", "--gear", str(tmp_path / "p.toml"), "--json"]) == 0
        bs[key] = json.loads(capsys.readouterr().out)["params"]["b"]
    assert bs["backlash"] == pytest.approx(10 / 35, rel=1e-14)
    assert bs["total_backlash"] == pytest.approx(bs["backlash"], rel=1e-14)
    # j_t on the reference circle: along the line of action j_t cos(alpha), half of it b_h
    assert bs["circumferential_backlash"] == pytest.approx(10 * math.cos(math.radians(20)) / 35, rel=1e-14)
    text = Path(PAIR).read_text().replace('backlash = "10 um"', 'backlash = "10 um"\ntotal_backlash = "20 um"')
    (tmp_path / "p.toml").write_text(text)
    assert main(["convert", "--gear", str(tmp_path / "p.toml")]) == 2
    assert "give one of backlash, total_backlash" in _error(capsys)


# -- 3: --gear needs a speed ----------------------------------------------------------------
@pytest.mark.parametrize("argv", [["point", "--gear", PAIR], ["diagram", "--gear", PAIR, "--b", "0:0.5"],
                                  ["map", "--gear", PAIR, "--backlash", "0:10um:2", "--no-plot"]])
def test_gear_without_a_speed_is_refused(argv, tmp_path, capsys):
    assert main([*argv, *(["--out", str(tmp_path / "m.zarr")] if argv[0] == "map" else [])]) == 2
    assert "no speed; give --speed-rpm" in _error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_the_speed_of_the_file_is_the_speed(tmp_path, capsys):
    text = Path(PAIR).read_text().replace('torque = "400 N m"', 'torque = "400 N m"\nspeed = "3439 rpm"')
    (tmp_path / "p.toml").write_text(text)
    assert main(["point", "--gear", str(tmp_path / "p.toml"), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["physical"]["speed_rpm"] == pytest.approx(3439.0, rel=1e-12)


# -- 15: words and numbers ------------------------------------------------------------------
def test_point_names_one_minus_dc1_the_contact_duty(capsys):
    assert main(["point", "--b", "0.1", "--omega", "1.5275", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert "contact_ratio" not in rec and rec["contact_fraction"] == pytest.approx(1 - rec["dc1"], abs=1e-15)
    assert main(["point", "--b", "0.1", "--omega", "1.5275"]) == 0
    out = capsys.readouterr().out
    assert "contact ratio" not in out and f"contact duty 1 - DC1 = {rec['contact_fraction']:.6f}" in out


def test_summary_writes_every_number_in_one_format():
    import xarray as xr

    from geardyn.physical.summary import summary_text
    ds = xr.Dataset({"impact": (("sweep", "b", "omega"), np.array([[[0, 1, 1], [0, 2, 1]]])),
                     "dlc": (("sweep", "b", "omega"), np.array([[[1.1, 2.5, 2.2], [1.1, 3.25, 2.0]]])),
                     "done": (("sweep", "b"), np.ones((1, 2), bool))},
                    coords={"sweep": ["up"], "b": [0.0, 0.1], "omega": [1.0, 1.5, 2.0],
                            "speed_rpm": ("omega", [1000.0, 10500.0, 20000.0]),
                            "backlash_um": ("b", [0.0, 17.5])},
                    attrs={"physical_axes": json.dumps({"omega": ["speed_rpm", "rpm"],
                                                        "b": ["backlash_um", "um"]})})
    text = summary_text(ds, "s.zarr")
    assert text.splitlines()[0] == ("geardyn summary   s.zarr: speed 1000 .. 20000 rpm (3 points) x "
                                    "half backlash 0 .. 17.5 um (2 points)")
    assert "e+" not in text and "," not in text.replace(", ", "").replace(",\n", ""), text


def test_backlash_is_named_the_half_backlash_where_it_is_typed(capsys):
    from geardyn.cli.main import build_parser

    with pytest.raises(SystemExit):
        build_parser().parse_args(["map", "--help"])
    assert "half backlash along the line of action" in capsys.readouterr().out


# -- 17: the README says what the commands print today --------------------------------------
README = Path(__file__).resolve().parent.parent / "README.md"


def test_the_curves_file_of_geardyn_curves_is_the_one_explore_draws(store, tmp_path, capsys):
    from geardyn.explore.store import curve_paths, grid, load_curves
    from geardyn.store.mapstore import load_map

    path = tmp_path / "c.nc"
    assert main(["curves", "--omega", "1.45:1.6", "--b", "0.05:0.15", "--max-period", "1", "--seeds", "1",
                 "--workers", "1", "--out", str(path)]) == 0
    ds = load_map(store)
    paths = curve_paths(load_curves(path, ds), grid(ds))
    assert {p["type"] for p in paths} == {"PD", "grazing"}
    text = (README.parent / "docs" / "howto" / "explore.md").read_text()   # the README's explore section moved here
    assert "does not exist yet" not in text and "geardyn curves --out FILE.nc` writes" in text


def test_the_start_page_python_example_prints_its_numbers():
    import re

    from geardyn import GearParams, find_attractor, shoot
    # the README's former Python example is the start page's now (docs/start.md)
    block = (README.parent / "docs" / "start.md").read_text().split("```python")[1].split("```")[0]
    mu = float(re.search(r"multipliers\s+# (-?\d\.\d+),", block).group(1))
    label, lyap, dc1 = re.search(r"# \('(\S+)', (\d\.\d+), (\d\.\d+)\)", block).groups()
    p = GearParams(b=0.1, omega=1.5275)
    orbit = shoot(p, [-0.073, -0.070, 0.073, 0.070, 0.493, -0.268], period=1)
    assert orbit.floquet.multipliers[0].real == pytest.approx(mu, abs=0.5 * 10 ** -len(str(mu).split(".")[1]))
    att = find_attractor(p.replace(b=0.2, omega=1.4))
    assert att.label == label
    assert att.lyapunov == pytest.approx(float(lyap), abs=0.5 * 10 ** -len(lyap.split(".")[1]))
    assert att.metrics.dc1 == pytest.approx(float(dc1), abs=0.5 * 10 ** -len(dc1.split(".")[1]))
