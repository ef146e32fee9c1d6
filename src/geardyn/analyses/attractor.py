"""Find the attractor reached from an initial state, and say what it is.

Strategy: integrate a transient, look in the stroboscopic points for the
smallest n <= max_period with P^n(x) ~ x, refine that candidate by Newton
shooting, and accept it when it converges to a stable orbit of minimal
period n. Otherwise integrate further and look again. When no period is
found within ``max_transient`` periods, the motion is taken as non-periodic:
its window statistics are measured and its largest Lyapunov exponent is
computed from the exact variational equation (one tangent vector,
renormalised every period).

Telling quasi-periodic from chaotic motion: on a torus the largest exponent
is 0, and its estimate over N periods is off by about log(tangent-norm
ratio)/(N T), a few 1e-4 for N = 2000 here; the chaotic attractors of this
model have exponents of order 1e-2 per unit tau. A motion is therefore
called chaotic (CH) when the exponent exceeds ``chaos_threshold`` (5e-3) and
three standard errors of its block estimates, quasi-periodic (QP) when it is
within ``chaos_threshold`` of zero, and unresolved otherwise: when it is
clearly negative (a stable orbit of period above ``max_period``, or a
transient longer than ``max_transient``), or above the threshold but within
three standard errors of zero (a longer ``window`` decides). An exponent that
cannot be computed (the tangent integration failed) is a failure, not a class.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.numerics.floquet import Floquet
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, _as_state, flow, tangent_growth
from geardyn.numerics.integrate import _settings as _flow_settings
from geardyn.numerics.integrate import _stats_start
from geardyn.kernel import layout as L
from geardyn.numerics.metrics import OrbitMetrics, label, metrics_from_stats
from geardyn.models.params import GearParams
from geardyn.numerics.shooting import ShootingOptions, Shot, _shot, _shot_arguments, shoot
from geardyn.status import MESSAGES, Status, from_kernel

PERIODIC, QUASI_PERIODIC, CHAOTIC, UNRESOLVED = "periodic", "QP", "CH", "unresolved"
#: Tolerances of a transient: it only has to bring the trajectory within the
#: candidate tolerance (1e-3) of its attractor, where Newton takes over at the
#: full accuracy. 1e-9 takes 15 steps per period where 1e-11 takes 26.
TRANSIENT_TOL = Tolerances(rtol=1e-9, atol=1e-10)
#: Tolerances of a map's window of non-periodic motion (`AttractorOptions.window_tol`).
#: The window of a chaotic or quasi-periodic motion is a sample of its attractor:
#: its statistics and Lyapunov exponent are estimates whose sampling error over a
#: few hundred periods (1e-3 and more) is far above the integration's, and a chaotic
#: trajectory forgets the rounding of its first periods within a few dozen. 1e-9
#: takes 15 steps a period where 1e-11 takes 26: the window costs 0.57 of it.
#: The labels this changed in the default map were checked by long runs
#: (benchmarks/check_labels.py, docs/speed.md).
WINDOW_TOL = TRANSIENT_TOL
#: Newton steps of each probe of `slow_transient_orbit`.
PROBE_ITERATIONS = 8


@dataclass(frozen=True, slots=True)
class SearchOptions:
    """The settings every attractor search shares (counts in forcing periods): the base of
    `AttractorOptions` (one search) and `geardyn.analyses.sweep.MapOptions` (a map's points).

    Parameters
    ----------
    max_period : int
        Largest period detected.
    transient : int
        Periods before the section points are first looked at.
    max_transient : int
        Periods after which motion without a period counts as non-periodic.
    window : int
        Periods of the statistics and Lyapunov window of non-periodic motion.
    chaos_threshold : float
        An exponent above it (and three standard errors) is chaotic, one within it
        of zero quasi-periodic.

    Raises
    ------
    GeardynError
        A count below 1, ``max_transient`` < ``transient``, a threshold <= 0, or
        what the subclass's ``_check`` refuses.
    """

    max_period: int = 32
    transient: int = 100
    max_transient: int = 3000
    window: int = 2000
    chaos_threshold: float = 5e-3

    def __post_init__(self):
        self._at_least_one("max_period", "transient", "max_transient", "window")
        if self.max_transient < self.transient:
            raise GeardynError(f"max_transient must be >= the transient ({self.transient} periods), "
                               f"got {self.max_transient!r}")
        if not self.chaos_threshold > 0:
            raise GeardynError(f"chaos_threshold must be > 0, got {self.chaos_threshold!r}")
        self._check()

    def _check(self) -> None:
        """The subclass's own checks (none here)."""

    def _at_least_one(self, *names: str) -> None:
        for name in names:
            if getattr(self, name) < 1:
                raise GeardynError(f"{name} must be >= 1, got {getattr(self, name)!r}")


@dataclass(frozen=True, slots=True)
class AttractorOptions(SearchOptions):
    """Settings of the attractor search (all counts in forcing periods).

    Parameters
    ----------
    max_period, transient, max_transient, window : int
        As in `SearchOptions` (defaults 32, 100, 3000, 2000).
    chaos_threshold : float
        As in `SearchOptions` (5e-3).
    look : int
        Periods between later looks, so that the search stops soon after the
        section points settle.
    chunk : int
        A period whose Newton shot failed is tried again only ``chunk`` periods later.
    candidate_tol : float
        Section points this close (relative) count as a recurrence.
    lyapunov_blocks : int
        Blocks of the window whose estimates give the exponent's standard error.
    max_escape : int
        The longest slow departure from an unstable orbit that
        `slow_transient_orbit` integrates through.
    transient_tol : Tolerances
        Tolerances of the integration that only takes the trajectory to its
        attractor (Newton and the orbit metrics use the caller's).
    window_tol : Tolerances or None
        Tolerances of the statistics and Lyapunov window of non-periodic
        motion; None: the caller's. A map takes `WINDOW_TOL` (see there).

    Raises
    ------
    GeardynError
        As `SearchOptions`, and a ``look`` or ``chunk`` below 1, a window shorter
        than two blocks, a ``candidate_tol`` <= 0.
    """

    look: int = 10
    chunk: int = 200
    candidate_tol: float = 1e-3
    lyapunov_blocks: int = 10
    max_escape: int = 5000
    transient_tol: Tolerances = TRANSIENT_TOL
    window_tol: Tolerances | None = None

    def _check(self) -> None:
        self._at_least_one("look", "chunk")
        if self.window_tol is not None and not isinstance(self.window_tol, Tolerances):
            raise GeardynError(f"window_tol must be Tolerances or None, got {self.window_tol!r}")
        if self.max_escape < 0:
            raise GeardynError(f"max_escape must be >= 0, got {self.max_escape!r}")
        if self.window < 2 * self.lyapunov_blocks:
            raise GeardynError(f"window must be >= {2 * self.lyapunov_blocks}, got {self.window!r}")
        if not isinstance(self.transient_tol, Tolerances):
            raise GeardynError(f"transient_tol must be Tolerances, got {self.transient_tol!r}")
        if not self.candidate_tol > 0:
            raise GeardynError(f"candidate_tol must be > 0, got {self.candidate_tol!r}")


@dataclass(frozen=True, slots=True)
class Attractor:
    """An attractor: a periodic orbit, or a non-periodic motion with its window statistics.

    Parameters
    ----------
    kind : str
        "periodic", "QP", "CH" or "unresolved".
    period : int, str or None
        n for a period-n orbit, "QP" or "CH" for non-periodic motion, None when
        unresolved.
    state : ndarray
        A section point (the fixed point of P^n for orbits).
    metrics : OrbitMetrics
        Impact state, DC1, DC2, DLC, RMS over the orbit or the window.
    strobe : ndarray
        The section points (the n points of the orbit, or those of the window).
    shot : Shot or None
        The converged shot of an orbit.
    lyapunov, lyapunov_stderr : float or None
        The largest Lyapunov exponent of a non-periodic motion and its standard
        error.
    message : str
        Why, when not identified.
    status : Status
        OK for an identified motion, UNRESOLVED otherwise.

    Attributes
    ----------
    label : str
        The I/P label, impact state / period: "0/1", "1/2", "2/CH", "2/?".
    floquet : Floquet or None
        The orbit's multipliers.
    """

    kind: str
    period: int | str | None
    state: np.ndarray
    metrics: OrbitMetrics
    strobe: np.ndarray
    shot: Shot | None = None
    lyapunov: float | None = None
    lyapunov_stderr: float | None = None
    message: str = ""
    status: Status = Status.OK

    @property
    def floquet(self) -> Floquet | None:
        """The orbit's Floquet multipliers (None for non-periodic motion)."""
        return self.shot.floquet if self.shot is not None else None

    @property
    def label(self) -> str:
        """The I/P label, impact state / period ("2/?" when the period is unresolved)."""
        return label(self.metrics.impact, self.period if self.period is not None else "?")


@functools.cache
def _kernel_search(model):
    """The model's compiled attractor search (looked up once: a map searches at many points)."""
    return model.kernel().search


def static_equilibrium(params: GearParams) -> np.ndarray:
    """The model's static equilibrium under the mean load (teeth in drive-side contact)."""
    return models.of(params).static_equilibrium(params)


def detect_period(strobe: np.ndarray, max_period: int, tol: float) -> int | None:
    """Smallest n <= max_period with |x_{k+n} - x_k| <= tol over the last 2 max_period points."""
    m = min(len(strobe), 2 * max_period + 1)
    tail = strobe[-m:]
    # the last point against each earlier one first: a cheap test that rules out
    # most n, since the search looks at the section points every few periods
    last = np.max(np.abs(tail[-2::-1][:max_period] - tail[-1]), axis=1)
    for n in np.flatnonzero(last <= tol) + 1:
        if np.max(np.abs(tail[n:] - tail[:-n])) <= tol:
            return int(n)
    return None


def simulate(params: GearParams, x0, transient: int, window: int, max_period: int,
             tol: Tolerances = DEFAULT_TOL):
    """Plain simulation at one point, the brute-force picture.

    ``transient`` periods from ``x0``, then a ``window`` of periods with statistics,
    its period read off the section points. Returns (window flow, period or None when
    none <= ``max_period`` repeats); a failed integration is returned as its flow
    (check ``success``), with no period.
    """
    fl = flow(params, x0, transient, tol=tol)
    if not fl.success:
        return fl, None
    win = flow(params, fl.end, window, stats=True, tol=tol)
    if not win.success:
        return win, None
    scale = 1.0 + float(np.max(np.abs(win.end)))
    return win, detect_period(win.strobe, max_period, 1e-6 * scale)


#: Section points of an n-cycle this close (max norm) are one point (`minimal_period`).
MINIMAL_PERIOD_TOL = 1e-7


def minimal_period(orbit_strobe: np.ndarray, tol: float = MINIMAL_PERIOD_TOL) -> int:
    """Least d dividing n = len(orbit_strobe) - 1 with x_d = x_0 (the true period of an n-cycle)."""
    n = len(orbit_strobe) - 1
    for d in range(1, n):
        if n % d == 0 and np.max(np.abs(orbit_strobe[d] - orbit_strobe[0])) <= tol:
            return d
    return n


def at_minimal_period(params: GearParams, shot: Shot, shooting: ShootingOptions = ShootingOptions(),
                      tol: Tolerances = DEFAULT_TOL) -> Shot:
    """The same orbit shot at its minimal period (a period-2n orbit may have shrunk onto period n)."""
    strobe = shot.strobe if shot.strobe is not None else flow(
        params, shot.state, shot.period, tol=tol).raise_on_failure().strobe
    d = minimal_period(strobe)
    return shot if d == shot.period else shoot(params, shot.state, d, options=shooting, tol=tol)


def classify_non_periodic(lam: float, se: float, threshold: float, searched: str,
                          remedy: str = "raise --max-period or --max-transient") -> tuple[str, str]:
    """The class of a non-periodic motion (CH, QP or UNRESOLVED) and why, in words.

    ``lam`` +- ``se`` is the largest Lyapunov exponent (finite: `lyapunov_exponent`
    raises when it cannot be computed); ``searched`` says where no period was
    found, e.g. "no period <= 32 within 600 periods"; ``remedy`` what to raise
    when the exponent is negative. See the module docstring.
    """
    if not math.isfinite(lam):
        raise GeardynError(f"a Lyapunov exponent must be finite to classify a motion, got {lam}")
    exponent = f"the largest Lyapunov exponent {lam:.3g} +- {se:.1g}"
    if lam > threshold and lam > 3 * se:
        return CHAOTIC, f"{exponent} is above the chaos threshold {threshold:g} and 3 standard errors"
    if abs(lam) <= threshold:
        return QUASI_PERIODIC, f"{exponent} is within the chaos threshold {threshold:g} of zero"
    if lam > threshold:
        return UNRESOLVED, (f"{searched}, and {exponent} is positive, above the chaos threshold "
                            f"{threshold:g}, but within 3 standard errors of zero: raise --window, "
                            "a longer window decides")
    return UNRESOLVED, (f"{searched}, and {exponent} is negative, below -{threshold:g}: a stable "
                        f"orbit of longer period or a longer transient; {remedy}")


@functools.cache
def _kernel_orbit(model):
    """The model's compiled `shoot_periodic` (looked up once: a map calls it at most points)."""
    return model.kernel().orbit


def shoot_periodic(params: GearParams, guess, period: int,
                   shooting: ShootingOptions = ShootingOptions(),
                   tol: Tolerances = DEFAULT_TOL) -> tuple[Shot, Shot | None, Attractor | None]:
    """`shoot`, `at_minimal_period` and `periodic_attractor` in one call of the kernel.

    Returns (the shot at ``period``, the shot at the orbit's minimal period or
    None when the first failed, its `periodic_attractor` or None when that shot
    failed or is unstable), by `geardyn.kernel.template.orbit`: the shots are
    those of `shoot` and `at_minimal_period` bit for bit; the orbit's statistics
    and section points come from the flow of Newton's last step where that step
    started at a residual below STATS_BELOW, 1e-3 (the flow is then the converged orbit's,
    its steps sized for the monodromy too, and the metrics agree with
    `periodic_attractor`'s to the integration's accuracy), else from
    `periodic_attractor`'s flow. Raises ConvergenceError as `periodic_attractor`
    does when the flow of a stable orbit fails.
    """
    model, n, x0, (x, M, strobe) = _shot_arguments(params, guess, period)
    xd, Md, orbit = np.empty_like(x), np.empty_like(M), np.empty_like(strobe)
    stats = _stats_start(len(model.surfaces)).copy()
    (outcome, flow_status, it, res, d, outcome_d, flow_status_d, it_d, res_d,
     flow_status_s) = _kernel_orbit(model)(
        x0, params.to_array(), n, _flow_settings(tol, False, -1), float(shooting.residual),
        int(shooting.max_iter), int(shooting.max_backtracks), _flow_settings(tol, True, -1),
        MINIMAL_PERIOD_TOL, x, M, strobe, xd, Md, orbit, stats)
    shot = _shot(outcome, flow_status, it, res, x, n, M, strobe, shooting)
    if not shot.success:
        return shot, None, None
    final = shot if d == n else _shot(outcome_d, flow_status_d, it_d, res_d, xd, d, Md, None, shooting)
    if not (final.success and final.floquet.stable):
        return shot, final, None
    if flow_status_s != L.OK:
        raise ConvergenceError(f"integration failed: {MESSAGES[from_kernel(flow_status_s)]}")
    return shot, final, Attractor(PERIODIC, d, final.state, metrics_from_stats(params, stats),
                                  orbit[:d], shot=final, message=final.message)


def periodic_attractor(params: GearParams, shot: Shot, tol: Tolerances = DEFAULT_TOL) -> Attractor:
    """Metrics and section points of a converged orbit."""
    fl = flow(params, shot.state, shot.period, stats=True, tol=tol).raise_on_failure()
    return Attractor(PERIODIC, shot.period, shot.state, metrics_from_stats(params, fl.stats),
                     fl.strobe[:-1], shot=shot, message=shot.message)


def find_attractor(params: GearParams, x0=None, *, options: AttractorOptions = AttractorOptions(),
                   shooting: ShootingOptions = ShootingOptions(),
                   tol: Tolerances = DEFAULT_TOL, slow: bool = True) -> Attractor:
    """The attractor reached from ``x0`` (default: the static equilibrium).

    Integrates a transient, detects a period up to ``options.max_period`` from the
    section points and refines the orbit by Newton and Floquet; motion without a
    period gets a statistics window and the largest Lyapunov exponent, which tells
    quasi-periodic (QP) from chaotic (CH) motion.

    Parameters
    ----------
    params : GearParams or SdofParams
        The model's parameters.
    x0 : array_like, optional
        Initial state at tau = 0.
    options : AttractorOptions
        Periods of the search, window and thresholds.
    shooting : ShootingOptions
        Newton's settings for the orbit.
    tol : Tolerances
        Tolerances of Newton, the orbit metrics and the window.
    slow : bool
        Check a motion that looks QP or unresolved for a slow transient to a
        stable orbit first (`slow_transient_orbit`).

    Returns
    -------
    Attractor
        The orbit or motion, with its label, metrics and multipliers or Lyapunov
        exponent; an unidentified motion has status UNRESOLVED and a message.

    Examples
    --------
    >>> from geardyn import GearParams, find_attractor
    >>> find_attractor(GearParams(b=0.1, omega=1.2)).label
    '0/1'
    >>> att = find_attractor(GearParams(b=0.2, omega=1.4))
    >>> att.label, att.lyapunov > 0.005
    ('2/CH', True)
    """
    x = static_equilibrium(params) if x0 is None else np.array(x0, dtype=float)
    model = models.of(params)
    x = _as_state(x, model.dimension)
    # the transient and the looks at the section points run in the kernel
    # (`geardyn.kernel.template.search`), one call up to each period worth a shot
    search = _kernel_search(model)
    p, settings = params.to_array(), _flow_settings(options.transient_tol, False, -1)
    tail = np.empty((2 * options.max_period + 1, model.dimension))
    info = np.zeros(2, dtype=np.int64)            # section points in tail, periods done
    tried = np.full(options.max_period + 1, -options.chunk, dtype=np.int64)   # when a shot failed
    resume = False
    while True:
        n, status = search(x, p, settings, options.transient, options.look, options.max_transient,
                           options.max_period, options.candidate_tol, options.chunk, tried, resume,
                           tail, info)
        if status != L.OK:
            raise ConvergenceError(f"integration failed: {MESSAGES[from_kernel(status)]}")
        if n == 0:
            break
        tried[n] = info[1]
        shot = shoot(params, tail[info[0] - 1], n, options=shooting, tol=tol)
        if shot.success and shot.floquet.stable:
            shot = at_minimal_period(params, shot, shooting, tol)
            if shot.success:
                return periodic_attractor(params, shot, tol)
        resume = True
    strobe = tail[:info[0]]
    att = _non_periodic(params, strobe[-1], options, tol)
    if slow and att.kind in (QUASI_PERIODIC, UNRESOLVED):
        att = slow_transient_orbit(params, att.strobe[-1], options, shooting, tol) or att
    return att


def slow_transient_orbit(params: GearParams, x, options: AttractorOptions,
                         shooting: ShootingOptions = ShootingOptions(),
                         tol: Tolerances = DEFAULT_TOL) -> Attractor | None:
    """The stable orbit that a seemingly non-periodic motion through ``x`` still converges to.

    Two slow transients look quasi-periodic over a search window: the
    approach to a stable orbit whose leading multiplier is close to the unit
    circle, and the slow spiral away from an unstable orbit with |mu| just
    above 1 (at b = 0.025, Omega = 1.5 the map's sweep arrives next to an
    unstable P2, |mu| 1.007, and leaves it for a stable P2, max|mu| 0.966,
    after some 2000 periods). Newton is tried from ``x`` at every period up
    to ``max_period``. A stable orbit found wins when the trajectory,
    integrated on for up to ``max_transient`` periods, comes within
    ``candidate_tol`` of it and stays there (one it does not reach is another
    attractor). Failing that, the trajectory is integrated on for the
    estimated time to leave the nearest unstable orbit found,
    n log(scale / distance) / log|mu| periods (at most ``max_escape``),
    and searched again (`find_attractor` without this check); a periodic
    attractor found there wins. None when neither gives one.
    """
    scale = 1.0 + float(np.max(np.abs(x)))
    found: list[int] = []
    departures = []                              # (periods to leave it, its period)
    # A slow transient passes close to its orbit, and Newton from there converges
    # in a few full steps (2 to 5 in the default map); a probe that needs more, or
    # a shorter step, started far from the orbit it finds, which is then no orbit
    # of a slow transient. The cap keeps the probes at all periods from costing
    # seconds at chaotic points.
    probe = dataclasses.replace(shooting, max_iter=min(shooting.max_iter, PROBE_ITERATIONS),
                                max_backtracks=0)
    on = options.candidate_tol * scale
    for n in range(1, options.max_period + 1):
        if any(n % d == 0 for d in found):      # its multiples give the same orbit again
            continue
        shot = shoot(params, x, n, options=probe, tol=tol)
        if shot.success and not shot.floquet.stable:
            gap = float(np.max(np.abs(shot.state - x)))
            if 0 < gap < scale:
                departures.append((math.ceil(n * math.log(scale / gap) /
                                             math.log(shot.floquet.max_modulus)), n))
            if gap <= on:
                # x lies on this unstable orbit (within the recurrence tolerance): Newton at a
                # multiple of its period converges from x to it again (at b = 0.025, Omega = 1.5
                # every probe from 17 to 32 found the unstable P1 the motion spirals away from,
                # 2 steps each, half the check's time), and adds a departure of the same
                # length (n log(scale/gap) / log|mu^k| for k n), which sorts after this one
                found.append(minimal_period(shot.strobe))
        if not (shot.success and shot.floquet.stable):
            continue
        shot = at_minimal_period(params, shot, shooting, tol)
        if not (shot.success and shot.floquet.stable):
            continue
        found.append(shot.period)
        if _reaches(params, x, shot, options, tol):
            att = periodic_attractor(params, shot, tol)
            return dataclasses.replace(att, message=f"{att.message}; reached after a slow "
                                       f"transient (max|mu| {shot.floquet.max_modulus:.4f})")
    for periods, n in sorted(departures)[:1]:
        if periods > options.max_escape:
            break
        fl = flow(params, x, periods, tol=options.transient_tol)
        if not fl.success:
            break
        att = find_attractor(params, fl.end, options=options, shooting=shooting, tol=tol,
                             slow=False)
        if att.kind == PERIODIC:
            return dataclasses.replace(att, message=f"{att.message}; reached after {periods} "
                                       f"periods near an unstable period-{n} orbit")
    return None


def _reaches(params, x, shot, options, tol) -> bool:
    """Whether the trajectory from x settles on the orbit of ``shot``.

    It must come within candidate_tol of the orbit and stay there (its last 2n + 1
    section points) within max_transient periods.
    """
    orbit = flow(params, shot.state, shot.period, tol=tol).raise_on_failure().strobe[:-1]
    y, done = np.array(x, dtype=float), 0
    while done < options.max_transient:
        step = min(options.chunk, options.max_transient - done)
        fl = flow(params, y, step, tol=options.transient_tol)
        if not fl.success:
            return False
        y, done = fl.end, done + step
        tail = fl.strobe[-min(len(fl.strobe), 2 * shot.period + 1):]
        gap = np.abs(tail[:, None, :] - orbit[None, :, :]).max(axis=2).min(axis=1)
        if gap.max() <= options.candidate_tol * (1.0 + float(np.max(np.abs(y)))):
            return True
    return False


def _non_periodic(params, x, options, tol) -> Attractor:
    tol = options.window_tol or tol
    lam, se, strobe, stats = _lyapunov_window(params, x, options.window, options.lyapunov_blocks, tol,
                                              threshold=options.chaos_threshold)
    metrics = metrics_from_stats(params, stats)
    kind, msg = classify_non_periodic(
        lam, se, options.chaos_threshold,
        f"no period <= {options.max_period} within {options.max_transient} periods")
    if kind == UNRESOLVED:
        return Attractor(kind, None, x, metrics, strobe, lyapunov=lam, lyapunov_stderr=se,
                         message=msg, status=Status.UNRESOLVED)
    return Attractor(kind, kind, x, metrics, strobe, lyapunov=lam, lyapunov_stderr=se, message=msg)


def lyapunov_exponent(params: GearParams, x0, periods: int, blocks: int = 10,
                      tol: Tolerances = DEFAULT_TOL) -> tuple[float, float]:
    """Largest Lyapunov exponent of the flow (per unit tau) and its standard error.

    The tangent vector is first aligned over periods // 10 periods, which are
    discarded; the rest is cut into ``blocks`` blocks whose spread gives the
    standard error. Raises ConvergenceError when the exponent cannot be
    computed (the integration failed, or the growth is not finite).
    """
    lam, se, _, _ = _lyapunov_window(params, x0, periods, blocks, tol, stats=False)
    return lam, se


def _lyapunov_window(params, x0, periods, blocks, tol, stats=True, threshold=None):
    """(exponent, standard error, section points, statistics) of one window.

    With a ``threshold`` the window stops early, after at least half of its
    blocks, as soon as the exponent's 3-standard-error interval lies above
    the threshold (CH), within it (QP) or below minus it (unresolved): the
    class `classify_non_periodic` gives the full window then cannot differ
    but by a 3-sigma event. A class still undecided after the full window
    gets up to as many periods again (at b = 0.2, Omega = 1.4 a chaotic
    motion measured 0.0187 +- 0.007 over 300 periods). The decision depends
    on the computed numbers only, so it is as deterministic as the full window.
    """
    v = np.array(models.of(params).tangent_seed)   # fixed, so results repeat
    settle = max(periods // 10, 1)
    per_block = periods // blocks
    if threshold is None:
        status, strobe, growth, st, _ = tangent_growth(params, x0, v, settle + periods, tol, stats)
        _check_growth(status, growth[settle:])
        lam, se = _block_estimate(growth[settle:], blocks, params.period)
        return lam, se, strobe[settle:], st
    first = settle + per_block * max(blocks // 2, 2)
    status, strobe, growth, st, v = tangent_growth(params, x0, v, first, tol, stats)
    _check_growth(status, growth[settle:])
    n = len(growth) - settle
    while True:
        lam, se = _block_estimate(growth[settle:], n // per_block, params.period)
        if n >= 2 * per_block * blocks or _decided(lam, se, threshold):
            return lam, se, strobe[settle:], st
        status, more, g, st_more, v = tangent_growth(params, strobe[-1], v, per_block, tol, stats)
        _check_growth(status, g)
        strobe, growth = np.concatenate([strobe, more[1:]]), np.concatenate([growth, g])
        st = L.merge_stats(st, st_more) if stats else st
        n += per_block


def _check_growth(status, growth):
    """Raise when the tangent growth cannot give an exponent (a failed flow, a non-finite growth)."""
    if not status.success:
        raise ConvergenceError(f"the Lyapunov exponent could not be computed: integration failed: "
                               f"{MESSAGES[status]}")
    if not np.all(np.isfinite(growth)):
        raise ConvergenceError("the Lyapunov exponent could not be computed: the tangent growth "
                               "is not finite")


def _block_estimate(g, blocks, period):
    """Exponent of the log growths g and its standard error from ``blocks`` equal blocks."""
    per_block = len(g) // blocks
    est = g[: per_block * blocks].reshape(blocks, per_block).sum(axis=1) / (per_block * period)
    lam = float(g.sum() / (len(g) * period))
    return lam, float(est.std(ddof=1) / math.sqrt(blocks))


def _decided(lam, se, threshold) -> bool:
    """The class is decided: the 3-sigma interval of lam is above, inside or below +-threshold."""
    return lam - 3 * se > threshold or abs(lam) + 3 * se < threshold or lam + 3 * se < -threshold
