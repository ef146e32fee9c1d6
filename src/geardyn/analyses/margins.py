"""Operating margins: from a rated point, the nearest boundary of its attractor in each direction.

The attractor at the rated point (`find_attractor`) is continued in one parameter, up and down,
by the continuation of `geardyn.numerics.continuation` (pseudo-arclength, exact monodromy); the
first test function of `geardyn.analyses.bifurcations` that changes sign on the way (PD, SN,
NS or a grazing of a switching surface) is located by `locate_bifurcation` to the
continuation's ``locate_tol``, exactly as `geardyn diagram` locates it. That point is the
boundary; its kind says what happens there:

================================ ===================================================
test function                    kind
================================ ===================================================
grazing of the mesh, x5 = +b     tooth separation (the teeth begin or stop to separate)
grazing of the mesh, x5 = -b     back-flank contact
grazing of a bearing clearance   bearing clearance
PD                               period doubling
SN                               fold/jump (the attractor ends; the motion jumps)
NS                               torus (quasi-periodic motion is born)
================================ ===================================================

What lies beyond is the attractor found a step ``beyond`` (relative, default 1 %) past the
boundary, starting from the boundary orbit. A rated attractor that is not periodic has no
branch to continue: its margins are reported as not available, with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.analyses.attractor import PERIODIC, Attractor, find_attractor
from geardyn.analyses.bifurcations import Bifurcation, changes, locate_bifurcation, point
from geardyn.errors import GeardynError
from geardyn.numerics.continuation import ContinuationOptions, OrbitProblem, pseudo_arclength

KINDS = {"PD": "period doubling", "SN": "fold/jump", "NS": "torus"}


@dataclass(frozen=True, slots=True)
class Boundary:
    """The nearest boundary in one direction (``bifurcation`` None: none inside the search range)."""

    parameter: str
    direction: int               # +1 up, -1 down
    start: float
    limit: float                 # end of the search range
    kind: str
    bifurcation: Bifurcation | None
    beyond: Attractor | None
    message: str = ""
    reason: str = ""             # why the search stopped without a boundary (the continuation's words)

    @property
    def value(self) -> float | None:
        return None if self.bifurcation is None else self.bifurcation.value


def boundary_kind(model, bif: Bifurcation) -> str:
    if bif.type != "grazing":
        return KINDS[bif.type]
    if "bearing" in bif.detail:
        return "bearing clearance"
    mesh = model.surfaces[model.contact]
    if f"= -{mesh.clearance}" in bif.detail:
        return "back-flank contact"
    return "tooth separation"


def nearest_boundary(params, attractor: Attractor, name: str, direction: int, limit: float, *,
                     options: ContinuationOptions = ContinuationOptions(), beyond: float = 0.01,
                     progress=None) -> Boundary:
    """The first located boundary of ``attractor`` (periodic, at ``params``) along ``name``."""
    if direction not in (1, -1):
        raise GeardynError(f"direction must be +1 or -1, got {direction!r}")
    lam0 = float(getattr(params, name))
    if not (limit - lam0) * direction > 0:
        raise GeardynError(f"the search limit {name} = {limit} is not on the {'up' if direction > 0 else 'down'}"
                           f" side of {lam0}")
    empty = dict(parameter=name, direction=direction, start=lam0, limit=limit)
    if attractor.kind != PERIODIC:
        return Boundary(kind="", bifurcation=None, beyond=None, **empty,
                        message=f"the attractor is {attractor.kind}: no branch to continue")
    problem = OrbitProblem(params, name, attractor.period)
    ev = problem.evaluate(attractor.state, lam0)
    if ev is None:
        return Boundary(kind="", bifurcation=None, beyond=None, **empty, message="the orbit could not be evaluated")
    t0 = np.zeros(len(ev.x) + 1)
    t0[-1] = float(direction)
    lo, hi = sorted((lam0, limit))
    gen = pseudo_arclength(problem, ev, t0, options, lambda lam: lo <= lam <= hi)
    prev, prev_t = point(problem, ev), t0
    model = models.of(params)
    while True:
        try:
            step = next(gen)
        except StopIteration as stop:
            word = "up to" if direction > 0 else "down to"
            return Boundary(kind="", bifurcation=None, beyond=None, **empty, reason=str(stop.value),
                            message=f"no boundary {word} {name} = {limit:.6g} ({stop.value})")
        pt = point(problem, step.ev)
        if progress is not None:
            progress(pt.lam)
        found = []
        for test in changes(prev, pt):
            bif = locate_bifurcation(problem, test, prev, prev_t, pt, options, 0)
            if bif is not None:
                found.append(bif)
        if found:
            bif = min(found, key=lambda b: abs(b.value - prev.lam))
            if (bif.value - lam0) * direction < 0:     # the branch folded back past the start
                bif = max(found, key=lambda b: (b.value - lam0) * direction)
            return Boundary(kind=boundary_kind(model, bif), bifurcation=bif,
                            beyond=attractor_beyond(params, name, bif, direction, beyond), **empty)
        prev, prev_t = pt, step.t


def attractor_beyond(params, name: str, bif: Bifurcation, direction: int, step: float) -> Attractor | None:
    """The attractor a relative ``step`` past the boundary, from the boundary orbit."""
    value = bif.value + direction * step * max(abs(bif.value), 1e-2)
    try:
        p = params.replace(**{name: value})
        x = bif.state if bif.eigenvector is None else bif.state + 1e-3 * bif.eigenvector
        return find_attractor(p, x)
    except GeardynError:
        return None
