"""The map figures: the I/P map (hue per impact state, shade per period) and the field maps."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path as MplPath

from geardyn import models
from geardyn.plots.palette import IMPACT_NAMES, IMPACTS, LONG_PERIOD, ip_class, label_look
from geardyn.plots.style import contact_names, fit_to_grid, map_axes, save, styled, sweep_words



# --------------------------------------------------------------------------- maps

_IMPACT_HEADERS = {imp: f"{imp}: {name}" for imp, name in IMPACT_NAMES.items()}
IP_LEGEND_TITLE = ("I/P = impact state / period.  Impact 0: the teeth never separate;  "
                   "1: they separate, no back-side contact;  2: back-side contact")
_CLASS_ORDER = ("QP", "CH", "?")


def _class_rank(cls: str) -> int:
    if cls.isdigit():
        return int(cls)
    return LONG_PERIOD + (_CLASS_ORDER.index(cls) + 1 if cls in _CLASS_ORDER else 0)


def ip_classes(labels) -> list[dict]:
    """The legend classes of the I/P labels present, in legend order: one dict each with
    ``key`` (impact, class), ``text``, ``labels`` (the I/P labels it holds), ``face``, ``hatch``
    and ``hatch_colour``. The look of a class is `geardyn.plots.palette.label_look`'s, the same
    in every map whatever else it holds."""
    groups: dict = {}
    for lab in sorted(set(np.asarray(labels).ravel())):
        groups.setdefault(ip_class(lab), []).append(lab)
    out = []
    for imp in sorted({k[0] for k in groups}, key=lambda i: (i not in IMPACTS, i == "", i)):
        for key in sorted((k for k in groups if k[0] == imp), key=lambda k: _class_rank(k[1])):
            look = label_look(groups[key][0])
            entry = {"key": key, "labels": groups[key], "hatch": look.hatch,
                     "hatch_colour": look.hatch_colour, "text": look.text, "face": look.face}
            if key[1].startswith("≥"):   # say which long periods the shade holds
                ns = sorted(int(lab.split("/")[1]) for lab in groups[key])
                entry["text"] += f" (P{ns[0]})" if len(ns) == 1 else f" (P{ns[0]}–P{ns[-1]})"
            out.append(entry)
    return out


def _cell_edges(c: np.ndarray) -> np.ndarray:
    """Cell edges around the grid centres ``c`` (midpoints, ends mirrored)."""
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def _cells_path(mask: np.ndarray, xe: np.ndarray, ye: np.ndarray) -> MplPath:
    """One compound path of the cells where ``mask`` (rows y, columns x) holds, row runs merged."""
    verts, codes = [], []
    for j, row in enumerate(mask):
        step = np.diff(np.concatenate([[0], row.astype(np.int8), [0]]))
        for a, e in zip(np.flatnonzero(step == 1), np.flatnonzero(step == -1)):   # cells a .. e-1
            x0, x1, y0, y1 = xe[a], xe[e], ye[j], ye[j + 1]
            verts += [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
            codes += [MplPath.MOVETO] + [MplPath.LINETO] * 3 + [MplPath.CLOSEPOLY]
    return MplPath(verts or [(0, 0)], codes or [MplPath.MOVETO])


def _legend_columns(classes):
    """Legend handles arranged one column per impact state, a bold header on top of each."""
    columns = {}
    for c in classes:
        header = _IMPACT_HEADERS.get(c["key"][0], "other")
        col = columns.setdefault(header, [(Patch(facecolor="none", edgecolor="none"), header)])
        col.append((Patch(facecolor=c["face"], hatch=c["hatch"],
                          edgecolor=c["hatch_colour"] or "0.6", lw=0.5), c["text"]))
    height = max((len(col) for col in columns.values()), default=0)
    handles, texts = [], []
    for col in columns.values():   # matplotlib fills legend columns top to bottom
        col = col + [(Patch(facecolor="none", edgecolor="none"), "")] * (height - len(col))
        handles += [h for h, _ in col]
        texts += [t for _, t in col]
    return handles, texts, len(columns), height


@styled
def draw_ip_map(part, title_sweep: str = ""):
    """The categorical I/P map of one sweep (a Dataset with ``label`` over (b, omega))."""
    (x_name, x_label), (y_name, y_label) = map_axes(part)
    om, bb = part[x_name].values, part[y_name].values
    labels = part["label"].values
    classes = ip_classes(labels)
    code = np.full(labels.shape, np.nan)
    for i, c in enumerate(classes):
        code[np.isin(labels, c["labels"])] = i
    fig, ax = plt.subplots(figsize=(7.8, 6.6), layout="constrained")
    cmap = ListedColormap([c["face"] for c in classes] or ["w"])
    n = max(len(classes), 1)
    ax.pcolormesh(om, bb, code, cmap=cmap, norm=BoundaryNorm(np.arange(n + 1) - 0.5, n),
                  shading="nearest", rasterized=True)
    xe, ye = _cell_edges(om), _cell_edges(bb)
    for i, c in enumerate(classes):
        if c["hatch"]:
            ax.add_patch(PathPatch(_cells_path(code == i, xe, ye), facecolor="none", lw=0,
                                   edgecolor=c["hatch_colour"], hatch=c["hatch"]))
    handles, texts, ncol, height = _legend_columns(classes)
    if handles:
        leg = fig.legend(handles, texts, loc="outside lower center", ncol=ncol, frameon=False,
                         title=IP_LEGEND_TITLE, columnspacing=2.5)
        for k, text in enumerate(leg.get_texts()):
            if k % height == 0:
                text.set_fontweight("bold")
    ax.set(xlabel=x_label, ylabel=y_label, title="impact state / period (I/P)" + title_sweep)
    fit_to_grid(ax, om, bb)
    return fig


#: Colour-mapped quantities: (colourbar label, title, colour map, exact zero has a meaning),
#: in the words of the 6-state model; other models' maps name their own contact coordinate.
FIELDS = {
    "dc1": (r"DC1: fraction of time with $|x_5| < b$", "DC1, disengagement duty cycle", "viridis",
            "DC1 = 0: the teeth never separate"),
    "dc2": (r"DC2: fraction of time with $x_5 < -b$", "DC2, back-side contact duty cycle", "magma",
            "DC2 = 0: no back-side contact"),
    "dlc": (r"DLC = max $|k(\tau)\, f(x_5, b)|\, /\, f_m$", "DLC, dynamic load coefficient", "inferno", None),
    "rms": (r"RMS of $x_5$", "RMS of the dynamic transmission error $x_5$", "cividis", None),
}
ZERO_COLOUR = "#c8c8c8"
#: A --gear store's figures in SI units: figure -> (store variable, factor, colourbar label, title, colour map).
#: dlc and rms keep their file names; the two others are drawn only for a store that has them.
PHYSICAL_FIELDS = {
    "dlc": ("kv", 1.0, r"$K_v$ = peak / static mesh force", "dynamic factor $K_v$ (static mesh force {static})",
            "inferno"),
    "rms": ("dte_rms", 1e6, "RMS of the DTE about its mean (µm)", "dynamic transmission error, RMS about its mean",
            "cividis"),
    "mesh_force_max": ("mesh_force_max", 1e-3, "peak dynamic mesh force (kN)", "peak dynamic mesh force",
                       "inferno"),
    "dte_pp": ("dte_pp", 1e6, "peak-to-peak DTE (µm)", "dynamic transmission error, peak to peak", "cividis"),
}


def physical_figures(ds) -> list[str]:
    """The extra figures of a --gear store (none for a dimensionless one)."""
    return ["mesh_force_max", "dte_pp"] if "mesh_force_max" in ds else []


@styled
def draw_physical_map(part, fig_name: str, title_sweep: str = ""):
    """Pseudo-colour map of a --gear store's SI variable (kN, µm, K_v) over its physical axes."""
    import json
    var, factor, cbar_label, title, cmap_name = PHYSICAL_FIELDS[fig_name]
    (x_name, x_label), (y_name, y_label) = map_axes(part)
    values = np.ma.masked_invalid(np.asarray(part[var].values, dtype=float) * factor)
    fig, ax = plt.subplots(figsize=(7.0, 5.6), layout="constrained")
    mesh = ax.pcolormesh(part[x_name].values, part[y_name].values, values, cmap=cmap_name, shading="nearest",
                         rasterized=True)
    fig.colorbar(mesh, ax=ax, label=cbar_label)
    params = json.loads(part.attrs.get("params", "{}"))
    scales = json.loads(part.attrs.get("scales", "{}"))
    static = (f"{params['fm'] * scales['force'] / 1e3:.3g} kN" if "fm" in params and "force" in scales
              else "along the torque axis")
    ax.set(xlabel=x_label, ylabel=y_label, title=title.format(static=static) + title_sweep)
    fit_to_grid(ax, part[x_name].values, part[y_name].values)
    return fig


def _contact_words(part) -> tuple[str, str]:
    """TeX names of the contact coordinate and its clearance: of the mesh of a train's mesh view
    (or of stage 1 in a train's store, whose model need not be loaded), else of the model."""
    from geardyn.store.trains import meshes
    mesh = part.attrs.get("mesh") or (meshes(part) or (None,))[0]
    if mesh is not None:
        return rf"x_{{\rm {mesh}}}", rf"b_{{\rm {mesh}}}"
    return contact_names(models.get(part.attrs.get("model", "gear6")))[0], "b"


def _words(text: str, x: str, b: str) -> str:
    """A FIELDS text in the words of the contact ``x`` and its clearance ``b``."""
    text = text.replace("x_5", x)
    return text if b == "b" else text.replace("< b$", f"< {b}$").replace("-b$", f"-{b}$").replace(", b)", f", {b})")


@styled
def draw_field_map(part, var: str, title_sweep: str = ""):
    """Pseudo-colour map of one quantity; where exact zero means something (DC1, DC2) those
    cells get a neutral colour of their own, so that small non-zero values stay visible."""
    x, b = _contact_words(part)
    cbar_label, title, cmap_name, zero_words = (_words(t, x, b) if t else t for t in FIELDS[var])
    if var == "dlc" and "mesh" in part.attrs:     # a train's mesh: over its own static force
        cbar_label, title = r"$K_v$ = peak / static mesh force", "DLC, dynamic load coefficient $K_v$"
    (x_name, x_label), (y_name, y_label) = map_axes(part)
    om, bb = part[x_name].values, part[y_name].values
    values = np.asarray(part[var].values, dtype=float)
    fig, ax = plt.subplots(figsize=(7.0, 5.6), layout="constrained")
    data = np.ma.masked_invalid(values)
    if zero_words is not None:
        zero = values == 0.0
        data = np.ma.masked_where(zero, data)
        if zero.any():
            ax.pcolormesh(om, bb, np.where(zero, 1.0, np.nan), cmap=ListedColormap([ZERO_COLOUR]),
                          shading="nearest", rasterized=True)
            fig.legend(handles=[Patch(color=ZERO_COLOUR, label=zero_words)], loc="outside lower center",
                       frameon=False)
    vmin = vmax = None
    if zero_words is not None:   # duty cycles: the scale starts at 0 (and exists when all are 0)
        vmin, vmax = 0.0, float(data.max()) if data.count() else 1.0
    mesh = ax.pcolormesh(om, bb, data, cmap=cmap_name, vmin=vmin, vmax=vmax, shading="nearest",
                         rasterized=True)
    fig.colorbar(mesh, ax=ax, label=cbar_label)
    ax.set(xlabel=x_label, ylabel=y_label, title=title + title_sweep)
    fit_to_grid(ax, om, bb)
    return fig


def map_figures(ds, outdir, fmt: str = "png", curves=None, mesh: tuple[str, ...] = ()) -> list[Path]:
    """I/P map and pseudo-colour maps of DC1, DC2, DLC and RMS, one file each (per sweep when
    both were computed); a --gear store draws DLC as K_v, RMS as the DTE's RMS about its mean
    in µm, and adds the peak mesh force (kN) and the DTE peak to peak (µm); returns the paths written. ``curves`` (a
    `geardyn.analyses.curves.compute_curves` Dataset) are drawn over every map.

    A train's store draws the I/P, DC1, DC2 and DLC (K_v) maps of each mesh
    (``ip_NAME.png``, ...; of the meshes ``mesh`` only, when given), through
    `geardyn.store.trains.mesh_view`; a train's census map adds each mesh's worst cases
    (``worst_impact_NAME.png``, ``worst_dlc_NAME.png``) and the number of attractors once."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    from geardyn.store.trains import mesh_view, meshes
    if meshes(ds) and "mesh" not in ds.attrs:     # a train's store: every mesh's figures
        written = [p for m in (mesh or meshes(ds)) for p in map_figures(mesh_view(ds, m), outdir, fmt, curves)]
        if "n_attractors" in ds:     # a census map: the train's number of attractors, once
            from geardyn.plots.census import census_figures
            written += census_figures(ds, outdir, fmt, names=("n_attractors",))
        return written
    sweeps = list(ds["sweep"].values)
    written = []
    for sw in sweeps:
        part = ds.sel(sweep=sw)
        suffix = (f"_{ds.attrs['mesh']}" if "mesh" in ds.attrs else "") + (f"_{sw}" if len(sweeps) > 1 else "")
        title_sweep = (f", mesh {ds.attrs['mesh']}" if "mesh" in ds.attrs else "") + \
            f", {sweep_words(ds)} swept {sw}"
        written.append(save(_overlay(draw_ip_map(part, title_sweep), curves, part),
                             outdir / f"ip{suffix}.{fmt}"))
        for var in FIELDS:
            if var not in part:     # a mesh view has no RMS (of stage 1 only)
                continue
            draw = draw_physical_map if var in PHYSICAL_FIELDS and "mesh_force_max" in ds else draw_field_map
            written.append(save(_overlay(draw(part, var, title_sweep), curves, part),
                                outdir / f"{var}{suffix}.{fmt}"))
        for var in physical_figures(ds):
            written.append(save(_overlay(draw_physical_map(part, var, title_sweep), curves, part),
                                outdir / f"{var}{suffix}.{fmt}"))
    if "n_attractors" in ds:       # a census map (geardyn map --census K); a train's mesh: its worst cases
        from geardyn.plots.census import census_figures
        written += census_figures(ds, outdir, fmt, names=("worst_impact", "worst_dlc") if "mesh" in ds.attrs
                                  else ("n_attractors", "worst_impact", "worst_dlc"))
    return written


@styled
def _overlay(fig, curves, part):
    """The bifurcation curves over a map's axes, inside the map's extent.

    The curves are in the map's parameters (its dimensions); a map drawn in
    physical coordinates gets them through the same linear scale (rpm per
    Omega, um per b), read off the map's own coordinates.
    """
    if curves is None:
        return fig
    import json

    from geardyn.errors import GeardynError
    from geardyn.plots.curves import draw_curves

    ydim, xdim = [d for d in part["label"].dims][-2:]
    names = json.loads(curves.attrs["parameters"])
    # files written before the model was recorded are of the 6-state model
    cmodel, mmodel = curves.attrs.get("model", "gear6"), part.attrs.get("model", "gear6")
    if cmodel != mmodel:
        raise GeardynError(f"--curves: the curves are of model {cmodel}, the map of model {mmodel}")
    if list(names) != [xdim, ydim]:
        raise GeardynError(f"--curves: the curves are in ({', '.join(names)}), the map in "
                           f"({xdim}, {ydim})")
    (xname, _), (yname, _) = map_axes(part)

    def linear(dim, name):
        a, c = part[dim].values, part[name].values
        if name == dim or len(a) < 2:
            return lambda v: v
        return lambda v: c[0] + (np.asarray(v) - a[0]) * (c[-1] - c[0]) / (a[-1] - a[0])

    fx, fy = linear(xdim, xname), linear(ydim, yname)
    ax = fig.axes[0]
    draw_curves(ax, curves, transform=lambda x, y: (fx(x), fy(y)))
    ax.set(xlim=(part[xname].values[0], part[xname].values[-1]),
           ylim=(part[yname].values[0], part[yname].values[-1]))
    return fig
