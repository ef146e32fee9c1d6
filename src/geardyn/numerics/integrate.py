"""Event-located integration of the gear model over whole forcing periods.

`flow` integrates n periods from the stroboscopic section tau = 0 and
returns the section points, optionally the exact monodromy matrix (variational
equation integrated alongside, crossings located exactly), the statistics of
the trajectory built from the located crossing times, the crossings
themselves, and samples at requested times. `tangent_growth` follows one
tangent vector for Lyapunov exponents. The numerics are in `geardyn.kernel`,
compiled for the model of the parameters (`geardyn.models`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.kernel import layout as KL
from geardyn.models.params import GearParams
from geardyn.status import MESSAGES, Status, from_kernel


@dataclass(frozen=True, slots=True)
class Tolerances:
    """Integration tolerances (local error per step, scipy's norm).

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute tolerance of the DOP853 steps, in (0, 1).
    max_step : float
        Largest step in tau (inf: no limit).
    max_steps : int
        Step budget of one call; a flow that uses it up ends with MAX_STEPS.
    variational : bool
        Also control the error of the variational columns, which keeps the
        monodromy as accurate as the state.

    Raises
    ------
    GeardynError
        A tolerance out of range.
    """

    rtol: float = 1e-11
    atol: float = 1e-12
    max_step: float = float("inf")
    max_steps: int = 5_000_000
    variational: bool = True

    def __post_init__(self):
        if not 0 < self.rtol < 1:
            raise GeardynError(f"rtol must be in (0, 1), got {self.rtol!r}")
        if not 0 < self.atol < 1:
            raise GeardynError(f"atol must be in (0, 1), got {self.atol!r}")
        if not self.max_step > 0:
            raise GeardynError(f"max_step must be > 0, got {self.max_step!r}")
        if self.max_steps < 1:
            raise GeardynError(f"max_steps must be >= 1, got {self.max_steps!r}")


DEFAULT_TOL = Tolerances()


@dataclass(frozen=True, slots=True)
class Crossings:
    """Located switching-surface crossings, in time order.

    ``clearance``: index of the model's switching surface (6-state model: 0
    bearing 1 (x1), 1 bearing 2 (x3), 2 mesh (x5));
    ``before``/``after``: region -1 (x < -b), 0 (|x| <= b), +1 (x > b).
    """

    time: np.ndarray
    clearance: np.ndarray
    before: np.ndarray
    after: np.ndarray
    state: np.ndarray
    total: int


@dataclass(frozen=True, slots=True)
class Flow:
    """The result of `flow`; ``status`` OK means success, else ``message`` says why not.

    A failed flow has no monodromy and no sensitivity (None): the kernel
    stopped before the end, so there is nothing to differentiate.
    """

    status: Status
    message: str
    strobe: np.ndarray                 # (periods + 1, n) section points
    monodromy: np.ndarray | None       # (n, n) d strobe[-1] / d strobe[0]; None unless success
    sensitivity: np.ndarray | None     # (n,) d strobe[-1] / d lambda, (n, 2) for two; None unless success
    stats: np.ndarray | None           # raw statistics, layout in geardyn.kernel.layout (ST_*)
    crossings: Crossings | None
    t: np.ndarray | None               # sample times (from the start)
    x: np.ndarray | None               # (len(t), n) samples
    steps: int
    stat_gradient: np.ndarray | None = None   # d stats[slot] / d (x0, lambda...); None unless asked, success

    @property
    def success(self) -> bool:
        """Whether the integration reached its end."""
        return self.status.success

    @property
    def end(self) -> np.ndarray:
        """The last section point."""
        return self.strobe[-1]

    def raise_on_failure(self) -> Flow:
        """The flow itself when it succeeded; else raises ConvergenceError with its message."""
        if not self.success:
            raise ConvergenceError(f"integration failed: {self.message}")
        return self


def _as_state(x0, n: int) -> np.ndarray:
    x = np.ascontiguousarray(x0, dtype=np.float64)
    if x.shape != (n,):
        raise GeardynError(f"a state needs {n} components, got shape {x.shape}")
    # a finite sum means finite components (the second test is for an overflowing sum)
    if not math.isfinite(sum(x.tolist())) and not np.isfinite(x).all():
        raise GeardynError(f"the state must be finite, got {x.tolist()}")
    return x


_NO_TIMES = np.empty(0)


@functools.cache
def _stats_start(surfaces: int) -> np.ndarray:
    """The statistics vector before the first step: zeros, running minima +inf, maxima -inf."""
    st = np.zeros(KL.stats_size(surfaces))
    st[KL.ST_FORCE_MIN] = np.inf
    st[KL.ST_EXTREMA::2] = np.inf
    st[KL.ST_EXTREMA + 1::2] = -np.inf
    st.setflags(write=False)
    return st


# The arrays below are shared between calls and left writable: numba types a
# read-only array differently, and a second type would compile the whole
# kernel twice. The kernel only reads them, or (the empty outputs) writes
# nothing into an output that was not asked for.

@functools.cache
def _identity(n: int) -> np.ndarray:
    """Columns of I, contiguous: the initial variational columns of the monodromy."""
    return np.eye(n).ravel()


@functools.cache
def _no_outputs(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Empty (y_out, ev_t, ev_info, ev_x) for a flow that asks for no samples and no crossings."""
    return (np.empty((0, n)), np.empty(0), np.empty((0, 3), dtype=np.int64), np.empty((0, n)))


@functools.lru_cache(maxsize=64)
def _settings(tol: Tolerances, stats: bool, dpar: int, dpar_before: int = -1, watch: int = -1) -> np.ndarray:
    """The kernel's settings array (`geardyn.kernel.layout.Settings`), built once per combination."""
    return np.array(KL.Settings(rtol=tol.rtol, atol=tol.atol, h_max=tol.max_step,
                                max_steps=tol.max_steps, err_all=tol.variational,
                                want_stats=stats, dpar=dpar, dpar_before=dpar_before, watch=watch),
                    dtype=np.float64)


@functools.cache
def _integrate(model):
    """The model's compiled ``integrate`` (looked up once: flow is called in tight loops)."""
    return model.kernel().integrate


def _run(model, params, x0, periods, V0, stats, t_eval, max_events, tol, dpar=-1, dpar_before=-1,
         watch=-1):
    if int(periods) != periods or periods < 0:
        raise GeardynError(f"periods must be a whole number >= 0, got {periods!r}")
    periods = int(periods)
    n = model.dimension
    x0 = _as_state(x0, n)
    t_out = _NO_TIMES if t_eval is None else np.ascontiguousarray(t_eval, dtype=np.float64)
    if t_eval is not None and (t_out.ndim != 1 or np.any(np.diff(t_out) < 0)):
        raise GeardynError("t_eval must be a sorted one-dimensional array")
    y_out, ev_t, ev_info, ev_x = _no_outputs(n)
    if t_out.size:
        y_out = np.full((t_out.size, n), np.nan)
    if max_events:
        ev_t, ev_info, ev_x = (np.empty(max_events), np.empty((max_events, 3), dtype=np.int64),
                               np.empty((max_events, n)))
    # growth is written only for a single tangent vector (tangent_growth), stats only when asked
    growth = np.zeros(periods) if V0.size == n and dpar < 0 else _NO_TIMES
    st = _stats_start(len(model.surfaces)).copy() if stats else _NO_TIMES
    row = np.full(V0.size // n, np.nan) if watch >= 0 else _NO_TIMES
    out = KL.Outputs(np.full((periods + 1, n), np.nan), np.empty(V0.size), growth, st, y_out,
                     ev_t, ev_info, ev_x, row)
    status, steps, nev = _integrate(model)(x0, V0, params.to_array(), periods,
                                           _settings(tol, bool(stats), dpar, dpar_before, watch), t_out,
                                           *out)
    kept = min(nev, max_events)
    crossings = Crossings(ev_t[:kept], ev_info[:kept, 0], ev_info[:kept, 1],
                          ev_info[:kept, 2], ev_x[:kept], nev) if max_events else None
    return status, out, (st if stats else None), crossings, t_out, steps


def flow(params: GearParams, x0, periods: int = 1, *, monodromy: bool = False,
         sensitivity: str | tuple[str, str] | None = None, stats: bool = False, t_eval=None,
         max_events: int = 0, stat_gradient: int | None = None, tol: Tolerances = DEFAULT_TOL) -> Flow:
    """Integrate ``periods`` forcing periods from state ``x0`` at tau = 0.

    Every crossing of a switching surface is located and the step retaken up to
    it, so the monodromy and sensitivity columns are exact (no finite differences).

    Parameters
    ----------
    params : GearParams or SdofParams
        The model's parameters (any model in `geardyn.models`).
    x0 : array_like, shape (n,)
        State on the section tau = 0 (mod T).
    periods : int
        Whole forcing periods T = 2 pi / Omega to integrate.
    monodromy : bool
        Also integrate Phi' = A Phi from Phi(0) = I (n + n^2 states);
        ``Flow.monodromy`` is then d x(nT) / d x0.
    sensitivity : {None, "b", "omega"} or a pair of them
        A parameter of the model's ``exact_sensitivity``: also integrate
        S' = A S + df/dlambda, so that ``Flow.sensitivity`` is the exact
        d x(nT) / d lambda (for omega including the change of the end time
        nT = 2 pi n / Omega). Two different ones, (lam1, lam2): both columns in
        one flow, ``Flow.sensitivity`` of shape (n, 2) in that order.
    stats : bool
        Accumulate the trajectory statistics (time in each region of the
        contact surface from the located crossings, integrals of the contact
        coordinate and its square, extrema of every switching coordinate and of
        the contact force); layout in `geardyn.kernel.layout`.
    t_eval : array_like, optional
        Sorted times in [0, periods T] at which to sample the state.
    max_events : int
        Keep up to this many located crossings.
    stat_gradient : int, optional
        A slot of the statistics holding an extremum of a switching coordinate
        (`geardyn.kernel.layout.extremum_slot`), with ``stats``, ``monodromy`` and
        any ``sensitivity``: ``Flow.stat_gradient`` is then its exact derivative
        with respect to x0 and the sensitivity parameters, [d/dx0 (n), d/dlambda
        (one or two)]. It is the extremal coordinate's row of the variational
        columns at the extremum's time (its rate vanishes there, so the moving
        time adds nothing), or at the end of the flow when the extremum is there.
        An extremum taken twice (a periodic orbit integrated over two of its
        periods) has no derivative; the row is then that of the occurrence
        that came out more extreme in the last bits, one of the one-sided
        derivatives.
    tol : Tolerances
        Integration tolerances.

    Returns
    -------
    Flow
        ``status`` and ``message``; ``strobe``, the (periods + 1, n) section
        points; ``monodromy`` and ``sensitivity`` (None unless asked for and
        successful); ``stats``, ``crossings``, the samples ``t`` and ``x``;
        ``stat_gradient`` (None unless asked for and successful).
        A failed flow is a value, not an exception: check ``Flow.success``.

    Examples
    --------
    >>> from geardyn import GearParams, flow
    >>> fl = flow(GearParams(), [-0.073, -0.070, 0.073, 0.070, 0.493, -0.268], 1, monodromy=True, max_events=10)
    >>> fl.success, fl.monodromy.shape, fl.crossings.time.round(4)
    (True, (6, 6), array([0.9958, 2.3087]))
    """
    model = models.of(params)
    n = model.dimension
    V0 = _identity(n) if monodromy else _NO_TIMES
    names = () if sensitivity is None else (sensitivity,) if isinstance(sensitivity, str) else tuple(sensitivity)
    bad = [name for name in names if name not in model.exact_sensitivity]
    pair = sensitivity is not None and not isinstance(sensitivity, str)
    if bad or (pair and (len(names) != 2 or names[0] == names[1])):
        raise GeardynError(f"sensitivity must be one of {model.exact_sensitivity} or two different "
                           f"ones, got {sensitivity!r}")
    # the last column is the last name's (dpar), the one before it the first's of two (dpar_before)
    slots = [model.slot(name) for name in names]
    dpar = slots[-1] if slots else -1
    dpar_before = slots[0] if len(slots) == 2 else -1
    if names:
        V0 = np.concatenate([V0, np.zeros(n * len(names))])
    watch = -1
    if stat_gradient is not None:
        extrema = range(KL.ST_EXTREMA, KL.stats_size(len(model.surfaces)))
        if not (stats and monodromy and periods >= 1) or stat_gradient not in extrema:
            raise GeardynError(f"stat_gradient must be a slot of an extremum, {extrema.start} to "
                               f"{extrema.stop - 1}, with stats=True, monodromy=True and periods >= 1; "
                               f"got {stat_gradient!r} (stats={stats}, monodromy={monodromy}, "
                               f"periods={periods!r})")
        watch = int(stat_gradient)
    status, out, st, crossings, t_out, steps = _run(
        model, params, x0, periods, V0, stats, t_eval, max_events, tol, dpar, dpar_before, watch)
    status = from_kernel(status)
    V_end = out.V_end
    M = V_end[:n * n].reshape(n, n).T.copy() if monodromy and status.success else None
    S = None
    if names and status.success:
        S = V_end[-n * len(names):].reshape(len(names), n).T.copy()
        S = S if pair else S[:, 0]
    return Flow(status, MESSAGES[status], out.strobe, M, S, st, crossings,
                t_out if t_eval is not None else None,
                out.y_out if t_eval is not None else None, steps,
                out.stat_row.copy() if watch >= 0 and status.success else None)


def tangent_growth(params: GearParams, x0, v0, periods: int, tol: Tolerances = DEFAULT_TOL,
                   stats: bool = False):
    """Follow tangent vector v0 along the orbit of x0, renormalising every period.

    Returns (status, strobe points, log growth per period, statistics or
    None, the unit tangent vector at the end); the largest Lyapunov
    exponent of the flow is sum(growth) / (periods T). With ``stats`` the
    same pass accumulates the trajectory statistics, so a non-periodic
    window costs one integration, not two. The end vector continues the
    pass: a second call from (strobe[-1], vector) extends it.
    """
    v = np.asarray(v0, dtype=np.float64)
    v = v / np.linalg.norm(v)
    status, out, st, *_ = _run(models.of(params), params, x0, periods, v.copy(), stats, None, 0,
                               tol)
    return from_kernel(status), out.strobe, out.growth, st, out.V_end


def regions(params: GearParams, x) -> tuple[int, ...]:
    """Regions of state x on each switching surface of the model, as the kernel assigns them."""
    model = models.of(params)
    reg, _ = model.kernel().regions(_as_state(x, model.dimension), params.to_array())
    return tuple(int(r) for r in reg)


def linear_field(params: GearParams, t: float, region: tuple[int, ...]):
    """(A, c) with x' = A x + c in the given region at time t."""
    return models.of(params).kernel().linear_field(float(t), params.to_array(),
                                                   np.asarray(region, dtype=np.int64))


def warm_up(model, integrator_only: bool = False, census: bool = True) -> None:
    """Compile (or load from the cache) every kernel of ``model`` (a `geardyn.models.Model`) now.

    ``integrator_only``: only the integrator, the shooting and the attractor search, all that a map's lines call
    (each entry point costs about a second to compile on a cold cache), and with ``census``
    the census's proximity loop.
    """
    kernel = model.kernel()
    p = model.params_class()
    x = np.asarray(model.static_equilibrium(p), dtype=np.float64)
    n = model.dimension
    flow(p, x, 0)
    kernel.shoot(x, p.to_array(), 1, _settings(DEFAULT_TOL, False, -1), 1e-10, 1, 0,   # one step
                 np.empty(n), np.empty((n, n)), np.empty((2, n)))
    kernel.orbit(x, p.to_array(), 1, _settings(DEFAULT_TOL, False, -1), 1e-10, 1, 0,
                 _settings(DEFAULT_TOL, True, -1), 1e-7, np.empty(n), np.empty((n, n)), np.empty((2, n)),
                 np.empty(n), np.empty((n, n)), np.empty((2, n)), _stats_start(len(model.surfaces)).copy())
    kernel.search(x, p.to_array(), _settings(DEFAULT_TOL, False, -1), 1, 1, 2, 1, 1e-3, 1,
                  np.zeros(2, dtype=np.int64), False, np.empty((3, n)), np.zeros(2, dtype=np.int64))
    if census or not integrator_only:
        known = (x[None, :].copy(), np.array([0, 1], dtype=np.int64), np.array([1.0]),
                 np.array([1], dtype=np.int64))
        kernel.settle(x, p.to_array(), _settings(DEFAULT_TOL, False, -1), 1, 1, 1, 1, *known,
                      np.empty(n))
        kernel.settle_starts(x[None, :].copy(), 0, p.to_array(), _settings(DEFAULT_TOL, False, -1), 1, 1,
                             1, 1, *known, np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                             np.empty(n))
    if not integrator_only:
        reg, _ = kernel.regions(x, p.to_array())
        kernel.linear_field(0.0, p.to_array(), reg)
        kernel.active_surfaces(p.to_array())
