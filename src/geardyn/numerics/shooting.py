"""Poincare-Newton shooting for period-n orbits of the stroboscopic map.

Solves G(x) = P^n(x) - x = 0, where P is the map over one forcing period,
with Newton's method on the exact monodromy M = dP^n/dx (so DG = M - I), by
the iteration of `geardyn.numerics.newton` with the settings `_settings`:
least-squares steps and a backtracking line search on max |G|, which keeps
Newton from running away from a poor guess. The iteration runs whole in the
compiled kernel (`geardyn.kernel.template.shoot`: one call per solve, the
flows, the least-squares steps and the line search in numba), step for step
the one of `geardyn.numerics.newton` (tests/test_newton.py checks them bit for
bit); the multipliers are NumPy's (`geardyn.numerics.floquet`). Batch callers
get a `Shot` with a status; `shoot_or_raise` is the interactive form.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from geardyn.errors import ConvergenceError, GeardynError
from geardyn.numerics.floquet import Floquet, floquet
from geardyn import models
from geardyn.kernel import layout as KL
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, _as_state
from geardyn.numerics.integrate import _settings as _flow_settings
from geardyn.numerics.newton import NewtonSettings
from geardyn.models.params import GearParams
from geardyn.status import MESSAGES, Status, from_kernel


@dataclass(frozen=True, slots=True)
class ShootingOptions:
    """Newton settings of `shoot`.

    Parameters
    ----------
    residual : float
        Stop when max abs(P^n(x) - x) <= ``residual``.
    max_iter : int
        Newton steps at most.
    max_backtracks : int
        Halvings of a step in the line search before it counts as failed.
    """

    residual: float = 1e-10
    max_iter: int = 40
    max_backtracks: int = 8

    def __post_init__(self):
        if not 0 < self.residual < 1:
            raise GeardynError(f"residual must be in (0, 1), got {self.residual!r}")
        if self.max_iter < 1:
            raise GeardynError(f"max_iter must be >= 1, got {self.max_iter!r}")


@dataclass(frozen=True, slots=True)
class Shot:
    """Result of shooting: the fixed point of P^n, its monodromy and multipliers.

    Parameters
    ----------
    status : Status
        OK, NOT_CONVERGED, LINE_SEARCH_FAILED, or the integration's status when
        the first flow failed (then there is no monodromy).
    message : str
        Why, where the status is not OK.
    state : ndarray, shape (n,)
        The section point (the last iterate when not converged).
    period : int
        The period n.
    residual : float
        max abs(P^n(x) - x) at ``state``.
    iterations : int
        Newton steps taken.
    monodromy : ndarray or None
        The (n, n) monodromy of n periods.
    floquet : Floquet or None
        Its multipliers.
    strobe : ndarray or None
        The n + 1 section points from ``state``, when computed.
    """

    status: Status
    message: str
    state: np.ndarray
    period: int
    residual: float
    iterations: int
    monodromy: np.ndarray | None
    floquet: Floquet | None
    strobe: np.ndarray | None = None    # the n + 1 section points from ``state``, when computed

    @property
    def success(self) -> bool:
        """Whether shooting converged."""
        return self.status.success


@functools.cache
def _kernel_shoot(model):
    """The model's compiled ``shoot`` (looked up once: a map shoots at every point)."""
    return model.kernel().shoot


def _settings(options: ShootingOptions) -> NewtonSettings:
    """The settings of `geardyn.numerics.newton` that the kernel's iteration follows."""
    # least squares: at a fold M - I is singular and a step along its range still helps
    return NewtonSettings(tol=options.residual, max_steps=options.max_iter,
                          backtracks=options.max_backtracks, least_squares=True)


def shoot(params: GearParams, guess, period: int = 1, *,
          options: ShootingOptions = ShootingOptions(), tol: Tolerances = DEFAULT_TOL) -> Shot:
    """Newton's method for the period-``period`` orbit nearest ``guess``; never raises on failure.

    Solves P^n(x) - x = 0 for the Poincare map P (tau = 0 mod T) with the exact
    monodromy (DG = M - I) and a backtracking line search, stable orbit or not.

    Parameters
    ----------
    params : GearParams or SdofParams
        The model's parameters.
    guess : array_like, shape (n,)
        A state near the orbit's section point.
    period : int
        The orbit's period n, in forcing periods.
    options : ShootingOptions
        Newton's stopping rule and limits.
    tol : Tolerances
        Integration tolerances.

    Returns
    -------
    Shot
        ``status`` (OK, NOT_CONVERGED, LINE_SEARCH_FAILED or the integration's),
        ``message``, the section point ``state``, ``residual``, ``iterations``,
        the ``monodromy`` and its ``floquet`` multipliers.

    See Also
    --------
    shoot_or_raise : the same, raising with advice when it fails.

    Examples
    --------
    >>> from geardyn import GearParams, shoot
    >>> orbit = shoot(GearParams(b=0.1, omega=1.5275), [-0.073, -0.070, 0.073, 0.070, 0.493, -0.268], period=1)
    >>> orbit.success, round(orbit.floquet.leading.real, 5), orbit.floquet.critical
    (True, -1.0015, 'PD')
    """
    model, n, x0, (x, M, strobe) = _shot_arguments(params, guess, period)
    # Newton whole in the compiled kernel: one call per solve, not one flow per iteration
    outcome, flow_status, it, res = _kernel_shoot(model)(
        x0, params.to_array(), n, _flow_settings(tol, False, -1), float(options.residual),
        int(options.max_iter), int(options.max_backtracks), x, M, strobe)
    return _shot(outcome, flow_status, it, res, x, n, M, strobe, options)


def _shot_arguments(params: GearParams, guess, period):
    """(model, n, the guess as a state, empty (x, M, strobe)) for a shooting kernel's call."""
    if int(period) != period or period < 1:
        raise GeardynError(f"period must be a whole number >= 1, got {period!r}")
    n = int(period)
    model = models.of(params)
    dim = model.dimension
    return model, n, _as_state(guess, dim), (np.empty(dim), np.empty((dim, dim)), np.empty((n + 1, dim)))


def _shot(outcome, flow_status, it, res, x, n, M, strobe, options: ShootingOptions) -> Shot:
    """The `Shot` of the kernel's Newton outcome (`geardyn.kernel.template.shoot`)."""
    if outcome == KL.SH_START:
        status = from_kernel(flow_status)
        if status.success:
            return Shot(Status.NOT_FINITE, "P^n(x) is not finite at the guess", x, n, np.inf, 0, None, None)
        return Shot(status, f"integration failed: {MESSAGES[status]}", x, n, np.inf, 0, None, None)
    if outcome == KL.SH_OK:
        return Shot(Status.OK, f"residual {res:.1e} after {it} Newton steps", x, n, res, it, M,
                    floquet(M), strobe)
    if outcome == KL.SH_LINE_SEARCH:
        return Shot(Status.LINE_SEARCH_FAILED, f"line search failed at residual {res:.1e}; "
                    "try a better guess or another period", x, n, res, it, M, floquet(M))
    return Shot(Status.NOT_CONVERGED, f"no convergence in {options.max_iter} Newton steps "
                f"(residual {res:.1e}); try a better guess or another period", x, n, res,
                it, M, floquet(M))


def shoot_or_raise(params: GearParams, guess, period: int = 1, **kw) -> Shot:
    """`shoot` for interactive use: raises ConvergenceError with advice on failure.

    Parameters
    ----------
    params, guess, period
        As for `shoot`.
    **kw
        ``options`` and ``tol``, as for `shoot`.

    Returns
    -------
    Shot
        A converged orbit.

    Raises
    ------
    ConvergenceError
        Shooting did not converge; the message says what to try.

    Examples
    --------
    >>> from geardyn import GearParams, ShootingOptions, shoot_or_raise
    >>> one_step = ShootingOptions(max_iter=1)
    >>> shoot_or_raise(GearParams(), [-0.073, -0.070, 0.073, 0.070, 0.493, -0.268], options=one_step)
    Traceback (most recent call last):
        ...
    geardyn.errors.ConvergenceError: period-1 shooting failed: no convergence in 1 Newton steps ...
    """
    shot = shoot(params, guess, period, **kw)
    if not shot.success:
        raise ConvergenceError(f"period-{period} shooting failed: {shot.message}")
    return shot
