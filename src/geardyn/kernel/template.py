"""The generic kernel: written once, compiled once per model (`geardyn.kernel.compiled`).

This file is not imported as a module: `geardyn.kernel.compiled` executes it
in a fresh namespace that already holds the model's compiled description
(see `geardyn.models` for what a model provides):

- ``N`` state dimension, ``Q`` number of switching surfaces;
- ``SURF_COMP[q]``, ``SURF_RATE[q]``: the state component of surface q and
  the component that is its rate; ``SURF_SLOT[q]``: the slot of its
  clearance in the parameter array (the surfaces are x = +-clearance);
- or, for a model of every size (a train, `geardyn.models.train_field`),
  ``GENERIC`` true and, instead of the five above, ``sizes(p)`` = (N, Q) and
  ``surface(p, q)`` = (component, rate, clearance slot) read from the
  parameter array: one compiled kernel then serves every size;
- ``CONTACT``: the surface whose regions and force the statistics follow;
- ``OMEGA``: the slot of the forcing frequency;
- ``field(cs, sn, y, ncol, p, reg, out, row)``: out[row] = the field of the
  region ``reg`` for ``ncol`` columns of N (column 0 the state, the others
  variational), at the forcing phase (cs, sn) = (cos Omega t, sin Omega t);
- ``add_source(t, tg0, cs, sn, y, ncol, p, reg, dpar, out, row)``: adds the
  source d f / d p[dpar] of the sensitivity column (the last one of ``ncol``)
  at local time t of the period that starts at tg0 (the kernel passes ncol - 1
  for a second sensitivity column, the one before the last);
- ``contact_force(cs, sn, u, du, r, p)``: the contact force and its rate
  for the contact coordinate u (rate du) in region r.

How non-smoothness is handled: inside a region the model is linear, Y' =
A(tau, r) Y + c(tau, r), and the state column and the variational columns
(Phi' = A Phi) share one A. Each step is taken with the region in force at
its start, i.e. with that region's field extended smoothly, so the method
keeps its order. After an accepted step the dense output is searched for the
first crossing of a switching surface; the step is then taken again exactly
up to that time and the region switched. The vector field is continuous
across the surfaces, so the saltation matrix is the identity and Phi simply
carries on: the monodromy is exact, with no finite differences.

Why the code looks the way it does (measured, see README "Speed"): every
function but the entry points allocates nothing and is compiled without
reference counting (`jit_noalloc`); the fields write into a row of K rather
than into the view K[row]; no slice assignment copies an array (numba would
compile its error-message formatting into every caller); and no call passes
a literal integer (numba compiles the callee once more for each literal
value; the module constants ZERO, ONE, NONE are typed int64).
"""

# ruff: noqa: F821  (N, Q, SURF_*, GENERIC, CONTACT, OMEGA and the field functions are the model's)

import math

import numpy as np

from geardyn.kernel._cache import jit, jit_noalloc
from geardyn.kernel.dop853 import (
    A, C, GLW, GLX, MAX_FACTOR, MIN_FACTOR, NDENSE, NS, NSUB, ROOT_TOL, SAFETY, D, dense,
    error_norm, extreme, first_crossing, illinois_rate_zero, phase, region_of, shifted_phase,
)
from geardyn.kernel.layout import (
    MAX_STEPS, NOT_FINITE, OK, SH_FAILED, SH_LINE_SEARCH, SH_NOT_CONVERGED, SH_OK, SH_START,
    STEP_TOO_SMALL, ST_APART, ST_BACK, ST_DRIVE, ST_EXTREMA,
    ST_FORCE_MAX, ST_FORCE_MIN, ST_INT, ST_INT_SQ, ST_TIME, Outputs, Settings,
)

#: Newton's residual below which its next point is likely the converged one, so that the flow
#: from it takes the orbit's statistics too (`newton_shoot`, `orbit`). Where the orbit stays in
#: one region (no impact: the map is affine) one step converges from any residual; elsewhere the
#: steps shrink the residual from r to about 50 r^2 (1e-3, 5e-5, 2e-7, 2e-12 in the default map).
#: A step that then does not converge wastes its statistics (a third of a flow's cost).
STATS_BELOW = 1e-3

# Constants typed int64, not Literal[int] (see the module docstring).
ZERO = np.int64(0)   # row 0 of K, no crossings yet
ONE = np.int64(1)    # one column: the state alone
NONE = np.int64(-1)  # no surface crossed

# The sizes and the surfaces: every function that needs them takes them from
# these two, with p. For a model of one size they are its constants (LLVM
# inlines and folds them: the code is the constants' own); a generic model
# reads them from p (GENERIC, see the module docstring).
CONTACT_Q = np.int64(CONTACT)   # the contact surface as an argument (see the module docstring)
if not GENERIC:
    @jit_noalloc
    def sizes(p):
        return N, Q

    @jit_noalloc
    def surface(p, q):
        return SURF_COMP[q], SURF_RATE[q], SURF_SLOT[q]


@jit
def active_surfaces(p):
    """The clearance-activity rule: a surface with zero clearance is linear and not watched.

    The contact surface is watched even at zero clearance, so that its
    back-side region (x < 0) is still timed.
    """
    _, Q = sizes(p)
    active = np.empty(Q, dtype=np.bool_)
    for q in range(Q):
        active[q] = p[surface(p, q)[2]] > 0.0 or q == CONTACT
    return active


@jit
def regions(y, p):
    """Regions of state y; an unwatched surface stays in region +1 (its linear branch)."""
    _, Q = sizes(p)
    active = active_surfaces(p)
    reg = np.empty(Q, dtype=np.int64)
    for q in range(Q):
        c, rate, slot = surface(p, q)
        reg[q] = region_of(y[c], y[rate], p[slot]) if active[q] else 1
    return reg, active


@jit
def linear_field(t, p, reg):
    """A(t, r) and c(t, r) of the region in force, with x' = A x + c (for Python callers)."""
    N, _ = sizes(p)
    y = np.zeros(N * (N + 1))
    for j in range(N):
        y[N + (N + 1) * j] = 1.0        # columns 1..N: the identity
    out = np.empty((1, N * (N + 1)))
    cs, sn = phase(p[OMEGA] * t)
    field(cs, sn, y, N + 1, p, reg, out, ZERO)  # column 0 is the zero state: it returns c
    Amat = np.empty((N, N))
    c = np.empty(N)
    for i in range(N):
        c[i] = out[0, i]
        for j in range(N):
            Amat[i, j] = out[0, N + N * j + i]
    return Amat, c


@jit_noalloc
def add_sources(t, tg0, cs, sn, y, ncol, p, reg, dpar, dpar_before, K, row):
    """The sensitivity sources: to p[dpar] in the last column, to p[dpar_before] in the one before."""
    if dpar >= 0:
        add_source(t, tg0, cs, sn, y, ncol, p, reg, dpar, K, row)
    if dpar_before >= 0:
        add_source(t, tg0, cs, sn, y, ncol - 1, p, reg, dpar_before, K, row)


@jit_noalloc
def evaluate(t, tg0, y, ncol, p, reg, dpar, dpar_before, K, row):
    """K[row] = the field at local time t, plus the sensitivity sources (`add_sources`)."""
    cs, sn = phase(p[OMEGA] * t)
    field(cs, sn, y, ncol, p, reg, K, row)
    add_sources(t, tg0, cs, sn, y, ncol, p, reg, dpar, dpar_before, K, row)


@jit_noalloc
def step(t, tg0, y, h, ncol, p, reg, dpar, dpar_before, K, ytmp, ynew):
    """One DOP853 step of size h from (t, y) with K[0] = f(t, y); K[1..12] receive the stages.

    Stage 12 is the new state ynew (row 12 of the tableau is the weights B),
    so K[12] = f(t + h, ynew). The forcing phase of a stage comes from the
    step's by angle addition (`shifted_phase`), one sine and cosine per step
    instead of one per stage.
    """
    N, _ = sizes(p)
    n = N * ncol
    c0, s0 = phase(p[OMEGA] * t)
    th = p[OMEGA] * h
    for s in range(1, NS + 1):
        yy = ytmp if s < NS else ynew
        ha = h * A[s, 0]                # the copy of y fused with the first term
        for i in range(n):
            yy[i] = y[i] + ha * K[0, i]
        for q in range(1, s):
            a = A[s, q]
            if a != 0.0:
                ha = h * a
                for i in range(n):
                    yy[i] += ha * K[q, i]
        cs, sn = shifted_phase(c0, s0, C[s] * th)
        field(cs, sn, yy, ncol, p, reg, K, s)
        add_sources(t + C[s] * h, tg0, cs, sn, yy, ncol, p, reg, dpar, dpar_before, K, s)


@jit_noalloc
def dense_coefficients(t, y, ynew, h, p, reg, K, ytmp, F):
    """Interpolant of the state column (first N components) over the last step."""
    N, _ = sizes(p)
    c0, s0 = phase(p[OMEGA] * t)
    th = p[OMEGA] * h
    for s in range(NS + 1, NS + 4):
        for i in range(N):
            acc = 0.0
            for q in range(s):
                acc += A[s, q] * K[q, i]
            ytmp[i] = y[i] + h * acc
        cs, sn = shifted_phase(c0, s0, C[s] * th)
        field(cs, sn, ytmp, ONE, p, reg, K, s)
    for i in range(N):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[NS, i] + K[0, i])
        for m in range(4):
            acc = 0.0
            for q in range(NS + 4):
                acc += D[m, q] * K[q, i]
            F[3 + m, i] = h * acc


@jit_noalloc
def may_cross(K, y, ynew, h, p, reg, active, rtol, atol):
    """False when no watched switching surface can be reached within the step.

    Most steps are far from every surface, and the search (three more field
    evaluations for the dense output, then sampling it) is skipped for them.
    The stages sample the coordinate's rate v and its derivative a. Where v
    keeps one sign, with the smallest sample well above what a can take off
    it away from the samples (the stages are at most 0.27 h apart, so every
    time of the step is within 0.134 h of one), the coordinate moves
    monotonically between its values at the two ends; else it can go beyond
    them by at most max|a| tau^2 / 2 with tau <= h / 2 from the nearer end,
    h^2 max|a| / 8, taken twice. The interval, widened by a thousand local
    error tolerances (the interpolant is searched, not the solution), must
    reach a surface of a region change for the search to run.
    """
    _, Q = sizes(p)
    for q in range(Q):
        if not active[q]:
            continue
        c, rate, slot = surface(p, q)
        vmin = math.inf
        amax = 0.0
        sign = K[0, c] > 0.0
        monotone = True
        for s in range(NS + 1):
            v = K[s, c]
            monotone = monotone and (v > 0.0) == sign and v != 0.0
            vmin = min(vmin, abs(v))
            amax = max(amax, abs(K[s, rate]))
        hh = abs(h)
        beyond = 0.0 if monotone and vmin >= 0.25 * hh * amax else 0.25 * hh * hh * amax
        lo = min(y[c], ynew[c])
        hi = max(y[c], ynew[c])
        slack = beyond + 1e3 * (atol + rtol * max(abs(lo), abs(hi)))
        b = p[slot]
        r = reg[q]
        if r == 1 and lo - slack <= b:
            return True
        if r == -1 and hi + slack >= -b:
            return True
        if r == 0 and (hi + slack >= b or lo - slack <= -b):
            return True
    return False


@jit_noalloc
def find_event(F, y, h, p, reg, active):
    """First crossing in the step: (fraction, surface index, new region); q = -1 if none."""
    best = 2.0
    best_q = -1
    best_to = 0
    _, Q = sizes(p)
    for q in range(Q):
        if not active[q]:
            continue
        c, rate, slot = surface(p, q)
        b = p[slot]
        r = reg[q]
        if r == 1:
            x = first_crossing(F, y, c, rate, b, -1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, (0 if b > 0.0 else -1)
        elif r == -1:
            x = first_crossing(F, y, c, rate, -b, 1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, (0 if b > 0.0 else 1)
        else:
            x = first_crossing(F, y, c, rate, b, 1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, 1
            x = first_crossing(F, y, c, rate, -b, -1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, -1
    return best, best_q, best_to


@jit_noalloc
def force_at(F, y, x, c0, s0, th, p, r):
    """Contact force and its time rate at fraction x of the step (phase c0, s0 at its start)."""
    c, rate, slot = surface(p, CONTACT_Q)
    u = dense(F, y, c, x) - r * p[slot]
    cs, sn = shifted_phase(c0, s0, x * th)
    return contact_force(cs, sn, u, dense(F, y, rate, x), r, p)


@jit_noalloc
def extreme_force(stats, force):
    a = abs(force)
    if a > stats[ST_FORCE_MAX]:
        stats[ST_FORCE_MAX] = a
    if a < stats[ST_FORCE_MIN]:
        stats[ST_FORCE_MIN] = a


@jit_noalloc
def force_extremum(F, y, lo, hi, dlo, c0, s0, th, p, r, tol):
    """Bisection for the zero of the force rate between lo and hi."""
    up = dlo > 0.0
    for _ in range(100):
        if hi - lo <= tol:
            break
        m = 0.5 * (lo + hi)
        if (force_at(F, y, m, c0, s0, th, p, r)[1] > 0.0) == up:
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi)


@jit_noalloc
def watched_component(p, watch):
    """The state component whose extremum is stats[watch]; NONE when watch is no extremum."""
    _, Q = sizes(p)
    if watch < ST_EXTREMA or watch >= ST_EXTREMA + 2 * Q:
        return NONE
    return surface(p, (watch - ST_EXTREMA) // 2)[0]


@jit_noalloc
def watched_row(Y, c, N, ncol, row):
    """row[j] = component c of variational column j of Y."""
    for j in range(ncol - 1):
        row[j] = Y[N + N * j + c]


@jit_noalloc
def accumulate(stats, F, y, xe, t0, h, p, reg, watch):
    """Add the part [0, xe] of the step to the trajectory statistics.

    Returns the fraction of the step at which the extremum in stats[watch] last
    moved within it (-1.0 when it did not, or watch < 0).
    """
    dt = xe * h
    r = reg[CONTACT]
    stats[ST_TIME] += dt
    if r == -1:
        stats[ST_BACK] += dt
    elif r == 0:
        stats[ST_APART] += dt
    else:
        stats[ST_DRIVE] += dt
    s1 = 0.0
    s2 = 0.0
    contact = surface(p, CONTACT_Q)[0]
    for i in range(GLX.size):
        u = dense(F, y, contact, xe * GLX[i])
        s1 += GLW[i] * u
        s2 += GLW[i] * u * u
    stats[ST_INT] += dt * s1
    stats[ST_INT_SQ] += dt * s2
    # Extrema of every switching coordinate (where its rate changes sign)
    # and of the contact force (where its rate changes sign), located on the
    # interpolant.
    tol = ROOT_TOL / abs(h)
    _, Q = sizes(p)
    moved = -1.0
    for q in range(Q):
        c, rate, _ = surface(p, q)
        slot = ST_EXTREMA + 2 * q
        watched = watch == slot or watch == slot + 1
        last = stats[watch] if watched else 0.0
        x_prev = 0.0
        v_prev = dense(F, y, rate, 0.0)
        extreme(stats, slot, dense(F, y, c, 0.0))
        if watched and stats[watch] != last:
            moved, last = 0.0, stats[watch]
        for k in range(1, NSUB + 1):
            x = xe if k == NSUB else xe * k / NSUB     # the last sample is xe itself (xw == xe)
            v = dense(F, y, rate, x)
            if (v_prev > 0.0) != (v > 0.0):
                sg = 1.0 if v_prev > 0.0 else -1.0
                xm = illinois_rate_zero(F, y, rate, sg, x_prev, x, sg * v_prev, sg * v, tol)
                extreme(stats, slot, dense(F, y, c, xm))
                if watched and stats[watch] != last:
                    moved, last = xm, stats[watch]
            extreme(stats, slot, dense(F, y, c, x))
            if watched and stats[watch] != last:
                moved, last = x, stats[watch]
            x_prev, v_prev = x, v
    if r != 0:
        c0, s0 = phase(p[OMEGA] * t0)
        th = p[OMEGA] * h
        x_prev = 0.0
        fr, dfr_prev = force_at(F, y, 0.0, c0, s0, th, p, r)
        extreme_force(stats, fr)
        for k in range(1, NSUB + 1):
            x = xe * k / NSUB
            fr, dfr = force_at(F, y, x, c0, s0, th, p, r)
            extreme_force(stats, fr)
            if (dfr_prev > 0.0) != (dfr > 0.0):
                xm = force_extremum(F, y, x_prev, x, dfr_prev, c0, s0, th, p, r, tol)
                extreme_force(stats, force_at(F, y, xm, c0, s0, th, p, r)[0])
            x_prev, dfr_prev = x, dfr
    return moved


@jit_noalloc
def advance(t, tg0, T, h_prop, Y, ncol, p, reg, opts, K, ytmp, ynew):
    """Try steps from t until one is accepted; (status, h, err, clipped, rejected).

    The step is clipped to end exactly on the section t = T.
    """
    h = min(h_prop, opts.h_max)
    clipped = False
    if t + h >= T * (1.0 - 1e-14):
        h = T - t
        clipped = True
    rejected = False
    N, _ = sizes(p)
    nerr = Y.size if opts.err_all else N
    while True:
        if h < 1e-14 * T:
            return STEP_TOO_SMALL, h, 0.0, clipped, rejected
        step(t, tg0, Y, h, ncol, p, reg, opts.dpar, opts.dpar_before, K, ytmp, ynew)
        err = error_norm(K, h, Y, ynew, nerr, opts.rtol, opts.atol)
        if not math.isfinite(err):
            return NOT_FINITE, h, err, clipped, rejected
        if err <= 1.0:
            return OK, h, err, clipped, rejected
        h *= max(MIN_FACTOR, SAFETY * err ** (-1.0 / 8.0))
        clipped = False
        rejected = True


@jit_noalloc
def copy(dst, src):
    """The first components of src into dst, as many as the shorter holds.

    A loop, not numba's slice assignment (see the module docstring).
    """
    for i in range(min(dst.size, src.size)):
        dst[i] = src[i]


@jit_noalloc
def switch(t, tg0, T, hs, q, r_to, nev, Y, ncol, p, reg, dpar, dpar_before, K, ytmp, ynew, out):
    """Take the step again exactly up to the crossing (hs), record it, switch the region.

    Returns the new time and whether the re-take moved the state.
    """
    moved = hs > 1e-15 * T
    if moved:
        step(t, tg0, Y, hs, ncol, p, reg, dpar, dpar_before, K, ytmp, ynew)
        copy(Y, ynew)
        t += hs
    if nev < out.ev_t.size:
        out.ev_t[nev] = tg0 + t
        out.ev_info[nev, 0] = q
        out.ev_info[nev, 1] = reg[q]
        out.ev_info[nev, 2] = r_to
        copy(out.ev_x[nev], Y)
    reg[q] = r_to
    evaluate(t, tg0, Y, ncol, p, reg, dpar, dpar_before, K, ZERO)
    return t, moved


@jit_noalloc
def close_period(iper, Y, ncol, p, reg, opts, K, out):
    """Record the section point; renormalise a single tangent vector (Lyapunov) and log its growth."""
    N, _ = sizes(p)
    copy(out.strobe[iper + 1], Y)
    if ncol == 2 and opts.dpar < 0:
        nv = 0.0
        for i in range(N, 2 * N):
            nv += Y[i] * Y[i]
        nv = math.sqrt(nv)
        out.growth[iper] = math.log(nv)
        for i in range(N, 2 * N):
            Y[i] /= nv
        evaluate(0.0, 0.0, Y, ncol, p, reg, opts.dpar, opts.dpar_before, K, ZERO)


@jit
def integrate(y0, V0, p, nper, settings, t_out, strobe, V_end, growth, stats, y_out, ev_t, ev_info,
              ev_x, stat_row):
    """Integrate nper forcing periods from the stroboscopic section tau = 0.

    Parameters
    ----------
    y0 : (N,) initial state.
    V0 : (N*m,) initial variational columns, column j at V0[N j: N j + N]; m
        = 0 for the state alone, N for the monodromy (V0 = I), 1 for one
        tangent vector renormalised every period (growth[k] receives the
        log of its growth over period k).
    p : the model's flat parameter array.
    nper : number of periods.
    settings : the fields of `geardyn.kernel.layout.Settings` in order, as
        float64 (numba's dispatcher types plain arrays fastest). With dpar >=
        0 the last column is the sensitivity to p[dpar], and V_end's last column is
        d strobe[-1] / d p[dpar] (for the frequency including the change of
        the end time nper T); with dpar_before >= 0 too, the column before
        the last is the sensitivity to p[dpar_before]. err_all: control the error of the variational
        columns too.
    t_out : sorted times (from tau = 0) at which the state is written to y_out.
    strobe ... stat_row : the arrays of `geardyn.kernel.layout.Outputs`; ev_*
        receive the first ev_t.size crossings: time, (surface index, region
        before, region after), state. With watch >= 0 (statistics and
        variational columns wanted), stat_row[j] receives the derivative of
        the extremum stats[watch] along variational column j: the row of the
        extremal coordinate in the columns at the time the extremum is taken
        (where its rate vanishes, so the time's own change does not count), by
        a step from the step's start to that time; at the end of the flow the
        columns as V_end gives them.

    Returns
    -------
    status, accepted steps, crossings (all of them, also beyond ev_t.size).
    strobe[k] is the state after k periods; V_end the final columns.
    """
    opts = Settings(settings[0], settings[1], settings[2], int(settings[3]), settings[4] != 0.0,
                    settings[5] != 0.0, int(settings[6]), int(settings[7]), int(settings[8]))
    out = Outputs(strobe, V_end, growth, stats, y_out, ev_t, ev_info, ev_x, stat_row)
    N, _ = sizes(p)
    ncol = 1 + V0.size // N
    n = N * ncol
    T = 2.0 * math.pi / p[OMEGA]
    dpar, dpar_before = opts.dpar, opts.dpar_before
    Y = np.empty(n)
    copy(Y, y0)
    for i in range(N, n):
        Y[i] = V0[i - N]
    reg, active = regions(y0, p)
    K = np.empty((NS + 4, n))      # K[0] = f(t, Y) between steps; then the stages
    ytmp = np.empty(n)
    ynew = np.empty(n)
    Fd = np.empty((NDENSE, N))
    # a row needs variational columns that are derivatives (not the tangent vector renormalised
    # every period) and somewhere to go
    tangent = ncol == 2 and dpar < 0
    watch = opts.watch if opts.want_stats and ncol > 1 and not tangent and stat_row.size >= ncol - 1 else -1
    wc = watched_component(p, watch)
    watch = watch if wc >= 0 else -1
    # the step to the extremum's time, in arrays of its own (K, ytmp, ynew hold the step's)
    Kw = np.empty((NS + 4, n if watch >= 0 else 0))
    yw = np.empty(n if watch >= 0 else 0)
    ywnew = np.empty(n if watch >= 0 else 0)
    row_last = False               # the row is the flow's end (V_end's, with its end-time term)
    xw = -1.0
    evaluate(0.0, 0.0, Y, ncol, p, reg, dpar, dpar_before, K, ZERO)
    copy(out.strobe[0], Y)
    h_prop = T / 64.0
    steps = 0
    nev = ZERO
    io = 0
    zero_switches = 0
    while io < t_out.size and t_out[io] < 0.0:
        io += 1
    for iper in range(nper):
        t = 0.0
        tg0 = iper * T
        while t < T:
            status, h, err, clipped, rejected = advance(t, tg0, T, h_prop, Y, ncol, p, reg, opts,
                                                        K, ytmp, ynew)
            if status != OK:
                return status, steps, nev
            steps += 1
            if steps > opts.max_steps:
                return MAX_STEPS, steps, nev
            factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** (-1.0 / 8.0))
            if rejected:
                factor = min(1.0, factor)
            h_next = h * factor
            search = zero_switches < 4 and may_cross(K, Y, ynew, h, p, reg, active, opts.rtol,
                                                     opts.atol)
            sample = io < t_out.size and t_out[io] <= tg0 + t + h
            if search or opts.want_stats or sample:
                dense_coefficients(t, Y, ynew, h, p, reg, K, ytmp, Fd)
            if search:
                xe, q, r_to = find_event(Fd, Y, h, p, reg, active)
            else:
                xe, q, r_to = 2.0, NONE, NONE
            if q < 0:
                xe = 1.0
            if opts.want_stats:
                xw = accumulate(out.stats, Fd, Y, xe, t, h, p, reg, watch)
                if xw == 0.0:
                    watched_row(Y, wc, N, ncol, out.stat_row)
                elif 0.0 < xw < xe:             # (at xe: from the state after the step, below)
                    for i in range(n):
                        Kw[0, i] = K[0, i]
                    step(t, tg0, Y, xw * h, ncol, p, reg, dpar, dpar_before, Kw, yw, ywnew)
                    watched_row(ywnew, wc, N, ncol, out.stat_row)
            while io < t_out.size and t_out[io] <= tg0 + t + xe * h:
                x = (t_out[io] - tg0 - t) / h
                for i in range(N):
                    out.y_out[io, i] = dense(Fd, Y, i, max(x, 0.0))
                io += 1
            if q < 0:
                t = T if clipped else t + h
                for i in range(n):
                    Y[i] = ynew[i]
                    K[0, i] = K[NS, i]
                h_prop = h_prop if clipped else h_next
                zero_switches = 0
            else:
                t, moved = switch(t, tg0, T, xe * h, q, r_to, nev, Y, ncol, p, reg, dpar,
                                  dpar_before, K, ytmp, ynew, out)
                zero_switches = 0 if moved else zero_switches + 1
                nev += 1
                h_prop = h_next
            if xw >= 0.0:               # the watched extremum moved in this step
                at_end = xw == xe and xw > 0.0
                if at_end:
                    watched_row(Y, wc, N, ncol, out.stat_row)
                row_last = at_end and iper == nper - 1 and t >= T
            for i in range(N):
                if not math.isfinite(Y[i]):
                    return NOT_FINITE, steps, nev
        close_period(iper, Y, ncol, p, reg, opts, K, out)
    while io < t_out.size and t_out[io] <= nper * T * (1.0 + 1e-12):
        copy(out.y_out[io], Y)       # an output time at the very end, lost to rounding
        io += 1
    for i in range(N, n):
        out.V_end[i - N] = Y[i]
    if dpar == OMEGA or dpar_before == OMEGA:
        # P^n is taken at tau = n T(Omega): add x'(nT) dT_n/dOmega to the frequency's column
        o = N * (ncol - 2) if dpar == OMEGA else N * (ncol - 3)
        cs, sn = phase(p[OMEGA] * T)
        field(cs, sn, Y, ONE, p, reg, K, NS + 1)
        for i in range(N):
            out.V_end[o + i] -= K[NS + 1, i] * nper * T / p[OMEGA]
    if row_last:
        for j in range(ncol - 1):
            out.stat_row[j] = out.V_end[N * j + wc]
    return OK, steps, nev


@jit
def residual(x, V0, p, nper, settings, strobe, V_end, F, stats):
    """F = P^n(x) - x, the monodromy's columns in V_end; (flow status, max |F|).

    max |F| is inf when the flow failed or F is not finite (no step can be
    taken from there). ``stats`` receives the flow's statistics when ``settings``
    asks for them (else pass an empty array).
    """
    N, _ = sizes(p)
    empty = np.empty(0)
    status, _, _ = integrate(x, V0, p, nper, settings, empty, strobe, V_end, empty, stats,
                             np.empty((0, N)), empty, np.empty((0, 3), dtype=np.int64),
                             np.empty((0, N)), empty)
    if status != OK:
        return status, math.inf
    size = 0.0
    for i in range(N):
        F[i] = strobe[nper, i] - x[i]
        if not math.isfinite(F[i]):
            return status, math.inf
        size = max(size, abs(F[i]))
    return status, size


@jit
def shoot(x0, p, nper, settings, tol, max_iter, backtracks, x_out, M_out, strobe_out):
    """Newton's method for P^n(x) = x from x0, in one call: `geardyn.numerics.shooting.shoot`.

    The iteration of `geardyn.numerics.newton` with shooting's settings,
    step for step: G(x) = P^n(x) - x with DG = M - I (M the exact
    monodromy), least-squares steps (LAPACK's gelsd with NumPy's default
    rcond, as ``np.linalg.lstsq(J, -G, rcond=None)``), and a line search
    that halves a step up to ``backtracks`` times until max |G| falls below
    max(max |G|, 10 tol). Converged when max |G| <= tol.

    Writes the last accepted point into x_out, its monodromy (row-major)
    into M_out and its nper + 1 section points into strobe_out; returns
    (outcome SH_*, the flow's status at the guess, Newton steps, max |G|).
    """
    outcome, status, steps, size, _ = newton_shoot(x0, p, nper, settings, tol, max_iter, backtracks,
                                                   x_out, M_out, strobe_out, settings, -1.0,
                                                   np.empty(0))
    return outcome, status, steps, size


@jit_noalloc
def stats_reset(stats):
    """The statistics before the first step (`geardyn.numerics.integrate._stats_start`)."""
    for i in range(stats.size):
        stats[i] = 0.0
    stats[ST_FORCE_MIN] = math.inf
    for i in range(ST_EXTREMA, stats.size - 1, 2):
        stats[i] = math.inf
        stats[i + 1] = -math.inf


@jit
def newton_shoot(x0, p, nper, settings, tol, max_iter, backtracks, x_out, M_out, strobe_out,
                 stats_settings, stats_below, stats_out):
    """`shoot`, whose trial points also take the statistics (``stats_settings``) where the
    residual before the step is below ``stats_below``: there Newton's next point is as good
    as converged, and its flow is the orbit's. Returns `shoot`'s four and whether the last
    accepted point's flow took them (then in stats_out); the iteration is `shoot`'s: the
    statistics do not steer the steps.
    """
    N, _ = sizes(p)
    V0 = np.zeros(N * N)
    for j in range(N):
        V0[N * j + j] = 1.0
    x = x0.copy()
    xt = np.empty(N)
    strobe = np.empty((nper + 1, N))
    st = np.empty((nper + 1, N))
    V = np.empty(N * N)
    Vt = np.empty(N * N)
    F = np.empty(N)
    Ft = np.empty(N)
    J = np.empty((N, N))
    rhs = np.empty(N)
    sa = np.empty(stats_out.size)
    sb = np.empty(stats_out.size)
    empty = np.empty(0)
    have = False
    rcond = np.finfo(np.float64).eps * N
    status, size = residual(x, V0, p, nper, settings, strobe, V, F, empty)
    if not size < math.inf:
        copy(x_out, x)
        return SH_START, status, 0, size, False
    outcome = SH_NOT_CONVERGED
    steps = 0
    for k in range(max_iter + 1):
        steps = k
        if size <= tol:
            outcome = SH_OK
            break
        if k == max_iter:
            break
        for i in range(N):
            rhs[i] = -F[i]
            for j in range(N):
                J[i, j] = V[N * j + i] - (1.0 if i == j else 0.0)
        dx = np.linalg.lstsq(J, rhs, rcond=rcond)[0]
        finite = True
        for i in range(N):
            finite = finite and not math.isnan(dx[i])
        if not finite:
            outcome = SH_FAILED
            break
        bound = max(size, 10.0 * tol)
        with_stats = size < stats_below
        lam = 1.0
        accepted = False
        for _ in range(backtracks + 1):
            for i in range(N):
                xt[i] = x[i] + lam * dx[i]
            if with_stats:
                stats_reset(sb)
                _, size_t = residual(xt, V0, p, nper, stats_settings, st, Vt, Ft, sb)
            else:
                _, size_t = residual(xt, V0, p, nper, settings, st, Vt, Ft, empty)
            if size_t < bound:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            outcome = SH_LINE_SEARCH
            break
        x, xt = xt, x
        strobe, st = st, strobe
        V, Vt = Vt, V
        F, Ft = Ft, F
        if with_stats:
            sa, sb = sb, sa
        have = with_stats
        size = size_t
    copy(x_out, x)
    for i in range(N):
        for j in range(N):
            M_out[i, j] = V[N * j + i]
    for k in range(nper + 1):
        copy(strobe_out[k], strobe[k])
    if have:
        copy(stats_out, sa)
    return outcome, OK, steps, size, have


@jit
def orbit(x0, p, nper, settings, tol, max_iter, backtracks, stats_settings, period_tol, x_out, M_out,
          strobe_out, xd_out, Md_out, orbit_out, stats_out):
    """A periodic point of a map in one call: Newton, the minimal period, the orbit's statistics.

    `shoot` for period nper from x0 (x_out, M_out, strobe_out as there); when it
    converges, the least d dividing nper with max |x_d - x_0| <= period_tol
    (`geardyn.analyses.attractor.minimal_period`), `shoot` again at period d from
    the orbit found when d < nper (into xd_out, Md_out); when that converges too,
    the orbit's d + 1 section points into orbit_out and its statistics
    (``stats_settings``) into stats_out. The statistics come from the flow of
    Newton's last step (`newton_shoot`, STATS_BELOW), or, when that step did not
    take them, from a flow of d periods from the orbit's point
    (`geardyn.analyses.attractor.periodic_attractor`'s).

    Returns (outcome, flow status, steps, residual) of the first shot, d (0 when
    it did not converge), the same four of the second (d < nper), and the status
    of the statistics flow (-1 when not run).
    """
    N, _ = sizes(p)
    outcome, status, steps, res, have = newton_shoot(x0, p, nper, settings, tol, max_iter, backtracks,
                                                     x_out, M_out, strobe_out, stats_settings,
                                                     STATS_BELOW, stats_out)
    if outcome != SH_OK:
        return outcome, status, steps, res, 0, SH_START, OK, 0, math.inf, -1
    d = nper
    for k in range(1, nper):
        if nper % k == 0:
            same = True
            for c in range(N):
                if not abs(strobe_out[k, c] - strobe_out[0, c]) <= period_tol:
                    same = False
                    break
            if same:
                d = k
                break
    outcome_d, status_d, steps_d, res_d = SH_OK, OK, 0, res
    start = x_out
    points = strobe_out
    if d < nper:
        points = np.empty((d + 1, N))
        outcome_d, status_d, steps_d, res_d, have = newton_shoot(
            x_out, p, d, settings, tol, max_iter, backtracks, xd_out, Md_out, points, stats_settings,
            STATS_BELOW, stats_out)
        if outcome_d != SH_OK:
            return outcome, status, steps, res, d, outcome_d, status_d, steps_d, res_d, -1
        start = xd_out
    status_s = OK
    if not have:
        empty = np.empty(0)
        no_y = np.empty((0, N))
        points = np.empty((d + 1, N))
        stats_reset(stats_out)
        status_s, _, _ = integrate(start, empty, p, d, stats_settings, empty, points, empty, empty,
                                   stats_out, no_y, empty, np.empty((0, 3), dtype=np.int64), no_y,
                                   empty)
    for k in range(d + 1):
        copy(orbit_out[k], points[k])
    return outcome, status, steps, res, d, outcome_d, status_d, steps_d, res_d, status_s


@jit_noalloc
def recurrence(tail, m, max_period, tol):
    """Smallest n <= max_period with |x_{k+n} - x_k| <= tol (every component) over the last
    2 max_period + 1 of the m first points of ``tail``, else 0:
    `geardyn.analyses.attractor.detect_period`, test for test.

    The last point is tested against each earlier one first (the cheap test that rules out
    most n), then every pair n apart.
    """
    N = tail.shape[1]
    lo = m - min(m, 2 * max_period + 1)
    last = m - 1
    for n in range(1, min(max_period, m - 1 - lo) + 1):
        near = True
        for c in range(N):
            if not abs(tail[last - n, c] - tail[last, c]) <= tol:
                near = False
                break
        if not near:
            continue
        for k in range(lo + n, m):
            for c in range(N):
                if not abs(tail[k, c] - tail[k - n, c]) <= tol:
                    near = False
                    break
            if not near:
                break
        if near:
            return n
    return 0


@jit
def search(x0, p, settings, transient, look, max_transient, max_period, candidate_tol, chunk,
           tried, resume, tail, info):
    """The search of `geardyn.analyses.attractor.find_attractor` up to its next shot, in one call.

    From x0 (``resume`` false: ``transient`` periods first) the trajectory is
    integrated ``look`` periods at a time (each a flow of its own from the last
    section point, as the Python loop did), up to ``max_transient`` periods in
    all, and after each piece the last 2 max_period + 1 section points are
    tested for a period (`recurrence`, tolerance ``candidate_tol`` (1 + max |x|)
    of the last point). A period n found whose last shot failed less than
    ``chunk`` periods ago (tried[n]) is passed over. ``tail`` keeps the last
    section points (info[0] of them) and info[1] the periods done, between
    calls: ``resume`` continues after a shot that failed.

    Returns (the period to shoot, or 0 when none was found within
    ``max_transient`` periods, the flow's status); a failed flow stops it.
    """
    N = x0.size
    size = tail.shape[0]
    empty = np.empty(0)
    no_y = np.empty((0, N))
    no_info = np.empty((0, 3), dtype=np.int64)
    if not resume:
        strobe = np.empty((transient + 1, N))
        status, _, _ = integrate(x0, empty, p, transient, settings, empty, strobe, empty, empty,
                                 empty, no_y, empty, no_info, no_y, empty)
        if status != OK:
            return 0, status
        m = min(transient + 1, size)
        for k in range(m):
            copy(tail[k], strobe[transient + 1 - m + k])
        info[0] = m
        info[1] = transient
    m = info[0]
    done = info[1]
    while True:
        if not resume:
            scale = 0.0
            for c in range(N):
                scale = max(scale, abs(tail[m - 1, c]))
            n = recurrence(tail, m, max_period, candidate_tol * (1.0 + scale))
            if n > 0 and done - tried[n] >= chunk:
                return n, OK
        resume = False
        if done >= max_transient:
            return 0, OK
        step = min(look, max_transient - done)
        strobe = np.empty((step + 1, N))
        status, _, _ = integrate(tail[m - 1].copy(), empty, p, step, settings, empty, strobe,
                                 empty, empty, empty, no_y, empty, no_info, no_y, empty)
        if status != OK:
            return 0, status
        keep = min(m, size - step) if step < size else 0
        for k in range(keep):           # the last points of the tail, then the new ones
            copy(tail[k], tail[m - keep + k])
        new = min(step, size)
        for k in range(new):
            copy(tail[keep + k], strobe[step + 1 - new + k])
        m = keep + new
        done += step
        info[0] = m
        info[1] = done


#: Distance to an orbit's point, over its capture radius, below which a section point counts as
#: contracted (`settle`): well inside where a start was seen to leave a shadowed orbit (0.1).
FLOOR = 1e-2


@jit
def settle(y0, p, settings, probe, periods, confirm, cloud_confirm, points, starts, radius, ordered,
           y_out):
    """Integrate from y0 in chunks of ``probe`` periods until captured, up to ``periods`` in all.

    The proximity phase of a census (`geardyn.analyses.census.settle`), in one
    call. The trajectory is integrated a chunk at a time (each chunk from its
    start, as a flow of that many periods is), and every section point is
    tested as it comes: it is near known attractor i when it lies within
    radius[i] (max norm) of a section point of attractor i,
    points[starts[i]:starts[i + 1]]. The trajectory is captured by a cloud
    (ordered[i] == 0: a non-periodic motion) when at a chunk's end its last
    ``cloud_confirm`` section points are near it, every one: a start on an orbit that lies
    partly in a cloud is not taken for the cloud as long as ``cloud_confirm``
    exceeds the orbit's period (at b = 0.3, Omega = 1.375 three of the six
    points of a stable P6 lie in the chaotic cloud, and a start on the P6 was
    counted for the cloud when the chunk ended on those three). For an orbit of n points (ordered[i] != 0:
    its points in time order) a point after a near one must be near the
    orbit's next point, and the last n points of the run must each be no
    farther from their orbit point than the trajectory was n periods before
    (contraction over a whole period of the orbit; so the run is 2n points
    at least), or within FLOOR times the radius of it (a trajectory that has
    converged onto the orbit to the integration's accuracy no longer
    contracts from one period to the next): a trajectory that passes close to a stable orbit and leaves
    it (at b = 0.3, Omega = 1.45 one on its way to a P4 follows a coexisting
    P12 within half the radius for 12 periods and more) is not taken for it;
    an orbit captures at the first point that completes such a run, and the
    rest of the chunk is not looked at. Returns (attractor index or -1, flow
    status, periods integrated); the state reached (the chunk's end) is
    written into y_out.
    """
    N, _ = sizes(p)
    empty = np.empty(0)
    y = y0.copy()
    done = 0
    nknown = radius.size
    run = np.zeros(nknown, dtype=np.int64)     # consecutive near section points so far
    at = np.zeros(nknown, dtype=np.int64)      # of an orbit: the point the last near one was near
    last = np.full(points.shape[0], math.inf)  # of an orbit: the distance to each of its points
    shrink = np.zeros(nknown, dtype=np.int64)  # of an orbit: consecutive points closer than n before
    strobe = np.empty((probe + 1, N))
    while done < periods and nknown > 0:
        step = min(probe, periods - done)
        status, _, _ = integrate(y, empty, p, step, settings, empty, strobe, empty, empty, empty,
                                 np.empty((0, N)), empty, np.empty((0, 3), dtype=np.int64),
                                 np.empty((0, N)), empty)
        if status != OK:
            copy(y_out, y)
            return -1, status, done
        copy(y, strobe[step])
        done += step
        for k in range(1, step + 1):
            for i in range(nknown):
                lo, hi = starts[i], starts[i + 1]
                if ordered[i] != 0 and run[i] > 0:
                    nxt = at[i] + 1 if at[i] + 1 < hi else lo
                    d = 0.0
                    for c in range(N):
                        d = max(d, abs(strobe[k, c] - points[nxt, c]))
                    if d <= radius[i]:
                        run[i] += 1
                        at[i] = nxt
                        closer = d <= last[nxt] or d <= FLOOR * radius[i]
                        shrink[i] = shrink[i] + 1 if closer else 0
                        last[nxt] = d
                        if run[i] >= confirm and shrink[i] >= 2 * (hi - lo):
                            copy(y_out, y)
                            return i, OK, done
                        continue
                near = math.inf       # distance of section point k to attractor i's points
                best = lo
                for m in range(lo, hi):
                    d = 0.0
                    for c in range(N):
                        d = max(d, abs(strobe[k, c] - points[m, c]))
                    if d < near:
                        near = d
                        best = m
                    if near <= radius[i] and ordered[i] == 0:
                        break
                if near <= radius[i]:
                    run[i] = 1 if ordered[i] != 0 else run[i] + 1
                    at[i] = best
                    last[best] = near
                    shrink[i] = 0
                else:
                    run[i] = 0
                if run[i] >= cloud_confirm and ordered[i] == 0 and k == step:
                    copy(y_out, y)
                    return i, OK, done
    copy(y_out, y)
    return -1, OK, done


@jit
def settle_starts(Y0, first, p, settings, probe, periods, confirm, cloud_confirm, points, starts,
                  radius, ordered, hits, used, y_out):
    """`settle` for the starts Y0[first], Y0[first + 1], ... in turn, until one is not captured.

    hits[s] receives the attractor of each start settled, used[s] the periods
    it was integrated. Returns (the index
    of the start that was not captured or whose flow failed, its flow status),
    or (len(Y0), OK) when every start was captured; y_out is that start's
    state reached.
    """
    for s in range(first, Y0.shape[0]):
        hit, status, done = settle(Y0[s], p, settings, probe, periods, confirm, cloud_confirm,
                                   points, starts, radius, ordered, y_out)
        hits[s] = hit
        used[s] = done
        if hit < 0 or status != OK:
            return s, status
    return Y0.shape[0], OK
