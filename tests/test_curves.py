"""Two-parameter bifurcation curves: conditions, one-parameter consistency, the map, the CLI.

One module-scoped computation of the curves of a small part of the plane
(Omega 1.44..1.56, b 0..0.2, max period 2, seeding diagrams at b = 0.05,
0.15 and Omega = 1.47, 1.53) serves every test, to keep the suite short.
Each check is independent of the corrector: a fresh `shoot` and `floquet`
(or `flow` statistics) at the curve's parameters, `continue_orbits` on
lines not used as seeds, a CPNF map.
"""

import json

import numpy as np
import pytest

from conftest import assert_crossings_agree

from geardyn import GearParams, flow, models, orbit_metrics, shoot
from geardyn.cli import main
from geardyn.batch.curves import compute_curves
from geardyn.analyses.curves import (CurveOptions, CurveProblem, bordered, continue_curve, find_curves, line_crossings,
                                     second_compound)
from geardyn.analyses.curves.conditions import _grazing_slot
from geardyn.store.curves import curves_dataset, curves_record, load_curves, save_curves
from geardyn.analyses.curves_check import explained_fraction
from geardyn.analyses.diagram import continue_orbits
from geardyn.errors import GeardynError
from geardyn.batch.maps import compute_map

BOX = ((1.44, 1.56), (0.0, 0.2))
SEED_B, SEED_OMEGA = (0.05, 0.15), (1.47, 1.53)
MAX_PERIOD = 2
P = GearParams()


@pytest.fixture(scope="module")
def found():
    curves, _ = find_curves(P, ("omega", "b"), BOX, max_period=MAX_PERIOD,
                                seed_values=(SEED_B, SEED_OMEGA))
    return curves


@pytest.fixture(scope="module")
def dataset(found):
    return curves_dataset([c for c, _ in found], P, ("omega", "b"), BOX)


def test_second_compound_has_the_pair_products():
    rng = np.random.default_rng(1)
    M = rng.normal(size=(6, 6))
    mu = np.linalg.eigvals(M)
    prods = np.sort_complex(np.array([mu[i] * mu[j] for i in range(6) for j in range(i + 1, 6)]))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(second_compound(M))), prods, atol=1e-10)


def test_bordered_condition_vanishes_exactly_at_singular_matrices():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(6, 6))
    u, s, vt = np.linalg.svd(A)
    s[-1] = 0.0
    sing = u @ np.diag(s) @ vt
    b, c = rng.normal(size=6), rng.normal(size=6)
    assert abs(bordered(sing, b, c)[0]) < 1e-12
    assert abs(bordered(A, b, c)[0]) > 1e-3


def test_curve_problem_refuses_bad_input():
    with pytest.raises(GeardynError, match="kind"):
        CurveProblem(P, ("omega", "b"), 1, "Hopf")
    with pytest.raises(GeardynError, match="two different"):
        CurveProblem(P, ("omega", "omega"), 1, "PD")
    with pytest.raises(GeardynError, match="grazing test"):
        _grazing_slot("x7min-b", models.get("gear6"))
    with pytest.raises(GeardynError, match="ds_min"):
        CurveOptions(ds=1.0, ds_max=0.1)


def test_the_box_has_every_kind_of_curve(dataset):
    kinds = set(dataset["type"].values)
    assert {"PD", "SN", "grazing"} <= kinds
    assert "PD-grazing" in set(dataset["codim2_type"].values)


def test_fold_curve_ends_in_cusps():
    """The period-2 fold pair near Omega 1.40 at b = 0.1 is one curve between two cusps: at each
    the fold curve turns back in the plane, and a fresh shot there has a multiplier +1."""
    # the period-2 orbit at Omega 1.3915 (b = 0.1), from the b = 0.1 diagram
    d = continue_orbits(P.replace(b=0.1), "omega", 1.3915, 1.42, period=2,
                        guess=[-0.153, -0.1973, 0.153, 0.1973, 0.3127, -0.2385], max_period=2)
    sn = [bf for bf in d.bifurcations if bf.type == "SN" and bf.period == 2]
    assert sn
    problem = CurveProblem(P, ("omega", "b"), 2, "SN")
    curve = continue_curve(problem, np.concatenate([sn[0].state, [sn[0].value, 0.1]]),
                           ((1.3, 1.6), (0.0, 0.2)))
    assert curve.ends == ["cusp", "cusp"]
    cusps = [q for q in curve.codim2 if q.type == "cusp"]
    assert len(cusps) == 2
    for q in cusps:
        assert _check_point("SN", None, 2, q.z) < 1e-7
    ends = curve.parameters()[[0, -1]]
    assert np.allclose(ends, [q.z[6:] for q in cusps], atol=1e-9) or \
        np.allclose(ends[::-1], [q.z[6:] for q in cusps], atol=1e-9)


def _check_point(kind, test, period, z):
    """The defining condition at z, from a fresh shot and its multipliers (or flow statistics)."""
    p = P.replace(omega=float(z[6]), b=float(z[7]))
    shot = shoot(p, z[:6], period)
    assert shot.success, shot.message
    mu = shot.floquet.multipliers
    if kind == "PD":
        return np.min(np.abs(mu + 1.0))
    if kind == "SN":
        return np.min(np.abs(mu - 1.0))
    if kind == "NS":
        cx = mu[np.abs(mu.imag) > 1e-6]
        return np.min(np.abs(np.abs(cx) - 1.0))
    # docs/model.md's surfaces x5 = +b / -b, touched by the orbit's located extremum of x5
    met = orbit_metrics(p, shot.state, period)
    extremum = {"min": met.contact_min, "max": met.contact_max}[test[2:5]]
    assert test[:2] == "x5"
    return abs(extremum - (p.b if test[5:] == "-b" else -p.b))


def test_every_sampled_point_satisfies_its_condition(found):
    worst = {}
    for curve, _ in found:
        idx = np.unique(np.linspace(0, len(curve.points) - 1, 4).astype(int))
        for k in idx:
            err = _check_point(curve.kind, curve.test, curve.period, curve.points[k].ev.z)
            worst[curve.kind] = max(worst.get(curve.kind, 0.0), err)
    assert set(worst) == {"PD", "SN", "grazing"}
    for kind, err in worst.items():
        assert err < (1e-9 if kind == "grazing" else 1e-8), (kind, err)


def test_p1_period_doubling_curve_is_vertical_without_back_contact(found):
    """In single-sided contact the dynamics of x5 - b do not depend on b (docs/model.md section 3)."""
    pd1 = [c for c, _ in found if c.kind == "PD" and c.period == 1
           and np.any(np.abs(c.parameters()[:, 0] - 1.5277529) < 1e-6)]
    assert pd1
    checked = 0
    for curve in pd1:
        for cp in curve.points:
            z = cp.ev.z
            p = P.replace(omega=z[6], b=z[7])
            st = flow(p, z[:6], 1, stats=True).stats
            if st[1] == 0.0:                 # no time with x5 < -b
                assert abs(z[6] - 1.5277529) < 1e-7, z[6:]
                checked += 1
    assert checked >= 5
    # and below the PD-grazing point (back-side contact) the curve does depend on b
    back = [cp.ev.z for c in pd1 for cp in c.points
            if flow(P.replace(omega=cp.ev.z[6], b=cp.ev.z[7]), cp.ev.z[:6], 1, stats=True).stats[1] > 0]
    assert back and max(abs(z[6] - 1.5277529) for z in back) > 1e-3


def test_neimark_sacker_curve_satisfies_its_condition():
    """An NS curve of period-2 orbits (b near 0.15), seeded from its diagram, checked by fresh shots."""
    d = continue_orbits(P.replace(b=0.15), "omega", 1.30, 1.40, max_period=2)
    ns = [bf for bf in d.bifurcations if bf.type == "NS"]
    assert ns
    bf = ns[0]
    problem = CurveProblem(P, ("omega", "b"), bf.period, "NS", options=CurveOptions(max_points=6))
    curve = continue_curve(problem, np.concatenate([bf.state, [bf.value, 0.15]]),
                           ((1.30, 1.40), (0.1, 0.2)))
    assert len(curve.points) >= 5
    bs = curve.parameters()[:, 1]
    assert bs.max() - bs.min() > 1e-3                 # it does move in b
    for cp in curve.points[::2]:
        assert _check_point("NS", None, bf.period, cp.ev.z) < 1e-8


@pytest.mark.parametrize("b0", [0.03, 0.1, 0.18])
def test_curves_agree_with_one_parameter_diagrams(found, b0):
    """PD, SN and NS points of continue_orbits at b0 (not a seed) lie on the curves within 1e-6
    in Omega, and every such curve crossing b = b0 is located by continue_orbits (from the
    attractor at the range start or from the period-1 orbit)."""
    # from the attractor at the range start and from the period-1 orbit, which that attractor
    # (period 2 inside the bubble) does not lead to
    diagrams = [continue_orbits(P.replace(b=b0), "omega", *BOX[0], max_period=MAX_PERIOD, **start)
                for start in ({}, {"period": 1})]
    located = [(bf.type, bf.period, bf.value) for d in diagrams for bf in d.bifurcations
               if bf.type in ("PD", "SN", "NS") and bf.period <= MAX_PERIOD]   # the curves' scope
    crossings = [(c.kind, c.period, cp.ev.z[6]) for c, problem in found if c.kind != "grazing"
                 for cp in line_crossings(problem, c, 1, b0)]
    assert located and crossings
    assert_crossings_agree(located, crossings, BOX[0])


def test_the_curves_explain_the_map(dataset):
    mp = compute_map(P, (*BOX[0], 25), (*BOX[1], 21), workers=1, progress=False)
    frac, n, missed = explained_fraction(mp, dataset, MAX_PERIOD)
    assert n >= 20
    assert frac >= 0.95, missed


def test_files_json_and_figure(dataset, tmp_path):
    nc = save_curves(dataset, tmp_path / "c.nc")
    back = load_curves(nc)
    assert back.sizes == dataset.sizes
    assert np.array_equal(back["omega"].values, dataset["omega"].values, equal_nan=True)
    rec = json.loads(save_curves(dataset, tmp_path / "c.json").read_text())
    assert len(rec["curves"]) == dataset.sizes["curve"]
    first = rec["curves"][0]
    assert set(first) >= {"type", "period", "surface", "points", "codim2"}
    assert rec == json.loads(json.dumps(curves_record(dataset)))
    assert dataset["omega"].attrs["long_name"] and dataset["b"].attrs["units"] == "1"

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from geardyn.plots.curves import draw_curves
    fig, ax = plt.subplots()
    draw_curves(ax, dataset)
    assert len(ax.lines) == dataset.sizes["curve"] + dataset.sizes["codim2"]
    plt.close(fig)


def test_map_plot_with_curves(dataset, tmp_path, capsys):
    mp = compute_map(P, (*BOX[0], 5), (*BOX[1], 3), store=tmp_path / "m.zarr", workers=1,
                     progress=False)
    assert mp.sizes["omega"] == 5
    save_curves(dataset, tmp_path / "c.nc")
    assert main(["plot", str(tmp_path / "m.zarr"), "--figures", str(tmp_path / "fig"),
                 "--curves", str(tmp_path / "c.nc")]) == 0
    assert (tmp_path / "fig" / "ip.png").exists()


@pytest.mark.parametrize("argv, fragment", [
    (["curves", "--out", "x.txt"], "--out: use a .nc"),
    (["curves", "--seeds", "0"], "--seeds must be >= 1"),
    (["curves", "--omega", "2:1"], "--omega: need START < STOP"),
    (["curves", "--fm", "0.1:0.2", "--omega", "1:2", "--b", "0:0.5"], "two parameters"),
    (["plot", "nowhere.zarr", "--curves", "missing.nc"], "missing.nc"),
])
def test_curves_cli_bad_input(capsys, argv, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("geardyn: error:") and fragment in err[0], err


def test_two_workers_find_the_curves_of_one_bit_for_bit(found):
    """The diagrams and the curves on a pool of two (curves computed ahead of their turn, kept in
    the seeds' order): the same curves in the same order, every point bit for bit."""
    two, notes = find_curves(P, ("omega", "b"), BOX, max_period=MAX_PERIOD, seed_values=(SEED_B, SEED_OMEGA),
                             workers=2)
    assert notes == []
    assert [(c.kind, c.period, c.test, c.ends) for c, _ in two] == [(c.kind, c.period, c.test, c.ends)
                                                                      for c, _ in found]
    for (a, _), (b, _) in zip(found, two):
        assert np.array_equal(a.states(), b.states()) and np.array_equal(a.parameters(), b.parameters())
        assert [(q.type, q.z.tolist()) for q in a.codim2] == [(q.type, q.z.tolist()) for q in b.codim2]


def test_curves_cli_json_two_workers_same_as_one(capsys, tmp_path):
    out = tmp_path / "c.nc"
    assert main(["curves", "--omega", "1.52:1.535", "--b", "0.06:0.1", "--max-period", "1",
                 "--seeds", "1", "--workers", "2", "--json", "--out", str(out),
                 "--plot", str(tmp_path / "c.png")]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    pd = [c for c in rec["curves"] if c["type"] == "PD" and c["period"] == 1]
    assert pd and all(abs(w - 1.5277529) < 1e-6 for w, _ in pd[0]["points"])
    two = load_curves(out)
    assert two.sizes["curve"] == len(rec["curves"])
    one = compute_curves(P, (1.52, 1.535), (0.06, 0.1), max_period=1, seeds=1, workers=1)
    for var in ("omega", "b", "state", "type", "period"):
        assert np.array_equal(one[var].values, two[var].values, equal_nan=var in ("omega", "b", "state"))


#: Points of the default plane's P4 and P8 grazing curves x5min+b near their ends (x, Omega, b).
P4_GRAZING = [0.03316286800342628, -0.09084796174221643, -0.0331628680034257, 0.09084796174221714,
              0.0764330154456054, -0.07782662150239908, 1.5051452192139305, 0.09374589593934068]
P8_GRAZING = [0.031255409308307, -0.12666977780267874, -0.031255409308306926, 0.12666977780267896,
              0.20855392812779938, -0.1389768736208228, 1.4438164086923628, 0.17250891995092765]


@pytest.mark.parametrize("period, z, kind", [(4, P4_GRAZING, "SN-grazing"), (8, P8_GRAZING, "PD-grazing")])
def test_an_sn_test_on_a_grazing_curve_is_the_half_period_orbits_pd_only_where_that_orbit_has_minus_one(
        period, z, kind):
    """Both curves end at a point where the orbit's SN test vanishes. The P8 curve ends where it
    leaves the P4 orbit at that orbit's PD (its +1 is the P4's -1 squared): a PD-grazing of the
    P4 orbit. The P4 curve ends at a fold-grazing of its own, 7e-5 from the P2 orbit's
    PD-grazing: an SN-grazing. Each is checked by fresh shots of both periods at the point."""
    problem = CurveProblem(P, ("omega", "b"), period, "grazing", "x5min+b", options=CurveOptions(max_points=4))
    curve = continue_curve(problem, np.array(z), ((1.0, 2.0), (0.0, 0.5)))
    assert [c.type for c in curve.codim2] == [kind], [(c.type, c.detail) for c in curve.codim2]
    zc = curve.codim2[0].z
    p = GearParams(omega=zc[-2], b=zc[-1])
    full, half = shoot(p, zc[:-2], period), shoot(p, zc[:-2], period // 2)
    assert full.success and half.success
    assert np.min(np.abs(full.floquet.multipliers - 1.0)) < 1e-6        # the SN test vanishes
    to_minus_one = np.min(np.abs(half.floquet.multipliers + 1.0))
    if kind == "PD-grazing":
        assert to_minus_one < 1e-5 and "PD of the period-4 orbit" in curve.codim2[0].detail
    else:
        assert to_minus_one > 1e-2
