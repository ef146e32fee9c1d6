"""Every attractor at a point: slow transients, census, basin fractions."""

import dataclasses

import numpy as np
import pytest

from geardyn.analyses import census as census_mod
from geardyn.analyses.attractor import PERIODIC, find_attractor, static_equilibrium
from geardyn.analyses.census import FAILED, CensusOptions, census, initial_box
from geardyn.numerics.integrate import flow
from geardyn.models.params import GearParams
from geardyn.numerics.shooting import shoot
from geardyn.analyses.sweep import MapOptions

#: The state the default map's up-sweep at b = 0.025 hands to Omega = 1.5 (next to an unstable P2).
SWEEP_STATE = [-0.07733317, -0.14280411, 0.07733317, 0.14280411, 0.40844179, -0.53994527]


@pytest.mark.parametrize("x0, max_transient", [(None, 600), (SWEEP_STATE, 600), (SWEEP_STATE, 200)],
                         ids=["equilibrium", "sweep-state", "sweep-short-search"])
def test_a_slow_transient_to_a_stable_p2_is_not_called_quasi_periodic(x0, max_transient):
    """Issue 10 item 4: at b = 0.025, Omega = 1.5 the map's search (600 periods) ends before
    the trajectory settles on a P2 with max|mu| 0.966: from the equilibrium it approaches it
    slowly, from the sweep's state it first spirals away from an unstable P2. Both looked 2/QP,
    also with the short search (200 periods) that the sweep tries after a non-periodic point."""
    p = GearParams(b=0.025, omega=1.5)
    options = dataclasses.replace(MapOptions().attractor_options(), max_transient=max_transient)
    att = find_attractor(p, x0, options=options)
    assert att.kind == PERIODIC and att.period == 2 and att.label == "2/2"
    assert abs(att.floquet.max_modulus - 0.966) < 1e-3
    m = att.metrics
    assert np.allclose([m.dc1, m.dc2, m.dlc], [0.072, 0.353, 5.68], atol=[1e-3, 1e-3, 1e-2])
    # plain integration, no Newton: 4000 periods from the static equilibrium end on that orbit
    start = static_equilibrium(p) if x0 is None else x0
    end = flow(p, start, 4000).raise_on_failure().end
    orbit = flow(p, att.state, 2).strobe[:2]
    assert np.min(np.max(np.abs(orbit - end), axis=1)) < 1e-6


# -- census at a point ------------------------------------------------------------------------



def _on_orbit(p, att, x, periods):
    """Distance from the end of a plain integration of ``periods`` from x to the orbit."""
    end = flow(p, x, periods).raise_on_failure().end
    return np.min(np.max(np.abs(att.strobe - end), axis=1))


@pytest.fixture(scope="module")
def coexisting():
    """b = 0.2, Omega = 1.36: a single-sided and a double-sided P2 coexist."""
    p = GearParams(b=0.2, omega=1.36)
    return p, census(p, options=CensusOptions(samples=16))


def test_census_finds_both_coexisting_p2_orbits_as_shooting_does(coexisting):
    p, c = coexisting
    assert sorted(a.label for a in c.attractors) == ["1/2", "2/2"]
    for i, m in enumerate(c.members):
        att = m.attractor
        shot = shoot(p, att.state + 1e-3, 2)           # Newton from a perturbed state
        assert shot.success and shot.floquet.stable
        assert np.max(np.abs(shot.state - att.state)) < 1e-8
        # a start counted for it really goes there (plain integration, no proximity shortcut)
        first = int(np.flatnonzero(c.reached == i)[-1])
        assert _on_orbit(p, att, c.starts[first], 1500) < 1e-6
    assert c.failed == 0
    f = np.array([m.basin_fraction for m in c.members])
    se = np.array([m.basin_stderr for m in c.members])
    assert np.all(f > 0) and abs(f.sum() - 1) <= max(np.sqrt(np.sum(se ** 2)), 1e-12)


def test_census_inside_the_p1_p2_hysteresis_window():
    """b = 0.1: `geardyn diagram` reports the P2 fold at Omega 1.3292 and the P1 fold at 1.3434;
    between them the stable P1 and P2 coexist."""
    p = GearParams(b=0.1, omega=1.335)
    c = census(p, options=CensusOptions(samples=16))
    assert sorted((a.period, a.label) for a in c.attractors) == [(1, "0/1"), (2, "2/2")]
    for att in c.attractors:
        shot = shoot(p, att.state + 1e-3, att.period)
        assert shot.floquet.stable and np.max(np.abs(shot.state - att.state)) < 1e-8
    assert sum(m.hits for m in c.members) == 16


def test_every_sample_reaches_the_single_attractor():
    p = GearParams(b=0.1, omega=1.0)
    c = census(p, options=CensusOptions(samples=16))
    (m,) = c.members
    assert m.attractor.label == "0/1" and m.hits == 16 and m.basin_fraction == 1.0
    assert max(_on_orbit(p, m.attractor, x, 600) for x in c.starts[[1, 8, -1]]) < 1e-6


def test_proximity_mapping_matches_full_identification_and_saves_searches(coexisting, monkeypatch):
    """Without the proximity shortcut every start is identified by a full search; the basin
    counts must be the same within the sampling error, with far fewer searches."""
    p, fast = coexisting
    calls = []
    real = census_mod.find_attractor
    monkeypatch.setattr(census_mod, "find_attractor", lambda *a, **k: calls.append(1) or real(*a, **k))
    slow = census(p, options=CensusOptions(samples=16, proximity=False))
    assert len(calls) == len(slow.starts)
    by_label = {m.attractor.label: m for m in slow.members}
    for m in fast.members:
        ref = by_label[m.attractor.label]
        assert abs(m.basin_fraction - ref.basin_fraction) <= 2 * max(ref.basin_stderr, 1 / 16)
    calls.clear()
    census(p, options=CensusOptions(samples=16))
    assert len(calls) <= 4


def test_census_repeats_and_the_box_is_as_large_as_the_issue_asks():
    p = GearParams(b=0.1, omega=1.0)
    lo, hi = initial_box(p)
    assert lo[4] <= -1 and hi[4] >= 1.5 and lo[5] <= -1 and hi[5] >= 1
    a = census(p, options=CensusOptions(samples=8, seed=3))
    b = census(p, options=CensusOptions(samples=8, seed=3))
    assert np.array_equal(a.starts, b.starts) and np.array_equal(a.reached, b.reached)
    assert not np.array_equal(a.starts, census(p, options=CensusOptions(samples=8, seed=4)).starts)
    assert np.all((a.starts[1:] >= lo) & (a.starts[1:] <= hi)) and FAILED not in a.reached


@pytest.mark.parametrize("kw", [dict(samples=0), dict(seed=-1), dict(capture_tol=0.0),
                                dict(confirm=0), dict(max_attractors=0), dict(orbit_reach=0.5),
                                dict(capture_tol=0.5, orbit_reach=2.0)])
def test_bad_census_options_are_refused(kw):
    from geardyn.errors import GeardynError
    with pytest.raises(GeardynError):
        CensusOptions(**kw)


def _settle_by_flows(params, x0, known, options, tol):
    """The proximity loop written in Python with `flow` chunks and NumPy distances: each section
    point in turn, a run per attractor (for an orbit: along its points, contracting over its
    last n periods; a cloud is tested at the chunk's end, over its last ``cloud_confirm``)."""
    pts, starts, radius, ordered = known.packed(options.follow, options.orbit_reach)
    k = len(radius)
    run, at, last, shrink = [0] * k, [0] * k, {}, [0] * k
    y, done = np.asarray(x0, dtype=float), 0
    while done < options.settle and k:
        step = min(options.probe, options.settle - done)
        fl = flow(params, y, step, tol=tol).raise_on_failure()
        y, done = fl.end, done + step
        for j, point in enumerate(fl.strobe[1:], 1):
            for i in range(k):
                lo, hi = starts[i], starts[i + 1]
                d = np.abs(pts[lo:hi] - point).max(axis=1)
                if ordered[i] and run[i] > 0:
                    nxt = lo + (at[i] + 1 - lo) % (hi - lo)
                    if d[nxt - lo] <= radius[i]:
                        run[i], at[i] = run[i] + 1, nxt
                        closer = d[nxt - lo] <= last.get(nxt, np.inf) or d[nxt - lo] <= 1e-2 * radius[i]
                        shrink[i] = shrink[i] + 1 if closer else 0
                        last[nxt] = d[nxt - lo]
                        if run[i] >= options.confirm and shrink[i] >= 2 * (hi - lo):
                            return i, y
                        continue
                if d.min() <= radius[i]:
                    run[i] = 1 if ordered[i] else run[i] + 1
                    at[i] = lo + int(np.argmin(d))
                    last[at[i]], shrink[i] = d.min(), 0
                else:
                    run[i] = 0
                if run[i] >= options.cloud_confirm and not ordered[i] and j == step:
                    return i, y
    return FAILED, y


@pytest.mark.parametrize("probe,confirm,follow,reach", [(5, 3, True, 1.0), (2, 3, True, 1.0),
                                                        (1, 4, True, 1.0), (5, 3, False, 1.0),
                                                        (5, 3, True, 2.0)])
def test_the_kernels_proximity_loop_is_the_flows_bit_for_bit(coexisting, probe, confirm, follow,
                                                             reach):
    """Every Sobol start of a point with two attractors (and one with a single attractor
    known, so some starts are never captured): the same attractor and state, bit for bit."""
    from geardyn.analyses.census import Known, sobol_states
    from geardyn.analyses.census_line import LINE_SETTLE_TOL

    p, c = coexisting
    atts = c.attractors
    options = CensusOptions(samples=16, probe=probe, confirm=confirm, follow=follow,
                            orbit_reach=reach, settle=41)                    # a last chunk of 1
    outcomes = set()
    for known_atts in (atts, atts[:1]):
        known = Known(2e-2)
        for att in known_atts:
            known.add(att)
        for x0 in sobol_states(p, 16, 3):
            hit, y = census_mod.settle(p, x0, known, options, LINE_SETTLE_TOL)
            ref_hit, ref_y = _settle_by_flows(p, x0, known, options, LINE_SETTLE_TOL)
            assert hit == ref_hit and np.array_equal(y, ref_y)
            outcomes.add(hit)
        starts = sobol_states(p, 16, 3)                 # one kernel call for a run of starts
        hits, first = np.full(16, -9, dtype=np.int64), 0
        while first < 16:
            stop, msg, y = census_mod.settle_run(p, starts, first, known, options, LINE_SETTLE_TOL,
                                                 hits)
            for s in range(first, min(stop + 1, 16)):
                assert hits[s] == census_mod.settle(p, starts[s], known, options, LINE_SETTLE_TOL)[0]
            assert msg == "" and (stop == 16 or hits[stop] == FAILED)
            first = stop + 1
    assert outcomes >= {0, 1, FAILED}, outcomes


def test_nearest_distances_by_the_tree_are_the_matrixs_bit_for_bit():
    """The k-d tree's max-norm nearest distances (capture, radius, sameness) are those of the
    full distance matrix, a repeated point included."""
    from geardyn.analyses.census import _distances, _nearest, _spacing

    rng = np.random.default_rng(1)
    for n, m in [(1, 5), (300, 300), (40, 600)]:
        a, b = rng.normal(size=(n, 6)), rng.normal(size=(m, 6))
        assert np.array_equal(_nearest(a, b), _distances(a, b).min(axis=1))
    a = np.vstack([a, a[:1]])
    d = _distances(a, a)
    np.fill_diagonal(d, np.inf)
    assert np.array_equal(_spacing(a), d.min(axis=1)) and _spacing(a)[0] == 0.0


#: The P12 that the default map's up-sweep reaches at b = 0.3 (the grid's 0.30000000000000004),
#: Omega = 1.45: it shadows a coexisting P4 within 0.4 to 1.6 capture radii, out of step.
P12_STATE = [0.00865255563885147, -0.1298284987765578, -0.00865255563885147, 0.1298284987765578,
             0.06502821438807677, -0.12033112550815914]


def test_a_start_on_an_orbit_next_to_a_known_one_is_not_taken_for_it():
    """At b = 0.3, Omega = 1.45 three consecutive section points of the stable P4 lie within the
    capture radius of the P12's points: with only the P12 known, a start on its way to the P4
    was counted for the P12 and the P4 never found. Near an orbit means near its next point:
    a census told the P12 still finds the P4, and long plain runs (benchmarks/census_check.py,
    2000 periods) take 15 of these 16 starts to the P4, 1 to the P12."""
    from geardyn.analyses.census_line import CAPTURE_TOL, LINE_SETTLE_TOL, ORBIT_REACH

    p = GearParams(b=0.30000000000000004, omega=1.45)
    p12 = find_attractor(p, P12_STATE, options=MapOptions().attractor_options())
    assert p12.label == "1/12"
    c = census(p, options=CensusOptions(samples=16, seed=1, capture_tol=CAPTURE_TOL,
                                        orbit_reach=ORBIT_REACH),
               attractors=[p12], settle_tol=LINE_SETTLE_TOL)
    labels = [a.label for a in c.attractors]
    assert labels[0] == "1/12" and "1/4" in labels, labels
    p4 = c.members[labels.index("1/4")]
    assert p4.hits >= 14, [(m.attractor.label, m.hits) for m in c.members]
    for x0 in c.starts[c.reached == labels.index("1/4")][:2]:      # where they really go
        assert _on_orbit(p, p4.attractor, x0, 2000) < 1e-6


def test_the_kernels_capture_by_a_chaotic_cloud_is_the_flows_bit_for_bit():
    """A non-periodic attractor (b = 0.2, Omega = 1.4, chaotic: `find_attractor`'s docstring)
    captures at a chunk's end: the kernel and the loop written with flows agree on every
    start, and some are captured."""
    from geardyn.analyses.attractor import CHAOTIC, Attractor
    from geardyn.analyses.census import Known, sobol_states
    from geardyn.analyses.census_line import LINE_SETTLE_TOL
    from geardyn.numerics.metrics import metrics_from_stats

    p = GearParams(b=0.2, omega=1.4)
    on = flow(p, static_equilibrium(p), 100).raise_on_failure().end
    cloud = flow(p, on, 300, stats=True).raise_on_failure()
    att = Attractor(CHAOTIC, CHAOTIC, cloud.end, metrics_from_stats(p, cloud.stats), cloud.strobe[1:])
    known = Known(2e-2)
    known.add(att)
    options = CensusOptions(samples=8, settle=61)       # 33 points in the cloud, a last chunk of 1
    hits = set()
    for x0 in sobol_states(p, 8, 5):
        hit, y = census_mod.settle(p, x0, known, options, LINE_SETTLE_TOL)
        assert (hit, y.tolist()) == tuple(map(lambda v: v.tolist() if hasattr(v, "tolist") else v,
                                              _settle_by_flows(p, x0, known, options, LINE_SETTLE_TOL)))
        hits.add(hit)
    assert 0 in hits, hits



#: A section point of the chaotic attractor that the 41 x 21 census map carries to b = 0.3,
#: Omega = 1.375 (the first of its cloud there).
CLOUD_STATE = [-0.20281087936005499, -0.16568726855274113, 0.20281087936005499, 0.16568726855274113,
               0.7174819975931187, -0.8590408159832668]


def test_a_start_on_an_orbit_that_lies_partly_in_a_chaotic_cloud_is_not_taken_for_it():
    """At b = 0.3, Omega = 1.375 (the 41 x 21 map's point) a stable P6 coexists with the chaotic
    attractor, and three of its six points lie in the cloud: the start that long plain runs take
    to the P6 (the 10th of the map's 16, benchmarks/census_check.py) was counted for the cloud
    when a chunk ended on those three, and the census map lost the P6. A cloud credits a start
    only after more consecutive points in it than any orbit's period: the other starts still
    go to the cloud, that one is not captured, and the census finds the P6 from it."""
    from geardyn.analyses.attractor import CHAOTIC, Attractor
    from geardyn.analyses.census import Known, sobol_states
    from geardyn.analyses.census_line import CAPTURE_TOL, LINE_SETTLE_TOL, point_seed
    from geardyn.numerics.metrics import metrics_from_stats

    b, omega = 0.30000000000000004, 1.375
    p = GearParams(b=b, omega=omega)
    fl = flow(p, CLOUD_STATE, 299, stats=True).raise_on_failure()
    cloud = Attractor(CHAOTIC, CHAOTIC, fl.end, metrics_from_stats(p, fl.stats), fl.strobe)
    options = CensusOptions(samples=10, seed=point_seed(0, b, omega), capture_tol=CAPTURE_TOL,
                            search=MapOptions().attractor_options())
    assert options.cloud_confirm == 33
    known = Known(CAPTURE_TOL)
    known.add(cloud)
    x0 = sobol_states(p, 10, options.seed)
    hits = [census_mod.settle(p, x, known, options, LINE_SETTLE_TOL)[0] for x in x0]
    assert hits == [0] * 9 + [FAILED], hits
    c = census(p, options=options, attractors=[cloud], settle_tol=LINE_SETTLE_TOL)
    labels = [a.label for a in c.attractors]
    assert labels == ["2/CH", "2/6"] and c.reached[c.n_seeds + 9] == 1, (labels, c.reached)
    assert _on_orbit(p, c.attractors[1], x0[9], 2000) < 1e-6      # where it really goes
