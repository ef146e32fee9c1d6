"""Figures of coexisting attractors: basin portraits and census maps (presentation layer)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from geardyn.plotting import _STYLE  # noqa: E402

_BASIN_COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3",
                  "#8c8c8c", "#ccb974", "#64b5cd")


def basins_figure(ds, path) -> Path:
    """The slice coloured by the attractor reached, the attractors' section points on top."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    cv, cu = ds["basin"].dims
    n = ds.sizes["attractor"]
    colours = [_BASIN_COLOURS[i % len(_BASIN_COLOURS)] for i in range(n)]
    codes = ds["basin"].values.astype(float)
    codes[codes < 0] = np.nan                      # not identified: left white
    iu, iv = (list(ds["component"].values).index(c) for c in (cu, cv))
    with plt.rc_context(_STYLE):
        fig, ax = plt.subplots(figsize=(7.2, 5.6), layout="constrained")
        if n:
            ax.pcolormesh(ds[cu].values, ds[cv].values, codes, shading="nearest", rasterized=True,
                          cmap=ListedColormap(colours), norm=BoundaryNorm(np.arange(n + 1) - 0.5, n))
        handles = []
        for i in range(n):
            sec = ds["att_section"].values[i]
            ax.plot(sec[:, iu], sec[:, iv], "o" if ds["att_period"].values[i] else ".",
                    ms=6 if ds["att_period"].values[i] else 1.5, mfc="white", mec="k", mew=1.2)
            handles.append(Patch(color=colours[i], label=f"{ds['att_label'].values[i]}   "
                                 f"{100 * ds['att_fraction'].values[i]:.1f}% of the slice"))
        ax.legend(handles=handles, title="attractor reached", loc="upper left",
                  bbox_to_anchor=(1.01, 1.0), frameon=False)
        ax.set(xlabel=f"initial ${cu[0]}_{cu[1:]}$", ylabel=f"initial ${cv[0]}_{cv[1:]}$",
               title="basins of attraction (section points of each attractor: circles)")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
        plt.close(fig)
    return path


def census_figures(ds, outdir, fmt: str = "png") -> list[Path]:
    """Maps of a census store, per sweep: the number of attractors, the worst-case impact state
    and the worst-case DLC over every attractor found at each point."""
    from matplotlib.colors import BoundaryNorm, ListedColormap

    outdir = Path(outdir)
    om, bb = ds["omega"].values, ds["b"].values
    sweeps = list(ds["sweep"].values)
    written = []
    for sw in sweeps:
        part = ds.sel(sweep=sw)
        suffix = f"_{sw}" if len(sweeps) > 1 else ""
        n_max = max(int(part["n_attractors"].max()), 1)
        impact = part["worst_impact"].values.astype(float)
        impact[impact < 0] = np.nan
        panels = (
            ("n_attractors", part["n_attractors"].values.astype(float), "number of attractors",
             ListedColormap(plt.get_cmap("YlGnBu")(np.linspace(0.15, 1.0, n_max + 1))),
             BoundaryNorm(np.arange(n_max + 2) - 0.5, n_max + 1), range(n_max + 1)),
            ("worst_impact", impact, "worst-case impact state (0 none, 1 single-, 2 double-sided)",
             ListedColormap(["#9ecae1", "#fdae6b", "#de2d26"]),
             BoundaryNorm(np.arange(4) - 0.5, 3), range(3)),
            ("worst_dlc", part["worst_dlc"].values, "worst-case DLC over the attractors", "inferno",
             None, None),
        )
        with plt.rc_context(_STYLE):
            for name, values, title, cmap, norm, ticks in panels:
                fig, ax = plt.subplots(figsize=(6.8, 5.0), layout="constrained")
                mesh = ax.pcolormesh(om, bb, values, cmap=cmap, norm=norm, shading="nearest",
                                     rasterized=True)
                fig.colorbar(mesh, ax=ax, ticks=ticks)
                ax.set(xlabel=r"mesh frequency ratio $\Omega$", ylabel="backlash $b$",
                       title=f"{title} (Omega swept {sw})")
                path = outdir / f"{name}{suffix}.{fmt}"
                fig.savefig(path)
                plt.close(fig)
                written.append(path)
    return written
