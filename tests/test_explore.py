"""``geardyn explore`` without a browser: stored states, the orbit at a pixel, the page's pieces."""

import json
import shlex
import socket

import numpy as np
import pytest
import xarray as xr

from geardyn.cli import main
from geardyn.errors import GeardynError
from geardyn.explore import orbit as orb
from geardyn.models.params import GearParams
from geardyn.explore.store import categories, codes, curve_paths, load_curves, map_variables, stride, title
from geardyn.numerics.integrate import flow
from geardyn.batch.maps import compute_map
from geardyn.store.mapstore import load_map
from geardyn.status import Status

SMALL = dict(omega=(1.30, 1.60, 13), b=(0.05, 0.15, 3))


def small_store(tmp_path_factory):
    """A 13 x 3 map store with P1, P2, P4 and chaotic pixels, made once per test session."""
    path = tmp_path_factory.getbasetemp() / "explore-small.zarr"
    if not path.exists():
        compute_map(**SMALL, workers=1, store=path, progress=False)
    return path


@pytest.fixture(scope="module")
def small_path(tmp_path_factory):
    return small_store(tmp_path_factory)


@pytest.fixture(scope="module")
def small(small_path):
    return load_map(small_path)


def _pixels(ds):
    up = ds.sel(sweep="up")
    for b in up["b"].values:
        for w in up["omega"].values:
            yield orb.pixel(ds, "up", b, w)


def test_the_small_store_has_the_cases_the_page_tests_use(small):
    labels = set(small["label"].values.ravel())
    assert {"0/1", "1/1", "2/2", "2/4"} <= labels and any(s.endswith("/CH") for s in labels)
    assert (small["status"].values == Status.OK.code).all()


def test_stored_states_reproduce_the_stored_attractors(small):
    checked = {"periodic": 0, "other": 0}
    for px in _pixels(small):
        n = int(px.stored["period"])
        o = orb.orbit_at(px)
        assert o.ok, (px.where, o.message)
        assert o.attractor.label == px.stored["label"], px.where
        if n:
            # the stored state is the section point itself: P^n(x) = x, and the
            # shot from it is that point again with the same period
            x = px.state
            assert np.max(np.abs(flow(px.params, x, n).end - x)) < 1e-8, px.where
            assert o.attractor.period == n
            assert np.max(np.abs(o.attractor.state - x)) < 1e-8
            checked["periodic"] += 1
        else:
            assert o.attractor.kind == px.stored["motion"]
            checked["other"] += 1
    assert checked["periodic"] >= 30 and checked["other"] >= 1


def test_the_command_line_reproduces_the_pixel(small, capsys):
    for b, omega in ((0.1, 1.4), (0.15, 1.45)):          # a P2 and the chaotic pixel
        px = orb.pixel(small, "up", b, omega)
        o = orb.orbit_at(px)
        words = shlex.split(o.command())
        assert words[:2] == ["geardyn", "point"]
        assert main(words[1:] + ["--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["label"] == px.stored["label"] == o.attractor.label
        # the numbers as a reader types them (1.4, not 1.4000000000000001), the point to 1e-12
        assert out["params"]["b"] == pytest.approx(px.params.b, rel=1e-12, abs=0)
        assert out["params"]["omega"] == pytest.approx(px.params.omega, rel=1e-12, abs=0)
        assert "000000000" not in o.command().split("--guess")[0], o.command()


def test_non_default_parameters_go_into_the_command():
    px = orb.Pixel("up", {"b": 0.1, "omega": 1.4}, GearParams(b=0.1, omega=1.4, fm=0.25,
                                                                   alpha=(0.2, 0.05), phi=(0.0, 0.3)),
                   orb.MapOptions(max_period=16), {"state": np.full(6, 0.5)})
    cmd = orb.point_command(px, None)
    assert "--fm=0.25" in cmd and "--alpha=0.2,0.05" in cmd and "--phi=0,0.3" in cmd
    assert "--z11" not in cmd and "--max-period=16" in cmd and "--guess=0.5,0.5,0.5,0.5,0.5,0.5" in cmd


def test_the_csv_is_the_shown_orbit(small):
    px = orb.pixel(small, "up", 0.1, 1.4)
    o = orb.orbit_at(px)
    lines = o.csv().splitlines()
    assert lines[0] == "# " + o.command() and lines[1] == "tau,x1,x2,x3,x4,x5,x6"
    data = np.loadtxt(lines[2:], delimiter=",")
    assert data.shape == (2 * orb.SAMPLES_PER_PERIOD + 1, 7)
    assert data[0, 0] == 0.0 and data[-1, 0] == pytest.approx(2 * px.params.period, rel=1e-15)
    np.testing.assert_allclose(data[0, 1:], px.state, atol=1e-8)      # starts at the section point
    np.testing.assert_allclose(data[-1, 1:], px.state, atol=1e-8)     # and returns to it (period 2)


def test_a_failed_pixel_is_a_message_not_an_exception(small):
    ds = small.copy(deep=True)
    ds["state"][0, 1, 5, :] = np.nan
    ds["status"][0, 1, 5] = Status.FAILED.code
    ds["message"][0, 1, 5] = "failed: integration failed: the state became NaN or infinite"
    px = orb.pixel(ds, "up", float(ds["b"][1]), float(ds["omega"][5]))
    o = orb.orbit_at(px)
    assert not o.ok and "the state became NaN or infinite" in o.message
    assert ("status", "failed: integration failed: the state became NaN or infinite") in o.rows()


def test_a_store_without_states_searches_from_the_equilibrium(small):
    px = orb.pixel(small.drop_vars("state"), "up", 0.1, 1.3)
    o = orb.orbit_at(px)
    assert o.ok and o.attractor.label == "0/1" and "keeps no states" in o.message


def test_the_diagram_along_a_line_starts_from_the_stored_attractor(small):
    px = orb.pixel(small, "up", 0.1, 1.4)
    seen = []
    d = orb.line_diagram(small, px, progress=lambda text, f: seen.append(f))
    assert d.parameter == "omega" and (d.lo, d.hi) == (1.3, 1.6)
    assert d.branches[0].period == int(small["period"].sel(sweep="up", b=0.1, omega=1.3))
    assert any(bf.type == "PD" for bf in d.bifurcations)
    assert seen and all(-1e-9 <= f <= 1 + 1e-9 for f in seen)


def test_labels_are_ordered_by_impact_then_period():
    cats = categories(np.array(["2/CH", "1/2", "", "0/1", "1/10", "1/4", "1/QP", "1/2"]))
    assert cats == ["0/1", "1/2", "1/4", "1/10", "1/QP", "2/CH", ""]
    np.testing.assert_array_equal(codes(np.array([["1/4", ""], ["0/1", "2/CH"]]), cats),
                                  [[2.0, 6.0], [0.0, 5.0]])


def test_big_grids_are_strided_to_the_pixel_budget():
    assert stride(201, 401) == 1
    s = stride(1001, 2001, max_pixels=250_000)
    assert (1001 // s) * (2001 // s) <= 250_000 < (1001 // (s - 1)) * (2001 // (s - 1))


def test_new_variables_and_units_appear_without_code_changes(small):
    ds = small.copy()
    ds["n_attractors"] = xr.ones_like(ds["impact"]).assign_attrs(long_name="number of attractors")
    ds["worst_dlc"] = (ds["dlc"] * 1.5).assign_attrs(long_name="worst-case DLC", units="1")
    ds["b"].attrs.update(long_name="half backlash", units="um")
    names = map_variables(ds)
    assert names[0] == "label" and {"n_attractors", "worst_dlc", "dc1"} <= set(names)
    assert not {"status", "message", "done", "state"} & set(names)
    assert title(ds, "worst_dlc") == "worst-case DLC" and title(ds, "b") == "half backlash [µm]"

    import holoviews as hv

    from geardyn.explore.page import Explorer
    page = Explorer(ds, "test")
    fig = hv.render(page.map_element("worst_dlc", "up"))
    assert fig.right[0].title == "worst-case DLC"
    assert fig.yaxis[0].axis_label == "half backlash [µm]"
    hover = [t for t in fig.tools if type(t).__name__ == "HoverTool"][0]
    # a compact tooltip: the point, the variable shown and the I/P label, not every variable
    assert [name for name, _ in hover.tooltips][2:] == ["worst_dlc", "label"]


def _curves(path, **drop):
    cv = xr.Dataset({"omega": (("curve", "point"), [[1.34, 1.35, 1.36], [1.52, 1.53, np.nan]]),
                     "b": (("curve", "point"), [[0.05, 0.10, 0.15], [0.06, 0.14, np.nan]]),
                     "type": (("curve",), ["PD", "grazing"]), "period": (("curve",), [1, 2])})
    cv.drop_vars(list(drop)).to_netcdf(path, engine="h5netcdf")
    return path


def test_curves_are_read_and_drawn(small, tmp_path):
    cv = load_curves(_curves(tmp_path / "c.nc"), small)
    paths = curve_paths(cv, orb.grid(small))
    assert [p["type"] for p in paths] == ["PD", "grazing"] and [len(p["x"]) for p in paths] == [3, 2]
    np.testing.assert_array_equal(paths[1]["y"], [0.06, 0.14])

    from geardyn.explore.page import Explorer
    drawn = Explorer(small, "test", cv)._curve_overlay()
    assert [c.label for c in drawn] == ["PD", "grazing"]
    np.testing.assert_array_equal(drawn[1].dimension_values("b"), [0.06, 0.14])
    with pytest.raises(GeardynError, match="type"):
        load_curves(_curves(tmp_path / "bad.nc", type=True), small)


def test_user_mistakes_are_one_line(small_path, tmp_path, capsys):
    store = str(small_path)
    assert main(["explore", str(tmp_path / "none.zarr"), "--no-browser"]) == 2
    assert main(["explore", store, "--curves", str(tmp_path / "none.nc"), "--no-browser"]) == 2
    assert main(["explore", store, "--curves", str(_curves(tmp_path / "b.nc", period=1)),
                 "--no-browser"]) == 2
    assert main(["explore", store, "--port", "70000", "--no-browser"]) == 2
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        assert main(["explore", store, "--port", str(busy.getsockname()[1]), "--no-browser"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 5 and all(line.startswith("geardyn: error: ") for line in lines)
    assert "none.zarr" in lines[0] and "none.nc" in lines[1] and "period" in lines[2]
    assert "70000" in lines[3] and "cannot listen" in lines[4]


def test_a_two_sweep_store_gets_a_sweep_selector(small):
    down = small.copy(deep=True).assign_coords(sweep=["down"])
    down["dc1"][:] = 0.75
    both = xr.concat([small, down], dim="sweep")

    from geardyn.explore.page import Explorer
    page = Explorer(both, "test")
    assert page.sweep.visible and page.sweep.options == ["up", "down"]
    assert not Explorer(small, "test").sweep.visible
    img = page.map_element("dc1", "down")
    np.testing.assert_array_equal(img.dimension_values("dc1"), 0.75)
    assert orb.pixel(both, "down", 0.1, 1.4).stored["dc1"] == 0.75
    assert orb.pixel(both, "up", 0.1, 1.4).stored["dc1"] == float(small["dc1"].sel(
        sweep="up", b=0.1, omega=1.4, method="nearest"))


def test_resuming_a_store_without_states_is_refused_in_one_line(small_path, tmp_path, capsys):
    import shutil
    old = tmp_path / "old.zarr"
    shutil.copytree(small_path, old)
    for part in ("state", "component"):        # as the stores before states were kept
        shutil.rmtree(old / part)
    (old / ".zmetadata").unlink()               # which had no consolidated metadata either
    import zarr
    zarr.open_group(old, mode="r+")["done"][0, 2] = False    # and one line left to compute
    args = ["map", "--omega", "1.3:1.6:13", "--b", "0.05:0.15:3", "--out", str(old), "--resume",
            "--workers", "1", "--no-plot"]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("geardyn: error: --resume:") and "state" in err[0]
    assert load_map(old)["done"].values.sum() == 2                # nothing lost


# --------------------------------------------------------------------------- issue 23

PAIR = str(__import__("pathlib").Path(__file__).parents[1] / "examples" / "pair.toml")


@pytest.fixture(scope="module")
def physical_store(tmp_path_factory):
    store = tmp_path_factory.mktemp("phys") / "pair.zarr"
    assert main(["map", "--gear", PAIR, "--speed-rpm", "3000:4500:2", "--backlash", "0:17.5um:2",
                 "--out", str(store), "--workers", "1", "--no-plot"]) == 0
    return store


def test_a_physical_pixel_says_rpm_and_micrometres_and_its_command_uses_the_gear_file(physical_store, capsys):
    from geardyn.explore.store import axis, units
    ds = load_map(physical_store)
    capsys.readouterr()
    u = units(ds)
    assert u.axes == {"omega": ("speed_rpm", "rpm"), "b": ("backlash_um", "µm")}
    assert axis(ds, "omega") == ("speed_rpm", "pinion speed [rpm]")
    assert axis(ds, "b") == ("backlash_um", "half backlash [µm]")
    s = json.loads(ds.attrs["scales"])
    assert u.um == s["length"] * 1e6 and u.ms == s["time"] * 1e3 and u.kn == s["force"] / 1e3
    px = orb.pixel(ds, "up", float(ds["b"][1]), float(ds["omega"][0]))
    assert px.where_words().startswith("3000 rpm, 17.5 µm (")
    o = orb.orbit_at(px)
    assert o.ok
    rows = dict(o.rows())
    assert rows["speed (rpm)"] == "3000" and rows["half backlash (µm)"] == "17.5"
    # the physical values are the dimensionless ones times the pair's scales
    force = float(rows["max mesh force"].split()[0])
    assert force == pytest.approx(o.attractor.metrics.dlc * px.params.fm * u.kn, rel=1e-3)
    cmd = o.command()
    words = shlex.split(cmd)
    # exactly --gear FILE --speed-rpm N --backlash X (in the units of the axes), then the orbit
    assert words[:8] == ["geardyn", "point", "--gear", PAIR, "--speed-rpm", "3000", "--backlash", "17.5um"], cmd
    assert words[8].startswith("--period=") and words[9].startswith("--guess=") and len(words) == 10, cmd
    assert main(words[1:] + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["label"] == o.attractor.label
    assert out["params"]["omega"] == pytest.approx(px.params.omega, rel=1e-12)
    assert out["params"]["b"] == pytest.approx(px.params.b, rel=1e-11)


def test_the_orbit_panels_of_a_physical_store_are_in_micrometres_kilonewtons_and_milliseconds(physical_store, small):
    """The force panel's curve peaks at the kernel's located peak force (DLC fm, in kN), its dashed line
    is the static force; the time axes are in ms, the displacement in µm. A dimensionless store's force
    is over fm, so its peak is the DLC."""
    from geardyn.explore.figures import OrbitFigures
    from geardyn.explore.store import units
    ds = load_map(physical_store)
    u = units(ds)
    px = orb.pixel(ds, "up", float(ds["b"][1]), float(ds["omega"][1]))
    o = orb.orbit_at(px)
    fig = OrbitFigures(u)
    fig.update(o)
    static = px.params.fm * u.kn
    peak, located = max(np.max(np.abs(y)) for y in fig.force.data["ys"]), o.attractor.metrics.dlc * static
    assert peak == pytest.approx(located, rel=5e-4) and peak <= located * (1 + 1e-12)   # samples: never above
    assert fig.static.location == pytest.approx(static, rel=1e-15) and fig.static.visible
    assert fig.f_force.yaxis[0].axis_label == "mesh force [kN]"
    assert fig.f_force.xaxis[0].axis_label == fig.f_history.xaxis[0].axis_label == "t [ms]"
    assert fig.f_history.yaxis[0].axis_label == "x5 [µm]"
    np.testing.assert_allclose(fig.force.data["xs"][0], o.t * u.ms, rtol=1e-15)
    np.testing.assert_allclose(fig.history.data["ys"][0], o.x[:, 4] * u.um, rtol=1e-15)
    assert dict(o.rows())["static mesh force"] == f"{static:.4g} kN"
    plain = orb.orbit_at(orb.pixel(small, "up", 0.1, 1.4))
    fig = OrbitFigures()
    fig.update(plain)
    assert fig.f_force.yaxis[0].axis_label == "mesh force / fm"
    assert max(np.max(np.abs(y)) for y in fig.force.data["ys"]) == pytest.approx(plain.attractor.metrics.dlc, rel=5e-4)
    fig.clear()
    assert not fig.static.visible and fig.force.data["xs"] == []


def test_without_its_gear_file_a_physical_pixel_gets_the_full_command(physical_store):
    import dataclasses
    px = orb.pixel(load_map(physical_store), "up", 0.0, 1.0)
    gone = dataclasses.replace(px, units=dataclasses.replace(px.units, gear_file="/nonexistent/pair.toml"))
    cmd = orb.point_command(gone, None)
    assert "--gear" not in cmd and "--z13=" in cmd and "--omega=" in cmd


def test_a_census_pixel_lists_what_the_store_keeps():
    px = orb.Pixel("up", {"b": 0.1, "omega": 1.35}, GearParams(b=0.1, omega=1.35), orb.MapOptions(census=4),
                   {"att_motion": np.array(["P1", "QP", ""]), "att_period": np.array([1, 0, 0]),
                    "att_impact": np.array([2, 1, -1]), "att_basin": np.array([0.75, 0.25, np.nan]),
                    "att_basin_se": np.array([0.2165, 0.2165, np.nan]), "att_dlc": np.array([2.5, 1.8, np.nan])})
    atts = orb.stored_attractors(px)
    assert [a.label for a in atts] == ["2/1", "1/QP"]
    assert atts[0].words() == "2/1: basin 75 ± 22 %, DLC 2.500"
    kv = dict(px.stored, att_kv=np.array([1.9, 1.2, np.nan]))
    assert orb.stored_attractors(orb.Pixel("up", px.where, px.params, px.options, kv))[1].kv == 1.2
    assert orb.stored_attractors(orb.Pixel("up", px.where, px.params, px.options, {})) == []


def test_a_physical_census_store_keeps_kv_per_attractor_as_point_computes_it(tmp_path, capsys):
    """att_kv of a --gear census map: each attractor's K_v, the one geardyn point --gear gives for
    that attractor (its command, from the attractor computed again at the pixel)."""
    store = tmp_path / "census.zarr"
    assert main(["map", "--gear", PAIR, "--speed-rpm", "3400:3600:2", "--backlash", "8.75um", "--census", "4",
                 "--out", str(store), "--workers", "1", "--no-plot"]) == 0
    ds = load_map(store)
    assert ds["att_kv"].dims == ds["att_dlc"].dims and ds["att_kv"].attrs["units"] == "1"
    assert "K_v" in ds["att_kv"].attrs["long_name"]
    # no attractor, no K_v; every attractor, its K_v
    np.testing.assert_array_equal(np.isfinite(ds["att_kv"].values), ds["att_motion"].values != "")
    capsys.readouterr()
    checked = 0
    for omega in ds["omega"].values:
        px = orb.pixel(ds, "up", float(ds["b"][0]), float(omega))
        stored = {a.label: a for a in orb.stored_attractors(px)}
        assert stored and all(a.kv is not None and a.force_kn is not None for a in stored.values())
        for o in orb.census_orbits(px):
            if o.attractor.label not in stored:
                continue
            assert main(shlex.split(o.command())[1:] + ["--json"]) == 0
            phys = json.loads(capsys.readouterr().out)["physical"]
            a = stored[o.attractor.label]
            assert a.kv == pytest.approx(phys["kv"], rel=1e-6)
            assert a.force_kn == pytest.approx(phys["max_mesh_force_n"] / 1e3, rel=1e-6)
            checked += 1
    assert checked >= 2


def test_the_census_of_a_pixel_finds_its_attractors_again(small):
    # b = 0.05, Omega = 1.35: 1/1 and 2/1 coexist (the census map of these settings says so)
    px = orb.pixel(small, "up", 0.05, 1.35)
    px = orb.Pixel(px.sweep, px.where, px.params, orb.MapOptions(census=4), px.stored)
    found = orb.census_orbits(px)
    assert all(o.ok for o in found)
    assert {o.attractor.label for o in found} == {"1/1", "2/1"}
    for o in found:      # each drawn from its own section point: the orbit closes
        n = o.attractor.period
        assert np.max(np.abs(flow(px.params, o.attractor.state, n).end - o.attractor.state)) < 1e-8


def test_the_page_takes_its_colours_from_the_palette_and_shows_new_physical_variables(small):
    import holoviews as hv

    from geardyn.explore.page import Explorer, map_palette
    from geardyn.plots.palette import IMPACT_COLOURS, label_colour
    cats = categories(small["label"].values)
    assert map_palette(small, "label", cats) == [label_colour(c) for c in cats]
    ds = small.copy()
    ds["kv"] = xr.DataArray(ds["dlc"].values * 0.8, dims=ds["dlc"].dims, attrs={"units": "1"})
    ds["mesh_force_max"] = xr.DataArray(ds["dlc"].values * 1e4, dims=ds["dlc"].dims, attrs={"units": "N"})
    page = Explorer(ds, "test")
    assert {"kv", "mesh_force_max"} <= set(page.variables)
    assert title(ds, "mesh_force_max") == "max mesh force [N]" and title(ds, "kv") == "dynamic factor K_v"
    fig = hv.render(page.map_element("impact", "up"))
    mapper = next(r.glyph.color_mapper for r in fig.renderers if hasattr(r.glyph, "color_mapper"))
    assert list(mapper.palette) == [IMPACT_COLOURS[i] for i in "012"]
    assert "kv" not in map_variables(small)          # absent: simply not offered


def test_two_stores_need_the_same_axes(small, small_path, physical_store, capsys):
    from geardyn.explore.page import Explorer
    with pytest.raises(GeardynError, match="same axes"):     # rpm and µm beside Omega and b
        Explorer(small, "a", others=[(load_map(physical_store), "b")])
    with pytest.raises(GeardynError, match="same axes"):
        Explorer(small, "a", others=[(small.rename({"b": "fm"}), "b")])
    page = Explorer(small, "a", others=[(small.copy(), "b")])
    assert len(page.views) == 2 and [v.name for v in page.views] == ["a", "b"]
    # from the command line: one line, before the page starts
    assert main(["explore", str(small_path), str(physical_store), "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("geardyn: error: explore:") and "same axes" in err[0]


def test_selector_entries_fit_the_control_column(small, physical_store):
    from geardyn.explore.page import Explorer
    from geardyn.explore.store import SELECTOR_CHARS
    for ds in (small, load_map(physical_store)):
        page = Explorer(ds, "test")
        entries = list(page.variable.options)
        assert len(entries) == len(page.variables) and all(len(e) <= SELECTOR_CHARS for e in entries), entries
    assert "DC1 (teeth apart)" in Explorer(small, "test").variable.options
