"""Undamped natural modes of a model's linear system in contact, from its linear field alone.

"In contact" is the region where every switching surface is closed: each
surface on the side of the static equilibrium, +1 where the equilibrium lies
between its clearances (a mesh in drive-side contact, each bearing clearance
taken up). There the kernel gives x' = A(tau) x + c(tau) (`linear_field`).
The mesh stiffness k(tau) enters A linearly, so the mean of A over the
forcing period is the system with the mean mesh stiffness; the mean is taken
from equally spaced samples, with two sample counts that must agree.

A model of second order in first-order form has a row x_i' = x_j for each
coordinate x_i (its rate x_j is another state); the rows of the rates read
x'' = -D x - G x'. Dropping G (the damping) leaves x'' = -D x with
D = M^-1 K in the model's coordinates, whatever they are: the eigenvalues
of D are the squared undamped natural frequencies, here in the kernel's time
unit (1 / omega_n for gear6, sdof and shaft: a frequency f is then the Omega
at which the fundamental mesh frequency meets it). The same definition as
`geardyn.models.train.natural_modes` (eigh of a train's K and M), from the
field instead of the matrices, so it serves every model of the registry.

The share of mode k's strain energy in the spring of surface q is
phi^T K_q phi / phi^T K phi = psi^H (D - D_q) phi / (lambda psi^H phi), with
D_q the system with surface q open (region 0), phi and psi the right and
left eigenvectors (psi = M phi): it needs no mass matrix. A mode whose
energy sits mostly in a mesh spring is a mesh mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.errors import GeardynError

#: Sample counts tried for the mean over a period, each with one more as a check (exact for a
#: trigonometric polynomial of degree below the count).
SAMPLES = (64, 512, 4096)


@dataclass(frozen=True)
class LinearModes:
    """The undamped modes of the linear system in contact (mean mesh stiffness, clearances closed)."""

    frequencies: np.ndarray          # (n,) ascending, angular, in the kernel's time unit
    shapes: np.ndarray               # (n, n): column k mode k over `coordinates`, largest entry +1
    coordinates: tuple[str, ...]     # the state names of the coordinates (not their rates)
    surfaces: tuple[str, ...]        # the surfaces' descriptions ("mesh", "bearing 1", ...)
    energy: np.ndarray               # (Q, n): share of mode k's strain energy in surface q's spring
    region: tuple[int, ...]          # the region in contact, one entry per surface

    def dominated_by(self, surface: int) -> int:
        """The mode with the largest share of its strain energy in ``surface``'s spring."""
        share = np.nan_to_num(self.energy[surface], nan=-1.0)
        return int(np.argmax(share))

    def coordinate_words(self, model) -> tuple[str, ...]:
        """Each coordinate as ``model``'s surfaces name it ("mesh x5", "bearing 1 x1"), else its name."""
        by_component = {model.state_names[s.component]: s.description for s in model.surfaces}
        return tuple(f"{by_component[c]} {c}" if c in by_component else c for c in self.coordinates)


def contact_region(params) -> tuple[int, ...]:
    """The region with every surface closed: the static equilibrium's, +1 where that is 0."""
    model = models.of(params)
    x = np.asarray(model.static_equilibrium(params), dtype=np.float64)
    reg, _ = model.kernel().regions(x, params.to_array())
    return tuple(int(r) if r != 0 else 1 for r in reg)


def contact_modes(params) -> LinearModes:
    """The undamped natural modes of ``params``' model in contact (module docstring)."""
    model = models.of(params)
    region = contact_region(params)
    regions = [region] + [region[:q] + (0,) + region[q + 1:] for q in range(len(region))]
    A = _period_mean(model, params, regions)
    coords, rates = _coordinates(model, A[0])
    D = [-a[np.ix_(rates, coords)] for a in A]
    lam, left, right = _eig(model, D[0])
    order = np.argsort(lam)
    lam, left, right = lam[order], left[:, order], right[:, order]
    energy = np.full((len(region), len(lam)), np.nan)
    scale = max(float(np.max(np.abs(lam))), 1e-300)
    for k in range(len(lam)):
        norm = lam[k] * (left[:, k].conj() @ right[:, k])
        if lam[k] <= 1e-12 * scale or abs(norm) == 0:
            continue                     # a free motion stores no strain energy
        for q in range(len(region)):
            energy[q, k] = float(np.real(left[:, k].conj() @ (D[0] - D[q + 1]) @ right[:, k] / norm))
    shapes = np.empty((len(lam), len(lam)))
    for k in range(len(lam)):
        col = right[:, k] / right[np.argmax(np.abs(right[:, k])), k]
        shapes[:, k] = col.real
    return LinearModes(np.sqrt(np.maximum(lam, 0.0)), shapes,
                       tuple(model.state_names[i] for i in coords),
                       tuple(s.description for s in model.surfaces), energy, region)


def _period_mean(model, params, regions) -> list[np.ndarray]:
    """The mean of A over one forcing period in each region, from two sample counts that agree."""
    kernel, p, period = model.kernel(), params.to_array(), float(params.period)
    regs = [np.asarray(r, dtype=np.int64) for r in regions]

    def mean(n):
        out = [np.zeros((model.dimension, model.dimension)) for _ in regs]
        for i in range(n):
            for o, r in zip(out, regs):
                o += kernel.linear_field(period * i / n, p, r)[0]
        return [o / n for o in out]

    for n in SAMPLES:
        a, b = mean(n), mean(n + 1)
        size = max(float(np.max(np.abs(m))) for m in a)
        if all(np.max(np.abs(x - y)) <= 1e-12 * max(size, 1.0) for x, y in zip(a, b)):
            return b
    raise GeardynError(f"model {model.name!r}: the mean of its linear field over a period does not "
                       f"settle with up to {SAMPLES[-1] + 1} samples")


def _coordinates(model, A: np.ndarray) -> tuple[list[int], list[int]]:
    """The coordinates x_i and their rates x_j: the rows of A that read x_i' = x_j."""
    n = A.shape[0]
    coords, rates = [], []
    for i in range(n):
        nz = np.flatnonzero(A[i])
        if len(nz) == 1 and abs(A[i, nz[0]] - 1.0) <= 1e-14:
            coords.append(i)
            rates.append(int(nz[0]))
    if 2 * len(coords) != n or set(coords) & set(rates) or len(set(rates)) != len(rates):
        raise GeardynError(f"model {model.name!r}: its linear field is not a second-order system "
                           "(a rate x' = v for each coordinate), so it has no undamped modes here")
    return coords, rates


def _eig(model, D: np.ndarray):
    """Eigenvalues (real, the squared frequencies) and left and right eigenvectors of D."""
    from scipy.linalg import eig

    w, left, right = eig(D, left=True, right=True)
    scale = max(float(np.max(np.abs(w))), 1e-300)
    if np.max(np.abs(w.imag)) > 1e-9 * scale or np.min(w.real) < -1e-9 * scale:
        raise GeardynError(f"model {model.name!r}: its stiffness in contact has eigenvalues {w} "
                           "(not real and non-negative): no undamped modes")
    return w.real, left, right
