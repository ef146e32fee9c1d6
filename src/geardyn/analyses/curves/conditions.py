"""The defining conditions of the curves: bordered determinants, the second compound, grazing tests."""

from __future__ import annotations

import functools
import re

import numpy as np

from geardyn import models
from geardyn.analyses.bifurcations import grazing_table
from geardyn.errors import GeardynError


#: A grazing test name of `geardyn.analyses.bifurcations.grazing_table`: surface, extremum, sign, clearance.
_TEST_NAME = re.compile(r"^(.+)(min|max)([+-])(\w+)$")


def grazing_surface(test: str) -> str:
    """The surface of a grazing test name: "x5min-b" (x5 - b = 0) touches "+b", "x5min+b" "-b"."""
    m = _TEST_NAME.match(test)
    if m is None:
        raise GeardynError(f"not a grazing test name: {test!r} (e.g. 'x5min-b')")
    return ("+" if m.group(3) == "-" else "-") + m.group(4)


def _grazing_slot(test: str, model: models.Model) -> tuple[int, float, str]:
    """(statistics slot, sign, clearance name) of a grazing test of ``model``, e.g. "x5min-b"."""
    for name, slot, sign, q, _ in grazing_table(model):
        if name == test:
            return slot, float(sign), model.surfaces[q].clearance
    example = grazing_table(model)[0][0]
    raise GeardynError(f"not a grazing test name of the {model.name} model: {test!r} (e.g. {example!r})")


@functools.cache
def _pairs(n: int) -> np.ndarray:
    """(n (n - 1) / 2, 2): the index pairs i < j, in the order of the second compound's rows."""
    return np.array([(i, j) for i in range(n) for j in range(i + 1, n)], dtype=int).reshape(-1, 2)


def _antisymmetric(vec: np.ndarray, n: int) -> np.ndarray:
    """The antisymmetric n x n matrix whose (i, j), i < j, entries are ``vec`` in `_pairs` order
    (a vector of the second compound's space as a 2-form)."""
    out = np.zeros((n, n))
    pairs = _pairs(n)
    out[pairs[:, 0], pairs[:, 1]] = vec
    out[pairs[:, 1], pairs[:, 0]] = -vec
    return out


def _unit(size: int, k: int) -> np.ndarray:
    e = np.zeros(size)
    e[k] = 1.0
    return e


def second_compound(M: np.ndarray) -> np.ndarray:
    """The n (n - 1) / 2 square second compound matrix of an n x n matrix (eigenvalues
    mu_i mu_j, i < j); for n = 2 it is [[det M]]."""
    pairs = _pairs(len(M))
    i, j = pairs[:, 0], pairs[:, 1]
    return M[i][:, i] * M[j][:, j] - M[i][:, j] * M[j][:, i]


def bordered(A: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(g, v, w): [[A, b], [c^T, 0]] [v; g] = [0; 1] and the transposed system for w."""
    m = A.shape[0]
    K = np.zeros((m + 1, m + 1))
    K[:m, :m], K[:m, m], K[m, :m] = A, b, c
    rhs = np.zeros(m + 1)
    rhs[m] = 1.0
    right = np.linalg.solve(K, rhs)
    left = np.linalg.solve(K.T, rhs)
    return float(right[m]), right[:m], left[:m]


def _condition_matrix(kind: str, M: np.ndarray) -> np.ndarray:
    if kind == "PD":
        return M + np.eye(len(M))
    if kind == "SN":
        return M - np.eye(len(M))
    C = second_compound(M)
    return C - np.eye(len(C))


def critical_borders(kind: str, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Borders (b, c): the left and right singular vectors of the smallest singular value of A."""
    U, _, Vt = np.linalg.svd(_condition_matrix(kind, M))
    return U[:, -1].copy(), Vt[-1].copy()


def critical_pair_discriminant(mu: np.ndarray) -> tuple[float, float]:
    """(Re (mu_a - mu_b)^2, Re mu_a) of the pair whose product is nearest 1.

    The first is negative for a complex pair and positive for a real pair:
    it changes sign where the pair meets the real axis (1:1 resonance at
    +1, 1:2 at -1 on the unit circle).
    """
    pairs = _pairs(len(mu))
    prod = mu[pairs[:, 0]] * mu[pairs[:, 1]]
    a, b = pairs[int(np.argmin(np.abs(prod - 1.0)))]
    return float(((mu[a] - mu[b]) ** 2).real), float(mu[a].real)

