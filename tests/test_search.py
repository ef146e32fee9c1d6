"""The attractor search in the kernel against the Python loop it replaced; the slow-transient probes."""

import dataclasses

import numpy as np
import pytest

from geardyn import models
from geardyn.analyses.attractor import (
    TRANSIENT_TOL, detect_period, find_attractor, minimal_period, slow_transient_orbit,
)
from geardyn.analyses.sweep import MapOptions
from geardyn.kernel import layout as L
from geardyn.models.params import GearParams
from geardyn.numerics.integrate import _settings, flow
from geardyn.numerics.shooting import ShootingOptions, shoot


def test_the_kernels_recurrence_test_is_detect_period():
    """Random section points with a planted period (some with a defect, some too short): the
    kernel's test gives detect_period's answer, whatever the tolerance."""
    rng = np.random.default_rng(7)
    recurrence = models.get("gear6").kernel().recurrence
    seen = set()
    for case in range(1000):
        period, m = int(rng.integers(1, 9)), int(rng.integers(2, 30))
        base = rng.normal(size=(period, 6))
        tail = base[np.arange(m) % period] + rng.normal(scale=10.0 ** rng.uniform(-9, -3), size=(m, 6))
        if case % 3 == 0:
            tail[rng.integers(m)] += rng.normal(scale=1e-2, size=6)
        max_period, tol = int(rng.integers(1, 12)), 10.0 ** rng.uniform(-8, -2)
        want = detect_period(tail, max_period, tol)
        got = recurrence(np.ascontiguousarray(tail), m, max_period, tol)
        assert got == (want or 0), (case, want, got)
        seen.add(want is None)
    assert seen == {True, False}


def _search_in_python(p, x, options, tried):
    """The search loop of find_attractor before the kernel ran it: flows and detect_period."""
    strobe = flow(p, x, options.transient, tol=options.transient_tol).raise_on_failure().strobe
    done, out = options.transient, []
    while True:
        scale = 1.0 + float(np.max(np.abs(strobe[-1])))
        n = detect_period(strobe, options.max_period, options.candidate_tol * scale)
        if n is not None and done - tried.get(n, -options.chunk) >= options.chunk:
            tried[n] = done
            out.append((n, done, strobe[-1].copy()))     # the shot would start here; say it fails
        if done >= options.max_transient:
            return out, strobe[-(2 * options.max_period + 1):], done
        step = min(options.look, options.max_transient - done)
        fl = flow(p, strobe[-1], step, tol=options.transient_tol).raise_on_failure()
        strobe = np.concatenate([strobe, fl.strobe[1:]])[-(2 * options.max_period + 1):]
        done += step


@pytest.mark.parametrize("name", models.NAMES)
def test_the_kernels_search_is_the_python_loop_bit_for_bit_in_every_model(name):
    """From the equilibrium at a periodic and a chaotic point of every model of the registry,
    every shot failing: the kernel's search stops at the same periods, after as many periods,
    from the same section point, and ends with the same section points, bit for bit."""
    model = models.get(name)
    search = model.kernel().search
    options = dataclasses.replace(MapOptions().attractor_options(), max_transient=150, chunk=40)
    for omega, b in ((1.2, 0.1), (1.4, 0.2)):
        p = model.params_class().replace(omega=omega, b=b)
        x = np.asarray(model.static_equilibrium(p), dtype=float)
        want, want_tail, want_done = _search_in_python(p, x, options, {})
        tail = np.empty((2 * options.max_period + 1, model.dimension))
        info = np.zeros(2, dtype=np.int64)
        tried = np.full(options.max_period + 1, -options.chunk, dtype=np.int64)
        got, resume = [], False
        while True:
            n, status = search(x, p.to_array(), _settings(TRANSIENT_TOL, False, -1), options.transient,
                               options.look, options.max_transient, options.max_period,
                               options.candidate_tol, options.chunk, tried, resume, tail, info)
            assert status == L.OK
            if n == 0:
                break
            tried[n] = info[1]
            got.append((n, int(info[1]), tail[info[0] - 1].copy()))
            resume = True
        assert [(n, d) for n, d, _ in got] == [(n, d) for n, d, _ in want], (name, omega, b)
        assert all(np.array_equal(g[2], w[2]) for g, w in zip(got, want))
        assert info[1] == want_done and np.array_equal(tail[:info[0]], want_tail)
        assert name != "gear6" or omega == 1.4 or got, "the periodic point's period is seen"


def test_a_failing_flow_in_the_search_raises_the_flows_message():
    from geardyn.errors import ConvergenceError
    from geardyn.numerics.integrate import Tolerances

    options = dataclasses.replace(MapOptions().attractor_options(), transient_tol=Tolerances(max_steps=5))
    with pytest.raises(ConvergenceError, match="integration failed: "):
        find_attractor(GearParams(b=0.1, omega=1.2), options=options)


def test_the_probes_at_multiples_of_an_unstable_orbit_through_the_start_find_it_again():
    """slow_transient_orbit skips the multiples of an unstable orbit's period when the start lies
    on the orbit (b = 0.025, Omega = 1.495, where the map's sweep spirals away from an unstable
    P1): the probes it skips converge to that same orbit, and the check's answer is the same."""
    p = GearParams(b=0.025, omega=1.495)
    options = MapOptions().attractor_options()
    x = flow(p, [-0.07733317, -0.14280411, 0.07733317, 0.14280411, 0.40844179, -0.53994527],
             600, tol=TRANSIENT_TOL).end
    probe = ShootingOptions(max_iter=8, max_backtracks=0)
    one = shoot(p, x, 1, options=probe)
    assert one.success and not one.floquet.stable and minimal_period(one.strobe) == 1
    assert np.max(np.abs(one.state - x)) <= options.candidate_tol * (1 + np.max(np.abs(x)))
    for n in (2, 3, 5):
        again = shoot(p, x, n, options=probe)
        assert again.success and np.max(np.abs(again.state - one.state)) < 1e-9
    assert slow_transient_orbit(p, x, options) is None


def _periodic_by_three_calls(p, x, n, options):
    """shoot, at_minimal_period, periodic_attractor: what shoot_periodic does in one kernel call."""
    from geardyn.analyses.attractor import at_minimal_period, periodic_attractor

    shot = shoot(p, x, n, options=options)
    if not shot.success:
        return shot, None, None
    final = at_minimal_period(p, shot, options)
    att = periodic_attractor(p, final) if final.success and final.floquet.stable else None
    return shot, final, att


@pytest.mark.parametrize("name", models.NAMES)
def test_shoot_periodic_is_the_three_calls_in_every_model(name):
    """A stable P1, a P2 shot as a P4 (the minimal period found and shot again), an unstable
    orbit and a failed shot, in every model of the registry: the shots and multipliers are
    the numbers of shoot and at_minimal_period bit for bit; the orbit's section points and
    metrics, taken from Newton's last flow, those of periodic_attractor's own flow to the
    integration's accuracy (1e-9), its impact state the same."""
    from geardyn.analyses.attractor import shoot_periodic

    model = models.get(name)
    full = ShootingOptions(max_iter=10)
    seen = set()
    for omega, b, n, opts in ((1.2, 0.1, 1, full), (1.5, 0.1, 2, full), (1.5, 0.1, 4, full),
                              (1.4, 0.2, 3, ShootingOptions(max_iter=1)), (1.9, 0.05, 2, full)):
        p = model.params_class().replace(omega=omega, b=b)
        x = np.asarray(model.static_equilibrium(p), dtype=float)
        if n != 3:      # near the orbit, as the map's extrapolated guess is: Newton takes a step
            x = find_attractor(p, x, options=MapOptions().attractor_options()).strobe[-1] + 1e-6
        got, want = shoot_periodic(p, x, n, full if n != 3 else opts), _periodic_by_three_calls(
            p, x, n, full if n != 3 else opts)
        for g, w in zip(got[:2], want[:2]):
            assert (g is None) == (w is None)
            if g is not None:
                assert g.status is w.status and g.period == w.period and g.iterations == w.iterations
                assert np.array_equal(g.state, w.state) and g.residual == w.residual
                assert g.monodromy is None or np.array_equal(g.monodromy, w.monodromy)
                assert g.floquet is None or np.array_equal(g.floquet.multipliers, w.floquet.multipliers)
        assert (got[2] is None) == (want[2] is None), (name, omega, b, n)
        if got[2] is not None:
            a, c = got[2], want[2]
            assert a.period == c.period and np.array_equal(a.state, c.state) and a.message == c.message
            assert a.strobe.shape == c.strobe.shape and np.allclose(a.strobe, c.strobe, rtol=0, atol=1e-9)
            ma, mc = dataclasses.astuple(a.metrics), dataclasses.astuple(c.metrics)
            assert ma[0] == mc[0] and np.allclose(ma[1:], mc[1:], rtol=1e-9, atol=1e-9), (ma, mc)
        seen.add((got[0].success, got[2] is not None, got[1] is not None and got[1].period < n))
    assert (True, True, True) in seen or name != "gear6", seen
    assert (False, False, False) in seen, seen


def test_newtons_last_flow_gives_the_orbits_statistics_when_it_started_near_convergence():
    """The kernel's Newton takes the statistics in a step that starts within STATS_BELOW of
    convergence, and they are those of a flow with statistics from the converged point (1e-9)."""
    from geardyn.numerics.integrate import DEFAULT_TOL, _stats_start

    p = GearParams(b=0.1, omega=1.2)
    kernel = models.of(p).kernel()
    x = shoot(p, models.of(p).static_equilibrium(p), 1).state
    for guess, near in ((x + 1e-6, True), (x + 3e-2, False)):
        out = [np.empty(6), np.empty((6, 6)), np.empty((2, 6))]
        stats = _stats_start(3).copy()
        outcome, _, steps, _, have = kernel.newton_shoot(
            guess, p.to_array(), 1, _settings(DEFAULT_TOL, False, -1), 1e-10, 10, 8, *out,
            _settings(DEFAULT_TOL, True, -1), kernel.STATS_BELOW, stats)
        assert outcome == L.SH_OK and steps >= 1 and (have or not near)
        if have:
            want = flow(p, out[0], 1, stats=True).stats
            assert np.allclose(stats, want, rtol=1e-9, atol=1e-9)
            assert np.array_equal(stats[1:3] > 0, want[1:3] > 0)
