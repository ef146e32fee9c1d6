"""Compiled field of the single-degree-of-freedom model (description in `geardyn.models.sdof`).

States x, v = x'. reg[0] in {-1, 0, +1} is the mesh region: f(x, b) = |r| (x - r b).
"""

from geardyn.kernel._cache import jit_noalloc
from geardyn.models._excitation import harmonics, omega_derivatives

Z33, FM, B, OMEGA = 0, 1, 2, 3
#: Start of the harmonic block (layout in `geardyn.models._excitation`).
HARMONICS = 4


@jit_noalloc
def field(cs, sn, y, ncol, p, reg, out, row):
    """x'' = fm + F_e - 2 z33 x' - k f(x, b) for ncol columns of 2 (column 0 is the state)."""
    k, _, fe, _ = harmonics(cs, sn, p[OMEGA], p, HARMONICS, False)
    r = reg[0]
    s = k if r != 0 else 0.0
    c = p[FM] + fe + s * r * p[B]
    z2 = 2.0 * p[Z33]
    for j in range(ncol):
        o = 2 * j
        d = -z2 * y[o + 1] - s * y[o]
        if j == 0:
            d += c
        out[row, o] = y[o + 1]
        out[row, o + 1] = d


@jit_noalloc
def add_source(t, tg0, cs, sn, y, ncol, p, reg, dpar, out, row):
    """The source d f / d lambda of the sensitivity column (the last one), lambda = b or omega."""
    o = 2 * (ncol - 1)
    r = reg[0]
    if dpar == B:       # -k f(x, b) with d f / d b = -r
        k, _, _, _ = harmonics(cs, sn, p[OMEGA], p, HARMONICS, False)
        out[row, o + 1] += k * r
    elif dpar == OMEGA:
        _, dk_dom, _, dfe_dom = omega_derivatives(tg0 + t, cs, sn, p[OMEGA], p, HARMONICS)
        f = (y[0] - r * p[B]) if r != 0 else 0.0
        out[row, o + 1] += dfe_dom - dk_dom * f


@jit_noalloc
def contact_force(cs, sn, u, du, r, p):
    """Mesh force k(t) f(x, b) = k u and its rate, with u = x - r b and du = x'."""
    k, dk, _, _ = harmonics(cs, sn, p[OMEGA], p, HARMONICS, True)
    return k * u, dk * u + k * du
