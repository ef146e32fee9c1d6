"""The exact gradient of an extremum of the statistics (`flow(..., stat_gradient=slot)`), in every
model of the registry and a two-stage train, against central differences of the extremum itself."""

import numpy as np
import pytest

from geardyn import models
from geardyn.analyses.curves.problem import CurveProblem
from geardyn.errors import GeardynError
from geardyn.kernel import layout as L
from geardyn.models.params import GearParams
from geardyn.numerics.integrate import flow
from test_sensitivity import _model, _on_the_attractor

#: Relative step of the central differences: their error (h^2 and rounding / h) stays below 1e-8.
STEP = 1e-5


def _extremum(p, x, periods, slot):
    return flow(p, x, periods, stats=True).stats[slot]


def _central_differences(p, x, periods, slot, names):
    """d stats[slot] / d (x0, names...) by central differences of state-only flows."""
    out = []
    for k in range(len(x) + len(names)):
        values = []
        for sign in (1.0, -1.0):
            if k < len(x):
                y = x.copy()
                y[k] += sign * STEP * max(1.0, abs(x[k]))
                values.append(_extremum(p, y, periods, slot))
                h = STEP * max(1.0, abs(x[k]))
            else:
                name = names[k - len(x)]
                h = STEP * max(1.0, abs(getattr(p, name)))
                values.append(_extremum(p.replace(**{name: getattr(p, name) + sign * h}), x, periods, slot))
        out.append((values[0] - values[1]) / (2 * h))
    return np.array(out)


@pytest.mark.parametrize("name", [*models.NAMES, "two-stage train"])
def test_the_gradient_of_every_extremum_is_its_central_difference(name):
    model = _model(name)
    names = tuple(model.exact_sensitivity[:2])
    p, x = _on_the_attractor(model, name)
    for q in range(len(model.surfaces)):
        for which in ("min", "max"):
            slot = L.extremum_slot(q, which)
            fl = flow(p, x, 2, monodromy=True, sensitivity=names, stats=True, stat_gradient=slot)
            assert fl.success and fl.stat_gradient.shape == (model.dimension + len(names),)
            want = _central_differences(p, x, 2, slot, names)
            assert np.allclose(fl.stat_gradient, want, rtol=1e-6, atol=1e-6), (
                name, q, which, np.abs(fl.stat_gradient - want).max())


def test_asking_for_the_gradient_changes_nothing_else():
    """The step to the extremum runs in arrays of its own: the flow's steps and results stay."""
    p, x = _on_the_attractor(models.get("gear6"))
    plain = flow(p, x, 3, monodromy=True, sensitivity="omega", stats=True)
    slot = L.extremum_slot(2, "max")
    watched = flow(p, x, 3, monodromy=True, sensitivity="omega", stats=True, stat_gradient=slot)
    for a, b in ((plain.strobe, watched.strobe), (plain.monodromy, watched.monodromy),
                 (plain.sensitivity, watched.sensitivity), (plain.stats, watched.stats)):
        assert np.array_equal(a, b)
    assert plain.steps == watched.steps and plain.stat_gradient is None
    alone = flow(p, x, 3, monodromy=True, stats=True, stat_gradient=slot)     # monodromy only
    assert np.allclose(alone.stat_gradient, watched.stat_gradient[:6], rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("kw, slot, periods", [({"monodromy": True}, L.ST_EXTREMA, 1),
                                               ({"stats": True}, L.ST_EXTREMA, 1),
                                               ({"stats": True, "monodromy": True}, L.ST_FORCE_MAX, 1),
                                               ({"stats": True, "monodromy": True}, 99, 1),
                                               ({"stats": True, "monodromy": True}, L.ST_EXTREMA, 0)])
def test_a_gradient_needs_an_extremum_slot_the_statistics_the_monodromy_and_a_period(kw, slot, periods):
    p, x = _on_the_attractor(models.get("gear6"))
    with pytest.raises(GeardynError, match="stat_gradient must be a slot of an extremum"):
        flow(p, x, periods, stat_gradient=slot, **kw)


def test_a_grazing_curve_takes_the_exact_gradient_of_its_condition():
    """The grazing condition g = min x5 - b: the exact gradient (one flow) against the forward
    differences the corrector took before (n + 2 more flows), including the -1 of -b."""
    p = GearParams(b=0.1, omega=1.2)
    x = flow(p, np.asarray(models.of(p).static_equilibrium(p)), 200).end
    problem = CurveProblem(p, ("omega", "b"), 1, "grazing", "x5min-b")
    z = np.concatenate([x, [p.omega, p.b]])
    ev = problem.evaluate(z)
    assert ev.grad is not None and ev.pending is None
    forward = problem._difference(z, ev.g, problem.grazing_value)
    assert np.allclose(ev.grad, forward, rtol=1e-4, atol=1e-4), np.abs(ev.grad - forward).max()
    assert abs(ev.g - problem.grazing_value(z)) < 1e-9


#: A point of the period-2 NS curve of the default plane (Omega, b, section state).
NS_POINT = (1.349688320926549, 0.14068852857519576,
            [-0.11559344724011891, -0.07643329450442338, 0.11559344724011889, 0.07643329450442338,
             0.30907466508986065, 0.20542765337044233])


def test_the_ns_gradient_along_two_directions_is_the_difference_quotient():
    """On an NS curve the matrix of the NS gradient has rank 2, so two central differences of the
    exact first derivatives (4 flows) give what forward differences of g along the n + 2
    coordinates (n + 2 flows) give, to the forward differences' own error."""
    from geardyn.analyses.curves.conditions import _antisymmetric

    omega, b, x = NS_POINT
    problem = CurveProblem(GearParams(), ("omega", "b"), 2, "NS")
    z = np.concatenate([x, [omega, b]])
    G, M, _ = problem._orbit(z)
    g, v, w = problem.condition(M)
    assert abs(g) < 1e-10 and np.max(np.abs(G)) < 1e-9
    sigma = np.linalg.svd(_antisymmetric(w, 6) @ M @ _antisymmetric(v, 6), compute_uv=False)
    assert sigma[1] > 1e-2 * sigma[0] and sigma[2] < 1e-10 * sigma[0]
    exact = problem._ns_gradient(z, g, M, v, w)
    forward = problem._difference(z, g, problem._ns_condition)
    assert np.allclose(exact, forward, rtol=1e-4, atol=1e-4 * np.abs(forward).max()), np.abs(exact - forward).max()
    assert np.abs(forward).max() > 1.0
