"""One line of a census map: every attractor found, each followed along the line.

At each point of the line every attractor of the previous point is carried
to this one by its own continuation step (a periodic orbit by the CPNF step
of `geardyn.analyses.sweep`, Newton from its section point with the exact monodromy
and period-doubling switching; a non-periodic motion by a short search from
its last section point), duplicates dropped. Then a census of the point
(`geardyn.analyses.census.census`, K Sobol states and the static equilibrium, with
the carried attractors already known) finds new attractors and the basin
fractions. The Sobol seed of a point is derived from its (b, Omega) and the
census seed only, so a line gives the same result on any worker, and the
same point the same sample in both sweep directions.

The line's arrays: per point ``n_attractors`` and the worst case over its
attractors (``worst_impact``, ``worst_dlc``, ``worst_dc1``); per point and
attractor (second axis, up to ``max_attractors``, padded) ``att_motion``,
``att_period``, ``att_impact``, ``att_dc1``, ``att_dc2``, ``att_dlc``,
``att_basin`` and ``att_basin_se``.
"""

from __future__ import annotations


import numpy as np

from geardyn.analyses.attractor import PERIODIC, UNRESOLVED, Attractor, find_attractor
from geardyn.analyses.census import CensusOptions, census
from geardyn import models
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, flow
from geardyn.numerics.metrics import metrics_from_stats
from geardyn.analyses.sweep import MapOptions, _continue_periodic
from geardyn.status import Status

#: Capture radius of the census at each point (relative): twice the basin portraits' 1e-2, for
#: the same reason as the coarser tolerances below (the same attractor counts on the b = 0.2,
#: 0.3 and 0.5 lines of the 41 x 21 map, in 15-20 % less time).
CAPTURE_TOL = 2e-2
#: Tolerances of the Sobol starts until they are captured. Their fate only counts in a sample
#: (the starts are random), so a start's trajectory may be followed more coarsely than a basin
#: portrait's pixel (rtol 1e-8, `geardyn.analyses.census.SETTLE_TOL`); the attractors are identified
#: with the default tolerances.
LINE_SETTLE_TOL = Tolerances(rtol=1e-6, atol=1e-7)
#: An orbit's capture radius in the proximity phase, in units of CAPTURE_TOL's
#: (`geardyn.analyses.census.CensusOptions.orbit_reach`): a start within twice the radius that
#: follows the orbit's points and contracts onto them over two of its periods is the orbit's.
#: On the 41 x 21 map the starts were followed 17 % fewer periods (505 000 against 605 000) and
#: one start of 14 637 went elsewhere (docs/speed.md); three times the radius took starts of a
#: 2/1 orbit for a coexisting 1/1 close to it at b = 0.05, Omega = 1.35.
ORBIT_REACH = 2.0
#: Per-point fields of a census line, with their fill values.
POINT_FIELDS = {"n_attractors": 0, "worst_impact": -1, "worst_dlc": np.nan, "worst_dc1": np.nan}
#: Per-point-and-attractor fields, with their fill values.
ATTRACTOR_FIELDS = {"att_motion": "", "att_period": 0, "att_impact": -1, "att_dc1": np.nan,
                    "att_dc2": np.nan, "att_dlc": np.nan, "att_basin": np.nan,
                    "att_basin_se": np.nan}
def point_seed(seed: int, b: float, omega: float) -> int:
    """The Sobol seed of the point (b, Omega): from the census seed and the two values' bits."""
    bits = np.array([b, omega], dtype=np.float64).view(np.uint64)
    return int(np.random.SeedSequence([seed, *map(int, bits)]).generate_state(1)[0])


def empty_fields(m: int, max_attractors: int) -> dict:
    """The census arrays of a line of m points, filled with their fill values."""
    out = {k: np.full(m, v) for k, v in POINT_FIELDS.items()}
    for k, v in ATTRACTOR_FIELDS.items():
        out[k] = np.full((m, max_attractors), v, dtype="<U16" if isinstance(v, str) else None)
    return out


def carry(p, att, options: MapOptions):
    """The attractor ``att`` of the neighbour continued to ``p``, or None when it is lost."""
    try:
        if att.kind == PERIODIC:
            return _continue_periodic(p, att.state, att.period, options)
        new = find_attractor(p, att.strobe[-1], options=options.short_search())
        return None if new.kind == UNRESOLVED else new
    except GeardynError:          # lost: the census may find it again
        return None


def sweep_attractor(p, sweep: dict, i: int, options: MapOptions):
    """The attractor the line's own sweep found at point i, rebuilt from its fields (None: none).

    A periodic orbit from its section point and period: its n section points and
    metrics by one flow of n periods, the flow `geardyn.analyses.attractor.periodic_attractor`
    takes (so the metrics are the sweep's bit for bit). A non-periodic motion keeps the
    sweep's metrics and exponent; its section points, which the census captures
    trajectories by, are ``window`` periods on from the sweep's last one (a sample of
    the same motion). A point the sweep could not identify gives None.
    """
    if Status.from_code(int(sweep["status"][i])) != Status.OK:
        return None
    state = np.array(sweep["state"][i], dtype=float)
    n = int(sweep["period"][i])
    if n > 0:
        fl = flow(p, state, n, stats=True, tol=DEFAULT_TOL)
        if not fl.success:
            return None
        return Attractor(PERIODIC, n, state, metrics_from_stats(p, fl.stats), fl.strobe[:-1])
    kind = str(sweep["motion"][i])
    if kind == UNRESOLVED:
        return None
    fl = flow(p, state, options.window, stats=True, tol=DEFAULT_TOL)
    if not fl.success:
        return None
    return Attractor(kind, kind, fl.end, metrics_from_stats(p, fl.stats), fl.strobe[1:],
                     lyapunov=float(sweep["lyapunov"][i]))


def census_line(line_params: list, options: MapOptions, samples: int,
                max_attractors: int = 8, seed: int = 0, sweep: dict | None = None,
                on_point=None) -> dict:
    """The census fields of the line over ``line_params`` (in order).

    ``sweep``: the line's own sweep (`geardyn.analyses.sweep.cpnf_line`'s fields, same
    order). Its attractor at each point is known to the census before any start runs
    (`sweep_attractor`), in place of carrying the neighbour's copy of it again: the
    sweep has just done that continuation. ``on_point(i, census)``, when given, is
    called with each point's census (a train measures its attractors per mesh).
    """
    out = empty_fields(len(line_params), max_attractors)
    followed, mine = [], None       # the previous point's attractors; which one is the sweep's
    for i, p in enumerate(line_params):
        own = sweep_attractor(p, sweep, i, options) if sweep is not None else None
        carried = []
        for j, att in enumerate(followed):
            new = own if (j == mine and own is not None) else carry(p, att, options)
            if new is not None:
                carried.append(new)
        if own is not None and not any(a is own for a in carried):
            carried.append(own)
        clearance = getattr(p, models.of(p).contact_clearance)       # b
        copts = point_options(options, samples, max_attractors, point_seed(seed, clearance, p.omega))
        c = census(p, options=copts, attractors=carried, settle_tol=LINE_SETTLE_TOL)
        followed = [a for a in c.attractors if a.kind != UNRESOLVED]
        mine = next((j for j, a in enumerate(followed) if a is own), None) if own is not None else None
        _put(out, i, c)
        if on_point is not None:
            on_point(i, c)
    return out


def point_options(options: MapOptions, samples: int, max_attractors: int, seed: int) -> CensusOptions:
    """The census options of one point of a census line."""
    return CensusOptions(samples=samples, seed=seed, capture_tol=CAPTURE_TOL, orbit_reach=ORBIT_REACH,
                         max_attractors=max_attractors, search=options.attractor_options())


def check_census(grid_params, options: MapOptions) -> None:
    """Refuse a census map that could not run, before anything is computed or written: the
    census options, and the model's census box at every point of ``grid_params`` (an
    iterable of the points' parameters)."""
    point_options(options, options.census, options.max_attractors, 0)
    for p in grid_params:
        model = models.of(p)
        try:
            model.box(p)
        except GeardynError as exc:
            where = ", ".join(f"{n} = {getattr(p, n):g}" for n in model.default_axes)
            raise GeardynError(f"--census: no census box at {where}: {exc}") from None


def _put(out: dict, i: int, c) -> None:
    members = c.members
    out["n_attractors"][i] = len(members)
    for a, m in enumerate(members):
        att, met = m.attractor, m.attractor.metrics
        out["att_motion"][i, a] = f"P{att.period}" if att.kind == PERIODIC else att.kind
        out["att_period"][i, a] = att.period if att.kind == PERIODIC else 0
        out["att_impact"][i, a] = met.impact
        out["att_dc1"][i, a], out["att_dc2"][i, a], out["att_dlc"][i, a] = met.dc1, met.dc2, met.dlc
        out["att_basin"][i, a], out["att_basin_se"][i, a] = m.basin_fraction, m.basin_stderr
    if members:
        out["worst_impact"][i] = max(m.attractor.metrics.impact for m in members)
        out["worst_dlc"][i] = max(m.attractor.metrics.dlc for m in members)
        out["worst_dc1"][i] = max(m.attractor.metrics.dc1 for m in members)
