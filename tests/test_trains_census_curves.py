"""A train's census map and curves per mesh (docs/trains.md, "Maps of a train", "Curves of a train").

- the pair as a one-mesh train gives the pair's census map: the number of attractors, each
  attractor's motion, impact state, DC1, DC2 and DLC, the worst cases (1e-8), and its one mesh's
  ``mesh_worst_*`` / ``mesh_att_*`` are those of the stage-1 variables (1e-8); ``plot`` draws
  the mesh's census maps and the number of attractors once;
- every mesh of a two-stage census point is `mesh_metrics` of its attractor;
- a two-stage census map end to end: every mesh's worst case is its worst attractor's, stage 1's
  per-mesh numbers are the census's own (1e-8), and the sweep's attractor is among the census's;
- a grazing curve of the two-stage reducer's stage 2 in the (Omega, fm) plane, named by its mesh
  in the store and the legend: at every point of it the orbit's minimum stage-2 deflection, from
  a new flow, is the backlash b_stage2 (1e-8).
"""

from pathlib import Path

import numpy as np
import pytest

from geardyn.analyses.mapline import Axis
from geardyn.analyses.sweep import MapOptions
from geardyn.batch.maps import compute_map
from geardyn.cli.main import main
from geardyn.models import train as T
from geardyn.physical.gearfile import read_pair
from geardyn.physical.trainfile import Train

EXAMPLES = Path(__file__).parents[1] / "examples"
CENSUS = MapOptions(census=3, max_attractors=3)
#: at b = 0.2: a period-2 attractor at Omega = 1.2, period-1 ones at 1.35 and 1.5 (one each: a
#: small census, 3 Sobol states a point)
OMEGAS, LINE = (1.2, 1.5, 3), (0.2, 0.2, 1)


@pytest.fixture(scope="module")
def census_maps(tmp_path_factory):
    gp = read_pair(EXAMPLES / "pair.toml").params()
    tp = T.load(Train.from_toml(EXAMPLES / "pair_as_train.toml")).params_class()
    pair = compute_map(gp, Axis("omega", *OMEGAS), Axis("b", *LINE), options=CENSUS, workers=1, progress=False)
    store = tmp_path_factory.mktemp("census") / "t.zarr"
    train = compute_map(tp, Axis("omega", *OMEGAS), Axis("b_mesh", *LINE), options=CENSUS, workers=1,
                        progress=False, store=store)
    return pair, train, store


def test_the_pair_as_a_train_census_map_is_the_pairs(census_maps):
    pair, train, _ = census_maps
    assert pair["att_motion"].values[0, 0, :, 0].tolist() == ["P2", "P1", "P1"]
    np.testing.assert_array_equal(train["n_attractors"].values, pair["n_attractors"].values)
    for name in ("att_motion", "att_period", "att_impact", "worst_impact"):
        np.testing.assert_array_equal(train[name].values, pair[name].values, err_msg=name)
    # the basins too (every start reaches the one attractor here; with coexisting attractors the
    # train's Sobol states, in its own order of the state components, would sample them otherwise)
    for name in ("att_dc1", "att_dc2", "att_dlc", "worst_dlc", "worst_dc1", "att_basin", "att_basin_se"):
        np.testing.assert_allclose(train[name].values, pair[name].values, rtol=1e-8, atol=1e-12, err_msg=name)
    one = train.sel(mesh="mesh")
    assert train["mesh_att_dlc"].dims == ("sweep", "b_mesh", "omega", "attractor", "mesh")
    assert train["mesh_worst_peak_force"].attrs["units"] == "N"
    np.testing.assert_array_equal(one["mesh_worst_impact"].values, pair["worst_impact"].values)
    np.testing.assert_array_equal(one["mesh_att_impact"].values, pair["att_impact"].values)
    periodic = pair["att_period"].values > 0          # a non-periodic attractor: over 64 periods, not its window
    for mesh, name in (("mesh_att_dc1", "att_dc1"), ("mesh_att_dc2", "att_dc2"), ("mesh_att_dlc", "att_dlc")):
        np.testing.assert_allclose(one[mesh].values[periodic], pair[name].values[periodic], rtol=1e-8,
                                   atol=1e-12, err_msg=mesh)
    if periodic.all(axis=-1).all():
        np.testing.assert_allclose(one["mesh_worst_dlc"].values, pair["worst_dlc"].values, rtol=1e-8)
        np.testing.assert_allclose(one["mesh_worst_dc1"].values, pair["worst_dc1"].values, rtol=1e-8, atol=1e-12)


def test_plot_draws_each_meshs_census(census_maps, tmp_path):
    from geardyn.cli.map import map_figure_names
    from geardyn.store.mapstore import load_map
    from geardyn.store.trains import mesh_view
    _, train, store = census_maps
    view = mesh_view(train, "mesh")
    np.testing.assert_array_equal(view["worst_dlc"].values, train["mesh_worst_dlc"].sel(mesh="mesh").values)
    np.testing.assert_array_equal(view["att_dlc"].values, train["mesh_att_dlc"].sel(mesh="mesh").values)
    from geardyn.explore.store import map_variables
    assert {"n_attractors", "worst_impact", "worst_dlc"} <= set(map_variables(view))   # explore --mesh's maps
    # the explorer's attractor table of the mesh view gives each attractor's K_v and its peak force in kN
    from geardyn.explore.orbit import pixel, stored_attractors
    b, w = float(view["b_mesh"].values[0]), float(view["omega"].values[0])
    rows = stored_attractors(pixel(view, "up", b, w))
    at = train.sel(sweep="up", b_mesh=b, omega=w, mesh="mesh")
    assert [a.kv for a in rows] == at["mesh_att_dlc"].values[:len(rows)].tolist()
    assert [a.force_kn for a in rows] == (at["mesh_att_peak_force"].values[:len(rows)] / 1e3).tolist()
    assert all(f"K_v {a.kv:.3f}" in a.words() and "kN" in a.words() for a in rows)
    assert main(["plot", str(store), "--figures", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(map_figure_names("up", "png", True, meshes=("mesh",)))
    assert {"worst_impact_mesh.png", "worst_dlc_mesh.png", "n_attractors.png"} <= set(names)
    assert "mesh_worst_dlc" in load_map(store)


@pytest.fixture(scope="module")
def reducer():
    """The two-stage reducer with stage 1 and the wheel-2 bearing linear (no clearance): stage 2
    alone separates, at light load (fm about 0.027 at 6000 rpm)."""
    model = T.load(Train.from_toml(EXAMPLES / "two_stage.toml"), str(EXAMPLES / "two_stage.toml"))
    base = model.params_class(b_stage1=0.0, b_wheel2=0.0)
    return base.replace(omega=base.assembly.omega(6000.0), fm=0.03)


def test_every_mesh_of_a_census_point_is_its_attractors_own(reducer):
    from geardyn.analyses.attractor import find_attractor
    from geardyn.analyses.census import Census, Member
    from geardyn.analyses.train import mesh_census, mesh_metrics
    p = reducer.replace(fm=0.02)                    # stage 2 single-sided, stage 1 in contact
    att = find_attractor(p)
    census = Census(p, (Member(att, 3, 1, 4),), np.zeros((5, 26)), np.zeros(5, dtype=int), 1)
    out = {"att_motion": np.full((1, 2), ""), "status": np.zeros(1, dtype=np.int8), "message": np.full(1, "")}
    fields = mesh_census([census], out, MapOptions())
    mm = mesh_metrics(p, att.state, att.period)
    assert [m.impact for m in mm] == [0, 1] and fields["mesh_att_impact"][0].tolist() == [[0, 1], [-1, -1]]
    for m in range(2):
        assert fields["mesh_att_dlc"][0, 0, m] == fields["mesh_worst_dlc"][0, m] == mm[m].kv
        assert fields["mesh_att_dc1"][0, 0, m] == fields["mesh_worst_dc1"][0, m] == mm[m].dc1
        assert fields["mesh_worst_peak_force"][0, m] == mm[m].peak_force_n
    assert np.isnan(fields["mesh_att_dc2"][0, 1]).all()


def test_a_two_stage_census_map_keeps_every_meshs_attractors(tmp_path):
    model = T.load(Train.from_toml(EXAMPLES / "two_stage.toml"), str(EXAMPLES / "two_stage.toml"))
    p = model.params_class()
    w = p.assembly.omega(12000.0)                   # stage 1 impacts on both flanks, stage 2 in contact
    ds = compute_map(p, Axis("omega", w, w, 1), Axis("b_stage1", 0.1, 0.1, 1), options=CENSUS, workers=1,
                     progress=False, store=tmp_path / "t.zarr").isel(sweep=0, b_stage1=0, omega=0)
    assert ds["mesh"].values.tolist() == ["stage1", "stage2"]
    n = int(ds["n_attractors"])
    motion = ds["att_motion"].values
    assert n >= 1 and all(motion[:n]) and not any(motion[n:])
    att, worst = ds["mesh_att_impact"].values[:n], ds["mesh_worst_impact"].values
    assert worst.tolist() == att.max(axis=0).tolist() and worst.tolist() == [2, 0]
    np.testing.assert_array_equal(ds["mesh_worst_dlc"].values, ds["mesh_att_dlc"].values[:n].max(axis=0))
    np.testing.assert_array_equal(att[:, 0], ds["att_impact"].values[:n])       # stage 1 is the census's contact
    np.testing.assert_allclose(ds["mesh_att_dlc"].values[:n, 0], ds["att_dlc"].values[:n], rtol=1e-8)
    labels = [f"{i}/{m[1:] if m.startswith('P') else m}" for i, m in zip(ds["att_impact"].values[:n], motion[:n])]
    assert str(ds["label"].values) in labels                # the sweep's attractor is one of them
    assert float(np.nansum(ds["att_basin"].values)) <= 1.0 + 1e-12


def test_a_grazing_curve_of_stage_2_is_named_and_is_a_grazing(reducer, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from geardyn.batch.curves import compute_curves
    from geardyn.kernel import layout as KL
    from geardyn.numerics.integrate import flow
    from geardyn.plots.curves import draw_curves
    from geardyn.store.curves import curves_record, load_curves, save_curves

    w = reducer.omega
    cv = compute_curves(reducer, (w - 1e-3, w + 1e-3), (0.0256, 0.027), names=("omega", "fm"), seeds=1,
                        max_period=1, seed_values=([], [w]))      # one diagram, along fm at 6000 rpm
    assert cv["type"].values.tolist() == ["grazing"]
    assert (cv["surface"].values[0], cv["grazed"].values[0]) == ("+b_stage2", "mesh stage2")
    assert cv["test"].values[0] == "mesh.stage2min-b_stage2"       # min x_stage2 = b_stage2
    k = int(cv["npoints"].values[0])
    assert k >= 2
    for i in range(k):
        p = reducer.replace(omega=float(cv["omega"].values[0, i]), fm=float(cv["fm"].values[0, i]))
        fl = flow(p, cv["state"].values[0, i], 1, stats=True)
        assert fl.stats[KL.extremum_slot(1, "min")] == pytest.approx(p.b_stage2, abs=1e-8)
        assert fl.stats[KL.extremum_slot(0, "min")] > 0.01          # stage 1 stays in contact
    assert 0.0255 < cv["fm"].values[0, :k].min() and cv["fm"].values[0, :k].max() < 0.0275
    assert (cv["mesh_impact"].values[0, :k, 0] == 0).all() and cv["mesh"].values.tolist() == ["stage1", "stage2"]
    from geardyn.cli.curves import curves_table
    assert "grazing +b_stage2 (mesh stage2) P1" in curves_table(cv)
    save_curves(cv, tmp_path / "c.nc")
    assert load_curves(tmp_path / "c.nc")["grazed"].values.tolist() == ["mesh stage2"]
    assert curves_record(cv)["curves"][0]["grazed"] == "mesh stage2"
    fig, ax = plt.subplots(layout="constrained")
    draw_curves(ax, cv)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == [r"grazing $x_{\rm stage2} = b_{\rm stage2}$ (mesh stage2)"]
    plt.close(fig)
    from geardyn.plots.curves import _model_words     # the title names the file, not the model's digest
    assert _model_words(load_curves(tmp_path / "c.nc").attrs) == "train two_stage.toml"
