"""Compiled kernels: the only numba code in geardyn.

Everything here takes float64 arrays and the flat parameter array of
`GearParams.to_array` (layout in `geardyn._layout`); above this module the
code is plain Python.

Why DOP853: shooting needs the stroboscopic map and its monodromy to ~1e-11,
and at such tolerances an 8th-order method takes about a third of the steps
of Dormand-Prince 5(4) (error per step ~ h^8 against h^5). Its 7th-order
dense output, which costs three extra evaluations of the 6-state field only,
is what the crossing search and the orbit statistics run on. The coefficient
tables are scipy's (`scipy.integrate._ivp.dop853_coefficients`), so the
kernel and the reference `solve_ivp` run the same method.

How non-smoothness is handled: inside a region of the dead-zone functions the
model is linear, Y' = A(tau, r) Y + c(tau, r), and the state column and the
variational columns (Phi' = A Phi) share one A. Each step is taken with the
region in force at its start, i.e. with that region's field extended
smoothly, so the method keeps its order. After an accepted step the dense
output is searched for the first crossing of a switching surface; the step is
then taken again exactly up to that time and the region switched. The vector
field is continuous across the surfaces, so the saltation matrix is the
identity and Phi simply carries on: the monodromy is exact, with no finite
differences.

Guard against missed crossings (scipy issue 9228): a tooth can separate and
re-engage inside one step, so that x5 - b has the same sign at both step
ends. The search samples the dense output at NSUB+1 points and, in every
sub-interval where the rate x_{i+1} = dx_i/dtau turns towards the surface,
locates the extremum and tests it too.
"""

import math

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _dop

from geardyn._layout import (
    HARMONICS, MAX_STEPS, NOT_FINITE, OK, STEP_TOO_SMALL,
    ST_APART, ST_BACK, ST_DRIVE, ST_FORCE_MAX, ST_FORCE_MIN, ST_INT_X5,
    ST_INT_X5SQ, ST_TIME, ST_X1_MIN, ST_X3_MIN, ST_X5_MIN,
)

# No fastmath: with reassociation a function compiled fresh and the same
# function loaded from the cache can round differently, and a map must be
# bit-identical whichever process (or Dask worker) computes a line.
_jit = njit(cache=True, error_model="numpy")

# DOP853 tableau (scipy's copy of Hairer's coefficients).
_NS = _dop.N_STAGES                      # 12 stages of the method
_A = np.ascontiguousarray(_dop.A, dtype=np.float64)   # (16, 16), last 3 rows: dense output
_B = np.ascontiguousarray(_dop.B, dtype=np.float64)
_C = np.ascontiguousarray(_dop.C, dtype=np.float64)
_E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
_D = np.ascontiguousarray(_dop.D, dtype=np.float64)   # (4, 16)
_NDENSE = _dop.INTERPOLATOR_POWER        # 7 coefficient rows of the interpolant

# 8-point Gauss-Legendre on [0, 1]: exact for x5^2 of the degree-7 interpolant.
_GLX, _GLW = np.polynomial.legendre.leggauss(8)
_GLX = (_GLX + 1.0) / 2.0
_GLW = _GLW / 2.0

_EXTREMA_SLOT = np.array([ST_X1_MIN, ST_X3_MIN, ST_X5_MIN])
_NSUB = 4           # sub-intervals per step searched for crossings and extrema
_ROOT_TOL = 1e-13   # absolute time tolerance of located crossings and extrema
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0


@_jit
def _harmonics(t, p):
    """k(t), k'(t), F_e(t) and F_e'(t) from one sine and cosine of Omega t.

    Harmonic j comes from the angle-addition recurrence, and the phases are
    folded into the packed amplitudes (alpha cos phi, alpha sin phi), so that
    cos(j Omega t + phi) = cos(j Omega t) cos phi - sin(j Omega t) sin phi.
    """
    om = p[15]
    c1 = math.cos(om * t)
    s1 = math.sin(om * t)
    i = HARMONICS
    nk = int(p[i])
    ie = i + 1 + 2 * nk
    ne = int(p[ie])
    k = 1.0
    dk = 0.0
    fe = 0.0
    dfe = 0.0
    cj, sj = c1, s1
    for j in range(max(nk, ne)):
        w = (j + 1) * om
        if j < nk:
            ac, as_ = p[i + 1 + 2 * j], p[i + 2 + 2 * j]
            k += ac * cj - as_ * sj
            dk -= w * (ac * sj + as_ * cj)
        if j < ne:
            ec, es = p[ie + 1 + 2 * j], p[ie + 2 + 2 * j]
            fe += w * w * (ec * cj - es * sj)
            dfe -= w * w * w * (ec * sj + es * cj)
        cj, sj = cj * c1 - sj * s1, sj * c1 + cj * s1
    return k, dk, fe, dfe


@_jit
def excitation(t, p):
    """Mesh stiffness k(t) and the error excitation F_e(t)."""
    k, _, fe, _ = _harmonics(t, p)
    return k, fe


@_jit
def rhs(t, y, ncol, p, reg, out):
    """Field of the augmented system; y holds ncol columns of 6 (column 0 is the state).

    reg[q] in {-1, 0, +1} is the region of clearance q (b1, b2, b): the
    dead-zone function there is f(x, b) = |r| (x - r b).
    """
    k, fe = excitation(t, p)
    z11, z22, z13, z23, z33 = p[0], p[1], p[2], p[3], p[4]
    k11, k22, k13, k23 = p[5], p[6], p[7], p[8]
    r1, r2, r3 = reg[0], reg[1], reg[2]
    a1 = 1.0 if r1 != 0 else 0.0
    a2 = 1.0 if r2 != 0 else 0.0
    s3 = k if r3 != 0 else 0.0
    c2 = -p[10] + k11 * a1 * r1 * p[12] + k13 * s3 * r3 * p[14]
    c4 = p[11] + k22 * a2 * r2 * p[13] - k23 * s3 * r3 * p[14]
    c6 = p[9] + fe + c2 - c4 + s3 * r3 * p[14]
    for j in range(ncol):
        o = 6 * j
        d2 = -k11 * a1 * y[o] - 2.0 * z11 * y[o + 1] - k13 * s3 * y[o + 4] - 2.0 * z13 * y[o + 5]
        d4 = -k22 * a2 * y[o + 2] - 2.0 * z22 * y[o + 3] + k23 * s3 * y[o + 4] + 2.0 * z23 * y[o + 5]
        d6 = d2 - d4 - 2.0 * z33 * y[o + 5] - s3 * y[o + 4]
        if j == 0:
            d2 += c2
            d4 += c4
            d6 += c6
        out[o] = y[o + 1]
        out[o + 1] = d2
        out[o + 2] = y[o + 3]
        out[o + 3] = d4
        out[o + 4] = y[o + 5]
        out[o + 5] = d6


@_jit
def _field(t, tg0, y, ncol, p, reg, dpar, out):
    """rhs, plus the source term d f / d lambda in the last column when dpar >= 0."""
    rhs(t, y, ncol, p, reg, out)
    if dpar >= 0:
        _add_source(t, tg0, y, ncol, p, reg, dpar, out)


@_jit
def _add_source(t, tg0, y, ncol, p, reg, dpar, out):
    """The source d f / d lambda of the sensitivity column (the last one).

    That column then is S' = A S + df/dlambda; dpar is the index of lambda
    in p: b (14) or omega (15). For omega the forcing depends on Omega tau,
    so the source carries the global time tg0 + t.
    """
    o = 6 * (ncol - 1)
    r3 = reg[2]
    k13, k23 = p[7], p[8]
    if dpar == 14:      # f(x5, b) = |r| (x5 - r b): d f / d b = -r
        k, _ = excitation(t, p)
        s = k * r3
        out[o + 1] += k13 * s
        out[o + 3] -= k23 * s
        out[o + 5] += (k13 + k23 + 1.0) * s
    else:               # omega
        om = p[15]
        tau = tg0 + t
        _, dk, fe, dfe = _harmonics(t, p)
        dk_dom = dk * tau / om
        dfe_dom = 2.0 * fe / om + dfe * tau / om
        f3 = (y[4] - r3 * p[14]) if r3 != 0 else 0.0
        d2 = -k13 * dk_dom * f3
        d4 = k23 * dk_dom * f3
        out[o + 1] += d2
        out[o + 3] += d4
        out[o + 5] += dfe_dom + d2 - d4 - dk_dom * f3


@_jit
def linear_field(t, p, reg):
    """A(t, r) and c(t, r) of the region in force, with x' = A x + c (for Python callers)."""
    y = np.zeros(42)
    for j in range(6):
        y[6 + 7 * j] = 1.0          # columns 1..6: the identity
    out = np.empty(42)
    rhs(t, y, 7, p, reg, out)       # column 0 is the zero state: it returns c
    A = np.empty((6, 6))
    for j in range(6):
        for i in range(6):
            A[i, j] = out[6 + 6 * j + i]
    return A, out[:6].copy()


@_jit
def region_of(x, v, b):
    """Region of a dead-zone coordinate x with rate v; ties go by the direction of motion."""
    if b == 0.0:
        return 1 if (x > 0.0 or (x == 0.0 and v >= 0.0)) else -1
    if x > b or (x == b and v > 0.0):
        return 1
    if x < -b or (x == -b and v < 0.0):
        return -1
    return 0


@_jit
def _step(t, tg0, y, f0, h, ncol, p, reg, dpar, K, ytmp, ynew):
    """One DOP853 step of size h; K[0..12] receive the stages (K[12] = f(t+h, ynew))."""
    n = y.size
    K[0, :n] = f0
    for s in range(1, _NS):
        for i in range(n):
            ytmp[i] = y[i]
        for q in range(s):
            a = _A[s, q]
            if a != 0.0:
                ha = h * a
                for i in range(n):
                    ytmp[i] += ha * K[q, i]
        # the hot path calls rhs directly: a wrapper here costs ~2x (call overhead)
        rhs(t + _C[s] * h, ytmp, ncol, p, reg, K[s])
        if dpar >= 0:
            _add_source(t + _C[s] * h, tg0, ytmp, ncol, p, reg, dpar, K[s])
    for i in range(n):
        ynew[i] = y[i]
    for q in range(_NS):
        hb = h * _B[q]
        if hb != 0.0:
            for i in range(n):
                ynew[i] += hb * K[q, i]
    rhs(t + h, ynew, ncol, p, reg, K[_NS])
    if dpar >= 0:
        _add_source(t + h, tg0, ynew, ncol, p, reg, dpar, K[_NS])


@_jit
def _error_norm(K, h, y, ynew, nerr, rtol, atol):
    """scipy's DOP853 error norm over the first nerr components."""
    e5 = 0.0
    e3 = 0.0
    for i in range(nerr):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        s5 = 0.0
        s3 = 0.0
        for q in range(_NS + 1):
            s5 += _E5[q] * K[q, i]
            s3 += _E3[q] * K[q, i]
        e5 += (s5 / sc) ** 2
        e3 += (s3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * nerr)


@_jit
def _dense_coefficients(t, y, ynew, h, p, reg, K, ytmp, F):
    """Interpolant of the state column (first 6 components) over the last step."""
    for s in range(_NS + 1, _NS + 4):
        for i in range(6):
            acc = 0.0
            for q in range(s):
                acc += _A[s, q] * K[q, i]
            ytmp[i] = y[i] + h * acc
        rhs(t + _C[s] * h, ytmp, 1, p, reg, K[s])
    for i in range(6):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[_NS, i] + K[0, i])
        for m in range(4):
            acc = 0.0
            for q in range(_NS + 4):
                acc += _D[m, q] * K[q, i]
            F[3 + m, i] = h * acc


@_jit
def _dense(F, y, i, x):
    """Component i of the interpolant at fraction x of the step."""
    v = 0.0
    for m in range(_NDENSE - 1, -1, -1):
        v += F[m, i]
        if (_NDENSE - 1 - m) % 2 == 0:
            v *= x
        else:
            v *= 1.0 - x
    return v + y[i]


@_jit
def _outside(F, y, c, level, sigma, x):
    return sigma * (_dense(F, y, c, x) - level)


@_jit
def _illinois_outside(F, y, c, level, sigma, lo, hi, glo, ghi, tol):
    """Root of sigma*(x_c - level) in [lo, hi] with glo <= 0 < ghi; returns the outside end."""
    side = 0
    for _ in range(100):
        if hi - lo <= tol:
            break
        m = (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < m < hi):
            m = 0.5 * (lo + hi)
        gm = _outside(F, y, c, level, sigma, m)
        if gm > 0.0:
            hi, ghi = m, gm
            if side == 1:
                glo *= 0.5
            side = 1
        else:
            lo, glo = m, gm
            if side == -1:
                ghi *= 0.5
            side = -1
    return hi


@_jit
def _illinois_rate_zero(F, y, c, sigma, lo, hi, vlo, vhi, tol):
    """Where sigma*x_c turns from rising (vlo > 0) to falling (vhi <= 0)."""
    side = 0
    for _ in range(100):
        if hi - lo <= tol:
            break
        m = (lo * vhi - hi * vlo) / (vhi - vlo)
        if not (lo < m < hi):
            m = 0.5 * (lo + hi)
        vm = sigma * _dense(F, y, c, m)
        if vm > 0.0:
            lo, vlo = m, vm
            if side == -1:
                vhi *= 0.5
            side = -1
        else:
            hi, vhi = m, vm
            if side == 1:
                vlo *= 0.5
            side = 1
    return 0.5 * (lo + hi)


@_jit
def _first_crossing(F, y, c, level, sigma, h, best):
    """Earliest fraction x in [0, best) where sigma*(x_c - level) becomes > 0, else best."""
    tol = _ROOT_TOL / abs(h)
    g_prev = _outside(F, y, c, level, sigma, 0.0)
    if g_prev > 0.0:
        g_prev = 0.0  # on the surface just after a switch: treat the start as inside
    v_prev = sigma * _dense(F, y, c + 1, 0.0)
    x_prev = 0.0
    for k in range(1, _NSUB + 1):
        x = k / _NSUB
        if x_prev >= best:
            return best
        g = _outside(F, y, c, level, sigma, x)
        v = sigma * _dense(F, y, c + 1, x)
        if g > 0.0:
            return min(best, _illinois_outside(F, y, c, level, sigma, x_prev, x, g_prev, g, tol))
        if v_prev > 0.0 and v <= 0.0:
            # An extremum towards the surface lies inside: the guard against a
            # separation and re-contact within one step.
            xe = _illinois_rate_zero(F, y, c + 1, sigma, x_prev, x, v_prev, v, tol)
            ge = _outside(F, y, c, level, sigma, xe)
            if ge > 0.0:
                return min(best, _illinois_outside(F, y, c, level, sigma, x_prev, xe, g_prev, ge, tol))
        g_prev, v_prev, x_prev = g, v, x
    return best


@_jit
def _may_cross(K, y, ynew, h, p, reg, active):
    """False when no switching surface can be reached within the step.

    |x_c(t) - x_c(t0)| <= h max|x_{c+1}| over the step; the stages sample the
    rate and its derivative, and the bound takes twice the sampled rate plus
    h^2 times the sampled acceleration, which covers what falls between.
    """
    for q in range(3):
        if not active[q]:
            continue
        c = 2 * q
        vmax = 0.0
        amax = 0.0
        for s in range(_NS + 1):
            vmax = max(vmax, abs(K[s, c]))
            amax = max(amax, abs(K[s, c + 1]))
        reach = 2.0 * abs(h) * vmax + h * h * amax
        b = p[12 + q]
        d = min(abs(abs(y[c]) - b), abs(abs(ynew[c]) - b))
        if b == 0.0:
            d = min(abs(y[c]), abs(ynew[c]))
        if reg[q] == 0 or d <= reach:
            return True
    return False


@_jit
def _find_event(F, y, h, p, reg, active):
    """First crossing in the step: (fraction, clearance index, new region); q = -1 if none."""
    best = 2.0
    best_q = -1
    best_to = 0
    for q in range(3):
        if not active[q]:
            continue
        b = p[12 + q]
        c = 2 * q
        r = reg[q]
        if r == 1:
            x = _first_crossing(F, y, c, b, -1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, (0 if b > 0.0 else -1)
        elif r == -1:
            x = _first_crossing(F, y, c, -b, 1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, (0 if b > 0.0 else 1)
        else:
            x = _first_crossing(F, y, c, b, 1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, 1
            x = _first_crossing(F, y, c, -b, -1.0, h, best)
            if x < best:
                best, best_q, best_to = x, q, -1
    return best, best_q, best_to


@_jit
def _force(F, y, x, t0, h, p, r3):
    """Mesh force k f(x5, b) and its time rate at fraction x of the step."""
    k, dk, _, _ = _harmonics(t0 + x * h, p)
    u = _dense(F, y, 4, x) - r3 * p[14]
    return k * u, dk * u + k * _dense(F, y, 5, x)


@_jit
def _accumulate(stats, F, y, xe, t0, h, p, r3):
    """Add the part [0, xe] of the step to the trajectory statistics."""
    dt = xe * h
    stats[ST_TIME] += dt
    if r3 == -1:
        stats[ST_BACK] += dt
    elif r3 == 0:
        stats[ST_APART] += dt
    else:
        stats[ST_DRIVE] += dt
    s1 = 0.0
    s2 = 0.0
    for i in range(_GLX.size):
        u = _dense(F, y, 4, xe * _GLX[i])
        s1 += _GLW[i] * u
        s2 += _GLW[i] * u * u
    stats[ST_INT_X5] += dt * s1
    stats[ST_INT_X5SQ] += dt * s2
    # Extrema of x1, x3, x5 (where their rates change sign) and of the mesh
    # force (where its rate changes sign), located on the interpolant.
    tol = _ROOT_TOL / abs(h)
    for c in range(0, 6, 2):
        slot = _EXTREMA_SLOT[c // 2]
        x_prev = 0.0
        v_prev = _dense(F, y, c + 1, 0.0)
        _extreme(stats, slot, _dense(F, y, c, 0.0))
        for k in range(1, _NSUB + 1):
            x = xe * k / _NSUB
            v = _dense(F, y, c + 1, x)
            _extreme(stats, slot, _dense(F, y, c, x))
            if (v_prev > 0.0) != (v > 0.0):
                sg = 1.0 if v_prev > 0.0 else -1.0
                xm = _illinois_rate_zero(F, y, c + 1, sg, x_prev, x, sg * v_prev, sg * v, tol)
                _extreme(stats, slot, _dense(F, y, c, xm))
            x_prev, v_prev = x, v
    if r3 != 0:
        x_prev = 0.0
        fr, dfr_prev = _force(F, y, 0.0, t0, h, p, r3)
        _extreme_force(stats, fr)
        for k in range(1, _NSUB + 1):
            x = xe * k / _NSUB
            fr, dfr = _force(F, y, x, t0, h, p, r3)
            _extreme_force(stats, fr)
            if (dfr_prev > 0.0) != (dfr > 0.0):
                xm = _force_extremum(F, y, x_prev, x, dfr_prev, t0, h, p, r3, tol)
                _extreme_force(stats, _force(F, y, xm, t0, h, p, r3)[0])
            x_prev, dfr_prev = x, dfr


@_jit
def _extreme(stats, slot, u):
    """stats[slot] is a running minimum, stats[slot + 1] a running maximum."""
    if u < stats[slot]:
        stats[slot] = u
    if u > stats[slot + 1]:
        stats[slot + 1] = u


@_jit
def _extreme_force(stats, force):
    a = abs(force)
    if a > stats[ST_FORCE_MAX]:
        stats[ST_FORCE_MAX] = a
    if a < stats[ST_FORCE_MIN]:
        stats[ST_FORCE_MIN] = a


@_jit
def _force_extremum(F, y, lo, hi, dlo, t0, h, p, r3, tol):
    """Bisection for the zero of the force rate between lo and hi."""
    up = dlo > 0.0
    for _ in range(100):
        if hi - lo <= tol:
            break
        m = 0.5 * (lo + hi)
        if (_force(F, y, m, t0, h, p, r3)[1] > 0.0) == up:
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi)


@_jit
def integrate(y0, V0, p, nper, rtol, atol, h_max, err_all, want_stats, t_out, max_steps, dpar,
              strobe, V_end, growth, stats, y_out, ev_t, ev_info, ev_x):
    """Integrate nper forcing periods from the stroboscopic section tau = 0.

    Parameters
    ----------
    y0 : (6,) initial state. h_max : largest step. V0 : (6*m,) initial variational columns, column
    j at V0[6j:6j+6]; m = 0 for the state alone, 6 for the monodromy (V0 = I),
    1 for one tangent vector renormalised every period (growth[k] receives
    the log of its growth over period k). dpar >= 0: the last column is the
    sensitivity to p[dpar] (b or omega, see `_field`), and V_end's last
    column is d strobe[-1] / d p[dpar] (for omega including the change of
    the end time nper T). err_all: control the error of the
    variational columns too. t_out : sorted times (from tau = 0) at which the
    state is written to y_out. ev_* receive the first ev_t.size crossings:
    time, (clearance index, region before, region after), state.

    Returns
    -------
    status, accepted steps, crossings (all of them, also beyond ev_t.size).
    strobe[k] is the state after k periods; V_end the final columns.
    """
    ncol = 1 + V0.size // 6
    n = 6 * ncol
    T = 2.0 * math.pi / p[15]
    Y = np.empty(n)
    Y[:6] = y0
    Y[6:] = V0
    reg = np.empty(3, dtype=np.int64)
    active = np.empty(3, dtype=np.bool_)
    for q in range(3):
        reg[q] = region_of(y0[2 * q], y0[2 * q + 1], p[12 + q])
        # Bearings without clearance are linear; the mesh is watched even at
        # b = 0 so that back-side contact (x5 < 0) is still timed.
        active[q] = p[12 + q] > 0.0 or q == 2
        if not active[q]:
            reg[q] = 1
    K = np.empty((_NS + 4, n))
    ytmp = np.empty(n)
    ynew = np.empty(n)
    f = np.empty(n)
    Fd = np.empty((_NDENSE, 6))
    renorm = ncol == 2 and dpar < 0
    _field(0.0, 0.0, Y, ncol, p, reg, dpar, f)
    nerr = n if err_all else 6
    strobe[0, :] = Y[:6]
    h_prop = T / 64.0
    steps = 0
    nev = 0
    io = 0
    zero_switches = 0
    while io < t_out.size and t_out[io] < 0.0:
        io += 1
    for iper in range(nper):
        t = 0.0
        tg0 = iper * T
        while t < T:
            h = min(h_prop, h_max)
            clipped = False
            if t + h >= T * (1.0 - 1e-14):
                h = T - t
                clipped = True
            rejected = False
            while True:
                if h < 1e-14 * T:
                    return STEP_TOO_SMALL, steps, nev
                _step(t, tg0, Y, f, h, ncol, p, reg, dpar, K, ytmp, ynew)
                err = _error_norm(K, h, Y, ynew, nerr, rtol, atol)
                if not math.isfinite(err):
                    return NOT_FINITE, steps, nev
                if err <= 1.0:
                    break
                h *= max(_MIN_FACTOR, _SAFETY * err ** (-1.0 / 8.0))
                clipped = False
                rejected = True
            steps += 1
            if steps > max_steps:
                return MAX_STEPS, steps, nev
            factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR, _SAFETY * err ** (-1.0 / 8.0))
            if rejected:
                factor = min(1.0, factor)
            h_next = h * factor
            search = zero_switches < 4 and _may_cross(K, Y, ynew, h, p, reg, active)
            sample = io < t_out.size and t_out[io] <= tg0 + t + h
            if search or want_stats or sample:
                _dense_coefficients(t, Y, ynew, h, p, reg, K, ytmp, Fd)
            if search:
                xe, q, r_to = _find_event(Fd, Y, h, p, reg, active)
            else:
                xe, q, r_to = 2.0, -1, 0
            if q < 0:
                xe = 1.0
            if want_stats:
                _accumulate(stats, Fd, Y, xe, t, h, p, reg[2])
            while io < t_out.size and t_out[io] <= tg0 + t + xe * h:
                x = (t_out[io] - tg0 - t) / h
                for i in range(6):
                    y_out[io, i] = _dense(Fd, Y, i, max(x, 0.0))
                io += 1
            if q < 0:
                t = T if clipped else t + h
                Y[:] = ynew
                f[:] = K[_NS, :n]
                h_prop = h_prop if clipped else h_next
                zero_switches = 0
            else:
                hs = xe * h
                if hs > 1e-15 * T:
                    _step(t, tg0, Y, f, hs, ncol, p, reg, dpar, K, ytmp, ynew)
                    Y[:] = ynew
                    t += hs
                    zero_switches = 0
                else:
                    zero_switches += 1
                if nev < ev_t.size:
                    ev_t[nev] = tg0 + t
                    ev_info[nev, 0] = q
                    ev_info[nev, 1] = reg[q]
                    ev_info[nev, 2] = r_to
                    ev_x[nev, :] = Y[:6]
                nev += 1
                reg[q] = r_to
                _field(t, tg0, Y, ncol, p, reg, dpar, f)
                h_prop = h_next
            for i in range(6):
                if not math.isfinite(Y[i]):
                    return NOT_FINITE, steps, nev
        strobe[iper + 1, :] = Y[:6]
        if renorm:
            nv = 0.0
            for i in range(6, 12):
                nv += Y[i] * Y[i]
            nv = math.sqrt(nv)
            growth[iper] = math.log(nv)
            for i in range(6, 12):
                Y[i] /= nv
            _field(0.0, 0.0, Y, ncol, p, reg, dpar, f)
    while io < t_out.size and t_out[io] <= nper * T * (1.0 + 1e-12):
        y_out[io, :] = Y[:6]       # an output time at the very end, lost to rounding
        io += 1
    V_end[:] = Y[6:]
    if dpar == 15:  # P^n is taken at tau = n T(Omega): add x'(nT) dT_n/dOmega
        o = 6 * (ncol - 2)
        rhs(T, Y, 1, p, reg, f)
        for i in range(6):
            V_end[o + i] -= f[i] * nper * T / p[15]
    return OK, steps, nev
