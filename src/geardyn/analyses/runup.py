"""Run-up and run-down: the model integrated with the speed changing in time.

The speed is a ramp Omega(tau) = Omega_0 + r tau (r = dOmega/dtau, negative for a run-down);
the mesh phase is its integral, theta(tau) = Omega_0 tau + r tau^2 / 2, and the mesh
stiffness k = 1 + sum_j alpha_j cos(j theta + phi_j) follows the phase. The static
transmission error e = L sum_j fah_j cos(j theta + psi_j) is a function of the phase too, so
its second time derivative gains a part from the acceleration (docs/physical.md, section 9):

    F_e = -e'' / (L w_n^2) = sum_j fah_j [ (j Omega)^2 cos(j theta + psi_j) + j r sin(j theta + psi_j) ].

The speed is imposed (the drive and the load supply whatever torque the ramp needs); the mean
mesh force stays the static one.

**Why a plain scipy integration, not the kernel.** The compiled kernel integrates whole
forcing periods at a fixed Omega from the section tau = 0; a ramp has no period and no section.
Rather than teach the kernel a time map, this module integrates the same piecewise-linear field
with scipy's DOP853 (`solve_ivp`): inside a region of the switching surfaces the field is the
kernel's own x' = A x + c (`linear_field`, asked at the ramp's phase with the ramp's Omega in
the parameter array), plus the acceleration part of F_e on the contact rate (the error
excitation is a force on the relative coordinate only, in every model); every crossing of a
surface is a terminal event, so that each step sees one smooth field. At constant speed it
reproduces `geardyn.numerics.integrate.flow` (a test checks 1e-8), and a slow ramp is
fast enough in Python: a run-up is a single trajectory, not a map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from geardyn import models
from geardyn.analyses.attractor import find_attractor
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.numerics.integrate import flow, regions


@dataclass(frozen=True, slots=True)
class Ramp:
    """Omega(tau) = omega0 + slope tau for 0 <= tau <= duration (slope 0: constant speed)."""

    omega0: float
    slope: float
    duration: float

    def __post_init__(self):
        for name in ("omega0", "slope", "duration"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise GeardynError(f"ramp {name} must be a finite number, got {v!r}")
        if not (self.omega0 > 0 and self.duration > 0 and self.omega(self.duration) > 0):
            raise GeardynError(f"a ramp needs Omega > 0 throughout and a duration > 0, got Omega from "
                               f"{self.omega0!r} to {float(self.omega(self.duration))!r} over {self.duration!r}")

    @classmethod
    def between(cls, omega0: float, omega1: float, rate: float) -> Ramp:
        """From ``omega0`` to ``omega1`` at ``rate`` = |dOmega/dtau| > 0."""
        if not (math.isfinite(rate) and rate > 0):
            raise GeardynError(f"the ramp rate must be > 0, got {rate!r}")
        if omega0 == omega1:
            raise GeardynError(f"a ramp needs two different speeds, got Omega = {omega0!r} twice")
        return cls(omega0, math.copysign(rate, omega1 - omega0), abs(omega1 - omega0) / rate)

    @property
    def omega1(self) -> float:
        return float(self.omega(self.duration))

    def omega(self, tau):
        return self.omega0 + self.slope * np.asarray(tau)

    def phase(self, tau):
        tau = np.asarray(tau)
        return self.omega0 * tau + 0.5 * self.slope * tau ** 2


@dataclass(frozen=True, slots=True)
class RunUp:
    """Samples of a run-up: time tau, Omega, mesh phase, states (m, n) and elastic mesh force."""

    tau: np.ndarray
    omega: np.ndarray
    phase: np.ndarray
    x: np.ndarray
    force: np.ndarray
    contact: int           # the state component of the contact coordinate
    events: int            # surface crossings located


def stiffness(params, theta) -> np.ndarray:
    """k(theta) = 1 + sum_j alpha_j cos(j theta + phi_j) at mesh phases ``theta``."""
    theta = np.asarray(theta, float)
    k = np.ones_like(theta)
    for j, (a, ph) in enumerate(zip(params.alpha, params.phi), start=1):
        k += a * np.cos(j * theta + ph)
    return k


def dead_zone(x, b: float) -> np.ndarray:
    """f(x, b) of docs/model.md: x - b above b, 0 inside, x + b below -b."""
    x = np.asarray(x, float)
    return np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))


def _region(value: float, level: float, clearance: float, rising: bool) -> int:
    if clearance == 0.0:
        return 1 if rising else -1
    if level > 0:
        return 1 if rising else 0
    return 0 if rising else -1


#: Mesh cycles integrated by one call of the integrator at most: `run_up` reports its progress (and
#: a long run its time left) after each piece, not only at the contact changes.
PIECE_CYCLES = 20


def run_up(params, ramp: Ramp, x0=None, *, samples_per_cycle: int = 32, rtol: float = 1e-10,
           atol: float = 1e-12, progress=None) -> RunUp:
    """Integrate the model of ``params`` along ``ramp`` from ``x0`` (default: the attractor at
    Omega_0, at mesh phase 0) and sample it ``samples_per_cycle`` times per mesh cycle of the
    fastest speed.

    ``progress(fraction)`` is called with the fraction of the ramp's time done after each piece
    of at most `PIECE_CYCLES` mesh cycles (a run without contact changes would otherwise be one
    call of the integrator, silent to its end)."""
    if int(samples_per_cycle) != samples_per_cycle or samples_per_cycle < 4:
        raise GeardynError(f"samples_per_cycle must be a whole number >= 4, got {samples_per_cycle!r}")
    model = models.of(params)
    start = params.replace(omega=ramp.omega0)
    if x0 is None:
        att = find_attractor(start)
        x0 = att.state if att.period is not None else att.strobe[-1]
    x = np.array(x0, dtype=float)
    kernel = model.kernel()
    p = np.array(start.to_array(), dtype=float)
    slot = model.slot("omega")
    rate_row = model.surfaces[model.contact].rate
    r = ramp.slope
    fah = np.asarray(params.fah, float)
    psi = np.asarray(params.psi, float)
    j = np.arange(1, len(fah) + 1)
    active = model.active_surfaces(params)
    watched = [(q, s) for q, s in enumerate(model.surfaces) if active[q]]
    clear = {q: float(getattr(params, s.clearance)) for q, s in watched}

    def field(tau, y, reg):
        om = ramp.omega0 + r * tau
        theta = ramp.omega0 * tau + 0.5 * r * tau * tau
        p[slot] = om
        A, c = kernel.linear_field(theta / om, p, reg)
        dy = A @ y + c
        if fah.size:
            dy[rate_row] += float(np.sum(fah * j * r * np.sin(j * theta + psi)))
        return dy

    dt = 2.0 * np.pi / (max(ramp.omega0, ramp.omega1) * samples_per_cycle)
    piece = PIECE_CYCLES * 2.0 * np.pi / max(ramp.omega0, ramp.omega1)
    t_all = np.arange(0.0, ramp.duration + 0.5 * dt, dt)
    t_all = t_all[t_all <= ramp.duration]
    reg = np.array(regions(start, x), dtype=np.int64)
    skip = {}                 # level just crossed -> the direction its next crossing must have
    tau, out_t, out_x, events = 0.0, [], [], 0
    while tau < ramp.duration:
        levels, funcs = [], []
        for q, s in watched:
            for level in ((clear[q], -clear[q]) if clear[q] > 0 else (0.0,)):
                def ev(t, y, _reg, comp=s.component, level=level):
                    return y[comp] - level
                ev.terminal = True
                ev.direction = skip.get((q, level), 0)
                levels.append((q, s, level))
                funcs.append(ev)
        end = min(ramp.duration, tau + piece)
        want = t_all[(t_all >= tau) & (t_all <= end)]
        extra = want.size == 0 or want[-1] < end       # the piece's end state, not a sample
        sol = solve_ivp(field, (tau, end), x, method="DOP853", rtol=rtol, atol=atol,
                        events=funcs, t_eval=np.r_[want, end] if extra else want, args=(reg.copy(),))
        if sol.status < 0:
            raise ConvergenceError(f"run-up integration failed at tau = {tau:.6g}: {sol.message}")
        cut = -1 if extra and sol.status == 0 else None
        out_t.append(sol.t[:cut])
        out_x.append(sol.y.T[:cut])
        skip = {}
        if sol.status == 1:
            hit = [k for k, te in enumerate(sol.t_events) if te.size]
            k = min(hit, key=lambda k: sol.t_events[k][0])
            tau, x = float(sol.t_events[k][0]), sol.y_events[k][0].copy()
            q, s, level = levels[k]
            rising = field(tau, x, reg)[s.component] > 0
            reg[q] = _region(x[s.component], level, clear[q], rising)
            skip[(q, level)] = -1 if rising else 1
            events += 1
        elif end < ramp.duration:
            tau, x = end, sol.y[:, -1].copy()
        else:
            tau = ramp.duration
        if progress is not None:
            progress(min(tau / ramp.duration, 1.0))
    t = np.concatenate(out_t)
    xs = np.concatenate(out_x)
    keep = np.r_[True, np.diff(t) > 0]          # a sample at an event time appears once
    t, xs = t[keep], xs[keep]
    comp = model.contact_component
    theta = ramp.phase(t)
    force = stiffness(params, theta) * dead_zone(xs[:, comp], float(getattr(params, model.surfaces[model.contact]
                                                                            .clearance)))
    return RunUp(t, ramp.omega(t), theta, xs, force, comp, events)


def steady_order_amplitudes(line_params, states, periods, orders=(1.0,), cycles: int = 16,
                            samples_per_cycle: int = 32) -> np.ndarray:
    """Amplitude of the contact coordinate at mesh ``orders`` on the steady attractors of a sweep.

    ``states`` are the section points a sweep reached (`cpnf_line`'s ``state``), ``periods``
    their periods (0 for non-periodic motion). A periodic orbit of period n is sampled over
    lcm(n, ...) = a multiple of n cycles (at least ``cycles``), a non-periodic one over
    ``cycles``; the amplitude of order k is 2 |FFT| at k times the number of cycles.
    Returns (len(line_params), len(orders)); NaN where a state is missing.
    """
    out = np.full((len(line_params), len(orders)), np.nan)
    for i, (p, x, n) in enumerate(zip(line_params, states, periods)):
        if not np.all(np.isfinite(x)):
            continue
        m = cycles if n <= 0 else n * max(1, -(-cycles // n))
        T = 2.0 * np.pi / p.omega
        t = np.arange(m * samples_per_cycle) * (T / samples_per_cycle)
        fl = flow(p, x, m, t_eval=t)
        if not fl.success:
            continue
        y = fl.x[:, models.of(p).contact_component]
        spec = 2.0 * np.abs(np.fft.rfft(y - y.mean())) / y.size
        for k, order in enumerate(orders):
            out[i, k] = spec[int(round(order * m))]
    return out
