"""Pseudo-arclength continuation of period-n orbits of the stroboscopic map.

The orbit is a zero of G(x, lam) = P^n(x; lam) - x, with the exact
derivatives G_x = M - I (monodromy) and G_lam = dP^n/dlam (an extra
sensitivity column of the kernel for b and omega, where the change of the
period T = 2 pi / Omega is included; a central difference of the flow for
other parameters). PALC: predict along the unit tangent of the branch in
(x, lam), correct by Newton on [G; t . (u - u_pred)] = 0 (`geardyn.numerics.newton`),
adapt the step by the Newton count. That passes folds and follows unstable
orbits alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, flow
from geardyn.numerics.newton import Linearization, NewtonSettings, newton
from geardyn.models.params import GearParams


@dataclass(frozen=True, slots=True)
class ContinuationOptions:
    """Step control and tolerances of the continuation (arclength in (x, lam)).

    Parameters
    ----------
    ds, ds_min, ds_max : float
        First, smallest and largest arclength step.
    max_points : int
        Points per branch at most.
    residual : float
        Newton tolerance of the corrector.
    max_newton : int
        Corrector steps at most; the step adapts to the count.
    locate_tol : float
        Parameter tolerance of located bifurcations.
    max_multiplier_change : float
        A step is halved when the multipliers move by more than this, so that two
        bifurcations cannot hide inside one step.
    """

    ds: float = 0.01
    ds_min: float = 1e-5
    ds_max: float = 0.04
    max_points: int = 3000
    residual: float = 1e-10
    max_newton: int = 7
    locate_tol: float = 1e-6
    max_multiplier_change: float = 0.1

    def __post_init__(self):
        if not 0 < self.ds_min <= self.ds <= self.ds_max:
            raise GeardynError(f"need 0 < ds_min <= ds <= ds_max, got ds_min={self.ds_min}, "
                               f"ds={self.ds}, ds_max={self.ds_max}")
        if self.max_points < 2 or self.max_newton < 2:
            raise GeardynError(f"need max_points >= 2 and max_newton >= 2, got "
                               f"{self.max_points}, {self.max_newton}")
        if not self.max_multiplier_change > 0:
            raise GeardynError(f"max_multiplier_change must be > 0, got {self.max_multiplier_change}")
        if not 0 < self.locate_tol < 1:
            raise GeardynError(f"locate_tol must be in (0, 1), got {self.locate_tol}")


@dataclass(frozen=True, slots=True)
class Evaluation:
    """G and its derivatives at (x, lam), and the flow that produced them."""

    x: np.ndarray
    lam: float
    G: np.ndarray
    M: np.ndarray
    G_lam: np.ndarray

    @property
    def residual(self) -> float:
        """max abs(G) at this point."""
        return float(np.max(np.abs(self.G)))

    def jacobian(self) -> np.ndarray:
        """(n, n + 1): [M - I, G_lam]."""
        return np.column_stack([self.M - np.eye(len(self.x)), self.G_lam])


class OrbitProblem:
    """Period-``period`` orbits of the model as the scalar parameter ``name`` varies."""

    def __init__(self, params: GearParams, name: str, period: int, tol: Tolerances = DEFAULT_TOL):
        scalars = models.of(params).scalar_parameters()
        if name not in scalars:
            raise GeardynError(f"cannot continue in {name!r}: choose one of {', '.join(scalars)}")
        if int(period) != period or period < 1:
            raise GeardynError(f"period must be a whole number >= 1, got {period!r}")
        self.params, self.name, self.period, self.tol = params, name, int(period), tol

    def at(self, lam: float) -> GearParams:
        """The parameters with the continued one at ``lam``."""
        return getattr(self.params, "with_scalars", self.params.replace)(**{self.name: float(lam)})

    def evaluate(self, x, lam: float) -> Evaluation | None:
        """None when the integration fails or lam is outside the parameter's domain."""
        try:
            p = self.at(lam)
        except GeardynError:
            return None
        exact = self.name in models.of(p).exact_sensitivity
        fl = flow(p, x, self.period, monodromy=True, sensitivity=self.name if exact else None,
                  tol=self.tol)
        if not fl.success:
            return None
        if exact:
            g_lam = fl.sensitivity
        else:
            d = 1e-6 * max(1.0, abs(lam))
            hi = flow(self.at(lam + d), x, self.period, tol=self.tol)
            lo = flow(self.at(lam - d), x, self.period, tol=self.tol)
            if not (hi.success and lo.success):
                return None
            g_lam = (hi.end - lo.end) / (2 * d)
        return Evaluation(np.array(x, float), float(lam), fl.end - x, fl.monodromy, g_lam)


def tangent(ev: Evaluation, previous: np.ndarray) -> np.ndarray:
    """Unit null vector of [M - I, G_lam], oriented along ``previous``."""
    A = np.vstack([ev.jacobian(), previous])
    rhs = np.zeros(len(previous))
    rhs[-1] = 1.0
    try:
        t = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        t = np.linalg.svd(ev.jacobian())[2][-1]
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0 else -t


def correct(problem: OrbitProblem, u_pred: np.ndarray, t: np.ndarray,
            options: ContinuationOptions, max_update: float = np.inf) -> tuple[Evaluation | None, int]:
    """Newton on [G(u); t . (u - u_pred)] = 0 from u_pred; (evaluation, Newton evaluations).

    An update longer than ``max_update`` counts as divergence; a step below
    1e-13 ends the iteration, accepted within 10 times the tolerances.
    """
    def evaluate(u):
        ev = problem.evaluate(u[:-1], u[-1])
        if ev is None:
            return None
        return Linearization(np.append(ev.G, t @ (u - u_pred)), np.vstack([ev.jacobian(), t]), ev)

    tol = np.append(np.full(len(u_pred) - 1, options.residual), 1e-9)
    out = newton(evaluate, u_pred, NewtonSettings(tol=tol, max_steps=options.max_newton - 1,
                                                  max_step=max_update, stall=1e-13))
    return (out.last.data if out.success else None), out.steps + 1


@dataclass
class Step:
    """One accepted continuation point with its tangent and arclength step."""

    ev: Evaluation
    t: np.ndarray
    ds: float
    newton: int


def pseudo_arclength(problem: OrbitProblem, start: Evaluation, t0: np.ndarray,
                     options: ContinuationOptions, inside, *, exact_first_tangent: bool = False):
    """Generate accepted `Step`s from ``start`` along direction ``t0``.

    ``inside(lam)`` says whether to go on. Stops at the parameter bound, at
    max_points, or when the step falls below ds_min (the generator then
    returns the reason as its value). A step is also halved when the
    multipliers move by more than ``max_multiplier_change``, so that two
    bifurcations cannot hide inside one step (their test-function sign
    changes would cancel); at ds_min it is accepted, since at grazing the
    multipliers really do jump. ``exact_first_tangent`` takes t0 as it
    is: at a branch point (PD switching) the null space is two-dimensional
    and only the caller knows the direction of the new branch.
    """
    ds = options.ds
    ev = start
    t = t0 / np.linalg.norm(t0) if exact_first_tangent else tangent(start, t0)
    u = np.append(ev.x, ev.lam)
    mu = np.linalg.eigvals(ev.M)
    for _ in range(options.max_points):
        while True:
            new, nit = correct(problem, u + ds * t, t, options, max_update=2 * ds)
            if new is not None and np.linalg.norm(np.append(new.x, new.lam) - u) < 3 * ds:
                mu_new = np.linalg.eigvals(new.M)
                moved = np.max(np.min(np.abs(mu_new[:, None] - mu[None, :]), axis=1))
                if moved <= options.max_multiplier_change or ds <= 4 * options.ds_min:
                    break
            ds *= 0.5
            if ds < options.ds_min:
                return f"step size below ds_min = {options.ds_min:g} at {problem.name} = {ev.lam:.6g}"
        t_new = tangent(new, t)
        u = np.append(new.x, new.lam)
        mu = mu_new
        step = Step(new, t_new, ds, nit)
        ev, t = new, t_new
        yield step
        if not inside(new.lam):
            return f"left the range at {problem.name} = {new.lam:.6g}"
        ds = min(ds * 1.5, options.ds_max) if nit <= 3 else (ds * 0.7 if nit >= 5 else ds)
        ds = max(ds, options.ds_min)
    return f"max_points = {options.max_points} reached"
