"""Compiled field of a gear train: one generic matrix field for every train (`geardyn.models.train`).

The state is (x, v) with x the train's nx elastic coordinates (the mesh
deflections first, then the bearing coordinates that have a clearance, then
the other translations and the shaft twists) and v = x'. Surface q is
coordinate q: meshes 0..M-1 (stiffness k_m(tau) f(x_q, b_q)), then bearings
(f(x_q, b_q)). Within each region the field is linear:

    v' = A_x x + A_v v - sum_q G_q w_q(tau) |r_q| (x_q - r_q b_q) + c + F_e(tau),

with w_q = k_q(tau) for a mesh, 1 for a bearing, and the error excitation
F_e of mesh m in row m. Everything sits in the flat parameter array (layout
below), the sizes and the surfaces too (`sizes`, `surface`), so one compiled
kernel serves every train, whatever its nx and Q.

Time runs in the kernel's unit N1 / w_n (N1 stage-1 mesh periods make the
section period), so that the section frequency, the kernel's OMEGA, is
stage 1's Omega and mesh m runs at n_m Omega (n_m = rho_m N1).

Layout of ``p``: 0 Omega (the kernel's OMEGA), 1 N1, 2 fm, 3 nx, 4 M, 5 Q,
6 .. 6+Q the clearances b_q, then the M harmonic orders n_m, M offsets of
the meshes' harmonic blocks (`geardyn.models._excitation.pack`), then A_x
(nx x nx, row-major), A_v, c (nx) and G (Q rows of nx).
"""

from geardyn.kernel._cache import jit_noalloc
from geardyn.models._excitation import harmonics, omega_derivatives

OMEGA, SECTION, FM, NX, NM, NQ, CLEAR = 0, 1, 2, 3, 4, 5, 6


@jit_noalloc
def sizes(p):
    """The kernel's state dimension N = 2 nx and its number of surfaces Q, read from p: one
    compiled kernel serves every train (`geardyn.kernel.template`, GENERIC)."""
    return 2 * int(p[NX]), int(p[NQ])


@jit_noalloc
def surface(p, q):
    """Surface q: the coordinate x_q, its rate v_q = component nx + q, its clearance b_q."""
    return q, int(p[NX]) + q, CLEAR + q


@jit_noalloc
def power(cs, sn, n):
    """cos(n a) and sin(n a) from cos a, sin a by binary powers of cos a + i sin a (n >= 1)."""
    rc, rs = 1.0, 0.0
    bc, bs = cs, sn
    while n > 0:
        if n & 1:
            rc, rs = rc * bc - rs * bs, rs * bc + rc * bs
        bc, bs = bc * bc - bs * bs, 2.0 * bc * bs
        n >>= 1
    return rc, rs


@jit_noalloc
def mesh_harmonics(cs, sn, p, m, rates):
    """k_m, k_m', F_e,m, F_e,m' of mesh m at the section phase (cs, sn)."""
    q = int(p[NQ])
    nm = int(p[NM])
    order = int(p[CLEAR + q + m])
    base = int(p[CLEAR + q + nm + m])
    c, s = power(cs, sn, order)
    return harmonics(c, s, order * p[OMEGA], p, base, rates)


@jit_noalloc
def field(cs, sn, y, ncol, p, reg, out, row):
    """Field of ncol columns of 2 nx (column 0 the state, the others variational)."""
    nx = int(p[NX])
    nm = int(p[NM])
    nq = int(p[NQ])
    n = 2 * nx
    iax = CLEAR + nq + 2 * nm
    iav = iax + nx * nx
    ic = iav + nx * nx
    ig = ic + nx
    # Scratch, overwritten last: w_q |r_q| in out[row, q] (the position part
    # of column 0), the constant of column 0 in its velocity part.
    for i in range(nx):
        out[row, nx + i] = p[ic + i]
    for q in range(nq):
        r = reg[q]
        w = 0.0
        if r != 0:
            w = 1.0
        if q < nm:
            k, _, fe, _ = mesh_harmonics(cs, sn, p, q, False)
            out[row, nx + q] += fe
            w *= k
        out[row, q] = w
        if r != 0:
            wb = w * r * p[CLEAR + q]
            for i in range(nx):
                out[row, nx + i] += p[ig + q * nx + i] * wb
    for j in range(ncol - 1, -1, -1):
        o = n * j
        for i in range(nx):
            acc = 0.0
            a = iax + i * nx
            b = iav + i * nx
            for k in range(nx):
                acc += p[a + k] * y[o + k] + p[b + k] * y[o + nx + k]
            for q in range(nq):
                acc -= p[ig + q * nx + i] * out[row, q] * y[o + q]
            if j == 0:
                out[row, nx + i] += acc
            else:
                out[row, o + nx + i] = acc
                out[row, o + i] = y[o + nx + i]
    for i in range(nx):
        out[row, i] = y[nx + i]


@jit_noalloc
def add_source(t, tg0, cs, sn, y, ncol, p, reg, dpar, out, row):
    """d f / d lambda of the sensitivity column: lambda = Omega or a clearance b_q."""
    nx = int(p[NX])
    nm = int(p[NM])
    nq = int(p[NQ])
    if dpar == OMEGA:
        omega_source(t, tg0, cs, sn, y, ncol, p, reg, out, row)
        return
    q = dpar - CLEAR
    if q < 0 or q >= nq:
        return
    r = reg[q]
    if r == 0:
        return
    w = 1.0
    if q < nm:
        w, _, _, _ = mesh_harmonics(cs, sn, p, q, False)
    o = 2 * nx * (ncol - 1)
    ig = CLEAR + nq + 2 * nm + 2 * nx * nx + nx
    for i in range(nx):
        out[row, o + nx + i] += p[ig + q * nx + i] * w * r


@jit_noalloc
def omega_source(t, tg0, cs, sn, y, ncol, p, reg, out, row):
    """d f / d Omega: mesh m's k_m and F_e,m depend on n_m Omega tau (and F_e on (j n_m Omega)^2)."""
    nx = int(p[NX])
    nm = int(p[NM])
    nq = int(p[NQ])
    o = 2 * nx * (ncol - 1)
    ig = CLEAR + nq + 2 * nm + 2 * nx * nx + nx
    for m in range(nm):
        order = int(p[CLEAR + nq + m])
        base = int(p[CLEAR + nq + nm + m])
        c, s = power(cs, sn, order)
        _, dk, _, dfe = omega_derivatives(tg0 + t, c, s, order * p[OMEGA], p, base)
        out[row, o + nx + m] += order * dfe
        r = reg[m]
        if r != 0:
            f = order * dk * (y[m] - r * p[CLEAR + m])
            for i in range(nx):
                out[row, o + nx + i] -= p[ig + m * nx + i] * f


@jit_noalloc
def contact_force(cs, sn, u, du, r, p):
    """Force of mesh 0, k_0(tau) u, and its rate (u = x_0 - r b_0, du = x_0')."""
    k, dk, _, _ = mesh_harmonics(cs, sn, p, 0, True)
    return k * u, dk * u + k * du
