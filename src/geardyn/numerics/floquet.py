"""Floquet analysis of a periodic orbit from its monodromy matrix (docs/model.md section 4)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: A multiplier counts as real when its imaginary part is below this (relative).
REAL_TOL = 1e-9
#: The leading multiplier is called critical when its modulus exceeds 1 - CRITICAL_BAND.
CRITICAL_BAND = 1e-2


@dataclass(frozen=True, slots=True)
class Floquet:
    """Floquet multipliers sorted by decreasing modulus, with stability and critical kind.

    Parameters
    ----------
    multipliers : ndarray
        The multipliers, by decreasing modulus.

    Attributes
    ----------
    moduli : ndarray
        Their moduli.
    leading : complex
        The multiplier of largest modulus.
    max_modulus : float
        Its modulus.
    stable : bool
        Whether every multiplier lies inside the unit circle.
    kind : str
        How the leading multiplier would cross (or has crossed) the unit circle:
        "PD" (real, negative), "SN" (real, positive), "NS" (complex pair).
    critical : str or None
        That kind when the leading modulus is within CRITICAL_BAND of the unit
        circle or outside it, else None.
    """

    multipliers: np.ndarray
    moduli: np.ndarray = field(init=False, repr=False, compare=False)   # |multipliers|, once
    max_modulus: float = field(init=False, repr=False, compare=False)   # the largest modulus

    def __post_init__(self):
        moduli = np.abs(self.multipliers)
        object.__setattr__(self, "moduli", moduli)
        object.__setattr__(self, "max_modulus", float(moduli[0]))

    @property
    def leading(self) -> complex:
        """The multiplier of largest modulus."""
        return complex(self.multipliers[0])

    @property
    def stable(self) -> bool:
        """Whether every multiplier lies inside the unit circle."""
        return self.max_modulus < 1.0

    @property
    def kind(self) -> str:
        """How the leading multiplier crosses the unit circle: "PD", "SN" or "NS"."""
        return multiplier_kind(self.leading)

    @property
    def critical(self) -> str | None:
        """The kind when the leading modulus is within CRITICAL_BAND of 1 or above, else None."""
        return self.kind if self.max_modulus > 1.0 - CRITICAL_BAND else None


def multiplier_kind(mu: complex) -> str:
    """"PD", "SN" or "NS": the bifurcation a multiplier signals on the unit circle."""
    if abs(mu.imag) <= REAL_TOL * max(1.0, abs(mu)):
        return "PD" if mu.real < 0 else "SN"
    return "NS"


def floquet(monodromy: np.ndarray) -> Floquet:
    """Floquet multipliers of an (n, n) monodromy matrix, by decreasing modulus.

    Ties in modulus (a complex pair) put the positive imaginary part first, so
    the order is reproducible.

    Parameters
    ----------
    monodromy : ndarray, shape (n, n)
        The monodromy matrix of a periodic orbit.

    Returns
    -------
    Floquet
        The multipliers, their moduli, stability and critical kind.

    Examples
    --------
    >>> import numpy as np
    >>> from geardyn import floquet
    >>> f = floquet(np.diag([0.5, -1.2]))
    >>> f.multipliers, f.stable, f.kind, f.critical
    (array([-1.2,  0.5]), False, 'PD', 'PD')
    """
    mu = np.linalg.eigvals(np.asarray(monodromy, dtype=float))
    order = np.lexsort((-mu.imag, -np.abs(mu).round(12)))
    return Floquet(mu[order])
