"""Labelled results on disk (xarray): bifurcation-diagram branches and sweeps.

A diagram is written as one Dataset: dimension ``point`` runs over every
continuation point of every branch (``branch`` says which), ``section`` over
the section points of an orbit (padded with NaN to the longest period), and
``sample``/``record`` over the brute-force sweeps, ``bifurcation`` over the
bifurcation points (with ``bifurcation_located`` and the residual of the
defining condition); a train's diagram adds each mesh's metrics over ``(point,
mesh)`` (``mesh_dc1``, ... as a train's map store). Every parameter and the bifurcation list are
attributes too, so the file says how it was made; every variable has a CF
``long_name`` and ``units`` ("1": the model is nondimensional). ``.nc``
writes NetCDF-4 (h5netcdf), ``.csv`` one row per continuation point.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from geardyn import __version__, models
from geardyn.analyses.diagram import Diagram
from geardyn.errors import GeardynError
from geardyn.store.schema import UNITS, long_name

_METRICS = ("impact", "dc1", "dc2", "dlc", "rms", "contact_min", "contact_max")
def diagram_dataset(d: Diagram):
    import xarray as xr

    branch_ids, rows = [], []
    longest = max((b.period for b in d.branches), default=1)
    cols = {k: [] for k in ("value", "stable", "max_multiplier", *_METRICS)}
    sec = []
    states = []
    mult = []
    for b in d.branches:
        n = len(b.points)
        branch_ids += [b.index] * n
        rows += [b.period] * n
        cols["value"].append(b.column("values"))
        cols["stable"].append(b.column("stable"))
        cols["max_multiplier"].append(b.column("max_multiplier"))
        for m in _METRICS:
            cols[m].append(b.column(m))
        s = np.full((n, longest), np.nan)
        s[:, : b.period] = b.column("section_contact")
        sec.append(s)
        states.append(b.column("states"))
        mult.append(b.column("multipliers"))
    cat = lambda xs, shape: np.concatenate(xs) if xs else np.empty(shape)  # noqa: E731
    n = models.of(d.params).dimension
    mu = cat(mult, (0, n))
    data = {
        "branch": (("point",), np.array(branch_ids, dtype=int)),
        "period": (("point",), np.array(rows, dtype=int)),
        d.parameter: (("point",), cat(cols["value"], (0,))),
        "stable": (("point",), cat(cols["stable"], (0,)).astype(bool)),
        "max_multiplier": (("point",), cat(cols["max_multiplier"], (0,))),
        "section_contact": (("point", "section"), cat(sec, (0, longest))),
        "state": (("point", "component"), cat(states, (0, n))),
        "multiplier_re": (("point", "multiplier"), mu.real),
        "multiplier_im": (("point", "multiplier"), mu.imag),
    }
    for key, field, dtype in (("type", "type", str), (d.parameter, "value", float),
                              ("period", "period", int), ("branch", "branch", int),
                              ("located", "located", bool), ("residual", "residual", float)):
        data[f"bifurcation_{key}"] = (("bifurcation",),
                                      np.array([getattr(f, field) for f in d.bifurcations], dtype=dtype))
    for m in _METRICS:
        data[m] = (("point",), cat(cols[m], (0,)))
    for sw in d.sweeps:
        pre = f"brute_{sw.direction}"
        data[f"{pre}_{d.parameter}"] = ((f"{pre}_sample",), sw.values)
        data[f"{pre}_section_contact"] = ((f"{pre}_sample", "record"), sw.section_contact)
        data[f"{pre}_period"] = ((f"{pre}_sample",), sw.period)
        for m in ("impact", "dc1", "dc2", "dlc", "rms"):
            data[f"{pre}_{m}"] = ((f"{pre}_sample",), getattr(sw, m))
    attrs = {"geardyn_version": __version__, "parameter": d.parameter,
             "range": [d.lo, d.hi],
             "params": json.dumps(d.params.as_dict()),
             "bifurcations": json.dumps([b.record() for b in d.bifurcations]),
             "branch_ends": json.dumps({b.index: b.end for b in d.branches}),
             "branch_parents": json.dumps({b.index: b.parent for b in d.branches})}
    model = models.of(d.params)
    coords = {"component": list(model.state_names)}
    for name, values in d.meshes.items():      # a train's: every mesh along the mesh dimension
        data[name] = (("point", "mesh"), values)
        coords["mesh"] = list(model.meshes)
    ds = xr.Dataset(data, coords=coords, attrs={**attrs, "model": model.name})
    for name, var in ds.variables.items():
        var.attrs.update(long_name=_long_name(name, d.parameter, model), units=UNITS.get(name, "1"))
    return ds


def _long_name(name: str, parameter: str, model) -> str:
    if name == parameter:
        return f"continued parameter {parameter}"
    if name == f"bifurcation_{parameter}":
        return f"continued parameter {parameter} at the bifurcation"
    if name.startswith("brute_"):
        direction, rest = name[len("brute_"):].split("_", 1)
        what = "sample index" if rest == "sample" else _long_name(rest, parameter, model)
        return f"brute-force sweep {direction}: {what}"
    return long_name(name, model)


def save_diagram(d: Diagram, path: str | Path) -> Path:
    path = Path(path)
    if path.suffix not in (".nc", ".csv"):
        raise GeardynError(f"--out: use a .nc (NetCDF) or .csv file, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = diagram_dataset(d)
    if path.suffix == ".nc":
        from geardyn.store.mapstore import to_netcdf
        to_netcdf(ds, path)
    else:
        flat = ds[[v for v in ds.data_vars if ds[v].dims == ("point",)]].to_dataframe()
        for j in range(ds.sizes["section"]):
            flat[f"section_contact_{j}"] = ds["section_contact"].values[:, j]
        for name in d.meshes:       # a train's mesh columns, one per mesh (a CSV is flat)
            for m, mesh in enumerate(ds["mesh"].values):
                flat[f"{name}_{mesh}"] = ds[name].values[:, m]
        flat.to_csv(path, index=False)
    return path
