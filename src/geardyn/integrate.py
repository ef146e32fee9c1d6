"""Event-located integration of the gear model over whole forcing periods.

`flow` integrates n periods from the stroboscopic section tau = 0 and
returns the section points, optionally the exact monodromy matrix (variational
equation integrated alongside, crossings located exactly), the statistics of
the trajectory built from the located crossing times, the crossings
themselves, and samples at requested times. `tangent_growth` follows one
tangent vector for Lyapunov exponents. The numerics are in `_kernels`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geardyn import _kernels, _layout as L
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.params import GearParams
from geardyn.status import MESSAGES, Status, from_kernel


@dataclass(frozen=True, slots=True)
class Tolerances:
    """Integration tolerances (local error per step, scipy's norm).

    ``variational=True`` also controls the error of the variational columns,
    which keeps the monodromy as accurate as the state.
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

    ``clearance``: 0 bearing 1 (x1), 1 bearing 2 (x3), 2 mesh (x5);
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
    strobe: np.ndarray                 # (periods + 1, 6) section points
    monodromy: np.ndarray | None       # (6, 6) d strobe[-1] / d strobe[0]; None unless success
    sensitivity: np.ndarray | None     # (6,) d strobe[-1] / d lambda; None unless success
    stats: np.ndarray | None           # raw statistics, layout in geardyn._layout (ST_*)
    crossings: Crossings | None
    t: np.ndarray | None               # sample times (from the start)
    x: np.ndarray | None               # (len(t), 6) samples
    steps: int

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def end(self) -> np.ndarray:
        return self.strobe[-1]

    def raise_on_failure(self) -> "Flow":
        if not self.success:
            raise ConvergenceError(f"integration failed: {self.message}")
        return self


def _as_state(x0) -> np.ndarray:
    x = np.ascontiguousarray(x0, dtype=np.float64)
    if x.shape != (6,):
        raise GeardynError(f"a state needs 6 components, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise GeardynError(f"the state must be finite, got {x.tolist()}")
    return x


#: Parameters with an exact sensitivity column in the kernel.
EXACT_SENSITIVITY = ("b", "omega")


def _run(params, x0, periods, V0, stats, t_eval, max_events, tol, dpar=-1):
    if int(periods) != periods or periods < 0:
        raise GeardynError(f"periods must be a whole number >= 0, got {periods!r}")
    periods = int(periods)
    x0 = _as_state(x0)
    t_out = np.empty(0) if t_eval is None else np.ascontiguousarray(t_eval, dtype=np.float64)
    if t_out.ndim != 1 or np.any(np.diff(t_out) < 0):
        raise GeardynError("t_eval must be a sorted one-dimensional array")
    strobe = np.empty((periods + 1, 6))
    V_end = np.empty(V0.size)
    growth = np.zeros(periods)
    st = np.zeros(L.ST_N)
    st[list(L.ST_MINIMA)] = np.inf
    st[list(L.ST_MAXIMA)] = -np.inf
    y_out = np.full((t_out.size, 6), np.nan)
    ev_t = np.empty(max_events)
    ev_info = np.empty((max_events, 3), dtype=np.int64)
    ev_x = np.empty((max_events, 6))
    status, steps, nev = _kernels.integrate(
        x0, V0, params.to_array(), periods, tol.rtol, tol.atol, tol.max_step, tol.variational,
        stats, t_out, tol.max_steps, dpar, strobe, V_end, growth, st, y_out, ev_t, ev_info, ev_x)
    kept = min(nev, max_events)
    crossings = Crossings(ev_t[:kept], ev_info[:kept, 0], ev_info[:kept, 1], ev_info[:kept, 2],
                          ev_x[:kept], nev) if max_events else None
    return status, strobe, V_end, growth, (st if stats else None), crossings, t_out, y_out, steps


def flow(params: GearParams, x0, periods: int = 1, *, monodromy: bool = False,
         sensitivity: str | None = None, stats: bool = False, t_eval=None,
         max_events: int = 0, tol: Tolerances = DEFAULT_TOL) -> Flow:
    """Integrate ``periods`` forcing periods from state ``x0`` at tau = 0.

    Parameters
    ----------
    params : the model.
    x0 : (6,) state on the section tau = 0 (mod T).
    periods : whole forcing periods T = 2 pi / Omega to integrate.
    monodromy : also integrate Phi' = A Phi from Phi(0) = I (the 42-state
        system); ``Flow.monodromy`` is then d x(nT) / d x0.
    sensitivity : "b" or "omega": also integrate S' = A S + df/dlambda, so
        that ``Flow.sensitivity`` is the exact d x(nT) / d lambda (for omega
        including the change of the end time nT = 2 pi n / Omega).
    stats : accumulate the trajectory statistics (time in each mesh region
        from the located crossings, integrals of x5 and x5^2, extrema of x5
        and of the mesh force).
    t_eval : sorted times in [0, periods T] at which to sample the state.
    max_events : keep up to this many located crossings.
    """
    V0 = np.eye(6).ravel() if monodromy else np.empty(0)   # columns of I, contiguous
    dpar = -1
    if sensitivity is not None:
        if sensitivity not in EXACT_SENSITIVITY:
            raise GeardynError(f"sensitivity must be one of {EXACT_SENSITIVITY}, got {sensitivity!r}")
        dpar = L.SCALARS[sensitivity]
        V0 = np.concatenate([V0, np.zeros(6)])
    status, strobe, V_end, _, st, crossings, t_out, y_out, steps = _run(
        params, x0, periods, V0, stats, t_eval, max_events, tol, dpar)
    status = from_kernel(status)
    M = V_end[:36].reshape(6, 6).T.copy() if monodromy and status.success else None
    S = V_end[-6:].copy() if sensitivity is not None and status.success else None
    return Flow(status, MESSAGES[status], strobe, M, S, st, crossings,
                t_out if t_eval is not None else None,
                y_out if t_eval is not None else None, steps)


def tangent_growth(params: GearParams, x0, v0, periods: int, tol: Tolerances = DEFAULT_TOL,
                   stats: bool = False) -> tuple[Status, np.ndarray, np.ndarray, np.ndarray | None]:
    """Follow tangent vector v0 along the orbit of x0, renormalising every period.

    Returns (status, strobe points, log growth per period, statistics or
    None); the largest Lyapunov exponent of the flow is sum(growth) /
    (periods T). With ``stats`` the same pass accumulates the trajectory
    statistics, so a non-periodic window costs one integration, not two.
    """
    v = np.asarray(v0, dtype=np.float64)
    v = v / np.linalg.norm(v)
    status, strobe, _, growth, st, *_ = _run(params, x0, periods, v.copy(), stats, None, 0, tol)
    return from_kernel(status), strobe, growth, st


def regions(params: GearParams, x) -> tuple[int, int, int]:
    """Regions (b1, b2, b) of state x, as the kernel assigns them."""
    x = _as_state(x)
    out = []
    for q, b in enumerate((params.b1, params.b2, params.b)):
        if q < 2 and b == 0.0:
            out.append(1)
        else:
            out.append(int(_kernels.region_of(x[2 * q], x[2 * q + 1], b)))
    return tuple(out)


def linear_field(params: GearParams, t: float, region: tuple[int, int, int]):
    """(A, c) with x' = A x + c in the given region at time t."""
    return _kernels.linear_field(float(t), params.to_array(), np.asarray(region, dtype=np.int64))
