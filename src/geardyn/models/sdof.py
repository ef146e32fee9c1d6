"""The single-degree-of-freedom gear pair with backlash (rigid bearings; docs/models.md).

x'' + 2 z33 x' + k(tau) f(x, b) = fm + sum_j fah_j (j Omega)^2 cos(j Omega tau + psi_j),
k(tau) = 1 + sum_j alpha_j cos(j Omega tau + phi_j),

the classical torsional model: the mesh equation of the 6-state model with
the bearings held rigid (x1 = x3 = 0). States (x, x'); one switching surface
pair, x = +-b, the contact surface of the metrics. Its natural frequency is 1
(k = 1), so its primary resonance lies near Omega = 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from geardyn.models import Model, Surface, _sdof_field
from geardyn.models.params import DESCRIPTIONS, GearParams, ModelParams

#: The 6-state model's defaults, which are this model's for the symbols they share.
_SHARED = GearParams()
_SLOTS = {"z33": _sdof_field.Z33, "fm": _sdof_field.FM, "b": _sdof_field.B,
          "omega": _sdof_field.OMEGA}


@dataclass(frozen=True, slots=True)
class SdofParams(ModelParams):
    """Dimensionless parameters of the single-degree-of-freedom model; defaults those of the 6-state model.

    The model is x'' + 2 z33 x' + k(tau) f(x, b) = fm + sum_j fah_j (j Omega)^2
    cos(j Omega tau + psi_j) (docs/models.md). Passing these parameters to any
    function of geardyn selects this model.

    Parameters
    ----------
    z33 : float
        Mesh damping ratio.
    fm : float
        Mean load.
    b : float
        Half backlash.
    omega : float
        Mesh frequency ratio (the natural frequency is 1).
    alpha, phi, fah, psi : tuple of float
        The mesh-stiffness and transmission-error harmonics, as in `GearParams`.

    Raises
    ------
    ParameterError
        A value outside its domain.

    Examples
    --------
    >>> from geardyn import SdofParams, find_attractor
    >>> find_attractor(SdofParams(omega=0.9)).label
    '2/1'
    """

    z33: float = _SHARED.z33
    fm: float = _SHARED.fm
    b: float = _SHARED.b
    omega: float = _SHARED.omega
    alpha: tuple[float, ...] = _SHARED.alpha
    phi: tuple[float, ...] = _SHARED.phi
    fah: tuple[float, ...] = _SHARED.fah
    psi: tuple[float, ...] = _SHARED.psi
    SLOTS: ClassVar[dict] = _SLOTS
    NON_NEGATIVE: ClassVar[tuple] = ("z33", "b")

    @property
    def trace(self) -> float:
        """Trace of the Jacobian, the same in every region."""
        return -2.0 * self.z33


def static_equilibrium(p: SdofParams) -> np.ndarray:
    """Rest under the mean load in drive-side contact: k = 1, f(x, b) = fm."""
    return np.array([p.b + p.fm, 0.0])


MODEL = Model(
    name="sdof",
    description="single-degree-of-freedom gear pair with backlash b (rigid bearings)",
    state_names=("x", "v"),
    params_class=SdofParams,
    slots=_SLOTS,
    surfaces=(Surface("x", 0, 1, "b", "mesh"),),
    contact=0,
    load="fm",
    exact_sensitivity=("b", "omega"),
    static_equilibrium=static_equilibrium,
    liouville_rate=lambda p: p.trace,
    tangent_seed=(0.6, -0.8),
    compiled=_sdof_field,
    descriptions={**{k: DESCRIPTIONS[k] for k in ("z33", "fm", "omega", "alpha", "phi", "fah", "psi")},
                  "b": "mesh backlash, half the gap"},
)
