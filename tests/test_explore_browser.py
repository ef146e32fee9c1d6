"""``geardyn explore`` in a real browser: headless Chromium driven by Playwright.

The server runs as the user starts it (``python -m geardyn.cli explore``) on a
free loopback port; every request that leaves 127.0.0.1 is blocked and
recorded, so the page is shown to work offline. The browser is the ``browser``
fixture of tests/conftest.py (on CI a missing browser fails the test; elsewhere
it skips and says how to install one).
"""

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import test_explore  # the small store both test files share

from geardyn.explore.orbit import SAMPLES_PER_PERIOD
from geardyn.explore.store import selector_title, title
from geardyn.status import Status

# Finds the map figure by name and reads it: the plot is a canvas, so where a
# data point is drawn comes from the frame's scales, and the colour bar title
# from the Bokeh model the page renders.
_FIND = """
  const seen = new Set();
  function walk(v) {
    if (!v || seen.has(v)) return null;
    seen.add(v);
    if (v.model.name === 'geardyn-map') return v;
    for (const c of (v.child_views || [])) { const f = walk(c); if (f) return f; }
    return null;
  }
  let map = null;
  for (const r of Bokeh.index.roots) { map = map || walk(r); }
  const bar = map ? map.model.right.find(m => m.type === 'ColorBar') : null;
"""


def _js(body: str) -> str:
    return f"(arg) => {{ {_FIND} {body} }}"


_FOUND = _js("return map !== null;")
_TO_PAGE = _js("const box = map.canvas_view.el.getBoundingClientRect();"
               "return [box.left + map.frame.x_scale.compute(arg[0]),"
               "        box.top + map.frame.y_scale.compute(arg[1])];")
_COLORBAR_TITLE = _js("return bar ? bar.title : null;")
# the I/P map's colours as the page draws them: {category: colour}
_LABEL_COLOURS = _js(
    "const img = map.model.renderers.find(r => r.glyph && r.glyph.color_mapper);"
    "const pal = img.glyph.color_mapper.palette; const names = bar.major_label_overrides;"
    "const out = {}; for (const [k, name] of names) { out[name] = pal[Number(k)]; } return out;")
_AXIS_TITLES = _js("return [map.model.below[0].axis_label, map.model.left[0].axis_label];")
# the back-side bands of the orbit panel (pink): are they drawn?
_BANDS_VISIBLE = """() => { const out = [];
  for (const doc of Bokeh.documents) { for (const m of doc._all_models.values()) {
    if (m.type === 'BoxAnnotation' && m.fill_color === '#f2a7a7') out.push(m.visible); } }
  return out; }"""
_COLORBAR_IS = _js("return bar !== null && bar.title === arg;")
# every axis label and every title of the page's Bokeh models (the orbit panels, the diagrams)
_TEXTS = """(what) => { const out = [];
  for (const doc of Bokeh.documents) { for (const m of doc._all_models.values()) {
    if (what === 'axes' && typeof m.axis_label === 'string') out.push(m.axis_label);
    if (what === 'titles' && m.type === 'Title') out.push(m.text); } }
  return out; }"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _serve(store, *extra, more=()):
    """Start ``geardyn explore store [more ...]`` in a subprocess; return (process, url) once it answers."""
    port = _free_port()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen([sys.executable, "-m", "geardyn.cli", "explore", str(store), *map(str, more), "--port",
                             str(port), "--no-browser", *extra], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"geardyn explore exited: {proc.stdout.read()}")
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return proc, f"http://127.0.0.1:{port}/"
        except OSError:
            time.sleep(0.2)
    proc.kill()
    raise AssertionError("geardyn explore did not start within 60 s")


def _stop(proc):
    proc.terminate()
    try:
        out, _ = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return out


class _Page:
    """A page with every off-machine request blocked and every console error kept."""

    def __init__(self, browser, url):
        self.page = browser.new_page(viewport={"width": 1500, "height": 1250})
        self.errors, self.offline = [], []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.route("**/*", self._route)
        started = time.perf_counter()
        self.page.goto(url)
        self.page.wait_for_selector("canvas", timeout=30_000)
        self.page.wait_for_function(_FOUND, timeout=30_000)
        self.load_seconds = time.perf_counter() - started

    def _route(self, route):
        url = route.request.url
        if url.startswith(("http://127.0.0.1", "ws://127.0.0.1")):
            route.continue_()
        else:
            self.offline.append(url)
            route.abort()

    def click(self, x, y):
        px, py = self.page.evaluate(_TO_PAGE, [x, y])
        self.page.mouse.click(px, py)

    def wait_text(self, selector, text, timeout=20_000) -> str:
        """The text of the first ``selector`` element once it contains ``text``."""
        found = self.page.locator(selector).filter(has_text=text).first
        found.wait_for(timeout=timeout)
        return found.inner_text()


def _eventually(read, want: str, timeout: float = 10.0) -> str:
    """``read()`` once it contains ``want`` (widgets update a moment after each other)."""
    deadline = time.monotonic() + timeout
    while want not in (text := read()) and time.monotonic() < deadline:
        time.sleep(0.1)
    return text


@pytest.fixture(scope="module")
def small_store(tmp_path_factory):
    return test_explore.small_store(tmp_path_factory)


def test_page_renders_offline_and_a_click_shows_the_orbit(browser, small_store, tmp_path):
    import xarray as xr

    ds = xr.open_zarr(small_store, consolidated=False).load()
    up = ds.sel(sweep="up")
    # the known pixels, read from the store: a P1 and a P2 at b = 0.1
    assert str(up["label"].sel(b=0.1, omega=1.3, method="nearest").values) == "0/1"
    assert str(up["label"].sel(b=0.1, omega=1.4, method="nearest").values) == "2/2"
    # one failed pixel (as a map records an integration failure) and a curves file
    failed = ds.copy(deep=True)
    failed["state"][0, 2, 12, :] = np.nan
    failed["status"][0, 2, 12] = Status.FAILED.code
    failed["message"][0, 2, 12] = "failed: integration failed: the state became NaN or infinite"
    failed["motion"][0, 2, 12], failed["label"][0, 2, 12] = "unresolved", "?/?"
    store = tmp_path / "failed.zarr"
    for var in failed.variables.values():     # the encodings read from the small store
        var.encoding.clear()
    failed.to_zarr(store, mode="w", consolidated=True, zarr_format=2)
    curves = xr.Dataset({"omega": (("curve", "point"), [[1.34, 1.35, 1.36], [1.52, 1.53, np.nan]]),
                         "b": (("curve", "point"), [[0.05, 0.10, 0.15], [0.06, 0.14, np.nan]]),
                         "type": (("curve",), ["PD", "grazing"]), "period": (("curve",), [1, 2])})
    curves.to_netcdf(tmp_path / "curves.nc", engine="h5netcdf")

    proc, url = _serve(store, "--curves", str(tmp_path / "curves.nc"))
    try:
        page = _Page(browser, url)
        print(f"page load {page.load_seconds:.2f} s")
        p = page.page
        assert p.evaluate(_COLORBAR_TITLE) == title(ds, "label")
        # the I/P colours are those of geardyn plot's I/P map
        _assert_colours_of_geardyn_plot(page, ds)
        # no back-side band before a click
        assert p.evaluate(_BANDS_VISIBLE) == [False, False]
        # the tooltip: compact (the point and the label), on hover only
        x, y = p.evaluate(_TO_PAGE, [1.4, 0.1])
        p.mouse.move(x - 5, y - 5)
        p.mouse.move(x, y)
        tip = page.wait_text(".bk-tooltip-content", "2/2", timeout=10_000)
        assert "label" in tip and len(tip.strip().splitlines()) <= 8, tip
        p.mouse.move(5, 5)            # off the map: the tooltip goes
        p.locator(".bk-tooltip-content").filter(has_text="2/2").first.wait_for(state="hidden",
                                                                                timeout=10_000)
        for (b, omega, period, label) in ((0.1, 1.3, "1", "0/1"), (0.1, 1.4, "2", "2/2")):
            started = time.perf_counter()
            page.click(omega, b)
            page.wait_text(".orbit-status .msg", label)
            print(f"orbit {label} shown after {time.perf_counter() - started:.2f} s")
            assert p.locator(".orbit-table td.v-period").inner_text() == period
            assert p.locator(".orbit-table td.v-label").inner_text() == label
            assert p.evaluate(_BANDS_VISIBLE) == [True, True]
        command = _eventually(lambda: p.locator("textarea").input_value(), "--omega=1.4 ")
        assert command.startswith("geardyn point --b=0.1 --omega=1.4 ") and "--period=2" in command
        # the box is sized to its command: every line shown, no scroll bar
        box = p.locator("textarea").first
        assert box.evaluate("e => e.scrollHeight <= e.clientHeight + 2"), "the command box scrolls"
        with p.expect_download(timeout=20_000) as info:
            p.get_by_role("button", name="Download orbit CSV").click()
        lines = Path(info.value.path()).read_text().splitlines()
        assert lines[0] == "# " + command and lines[1] == "tau,x1,x2,x3,x4,x5,x6"
        assert len(lines) == 2 + 2 * SAMPLES_PER_PERIOD + 1     # two periods of samples
        p.screenshot(path=str(tmp_path / "orbit.png"), full_page=True)

        # the failed pixel: its status, no stack trace
        page.click(1.6, 0.15)
        text = page.wait_text(".orbit-status .msg", "no orbit")
        assert "the state became NaN or infinite" in text and "Traceback" not in text
        table = p.locator(".orbit-table table").first.inner_text()
        assert "failed" in table and "ok" not in table.split(), table      # no "status ok" beside the failure

        # the diagram along the P2 pixel's line, with its progress bar
        page.click(1.4, 0.1)
        page.wait_text(".orbit-status .msg", "2/2")
        p.get_by_role("button", name="Diagram along this line").click()
        p.locator(".diagram-progress").first.wait_for(state="visible", timeout=10_000)   # the bar
        page.wait_text(".diagram-status .msg", "branches", timeout=60_000)
        assert "bifurcations" in page.wait_text(".diagram-status .msg", "branches")

        # another variable: the colour bar follows
        p.locator("select").first.select_option(label=selector_title(ds, "dc1"))
        p.wait_for_function(_COLORBAR_IS, arg=title(ds, "dc1"), timeout=10_000)
        p.screenshot(path=str(tmp_path / "explore.png"), full_page=True)
        assert page.offline == [], f"the page asked for resources off this machine: {page.offline}"
        assert page.errors == [], f"console errors: {page.errors}"
    finally:
        log = _stop(proc)
    assert "Traceback" not in log, log


def test_a_401_by_201_map_loads_and_answers_a_click(browser, small_store, tmp_path):
    # A store of the default map's size, every pixel copied from the nearest
    # pixel of the small store (so its states are real ones): timing only.
    import xarray as xr

    small = xr.open_zarr(small_store, consolidated=False).load()
    big = small.sel(omega=np.linspace(1.3, 1.6, 401), b=np.linspace(0.05, 0.15, 201), method="nearest")
    big = big.assign_coords(omega=np.linspace(1.3, 1.6, 401), b=np.linspace(0.05, 0.15, 201))
    for v in big.variables.values():
        v.encoding = {}
    store = tmp_path / "big.zarr"
    big.chunk({"sweep": 1, "b": 1}).to_zarr(store, mode="w", consolidated=True, zarr_format=2)
    proc, url = _serve(store)
    try:
        page = _Page(browser, url)
        started = time.perf_counter()
        page.click(1.4, 0.1)
        page.wait_text(".orbit-status .msg", "2/2")
        click = time.perf_counter() - started
        print(f"401 x 201 map: page load {page.load_seconds:.2f} s, orbit {click:.2f} s after the click")
        p = page.page
        p.locator("select").first.select_option(label=selector_title(big, "dc1"))
        started = time.perf_counter()
        p.wait_for_function(_COLORBAR_IS, arg=title(big, "dc1"), timeout=20_000)
        print(f"401 x 201 map: variable switched in {time.perf_counter() - started:.2f} s")
        assert page.load_seconds < 30 and click < 10
        assert page.errors == [] and page.offline == []
    finally:
        _stop(proc)


@pytest.mark.parametrize("name", __import__("geardyn").models.NAMES)
def test_a_click_shows_the_orbit_for_every_model(browser, tmp_path, name):
    """A 2 x 2 map of each model of the registry: a click shows the orbit in the model's own
    states, and the reproducing command and CSV name the model and its states."""
    import xarray as xr

    from geardyn import models
    from geardyn.analyses.mapline import Axis
    from geardyn.batch.maps import compute_map

    m = models.get(name)
    p = m.params_class()
    b = m.contact_clearance
    om, bv = p.omega, getattr(p, b)
    store = tmp_path / f"{name}.zarr"
    compute_map(p, Axis("omega", om, om + 0.02, 2), Axis(b, bv, bv + 0.05, 2), workers=1,
                store=store, progress=False)
    label = str(xr.open_zarr(store, consolidated=False)["label"].sel(sweep="up").values[0, 0])
    proc, url = _serve(store)
    try:
        page = _Page(browser, url)
        page.click(om, bv)
        page.wait_text(".orbit-status .msg", label, timeout=60_000)
        pg = page.page
        assert pg.locator(".orbit-table td.v-label").inner_text() == label
        assert "mesh force / fm" in pg.evaluate(_TEXTS, "axes")       # the force panel, in the model's load
        command = _eventually(lambda: pg.locator("textarea").input_value(), "--omega=")
        assert command.startswith("geardyn point") and (f"--model={name}" in command) == (name != "gear6")
        with pg.expect_download(timeout=20_000) as info:
            pg.get_by_role("button", name="Download orbit CSV").click()
        lines = Path(info.value.path()).read_text().splitlines()
        assert lines[1] == ",".join(("tau", *m.state_names))
        assert len(lines[2].split(",")) == 1 + m.dimension
        assert page.errors == [] and page.offline == []
    finally:
        log = _stop(proc)
    assert "Traceback" not in log, log


def _assert_colours_of_geardyn_plot(page, ds):
    """Every I/P label on the page has the colour geardyn plot's I/P map gives it."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_hex

    from geardyn.plots.maps import draw_ip_map

    fig = draw_ip_map(ds.sel(sweep="up"))
    leg = fig.legends[0]
    figure = {t.get_text(): to_hex(h.get_facecolor()) for t, h in zip(leg.get_texts(), leg.legend_handles)}
    plt.close(fig)
    shown = page.page.evaluate(_LABEL_COLOURS)
    labels = set(np.ravel(ds["label"].values))
    assert labels <= set(shown), (labels, shown)
    for label in labels:
        assert to_hex(shown[label]) == figure[label], (label, shown[label], figure[label])


def test_a_census_click_lists_every_attractor(browser, tmp_path):
    from geardyn.analyses.sweep import MapOptions
    from geardyn.batch.maps import compute_map

    store = tmp_path / "census.zarr"
    ds = compute_map(omega=(1.33, 1.37, 3), b=(0.05, 0.1, 2), options=MapOptions(census=4), workers=1,
                     store=store, progress=False)
    up = ds.sel(sweep="up")
    j, i = np.argwhere(up["n_attractors"].values >= 2)[0]
    b, omega = float(up["b"][j]), float(up["omega"][i])
    n = int(up["n_attractors"].values[j, i])
    proc, url = _serve(store)
    try:
        page = _Page(browser, url)
        p = page.page
        options = p.locator("select").first.locator("option").all_inner_texts()
        assert any("number of attractors" in o for o in options)
        assert any("worst" in o for o in options)
        page.click(omega, b)
        table = page.wait_text(".attractor-table table", "basin")
        rows = [r for r in table.splitlines() if "%" in r]
        assert len(rows) == n, table
        for k in range(n):
            assert str(up["att_motion"].values[j, i, k]).lstrip("P") in table
        assert "±" in table and "DLC" in table
        page.wait_text(".orbit-status .msg", "found again", timeout=60_000)
        picks = p.get_by_label("Attractor drawn").locator("option").all_inner_texts()
        assert len(picks) >= 2 and picks[-1] == "all, overlaid", picks
        p.get_by_label("Attractor drawn").select_option(label="all, overlaid")
        _eventually(lambda: p.locator("textarea").first.input_value(), "\n")   # every command
        p.screenshot(path=str(tmp_path / "census.png"), full_page=True)
        assert page.errors == [] and page.offline == []
    finally:
        log = _stop(proc)
    assert "Traceback" not in log, log


@pytest.fixture(scope="module")
def physical_store(tmp_path_factory):
    from geardyn.cli import main

    store = tmp_path_factory.mktemp("phys") / "pair.zarr"
    pair = Path(__file__).parents[1] / "examples" / "pair.toml"
    assert main(["map", "--gear", str(pair), "--speed-rpm", "3000:4500:4", "--backlash", "0:17.5um:3",
                 "--census", "4", "--out", str(store), "--workers", "1", "--no-plot"]) == 0
    return store


def test_a_physical_store_is_shown_in_rpm_micrometres_kilonewtons_and_milliseconds(browser, physical_store,
                                                                                  tmp_path, capsys):
    import json
    import shlex

    import xarray as xr

    from geardyn.cli import main

    ds = xr.open_zarr(physical_store, consolidated=False).load()
    at = ds.sel(sweep="up").swap_dims(omega="speed_rpm").sel(speed_rpm=3500, method="nearest").isel(b=1)
    kv = float(at["att_kv"].isel(attractor=0))
    proc, url = _serve(physical_store)
    try:
        page = _Page(browser, url)
        p = page.page
        x_title, y_title = p.evaluate(_AXIS_TITLES)
        assert "rpm" in x_title and "µm" in y_title, (x_title, y_title)
        page.click(3500.0, 8.75)
        status = page.wait_text(".orbit-status .msg", "computed in", timeout=30_000)
        assert "3500 rpm" in status and "8.75 µm" in status
        label = status.split()[0]
        table = p.locator(".orbit-table table").first.inner_text()
        assert "kN" in table and "µm" in table
        # the census's attractors with their K_v (att_kv) and peak force in kN
        attractors = p.locator(".attractor-table table").first.inner_text()
        assert "K_v" in attractors and "kN" in attractors and f"{kv:.3f}" in attractors, attractors
        # the orbit panels: displacement in µm, force in kN, time in ms
        axes = p.evaluate(_TEXTS, "axes")
        assert {"x5 [µm]", "mesh force [kN]", "t [ms]"} <= set(axes), axes
        # the command: --gear FILE --speed-rpm N --backlash X, and it gives the clicked point's label
        command = _eventually(lambda: p.locator("textarea").input_value(), "--gear")
        pair = str(Path(__file__).parents[1] / "examples" / "pair.toml")
        assert command.startswith(f"geardyn point --gear {pair} --speed-rpm 3500 --backlash 8.75um --period="), command
        capsys.readouterr()
        assert main(shlex.split(command)[1:] + ["--json"]) == 0
        assert json.loads(capsys.readouterr().out)["label"] == label
        # the line's diagram in rpm and µm
        p.get_by_role("button", name="Diagram along this line").click()
        page.wait_text(".diagram-status .msg", "branches", timeout=60_000)
        assert "half backlash = 8.75 µm" in page.wait_text(".diagram-status .msg", "branches")
        axes = p.evaluate(_TEXTS, "axes")
        assert axes.count("pinion speed [rpm]") == 2 and "section x5 [µm]" in axes, axes
        p.wait_for_timeout(1000)
        p.screenshot(path=str(tmp_path / "physical.png"), full_page=True)
        assert page.errors == [] and page.offline == []
        assert float(ds["speed_rpm"].max()) == 4500
    finally:
        log = _stop(proc)
    assert "Traceback" not in log, log


def test_two_stores_side_by_side_and_a_click_updates_both(browser, small_store, tmp_path):
    import xarray as xr

    ds = xr.open_zarr(small_store, consolidated=False).load()
    other = ds.copy(deep=True)
    for var in other.variables.values():
        var.encoding.clear()
    store = tmp_path / "other.zarr"
    other.to_zarr(store, mode="w", consolidated=True, zarr_format=2)
    proc, url = _serve(small_store, more=[store])
    try:
        page = _Page(browser, url)
        p = page.page
        p.wait_for_function(_js_named("geardyn-map-2"), timeout=30_000)
        # linked: both maps draw on the same x and y ranges (zooming one zooms the other)
        assert p.evaluate(_SAME_RANGES)
        page.click(1.4, 0.1)
        for k in range(2):
            msg = p.locator(".orbit-status .msg").nth(k)
            _eventually(msg.inner_text, "2/2", timeout=30)
            assert "2/2" in msg.inner_text()
        commands = [t.input_value() for t in p.locator("textarea").all()]
        assert len(commands) == 2 and all("--omega=1.4 " in c for c in commands)
        # a CSV of each store's orbit, each with its own command
        for name, command in zip((small_store.name, store.name), commands):
            with p.expect_download(timeout=20_000) as info:
                p.get_by_role("button", name=f"Download orbit CSV ({name})").click()
            assert Path(info.value.path()).read_text().splitlines()[0] == "# " + command
            assert info.value.suggested_filename.startswith(f"orbit_{name.removesuffix('.zarr')}_")
        # the diagram along the line in each store
        p.get_by_role("button", name="Diagram along this line").click()
        text = page.wait_text(".diagram-status .msg", "branches", timeout=90_000)
        assert all(f"{name}: diagram along b = 0.1" in text for name in (small_store.name, store.name)), text
        titles = p.evaluate(_TEXTS, "titles")
        assert sum("diagram along the line" in t for t in titles) == 2, titles
        p.screenshot(path=str(tmp_path / "two.png"), full_page=True)
        assert page.errors == [] and page.offline == []
    finally:
        log = _stop(proc)
    assert "Traceback" not in log, log


_SAME_RANGES = """() => { const seen = new Set(), found = {};
  function walk(v) { if (!v || seen.has(v)) return; seen.add(v);
    if (v.model.name && v.model.name.startsWith('geardyn-map')) found[v.model.name] = v.model;
    (v.child_views || []).forEach(walk); }
  Bokeh.index.roots.forEach(walk);
  const a = found['geardyn-map'], b = found['geardyn-map-2'];
  return a.x_range.id === b.x_range.id && a.y_range.id === b.y_range.id; }"""


def _js_named(name: str) -> str:
    return ("() => { const seen = new Set(); function walk(v) { if (!v || seen.has(v)) return false;"
            f" seen.add(v); if (v.model.name === '{name}') return true;"
            " return (v.child_views || []).some(walk); }"
            " return Bokeh.index.roots.some(walk); }")
