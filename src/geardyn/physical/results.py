"""A map's results in SI units: the variables a ``--gear`` map store adds per point.

From the dimensionless map (dlc, rms and the contact coordinate's minimum,
maximum and mean per point) and the pair's scales (docs/physical.md
section 4):

| variable | SI | from |
|---|---|---|
| ``mesh_force_max`` (N) | peak elastic mesh force max k_m k(t) f(y3, b_h) | DLC fm k_m L |
| ``kv`` (1) | dynamic factor: that peak over the static mesh force F_m | DLC |
| ``dte_pp`` (m) | peak-to-peak of the DTE y3 | (x5_max - x5_min) L |
| ``dte_rms`` (m) | RMS of the DTE about its mean (not ``dte_rms_total``) | sqrt(rms^2 - mean^2) L |
| ``att_kv`` (1) | a census map's K_v of each attractor (dims sweep, y, x, attractor) | att_dlc |

The DTE y3 = L x5 is the relative displacement along the line of action: in contact
on the drive flanks it is the half backlash b_h plus the elastic mesh deflection, so its
mean includes b_h. `dte_quantities` names every DTE quantity of a point once, for the map
store and for ``point``: ``dte_rms`` is always about the mean.

fm is the map's own (its axis when the map has a torque axis, else the
value it was computed with), so a map whose options override the file's
load is converted at the load it was computed at. None of these depends on
the length scale L (a test changes it). The RMS about the mean loses
relative accuracy as (mean / RMS about the mean)^2 x 1e-16 (a difference of squares).
"""

from __future__ import annotations

import json

import numpy as np

#: name -> (long_name, CF units) of the variables `gear_map_variables` makes.
VARIABLES = {
    "mesh_force_max": ("peak dynamic mesh force (elastic part k_m k(t) f(y3, b_h))", "N"),
    "kv": ("dynamic factor K_v: peak dynamic over static mesh force", "1"),
    "dte_pp": ("peak-to-peak dynamic transmission error y3", "m"),
    "dte_rms": ("RMS of the dynamic transmission error y3 about its mean (the mean, which includes the "
                "half backlash, removed)", "m"),
    "att_kv": ("dynamic factor K_v of the attractor: its peak dynamic over the static mesh force", "1"),
}
#: long_name of each physical coordinate of a map store.
COORD_NAMES = {"speed_rpm": "pinion speed", "backlash_um": "half backlash along the line of action",
               "torque_nm": "pinion torque"}


#: name -> meaning of each DTE quantity of `dte_quantities` (all in m).
DTE_QUANTITIES = {
    "dte_mean": "mean of the DTE y3 (the relative displacement x5 L: includes the half backlash b_h)",
    "dte_min": "minimum of y3", "dte_max": "maximum of y3",
    "dte_pp": "peak to peak of y3",
    "dte_rms": "RMS of y3 about its mean",
    "dte_rms_total": "RMS of y3 itself, the mean included (sqrt(dte_mean^2 + dte_rms^2))",
    "mesh_deflection_mean": "mean of y3 - b_h: the mean elastic mesh deflection while the drive flanks "
                            "stay in contact (the static deflection F_m / k_m plus the mean dynamic part)",
}


def dte_quantities(rms, mean, contact_min, contact_max, length: float, half_backlash: float) -> dict:
    """The DTE quantities of `DTE_QUANTITIES` in m from the dimensionless metrics of x5.

    ``rms``, ``mean``, ``contact_min``, ``contact_max`` are x5's (numbers or arrays), ``length``
    is L and ``half_backlash`` b_h in m. The RMS about the mean is a difference of squares,
    clipped at 0.
    """
    variance = np.maximum(rms ** 2 - mean ** 2, 0.0)
    return {"dte_mean": mean * length, "dte_min": contact_min * length, "dte_max": contact_max * length,
            "dte_pp": (contact_max - contact_min) * length, "dte_rms": np.sqrt(variance) * length,
            "dte_rms_total": rms * length, "mesh_deflection_mean": mean * length - half_backlash}


def _parameter(ds, name: str):
    """A parameter of the map per point: its grid coordinate when it is an axis, else the stored value."""
    if name in ds.dims:
        return ds[name]
    return json.loads(ds.attrs["params"])[name]


def static_force(ds, scales):
    """F_m = fm k_m L in N: a number, or an array along a torque (fm) axis."""
    return _parameter(ds, "fm") * scales.force


def gear_map_variables(ds, scales) -> dict:
    """The SI variables of a map Dataset (dims sweep, y, x) as xarray DataArrays with CF attributes.

    ``scales`` is the pair's `geardyn.physical.gearpair.Scales`. Points not computed
    (NaN) stay NaN; kv is NaN where the static force is 0.
    """
    L = scales.length
    static = static_force(ds, scales)
    force = ds["dlc"] * static
    with np.errstate(invalid="ignore", divide="ignore"):
        kv = force / static if np.all(np.asarray(static) != 0) else force * np.nan
        dte = dte_quantities(ds["rms"], ds["contact_mean"], ds["contact_min"], ds["contact_max"], L, 0.0)
    out = {"mesh_force_max": force, "kv": kv, "dte_pp": dte["dte_pp"], "dte_rms": dte["dte_rms"]}
    if "att_dlc" in ds:        # a census map: the same force metric per attractor (point --all's DLC)
        with np.errstate(invalid="ignore", divide="ignore"):
            out["att_kv"] = (ds["att_dlc"] * static) / static if np.all(np.asarray(static) != 0) \
                else ds["att_dlc"] * np.nan
    for name, value in out.items():
        value.attrs = {"long_name": VARIABLES[name][0], "units": VARIABLES[name][1]}
        out[name] = value.transpose(*ds["att_dlc" if name.startswith("att_") else "dlc"].dims)
    return out
