"""Maps and diagrams of a gear train (docs/trains.md, "Maps of a train"): every mesh along a mesh
dimension.

- the pair as a one-mesh train gives the pair's map, its stage-1 variables and its one
  mesh's (1e-8);
- each mesh's impact, DC1, DC2 and K_v at every point of a two-stage map are what
  `mesh_metrics` gives for the orbit shot again from scratch at that point (1e-8);
- the map is bit-identical in this process and on a Dask worker process, which builds the
  train again from its description;
- ``geardyn plot`` draws each mesh, ``--mesh`` one, and a bad ``--mesh`` is refused;
- a diagram of a train records every mesh at every branch point: stage 1's columns are the
  kernel's own metrics of the contact surface (1e-8), the others each orbit's; its figure draws
  a block of panels per mesh from that record (rpm, µm and kN with --speed-rpm).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from geardyn.analyses.attractor import find_attractor
from geardyn.analyses.mapline import Axis
from geardyn.analyses.sweep import FIELDS
from geardyn.analyses.train import MESH_FIELDS, mesh_metrics
from geardyn.batch.maps import compute_map
from geardyn.cli.main import main
from geardyn.models import train as T
from geardyn.physical.gearfile import read_pair
from geardyn.physical.trainfile import Train
from geardyn.store.mapstore import load_map

EXAMPLES = Path(__file__).parents[1] / "examples"
TWO_STAGE = str(EXAMPLES / "two_stage.toml")
#: 11000..13000 rpm: stage 1 from contact through back-side impacts to single-sided ones, stage 2 in contact
SPEEDS = (1.18642944, 1.40214388, 3)
LINE = (0.1, 0.1, 1)     # one line, b_stage1 = 0.1


@pytest.fixture(scope="module")
def two_stage():
    return T.load(Train.from_toml(TWO_STAGE), TWO_STAGE)


@pytest.fixture(scope="module")
def reducer_map(two_stage, tmp_path_factory):
    store = tmp_path_factory.mktemp("trainmap") / "m.zarr"
    ds = compute_map(two_stage.params_class(), Axis("omega", *SPEEDS), Axis("b_stage1", *LINE),
                     workers=1, progress=False, store=store)
    return ds, store


def test_the_pair_as_a_train_maps_as_the_pair():
    gp = read_pair(EXAMPLES / "pair.toml").params()
    tp = T.load(Train.from_toml(EXAMPLES / "pair_as_train.toml")).params_class()
    pair = compute_map(gp, Axis("omega", 1.3, 1.6, 4), Axis("b", 0.05, 0.15, 2), workers=1, progress=False)
    train = compute_map(tp, Axis("omega", 1.3, 1.6, 4), Axis("b_mesh", 0.05, 0.15, 2), workers=1,
                        progress=False)
    assert set(pair["label"].values.ravel()) == {"2/1", "1/1", "0/1"}      # every impact state
    one = train.sel(mesh="mesh")
    for name in ("label", "period", "impact", "motion"):
        np.testing.assert_array_equal(train[name].values, pair[name].values, err_msg=name)
    np.testing.assert_array_equal(one["mesh_label"].values, pair["label"].values)
    np.testing.assert_array_equal(one["mesh_impact"].values, pair["impact"].values)
    for name in ("dc1", "dc2", "dlc", "rms", "contact_min", "contact_max"):
        np.testing.assert_allclose(train[name].values, pair[name].values, rtol=1e-8, atol=1e-12, err_msg=name)
    for mesh, name in (("mesh_dc1", "dc1"), ("mesh_dc2", "dc2"), ("mesh_dlc", "dlc"), ("mesh_min", "contact_min"),
                       ("mesh_max", "contact_max")):
        np.testing.assert_allclose(one[mesh].values, pair[name].values, rtol=1e-8, atol=1e-12, err_msg=mesh)


def test_every_mesh_of_the_map_is_the_orbits_own(two_stage, reducer_map):
    ds, _ = reducer_map
    assert ds["mesh"].values.tolist() == ["stage1", "stage2"]
    assert ds["mesh_label"].values[0, 0, :, 0].tolist() == ["0/1", "2/1", "1/1"]   # stage 1 rattles ...
    assert ds["mesh_label"].values[0, 0, :, 1].tolist() == ["0/1"] * 3           # ... stage 2 does not
    # stage 1's columns are the map's own (the kernel's statistics of the contact surface)
    np.testing.assert_array_equal(ds["mesh_label"].values[..., 0], ds["label"].values)
    np.testing.assert_allclose(ds["mesh_dlc"].values[..., 0], ds["dlc"].values, rtol=1e-8)
    np.testing.assert_allclose(ds["mesh_dc1"].values[..., 0], ds["dc1"].values, rtol=1e-8, atol=1e-12)
    base = two_stage.params_class()
    for j, b in enumerate(ds["b_stage1"].values):
        for i, w in enumerate(ds["omega"].values):          # 3 points
            p = base.replace(omega=float(w), b_stage1=float(b))
            att = find_attractor(p)                      # from scratch, not from the map's neighbour
            assert att.period == ds["period"].values[0, j, i]
            for m, mm in enumerate(mesh_metrics(p, att.state, att.period)):
                at = {k: ds[k].values[0, j, i, m] for k in MESH_FIELDS}
                assert at["mesh_impact"] == mm.impact and at["mesh_label"] == f"{mm.impact}/{att.period}"
                assert at["mesh_dc1"] == pytest.approx(mm.dc1, rel=1e-8, abs=1e-10)
                assert at["mesh_dc2"] == pytest.approx(mm.dc2, rel=1e-8, abs=1e-10)
                assert at["mesh_dlc"] == pytest.approx(mm.kv, rel=1e-8)
                assert at["mesh_peak_force"] == pytest.approx(mm.peak_force_n, rel=1e-8)


def test_the_store_names_each_mesh_in_one_schema(reducer_map):
    _, store = reducer_map
    ds = load_map(store)
    assert ds["mesh_dc1"].dims == ("sweep", "b_stage1", "omega", "mesh")
    assert ds["mesh_peak_force"].attrs["units"] == "N" and ds["mesh_dlc"].attrs["units"] == "1"
    assert "K_v" in ds["mesh_dlc"].attrs["long_name"] and ds["mesh"].attrs["long_name"].startswith("mesh")
    assert not [v for v in ds.data_vars if "stage" in v]      # no dc1_stage2 names: a mesh dimension


def test_a_dask_worker_builds_the_train_again_bit_for_bit(two_stage, reducer_map, tmp_path):
    from distributed import LocalCluster

    ds, _ = reducer_map
    with LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=":0",
                      processes=True) as cluster:     # a process of its own: it never read the train file
        dask = compute_map(two_stage.params_class(), Axis("omega", *SPEEDS), Axis("b_stage1", *LINE),
                           scheduler=cluster.scheduler_address, store=tmp_path / "d.zarr", progress=False)
    for f in (*FIELDS, *MESH_FIELDS):
        np.testing.assert_array_equal(dask[f].values, ds[f].values, err_msg=f)


def test_plot_draws_every_mesh_or_the_one_named(reducer_map, tmp_path, capsys):
    from geardyn.cli.map import map_figure_names
    _, store = reducer_map
    assert main(["plot", str(store), "--figures", str(tmp_path / "all")]) == 0
    names = sorted(p.name for p in (tmp_path / "all").iterdir())
    assert names == sorted(f"{v}_{m}.png" for v in ("ip", "dc1", "dc2", "dlc") for m in ("stage1", "stage2"))
    assert map_figure_names("up", "png", meshes=("stage2",)) == [f"{v}_stage2.png" for v in
                                                                  ("ip", "dc1", "dc2", "dlc")]
    capsys.readouterr()
    assert main(["plot", str(store), "--mesh", "stage3", "--figures", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert err == "geardyn: error: --mesh stage3: expected one of stage1, stage2 or 1..2\n"


def test_the_mesh_view_is_the_meshs_columns(reducer_map):
    from geardyn.store.trains import mesh_view
    ds, _ = reducer_map
    view = mesh_view(ds, "stage2")
    assert view.attrs["mesh"] == "stage2" and "rms" not in view
    np.testing.assert_array_equal(view["label"].values, ds["mesh_label"].sel(mesh="stage2").values)
    np.testing.assert_array_equal(view["dlc"].values, ds["mesh_dlc"].sel(mesh="stage2").values)
    assert json.loads(view.attrs["params"]) == json.loads(ds.attrs["params"])


def test_a_diagram_records_every_mesh_at_every_branch_point(two_stage, reducer_map, tmp_path):
    import xarray as xr

    from geardyn.analyses.diagram import continue_orbits
    from geardyn.store.results import save_diagram
    ds, _ = reducer_map
    lo = float(ds["omega"].values[1])       # from the map's 2/1 orbit, over a short range
    base = two_stage.params_class(b_stage1=0.1)
    d = continue_orbits(base.replace(omega=lo), "omega", lo, lo + 0.004, period=1,
                        guess=ds["state"].values[0, 0, 1])
    points = [(b.period, p) for b in d.branches for p in b.points]
    assert len(points) >= 2 and d.meshes["mesh_dc1"].shape == (len(points), 2)
    for i, (period, pt) in enumerate(points):
        assert d.meshes["mesh_dc1"][i, 0] == pytest.approx(pt.metrics.dc1, rel=1e-8, abs=1e-12)
        assert d.meshes["mesh_dlc"][i, 0] == pytest.approx(pt.metrics.dlc, rel=1e-8)
        assert d.meshes["mesh_impact"][i, 0] == pt.metrics.impact
        stage2 = mesh_metrics(base.replace(omega=pt.lam), pt.x, period)[1]
        assert d.meshes["mesh_dlc"][i, 1] == stage2.kv and d.meshes["mesh_label"][i, 1] == f"{stage2.impact}/{period}"
    save_diagram(d, tmp_path / "d.nc")
    save_diagram(d, tmp_path / "d.csv")
    ds = xr.open_dataset(tmp_path / "d.nc")
    assert ds["mesh_dlc"].dims == ("point", "mesh") and ds["mesh"].values.tolist() == ["stage1", "stage2"]
    assert ds["mesh_peak_force"].attrs["units"] == "N"
    np.testing.assert_array_equal(ds["mesh_dc2"].values, d.meshes["mesh_dc2"])
    header = (tmp_path / "d.csv").read_text().splitlines()[0].split(",")
    assert "mesh_dlc_stage1" in header and "mesh_dlc_stage2" in header
    _the_figure_draws_every_mesh(d, points)


def _the_figure_draws_every_mesh(d, points):
    """The diagram's figure: a block per mesh titled by its name (section, DC1, DC2, DLC; max |mu|
    once, after stage 1's section), every value the per-mesh record's, in the command's units;
    with ``meshes`` only that mesh, laid out as a pair's diagram."""
    import argparse

    import matplotlib.pyplot as plt

    from geardyn.cli.train import diagram_units
    from geardyn.plots.diagram import draw_train_diagram
    a = d.params.assembly
    fig = draw_train_diagram(d)                                   # --omega: dimensionless
    assert len(fig.axes) == 9 and "stage1: the mesh of pinion1 and wheel1" in fig.axes[0].get_title()
    assert fig.axes[5].get_title().startswith("stage2: the mesh of pinion2 and wheel2, b_stage2 = ")
    assert [ax.get_ylabel() for ax in fig.axes[6:]] == ["DC1\nstage2", "DC2\nstage2", "DLC\nstage2"]
    drawn = lambda ax: np.concatenate([ln.get_ydata() for ln in ax.get_lines()  # noqa: E731
                                       if len(ln.get_xdata()) > 1])
    branch = [pt.x[1] for _, pt in points]                       # stage 2's deflection at the section
    assert sorted(drawn(fig.axes[5])) == pytest.approx(sorted(branch), rel=1e-15)
    assert sorted(drawn(fig.axes[8])) == pytest.approx(sorted(d.meshes["mesh_dlc"][:, 1]), rel=1e-15)
    assert sorted(drawn(fig.axes[2])) == pytest.approx(sorted(d.meshes["mesh_dc1"][:, 0]), abs=1e-15)
    plt.close(fig)
    units = diagram_units(argparse.Namespace(omega=None), d)      # --speed-rpm: rpm, µm, kN
    fig = draw_train_diagram(d, units, meshes=[1])
    assert [ax.get_ylabel() for ax in fig.axes[1:]] == ["max $|\\mu|$\n(log scale)", "DC1", "DC2",
                                                         "peak mesh force (kN)"]
    assert fig.axes[-1].get_xlim() == pytest.approx((a.speed_rpm(d.lo), a.speed_rpm(d.hi)), rel=1e-12)
    assert fig.axes[-1].get_xlabel() == "motor speed (rpm)"
    assert sorted(drawn(fig.axes[0])) == pytest.approx(sorted(np.array(branch) * a.length * 1e6), rel=1e-15)
    assert sorted(drawn(fig.axes[4])) == pytest.approx(sorted(d.meshes["mesh_peak_force"][:, 1] / 1e3),
                                                       rel=1e-15)
    plt.close(fig)


def test_an_interrupted_train_map_resumes_to_the_uninterrupted_one(tmp_path, capsys):
    """SIGINT after the first line (the test hook of parallel/lines.py), then ``--resume`` with the
    train file and the store only (the grid, options and figure settings are the store's): every
    variable, every mesh's included, equals the map computed in one go; a changed axis typed, or
    another train's file, is refused rather than mixed in."""
    import os
    import subprocess
    import sys

    from geardyn.store.mapstore import open_zarr

    pair = str(EXAMPLES / "pair_as_train.toml")
    argv = ["map", "--train", pair, "--omega", "1.3:1.6:4", "--y", "b_mesh=0.05:0.15:3", "--workers", "1",
            "--no-plot"]
    whole = tmp_path / "whole.zarr"
    assert main([*argv, "--out", str(whole)]) == 0
    cut = tmp_path / "cut.zarr"
    env = {**os.environ, "GEARDYN_TEST_SIGNAL_AFTER": "1:SIGINT"}
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", *argv, "--out", str(cut)], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 130, r.stderr
    assert "1 of 3 lines are saved" in r.stderr
    assert f"finish them with geardyn map --train {pair} --resume --out {cut}" in r.stderr
    assert main([*argv[:4], "1.3:1.7:4", *argv[5:], "--out", str(cut), "--resume"]) == 2   # another grid
    assert main(["map", "--train", str(EXAMPLES / "two_stage.toml"), "--out", str(cut), "--resume"]) == 2
    assert "was made by model" in capsys.readouterr().err
    assert main(["map", "--train", pair, "--workers", "1", "--out", str(cut), "--resume"]) == 0
    assert "started with --no-plot" in capsys.readouterr().out        # as it was begun: no figures
    a, b = open_zarr(whole).load(), open_zarr(cut).load()
    assert set(a.data_vars) == set(b.data_vars) and "mesh_dlc" in a
    for name in a.data_vars:
        assert a[name].equals(b[name]), name
