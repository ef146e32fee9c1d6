"""Model-independent pieces of the DOP853 kernel: tableau, error norm, dense output, root search.

Why DOP853: shooting needs the stroboscopic map and its monodromy to ~1e-11,
and at such tolerances an 8th-order method takes about a third of the steps
of Dormand-Prince 5(4) (error per step ~ h^8 against h^5). Its 7th-order
dense output, which costs three extra evaluations of the state field only,
is what the crossing search and the orbit statistics run on. The coefficient
tables are scipy's (`scipy.integrate._ivp.dop853_coefficients`), so the
kernel and the reference `solve_ivp` run the same method.
"""

import importlib.util
import math
from pathlib import Path

import numpy as np

from geardyn.kernel._cache import jit_noalloc


def scipy_tables():
    """scipy's DOP853 coefficient module, read from its file where scipy keeps it.

    Importing it as ``scipy.integrate._ivp.dop853_coefficients`` runs
    ``scipy.integrate``'s ``__init__`` first, which imports the whole subpackage:
    0.5 to 1 s before every command's first integration, for a file that needs
    only numpy. Where the file is not there (another scipy layout) it is
    imported the ordinary way.
    """
    spec = importlib.util.find_spec("scipy")
    if spec is not None and spec.origin is not None:
        path = Path(spec.origin).parent / "integrate" / "_ivp" / "dop853_coefficients.py"
        if path.is_file():
            tables = importlib.util.spec_from_file_location(f"{__name__}._scipy_tables", path)
            module = importlib.util.module_from_spec(tables)
            tables.loader.exec_module(module)
            return module
    from scipy.integrate._ivp import dop853_coefficients
    return dop853_coefficients


_dop = scipy_tables()

NS = _dop.N_STAGES                      # 12 stages of the method
A = np.ascontiguousarray(_dop.A, dtype=np.float64)   # (16, 16), last 3 rows: dense output
B = np.ascontiguousarray(_dop.B, dtype=np.float64)
C = np.ascontiguousarray(_dop.C, dtype=np.float64)
E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
D = np.ascontiguousarray(_dop.D, dtype=np.float64)   # (4, 16)
NDENSE = _dop.INTERPOLATOR_POWER        # 7 coefficient rows of the interpolant
# The error estimators weigh 8 of the 13 stages: the others' terms are +0.0,
# which changes no sum, so the norm skips them.
ERR_STAGES = np.flatnonzero((E5 != 0.0) | (E3 != 0.0))
E5_NZ, E3_NZ = E5[ERR_STAGES], E3[ERR_STAGES]

# 8-point Gauss-Legendre on [0, 1]: exact for x^2 of the degree-7 interpolant.
GLX, GLW = np.polynomial.legendre.leggauss(8)
GLX = (GLX + 1.0) / 2.0
GLW = GLW / 2.0

NSUB = 4           # sub-intervals per step searched for crossings and extrema
ROOT_TOL = 1e-13   # absolute time tolerance of located crossings and extrema
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


@jit_noalloc
def error_norm(K, h, y, ynew, nerr, rtol, atol):
    """scipy's DOP853 error norm over the first nerr components."""
    e5 = 0.0
    e3 = 0.0
    for i in range(nerr):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        s5 = 0.0
        s3 = 0.0
        for j in range(ERR_STAGES.size):
            kq = K[ERR_STAGES[j], i]
            s5 += E5_NZ[j] * kq
            s3 += E3_NZ[j] * kq
        e5 += (s5 / sc) ** 2
        e3 += (s3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * nerr)


@jit_noalloc
def dense(F, y, i, x):
    """Component i of the interpolant at fraction x of the step."""
    v = 0.0
    for m in range(NDENSE - 1, -1, -1):
        v += F[m, i]
        if (NDENSE - 1 - m) % 2 == 0:
            v *= x
        else:
            v *= 1.0 - x
    return v + y[i]


@jit_noalloc
def illinois_outside(F, y, c, level, sigma, lo, hi, glo, ghi, tol):
    """Root of sigma*(x_c - level) in [lo, hi] with glo <= 0 < ghi; returns the outside end."""
    side = 0
    for _ in range(100):
        if hi - lo <= tol:
            break
        m = (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < m < hi):
            m = 0.5 * (lo + hi)
        gm = sigma * (dense(F, y, c, m) - level)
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


@jit_noalloc
def illinois_rate_zero(F, y, c, sigma, lo, hi, vlo, vhi, tol):
    """Where sigma*x_c turns from rising (vlo > 0) to falling (vhi <= 0)."""
    side = 0
    for _ in range(100):
        if hi - lo <= tol:
            break
        m = (lo * vhi - hi * vlo) / (vhi - vlo)
        if not (lo < m < hi):
            m = 0.5 * (lo + hi)
        vm = sigma * dense(F, y, c, m)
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


@jit_noalloc
def first_crossing(F, y, c, rate, level, sigma, h, best):
    """Earliest fraction x in [0, best) where sigma*(x_c - level) becomes > 0, else best.

    Guard against missed crossings (scipy issue 9228): a coordinate can leave
    and re-enter a region inside one step, with the same sign at both step
    ends. The search samples the dense output at NSUB+1 points and, in every
    sub-interval where the rate (component ``rate``) turns towards the
    surface, locates the extremum and tests it too.
    """
    tol = ROOT_TOL / abs(h)
    g_prev = sigma * (dense(F, y, c, 0.0) - level)
    if g_prev > 0.0:
        g_prev = 0.0  # on the surface just after a switch: treat the start as inside
    v_prev = sigma * dense(F, y, rate, 0.0)
    x_prev = 0.0
    for k in range(1, NSUB + 1):
        x = k / NSUB
        if x_prev >= best:
            return best
        g = sigma * (dense(F, y, c, x) - level)
        v = sigma * dense(F, y, rate, x)
        if g > 0.0:
            return min(best, illinois_outside(F, y, c, level, sigma, x_prev, x, g_prev, g, tol))
        if v_prev > 0.0 and v <= 0.0:
            xe = illinois_rate_zero(F, y, rate, sigma, x_prev, x, v_prev, v, tol)
            ge = sigma * (dense(F, y, c, xe) - level)
            if ge > 0.0:
                return min(best, illinois_outside(F, y, c, level, sigma, x_prev, xe, g_prev, ge, tol))
        g_prev, v_prev, x_prev = g, v, x
    return best


# Taylor coefficients of cos x and sin x / x in z = x^2, through z^9: for
# |x| <= 1 the first omitted terms are below 1/20! = 4e-19, far under the
# rounding of the result (1.1e-16).
_K = np.arange(10)
COS_Z = np.array([(-1.0) ** k / math.factorial(2 * k) for k in _K])
SIN_Z = np.array([(-1.0) ** k / math.factorial(2 * k + 1) for k in _K])


@jit_noalloc
def phase(a):
    """cos a and sin a (LLVM turns the pair into one sincos call)."""
    return math.cos(a), math.sin(a)


@jit_noalloc
def shifted_phase(c0, s0, x):
    """cos(a + x) and sin(a + x) from c0 = cos a, s0 = sin a, by angle addition.

    The stages of a step sit at fixed fractions of it, and their forcing
    phases differ from the step's by x = Omega c h, |x| <= Omega h (about
    2 pi / 26 at the default tolerances). For |x| <= 1 cos x and sin x come
    from their series, a few ulp from libm's values and several times
    cheaper; beyond, from libm. Deterministic either way (no fastmath).
    """
    if abs(x) <= 1.0:
        z = x * x
        cx = COS_Z[9]
        sx = SIN_Z[9]
        for k in range(8, -1, -1):
            cx = cx * z + COS_Z[k]
            sx = sx * z + SIN_Z[k]
        sx *= x
    else:
        cx, sx = math.cos(x), math.sin(x)
    return c0 * cx - s0 * sx, s0 * cx + c0 * sx


@jit_noalloc
def region_of(x, v, b):
    """Region of a dead-zone coordinate x with rate v; ties go by the direction of motion."""
    if b == 0.0:
        return 1 if (x > 0.0 or (x == 0.0 and v >= 0.0)) else -1
    if x > b or (x == b and v > 0.0):
        return 1
    if x < -b or (x == -b and v < 0.0):
        return -1
    return 0


@jit_noalloc
def extreme(stats, slot, u):
    """stats[slot] is a running minimum, stats[slot + 1] a running maximum."""
    if u < stats[slot]:
        stats[slot] = u
    if u > stats[slot + 1]:
        stats[slot + 1] = u
