"""One line of a dynamic-characteristic map: the CPNF strategy and plain simulation.

A line is the mesh frequency swept at fixed backlash (or any ordered list of
parameter sets), the attractor carried from point to point.

CPNF (continuation, Poincare, Newton, Floquet) at each point, given the
neighbour's attractor:

1. periodic neighbour of period n: Newton-shoot P^n(x) = x from its section
   point (extrapolated from the two previous points when they have the same
   period), with the exact monodromy;
2. stable: accept, with its minimal period (a period-2n orbit that shrank
   onto a period-n one is a period-n orbit);
3. unstable through a PD: switch to the period-2n orbit along the critical
   eigenvector, accept when it is stable;
4. otherwise (SN, NS, Newton failure), or after non-periodic motion:
   integrate from the last state to the new attractor and identify it
   (`geardyn.analyses.attractor.find_attractor`: period detection, Newton refinement,
   and for non-periodic motion a window of statistics and the largest
   Lyapunov exponent).

`brute_line` computes the same line by plain simulation only: a transient,
then a window in which the period is read off the section points (no
Newton), with the Lyapunov exponent for the non-periodic points. Failures at
a point are recorded as a `geardyn.status.Status` code and a message, never
raised.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.analyses.attractor import (
    PERIODIC,
    UNRESOLVED,
    WINDOW_TOL,
    AttractorOptions,
    SearchOptions,
    at_minimal_period,
    classify_non_periodic,
    find_attractor,
    lyapunov_exponent,
    periodic_attractor,
    shoot_periodic,
    simulate,
    static_equilibrium,
)
from geardyn.analyses.bifurcations import critical_eigenvector
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import DEFAULT_TOL
from geardyn.numerics.metrics import label, metrics_from_stats
from geardyn.models.params import GearParams
from geardyn.numerics.shooting import ShootingOptions, shoot
from geardyn.status import Status

#: Fields of a line result, in order: name -> (dtype, value before computing).
#: Each is an array of the line's length; ``status`` is a `Status` code and
#: ``message`` says why where the status is not OK ("" where it is).
FIELDS = {
    "period": (np.int32, 0), "motion": ("<U16", ""), "impact": (np.int8, -1),
    "label": ("<U16", ""), "dc1": (np.float64, np.nan), "dc2": (np.float64, np.nan),
    "dlc": (np.float64, np.nan), "rms": (np.float64, np.nan),
    "contact_min": (np.float64, np.nan), "contact_max": (np.float64, np.nan),
    "contact_mean": (np.float64, np.nan),
    "max_multiplier": (np.float64, np.nan), "lyapunov": (np.float64, np.nan),
    "status": (np.int8, Status.PENDING.code), "message": (object, ""),
    "state": (np.float64, np.nan),
}
#: Fields with a trailing dimension (of the model's state size): name -> dimension.
#: ``state`` is the section point of a periodic attractor, the last section point
#: of a non-periodic one: enough to compute the point's attractor again.
VECTOR_FIELDS = {"state": "component"}
_NEWTON = ShootingOptions(max_iter=10)
_RETRY = 100     # periods before the attractor search shoots a failed period again
_SHORT = 200     # periods of the first search after non-periodic motion


@dataclass(frozen=True, slots=True)
class MapOptions(SearchOptions):
    """Settings of a map (counts in forcing periods).

    Parameters
    ----------
    max_period, transient, max_transient, window : int
        As in `geardyn.analyses.attractor.SearchOptions`, with a map's defaults
        (32, 20, 600, 300).
    chaos_threshold : float
        As in `geardyn.analyses.attractor.SearchOptions` (5e-3).
    brute_transient : int
        Transient periods per point of ``method="brute"``.
    census : int
        K > 0: also a census of K Sobol states per point (every attractor).
    max_attractors : int
        Attractors kept per point with a census.
    """

    transient: int = 20        # periods before the first look at the section points
    max_transient: int = 600
    window: int = 300
    brute_transient: int = 400
    census: int = 0            # K > 0: also a census of K Sobol states per point (census_line)
    max_attractors: int = 8

    def _check(self) -> None:
        self._at_least_one("brute_transient", "max_attractors")
        if self.census < 0:
            raise GeardynError(f"--census must be >= 0, got {self.census!r}")
        if self.window < 20:
            raise GeardynError(f"window must be >= 20 periods, got {self.window}")

    def attractor_options(self) -> AttractorOptions:
        """The attractor search of a map point, from these settings."""
        return AttractorOptions(max_period=self.max_period, transient=self.transient,
                                chunk=_RETRY, max_transient=self.max_transient,
                                window=self.window, chaos_threshold=self.chaos_threshold,
                                window_tol=WINDOW_TOL)

    def short_search(self) -> AttractorOptions:
        """The first search after non-periodic motion, where the state is on (or near) an attractor.

        Not shorter than 200 periods: chaotic transients of 100 periods and more precede
        stable orbits (b = 0.07, Omega = 1.435 reaches a stable P2 after a 40-period
        search saw chaos).
        """
        full = self.attractor_options()
        return dataclasses.replace(full, max_transient=min(full.max_transient,
                                                           max(_SHORT, full.transient)))


class _Line:
    """Column storage for one line."""

    def __init__(self, m: int, n: int):
        for name, (dtype, fill) in FIELDS.items():
            shape = (m, n) if name in VECTOR_FIELDS else m
            setattr(self, name, np.full(shape, fill, dtype=dtype))

    def put(self, i, att):
        m = att.metrics
        self.state[i] = att.state if att.kind == PERIODIC else att.strobe[-1]
        self.impact[i] = m.impact
        self.dc1[i], self.dc2[i], self.dlc[i], self.rms[i] = m.dc1, m.dc2, m.dlc, m.rms
        self.contact_min[i], self.contact_max[i], self.contact_mean[i] = m.contact_min, m.contact_max, m.mean
        if att.kind == PERIODIC:
            self.period[i] = att.period
            self.motion[i] = f"P{att.period}"
            if att.floquet is not None:
                self.max_multiplier[i] = att.floquet.max_modulus
        else:
            self.motion[i] = att.kind
            self.lyapunov[i] = att.lyapunov if att.lyapunov is not None else np.nan
        self.label[i] = label(m.impact, att.period if att.period is not None else "?")
        self.set_status(i, att.status, att.message)

    def set_status(self, i, status: Status, message: str):
        self.status[i] = status.code
        self.message[i] = "" if status.success else message

    def fail(self, i, status: Status, message: str):
        self.motion[i] = "unresolved"
        self.label[i] = "?/?"
        self.set_status(i, status, message)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in FIELDS}


def _extrapolate(history: list) -> np.ndarray:
    """The next section point of an evenly spaced line from the last (up to) three.

    Quadratic extrapolation leaves an error of order h^3, against h^2 for the
    secant: Newton then starts closer and needs fewer steps.
    """
    if len(history) >= 3:
        return 3 * history[-1] - 3 * history[-2] + history[-3]
    if len(history) == 2:
        return 2 * history[-1] - history[-2]
    return history[-1]


def _continue_periodic(p, x, n, options):
    """Steps 1-3 of CPNF; None when the attractor must be searched for by integration."""
    shot, _, att = shoot_periodic(p, x, n, _NEWTON)   # with steps 2's checks, one kernel call
    if not shot.success:
        return None
    if shot.floquet.stable:
        return att          # the orbit at its minimal period; None when that is no stable orbit
    if shot.floquet.kind != "PD" or 2 * n > options.max_period:
        return None
    v = critical_eigenvector(shot.monodromy, -1.0)
    scale = 1e-2 * (1.0 + float(np.max(np.abs(shot.state))))
    for sign in (1.0, -1.0):
        doubled = shoot(p, shot.state + sign * scale * v, 2 * n, options=_NEWTON)
        if doubled.success and doubled.floquet.stable:
            shot = doubled
            break
    else:
        return None
    shot = at_minimal_period(p, shot, _NEWTON)
    if not (shot.success and shot.floquet.stable):
        return None
    return periodic_attractor(p, shot)


def cpnf_line(line_params: list[GearParams], options: MapOptions = MapOptions(), x0=None) -> dict:
    """The CPNF line over ``line_params`` (in order); returns the FIELDS as arrays."""
    m = len(line_params)
    out = _Line(m, models.of(line_params[0]).dimension)
    x = static_equilibrium(line_params[0]) if x0 is None else np.asarray(x0, float)
    prev = None          # (period or None, section point) of the neighbour
    history = []         # section points of consecutive same-period neighbours, for prediction
    for i, p in enumerate(line_params):
        try:
            att = None
            if prev is not None and prev[0] is not None:
                n = prev[0]
                guess = _extrapolate(history)
                att = _continue_periodic(p, guess, n, options)
                if att is None and len(history) >= 2:
                    att = _continue_periodic(p, history[-1], n, options)
            if att is None:
                full = options.attractor_options()
                if prev is not None and prev[0] is None:
                    # after non-periodic motion a short search first; a motion that
                    # is still converging gets the full search from where it is
                    att = find_attractor(p, x, options=options.short_search())
                    if att.kind == UNRESOLVED:
                        att = find_attractor(p, att.strobe[-1], options=full)
                else:
                    att = find_attractor(p, x, options=full)
            out.put(i, att)
            x = att.state if att.kind == PERIODIC else att.strobe[-1]
            if att.kind == PERIODIC:
                same = prev is not None and prev[0] == att.period
                history = (history[-2:] if same else []) + [att.state]
                prev = (att.period, att.state)
            else:
                prev, history = (None, x), []
        except GeardynError as exc:          # a failed point is a value, the line goes on
            out.fail(i, Status.FAILED, f"failed: {exc}")
            x, prev, history = static_equilibrium(p), None, []
    return out.as_dict()


def brute_line(line_params: list[GearParams], options: MapOptions = MapOptions(), x0=None) -> dict:
    """The same line by plain simulation: transient, window, period from the section points."""
    m = len(line_params)
    out = _Line(m, models.of(line_params[0]).dimension)
    x = static_equilibrium(line_params[0]) if x0 is None else np.asarray(x0, float)
    for i, p in enumerate(line_params):
        win, n = simulate(p, x, options.brute_transient, options.window, options.max_period)
        if not win.success:
            out.fail(i, win.status, f"failed: integration: {win.message}")
            x = static_equilibrium(p)
            continue
        x = out.state[i] = win.end
        met = metrics_from_stats(p, win.stats)
        out.impact[i] = met.impact
        out.dc1[i], out.dc2[i], out.dlc[i], out.rms[i] = met.dc1, met.dc2, met.dlc, met.rms
        if n is not None:
            out.period[i], out.motion[i] = n, f"P{n}"
            out.label[i] = label(met.impact, n)
            out.set_status(i, Status.OK, "")
            continue
        try:
            lam, se = lyapunov_exponent(p, x, options.window, tol=DEFAULT_TOL)
        except GeardynError as exc:
            out.fail(i, Status.FAILED, f"failed: {exc}")
            continue
        searched = (f"no period <= {options.max_period} in the {options.window} periods after "
                    f"a transient of {options.brute_transient}")
        kind, why = classify_non_periodic(lam, se, options.chaos_threshold, searched,
                                          remedy="raise --max-period or MapOptions.brute_transient")
        out.lyapunov[i] = lam
        if kind == UNRESOLVED:
            out.fail(i, Status.UNRESOLVED, why)
        else:
            out.motion[i], out.label[i] = kind, label(met.impact, kind)
            out.set_status(i, Status.OK, why)
    return out.as_dict()
