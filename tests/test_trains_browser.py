"""``geardyn explore --train`` in headless Chromium (the ``browser`` fixture of tests/conftest.py):
a click on a two-stage reducer's map shows the pixel's orbit, every mesh's force over time and every
mesh's metrics, as the store has them, and the command that computes it again."""

import math
import os
from pathlib import Path

import pytest
from test_explore_browser import _TEXTS, _TO_PAGE, _Page, _serve, _stop

from geardyn import models
from geardyn.cli.main import main
from geardyn.store.mapstore import load_map

TWO_STAGE = str(Path(__file__).parents[1] / "examples" / "two_stage.toml")
# the force panel's mesh lines as the page draws them: labels, and each line's min, max and last time
_MESH_FORCES = """() => {
  for (const doc of Bokeh.documents) { for (const m of doc._all_models.values()) {
    if (m.type !== 'ColumnDataSource') continue;
    const d = m.data instanceof Map ? Object.fromEntries(m.data) : m.data;
    if (d.label === undefined || d.xs === undefined || d.xs.length === 0) continue;
    const ys = Array.from(d.ys, y => Array.from(y)), xs = Array.from(d.xs, x => Array.from(x));
    return {label: Array.from(d.label), min: ys.map(y => Math.min(...y)), max: ys.map(y => Math.max(...y)),
            t: xs.map(x => x[x.length - 1])}; } }
  return null; }"""


@pytest.fixture(scope="module")
def train_store(tmp_path_factory):
    store = tmp_path_factory.mktemp("trainexplore") / "t.zarr"
    assert main(["map", "--train", TWO_STAGE, "--speed-rpm", "12000:13000:2", "--y", "b_stage1=0.1:0.3:2",
                 "--out", str(store), "--workers", "1", "--no-plot"]) == 0
    return store


def test_a_click_on_a_train_map_shows_the_orbit_and_every_mesh(browser, train_store, tmp_path):
    ds = load_map(train_store).sel(sweep="up")
    b, omega = 0.1, float(ds["omega"].values[0])             # 12000 rpm: stage 1's back-side impacts
    at = ds.sel(b_stage1=b, omega=omega)
    assert str(at["label"].values) == "2/1" and at["mesh_label"].values.tolist() == ["2/1", "0/1"]
    proc, url = _serve(train_store, "--train", TWO_STAGE)
    try:
        page = _Page(browser, url)
        p = page.page
        x, y = p.evaluate(_TO_PAGE, [omega, b])
        p.mouse.click(x, y)
        page.wait_text(".orbit-status .msg", "2/1", timeout=60_000)
        cell = lambda name: p.locator(f".orbit-table td.v-{name}").inner_text()   # noqa: E731
        assert cell("label") == "2/1" and cell("period") == "1"
        for m, mesh in enumerate(("stage1", "stage2")):
            assert cell(f"{mesh}-impact") == str(int(at["mesh_impact"].values[m]))
            assert cell(f"{mesh}-DC1") == f"{float(at['mesh_dc1'].values[m]):.6f}"
            assert cell(f"{mesh}-K-v") == f"{float(at['mesh_dlc'].values[m]):.6f}"
            assert cell(f"{mesh}-peak-force") == f"{float(at['mesh_peak_force'].values[m]) / 1e3:.4g} kN"
        # the force panel: each mesh's force in kN over ms, back-side contact negative (stage 1's
        # double-sided impacts), its peak the store's (sampled at 200 points per period: to 2 %)
        p.wait_for_function(_MESH_FORCES, timeout=30_000)
        lines = p.evaluate(_MESH_FORCES)
        assert lines["label"] == ["stage1", "stage2"]
        a = models.get(ds.attrs["model"]).params_class().assembly
        period_ms = 2 * math.pi / omega * a.section / a.omega_n * 1e3        # one section period
        assert lines["t"] == pytest.approx([period_ms] * 2, rel=1e-9)
        peak = at["mesh_peak_force"].values / 1e3
        assert lines["max"] == pytest.approx(peak.tolist(), rel=0.02)
        assert lines["min"][0] < 0 < lines["min"][1]
        axes = p.evaluate(_TEXTS, "axes")
        assert "mesh force [kN]" in axes and "t [ms]" in axes
        # the history panel's title in words: the bands' formula in a train's names would not fit
        xc = models.get(ds.attrs["model"]).contact_name
        assert f"{xc} over 1 period\n(bands: teeth apart, back-side contact)" in p.evaluate(_TEXTS, "titles")
        command = p.locator("textarea").input_value()
        assert command.startswith(f"geardyn point --train={TWO_STAGE} --omega=") and "--period=1" in command
        p.screenshot(path=str(tmp_path / "train.png"), full_page=True)
        if os.environ.get("GEARDYN_SHOTS"):       # to look at the page
            p.screenshot(path=os.path.join(os.environ["GEARDYN_SHOTS"], "train.png"), full_page=True)
        assert page.offline == [], f"the page asked for resources off this machine: {page.offline}"
        assert page.errors == [], f"console errors: {page.errors}"
    finally:
        _stop(proc)


def test_explore_takes_a_mesh_of_the_store_only(train_store, capsys):
    assert main(["explore", str(train_store), "--train", TWO_STAGE, "--mesh", "3", "--no-browser"]) == 2
    assert capsys.readouterr().err == "geardyn: error: --mesh 3: expected one of stage1, stage2 or 1..2\n"
    assert main(["explore", str(train_store), "--mesh", "stage2", "--no-browser"]) == 2
    assert "--mesh stage2: a train's option, give --train FILE" in capsys.readouterr().err
