"""Marching along a curve: pseudo-arclength steps, codimension-two points, edges, grazing stops."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from geardyn.analyses.bifurcations import point
from geardyn.errors import GeardynError
from geardyn.numerics.newton import Linearization, NewtonSettings, newton
from geardyn.numerics.shooting import shoot
from geardyn.analyses.curves.conditions import _unit, critical_pair_discriminant, grazing_surface
from geardyn.analyses.curves.problem import CurveEval, CurveProblem, correct, tangent


@dataclass
class CurvePoint:
    """An accepted point of a curve: evaluation, tangent, and what `point` knows of the orbit."""

    ev: CurveEval
    t: np.ndarray
    tests: dict
    multipliers: np.ndarray
    section: np.ndarray      # (period, dimension)


@dataclass
class Codim2:
    type: str
    z: np.ndarray
    detail: str

    def record(self, names) -> dict:
        return {"type": self.type, names[0]: float(self.z[-2]), names[1]: float(self.z[-1]),
                "detail": self.detail, "state": [float(v) for v in self.z[:-2]]}


@dataclass
class Curve:
    """A continued curve: its points in order (both directions from the seed joined)."""

    kind: str
    period: int
    test: str | None
    points: list[CurvePoint] = field(default_factory=list)
    codim2: list[Codim2] = field(default_factory=list)
    ends: list[str] = field(default_factory=list)

    @property
    def surface(self) -> str:
        return grazing_surface(self.test) if self.test else ""

    def parameters(self) -> np.ndarray:
        return np.array([p.ev.z[-2:] for p in self.points]).reshape(-1, 2)

    def states(self) -> np.ndarray:
        return np.array([p.ev.z[:-2] for p in self.points])


def _accept(problem: CurveProblem, ev: CurveEval, t: np.ndarray) -> CurvePoint | None:
    try:
        bp = point(*problem.orbit_evaluation(ev))
    except GeardynError:
        return None
    return CurvePoint(ev, t, bp.tests, bp.floquet.multipliers, bp.section)


def _monitors(problem: CurveProblem, cp: CurvePoint) -> dict:
    """Monitor functions of an accepted point (name -> value), for codimension-two points."""
    out = {}
    grazing = {k: v for k, v in cp.tests.items() if k not in ("PD", "SN", "NS")}
    if problem.kind == "grazing":
        out.update({f"{k}-grazing": cp.tests[k] for k in ("PD", "SN") if k in cp.tests})
        out["NS-grazing"] = cp.tests["NS"]
    else:
        out.update({f"{problem.kind}-grazing:{k}": v for k, v in grazing.items()})
    if problem.kind == "NS":
        out["resonance"] = critical_pair_discriminant(cp.multipliers)[0]
    return out


def _is_genuine(problem, name, cp_a, cp_b) -> bool:
    """Filter sign changes that are not the codimension-two point they name."""
    if name in ("PD-grazing", "SN-grazing"):
        target = -1.0 if name.startswith("PD") else 1.0
        near = min(np.min(np.abs(c.multipliers - target)) for c in (cp_a, cp_b))
        return near < 0.5
    if name == "NS-grazing":
        uc = [int(np.sum((np.abs(c.multipliers.imag) > 1e-9) & (np.abs(c.multipliers) > 1.0)))
              for c in (cp_a, cp_b)]
        return uc[0] != uc[1]
    return True


#: A multiplier of the half-period orbit this close to -1 at a located SN-grazing point of a
#: period-2m grazing curve makes the point that orbit's PD (`_half_period_pd`). At the P8
#: curve's end (1.44382, 0.17214) it is 3e-7 off; the P4 curve's fold-grazing (1.50544,
#: 0.09319), 7e-5 from the P2 orbit's PD-grazing, has the P2 multiplier -0.986 there.
HALF_PD_TOL = 1e-4


def _half_period_pd(problem: CurveProblem, cp: CurvePoint) -> bool:
    """Whether the +1 of the period-2m orbit at ``cp`` is the square of the period-m orbit's -1:
    the orbit is the period-m one twice there, born from its PD (Newton for period m from the
    orbit's section point converges to an orbit with a multiplier within HALF_PD_TOL of -1)."""
    n = problem.period
    if n % 2:
        return False
    shot = shoot(problem.at(cp.ev.z), cp.ev.z[:-2], n // 2, tol=problem.tol)
    return shot.success and float(np.min(np.abs(shot.floquet.multipliers + 1.0))) <= HALF_PD_TOL


def _locate(problem: CurveProblem, fn, a: CurvePoint, b: CurvePoint) -> CurvePoint | None:
    """The zero of fn(point) between accepted points a and b (fn changes sign), by Brent on arclength."""
    za, zb = a.ev.z, b.ev.z
    ta = a.t
    hi = float(ta @ (zb - za))
    found = {}

    def f(s):
        frac = s / hi if hi else 0.0
        ev, _ = correct(problem, za + frac * (zb - za), ta, float(ta @ za) + s,
                        max_update=2 * abs(hi) + 1e-9)
        if ev is None:
            raise _Failed
        cp = _accept(problem, ev, tangent(ev, ta))
        if cp is None:
            raise _Failed
        value = fn(cp)
        found[s] = (abs(value), cp)
        return value

    try:
        s = brentq(f, 0.0, hi, xtol=problem.options.locate_tol, maxiter=60)
        return found[s][1] if s in found else None
    except (_Failed, ValueError, RuntimeError):
        return min(found.values(), key=lambda c: c[0])[1] if found else None


class _Failed(Exception):
    pass


def _to_edge(problem, a: CurvePoint, b: CurvePoint, box) -> CurvePoint | None:
    """The curve's crossing of the box edge between a (inside) and b (outside)."""
    za, zb = a.ev.z, b.ev.z
    best = None
    for j in (0, 1):
        for edge in box[j]:
            if (za[-2 + j] - edge) * (zb[-2 + j] - edge) < 0:
                frac = (edge - za[-2 + j]) / (zb[-2 + j] - za[-2 + j])
                if best is None or frac < best[0]:
                    best = (frac, j, edge)
    if best is None:
        return None
    frac, j, edge = best
    e = _unit(za.size, -2 + j)
    ev, _ = correct(problem, za + frac * (zb - za), e, edge, max_update=2 * np.linalg.norm(zb - za))
    return None if ev is None else _accept(problem, ev, tangent(ev, a.t))


def _inside(z, box) -> bool:
    return all(box[j][0] <= z[-2 + j] <= box[j][1] for j in (0, 1))


#: A step this many times below ``ds`` next to a grazing surface means the curve is creeping.
CRAWL = 1e-2


#: Consecutive creeping steps after which a curve is given up.
MAX_CRAWL = 5


#: A grazing test this close to zero is a candidate for the meeting point.
NEAR_GRAZING = 1e-3


def _march(problem: CurveProblem, start: CurvePoint, direction: np.ndarray, box, curve: Curve,
           progress=None) -> tuple[list[CurvePoint], str]:
    """Accepted points from ``start`` (excluded) along ``direction`` until a stop; (points, reason)."""
    opt = problem.options
    pts: list[CurvePoint] = []
    cur = start
    cur.t = direction
    ds = opt.ds
    mon = _monitors(problem, cur)
    names = problem.names
    crawl = 0
    for _ in range(opt.max_points):
        while True:
            zp = cur.ev.z + ds * cur.t
            ev, nit = correct(problem, zp, cur.t, float(cur.t @ zp), max_update=ds)
            new = None
            if ev is not None:
                t_new = tangent(ev, cur.t)
                if t_new @ cur.t > 0.9:
                    new = _accept(problem, ev, t_new)
            if new is not None:
                break
            ds *= 0.5
            if ds < opt.ds_min:
                meet = _stop_at_grazing(problem, cur, curve)
                if meet is not None:
                    return pts + [meet], "meets a grazing curve"
                return pts, f"step below ds_min at {names[0]} = {cur.ev.z[-2]:.6g}, {names[1]} = {cur.ev.z[-1]:.6g}"
        if ds < CRAWL * opt.ds:
            meet = _stop_at_grazing(problem, new, curve)
            if meet is not None:
                # the curve creeps along a grazing curve it meets tangentially (the
                # monodromy has a square-root singularity there): stop at the meeting
                return pts + [new, meet], "meets a grazing curve"
            crawl += 1
            if crawl > MAX_CRAWL:
                pts.append(new)
                return pts, (f"the step collapsed at {names[0]} = {new.ev.z[-2]:.6g}, "
                             f"{names[1]} = {new.ev.z[-1]:.6g}")
        else:
            crawl = 0
        if not _inside(new.ev.z, box):
            edge = _to_edge(problem, cur, new, box)
            if edge is not None:
                pts.append(edge)
            return pts, "left the parameter box"
        mon_new = _monitors(problem, new)
        for key, va in mon.items():
            vb = mon_new.get(key)
            if vb is None or (va > 0) == (vb > 0):
                continue
            name = key.split(":")[0]
            if not _is_genuine(problem, name, cur, new):
                continue
            loc = _locate(problem, lambda c, k=key: _monitors(problem, c)[k], cur, new)
            if loc is None:
                continue
            if name == "resonance":
                kind = "R1" if critical_pair_discriminant(loc.multipliers)[1] > 0 else "R2"
                curve.codim2.append(Codim2(kind, loc.ev.z.copy(), f"{kind[1]}:{'1' if kind == 'R1' else '2'} "
                                           "resonance: the critical pair meets the real axis"))
                pts.append(loc)
                return pts, f"{kind} resonance"
            detail = key.split(":")[1] if ":" in key else f"{problem.test} meets {name.split('-')[0]}"
            if name == "SN-grazing" and problem.kind == "grazing" and _half_period_pd(problem, loc):
                # born here from the half-period orbit, whose multiplier -1 is its +1 squared
                name, detail = "PD-grazing", f"{problem.test} meets PD of the period-{problem.period // 2} orbit"
            curve.codim2.append(Codim2(name, loc.ev.z.copy(), detail))
        pp, pn = cur.t[-2:] / (np.linalg.norm(cur.t[-2:]) + 1e-300), new.t[-2:]
        if pp @ pn < 0:                      # the direction in the parameter plane reversed
            loc = _locate(problem, lambda c, d=pp: float(c.t[-2:] @ d), cur, new) or new
            pts.append(loc)
            if problem.kind != "SN":    # elsewhere the turn is where the orbit family folds
                return pts, "folds back"
            curve.codim2.append(Codim2("cusp", loc.ev.z.copy(), "cusp: the fold curve turns back"))
            return pts, "cusp"
        problem.renew_borders(new.ev)
        pts.append(new)
        if progress is not None:
            progress(curve, new)
        if len(pts) > 10 and np.linalg.norm(new.ev.z - start.ev.z) < ds:
            return pts, "closed"
        cur, mon = new, mon_new
        ds = min(ds * 1.5, opt.ds_max) if nit <= 3 else (ds * 0.7 if nit >= 6 else ds)
    return pts, f"max_points = {opt.max_points} reached"


def _stop_at_grazing(problem: CurveProblem, cp: CurvePoint, curve: Curve) -> CurvePoint | None:
    """Locate the meeting of this PD / SN / NS curve with a grazing curve near cp; record it.

    A codimension-one curve whose orbit grazes on one side meets the grazing
    curve tangentially (the multipliers move like the square root of the
    penetration), so no sign change of the grazing test is seen: the meeting
    point is solved for directly, [G; g; h] = 0 in all n + 2 unknowns.
    """
    if problem.kind == "grazing":
        return None
    near = sorted((abs(v), k) for k, v in cp.tests.items() if k not in ("PD", "SN", "NS"))
    if not near or near[0][0] > NEAR_GRAZING:
        return None
    test = near[0][1]
    graze = CurveProblem(problem.params, problem.names, problem.period, "grazing", test,
                         problem.tol, problem.options)
    opt = problem.options

    def evaluate(z):
        ev, gh = problem.evaluate(z), graze.evaluate(z)
        if ev is None or gh is None:
            return None
        return Linearization(np.concatenate([ev.G, [ev.g, gh.g]]), np.vstack([ev.jacobian(), gh.grad]), ev)

    tol = np.concatenate([np.full(len(cp.ev.G), opt.residual), [opt.condition, opt.condition]])
    # twice the corrector's budget: the start may be a creeping point, not a prediction
    out = newton(evaluate, cp.ev.z, NewtonSettings(tol=tol, max_steps=2 * opt.max_newton - 1, max_step=0.05))
    if not out.success:
        return None
    meet = _accept(problem, out.last.data, tangent(out.last.data, cp.t))
    if meet is not None:
        curve.codim2.append(Codim2(f"{problem.kind}-grazing", out.x, test))
    return meet


def continue_curve(problem: CurveProblem, z0, box, progress=None) -> Curve | None:
    """The whole curve through the codimension-one point z0, both directions, inside ``box``.

    ``box`` is ((lo1, hi1), (lo2, hi2)) for the two parameters. None when
    z0 cannot be corrected onto the curve.
    """
    z0 = np.asarray(z0, dtype=float)
    problem.borders = None
    first = problem.evaluate(z0)
    if first is None:
        return None
    guess = tangent(first, np.linalg.svd(first.jacobian())[2][-1])
    # a seed located on a one-parameter branch: correct it at fixed lam2
    ev, _ = correct(problem, z0, _unit(z0.size, -1), float(z0[-1]), max_update=0.1, start=first)
    if ev is None:
        return None
    problem.renew_borders(ev)
    t = tangent(ev, guess)
    start = _accept(problem, ev, t)
    if start is None:
        return None
    curve = Curve(problem.kind, problem.period, problem.test)
    borders = problem.borders
    fwd, end_f = _march(problem, start, t, box, curve, progress)
    problem.borders = borders
    back, end_b = [], "closed"
    if end_f != "closed":
        back_start = CurvePoint(start.ev, -t, start.tests, start.multipliers, start.section)
        back, end_b = _march(problem, back_start, -t, box, curve, progress)
    curve.points = back[::-1] + [start] + fwd
    curve.ends = [end_b, end_f]
    return curve


def line_crossings(problem: CurveProblem, curve: Curve, j: int, value: float) -> list[CurvePoint]:
    """The points where the curve crosses lam_j = value, each corrected exactly onto that line."""
    out = []
    for a, b in zip(curve.points[:-1], curve.points[1:]):
        va, vb = a.ev.z[-2 + j] - value, b.ev.z[-2 + j] - value
        if va == 0.0:
            out.append(a)
        elif va * vb < 0:
            z0 = a.ev.z + (va / (va - vb)) * (b.ev.z - a.ev.z)
            e = _unit(z0.size, -2 + j)
            problem.borders = (a.ev.w / np.linalg.norm(a.ev.w), a.ev.v / np.linalg.norm(a.ev.v)) \
                if a.ev.v is not None else None
            ev, _ = correct(problem, z0, e, value, max_update=2 * np.linalg.norm(b.ev.z - a.ev.z))
            cp = None if ev is None else _accept(problem, ev, tangent(ev, a.t))
            if cp is not None:
                out.append(cp)
    if curve.points and curve.points[-1].ev.z[-2 + j] == value:
        out.append(curve.points[-1])
    return out

