"""The one Newton solver: convergence, its settings, and failures as values."""

import numpy as np

from geardyn.numerics.newton import Linearization, NewtonSettings, newton
from geardyn.status import Status


def _circle_and_line(x):
    """x0^2 + x1^2 = 2, x0 = x1: roots (1, 1) and (-1, -1)."""
    F = np.array([x[0] ** 2 + x[1] ** 2 - 2.0, x[0] - x[1]])
    J = np.array([[2 * x[0], 2 * x[1]], [1.0, -1.0]])
    return Linearization(F, J, "data")


def test_quadratic_convergence_to_the_root_with_the_callers_data():
    out = newton(_circle_and_line, [2.0, 0.5], NewtonSettings(tol=1e-12, max_steps=20))
    assert out.success and out.status is Status.OK
    assert np.allclose(out.x, [1.0, 1.0], atol=1e-12) and out.last.data == "data"
    assert out.steps <= 7 and out.residual <= 1e-12


def test_per_equation_tolerances():
    loose = newton(_circle_and_line, [2.0, 0.5], NewtonSettings(tol=np.array([1e-1, 1e-12]), max_steps=20))
    tight = newton(_circle_and_line, [2.0, 0.5], NewtonSettings(tol=np.array([1e-12, 1e-12]), max_steps=20))
    assert loose.success and tight.success and loose.steps < tight.steps


def test_failures_are_values():
    s = NewtonSettings(tol=1e-14, max_steps=2)
    assert newton(_circle_and_line, [2.0, 0.5], s).status is Status.NOT_CONVERGED
    assert newton(lambda x: None, [0.0], s).status is Status.FAILED
    # at (0, 0) the Jacobian [[0, 0], [1, -1]] is singular
    singular = newton(_circle_and_line, [0.0, 0.0], s)
    assert singular.status is Status.FAILED and "singular" in singular.message
    # least squares still steps there (shooting at a fold)
    assert newton(_circle_and_line, [0.0, 0.0], NewtonSettings(tol=1e-12, max_steps=40,
                                                               least_squares=True)).status is not Status.FAILED
    long = newton(_circle_and_line, [2.0, 0.5], NewtonSettings(tol=1e-12, max_steps=20, max_step=1e-3))
    assert long.status is Status.FAILED and "longer" in long.message and np.array_equal(long.x, [2.0, 0.5])


def _atan(x):
    return Linearization(np.arctan(x), np.array([[1.0 / (1.0 + x[0] ** 2)]]))


def test_line_search_halves_until_the_residual_drops():
    # F(x) = atan(x): full Newton steps from 1.5 run away; halving keeps it converging
    assert not newton(_atan, [1.5], NewtonSettings(tol=1e-12, max_steps=5)).success
    damped = newton(_atan, [1.5], NewtonSettings(tol=1e-12, max_steps=30, backtracks=8))
    assert damped.success and abs(damped.x[0]) < 1e-12
    # no step of a nowhere-decreasing residual is accepted
    flat = lambda x: Linearization(np.array([1.0 + x[0] ** 2]), np.array([[1.0]]))  # noqa: E731
    assert newton(flat, [0.0], NewtonSettings(tol=1e-12, max_steps=5, backtracks=3)).status \
        is Status.LINE_SEARCH_FAILED


def test_contraction_gives_up_early():
    # the running-away atan iteration: after the second step its residual has grown
    out = newton(_atan, [1.5], NewtonSettings(tol=1e-12, max_steps=50, contraction=0.5))
    assert out.status is Status.FAILED and "not converging" in out.message and out.steps == 2
    assert newton(_circle_and_line, [2.0, 0.5], NewtonSettings(tol=1e-12, max_steps=20,
                                                               contraction=0.5)).success


# --- shooting: the kernel's Newton against this solver -------------------------------------

def _shoot_by_the_solver(params, guess, n, options):
    """`shoot` as it was before the kernel ran the iteration: `newton` over flows from Python."""
    from geardyn.numerics.floquet import floquet
    from geardyn.numerics.integrate import flow
    from geardyn.numerics.shooting import _settings

    def evaluate(x):
        fl = flow(params, x, n, monodromy=True)
        return Linearization(fl.end - x, fl.monodromy - np.eye(x.size), fl) if fl.success else None

    out = newton(evaluate, guess, _settings(options))
    if out.last is None:
        return out.status, out.x, np.inf, 0, None, None, None
    fl = out.last.data
    return (out.status, out.x, out.residual, out.steps, fl.monodromy, floquet(fl.monodromy).multipliers,
            fl.strobe if out.status is Status.OK else None)


def _cases():
    from geardyn import models
    from geardyn.numerics.shooting import ShootingOptions

    full, probe = ShootingOptions(max_iter=10), ShootingOptions(max_iter=8, max_backtracks=0)
    for name in models.NAMES:
        model = models.get(name)
        base = model.params_class()
        for omega, b, n, opts in ((1.2, 0.1, 1, full), (1.5, 0.1, 2, full), (1.4, 0.2, 3, probe),
                                  (1.4, 0.2, 5, ShootingOptions(max_iter=2)), (1.9, 0.05, 1, probe)):
            p = base.replace(omega=omega, b=b)
            yield name, p, np.asarray(model.static_equilibrium(p), dtype=float), n, opts


def test_the_kernels_newton_is_the_solvers_bit_for_bit_in_every_model():
    """Every outcome (converged, not converged, line search failed) in every model of the
    registry: the state, residual, steps, monodromy, multipliers and section points are
    the same numbers as `newton` driving `flow` from Python."""
    from geardyn.numerics.shooting import shoot

    seen = set()
    for name, p, x0, n, opts in _cases():
        shot = shoot(p, x0, n, options=opts)
        status, x, res, steps, M, mu, strobe = _shoot_by_the_solver(p, x0, n, opts)
        status = Status.NOT_CONVERGED if status is Status.FAILED else status   # as shoot reports it
        assert shot.status is status, (name, p, n)
        assert np.array_equal(shot.state, x) and shot.residual == res and shot.iterations == steps
        assert np.array_equal(shot.monodromy, M) and np.array_equal(shot.floquet.multipliers, mu)
        assert (shot.strobe is None) == (strobe is None)
        assert strobe is None or np.array_equal(shot.strobe, strobe)
        seen.add((name, shot.status))
    for name in {c[0] for c in seen}:
        assert (name, Status.OK) in seen
    assert {s for _, s in seen} >= {Status.OK, Status.NOT_CONVERGED, Status.LINE_SEARCH_FAILED}, seen


def test_a_guess_where_the_flow_fails_is_the_flows_status():
    from geardyn import GearParams
    from geardyn.numerics.integrate import Tolerances
    from geardyn.numerics.shooting import shoot

    shot = shoot(GearParams(), [-0.073, -0.070, 0.073, 0.070, 0.493, -0.268], 1,
                 tol=Tolerances(max_steps=3))
    assert shot.status is Status.MAX_STEPS and shot.monodromy is None and shot.iterations == 0
    assert shot.message.startswith("integration failed: ")
