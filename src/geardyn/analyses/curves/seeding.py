"""Curves of a plane: seeds from one-parameter diagrams, each followed once (`find_curves`)."""

from __future__ import annotations

import queue
import signal
from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.analyses.bifurcations import point
from geardyn.numerics.continuation import OrbitProblem
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, flow, warm_up
from geardyn.models.params import GearParams
from geardyn.analyses.curves.march import Curve, continue_curve
from geardyn.analyses.curves.plan import DIAGRAM, Plan
from geardyn.analyses.curves.problem import CurveOptions, CurveProblem


#: A seed whose orbit is this close (in (x, lam1, lam2)) to a computed curve is on it.
MERGE_TOL = 5e-3


DEFAULT_PARAMS = GearParams()


@dataclass(frozen=True, slots=True)
class Seed:
    """A located codimension-one point of a one-parameter diagram, to start a curve from."""

    kind: str
    period: int
    test: str | None
    z: np.ndarray
    origin: str      # which diagram found it, e.g. "b = 0.05"


def seeds_from_diagram(diagram, names: tuple[str, str], fixed: float) -> list[Seed]:
    """Seeds from the bifurcations of a `geardyn.analyses.diagram.Diagram` along one of ``names``.

    ``fixed`` is the value of the other parameter. A grazing point's test is
    the grazing test nearest zero at the point.
    """
    j = names.index(diagram.parameter)
    out = []
    for bif in diagram.bifurcations:
        lam = [0.0, 0.0]
        lam[j], lam[1 - j] = bif.value, fixed
        z = np.concatenate([bif.state, lam])
        test = None
        if bif.type == "grazing":
            problem = OrbitProblem(diagram.params.replace(**{names[1 - j]: fixed}), diagram.parameter,
                                   bif.period)
            ev = problem.evaluate(bif.state, bif.value)
            if ev is None:
                continue
            tests = point(problem, ev).tests
            test = min((k for k in tests if k not in ("PD", "SN", "NS")), key=lambda k: abs(tests[k]),
                       default=None)
            if test is None:
                continue
        out.append(Seed(bif.type, bif.period, test, z, f"{names[1 - j]} = {fixed:g}"))
    return out


def _on_curve(seed: Seed, curve: Curve, problem: CurveProblem, tol: float, cache: dict | None = None) -> bool:
    """Whether the seed's orbit (any of its n section points) lies on the polyline of the curve.

    ``cache``: a dict kept with the seed, which holds its orbit after the first check.
    """
    if curve.kind != seed.kind or curve.period != seed.period or curve.test != seed.test:
        return False
    cache = {} if cache is None else cache
    if "strobe" not in cache:
        p = problem.at(seed.z)
        fl = flow(p, seed.z[:-2], seed.period, tol=problem.tol)
        cache["strobe"] = fl.strobe[:-1] if fl.success else None
    if cache["strobe"] is None:
        return False
    Z = np.array([c.ev.z for c in curve.points])
    for x in cache["strobe"]:
        q = np.concatenate([x, seed.z[-2:]])
        if len(Z) == 1:
            d = np.linalg.norm(Z[0] - q)
        else:
            a, b = Z[:-1], Z[1:]
            ab = b - a
            s = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300),
                        0.0, 1.0)
            d = np.min(np.linalg.norm(a + s[:, None] * ab - q, axis=1))
        if d < tol:
            return True
    return False


def _seed_diagram(p, name, span, max_period, tol):
    """`continue_orbits` from the attractor at the range start, or from the period-1 orbit
    when that attractor is not periodic or has a period above ``max_period``."""
    from geardyn.analyses.attractor import PERIODIC, find_attractor
    from geardyn.analyses.diagram import continue_orbits

    att = find_attractor(p.replace(**{name: span[0]}), tol=tol)
    if att.kind == PERIODIC and att.period <= max_period:
        return continue_orbits(p, name, *span, period=att.period, guess=att.state,
                               max_period=max_period, tol=tol)
    return continue_orbits(p, name, *span, period=1, max_period=max_period, tol=tol)


def _line_seeds(params, names, box, along, value, max_period, tol):
    """Seeds from the diagram along names[along] at names[1 - along] = value: (seeds, note)."""
    p = params.replace(**{names[1 - along]: float(value)})
    try:
        d = _seed_diagram(p, names[along], box[along], max_period, tol)
    except GeardynError as exc:
        return [], f"no diagram along {names[along]} at {names[1 - along]} = {value:g}: {exc}"
    return [s for s in seeds_from_diagram(d, names, float(value)) if s.period <= max_period], None


def _curve_task(params, names, seed: Seed, box, tol, options) -> tuple[Curve | None, CurveProblem]:
    """The curve of one seed and its problem, in whichever process runs it (the same curve in any)."""
    problem = CurveProblem(params, names, seed.period, seed.kind, seed.test, tol, options)
    return continue_curve(problem, seed.z, box), problem


def find_curves(params: GearParams, names: tuple[str, str], box, *, seeds: int = 5,
                max_period: int = 8, options: CurveOptions = CurveOptions(),
                tol: Tolerances = DEFAULT_TOL, seed_values=None, workers: int = 1, progress=None,
                start_method: str | None = None):
    """Seed from one-parameter diagrams, continue every curve found, skip duplicate seeds.

    Diagrams run along names[0] at ``seeds`` values of names[1] (the
    centres of ``seeds`` equal bins of its range) and along names[1] at as
    many values of names[0]; ``seed_values`` = (values of names[1], values
    of names[0]) replaces those. Their seeds are taken in order (diagram by
    diagram), and a seed on a curve found before it is skipped. With
    ``workers`` > 1 the diagrams and the curves run together on a pool of
    that many processes, and the curves are kept in the same order with the
    same skips (`geardyn.analyses.curves.plan`), so the result does not depend
    on ``workers``; with one, everything runs in this process.
    ``progress(done, total)``, if given, is called as tasks are decided:
    diagrams finished and seeds skipped or continued, of the diagrams and the
    seeds known so far. Returns (curves with their problems, notes).

    Raises `geardyn.parallel.lines.Interrupted` on SIGINT or SIGTERM (the
    workers stopped; nothing is kept).
    """
    if seeds < 1:
        raise GeardynError(f"--seeds must be >= 1, got {seeds}")
    if workers < 1:
        raise GeardynError(f"--workers must be >= 1, got {workers}")
    centres = [box[k][0] + (np.arange(seeds) + 0.5) * (box[k][1] - box[k][0]) / seeds for k in (0, 1)]
    lines = seed_values if seed_values is not None else (centres[1], centres[0])
    tasks = [(params, names, box, along, float(v), max_period, tol)
             for along in (0, 1) for v in lines[along]]

    def make_problem(seed):
        return CurveProblem(params, names, seed.period, seed.kind, seed.test, tol, options)

    def on_curve(item, curve, problem):
        return _on_curve(item.seed, curve, item.problem, MERGE_TOL, item.cache)

    plan = Plan(len(tasks), make_problem, on_curve)
    curve_args = (params, names, box, tol, options)
    from geardyn.parallel.lines import Interrupted
    try:
        _run(plan, tasks, curve_args, workers, progress, start_method)
    except KeyboardInterrupt as exc:       # the workers are stopped by now
        signum = getattr(exc, "signum", signal.SIGINT)
        raise Interrupted(f"stopped by {signal.Signals(signum).name} (no curves are kept: a curves run "
                          "starts over)", signum) from None
    return plan.kept, plan.all_notes()


def _run(plan: Plan, tasks, curve_args, workers, progress, start_method) -> None:
    """Run the plan's tasks in this process (one worker) or on a pool, until every seed is decided."""
    from geardyn.parallel.lines import SignalGuard, next_finished, started, terminate

    def report():
        plan.advance()
        if progress is not None:
            progress(*plan.counts())

    def record(task, result, failed):
        kind, what = task
        if kind == DIAGRAM:
            if failed:
                raise result
            plan.diagram_done(what, *result)
        else:
            plan.curve_done(what, result, failed)

    with SignalGuard() as guard:
        if workers > 1:
            # loaded here, once: the forked workers inherit the kernel
            with guard.deferred():
                warm_up(models.of(curve_args[0]), integrator_only=True, census=False)
        with started(workers, None, start_method, workers) as runner:
            if runner.in_process:
                report()
                while (task := plan.next_task()) is not None:
                    plan.started(task)
                    fn, args = _task_call(task, tasks, curve_args)
                    try:
                        result, failed = fn(*args), False
                    except Exception as exc:     # raised at the seed's turn, as by the serial loop
                        result, failed = exc, True
                    record(task, result, failed)
                    report()
                return
            finished = queue.SimpleQueue()
            running = {}
            try:
                report()
                while not plan.finished:
                    while len(running) < workers and (task := plan.next_task()) is not None:
                        plan.started(task)
                        future = runner.pool.submit(*_task_call(task, tasks, curve_args, flat=True))
                        running[future] = task
                        future.add_done_callback(finished.put)
                    if not running:     # cannot be: an undecided seed is running or can start
                        raise RuntimeError(f"curves: nothing to run at seed {plan.turn}")
                    future = next_finished(finished, guard)
                    task = running.pop(future)
                    exc = future.exception()
                    record(task, exc if exc is not None else future.result(), exc is not None)
                    report()
            finally:
                if running:    # curves computed ahead that no seed needs any more (or a stop)
                    terminate(runner.pool)


def _task_call(task, tasks, curve_args, flat=False):
    kind, what = task
    fn, args = (_line_seeds, tasks[what]) if kind == DIAGRAM else \
        (_curve_task, (*curve_args[:2], what.seed, *curve_args[2:]))
    return (fn, *args) if flat else (fn, args)
