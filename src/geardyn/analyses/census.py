"""Every attractor at one point: a census of the attractors reached from many initial states.

One sweep shows one attractor per point, the one it carried there; this model
has coexisting attractors (a harmless single-sided orbit next to a
double-sided one of large amplitude). `census` starts trajectories from

* the static equilibrium and any given states (e.g. the section points of
  the attractors a sweep carried to the point), and
* K points of a scrambled Sobol sequence (seeded, so the census repeats) in
  a box of initial states as large as the impacting motions of the plane
  (`initial_box`), not as the local orbit: hidden attractors of large
  amplitude are missed by a box sized by a small orbit.

Each trajectory is identified as early as possible. It is integrated a few
periods at a time and every section point is tested as it comes; once
consecutive section points lie within the capture radius of an attractor
already found (proximity mapping: for an orbit each near the orbit's point
after the one before, contracting onto it over two of its periods; for a
cloud more of them than any orbit's period, `CensusOptions.cloud_confirm`),
it is counted for that attractor and stopped. The starts that are captured run one after the other in one call
of the compiled kernel. Otherwise, after ``settle``
periods, it is identified from where it is by `find_attractor` (period
detection, Newton and Floquet; QP / CH by the Lyapunov exponent). A new
attractor is compared with those found (`same_attractor`): a periodic orbit
is the same when it has the same period and a section point on the known
orbit; non-periodic motions are the same when their section-point clouds
overlap. The basin fraction of an attractor is the share of the K Sobol
states that reach it (the equilibrium and the given states are extra starts
that find attractors, they are not a sample of the box), with the binomial
standard error sqrt(f (1 - f) / K).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from geardyn.analyses.attractor import (
    PERIODIC,
    Attractor,
    AttractorOptions,
    find_attractor,
    static_equilibrium,
)
from geardyn import models
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, _as_state, flow
from geardyn.numerics.integrate import _settings as _flow_settings
from geardyn.models.params import GearParams
from geardyn.numerics.shooting import ShootingOptions
from geardyn.status import MESSAGES, from_kernel

#: The attractor search of a census: a first look after 100 periods (the map's is 20, but
#: a census starts far from its attractors), then every 10, at most 600 periods to find a
#: period, a failed period shot again after 100, a 300-period window for non-periodic motion.
CENSUS_SEARCH = AttractorOptions(max_period=32, transient=100, chunk=100, max_transient=600,
                                 window=300)
#: Tolerances for the proximity phase of many starts (basins, census maps): a trajectory's fate
#: until it is captured, not an orbit's accuracy (the attractors are identified with DEFAULT_TOL).
SETTLE_TOL = Tolerances(rtol=1e-8, atol=1e-9)
#: A trajectory that neither reached a known attractor nor could be identified.
FAILED = -1


@dataclass(frozen=True, slots=True)
class CensusOptions:
    """Settings of a census (counts in forcing periods).

    Parameters
    ----------
    samples : int
        Sobol starts.
    seed : int
        Seed of the scrambled Sobol sequence (the same seed, the same starts).
    capture_tol : float
        Radius (max-norm, relative to 1 + ``abs(x)``) within which a section point
        counts as on a known periodic orbit.
    probe : int
        Periods integrated per call of the integrator in the proximity phase (each
        section point is tested as it comes).
    settle : int
        Periods of proximity mapping before a full identification.
    confirm : int
        Consecutive section points that must be captured.
    follow : bool
        An orbit captures a trajectory that follows its points and contracts onto it
        (`geardyn.kernel.template.settle`), and a cloud one whose last
        ``search.max_period + 1`` section points lie in it (`cloud_confirm`); False:
        an orbit captures as a cloud does, and a cloud as an orbit: the last ``confirm``
        points of a chunk near its points, the rule of the basin portraits.
    orbit_reach : float
        With ``follow``: an orbit's capture radius in the proximity phase, in units
        of its radius (`Known.radius_of`, by which orbits are also told apart): a start
        within it that follows the orbit's points and contracts onto them is the
        orbit's. A cloud's radius stays as it is.
    max_attractors : int
        Attractors kept.
    proximity : bool
        Use the proximity mapping (False: identify every start in full).
    search : AttractorOptions
        The attractor search of a start that is not captured.
    """

    samples: int = 32
    seed: int = 0
    capture_tol: float = 1e-3
    probe: int = 5
    settle: int = 200
    confirm: int = 3
    follow: bool = True
    orbit_reach: float = 1.0
    max_attractors: int = 8
    proximity: bool = True
    search: AttractorOptions = CENSUS_SEARCH

    def __post_init__(self):
        for name in ("samples", "probe", "settle", "confirm", "max_attractors"):
            if int(getattr(self, name)) != getattr(self, name) or getattr(self, name) < 1:
                raise GeardynError(f"{name} must be a whole number >= 1, got {getattr(self, name)!r}")
        if self.seed < 0 or int(self.seed) != self.seed:
            raise GeardynError(f"seed must be a whole number >= 0, got {self.seed!r}")
        if not 0 < self.capture_tol < 1:
            raise GeardynError(f"capture_tol must be in (0, 1), got {self.capture_tol!r}")
        if not 1 <= self.orbit_reach < 1 / self.capture_tol:
            raise GeardynError(f"orbit_reach must be in [1, 1 / capture_tol), got {self.orbit_reach!r}")

    @property
    def cloud_confirm(self) -> int:
        """Consecutive section points within a non-periodic attractor's cloud that credit a
        start to it (at a chunk's end): more than the period of any orbit the search could
        identify, so that a start on an orbit that lies partly in the cloud is not taken for
        the cloud (at b = 0.3, Omega = 1.375 three of the six points of a stable P6 do). The
        portraits (``follow`` False): ``confirm``."""
        return self.search.max_period + 1 if self.follow else self.confirm


@dataclass(frozen=True, slots=True)
class Member:
    """One attractor of a census: the attractor and how many starts reached it."""

    attractor: Attractor
    hits: int
    seed_hits: int
    samples: int

    @property
    def basin_fraction(self) -> float:
        """Share of the Sobol sample that reaches this attractor."""
        return self.hits / self.samples

    @property
    def basin_stderr(self) -> float:
        """Binomial standard error of the basin fraction."""
        f = self.basin_fraction
        return math.sqrt(f * (1.0 - f) / self.samples)


@dataclass(frozen=True, slots=True)
class Census:
    """The attractors found at a point, in the order they were found.

    ``starts`` are the initial states (seeds first, then the Sobol sample),
    ``reached`` the index of the attractor each reached (FAILED: none),
    ``messages`` why a start failed ("" otherwise), ``periods`` how many periods
    each was followed in the proximity phase (before an identification, if any).
    """

    params: GearParams
    members: tuple[Member, ...]
    starts: np.ndarray
    reached: np.ndarray
    n_seeds: int
    messages: tuple[str, ...] = field(default=())
    periods: np.ndarray | None = None

    @property
    def attractors(self) -> list[Attractor]:
        """The attractors, in the order they were found."""
        return [m.attractor for m in self.members]

    @property
    def failed(self) -> int:
        """How many starts reached no attractor that was kept."""
        return int(np.sum(self.reached == FAILED))


def initial_box(params) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners of the box the Sobol starts fill.

    The model's census box (`geardyn.models.Model.box`, sized by the model's own loads
    and clearances).
    """
    return models.of(params).box(params)


def sobol_states(params: GearParams, count: int, seed: int) -> np.ndarray:
    """``count`` scrambled Sobol points of `initial_box` (seeded: the same every time)."""
    from scipy.stats import qmc

    lo, hi = initial_box(params)
    with warnings.catch_warnings():   # counts that are not powers of 2 are fine for a census
        warnings.simplefilter("ignore", UserWarning)
        u = qmc.Sobol(d=len(lo), scramble=True, seed=np.random.default_rng(seed)).random(count)
    return qmc.scale(u, lo, hi)


class Known:
    """Attractors found so far, with the section points and radius that capture a trajectory."""

    def __init__(self, capture_tol: float):
        self.capture_tol = capture_tol
        self.attractors: list[Attractor] = []
        self._points: list[np.ndarray] = []
        self._radius: list[float] = []
        self._packed = None

    def __len__(self):
        return len(self.attractors)

    @classmethod
    def copy_of(cls, other: Known) -> Known:
        """An independent copy of ``other`` (its attractors and capture radii)."""
        new = cls(other.capture_tol)
        new.attractors, new._points, new._radius = (list(other.attractors), list(other._points),
                                                    list(other._radius))
        return new

    def radius_of(self, att: Attractor) -> float:
        """The capture radius: capture_tol (relative) for an orbit, the cloud's spacing otherwise."""
        r = self.capture_tol * (1.0 + float(np.max(np.abs(att.strobe))))
        if att.kind != PERIODIC and len(att.strobe) > 1:
            r = max(r, 2.0 * float(np.median(_spacing(att.strobe))))
        return r

    def add(self, att: Attractor) -> int:
        """Add an attractor; returns its index."""
        self.attractors.append(att)
        self._points.append(np.asarray(att.strobe))
        self._radius.append(self.radius_of(att))
        self._packed = None
        return len(self.attractors) - 1

    def packed(self, follow: bool = True, reach: float = 1.0
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(every attractor's section points stacked, where each one's start, the radii, 1 for an
        orbit (its points in time order) and 0 for a cloud; with ``follow`` False 0 for all)
        for the kernel; with ``follow`` an orbit's radius times ``reach``."""
        if self._packed is None or len(self._packed[2]) != len(self._points):
            starts = np.cumsum([0] + [len(p) for p in self._points]).astype(np.int64)
            self._packed = (np.ascontiguousarray(np.vstack(self._points), dtype=np.float64), starts,
                            np.array(self._radius, dtype=np.float64),
                            np.array([a.kind == PERIODIC for a in self.attractors], dtype=np.int64))
        points, starts, radius, ordered = self._packed
        if not follow:
            return points, starts, radius, np.zeros_like(ordered)
        if reach != 1.0:
            radius = np.where(ordered != 0, radius * reach, radius)
        return points, starts, radius, ordered

    def same(self, att: Attractor, params=None, tol: Tolerances = DEFAULT_TOL) -> int:
        """Index of the known attractor that ``att`` is, else FAILED.

        `same_attractor`; with ``params`` non-periodic records are compared by coverage too.
        """
        for i, old in enumerate(self.attractors):
            if same_attractor(old, att, self._radius[i]):
                return i
        if params is None or att.kind == PERIODIC:
            return FAILED
        run = None              # one long run from att, for every known record it may cover
        for i, old in enumerate(self.attractors):
            if old.kind == PERIODIC or not _boxes_overlap(att.strobe, old.strobe, self._radius[i]):
                continue
            if run is None:
                run = _long_run(params, att, tol)
                if run is None:
                    return FAILED
            if _nearest(old.strobe, run).max() <= self._radius[i]:
                return i
        return FAILED


def _distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Max-norm distances between the rows of a and of b."""
    return np.abs(a[:, None, :] - b[None, :, :]).max(axis=2)


def _nearest(a, b) -> np.ndarray:
    """For each row of a, its max-norm distance to the nearest row of b (`_distances(a, b)
    .min(axis=1)`, the same numbers, by a k-d tree: no len(a) x len(b) matrix)."""
    from scipy.spatial import cKDTree

    a, b = np.atleast_2d(np.asarray(a, dtype=float)), np.atleast_2d(np.asarray(b, dtype=float))
    return cKDTree(b).query(a, k=1, p=np.inf)[0]


def _spacing(a) -> np.ndarray:
    """For each row of a, its max-norm distance to the nearest other row (a repeated point: 0)."""
    from scipy.spatial import cKDTree

    a = np.asarray(a, dtype=float)
    return cKDTree(a).query(a, k=2, p=np.inf)[0][:, 1]


def same_attractor(old: Attractor, new: Attractor, radius: float, params=None,
                   tol: Tolerances = DEFAULT_TOL) -> bool:
    """Whether ``new`` is the attractor ``old``.

    Periodic: same period and a section point of the same orbit. Non-periodic: the
    clouds overlap (most of the new section points lie within ``radius`` of the old
    cloud).
    """
    if (old.kind == PERIODIC) != (new.kind == PERIODIC):
        return False
    if old.kind == PERIODIC:
        return old.period == new.period and _nearest(new.state[None], old.strobe).min() <= radius
    near = _nearest(new.strobe, old.strobe) <= radius
    if near.mean() >= 0.5:
        return True
    return params is not None and covers(params, new, old, radius, tol)


#: Periods of the run from a non-periodic record whose section points must cover another
#: record's for the two to be one attractor (`covers`).
COVER_PERIODS = 1000


def covers(params, new: Attractor, old: Attractor, radius: float, tol: Tolerances = DEFAULT_TOL) -> bool:
    """Whether the attractor of the non-periodic record ``new`` covers ``old``'s section points.

    Every one of them must lie within ``radius`` of the section points of a
    `COVER_PERIODS`-period run from ``new``'s last one.

    Two records of one weakly attracting torus are two samples of it taken before the
    trajectories settled on it: their clouds interleave without lying within the median
    spacing of each other (at b = 0.22, Omega = 1.95 each of two 1/QP records of 151 points lies
    within 1.1e-2 of the other, their spacing is 1.4e-3), but the long run from either covers
    the other within 7e-4. Clouds whose boxes do not overlap are not run.
    """
    if not _boxes_overlap(new.strobe, old.strobe, radius):
        return False
    run = _long_run(params, new, tol)
    return run is not None and bool(_nearest(old.strobe, run).max() <= radius)


def _boxes_overlap(a, b, pad: float) -> bool:
    """Whether the bounding boxes of the point clouds a and b, widened by ``pad``, overlap."""
    a, b = np.asarray(a), np.asarray(b)
    return not (np.any(a.min(axis=0) > b.max(axis=0) + pad) or np.any(b.min(axis=0) > a.max(axis=0) + pad))


def _long_run(params, att: Attractor, tol: Tolerances):
    """The section points of `COVER_PERIODS` periods from ``att``'s last one (None: it failed)."""
    try:
        return flow(params, att.strobe[-1], COVER_PERIODS, tol=tol).raise_on_failure().strobe
    except GeardynError:
        return None


def settle(params: GearParams, x0, known: Known, options: CensusOptions,
           tol: Tolerances = DEFAULT_TOL) -> tuple[int, np.ndarray]:
    """Integrate from ``x0`` until it is captured by a known attractor or ``settle`` periods pass.

    The trajectory is integrated ``probe`` periods per call of the integrator, and
    it is captured by known attractor i at the first section point that makes
    ``confirm`` consecutive ones within attractor i's radius of its section points,
    for an orbit each of the orbit's point after the one before (`Known.match`). The loop runs whole in the compiled
    kernel (`geardyn.kernel.template.settle`; tests/test_census.py checks it
    against this loop written with `flow` and `Known.match`). Returns (index of
    the attractor or FAILED, the state reached). Raises ConvergenceError when the
    integration fails.
    """
    if not len(known):
        return FAILED, np.asarray(x0, dtype=float)
    model = models.of(params)
    y = _as_state(x0, model.dimension)
    out = np.empty(model.dimension)
    hit, status, _ = model.kernel().settle(y, params.to_array(), _flow_settings(tol, False, -1),
                                        int(options.probe), int(options.settle), int(options.confirm),
                                        int(options.cloud_confirm),
                                        *known.packed(options.follow, options.orbit_reach), out)
    status = from_kernel(status)
    if not status.success:
        raise ConvergenceError(f"integration failed: {MESSAGES[status]}")
    return (FAILED if hit < 0 else int(hit)), out


def settle_run(params, starts: np.ndarray, first: int, known: Known, options: CensusOptions,
               tol: Tolerances, hits: np.ndarray, used: np.ndarray | None = None
               ) -> tuple[int, str, np.ndarray]:
    """`settle` for starts[first], starts[first + 1], ... in one kernel call, until one is not
    captured.

    hits[s] receives the attractor each captured start reached, used[s] (when given) the
    periods each start was integrated. Returns (the index
    of the first start not captured, or len(starts); "" or why its integration
    failed; the state it reached).
    """
    model = models.of(params)
    out = np.empty(model.dimension)
    used = np.zeros(len(starts), dtype=np.int64) if used is None else used
    stop, status = model.kernel().settle_starts(
        starts, int(first), params.to_array(), _flow_settings(tol, False, -1), int(options.probe),
        int(options.settle), int(options.confirm), int(options.cloud_confirm),
        *known.packed(options.follow, options.orbit_reach), hits, used, out)
    status = from_kernel(status)
    return int(stop), ("" if status.success else f"integration failed: {MESSAGES[status]}"), out


def classify(params: GearParams, x0, known: Known, options: CensusOptions,
             shooting: ShootingOptions = ShootingOptions(), tol: Tolerances = DEFAULT_TOL,
             settle_tol: Tolerances | None = None) -> tuple[int, Attractor | None, str]:
    """Which attractor ``x0`` reaches.

    (known index, None, "") by proximity, or (FAILED, the attractor identified by
    `find_attractor`, "") when it is none of the known ones, or (FAILED, None,
    message) when the integration failed. ``known`` is not changed. ``settle_tol``:
    tolerances of the proximity phase (default ``tol``); the identification always
    uses ``tol``.
    """
    try:
        hit, y = settle(params, x0, known, options, settle_tol or tol) if options.proximity else (FAILED, x0)
    except GeardynError as exc:
        return FAILED, None, str(exc)
    if hit != FAILED:
        return hit, None, ""
    return identify(params, y, known, options, shooting, tol)


def identify(params: GearParams, y, known: Known, options: CensusOptions,
             shooting: ShootingOptions = ShootingOptions(),
             tol: Tolerances = DEFAULT_TOL) -> tuple[int, Attractor | None, str]:
    """The attractor reached from ``y`` by `find_attractor`, as `classify` returns it."""
    try:
        att = find_attractor(params, y, options=options.search, shooting=shooting, tol=tol)
    except GeardynError as exc:
        return FAILED, None, str(exc)
    same = known.same(att, params, tol)
    return (same, None, "") if same != FAILED else (FAILED, att, "")


def census(params: GearParams, seeds=(), options: CensusOptions = CensusOptions(), *,
           attractors=(), shooting: ShootingOptions = ShootingOptions(),
           tol: Tolerances = DEFAULT_TOL, settle_tol: Tolerances | None = None) -> Census:
    """Every attractor reached from the static equilibrium, ``seeds`` and a Sobol sample.

    Trajectories start from a seeded Sobol sample of a box as large as the
    impacting motions (docs/attractors.md), stop as soon as they come within the
    capture radius of an attractor already found, and the others are identified
    by Newton and Floquet (QP / CH by the Lyapunov exponent).

    Parameters
    ----------
    params : GearParams or SdofParams
        The model at the point.
    seeds : sequence of array_like
        Extra initial states (e.g. section points of the attractors a sweep
        found here); they find attractors but do not count in the basin fractions.
    options : CensusOptions
        Sample size, seed, capture radius, attractor search.
    attractors : sequence of Attractor
        Attractors already known at this point (e.g. carried from the neighbour
        by continuation); they head the list, duplicates dropped, and are kept
        even when no start reaches them.
    shooting : ShootingOptions
        Newton's settings.
    tol : Tolerances
        Integration tolerances of the identification.
    settle_tol : Tolerances, optional
        Tolerances of the proximity phase (`classify`).

    Returns
    -------
    Census
        ``members`` (each attractor with its basin fraction and standard error),
        ``attractors``, ``starts``, ``reached`` (the attractor each start reached)
        and ``messages``. At most ``options.max_attractors`` attractors are kept;
        starts that reach a further one are counted as FAILED with a message.

    Examples
    --------
    >>> from geardyn import GearParams, census
    >>> c = census(GearParams(b=0.2, omega=1.36))
    >>> [a.label for a in c.attractors], [round(m.basin_fraction, 3) for m in c.members]
    (['1/2', '2/2'], [0.531, 0.469])
    """
    seeds = [static_equilibrium(params), *[np.asarray(s, dtype=float) for s in seeds]]
    starts = np.vstack([np.vstack(seeds), sobol_states(params, options.samples, options.seed)])
    known = Known(options.capture_tol)
    for att in attractors:
        if len(known) < options.max_attractors and known.same(att, params, tol) == FAILED:
            known.add(att)
    reached = np.full(len(starts), FAILED, dtype=np.int64)
    periods = np.zeros(len(starts), dtype=np.int64)
    messages = [""] * len(starts)
    s = 0
    while s < len(starts):
        if options.proximity and len(known):     # the captured starts in one kernel call
            s, msg, y = settle_run(params, starts, s, known, options, settle_tol or tol, reached,
                                   periods)
            if s == len(starts):
                break
            hit, new, msg = (FAILED, None, msg) if msg else identify(params, y, known, options,
                                                                     shooting, tol)
        else:
            hit, new, msg = classify(params, starts[s], known, options, shooting, tol, settle_tol)
        if new is not None:
            if len(known) < options.max_attractors:
                hit = known.add(new)
            else:
                msg = f"more than max_attractors = {options.max_attractors} attractors"
        reached[s], messages[s] = hit, msg
        s += 1
    return tally(params, known.attractors, starts, reached, len(seeds), tuple(messages), periods)


def tally(params, attractors, starts, reached, n_seeds, messages, periods=None) -> Census:
    """The Census of ``attractors`` given which start reached which."""
    k = len(starts) - n_seeds
    members = tuple(Member(att, int(np.sum(reached[n_seeds:] == i)),
                           int(np.sum(reached[:n_seeds] == i)), k)
                    for i, att in enumerate(attractors))
    return Census(params, members, starts, reached, n_seeds, messages, periods)
