"""The harmonic excitation shared by the models: mesh stiffness k(tau) and error force F_e(tau).

k(tau) = 1 + sum_j alpha_j cos(j Omega tau + phi_j) and F_e(tau) = sum_j
fah_j (j Omega)^2 cos(j Omega tau + psi_j). The flat parameter array holds
them as a block starting at a model's ``base`` slot: n_k, (alpha_j cos
phi_j, alpha_j sin phi_j) * n_k, n_e, (fah_j cos psi_j, fah_j sin psi_j) * n_e.
"""

import math

import numpy as np

from geardyn.kernel._cache import jit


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


@jit
def harmonics(t, om, p, base, rates):
    """k(t), F_e(t) and, when ``rates``, k'(t) and F_e'(t) (else 0) from one sine and cosine.

    Harmonic j comes from the angle-addition recurrence, and the phases are
    folded into the packed amplitudes (alpha cos phi, alpha sin phi), so that
    cos(j Omega t + phi) = cos(j Omega t) cos phi - sin(j Omega t) sin phi.
    The field needs no rates: only the sensitivity source and the force
    extrema ask for them.
    """
    c1 = math.cos(om * t)
    s1 = math.sin(om * t)
    nk = int(p[base])
    ie = base + 1 + 2 * nk
    ne = int(p[ie])
    k = 1.0
    dk = 0.0
    fe = 0.0
    dfe = 0.0
    cj, sj = c1, s1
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
        cj, sj = cj * c1 - sj * s1, sj * c1 + cj * s1
    return k, dk, fe, dfe


@jit
def omega_derivatives(t, tg0, om, p, base):
    """k(t), F_e(t) and their derivatives with respect to Omega at global time tg0 + t.

    The forcing depends on Omega tau, so d/dOmega = (tau / Omega) d/dtau,
    and F_e carries the (j Omega)^2 factor too.
    """
    k, dk, fe, dfe = harmonics(t, om, p, base, True)
    tau = tg0 + t
    return k, dk * tau / om, fe, 2.0 * fe / om + dfe * tau / om
