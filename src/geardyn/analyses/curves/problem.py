"""The extended system of a curve, F(z) = [P^n(x) - x; g(z)], its Newton corrector and tangent."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from geardyn import models
from geardyn.analyses.bifurcations import grazing_table
from geardyn.numerics.continuation import ContinuationOptions, Evaluation, OrbitProblem
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, flow
from geardyn.numerics.newton import NewtonSettings, newton
from geardyn.models.params import GearParams
from geardyn.analyses.curves.conditions import (_antisymmetric, _condition_matrix, _grazing_slot, _unit, bordered,
                                                critical_borders)


KINDS = ("PD", "SN", "NS", "grazing")
#: The NS gradient's matrix C = W M V has rank 2 on the curve (V is the wedge of the critical
#: pair's eigenvector); singular values below NS_RANK_TOL of the largest are dropped (8e-6 at a
#: corrector's point 1e-3 off an NS curve of the default plane), and with more than
#: NS_DIRECTIONS left the two flows per direction would cost more than forward differences.
NS_RANK_TOL = 1e-4
NS_DIRECTIONS = 3


@dataclass(frozen=True, slots=True)
class CurveOptions:
    """Step control and tolerances of the curve continuation (arclength in (x, lam1, lam2))."""

    ds: float = 0.005
    ds_min: float = 1e-5
    ds_max: float = 0.03
    max_points: int = 500
    residual: float = 1e-10       # max |P^n(x) - x|
    condition: float = 1e-11      # |g|
    max_newton: int = 8
    diff_step: float = 1e-6       # relative step of the difference quotients
    locate_tol: float = 1e-9      # arclength bracket of located codimension-two points

    def __post_init__(self):
        # the step checks are those of the one-parameter continuation
        ContinuationOptions(ds=self.ds, ds_min=self.ds_min, ds_max=self.ds_max,
                            max_points=self.max_points, max_newton=self.max_newton)
        for name in ("residual", "condition", "diff_step", "locate_tol"):
            if not 0 < getattr(self, name) < 1:
                raise GeardynError(f"{name} must be in (0, 1), got {getattr(self, name)!r}")


@dataclass
class CurveEval:
    """F and DF at z = (x, lam1, lam2), with the monodromy and the condition's vectors."""

    z: np.ndarray
    G: np.ndarray            # P^n(x) - x
    M: np.ndarray
    S: np.ndarray            # (n, 2) dP^n / d(lam1, lam2)
    g: float
    grad: np.ndarray         # (n + 2,) dg / dz
    v: np.ndarray | None = None   # right / left vectors of the bordered system (PD, SN, NS)
    w: np.ndarray | None = None
    pending: Callable | None = field(default=None, repr=False, compare=False)   # computes grad

    @property
    def residual(self) -> float:
        return float(np.max(np.abs(self.G)))

    def complete(self) -> bool:
        """Compute dg/dz now if it was left for later (`CurveProblem.evaluate` with ``lazy``);
        whether it could be."""
        if self.grad is None and self.pending is not None:
            fn, self.pending = self.pending, None
            self.grad = fn()
        return self.grad is not None

    def jacobian(self) -> np.ndarray:
        """(n + 1, n + 2): [[M - I, S], [dg/dz]]; raises `GradientFailed` when dg/dz cannot be had."""
        if not self.complete():
            raise GradientFailed(f"no gradient of the condition at {self.z.tolist()}")
        return np.vstack([np.column_stack([self.M - np.eye(len(self.M)), self.S]), self.grad])


class GradientFailed(Exception):
    """A lazily evaluated condition gradient could not be computed (an integration failed)."""


class CurveProblem:
    """Period-``period`` orbits with one bifurcation condition, in two parameters ``names``.

    ``kind`` is "PD", "SN", "NS" or "grazing"; ``test`` names the grazing
    condition ("x5min-b": min x5 = b, "x5min+b": min x5 = -b, ...).
    """

    def __init__(self, params: GearParams, names: tuple[str, str], period: int, kind: str,
                 test: str | None = None, tol: Tolerances = DEFAULT_TOL,
                 options: CurveOptions = CurveOptions()):
        if kind not in KINDS:
            raise GeardynError(f"curve kind must be one of {', '.join(KINDS)}, got {kind!r}")
        if len(names) != 2 or names[0] == names[1]:
            raise GeardynError(f"need two different parameters, got {names!r}")
        for name in names:
            OrbitProblem(params, name, period, tol)    # checks the name and the period
        model = models.of(params)
        if kind == "NS" and model.dimension < 3:
            # the one pair of a 2-state map has the product det M = exp(rate n T) whatever the
            # orbit (Liouville, the trace being the same in every region): 1 only without damping
            raise GeardynError(f"the {model.name} model has no Neimark-Sacker curves: the product "
                               f"of its {model.dimension} multipliers is det M = exp(trace n T), "
                               "the same for every orbit")
        if kind == "grazing":
            if test is None:
                raise GeardynError(f"a grazing curve needs its test, e.g. {grazing_table(model)[0][0]!r}")
            self.slot, self.sign, self.clearance = _grazing_slot(test, model)
        self.params, self.names, self.period, self.kind, self.test = params, tuple(names), int(period), kind, test
        self.tol, self.options = tol, options
        self.borders: tuple[np.ndarray, np.ndarray] | None = None
        self._params: dict = {}

    def at(self, z) -> GearParams | None:
        """The parameters at z, or None outside the parameters' domain.

        The last few are kept: building and checking a GearParams costs as much
        as a short flow, and the difference quotients in x reuse the same one.
        """
        key = (float(z[-2]), float(z[-1]))
        if key not in self._params:
            try:
                p = getattr(self.params, "with_scalars", self.params.replace)(**dict(zip(self.names, key)))
            except GeardynError:
                p = None
            if len(self._params) >= 16:
                self._params.pop(next(iter(self._params)))
            self._params[key] = p
        return self._params[key]

    def _orbit(self, z):
        """(G, M, S) at z, or None when an integration fails."""
        p = self.at(z)
        if p is None:
            return None
        if self._exact(z):
            # both exact columns ride on one flow with the monodromy (not one flow each)
            fl = flow(p, z[:-2], self.period, monodromy=True, sensitivity=self.names, tol=self.tol)
            return (fl.end - z[:-2], fl.monodromy, fl.sensitivity) if fl.success else None
        cols = []
        for j, name in enumerate(self.names):
            if name in models.of(p).exact_sensitivity:   # the kernel's exact column, at these parameters
                fl = flow(p, z[:-2], self.period, monodromy=True, sensitivity=name, tol=self.tol)
                if not fl.success:
                    return None
                G, M, col = fl.end - z[:-2], fl.monodromy, fl.sensitivity
            else:
                ev = OrbitProblem(p, name, self.period, self.tol).evaluate(z[:-2], float(z[-2 + j]))
                if ev is None:
                    return None
                G, M, col = ev.G, ev.M, ev.G_lam
            cols.append(col)
        return G, M, np.column_stack(cols)

    def _monodromy(self, z):
        p = self.at(z)
        if p is None:
            return None
        fl = flow(p, z[:-2], self.period, monodromy=True, tol=self.tol)
        return fl.monodromy if fl.success else None

    def grazing_value(self, z) -> float | None:
        p = self.at(z)
        if p is None:
            return None
        fl = flow(p, z[:-2], self.period, stats=True, tol=self.tol)
        if not fl.success:
            return None
        return float(fl.stats[self.slot] + self.sign * getattr(p, self.clearance))

    def condition(self, M: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """(g, v, w) of the bordered system at monodromy M (PD, SN, NS)."""
        if self.borders is None:
            self.borders = critical_borders(self.kind, M)
        return bordered(_condition_matrix(self.kind, M), *self.borders)

    def _steps(self, z, v=None) -> np.ndarray:
        h = self.options.diff_step
        return h * np.maximum(1.0, np.abs(z)) if v is None else h / max(np.linalg.norm(v), 1e-300)

    def evaluate(self, z, lazy: bool = False) -> CurveEval | None:
        """F, DF at z; None when an integration fails or z is outside the parameter domain.

        ``lazy``: dg/dz (most of the cost: 2 to 9 more flows; none for a grazing
        condition in parameters with exact columns) is computed only when
        asked for (`CurveEval.complete`, `CurveEval.jacobian`), the same numbers then;
        a Newton iteration that stops at this point without a step never needs it.
        """
        z = np.asarray(z, dtype=float)
        if self.kind == "grazing" and self._exact(z):
            return self._grazing_exact(z)
        base = self._orbit(z)
        if base is None:
            return None
        G, M, S = base
        if self.kind == "grazing":
            g = self.grazing_value(z)
            if g is None:
                return None
            ev = CurveEval(z, G, M, S, g, None, pending=lambda: self._difference(z, g, self.grazing_value))
        else:
            g, v, w = self.condition(M)
            if self.kind == "NS":
                ev = CurveEval(z, G, M, S, g, None, v, w, pending=lambda: self._ns_gradient(z, g, M, v, w))
            else:
                ev = CurveEval(z, G, M, S, g, None, v, w, pending=lambda: self._bordered_gradient(z, v, w))
        if lazy:
            return ev
        return ev if ev.complete() else None

    def _exact(self, z) -> bool:
        """Whether both parameters have the kernel's exact sensitivity columns at z."""
        p = self.at(z)
        return p is not None and all(name in models.of(p).exact_sensitivity for name in self.names)

    def _grazing_exact(self, z) -> CurveEval | None:
        """A grazing evaluation from one flow: the orbit, both parameter columns, the extremum
        and its exact gradient (`flow`'s ``stat_gradient``), in place of a flow for the
        extremum and n + 2 more for its difference quotients."""
        p = self.at(z)
        fl = flow(p, z[:-2], self.period, monodromy=True, sensitivity=self.names, stats=True,
                  stat_gradient=self.slot, tol=self.tol)
        if not fl.success:
            return None
        grad = fl.stat_gradient.copy()
        if self.clearance in self.names:      # g = extremum + sign * clearance
            grad[-2 + self.names.index(self.clearance)] += self.sign
        g = float(fl.stats[self.slot] + self.sign * getattr(p, self.clearance))
        return CurveEval(z, fl.end - z[:-2], fl.monodromy, fl.sensitivity, g, grad)

    def _ns_condition(self, z) -> float | None:
        M = self._monodromy(z)
        return None if M is None else self.condition(M)[0]

    def _bordered_gradient(self, z, v, w):
        """-w^T dA/dz v from exact first derivatives at x +- eps v (see the module docstring)."""
        along = self._along(z, v)
        return None if along is None else -np.concatenate([w @ along[0], w @ along[1]])

    def _along(self, z, v):
        """(dM, dS) along v: column k of dM is D2P[v, e_k], dS = d(M v)/dlam, by central differences
        of the exact monodromy and parameter columns at x +- eps v; None when a flow fails."""
        eps = self._steps(z, v)
        shifted = []
        for sgn in (1.0, -1.0):
            y = z.copy()
            y[:-2] += sgn * eps * v
            out = self._orbit(y)
            if out is None:
                return None
            shifted.append(out)
        return (shifted[0][1] - shifted[1][1]) / (2 * eps), (shifted[0][2] - shifted[1][2]) / (2 * eps)

    def _ns_gradient(self, z, g, M, v, w):
        """dg/dz for NS: -w^T dC2(M) v = <dM, C> with C = W M V (see the module docstring), along
        the right singular vectors of C that carry it; forward differences of g when more than
        NS_DIRECTIONS do (far from the curve)."""
        n = len(M)
        C = _antisymmetric(w, n) @ M @ _antisymmetric(v, n)
        U, sigma, Vt = np.linalg.svd(C)
        rank = int(np.sum(sigma > NS_RANK_TOL * sigma[0])) if sigma[0] > 0 else 0
        if not 0 < rank <= NS_DIRECTIONS:
            return self._difference(z, g, self._ns_condition)
        grad = np.zeros(z.size)
        for r in range(rank):
            along = self._along(z, Vt[r])
            if along is None:
                return None
            grad += sigma[r] * np.concatenate([U[:, r] @ along[0], U[:, r] @ along[1]])
        return grad

    def _difference(self, z, value, fn):
        """Forward differences of the scalar fn (``value`` at z) along the n + 2 coordinates.

        Only Newton's matrix uses them, never the residual, so their O(h)
        error slows the corrector's convergence slightly and moves no point.
        """
        steps = self._steps(z)
        grad = np.empty(z.size)
        for k in range(z.size):
            y = z.copy()
            y[k] += steps[k]
            hi = fn(y)
            if hi is None:
                return None
            grad[k] = (hi - value) / steps[k]
        return grad

    def renew_borders(self, ev: CurveEval) -> None:
        """Borders from the accepted point: keeps the bordered matrix far from singular."""
        if ev.v is not None:
            self.borders = (ev.w / np.linalg.norm(ev.w), ev.v / np.linalg.norm(ev.v))

    def orbit_evaluation(self, ev: CurveEval) -> tuple[OrbitProblem, Evaluation]:
        """The same orbit as a one-parameter (lam1) problem, for `geardyn.analyses.bifurcations.point`."""
        p = self.at(ev.z)
        return (OrbitProblem(p, self.names[0], self.period, self.tol),
                Evaluation(ev.z[:-2].copy(), float(ev.z[-2]), ev.G, ev.M, ev.S[:, 0]))


class _Linearization:
    """`geardyn.numerics.newton.Linearization` whose Jacobian is made when Newton takes a step."""

    __slots__ = ("F", "data", "_a")

    def __init__(self, F, data, a):
        self.F, self.data, self._a = F, data, a

    @property
    def J(self) -> np.ndarray:
        return np.vstack([self.data.jacobian(), self._a])

    @property
    def size(self) -> float:
        return float(np.max(np.abs(self.F)))


def correct(problem: CurveProblem, z0: np.ndarray, a: np.ndarray, c: float,
            max_update: float = np.inf, start: CurveEval | None = None) -> tuple[CurveEval | None, int]:
    """Newton on [F(z); a . z - c] = 0 from z0; (evaluation, Newton evaluations), None on divergence.

    An iteration past the second that does not halve max |F| gives up (the
    caller halves its step rather than spend evaluations on a poor predictor).
    ``start``: the evaluation at z0, when the caller has it. The gradient of the
    condition is computed only at points Newton steps from and at the point it
    converges to (the tangent needs it), not at a point where it gives up.
    """
    opt = problem.options
    first = [start]

    def evaluate(z):
        ev, first[0] = (first[0], None) if first[0] is not None else (problem.evaluate(z, lazy=True), None)
        if ev is None or not np.isfinite(ev.g):
            return None
        return _Linearization(np.concatenate([ev.G, [ev.g, a @ z - c]]), ev, a)

    tol = np.concatenate([np.full(len(z0) - 2, opt.residual), [opt.condition, 1e-10]])
    try:
        out = newton(evaluate, z0, NewtonSettings(tol=tol, max_steps=opt.max_newton - 1,
                                                  max_step=max_update, contraction=0.5))
    except GradientFailed:      # where the eager evaluation returned None: Newton failed there
        return None, 0
    if not out.success or not out.last.data.complete():
        return None, out.steps + 1
    return out.last.data, out.steps + 1


def tangent(ev: CurveEval, previous: np.ndarray) -> np.ndarray:
    """Unit null vector of DF, oriented along ``previous``."""
    J = ev.jacobian()
    try:
        t = np.linalg.solve(np.vstack([J, previous]), _unit(previous.size, -1))
    except np.linalg.LinAlgError:
        t = np.linalg.svd(J)[2][-1]
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0 else -t

