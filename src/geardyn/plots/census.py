"""Figures of coexisting attractors: basin portraits and census maps (presentation layer)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.lines import Line2D

from geardyn.plots.palette import IMPACT_COLOURS, IMPACT_NAMES, IMPACTS, attractor_faces, count_colour
from geardyn.plots.style import OMEGA, fit_to_grid, map_axes, math_name, save, styled, sweep_words

#: Markers of the attractors' section points, one per attractor.
_SECTION_MARKERS = "osD^vP*X"


@styled
def draw_basins(ds):
    """The slice coloured by the attractor reached, the attractors' section points on top."""
    cv, cu = ds["basin"].dims
    n = ds.sizes["attractor"]
    colours = attractor_faces(str(v) for v in ds["att_label"].values)   # the maps' colours
    codes = ds["basin"].values.astype(float)
    codes[codes < 0] = np.nan                      # not identified: left white
    iu, iv = (list(ds["component"].values).index(c) for c in (cu, cv))
    fig, ax = plt.subplots(figsize=(6.4, 6.2), layout="constrained")
    if n:
        ax.pcolormesh(ds[cu].values, ds[cv].values, codes, shading="nearest", rasterized=True,
                      cmap=ListedColormap(colours), norm=BoundaryNorm(np.arange(n + 1) - 0.5, n))
    handles = []
    for i in range(n):
        # each attractor's section points: a marker of its own, filled with its basin's colour
        sec = ds["att_section"].values[i]
        periodic = bool(ds["att_period"].values[i])
        marker = _SECTION_MARKERS[i % len(_SECTION_MARKERS)] if periodic else "."
        ax.plot(sec[:, iu], sec[:, iv], marker, ls="none", ms=7 if periodic else 2.5,
                mfc=colours[i], mec="k", mew=1.0)
        handles.append(Line2D([], [], marker=marker, ls="none", ms=9, mfc=colours[i], mec="k",
                              label=f"{ds['att_label'].values[i]}   "
                                    f"{100 * ds['att_fraction'].values[i]:.1f}% of the slice"))
    if handles:   # under the slice, as wide as it: no blank column beside the plot
        fig.legend(handles=handles, title="attractor reached (its section points)",
                   loc="outside lower center", ncol=min(len(handles), 3), frameon=False)
    ax.set(xlabel=f"initial ${math_name(cu)}$", ylabel=f"initial ${math_name(cv)}$",
           title=f"basins of attraction at {_point_words(ds)}")
    fit_to_grid(ax, ds[cu].values, ds[cv].values)
    return fig


def _point_words(ds) -> str:
    """The parameter point of a basin slice: "b = 0.1, $\\Omega$ = 1.4" (from its ``params``)."""
    import json

    params = json.loads(ds.attrs.get("params", "{}"))
    words = [f"{n} = {params[n]:g}".replace("omega", OMEGA) for n in ("b", "omega") if n in params]
    return ", ".join(words) or "the given point"


def basins_figure(ds, path) -> Path:
    """`draw_basins` written to ``path``."""
    return save(draw_basins(ds), path)


#: The census maps a census store draws.
CENSUS_NAMES = ("n_attractors", "worst_impact", "worst_dlc")
#: Colour-bar labels and titles of the census maps.
CENSUS_WORDS = {"n_attractors": ("number of coexisting attractors", "number of attractors"),
                "worst_impact": ("worst impact state over the attractors", "worst-case impact state"),
                "worst_dlc": (r"worst DLC = max $|k(\tau)\, f|\, /\, f_m$ over the attractors",
                              "worst-case DLC over the attractors")}


@styled
def draw_census_map(part, name: str, title_sweep: str):
    """One census map of one sweep: ``n_attractors``, ``worst_impact`` or ``worst_dlc``, in the
    colours of `geardyn.plots.palette` and on the map's own (physical when it has them) axes."""
    values = part[name].values.astype(float)
    label, title = CENSUS_WORDS[name]
    if name == "worst_dlc" and "mesh" in part.attrs:     # a train's mesh: over its own static force
        label, title = r"worst $K_v$ = peak / static mesh force over the attractors", "worst-case $K_v$"
    ticks = labels = None
    if name == "n_attractors":     # a point has at least one attractor: no 0 class
        values[values < 1] = np.nan
        top = max(int(np.nanmax(values)) if np.isfinite(values).any() else 1, 1)
        cmap = ListedColormap([count_colour(n) for n in range(1, top + 1)])
        norm, ticks = BoundaryNorm(np.arange(top + 1) + 0.5, top), range(1, top + 1)
        labels = [str(n) for n in ticks]
    elif name == "worst_impact":
        values[values < 0] = np.nan
        cmap = ListedColormap([IMPACT_COLOURS[i] for i in IMPACTS])
        norm, ticks = BoundaryNorm(np.arange(4) - 0.5, 3), range(3)
        labels = [f"{i}: {IMPACT_NAMES[i]}" for i in IMPACTS]
    else:
        cmap, norm = "inferno", None
    (x_name, x_label), (y_name, y_label) = map_axes(part)
    x, y = part[x_name].values, part[y_name].values
    fig, ax = plt.subplots(figsize=(6.8, 5.0), layout="constrained")
    mesh = ax.pcolormesh(x, y, values, cmap=cmap, norm=norm, shading="nearest", rasterized=True)
    bar = fig.colorbar(mesh, ax=ax, ticks=ticks, label=label)
    if labels:
        bar.ax.set_yticklabels(labels)
        bar.ax.minorticks_off()
    ax.set(xlabel=x_label, ylabel=y_label, title=title + title_sweep)
    fit_to_grid(ax, x, y)
    return fig


def census_figures(ds, outdir, fmt: str = "png", names=CENSUS_NAMES) -> list[Path]:
    """Maps of a census store, per sweep: the number of attractors, the worst-case impact state
    and the worst-case DLC over every attractor found at each point (``names``: which of them).
    A train's mesh view (`geardyn.store.trains.mesh_view`) draws its mesh's worst cases,
    ``worst_impact_NAME.png`` and ``worst_dlc_NAME.png`` (its K_v)."""
    outdir = Path(outdir)
    sweeps = list(ds["sweep"].values)
    mesh = ds.attrs.get("mesh")
    written = []
    for sw in sweeps:
        suffix = f"_{sw}" if len(sweeps) > 1 else ""
        for name in names:
            own = mesh is not None and name != "n_attractors"      # the number of attractors is the train's
            words = (f", mesh {mesh}" if own else "") + f", {sweep_words(ds)} swept {sw}"
            fig = draw_census_map(ds.sel(sweep=sw), name, words)
            written.append(save(fig, outdir / f"{name}{f'_{mesh}' if own else ''}{suffix}.{fmt}"))
    return written
