"""Gear trains on the command line: --train on point, diagram, map and convert; geardyn campbell.

Each number is checked against a second route: the pair file through the pair model, the
modes of the assembly, the resonance condition j z n / 60 = f solved by hand.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from geardyn.cli import main
from geardyn.models import train as T
from geardyn.physical.trainfile import Train

EXAMPLES = Path(__file__).parents[1] / "examples"
PAIR_TRAIN = str(EXAMPLES / "pair_as_train.toml")
TWO_STAGE = str(EXAMPLES / "two_stage.toml")


def _json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_point_on_the_pair_as_a_train_equals_point_on_the_pair_file(capsys):
    pair = _json(capsys, "point", "--gear", str(EXAMPLES / "pair.toml"), "--speed-rpm", "3439")
    train = _json(capsys, "point", "--train", PAIR_TRAIN, "--speed-rpm", "3439")
    assert train["label"] == pair["label"] == "1/2"
    for key in ("dc1", "dc2", "dlc", "rms"):
        assert train[key] == pytest.approx(pair[key], rel=1e-8, abs=1e-12)
    (mesh,) = train["meshes"]
    assert mesh["kv"] == pytest.approx(pair["dlc"], rel=1e-8)
    assert mesh["static_force_n"] == pytest.approx(400 / (0.06 * math.cos(math.radians(20))), rel=1e-12)
    assert mesh["peak_force_n"] == pytest.approx(pair["physical"]["max_mesh_force_n"], rel=1e-8)
    for key in ("dte_min_m", "dte_max_m"):
        assert mesh[key] == pytest.approx(pair["physical"][key], rel=1e-8)


def test_point_table_of_the_two_stage_reducer(capsys, tmp_path):
    fig = tmp_path / "p.png"
    assert main(["point", "--train", TWO_STAGE, "--speed-rpm", "12000", "--plot", str(fig)]) == 0
    out = capsys.readouterr().out
    assert fig.stat().st_size > 10_000 and f"figure written to {fig}" in out
    assert "section period  5 stage-1 mesh periods" in out and "1, 2/5" in out
    assert "stage1         1" in out and "stage2         0" in out     # stage 1 separates, stage 2 not


def test_convert_prints_the_natural_frequencies_of_the_assembly(capsys):
    out = _json(capsys, "convert", "--train", TWO_STAGE)
    modes = T.natural_modes(T.assemble(Train.from_toml(TWO_STAGE)))
    np.testing.assert_allclose(out["natural_frequencies_hz"], modes.frequencies, rtol=1e-12)
    assert out["section_mesh_periods"] == 5 and out["speed_rpm"] == pytest.approx(6000.0, rel=1e-12)
    assert main(["convert", "--train", TWO_STAGE]) == 0
    text = capsys.readouterr().out
    assert f"{modes.frequencies[0]:14.6g}" in text and "ratios 1, 2/5" in text


def test_campbell_lists_the_speeds_where_a_mesh_order_meets_a_mode(capsys, tmp_path):
    fig = tmp_path / "c.png"
    out = _json(capsys, "campbell", "--train", TWO_STAGE, "--speed-rpm", "2000:14000", "--plot", str(fig))
    assert fig.stat().st_size > 10_000
    f = out["natural_frequencies_hz"]
    orders = {"stage1": 20, "stage2": 20 * 24 / 60}     # teeth x speed of the driver per input turn
    assert out["resonances"]
    for r in out["resonances"]:
        assert 2000 <= r["speed_rpm"] <= 14000
        assert r["harmonic"] * orders[r["mesh"]] * r["speed_rpm"] / 60 == pytest.approx(f[r["mode"] - 1],
                                                                                       rel=1e-12)
    # complete: every crossing in the range is listed
    count = sum(1 for fk in f for m in orders.values() for j in (1, 2) if 2000 <= fk * 60 / (j * m) <= 14000)
    assert len(out["resonances"]) == count


def test_point_all_on_a_train_tables_each_attractor_per_mesh(capsys):
    out = _json(capsys, "point", "--all", "--train", PAIR_TRAIN, "--speed-rpm", "3439", "--samples", "4")
    pair = _json(capsys, "point", "--gear", str(EXAMPLES / "pair.toml"), "--speed-rpm", "3439")
    (att,) = out["attractors"]
    assert att["label"] == "1/2" and att["basin_fraction"] == 1.0
    assert att["meshes"][0]["kv"] == pytest.approx(pair["dlc"], rel=1e-8)


def test_diagram_and_map_on_a_train(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("GEARDYN_PROGRESS_EVERY", "0")       # a progress line at every value
    assert main(["diagram", "--train", PAIR_TRAIN, "--speed-rpm", "4300:4700", "--brute", "4", "--mesh", "1",
                 "--plot", str(tmp_path / "d.png"), "--json"]) == 0
    out, err = capsys.readouterr()
    rec = json.loads(out)
    assert "diagram brute force up: 4/4 values" in err and "diagram brute force down: 4/4 values" in err
    assert (tmp_path / "d.png").exists() and rec["meshes"]["names"] == ["mesh"]
    dlc = [v for b in rec["branches"] for v in b["dlc"]]       # the one mesh's K_v is stage 1's DLC
    assert len(dlc) > 2 and [m[0] for m in rec["meshes"]["mesh_dlc"]] == pytest.approx(dlc, rel=1e-8)
    assert main(["map", "--train", PAIR_TRAIN, "--omega", "1.4:1.6:3", "--y", "b_mesh=0.1:0.2:2",
                 "--out", str(tmp_path / "m.zarr"), "--workers", "1", "--no-plot"]) == 0
    assert "3 x 2 points" in capsys.readouterr().out
    # the store knows its speed in rpm and its backlash in µm, and the figures and summary use them
    from geardyn.physical.summary import axes
    from geardyn.plots.style import map_axes, sweep_words
    from geardyn.store.mapstore import load_map
    ds = load_map(tmp_path / "m.zarr")
    a = T.assemble(Train.from_toml(PAIR_TRAIN))
    assert ds["input_speed_rpm"].values == pytest.approx(ds["omega"].values * a.speed_rpm(1.0), rel=1e-12)
    assert ds["b_mesh_um"].values == pytest.approx(ds["b_mesh"].values * a.length * 1e6, rel=1e-12)
    assert a.speed_rpm(1.0) == pytest.approx(1 / a.omega(1.0), rel=1e-12)   # rpm and Omega: one factor
    assert map_axes(ds) == [("input_speed_rpm", f"{a.train.input} speed (rpm)"),
                            ("b_mesh_um", "half backlash of mesh (µm)")]
    assert sweep_words(ds) == f"{a.train.input} speed"
    assert [w[1] for w in axes(ds)] == [f"{a.train.input} speed", "half backlash of mesh"]
    # geardyn summary speaks of each mesh; the one mesh of the pair as a train says what stage 1 says
    from geardyn.physical.summary import summarise
    capsys.readouterr()
    assert main(["summary", str(tmp_path / "m.zarr")]) == 0
    said = capsys.readouterr().out.splitlines()
    assert said[0].startswith(f"geardyn summary   {tmp_path / 'm.zarr'}: {a.train.input} speed ")
    assert said[1] == " mesh mesh:" and said[2:] == summarise(ds, 0)
    # the same axis typed as half backlash in µm (b = b_h / L), its µm coordinate what was typed
    lo, hi = (0.1 * a.length * 1e6, 0.2 * a.length * 1e6)
    assert main(["map", "--train", PAIR_TRAIN, "--omega", "1.4:1.6:3", "--y", f"b_mesh={lo!r}:{hi!r}um:2",
                 "--out", str(tmp_path / "m_um.zarr"), "--workers", "1", "--no-plot"]) == 0
    ds_um = load_map(tmp_path / "m_um.zarr")
    assert ds_um["b_mesh"].values == pytest.approx([0.1, 0.2], rel=1e-12)
    assert ds_um["b_mesh_um"].values == pytest.approx([lo, hi], rel=1e-12)
    assert (ds_um["label"].values == ds["label"].values).all()
    capsys.readouterr()                                     # the maps' progress lines
    for bad, said in (("b_mesh=10:30um:x", "COUNT"), ("b_mesh=30um:10um:2", "need 0 <= START < STOP"),
                      ("b_mesh=10:30kg:2", "expected a length")):
        assert main(["map", "--train", PAIR_TRAIN, "--omega", "1.4:1.6:3", "--y", bad, "--no-plot",
                     "--out", str(tmp_path / "bad.zarr")]) == 2
        err = capsys.readouterr().err
        assert said in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("argv, message", [
    (["point", "--train", TWO_STAGE, "--b", "0.2"], "--b: not a parameter of a train"),
    (["point", "--train", TWO_STAGE, "--set", "b_foo=1"], "--set 'b_foo=1': expected NAME=VALUE"),
    (["point", "--train", TWO_STAGE, "--model", "sdof"], "--train and --model exclude each other"),
    (["point", "--train", str(EXAMPLES / "pair.toml")], "unknown table [pinion]"),
    (["point", "--train", TWO_STAGE, "--speed-rpm", "1e9"], "gives Omega = 107857"),
    (["map", "--train", TWO_STAGE, "--omega", "1:2:3", "--y", "b_stage1=0:1:2", "--scheduler", "x:1"],
     "--scheduler: cannot reach"),
    (["campbell", "--train", TWO_STAGE, "--speed-rpm", "5000"], "--speed-rpm: expected START:STOP"),
    (["diagram", "--train", TWO_STAGE, "--omega", "1:1.1", "--mesh", "stage3"],
     "--mesh stage3: expected one of stage1, stage2 or 1..2"),
    (["diagram", "--omega", "1:1.1", "--mesh", "stage2"], "--mesh stage2: a train's option"),
    (["curves", "--train", TWO_STAGE, "--omega", "1:2", "--set", "b_stage1=0:0.5", "--seeds", "0"],
     "--max-period and --seeds must be >= 1"),      # the one curves runner of cli/curves.py
    (["curves", "--train", TWO_STAGE, "--omega", "1:2"], "curves --train: give the speed range"),
    (["curves", "--omega", "1:2", "--b", "0:0.5", "--max-period", "0"], "--max-period and --seeds must be >= 1"),
])
def test_refusals_are_one_line(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and message in err and err.count("\n") == 1


def test_explore_pixels_of_a_train_store_reproduce_the_map_and_print_a_runnable_command(capsys, tmp_path):
    import shlex

    from geardyn.explore import orbit as orb
    from geardyn.store.mapstore import load_map
    store = tmp_path / "t.zarr"
    assert main(["map", "--train", PAIR_TRAIN, "--omega", "1.3:1.6:4", "--y", "b_mesh=0.05:0.15:2",
                 "--out", str(store), "--workers", "1", "--no-plot"]) == 0
    capsys.readouterr()
    ds = load_map(store)
    for b in ds["b_mesh"].values:
        for w in ds["omega"].values:
            px = orb.pixel(ds, "up", b, w)
            assert px.params.b_mesh == b and px.params.omega == w       # the pixel's own parameters
            o = orb.orbit_at(px)
            assert o.ok and o.attractor.label == px.stored["label"]
    words = shlex.split(o.command())
    assert words[:3] == ["geardyn", "point", f"--train={PAIR_TRAIN}"]
    assert main(words[1:] + ["--json"]) == 0
    assert json.loads(capsys.readouterr().out)["label"] == px.stored["label"]
    other = str(EXAMPLES / "two_stage.toml")
    assert main(["explore", str(store), "--train", other, "--no-browser"]) == 2
    assert "was made by model" in capsys.readouterr().err


def test_one_kernel_serves_every_train_and_its_first_compile_says_so(tmp_path, monkeypatch):
    import io

    from geardyn.cli.train import compile_train
    from geardyn.kernel import _cache
    from geardyn.models import train as T
    from geardyn.numerics.integrate import warm_up
    from geardyn.physical.trainfile import Train, train_from_mapping
    model = T.load(Train.from_toml(TWO_STAGE))
    pair = T.load(Train.from_toml(PAIR_TRAIN))
    assert (model.dimension, pair.dimension) == (26, 6) and model.kernel() is pair.kernel()
    warm = T.load(train_from_mapping(T.WARM_UP_TRAIN))          # the install step's (python -m geardyn.kernel)
    assert model.kernel().GENERIC and warm.kernel() is model.kernel() and warm.dimension == 2
    warm_up(model)                      # this process has the kernel: no compile below
    monkeypatch.setattr(_cache, "CACHE_DIR", tmp_path)     # a cache that has never seen it
    first, later = io.StringIO(), io.StringIO()
    assert compile_train(model, first) is not None
    lines = first.getvalue().splitlines()
    assert lines[0].startswith("geardyn: compiling the trains' kernel (train: one for every train; first time "
                               "on this machine, ~30 s") and lines[1].startswith("geardyn: compiled in ")
    assert [p.name for p in tmp_path.iterdir()] == [f"geardyn-train-{_cache.source_stamp()[:16]}.compiled"]
    assert compile_train(pair, later) is None and later.getvalue() == ""      # any train, once
