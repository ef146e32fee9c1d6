"""Figures (presentation layer; the numerics never import this module)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from geardyn.attractor import Attractor  # noqa: E402
from geardyn.integrate import flow  # noqa: E402
from geardyn.params import GearParams  # noqa: E402

_STYLE = {"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 8,
          "savefig.dpi": 160, "savefig.bbox": "tight"}
_CONTACT_BANDS = (("#f4d7a1", "teeth apart, |x5| < b"), ("#f2a7a7", "back-side contact, x5 < -b"))


def _shade_backlash(ax, b, horizontal=True):
    span = ax.axhspan if horizontal else ax.axvspan
    lo = -10.0
    span(-b, b, color=_CONTACT_BANDS[0][0], alpha=0.6, lw=0, label=_CONTACT_BANDS[0][1])
    span(lo, -b, color=_CONTACT_BANDS[1][0], alpha=0.5, lw=0, label=_CONTACT_BANDS[1][1])


def point_figure(params: GearParams, att: Attractor, path: str | Path, periods_shown: int | None = None):
    """Time history of x5 with the +-b bands, phase portrait, section points, multipliers."""
    n = att.period if isinstance(att.period, int) else (periods_shown or 12)
    samples = 400 * n
    t = np.linspace(0.0, n * params.period, samples + 1)
    fl = flow(params, att.state, n, t_eval=t, max_events=10_000).raise_on_failure()
    x5, x6 = fl.x[:, 4], fl.x[:, 5]
    pad = 0.08 * (x5.max() - x5.min() + 1e-9)
    ylim = (min(x5.min(), -params.b) - pad, max(x5.max(), params.b) + pad)

    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(9.5, 7.2), layout="constrained")
        ax = axes[0, 0]
        _shade_backlash(ax, params.b)
        ax.plot(t, x5, color="k", lw=1.0)
        ev = fl.crossings
        mesh = ev.clearance == 2
        ax.plot(ev.time[mesh], ev.state[mesh, 4], "o", ms=3, color="tab:blue", label="located crossings")
        ax.set(xlim=(t[0], t[-1]), ylim=ylim, xlabel=r"$\tau$", ylabel=r"$x_5$ (DTE)",
               title=f"time history over {n} period{'s' if n > 1 else ''}")
        ax.legend(loc="best", framealpha=0.9)

        ax = axes[0, 1]
        _shade_backlash(ax, params.b, horizontal=False)
        ax.plot(x5, x6, color="k", lw=0.9)
        ax.plot(att.strobe[:, 4], att.strobe[:, 5], "o", ms=4, color="tab:red", label=r"section $\tau = 0$")
        ax.set(xlim=ylim, xlabel=r"$x_5$", ylabel=r"$x_6 = x_5'$", title="phase portrait")
        ax.legend(loc="best", framealpha=0.9)

        ax = axes[1, 0]
        ax.plot(att.strobe[:, 4], att.strobe[:, 5], ".", ms=3 if len(att.strobe) > 50 else 8,
                color="tab:red")
        ax.set(xlabel=r"$x_5$", ylabel=r"$x_6$",
               title=f"Poincare section ({len(att.strobe)} points)")

        ax = axes[1, 1]
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8)
        ax.axhline(0, color="0.8", lw=0.6)
        ax.axvline(0, color="0.8", lw=0.6)
        if att.floquet is not None:
            mu = att.floquet.multipliers
            ax.plot(mu.real, mu.imag, "x", ms=8, mew=2, color="tab:blue")
            ax.set_title(f"Floquet multipliers (max |mu| = {att.floquet.max_modulus:.4f})")
        else:
            ax.text(0, 0, f"{att.kind}: no multipliers\nlargest Lyapunov exponent {att.lyapunov:.3g}",
                    ha="center", va="center")
            ax.set_title("Floquet multipliers")
        ax.set(aspect="equal", xlabel="Re", ylabel="Im")
        r = max(1.15, 1.1 * (att.floquet.max_modulus if att.floquet is not None else 1))
        ax.set(xlim=(-r, r), ylim=(-r, r))
        fig.suptitle(f"b = {params.b:g}, $\\Omega$ = {params.omega:g}:  {att.kind}, I/P {att.label}, "
                     f"DC1 = {att.metrics.dc1:.3f}, DC2 = {att.metrics.dc2:.3f}, "
                     f"DLC = {att.metrics.dlc:.3f}")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
        plt.close(fig)
    return path


_PERIOD_COLOURS = {1: "tab:blue", 2: "tab:orange", 4: "tab:green", 8: "tab:red", 16: "tab:purple",
                   32: "tab:brown"}
_BIF_STYLE = {"PD": ("v", "tab:red"), "SN": ("s", "k"), "NS": ("D", "tab:purple"),
              "grazing": ("o", "tab:olive")}


def _colour(n):
    return _PERIOD_COLOURS.get(n, "tab:gray")


def _runs(mask):
    """Index runs over which ``mask`` is constant: [(start, stop, value)], stop inclusive of overlap."""
    out, start = [], 0
    for i in range(1, len(mask) + 1):
        if i == len(mask) or mask[i] != mask[start]:
            out.append((start, min(i + 1, len(mask)), bool(mask[start])))
            start = i
    return out


def diagram_figure(d, path):
    """Branches (stable solid, unstable dashed, coloured by period) over the brute-force
    points, bifurcation markers, and aligned panels of max |mu|, DC1, DC2 and DLC."""
    name = d.parameter
    label = {"omega": r"$\Omega$", "b": "$b$"}.get(name, name)
    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(5, 1, figsize=(8.5, 11), sharex=True, layout="constrained",
                                 gridspec_kw={"height_ratios": [3, 1, 1, 1, 1]})
        ax = axes[0]
        for sw in d.sweeps:
            v = np.repeat(sw.values, sw.section_x5.shape[1])
            ax.plot(v, sw.section_x5.ravel(), ".", ms=1.6, mew=0,
                    color="0.45" if sw.direction == "up" else "0.7", rasterized=True, zorder=0)
        periods_seen = set()
        for br in d.branches:
            lam = br.column("values")
            stable = br.column("stable")
            sec = br.column("section_x5")
            for a, b, st in _runs(stable):
                for j in range(br.period):
                    ax.plot(lam[a:b], sec[a:b, j], color=_colour(br.period), lw=1.3 if st else 0.9,
                            ls="-" if st else "--")
            for k, key in enumerate(("max_multiplier", "dc1", "dc2", "dlc")):
                y = br.column(key)
                for a, b, st in _runs(stable):
                    axes[k + 1].plot(lam[a:b], y[a:b], color=_colour(br.period),
                                     lw=1.2 if st else 0.8, ls="-" if st else "--")
            periods_seen.add(br.period)
        kinds_seen = set()
        for bif in d.bifurcations:
            marker, colour = _BIF_STYLE[bif.type]
            pt_x5 = bif.state[4]
            ax.plot(bif.value, pt_x5, marker, ms=6, mfc="none" if bif.type == "grazing" else colour,
                    mec=colour, mew=1.3, zorder=5)
            kinds_seen.add(bif.type)
            for axk in axes[1:]:
                axk.axvline(bif.value, color=colour, lw=0.5, alpha=0.35)
        handles = [plt.Line2D([], [], color=_colour(n), lw=1.5, label=f"P{n}") for n in sorted(periods_seen)]
        handles += [plt.Line2D([], [], color="k", ls="--", lw=0.9, label="unstable")]
        handles += [plt.Line2D([], [], marker=_BIF_STYLE[k][0], ls="none", color=_BIF_STYLE[k][1],
                               mfc="none" if k == "grazing" else _BIF_STYLE[k][1],
                               label={"grazing": "G"}.get(k, k)) for k in ("PD", "SN", "NS", "grazing")
                    if k in kinds_seen]
        if d.sweeps:
            handles.append(plt.Line2D([], [], marker=".", ls="none", color="0.6", label="brute force"))
        ax.legend(handles=handles, loc="upper left", ncol=4, framealpha=0.9)
        fixed = "b" if name != "b" else "omega"
        ax.set(ylabel=r"$x_5$ at $\tau = 0$ mod $T$",
               title=f"bifurcation diagram, {({'b': 'b', 'omega': 'Omega'})[fixed]} = "
                     f"{getattr(d.params, fixed):g}")
        axes[1].axhline(1.0, color="0.5", lw=0.7)
        axes[1].set(ylabel=r"max $|\mu|$", yscale="log")
        axes[2].set(ylabel="DC1")
        axes[3].set(ylabel="DC2")
        axes[4].set(ylabel="DLC", xlabel=label)
        for sw in d.sweeps:
            for k, key in enumerate(("dc1", "dc2", "dlc")):
                axes[k + 2].plot(sw.values, getattr(sw, key), ".", ms=1.5, color="0.6", zorder=0)
        axes[-1].set_xlim(d.lo, d.hi)
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
        plt.close(fig)
    return path


_IMPACT_CMAPS = {"0": "Blues", "1": "Greens", "2": "Oranges"}
_NONPERIODIC = {"QP": 0.55, "CH": 0.95}


def _label_key(lab: str):
    imp, per = lab.split("/")
    rank = int(per) if per.isdigit() else {"QP": 1000, "CH": 1001}.get(per, 1002)
    return (imp, rank)


def _label_colours(labels):
    """Hue by impact state, shade by period; QP and CH purple and grey; unresolved light."""
    colours = {}
    for imp in ("0", "1", "2"):
        periodic = [lab for lab in labels if lab.startswith(imp + "/") and lab.split("/")[1].isdigit()]
        cmap = plt.get_cmap(_IMPACT_CMAPS[imp])
        for i, lab in enumerate(periodic):
            colours[lab] = cmap(0.35 + 0.6 * (i + 1) / (len(periodic) + 1))
    for lab in labels:
        per = lab.split("/")[1]
        if per in _NONPERIODIC:
            shade = _NONPERIODIC[per] - (0.15 if lab.startswith("1") else 0.0)
            colours[lab] = plt.get_cmap("Purples" if per == "QP" else "Greys")(shade)
        elif lab not in colours:
            colours[lab] = "#e8e8e8"
    return colours


def map_figures(ds, outdir, fmt: str = "png") -> list[Path]:
    """I/P map (categorical, with a legend of the labels present) and pseudo-colour maps of
    DC1, DC2, DLC and RMS, one file each (per sweep when both were computed)."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    om, bb = ds["omega"].values, ds["b"].values
    written = []
    sweeps = list(ds["sweep"].values)
    for sw in sweeps:
        part = ds.sel(sweep=sw)
        suffix = f"_{sw}" if len(sweeps) > 1 else ""
        title_sweep = f" (Omega swept {sw})"
        labels = part["label"].values
        present = sorted({lab for lab in labels.ravel() if lab}, key=_label_key)
        if "?/?" in present:
            present.remove("?/?")
            present.append("?/?")
        colours = _label_colours(present)
        index = {lab: i for i, lab in enumerate(present)}
        codes = np.vectorize(lambda lab: index.get(lab, -1))(labels).astype(float)
        codes[codes < 0] = np.nan
        with plt.rc_context(_STYLE):
            fig, ax = plt.subplots(figsize=(7.5, 5.2), layout="constrained")
            cmap = ListedColormap([colours[lab] for lab in present])
            norm = BoundaryNorm(np.arange(len(present) + 1) - 0.5, len(present))
            ax.pcolormesh(om, bb, codes, cmap=cmap, norm=norm, shading="nearest", rasterized=True)
            handles = [Patch(color=colours[lab], label=lab.replace("?/?", "unresolved")) for lab in present]
            ax.legend(handles=handles, title="impact / period", loc="upper left",
                      bbox_to_anchor=(1.01, 1.0), frameon=False)
            ax.set(xlabel=r"mesh frequency ratio $\Omega$", ylabel="backlash $b$",
                   title="impact state / period (I/P)" + title_sweep)
            path = outdir / f"ip{suffix}.{fmt}"
            fig.savefig(path)
            plt.close(fig)
            written.append(path)
            for var, name, cmap_name in (("dc1", "DC1, disengagement duty cycle", "viridis"),
                                         ("dc2", "DC2, back-side contact duty cycle", "magma"),
                                         ("dlc", "DLC, dynamic load coefficient", "inferno"),
                                         ("rms", "RMS of $x_5$", "cividis")):
                fig, ax = plt.subplots(figsize=(6.8, 5.0), layout="constrained")
                mesh = ax.pcolormesh(om, bb, part[var].values, cmap=cmap_name, shading="nearest",
                                     rasterized=True)
                fig.colorbar(mesh, ax=ax, label=var.upper() if var != "rms" else "RMS($x_5$)")
                ax.set(xlabel=r"mesh frequency ratio $\Omega$", ylabel="backlash $b$",
                       title=name + title_sweep)
                path = outdir / f"{var}{suffix}.{fmt}"
                fig.savefig(path)
                plt.close(fig)
                written.append(path)
    if "n_attractors" in ds:   # a census map (geardyn map --census K)
        from geardyn.plotting_census import census_figures
        written += census_figures(ds, outdir, fmt)
    return written
