"""One-parameter bifurcation diagrams: continuation with branch switching, and brute force.

`continue_orbits` follows the period-n orbit from the start of the range,
locates PD, SN, NS and grazing points, switches at every PD to the
period-2n branch (up to ``max_period``) and follows cascades and their
reverse (period bubbling) automatically: a period-2n branch that shrinks back
onto its period-n parent ends there, and the PD where it lands is not
switched at again. `brute_force` is the classic picture: section x5 against
the parameter from plain simulation, the state carried over from point to
point, up or down, an independent check on the continuation.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np

from geardyn import models
from geardyn.analyses.attractor import PERIODIC, find_attractor, simulate, static_equilibrium
from geardyn.analyses.bifurcations import Bifurcation, BranchPoint, changes, locate, locate_bifurcation, point
from geardyn.numerics.continuation import ContinuationOptions, OrbitProblem, pseudo_arclength
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, flow
from geardyn.numerics.metrics import metrics_from_stats
from geardyn.models.params import GearParams
from geardyn.numerics.shooting import shoot

#: A period-2n orbit whose points x and P^n(x) are closer than this has merged into period n.
MERGE_TOL = 1e-4


@dataclass
class Branch:
    """A continued branch of period-``period`` orbits, column by column."""

    index: int
    parameter: str
    period: int
    points: list[BranchPoint]
    parent: int | None
    end: str = ""

    def column(self, name: str) -> np.ndarray:
        """``values``, ``stable``, ``max_multiplier``, a metric (``dc1`` ...), or ``section_contact``."""
        pts = self.points
        if name == "values":
            return np.array([p.lam for p in pts])
        if name == "stable":
            return np.array([p.floquet.stable for p in pts])
        if name == "max_multiplier":
            return np.array([p.floquet.max_modulus for p in pts])
        if name == "multipliers":
            return np.array([p.floquet.multipliers for p in pts])
        if name == "section_contact":
            return np.array([p.section[:, p.contact] for p in pts])
        if name == "states":
            return np.array([p.x for p in pts])
        return np.array([getattr(p.metrics, name) for p in pts])


@dataclass
class Sweep:
    """A brute-force sweep: section points and window metrics at each parameter value."""

    parameter: str
    direction: str
    values: np.ndarray
    section_contact: np.ndarray         # (m, record)
    period: np.ndarray             # 0 where no period <= max_period was seen
    impact: np.ndarray
    dc1: np.ndarray
    dc2: np.ndarray
    dlc: np.ndarray
    rms: np.ndarray

    def period_changes(self) -> list[tuple[float, int, int]]:
        """(midpoint, period before, period after) where the detected period doubles or halves."""
        out = []
        for i in range(1, len(self.values)):
            a, b = self.period[i - 1], self.period[i]
            if a > 0 and b > 0 and (b == 2 * a or a == 2 * b):
                out.append((0.5 * (self.values[i - 1] + self.values[i]), int(a), int(b)))
        return out


@dataclass
class Diagram:
    """A bifurcation diagram along one parameter.

    ``branches`` are the continued branches, ``bifurcations`` the located points on
    them, ``sweeps`` the brute-force sweeps drawn behind them. ``meshes``: a train's
    per-mesh metrics over every branch point, the branches one after the other
    (`geardyn.analyses.train.MESH_FIELDS`, each (points, meshes); empty for a model
    without meshes).
    """

    params: GearParams
    parameter: str
    lo: float
    hi: float
    branches: list[Branch] = field(default_factory=list)
    bifurcations: list[Bifurcation] = field(default_factory=list)
    sweeps: list[Sweep] = field(default_factory=list)
    meshes: dict = field(default_factory=dict)


def _continue_branch(problem, start_ev, t0, index, parent, lo, hi, options, switched, progress):
    """Follow one branch; a switched period-2n branch ends where it merges back into period n."""
    branch = Branch(index, problem.name, problem.period, [point(problem, start_ev)], parent)
    found: list[Bifurcation] = []
    inside = lambda lam: lo <= lam <= hi  # noqa: E731
    gen = pseudo_arclength(problem, start_ev, t0, options, inside, exact_first_tangent=switched)
    prev, prev_t = branch.points[0], t0 / np.linalg.norm(t0)
    half = problem.period // 2 if switched else 0
    gap = lambda pt: pt.section[half] - pt.section[0]  # noqa: E731  x vs P^n(x) on a 2n-orbit
    first = True
    while True:
        try:
            step = next(gen)
        except StopIteration as stop:
            branch.end = stop.value
            break
        pt = point(problem, step.ev)
        if half and (np.max(np.abs(gap(pt))) < MERGE_TOL or (not first and gap(pt) @ gap(prev) <= 0)):
            # x and P^n(x) meet or swap sides: the branch reached a period-n
            # orbit. A genuine merge is a PD of that orbit (a multiplier -1);
            # otherwise the corrector jumped onto the doubled period-n orbit.
            end = pt
            if not first and gap(pt) @ gap(prev) <= 0:
                g0 = gap(prev)
                loc = locate(problem, lambda q: float(gap(q) @ g0), prev, prev_t, pt, options)
                end = loc[0] if loc is not None else pt
            if np.linalg.norm(gap(end)) < 0.05 * np.linalg.norm(gap(prev)) or first:
                branch.end = _merge_reason(problem, end, half, first)
                if branch.end.startswith("merges"):
                    branch.points.append(end)
                break
        if not first:  # the switch point itself is a branch point: nothing to locate there
            for name in changes(prev, pt):
                bif = locate_bifurcation(problem, name, prev, prev_t, pt, options, index)
                if bif is not None and not _seen(found, bif.type, bif.value):
                    found.append(bif)
        first = False
        branch.points.append(pt)
        prev, prev_t = pt, step.t
        if progress is not None:
            progress(branch, pt)
    found.sort(key=lambda b: b.value)
    return branch, found


def _merge_reason(problem, pt, half, first) -> str:
    p = problem.at(pt.lam)
    fl = flow(p, pt.x, half, monodromy=True, tol=problem.tol)
    if not fl.success:
        return f"lost: the period-{half} orbit at {problem.name} = {pt.lam:.6g} failed: {fl.message}"
    mu = np.linalg.eigvals(fl.monodromy)
    if not first and np.min(np.abs(mu + 1.0)) < 0.05:
        return f"merges into the period-{half} branch at {problem.name} = {pt.lam:.8g}"
    return (f"lost: the corrector fell onto the doubled period-{half} orbit at "
            f"{problem.name} = {pt.lam:.6g}")


def _seen(found, kind, lam) -> bool:
    return any(b.type == kind and abs(b.value - lam) < 1e-7 for b in found)


def continue_orbits(params: GearParams, name: str, lo: float, hi: float, *,
                    period: int | None = None, guess=None, max_period: int = 8,
                    options: ContinuationOptions = ContinuationOptions(),
                    tol: Tolerances = DEFAULT_TOL, progress=None) -> Diagram:
    """Continue the orbit at ``name = lo`` to ``hi``, switching to the doubled period at every PD.

    Pseudo-arclength continuation of period-n orbits through folds and unstable
    stretches; PD, SN, NS and grazing points are located and reported with their
    multipliers. At every PD the period-2n branch is started from the critical
    eigenvector and followed, up to ``max_period``, until it merges back into its
    parent.

    Parameters
    ----------
    params : GearParams or SdofParams
        The model's parameters; ``name`` starts at ``lo``.
    name : str
        Any scalar parameter (b and omega have exact derivatives, the others a
        central difference).
    lo, hi : float
        The range.
    period : int, optional
        Start from the period-``period`` orbit nearest ``guess`` (default: the
        attractor at ``lo``).
    guess : array_like, optional
        Initial state or guess at ``lo``.
    max_period : int
        Follow period doublings up to this period.
    options : ContinuationOptions
        Step control and tolerances.
    tol : Tolerances
        Integration tolerances.
    progress : callable, optional
        Called as ``progress(branch, point)`` after every continuation point.

    Returns
    -------
    Diagram
        ``branches`` (each with ``column(name)``), ``bifurcations`` (type, value,
        period, located, residual, multipliers) and ``sweeps`` (none here; see
        `brute_force`).

    Examples
    --------
    >>> from geardyn import GearParams, continue_orbits
    >>> d = continue_orbits(GearParams(b=0.1), "omega", 1.0, 2.0, max_period=8)
    >>> [(b.type, round(b.value, 5), b.period) for b in d.bifurcations][:3]
    [('grazing', 1.34107, 1), ('SN', 1.34343, 1), ('grazing', 1.34392, 1)]
    """
    _check_range(name, lo, hi)
    p0 = params.replace(**{name: lo})
    if period is None:
        att = find_attractor(p0, guess, tol=tol)
        if att.kind != PERIODIC:
            raise ConvergenceError(f"the attractor at {name} = {lo} is {att.kind}, not periodic: "
                                   "start the range where the motion is periodic, or give --period")
        period, x = att.period, att.state
    else:
        x = guess if guess is not None else flow(p0, static_equilibrium(p0), 200).end
        shot = shoot(p0, x, period, tol=tol)
        if not shot.success:
            raise ConvergenceError(f"no period-{period} orbit at {name} = {lo}: {shot.message}")
        x = shot.state
    diagram = Diagram(params, name, lo, hi)
    problem = OrbitProblem(params, name, period, tol)
    t0 = np.zeros(len(x) + 1)
    t0[-1] = 1.0
    queue = deque([(problem, problem.evaluate(x, lo), t0, None, False)])
    switches: list[dict] = []          # PD points queued for branch switching
    while queue:
        problem, ev, t0, parent, switched = queue.popleft()
        branch, found = _continue_branch(problem, ev, t0, len(diagram.branches), parent, lo, hi,
                                         options, switched, progress)
        if switched and branch.end.startswith("merges"):
            lam_end = branch.points[-1].lam
            near = [sw for sw in switches
                    if sw["period"] == problem.period // 2 and abs(sw["value"] - lam_end) < 1e-3]
            for sw in near:
                sw["done"] = True
            if near:   # the branch ends at the PD it merges into, located on the parent
                pd = min(near, key=lambda sw: abs(sw["value"] - lam_end))["bif"]
                branch.end = (f"merges into the period-{pd.period} branch at its PD, "
                              f"{name} = {pd.value:.8g}")
        same = next((a for a in diagram.branches if same_branch(a, branch)), None)
        if same is None:
            diagram.branches.append(branch)
            diagram.bifurcations += found
        else:   # found twice (e.g. from both of its PDs): listed once, the more complete of the two
            found = _keep_one(diagram, same, branch, found)
        for bif in found:
            if bif.type == "PD" and 2 * problem.period <= max_period and not any(
                    sw["period"] == problem.period and abs(sw["value"] - bif.value) < 1e-6
                    for sw in switches):
                switches.append({"period": problem.period, "value": bif.value, "bif": bif,
                                 "done": False})
        for sw in switches:
            if sw["done"] or sw.get("queued"):
                continue
            sw["queued"] = True
            bif = sw["bif"]
            doubled = OrbitProblem(params, name, 2 * sw["period"], tol)
            ev2 = doubled.evaluate(bif.state, bif.value)
            if ev2 is not None:
                queue.append((doubled, ev2, np.append(bif.eigenvector, 0.0), bif.branch, True))
        # a queued switch whose PD was reached by a merging branch is dropped
        queue = deque(q for q in queue if not _reached(q, switches))
    if models.of(params).meshes:     # a train: every mesh's metrics at every branch point too
        from geardyn.analyses.train import branch_meshes
        diagram.meshes = branch_meshes(diagram)
    return diagram


#: Fraction of a branch's orbits that must lie on another branch for the two to be one branch.
SAME_FRACTION = 0.9


def same_branch(a: Branch, b: Branch) -> bool:
    """Whether ``b`` is ``a`` again: the same period and the same orbits at common parameter values.

    Each orbit of ``b`` whose parameter lies in ``a``'s range is compared with the polyline of
    ``a``'s orbits in (parameter, section points) space, its section points taken in every cyclic
    order (a period-n orbit may be entered at any of its n section points): it lies on ``a`` when
    its distance to a segment is within 1e-3 plus a fifth of that segment's length (the chord
    error of the continuation steps). ``b`` is ``a`` when at least `SAME_FRACTION` of at least
    three such orbits lie on ``a``; two branches that only cross share one orbit, not most.
    """
    if a.period != b.period or len(a.points) < 2 or len(b.points) < 3:
        return False
    lam_a = a.column("values")
    lo, hi = lam_a.min(), lam_a.max()
    n = a.period
    pa = np.array([np.concatenate(([p.lam], p.section.ravel())) for p in a.points])
    seg0, seg = pa[:-1], np.diff(pa, axis=0)
    length = np.linalg.norm(seg, axis=1)
    common = [p for p in b.points if lo <= p.lam <= hi]
    if len(common) < 3:
        return False
    hits = 0
    for p in common:
        best = np.inf
        for k in range(n):
            q = np.concatenate(([p.lam], np.roll(p.section, k, axis=0).ravel()))
            s = np.clip(np.einsum("ij,ij->i", q - seg0, seg) / np.maximum(length ** 2, 1e-300), 0.0, 1.0)
            dist = np.linalg.norm(seg0 + s[:, None] * seg - q, axis=1) - 0.2 * length
            best = min(best, float(dist.min()))
        hits += best <= 1e-3
    return hits >= SAME_FRACTION * len(common)


def _keep_one(diagram: Diagram, old: Branch, new: Branch, found: list) -> list:
    """List ``old`` and its repeat ``new`` once, at ``old``'s index; returns the bifurcations kept new.

    The repeat replaces the first one when it is more complete: it merges back where the first was
    lost or left the range, or (both ending alike) it spans more of the parameter. Its
    bifurcations then replace the first one's, with the first one's index.
    """
    def score(br):
        lam = br.column("values")
        return (br.end.startswith("merges"), lam.max() - lam.min())
    if score(new) <= score(old):
        return []
    i = diagram.branches.index(old)
    new.index, new.parent = old.index, old.parent if old.parent is not None else new.parent
    diagram.branches[i] = new
    found = [replace(f, branch=old.index) for f in found]
    diagram.bifurcations = [f for f in diagram.bifurcations if f.branch != old.index] + found
    return found


def _reached(item, switches) -> bool:
    problem, ev, _, _, switched = item
    if not switched:
        return False
    return any(sw["done"] and 2 * sw["period"] == problem.period and abs(sw["value"] - ev.lam) < 1e-12
               for sw in switches)


def brute_force(params: GearParams, name: str, values, *, x0=None, transient: int = 300,
                record: int = 64, max_period: int = 16, tol: Tolerances = DEFAULT_TOL,
                progress=None) -> Sweep:
    """Plain simulation along ``values`` (in the given order), the state carried over.

    Parameters
    ----------
    params : GearParams or SdofParams
        The model's parameters.
    name : str
        The scalar parameter varied.
    values : array_like
        Its values, in sweep order (decreasing for a down-sweep).
    x0 : array_like, optional
        Initial state at the first value (default: the static equilibrium).
    transient : int
        Periods integrated before recording, at each value.
    record : int
        Section points recorded.
    max_period : int
        Largest period detected in them.
    tol : Tolerances
        Integration tolerances.
    progress : callable, optional
        Called after each value.

    Returns
    -------
    Sweep
        Per value: the recorded ``section_contact`` points, ``period`` (0 where
        none <= ``max_period`` was seen), ``impact``, ``dc1``, ``dc2``, ``dlc``, ``rms``.

    Examples
    --------
    >>> from geardyn import GearParams, brute_force
    >>> s = brute_force(GearParams(b=0.1), "omega", [1.2, 1.4, 1.6])
    >>> s.period, s.impact
    (array([1, 2, 1]), array([0, 2, 1]))
    """
    values = np.asarray(values, dtype=float)
    x = static_equilibrium(params.replace(**{name: values[0]})) if x0 is None else np.asarray(x0, float)
    m = len(values)
    sec = np.full((m, record), np.nan)
    per, imp = np.zeros(m, int), np.zeros(m, int)
    dc1, dc2, dlc, rms = (np.full(m, np.nan) for _ in range(4))
    for i, v in enumerate(values):
        p = params.replace(**{name: float(v)})
        fr, n = simulate(p, x, transient, record, max_period, tol)
        if not fr.success:   # restart from rest; the point stays NaN
            x = static_equilibrium(p)
            continue
        x = fr.end
        sec[i] = models.of(p).record(fr.strobe[1:])
        per[i] = n or 0
        met = metrics_from_stats(p, fr.stats)
        imp[i], dc1[i], dc2[i], dlc[i], rms[i] = met.impact, met.dc1, met.dc2, met.dlc, met.rms
        if progress is not None:
            progress(i)
    direction = "up" if m < 2 or values[-1] >= values[0] else "down"
    return Sweep(name, direction, values, sec, per, imp, dc1, dc2, dlc, rms)


def _check_range(name, lo, hi):
    if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
        raise GeardynError(f"--{name}: need a range with START < STOP, got {lo}:{hi}")
