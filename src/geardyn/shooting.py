"""Poincare-Newton shooting for period-n orbits of the stroboscopic map.

Solves G(x) = P^n(x) - x = 0, where P is the map over one forcing period,
with Newton's method on the exact monodromy M = dP^n/dx (so DG = M - I). A
backtracking line search on |G| keeps Newton from running away from a poor
guess. Batch callers get a `Shot` with a status; `shoot_or_raise` is the
interactive form.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geardyn.errors import ConvergenceError, GeardynError
from geardyn.floquet import Floquet, floquet
from geardyn.integrate import DEFAULT_TOL, Tolerances, flow
from geardyn.params import GearParams
from geardyn.status import Status


@dataclass(frozen=True, slots=True)
class ShootingOptions:
    """Newton settings: stop when max|P^n(x) - x| <= ``residual``."""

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

    ``status`` is OK, NOT_CONVERGED, LINE_SEARCH_FAILED, or the integration's
    status when the first flow failed (then there is no monodromy).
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
        return self.status.success


def _residual(params, x, n, tol):
    fl = flow(params, x, n, monodromy=True, tol=tol)
    if not fl.success:
        return None, None, fl
    return fl.end - x, fl.monodromy, fl


def shoot(params: GearParams, guess, period: int = 1, *,
          options: ShootingOptions = ShootingOptions(), tol: Tolerances = DEFAULT_TOL) -> Shot:
    """Newton's method for the period-``period`` orbit nearest ``guess``; never raises on failure."""
    if int(period) != period or period < 1:
        raise GeardynError(f"period must be a whole number >= 1, got {period!r}")
    n = int(period)
    x = np.array(guess, dtype=float)
    G, M, fl = _residual(params, x, n, tol)
    strobe = fl.strobe
    if G is None:
        return Shot(fl.status, f"integration failed: {fl.message}", x, n, np.inf, 0, None, None)
    res = float(np.max(np.abs(G)))
    for it in range(options.max_iter + 1):
        if res <= options.residual:
            return Shot(Status.OK, f"residual {res:.1e} after {it} Newton steps", x, n, res, it,
                        M, floquet(M), strobe)
        if it == options.max_iter:
            break
        dx = np.linalg.lstsq(M - np.eye(x.size), -G, rcond=None)[0]
        lam = 1.0
        for _ in range(options.max_backtracks + 1):
            x_try = x + lam * dx
            G_try, M_try, fl_try = _residual(params, x_try, n, tol)
            if G_try is not None and np.max(np.abs(G_try)) < max(res, 10 * options.residual):
                break
            lam *= 0.5
        else:
            return Shot(Status.LINE_SEARCH_FAILED, f"line search failed at residual {res:.1e}; "
                        "try a better guess or another period", x, n, res, it, M, floquet(M))
        x, G, M, strobe = x_try, G_try, M_try, fl_try.strobe
        res = float(np.max(np.abs(G)))
    return Shot(Status.NOT_CONVERGED, f"no convergence in {options.max_iter} Newton steps "
                f"(residual {res:.1e}); try a better guess or another period", x, n, res,
                options.max_iter, M, floquet(M))


def shoot_or_raise(params: GearParams, guess, period: int = 1, **kw) -> Shot:
    """`shoot` for interactive use: raises ConvergenceError with advice on failure."""
    shot = shoot(params, guess, period, **kw)
    if not shot.success:
        raise ConvergenceError(f"period-{period} shooting failed: {shot.message}")
    return shot
