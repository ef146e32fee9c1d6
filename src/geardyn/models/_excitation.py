"""The harmonic excitation shared by the models: mesh stiffness k(tau) and error force F_e(tau).

k(tau) = 1 + sum_j alpha_j cos(j Omega tau + phi_j) and F_e(tau) = sum_j
fah_j (j Omega)^2 cos(j Omega tau + psi_j). The flat parameter array holds
them as a block starting at a model's ``base`` slot: n_k, (alpha_j cos
phi_j, alpha_j sin phi_j) * n_k, n_e, (fah_j cos psi_j, fah_j sin psi_j) * n_e.
"""

import numpy as np

from geardyn.kernel._cache import jit_inline, jit_noalloc


def pack(alpha, phi, fah, psi) -> np.ndarray:
    """The harmonic block of the flat parameter array."""
    nk, ne = len(alpha), len(fah)
    out = np.zeros(2 + 2 * (nk + ne))
    # Harmonic j as (amplitude cos phase, amplitude sin phase): the kernel
    # then needs one sine and one cosine per evaluation for all harmonics.
    out[0] = nk
    out[1:1 + 2 * nk:2] = np.multiply(alpha, np.cos(phi))
    out[2:2 + 2 * nk:2] = np.multiply(alpha, np.sin(phi))
    out[1 + 2 * nk] = ne
    out[2 + 2 * nk::2] = np.multiply(fah, np.cos(psi))
    out[3 + 2 * nk::2] = np.multiply(fah, np.sin(psi))
    return out


@jit_inline
def harmonics(cs, sn, om, p, base, rates):
    """k, F_e and, when ``rates``, k' and F_e' (else 0) at the forcing phase (cs, sn).

    (cs, sn) = (cos Omega t, sin Omega t): the kernel supplies them (one
    sine and cosine per step, see `geardyn.kernel.dop853.shifted_phase`).
    Harmonic j comes from the angle-addition recurrence, and the phases are
    folded into the packed amplitudes (alpha cos phi, alpha sin phi), so that
    cos(j Omega t + phi) = cos(j Omega t) cos phi - sin(j Omega t) sin phi.
    The field needs no rates: only the sensitivity source and the force
    extrema ask for them. One harmonic of each (the default) takes a path of its own,
    the loop's first pass written out: the same operations in the same order, without
    the loop's bookkeeping at every stage of every step.
    """
    nk = int(p[base])
    ie = base + 1 + 2 * nk
    ne = int(p[ie])
    k = 1.0
    dk = 0.0
    fe = 0.0
    dfe = 0.0
    if nk == 1 and ne == 1:
        ac, as_ = p[base + 1], p[base + 2]
        ec, es = p[ie + 1], p[ie + 2]
        k += ac * cs - as_ * sn
        fe += om * om * (ec * cs - es * sn)
        if rates:
            dk -= om * (ac * sn + as_ * cs)
            dfe -= om * om * om * (ec * sn + es * cs)
        return k, dk, fe, dfe
    cj, sj = cs, sn
    for j in range(max(nk, ne)):
        w = (j + 1) * om
        if j < nk:
            ac, as_ = p[base + 1 + 2 * j], p[base + 2 + 2 * j]
            k += ac * cj - as_ * sj
            if rates:
                dk -= w * (ac * sj + as_ * cj)
        if j < ne:
            ec, es = p[ie + 1 + 2 * j], p[ie + 2 + 2 * j]
            fe += w * w * (ec * cj - es * sj)
            if rates:
                dfe -= w * w * w * (ec * sj + es * cj)
        cj, sj = cj * cs - sj * sn, sj * cs + cj * sn
    return k, dk, fe, dfe


@jit_noalloc
def omega_derivatives(tau, cs, sn, om, p, base):
    """k, F_e and their derivatives with respect to Omega at global time tau (phase cs, sn).

    The forcing depends on Omega tau, so d/dOmega = (tau / Omega) d/dtau,
    and F_e carries the (j Omega)^2 factor too.
    """
    k, dk, fe, dfe = harmonics(cs, sn, om, p, base, True)
    return k, dk * tau / om, fe, 2.0 * fe / om + dfe * tau / om
