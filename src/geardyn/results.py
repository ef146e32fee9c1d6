"""Labelled results on disk (xarray): bifurcation-diagram branches and sweeps.

A diagram is written as one Dataset: dimension ``point`` runs over every
continuation point of every branch (``branch`` says which), ``section`` over
the section points of an orbit (padded with NaN to the longest period), and
``sample``/``record`` over the brute-force sweeps. Every parameter and the
bifurcation list are attributes, so the file says how it was made. ``.nc``
writes NetCDF-4 (h5netcdf), ``.csv`` one row per continuation point.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from geardyn import __version__, models
from geardyn.diagram import Diagram
from geardyn.errors import GeardynError

_METRICS = ("impact", "dc1", "dc2", "dlc", "rms", "x5_min", "x5_max")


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
        s[:, : b.period] = b.column("section_x5")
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
        "section_x5": (("point", "section"), cat(sec, (0, longest))),
        "state": (("point", "component"), cat(states, (0, n))),
        "multiplier_re": (("point", "multiplier"), mu.real),
        "multiplier_im": (("point", "multiplier"), mu.imag),
    }
    for m in _METRICS:
        data[m] = (("point",), cat(cols[m], (0,)))
    for sw in d.sweeps:
        pre = f"brute_{sw.direction}"
        data[f"{pre}_{d.parameter}"] = ((f"{pre}_sample",), sw.values)
        data[f"{pre}_section_x5"] = ((f"{pre}_sample", "record"), sw.section_x5)
        data[f"{pre}_period"] = ((f"{pre}_sample",), sw.period)
        for m in ("impact", "dc1", "dc2", "dlc", "rms"):
            data[f"{pre}_{m}"] = ((f"{pre}_sample",), getattr(sw, m))
    attrs = {"geardyn_version": __version__, "parameter": d.parameter,
             "range": [d.lo, d.hi],
             "params": json.dumps(d.params.as_dict()),
             "bifurcations": json.dumps([b.record() for b in d.bifurcations]),
             "branch_ends": json.dumps({b.index: b.end for b in d.branches}),
             "branch_parents": json.dumps({b.index: b.parent for b in d.branches})}
    return xr.Dataset(data, attrs=attrs)


def save_diagram(d: Diagram, path: str | Path) -> Path:
    path = Path(path)
    if path.suffix not in (".nc", ".csv"):
        raise GeardynError(f"--out: use a .nc (NetCDF) or .csv file, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = diagram_dataset(d)
    if path.suffix == ".nc":
        ds.to_netcdf(path, engine="h5netcdf")
    else:
        flat = ds[[v for v in ds.data_vars if ds[v].dims == ("point",)]].to_dataframe()
        for j in range(ds.sizes["section"]):
            flat[f"section_x5_{j}"] = ds["section_x5"].values[:, j]
        flat.to_csv(path, index=False)
    return path
