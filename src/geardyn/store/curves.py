"""Two-parameter curves on disk: the Dataset of `geardyn.analyses.curves` results (NetCDF), its JSON form."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from geardyn import __version__, models
from geardyn.analyses.curves import Curve
from geardyn.errors import GeardynError
from geardyn.models.params import GearParams
from geardyn.store.schema import parameter_long_name


def curves_dataset(curves: list[Curve], params: GearParams, names, box, notes=()):
    """Curves as a Dataset: dimensions ``curve``, ``point`` (NaN-padded), ``codim2``, ``component``."""
    import xarray as xr

    model = models.of(params)
    contact = model.surfaces[model.contact]
    m = max((len(c.points) for c in curves), default=0)
    nc = len(curves)
    lam = np.full((2, nc, m), np.nan)
    state = np.full((nc, m, model.dimension), np.nan)
    for i, c in enumerate(curves):
        k = len(c.points)
        lam[:, i, :k] = c.parameters().T
        state[i, :k] = c.states()
    rows = [(i, q) for i, c in enumerate(curves) for q in c.codim2]
    units = "1"
    data = {
        names[0]: (("curve", "point"), lam[0], {"long_name": parameter_long_name(names[0], model),
                                                 "units": units}),
        names[1]: (("curve", "point"), lam[1], {"long_name": parameter_long_name(names[1], model),
                                                 "units": units}),
        "state": (("curve", "point", "component"), state,
                  {"long_name": f"section point x(0) of the orbit ({', '.join(model.state_names)})",
                   "units": units}),
        "type": (("curve",), np.array([c.kind for c in curves], dtype="<U8"),
                 {"long_name": "bifurcation type: PD, SN (fold), NS or grazing"}),
        "period": (("curve",), np.array([c.period for c in curves], dtype=np.int64),
                   {"long_name": "period of the orbit in forcing periods", "units": units}),
        # the names as long as the model's (a train's surfaces are "mesh.stage2", "+b_stage2")
        "surface": (("curve",), _strings([c.surface for c in curves], 4),
                    {"long_name": f"grazed surface ({_surface_words(model)}); empty if not grazing"}),
        "grazed": (("curve",), _strings([_grazed(model, c.test) for c in curves], 8),
                   {"long_name": "what the grazed surface is: "
                                 + ", ".join(dict.fromkeys(s.description for s in model.surfaces))
                                 + "; empty if not grazing"}),
        "test": (("curve",), _strings([c.test or "" for c in curves], 8),
                 {"long_name": f"grazing condition, e.g. {contact.name}min-{contact.clearance}: "
                               f"min {contact.name} = {contact.clearance}"}),
        "npoints": (("curve",), np.array([len(c.points) for c in curves], dtype=np.int64),
                    {"long_name": "number of points of the curve", "units": units}),
        "end": (("curve",), np.array([" | ".join(c.ends) for c in curves], dtype="<U200"),
                {"long_name": "why the curve stops at its first and last point"}),
        "codim2_curve": (("codim2",), np.array([i for i, _ in rows], dtype=np.int64),
                         {"long_name": "curve on which the codimension-two point lies"}),
        "codim2_type": (("codim2",), np.array([q.type for _, q in rows], dtype="<U16"),
                        {"long_name": "codimension-two point: PD-grazing, SN-grazing, NS-grazing, "
                                      "R1, R2, cusp"}),
        f"codim2_{names[0]}": (("codim2",), np.array([q.z[-2] for _, q in rows], dtype=float),
                               {"long_name": parameter_long_name(names[0], model), "units": units}),
        f"codim2_{names[1]}": (("codim2",), np.array([q.z[-1] for _, q in rows], dtype=float),
                               {"long_name": parameter_long_name(names[1], model), "units": units}),
        "codim2_detail": (("codim2",), np.array([q.detail for _, q in rows], dtype="<U80"), {}),
    }
    if model.meshes:    # a train: which meshes impact along each curve (a PD curve is the whole train's)
        data["mesh_impact"] = (("curve", "point", "mesh"), _mesh_impacts(curves, params, names, m),
                               {"long_name": "impact state of the mesh on the curve's orbit (0 no impact, "
                                             "1 single-sided, 2 double-sided; -1 past the curve's end)",
                                "units": "1"})
    attrs = {"geardyn_version": __version__, "parameters": json.dumps(list(names)),
             "box": json.dumps([list(box[0]), list(box[1])]),
             "params": json.dumps(params.as_dict()), "notes": json.dumps(list(notes)),
             "model": model.name,
             "Conventions": "CF-1.8"}
    if model.meshes:    # a train's model name is a digest: its file (or its description) says which
        attrs["model_description"] = getattr(model, "source", "") or model.description
    coords = {"mesh": (("mesh",), np.array(list(model.meshes)), {"long_name": "mesh of the train"})} \
        if model.meshes else {}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def impacting_words(curves_ds, i: int) -> str:
    """A train's curve: " (stage1 impacting)", the meshes that impact somewhere along it ("" for a
    model without meshes, or a file without the record)."""
    if "mesh_impact" not in curves_ds:
        return ""
    hit = (np.asarray(curves_ds["mesh_impact"].values[i]) > 0).any(axis=0)
    names = [str(m) for m, h in zip(curves_ds["mesh"].values, hit) if h]
    return f" ({', '.join(names)} impacting)" if names else " (no mesh impacting)"


def _mesh_impacts(curves, params, names, width) -> np.ndarray:
    """(curves, width, meshes) impact state of each mesh at each curve point, from the extrema of its
    deflection that the point's grazing tests hold (min x_m -+ b_m, located by the kernel where the
    rate vanishes): 2 below -b_m, 1 below b_m, else 0; a mesh whose surface is not watched (no
    backlash, not the contact) is linear, 0."""
    model = models.of(params)
    out = np.full((len(curves), width, len(model.meshes)), -1, dtype=np.int8)
    for i, c in enumerate(curves):
        for k, cp in enumerate(c.points):
            at = dict(zip(names, (float(v) for v in cp.ev.z[-2:])))
            for q in range(len(model.meshes)):
                s = model.surfaces[q]
                b = at.get(s.clearance, float(getattr(params, s.clearance)))
                test = cp.tests.get(f"{s.name}min-{s.clearance}")      # min x_m - b_m
                low = None if test is None else test + b                # min x_m
                out[i, k, q] = 0 if low is None else (2 if low < -b or (b == 0 and low < 0) else
                                                     1 if low < b else 0)
    return out


def _strings(values, width: int) -> np.ndarray:
    """A string array at least ``width`` wide and as wide as its longest value (never cut)."""
    return np.array(values, dtype=f"<U{max([width, *map(len, values)])}")


def _grazed(model, test: str | None) -> str:
    """The description of the surface a grazing test watches ("mesh", "mesh stage2", "bearing 1")."""
    from geardyn.analyses.bifurcations import grazing_table
    if not test:
        return ""
    return next(model.surfaces[q].description for name, _, _, q, _ in grazing_table(model) if name == test)


def _surface_words(model) -> str:
    """E.g. "+b: x5 = b, -b: x5 = -b" for each switching surface of the model."""
    return "; ".join(f"+{s.clearance}: {s.name} = {s.clearance}, -{s.clearance}: {s.name} = -{s.clearance}"
                     for s in model.surfaces)


def curves_record(ds) -> dict:
    """The JSON form: {"curves": [{"type", "period", "surface", "grazed", "points", "codim2"}]}."""
    names = json.loads(ds.attrs["parameters"])
    out = []
    for i in range(ds.sizes["curve"]):
        k = int(ds["npoints"].values[i])
        pts = np.column_stack([ds[names[0]].values[i, :k], ds[names[1]].values[i, :k]])
        sel = np.flatnonzero(ds["codim2_curve"].values == i)
        out.append({"type": str(ds["type"].values[i]), "period": int(ds["period"].values[i]),
                    "surface": str(ds["surface"].values[i]),
                    "grazed": str(ds["grazed"].values[i]) if "grazed" in ds else "", "points": pts.tolist(),
                    "codim2": [{"type": str(ds["codim2_type"].values[q]),
                                names[0]: float(ds[f"codim2_{names[0]}"].values[q]),
                                names[1]: float(ds[f"codim2_{names[1]}"].values[q])} for q in sel],
                    "end": str(ds["end"].values[i])})
    return {"parameters": names, "curves": out}


def save_curves(ds, path) -> Path:
    """Write the curves: ``.nc`` NetCDF-4, ``.json`` the JSON form."""
    path = Path(path)
    if path.suffix not in (".nc", ".json"):
        raise GeardynError(f"--out: use a .nc (NetCDF) or .json file, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".nc":
        ds.to_netcdf(path, engine="h5netcdf")
    else:
        path.write_text(json.dumps(curves_record(ds)))
    return path


def load_curves(path):
    """Read curves written by ``geardyn curves --out FILE.nc`` as an xarray Dataset.

    Parameters
    ----------
    path : str or path-like
        The NetCDF file.

    Returns
    -------
    xarray.Dataset
        The curves, as `compute_curves` returns them.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from geardyn import GearParams, compute_curves, load_curves
    >>> from geardyn.store.curves import save_curves
    >>> cv = compute_curves(GearParams(), omega=(1.5, 1.56), b=(0.06, 0.12), max_period=1, seeds=1)
    >>> path = save_curves(cv, pathlib.Path(tempfile.mkdtemp()) / "curves.nc")
    >>> [str(t) for t in load_curves(path)["type"].values]
    ['PD']
    """
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise GeardynError(f"--curves: no such file {str(path)!r}")
    try:
        ds = xr.load_dataset(path, engine="h5netcdf")
    except Exception as exc:  # noqa: BLE001 - any unreadable file is the user's file problem
        raise GeardynError(f"--curves: {str(path)!r} is not a geardyn curves file ({exc})") from None
    if "type" not in ds or "parameters" not in ds.attrs:
        raise GeardynError(f"--curves: {str(path)!r} is not a geardyn curves file")
    return ds
