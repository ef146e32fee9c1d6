"""Bifurcation test functions along a branch, and their location.

Between two accepted continuation points a bifurcation shows as a sign
change of its test function:

- PD: det(M + I), real; changes sign when a real multiplier crosses -1.
- SN: det(M - I); changes sign when a real multiplier crosses +1 (a fold).
- NS: the bialternate product prod_{i<j} (mu_i mu_j - 1); changes sign when a
  complex pair crosses the unit circle (mu mu* = 1). Real pairs with
  mu_i mu_j = 1 (neutral saddles) change it too, so NS is reported only when
  the number of complex multipliers outside the unit circle changes as well.
- grazing: the orbit's extrema of x5 (and x1, x3 when b1, b2 > 0) minus or
  plus the clearance; a zero is a tangency with x = b or x = -b, where the
  impact state changes and the multipliers move non-smoothly.

Each is located by Brent's method on arclength from the earlier point
(predict along its tangent, correct back onto the branch), until the
parameter bracket is below ``locate_tol``. Near a cascade the multipliers of
a long-period orbit move by 1e4 per unit parameter, so that bracket can leave
the multiplier 1e-4 from the circle: the search then goes on inside the last
sign change until the defining condition holds to `RESIDUAL` / 100. A point
where it still does not hold (a test function that jumps, at a grazing, or a
correction that failed) is kept with ``located=False`` and its residual.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from geardyn import models
from geardyn.numerics.continuation import ContinuationOptions, Evaluation, OrbitProblem, correct
from geardyn.numerics.floquet import Floquet, floquet
from geardyn.numerics.integrate import flow
from geardyn.kernel import layout as L
from geardyn.numerics.metrics import OrbitMetrics, metrics_from_stats

#: A bifurcation counts as located when its defining condition holds to this:
#: a real multiplier within RESIDUAL of -1 (PD) or +1 (SN), a complex pair
#: within RESIDUAL of the unit circle (NS); a grazing extremum within
#: GRAZING_RESIDUAL of its surface.
RESIDUAL = 1e-6
GRAZING_RESIDUAL = 1e-7
#: Multipliers with a larger imaginary part form a complex pair.
REAL_PAIR = 1e-9

_CONTACT_GRAZING = {("min", -1): "contact-loss grazing", ("max", -1): "re-contact grazing",
                    ("min", +1): "back-side grazing", ("max", +1): "back-side grazing"}


@functools.cache
def grazing_table(model) -> tuple[tuple[str, int, int, int, str], ...]:
    """(name, stats slot, sign of the clearance, surface index, description) of each grazing.

    Four per switching surface: its minimum and maximum touching +clearance
    (sign -1) or -clearance (sign +1), e.g. "x5min-b": min x5 = b.
    """
    out = []
    for q, s in enumerate(model.surfaces):
        for sign in (-1, +1):
            for ext in ("min", "max"):
                kind = (_CONTACT_GRAZING[ext, sign] if q == model.contact
                        else f"{s.description} grazing")
                level = f"{'-' if sign > 0 else ''}{s.clearance}"
                out.append((f"{s.name}{ext}{'-' if sign < 0 else '+'}{s.clearance}",
                            L.extremum_slot(q, ext), sign, q, f"{kind}: {ext} {s.name} = {level}"))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class BranchPoint:
    """Everything known about one orbit on a branch."""

    lam: float
    x: np.ndarray
    floquet: Floquet
    metrics: OrbitMetrics
    section: np.ndarray      # (period, dimension) the orbit's section points
    tests: dict              # test-function values by name
    unstable_complex: int    # complex multipliers outside the unit circle
    contact: int             # the state component the model records at its section points


@dataclass(frozen=True, slots=True)
class Bifurcation:
    """A bifurcation point found on a branch.

    ``residual`` is how far its defining condition is from holding (see
    `residual`); ``located`` says whether it holds to the promised `RESIDUAL`
    (`GRAZING_RESIDUAL` for grazing). An unlocated point is the best one found
    in the bracket where the test function changed sign.
    """

    type: str                # "PD", "SN", "NS" or "grazing"
    parameter: str
    value: float
    period: int
    multipliers: np.ndarray
    state: np.ndarray
    detail: str
    branch: int
    eigenvector: np.ndarray | None = None
    located: bool = False    # not claimed unless shown (make_bifurcation sets both)
    residual: float = np.inf

    def record(self) -> dict:
        return {"type": self.type, "parameter": self.parameter, "value": self.value,
                "period": self.period, "detail": self.detail, "branch": self.branch,
                "located": self.located, "residual": self.residual,
                "multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
                "state": [float(v) for v in self.state]}


def residual(name: str, pt: BranchPoint) -> float:
    """How far test ``name`` is from its defining condition at ``pt``.

    PD: min |mu + 1|; SN: min |mu - 1|; NS: min ||mu| - 1| over the complex
    multipliers (inf when there are none); grazing: |extremum -+ clearance|.
    """
    mu = pt.floquet.multipliers
    if name == "PD":
        return float(np.min(np.abs(mu + 1.0)))
    if name == "SN":
        return float(np.min(np.abs(mu - 1.0)))
    if name == "NS":
        pair = mu[np.abs(mu.imag) > REAL_PAIR]
        return float(np.min(np.abs(np.abs(pair) - 1.0))) if pair.size else np.inf
    return abs(pt.tests[name])


def promised(name: str) -> float:
    """The residual below which a point of test ``name`` counts as located."""
    return RESIDUAL if name in ("PD", "SN", "NS") else GRAZING_RESIDUAL


def point(problem: OrbitProblem, ev: Evaluation) -> BranchPoint:
    """Floquet multipliers, metrics, section points and test functions of a corrected orbit."""
    p = problem.at(ev.lam)
    fl = flow(p, ev.x, problem.period, stats=True, tol=problem.tol).raise_on_failure()
    fq = floquet(ev.M)
    mu = fq.multipliers
    tests = {"PD": float(np.prod(1.0 + mu).real), "SN": float(np.prod(mu - 1.0).real)}
    iu = np.triu_indices(mu.size, 1)
    tests["NS"] = float(np.prod(mu[iu[0]] * mu[iu[1]] - 1.0).real)
    model = models.of(p)
    active = model.active_surfaces(p)
    for name, slot, sign, q, _ in grazing_table(model):
        clearance = getattr(p, model.surfaces[q].clearance)
        if not active[q] or (clearance == 0 and sign > 0):
            continue   # not watched, or x = b and x = -b are the same surface
        tests[name] = float(fl.stats[slot] + sign * clearance)
    unstable_complex = int(np.sum((np.abs(mu.imag) > REAL_PAIR) & (np.abs(mu) > 1.0)))
    return BranchPoint(ev.lam, ev.x, fq, metrics_from_stats(p, fl.stats), fl.strobe[:-1],
                       tests, unstable_complex, model.section_component)


def changes(a: BranchPoint, b: BranchPoint) -> list[str]:
    """Names of the test functions that change sign from a to b."""
    out = []
    for name, va in a.tests.items():
        vb = b.tests.get(name)
        if vb is None or (va > 0) == (vb > 0):
            continue
        if name == "NS" and a.unstable_complex == b.unstable_complex:
            continue
        if name in ("PD", "SN") and _kind_switch(a, b, name):
            continue
        out.append(name)
    return out


def _kind_switch(a, b, name) -> bool:
    """det(M -+ I) also changes sign when no real multiplier is near -+1 (a pair turning complex
    far from the circle cannot do that, so this only filters numerical noise at tiny values)."""
    target = -1.0 if name == "PD" else 1.0
    near = lambda pt: np.min(np.abs(pt.floquet.multipliers - target))  # noqa: E731
    return min(near(a), near(b)) > 0.5


def locate(problem: OrbitProblem, fn, a: BranchPoint, ta: np.ndarray, b: BranchPoint,
           options: ContinuationOptions, distance=None,
           promise: float = RESIDUAL) -> tuple[BranchPoint, Evaluation, bool] | None:
    """The zero of ``fn(point)`` between a and b on the branch (fn changes sign from a to b).

    Returns (point, evaluation, located); None when no point could be corrected.

    Brent's method on the arclength s along a's tangent; each trial point is
    corrected back onto the branch. The arclength tolerance corresponds to a
    parameter bracket of locate_tol / 100. ``distance(point)``, when given,
    says how far the defining condition is from holding, and located means
    distance <= ``promise``. Where the first pass leaves it above a tenth of
    the promise, Brent goes on inside the narrowest sign change found, down to
    rounding, and stops once it is below a hundredth. Without ``distance``,
    located means that Brent converged. If a correction fails on the way
    (near a pitchfork the hyperplane can also meet the other branch), the
    evaluated point with the smallest |fn| stands for the zero.
    """
    ua = np.append(a.x, a.lam)
    hi = float(ta @ (np.append(b.x, b.lam) - ua))
    reach = 2.0 * abs(hi) + 1e-9   # the predictor's error scales with the whole step
    corrected = {}     # s -> (fn, point, evaluation)
    refining = False

    def f(s):
        if s not in corrected:
            ev, _ = correct(problem, ua + s * ta, ta, options, max_update=reach)
            if ev is None:
                raise _CorrectionFailed
            pt = point(problem, ev)
            corrected[s] = (fn(pt), pt, ev)
        if refining and distance(corrected[s][1]) <= promise / 100:
            raise _Close(s)
        return corrected[s][0]

    s = _brent(f, 0.0, hi, 1e-2 * options.locate_tol / max(abs(ta[-1]), 1e-3))
    converged = s is not None
    if distance is not None and (s is None or distance(corrected[s][1]) > promise / 10):
        bracket = _narrowest_sign_change(corrected)
        if bracket is not None:
            refining = True
            refined = _brent(f, *bracket, 1e-15 * max(abs(hi), 1e-300))
            s = refined if refined is not None else s
    if not corrected:
        return None
    if s is None:
        s = min(corrected, key=lambda k: abs(corrected[k][0]))
    pt, ev = corrected[s][1:]
    return pt, ev, (distance(pt) <= promise if distance is not None else converged)


def brentq(f, lo, hi, **kw):
    """scipy.optimize.brentq, imported on first use: a map line imports this module, and
    scipy.optimize would cost every map command about a second of imports."""
    from scipy.optimize import brentq as scipy_brentq

    return scipy_brentq(f, lo, hi, **kw)


def _brent(f, lo, hi, xtol):
    """brentq's root, the point that stopped it early, or None when it failed."""
    try:
        return brentq(f, lo, hi, xtol=xtol, maxiter=100)
    except _Close as stop:
        return stop.s
    except (_CorrectionFailed, ValueError, RuntimeError):
        return None


def _narrowest_sign_change(corrected):
    """The adjacent pair of evaluated arclengths with the narrowest sign change of fn."""
    pairs = [(a, b) for a, b in pairwise(sorted(corrected))
             if (corrected[a][0] > 0) != (corrected[b][0] > 0)]
    return min(pairs, key=lambda p: p[1] - p[0]) if pairs else None


class _CorrectionFailed(Exception):
    pass


class _Close(Exception):
    def __init__(self, s):
        self.s = s


def locate_bifurcation(problem: OrbitProblem, name: str, a: BranchPoint, ta: np.ndarray,
                       b: BranchPoint, options: ContinuationOptions, branch: int) -> Bifurcation | None:
    """The bifurcation of test ``name`` between a and b (its test function changes sign)."""
    loc = locate(problem, lambda q: q.tests[name], a, ta, b, options,
                 distance=lambda q: residual(name, q), promise=promised(name))
    return None if loc is None else make_bifurcation(problem, name, *loc, branch)


def make_bifurcation(problem: OrbitProblem, name: str, pt: BranchPoint, ev: Evaluation,
                     located: bool, branch: int) -> Bifurcation:
    """The record of a bifurcation point; PD and SN carry their critical eigenvector."""
    mu = pt.floquet.multipliers
    common = {"located": bool(located), "residual": residual(name, pt)}
    if name in ("PD", "SN"):
        target = -1.0 if name == "PD" else 1.0
        k = int(np.argmin(np.abs(mu - target)))
        return Bifurcation(name, problem.name, pt.lam, problem.period, mu, pt.x,
                           f"multiplier {mu[k].real:+.8f}", branch,
                           critical_eigenvector(ev.M, target), **common)
    if name == "NS":
        k = int(np.argmin(np.abs(np.abs(mu) - 1.0) + 10.0 * (np.abs(mu.imag) < REAL_PAIR)))
        return Bifurcation("NS", problem.name, pt.lam, problem.period, mu, pt.x,
                           f"complex pair |mu| = {abs(mu[k]):.8f}, arg = {abs(np.angle(mu[k])):.4f}",
                           branch, **common)
    detail = next(d for n, *_, d in grazing_table(models.of(problem.params)) if n == name)
    return Bifurcation("grazing", problem.name, pt.lam, problem.period, mu, pt.x, detail, branch,
                       **common)


def critical_eigenvector(M: np.ndarray, target: float) -> np.ndarray:
    """Real unit eigenvector of M for the eigenvalue nearest ``target``."""
    w, V = np.linalg.eig(M)
    k = int(np.argmin(np.abs(w - target)))
    v = V[:, k].real
    return v / np.linalg.norm(v)
