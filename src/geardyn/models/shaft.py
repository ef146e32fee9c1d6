"""The gear pair behind a flexible input shaft: 4 states, one backlash (docs/models.md).

A motor turning at constant speed drives the pinion through a torsionally
flexible shaft; the pinion meshes with the gear, which carries the load.
With q the shaft twist and x the mesh deflection (both along the line of
action, over the length scale) and F = k(tau) f(x, b) + 2 z33 x' the mesh
force over the mesh's modal mass,

    q'' = -ws^2 q - 2 zs ws q' + gamma F
    x'' =  ws^2 q + 2 zs ws q' - F + (1 - gamma) fm + F_e(tau)

where gamma = m_e / m_p (the mesh's equivalent mass over the pinion's,
0 <= gamma < 1, so 1 - gamma = m_e / m_g), ws the shaft's frequency with
the pinion over the mesh's natural frequency, zs its damping ratio. At rest
the shaft and the mesh carry the same load: f(x, b) = fm, ws^2 q = gamma fm.
One switching surface pair, x = +-b, the contact surface of the metrics.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from geardyn.errors import ParameterError
from geardyn.models import Model, Surface, _shaft_field
from geardyn.models.params import DESCRIPTIONS, GearParams, ModelParams

_SHARED = GearParams()
_SLOTS = {"z33": _shaft_field.Z33, "fm": _shaft_field.FM, "b": _shaft_field.B,
          "omega": _shaft_field.OMEGA, "ws": _shaft_field.WS, "zs": _shaft_field.ZS,
          "gamma": _shaft_field.GAMMA}


@dataclass(frozen=True, slots=True)
class ShaftParams(ModelParams):
    """Dimensionless parameters of the pair behind a flexible input shaft (``--model shaft``).

    The states are the shaft twist q, its rate w, the mesh deflection x and its rate v
    (docs/models.md). The mesh symbols mean what they mean in `GearParams` and have
    its defaults, but Omega = 1.0 (near the coupled mesh mode). Passing these
    parameters to any function of geardyn selects this model.

    Parameters
    ----------
    z33 : float
        Mesh damping ratio.
    fm : float
        Mean load on the mesh, carried by the shaft too.
    b : float
        Mesh backlash, half the gap.
    omega : float
        Mesh frequency ratio Omega = mesh frequency / natural frequency of the mesh.
    ws : float
        Shaft frequency ratio: sqrt(shaft stiffness / pinion mass) / natural frequency.
    zs : float
        Damping ratio of the shaft.
    gamma : float
        Mass ratio m_e / m_p of the mesh's equivalent mass to the pinion's, in [0, 1).
    alpha, phi, fah, psi : tuple of float
        The mesh-stiffness and transmission-error harmonics, as in `GearParams`.

    Raises
    ------
    ParameterError
        A value outside its domain.

    Examples
    --------
    >>> from geardyn import ShaftParams, find_attractor
    >>> att = find_attractor(ShaftParams())
    >>> att.label, round(att.metrics.dlc, 6)
    ('2/1', 4.110935)
    """

    z33: float = _SHARED.z33
    fm: float = _SHARED.fm
    b: float = _SHARED.b
    omega: float = 1.0
    ws: float = 0.5
    zs: float = 0.02
    gamma: float = 0.5
    alpha: tuple[float, ...] = _SHARED.alpha
    phi: tuple[float, ...] = _SHARED.phi
    fah: tuple[float, ...] = _SHARED.fah
    psi: tuple[float, ...] = _SHARED.psi
    SLOTS: ClassVar[dict] = _SLOTS
    NON_NEGATIVE: ClassVar[tuple] = ("z33", "b", "zs")

    def _check(self) -> None:
        if self.ws <= 0:
            raise ParameterError(f"ws must be > 0 (a shaft without stiffness carries no load), got {self.ws!r}")
        if not 0 <= self.gamma < 1:
            raise ParameterError(f"gamma = m_e / m_p must be in [0, 1), got {self.gamma!r}")

    @property
    def trace(self) -> float:
        """Trace of the Jacobian, the same in every region."""
        return -2.0 * (self.zs * self.ws + self.z33)


def static_equilibrium(p: ShaftParams) -> np.ndarray:
    """Rest under the mean load in drive-side contact: f(x, b) = fm, ws^2 q = gamma fm."""
    return np.array([p.gamma * p.fm / p.ws ** 2, 0.0, p.b + p.fm, 0.0])


def census_box(p: ShaftParams) -> tuple[np.ndarray, np.ndarray]:
    """The census box of the shaft model.

    The mesh as in every model (x in [-(b + 4.5 fm), b + 7 fm], v in [-5 fm, 5 fm]); the
    shaft twist at rest +- 5 fm gamma / ws^2 and its rate +- 5 fm gamma / ws, the twist a
    mesh force swing of 5 fm gives through the shaft (and at least 5 fm each).
    """
    eq = static_equilibrium(p)
    twist = 5.0 * p.fm * max(p.gamma / p.ws ** 2, 1.0)
    rate = 5.0 * p.fm * max(p.gamma / p.ws, 1.0)
    lo = np.array([eq[0] - twist, -rate, -(p.b + 4.5 * p.fm), -5.0 * p.fm])
    hi = np.array([eq[0] + twist, rate, p.b + 7.0 * p.fm, 5.0 * p.fm])
    return lo, hi


MODEL = Model(
    name="shaft",
    description="gear pair behind a flexible input shaft: twist q, mesh x, backlash b",
    state_names=("q", "w", "x", "v"),
    params_class=ShaftParams,
    slots=_SLOTS,
    surfaces=(Surface("x", 2, 3, "b", "mesh"),),
    contact=0,
    load="fm",
    exact_sensitivity=("b", "omega"),
    static_equilibrium=static_equilibrium,
    liouville_rate=lambda p: p.trace,
    tangent_seed=(0.3, -0.5, 0.6, -0.4),
    compiled=_shaft_field,
    descriptions={**{k: DESCRIPTIONS[k] for k in ("z33", "alpha", "phi", "fah", "psi")},
                  "fm": "mean load on the mesh, carried by the shaft too",
                  "b": "mesh backlash, half the gap",
                  "omega": "mesh frequency ratio Omega = mesh frequency / natural frequency of the mesh",
                  "ws": "shaft frequency ratio: sqrt(shaft stiffness / pinion mass) / natural frequency",
                  "zs": "damping ratio of the shaft",
                  "gamma": "mass ratio m_e / m_p of the mesh's equivalent mass to the pinion's, in [0, 1)"},
    census_box=census_box,
)
