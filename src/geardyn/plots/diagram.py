"""The bifurcation diagram figure: branches, brute-force sweeps, located bifurcations, max|mu|."""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter, NullLocator

from geardyn import models
from geardyn.plots.style import AXIS_WORDS, OMEGA, contact_names, save, styled



# --------------------------------------------------------------------------- bifurcation diagram

# Period colours avoid red and cyan, which mark PD and NS points.
_PERIOD_COLOURS = {1: "tab:blue", 2: "tab:orange", 4: "tab:green", 8: "tab:purple", 16: "tab:brown",
                   32: "tab:pink"}
BIFURCATION_STYLE = {"PD": ("v", "tab:red", "period doubling (PD)"),
                     "SN": ("s", "k", "fold (SN)"),
                     "NS": ("D", "tab:cyan", "Neimark-Sacker (NS)"),
                     "grazing": ("o", "tab:olive", "grazing")}
#: Brute-force sweeps: marker style and legend text per direction (drawn over the branches).
_BRUTE = {"up": {"marker": "o", "ms": 1.0, "mew": 0, "color": "k", "alpha": 0.9},
          "down": {"marker": "o", "ms": 2.8, "mew": 0.35, "mfc": "none", "color": "0.45", "alpha": 0.8}}
#: Plain-number ticks of the max |mu| axis: a coarse set, and a fine one for narrow ranges.
MU_TICKS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1, 1.5, 2, 3, 5, 10, 20, 50, 100, 200, 500,
            1e3, 1e4, 1e5, 1e6)
MU_TICKS_FINE = (0.5, 0.6, 0.7, 0.8, 0.9, 1, 1.2, 1.5, 2, 2.5, 3)


def period_colour(n: int):
    return _PERIOD_COLOURS.get(n, "tab:gray")


def _runs(mask):
    """Index runs over which ``mask`` is constant: [(start, stop, value)], each run one point
    longer than its own span so that consecutive pieces join."""
    out, start = [], 0
    for i in range(1, len(mask) + 1):
        if i == len(mask) or mask[i] != mask[start]:
            out.append((start, min(i + 1, len(mask)), bool(mask[start])))
            start = i
    return out


def _plain_log_axis(ax, lo, hi):
    """Log scale with plain-number ticks (0.7, 1, 1.5, ... rather than 10^0)."""
    ax.set_yscale("log")
    ax.set_ylim(lo, hi)
    ticks = [t for t in (MU_TICKS_FINE if hi / lo < 3 else MU_TICKS) if lo <= t <= hi]
    ax.yaxis.set_major_locator(FixedLocator(ticks))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_minor_formatter(NullFormatter())


def diagram_legend_handles(periods, kinds, directions, parameter=OMEGA, where=""):
    """Legend entries of the diagram: periods, unstable, bifurcation kinds, brute-force sweeps
    (``where``: words after the sweeps' entries, such as "(stage 1's panels)")."""
    handles = [plt.Line2D([], [], color=period_colour(n), lw=1.5, label=f"P{n}") for n in sorted(periods)]
    handles.append(plt.Line2D([], [], color="k", ls="--", lw=0.9, label="unstable"))
    for k, (marker, colour, words) in BIFURCATION_STYLE.items():
        if k in kinds:
            handles.append(plt.Line2D([], [], marker=marker, ls="none", color=colour,
                                      mfc="none" if k == "grazing" else colour, label=words))
    if kinds:
        handles.append(plt.Line2D([], [], color="0.55", ls=":", lw=0.8,
                                  label="located bifurcation values (lower panels)"))
    for direction in ("up", "down"):
        if direction in directions:
            handles.append(plt.Line2D([], [], ls="none", **{**_BRUTE[direction], "ms": 4, "alpha": 1},
                                      label=f"brute-force sweep, {parameter} {direction}{where}"))
    return handles


@dataclass(frozen=True, slots=True)
class DiagramUnits:
    """A diagram of a --gear pair in SI: factors from the model's values to the drawn ones.

    ``parameter`` (rpm per Omega, or µm per b) with its axis label; ``contact``
    (µm per unit of the contact coordinate); ``force`` (kN per unit of DLC,
    i.e. the static mesh force in kN); ``fixed`` names the other axis's value
    in words ("half backlash 10 µm") and ``sweep_word`` the parameter in the legend.
    """

    parameter: float
    parameter_label: str
    contact: float
    force: float
    fixed: str = ""
    sweep_word: str = ""


@styled
def draw_diagram(d, units: DiagramUnits | None = None):
    """Branches (stable solid, unstable dashed, coloured by period), bifurcation markers, the
    brute-force points on top, and aligned panels of max |mu|, DC1, DC2 and DLC; with
    ``units`` (a --gear pair) the parameter in rpm or µm, the section points in µm and the
    DLC panel as the peak mesh force in kN."""
    if units is not None:
        return _draw(d, units)
    return _draw(d, DiagramUnits(1.0, "", 1.0, 1.0), dimensionless=True)



def _draw(d, units: DiagramUnits, dimensionless: bool = False):
    name = d.parameter
    clearance = models.of(d.params).contact_clearance      # b
    fixed = clearance if name != clearance else "omega"
    words = {"omega": OMEGA, clearance: f"${clearance}$"}
    px, cy, fz = units.parameter, units.contact, units.force
    d = _scaled(d, px, cy, fz)
    fig, axes = plt.subplots(5, 1, figsize=(8.5, 11.5), sharex=True, layout="constrained",
                             gridspec_kw={"height_ratios": [3, 1, 1, 1, 1]})
    ax = axes[0]
    periods, mu_all = set(), []
    for br in d.branches:
        lam, stable, sec = br.column("values"), br.column("stable"), br.column("section_contact")
        runs = _runs(stable)
        for a, b, st in runs:
            style = {"color": period_colour(br.period), "lw": 1.3 if st else 0.9, "ls": "-" if st else "--"}
            ax.plot(lam[a:b], sec[a:b], **style)
            for k, key in enumerate(("max_multiplier", "dc1", "dc2", "dlc")):
                axes[k + 1].plot(lam[a:b], br.column(key)[a:b], **style)
        mu_all.append(br.column("max_multiplier"))
        periods.add(br.period)
    kinds = set()
    for bif in d.bifurcations:
        marker, colour, _ = BIFURCATION_STYLE[bif.type]
        x5 = bif.state[models.of(d.params).contact_component]
        ax.plot(bif.value, x5, marker, ms=6, mfc="none" if bif.type == "grazing" else colour,
                mec=colour, mew=1.3, zorder=5)
        kinds.add(bif.type)
        for axk in axes[1:]:
            axk.axvline(bif.value, color="0.55", ls=":", lw=0.6, zorder=0)
    # brute force on top of the branches, small enough that the branches show through
    for sw in d.sweeps:
        style = {**_BRUTE[sw.direction], "ls": "none", "zorder": 4, "rasterized": True, "gid": "brute-force"}
        v = np.repeat(sw.values, sw.section_contact.shape[1])
        ax.plot(v, sw.section_contact.ravel(), **style)
        for k, key in enumerate(("dc1", "dc2", "dlc")):
            axes[k + 2].plot(sw.values, getattr(sw, key), **style)
    fig.legend(handles=diagram_legend_handles(periods, kinds, {sw.direction for sw in d.sweeps},
                                              units.sweep_word or words.get(name, name)),
               loc="outside upper center", ncol=4, frameon=False)
    if dimensionless:
        ax.set(ylabel=f"${contact_names(models.of(d.params))[0]}$ at $\\tau = 0$ mod $T$",
               title=f"bifurcation diagram along {words.get(name, name)}, "
                     f"{words[fixed]} = {getattr(d.params, fixed):g}")
    else:
        ax.set(ylabel="DTE at the mesh-cycle section (µm)",
               title=f"bifurcation diagram along the {units.parameter_label.split(' (')[0]}, {units.fixed}")
    axes[1].axhline(1.0, color="0.4", lw=0.8)
    mu = np.concatenate([*mu_all, [1.0]])
    mu = mu[np.isfinite(mu) & (mu > 0)]
    _plain_log_axis(axes[1], min(0.9 * mu.min(), 0.9), max(1.15 * mu.max(), 1.2))
    axes[1].set(ylabel="max $|\\mu|$\n(log scale)")
    axes[2].set(ylabel="DC1")
    axes[3].set(ylabel="DC2")
    if dimensionless:
        axes[4].set(ylabel="DLC", xlabel=AXIS_WORDS.get(name, words.get(name, name)), xlim=(d.lo, d.hi))
    else:
        axes[4].set(ylabel="peak mesh force (kN)", xlabel=units.parameter_label, xlim=(d.lo, d.hi))
    return fig


# --------------------------------------------------------------------------- a train's diagram

@styled
def draw_train_diagram(d, units: DiagramUnits | None = None, meshes=None):
    """A train's diagram: one block of panels per mesh, stacked over the shared parameter axis.

    Each block is titled with its mesh's name and holds the mesh's deflection at
    the section points, its DC1, DC2 and its DLC (K_v; with ``units``, the peak
    mesh force in kN), from the diagram's per-mesh record (``d.meshes``); the
    max |mu| panel (the orbit's) follows the first block's section panel, so
    that a one-mesh train draws the pair's figure. ``meshes``: the indices of
    the meshes drawn (default every mesh). The brute-force sweeps are the
    kernel's, of stage 1: they are drawn in stage 1's panels only. With
    ``units`` the parameter, the deflections (``units.contact``, µm per L) and
    the forces are in SI (``units.force``: stage 1's static force in kN, for
    the sweeps' DLC).
    """
    model = models.of(d.params)
    names = model.meshes
    chosen = list(range(len(names))) if meshes is None else [int(m) for m in meshes]
    if not chosen or any(not 0 <= m < len(names) for m in chosen):
        raise ValueError(f"meshes {meshes!r}: expected indices of {', '.join(names)}")
    npts = sum(len(b.points) for b in d.branches)
    for key in ("mesh_dc1", "mesh_dc2", "mesh_dlc", "mesh_peak_force"):
        if np.shape(d.meshes.get(key, ()))[:1] != (npts,):
            raise ValueError(f"the diagram has no per-mesh {key} for its {npts} branch points "
                             "(a train's diagram from continue_orbits has)")
    dimensionless = units is None
    units = units or DiagramUnits(1.0, "", 1.0, 1.0)
    px, cy = units.parameter, units.contact
    name = d.parameter
    # the panels: per mesh [section, (max |mu| after the first), DC1, DC2, DLC]
    kinds_of = []
    for k, m in enumerate(chosen):
        kinds_of += [(m, "section")] + ([(m, "mu")] if k == 0 else []) + [(m, "dc1"), (m, "dc2"), (m, "force")]
    heights = [3 if kind == "section" else 1 for _, kind in kinds_of]
    fig, axes = plt.subplots(len(kinds_of), 1, figsize=(8.5, 0.95 + 1.5 * sum(heights)), sharex=True,
                             layout="constrained", gridspec_kw={"height_ratios": heights})
    panel = {key: ax for key, ax in zip(kinds_of, axes)}
    comp = {m: model.surfaces[m].component for m in chosen}
    fields = d.meshes
    periods, mu_all, start = set(), [], 0
    for br in d.branches:
        n = len(br.points)
        lam, stable = br.column("values") * px, br.column("stable")
        mu = br.column("max_multiplier")
        rows = slice(start, start + n)
        start += n
        for a, b, st in _runs(stable):
            style = {"color": period_colour(br.period), "lw": 1.3 if st else 0.9, "ls": "-" if st else "--"}
            panel[(chosen[0], "mu")].plot(lam[a:b], mu[a:b], **style)
            for m in chosen:
                sec = np.array([p.section[:, comp[m]] for p in br.points[a:b]]) * cy
                force = (fields["mesh_dlc"][rows, m] if dimensionless
                         else fields["mesh_peak_force"][rows, m] / 1e3)
                panel[(m, "section")].plot(lam[a:b], sec, **style)
                panel[(m, "dc1")].plot(lam[a:b], fields["mesh_dc1"][rows, m][a:b], **style)
                panel[(m, "dc2")].plot(lam[a:b], fields["mesh_dc2"][rows, m][a:b], **style)
                panel[(m, "force")].plot(lam[a:b], force[a:b], **style)
        mu_all.append(mu)
        periods.add(br.period)
    kinds = set()
    for bif in d.bifurcations:
        marker, colour, _ = BIFURCATION_STYLE[bif.type]
        kinds.add(bif.type)
        for (m, kind), ax in panel.items():
            if kind == "section":
                ax.plot(bif.value * px, bif.state[comp[m]] * cy, marker, ms=6, mec=colour, mew=1.3,
                        mfc="none" if bif.type == "grazing" else colour, zorder=5)
            else:
                ax.axvline(bif.value * px, color="0.55", ls=":", lw=0.6, zorder=0)
    if 0 in chosen:         # the sweeps are stage 1's (the kernel's contact surface)
        for sw in d.sweeps:
            style = {**_BRUTE[sw.direction], "ls": "none", "zorder": 4, "rasterized": True, "gid": "brute-force"}
            v = sw.values * px
            panel[(0, "section")].plot(np.repeat(v, sw.section_contact.shape[1]),
                                       sw.section_contact.ravel() * cy, **style)
            panel[(0, "dc1")].plot(v, sw.dc1, **style)
            panel[(0, "dc2")].plot(v, sw.dc2, **style)
            panel[(0, "force")].plot(v, sw.dlc * units.force, **style)
    words = {"omega": OMEGA}
    where = " (stage 1's panels)" if len(chosen) > 1 else ""
    fig.legend(handles=diagram_legend_handles(periods, kinds,
                                              {sw.direction for sw in d.sweeps} if 0 in chosen else set(),
                                              units.sweep_word or words.get(name, name), where),
               loc="outside upper center", ncol=4, frameon=False)
    section_period = "mesh-cycle section" if model.params_class().assembly.section == 1 else "section"
    for k, m in enumerate(chosen):
        mesh = d.params.assembly.train.meshes[m]
        title = f"{names[m]}: the mesh of {mesh.a} and {mesh.b}"
        clearance = model.surfaces[m].clearance
        if clearance != name:
            b = getattr(d.params, clearance)
            title += f", {clearance} = {b:g}" if dimensionless else f", half backlash {b * cy:.4g} µm"
        if k == 0:
            title = (f"bifurcation diagram along {words.get(name, name)}" if dimensionless else
                     f"bifurcation diagram along the {units.parameter_label.split(' (')[0]}") + \
                (f", {units.fixed}" if units.fixed else "") + f"\n{title}"
        ax = panel[(m, "section")]
        ax.set_title(title)
        ax.set(ylabel=("mesh deflection $x$ at $\\tau = 0$ mod $T$" if dimensionless
                       else f"DTE at the {section_period} (µm)"))
        for kind, label in (("dc1", "DC1"), ("dc2", "DC2"),
                            ("force", "DLC" if dimensionless else "peak mesh force (kN)")):
            panel[(m, kind)].set(ylabel=f"{label}\n{names[m]}" if len(chosen) > 1 else label)
    mu_ax = panel[(chosen[0], "mu")]
    mu_ax.axhline(1.0, color="0.4", lw=0.8)
    mu = np.concatenate([*mu_all, [1.0]])
    mu = mu[np.isfinite(mu) & (mu > 0)]
    _plain_log_axis(mu_ax, min(0.9 * mu.min(), 0.9), max(1.15 * mu.max(), 1.2))
    mu_ax.set(ylabel="max $|\\mu|$\n(log scale)")
    axes[-1].set(xlabel=AXIS_WORDS.get(name, words.get(name, name)) if dimensionless else units.parameter_label,
                 xlim=(d.lo * px, d.hi * px))
    return fig


def train_diagram_figure(d, path, units: DiagramUnits | None = None, meshes=None):
    """Write `draw_train_diagram`'s figure to ``path``; returns the path."""
    return save(draw_train_diagram(d, units, meshes), path)


def _scaled(d, px: float, cy: float, fz: float):
    """A view of diagram ``d`` with the parameter times ``px``, the contact coordinate times ``cy``
    and the DLC times ``fz`` (the identity leaves ``d`` as it is)."""
    if (px, cy, fz) == (1.0, 1.0, 1.0):
        return d
    return _ScaledDiagram(d, px, cy, fz)


class _ScaledDiagram:
    """What `_draw` reads of a diagram, in the drawn units; the rest is the diagram's own."""

    def __init__(self, d, px, cy, fz):
        self._d, self._px, self._cy, self._fz = d, px, cy, fz
        self.branches = [_ScaledBranch(b, px, cy, fz) for b in d.branches]
        self.bifurcations = [_ScaledBifurcation(b, px, cy, models.of(d.params).contact_component)
                             for b in d.bifurcations]
        self.sweeps = [_ScaledSweep(sw, px, cy, fz) for sw in d.sweeps]
        self.lo, self.hi = d.lo * px, d.hi * px

    def __getattr__(self, name):
        return getattr(self._d, name)


class _ScaledBranch:
    def __init__(self, b, px, cy, fz):
        self._b, self._f = b, {"values": px, "section_contact": cy, "dlc": fz}

    def column(self, key):
        return self._b.column(key) * self._f.get(key, 1.0)

    def __getattr__(self, name):
        return getattr(self._b, name)


class _ScaledBifurcation:
    def __init__(self, b, px, cy, contact):
        self._b = b
        self.value = b.value * px
        self.state = np.array(b.state, float)
        self.state[contact] *= cy

    def __getattr__(self, name):
        return getattr(self._b, name)


class _ScaledSweep:
    def __init__(self, sw, px, cy, fz):
        self._sw = sw
        self.values, self.section_contact, self.dlc = sw.values * px, sw.section_contact * cy, sw.dlc * fz

    def __getattr__(self, name):
        return getattr(self._sw, name)


def diagram_figure(d, path, units: DiagramUnits | None = None):
    """Write `draw_diagram`'s figure to ``path``; returns the path."""
    return save(draw_diagram(d, units), path)
