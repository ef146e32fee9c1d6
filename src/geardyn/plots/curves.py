"""Bifurcation curves drawn over a figure of the (Omega, b) plane (matplotlib), for either model."""

from __future__ import annotations

import json

import numpy as np

#: Line style by curve type; grazing curves are dashed, by surface.
STYLES = {
    "PD": {"color": "#d62728", "linestyle": "-"},
    "SN": {"color": "#1f77b4", "linestyle": "-"},
    "NS": {"color": "#2ca02c", "linestyle": "-"},
    "grazing+b": {"color": "black", "linestyle": "--"},
    "grazing-b": {"color": "#7f7f7f", "linestyle": ":"},
}
_LABELS = {"PD": "period doubling", "SN": "fold (SN)", "NS": "Neimark-Sacker"}
_MARKERS = {"PD-grazing": "o", "SN-grazing": "s", "NS-grazing": "D", "R1": "^", "R2": "v", "cusp": "*"}


#: Colours of the grazing curves of the other surfaces of a model with several clearances (a train's
#: stage 2, its bearings), in the order the curves meet them; the contact's keep black and grey.
SURFACE_COLOURS = ("#8c564b", "#e377c2", "#17becf", "#bcbd22", "#ff7f0e")


def _style_key(kind: str, surface: str) -> str:
    if kind != "grazing":
        return kind
    return "grazing-b" if surface.startswith("-") else "grazing+b"


def _style(kind: str, surface: str, contact: str, others: list) -> dict:
    """The line style of a curve: by type; a grazing curve by side (dashed +, dotted -) and, when
    it is not the contact's clearance ``contact``, in a colour of its own surface."""
    style = dict(STYLES.get(_style_key(kind, surface), {"color": "#9467bd", "linestyle": "-"}))
    clearance = surface[1:]
    if kind == "grazing" and clearance != contact:
        if clearance not in others:
            others.append(clearance)
        style["color"] = SURFACE_COLOURS[others.index(clearance) % len(SURFACE_COLOURS)]
    return style


def _label(kind: str, surface: str, model, grazed: str = "") -> str:
    """Legend text; a grazing curve names its surface, e.g. "grazing $x_5 = -b$" (gear6), and a
    train's its mesh or bearing: "grazing $x_{\\rm stage2} = b_{\\rm stage2}$ (mesh stage2)"."""
    if kind != "grazing":
        return _LABELS.get(kind, kind)
    from geardyn.plots.style import math_name

    sign, clearance = surface[0], surface[1:]
    level = "-" if sign == "-" else ""
    if clearance.startswith("b_"):      # a train's b_MESH, b_BEARING: x_MESH = b_MESH
        what = clearance[2:]
        words = f" ({grazed})" if grazed else ""
        return rf"grazing $x_{{\rm {what}}} = {level}b_{{\rm {what}}}$" + words
    name = next((s.name for s in model.surfaces if s.clearance == clearance), "x") if model else "x"
    return f"grazing ${math_name(name)} = {level}{clearance}$"


def _model(curves_ds):
    """The curves' model, or None when this process cannot build it (a train not loaded here)."""
    from geardyn import models
    from geardyn.errors import GeardynError
    try:
        return models.get(curves_ds.attrs.get("model", "gear6"))   # files from before the attribute: gear6
    except GeardynError:
        return None


def draw_curves(ax, curves_ds, *, linewidth: float = 0.9, legend: bool = True, transform=None):
    """Draw every curve of ``curves_ds`` (from `geardyn.analyses.curves.compute_curves`) on ``ax``.

    Thin lines styled by type, codimension-two points as small markers, and
    a legend of the types present beside the axes, off the data. The x axis is the first parameter;
    ``transform(x, y) -> (X, Y)`` maps the parameters to the axes' coordinates
    (e.g. Omega, b to rpm, um), the identity by default.
    """
    from matplotlib.lines import Line2D

    from geardyn.store.curves import impacting_words

    model = _model(curves_ds)
    contact = model.contact_clearance if model else "b"
    names = json.loads(curves_ds.attrs["parameters"])
    transform = transform or (lambda x, y: (x, y))
    xs, ys = transform(curves_ds[names[0]].values, curves_ds[names[1]].values)
    present, others = [], []     # (style, legend text); the other surfaces met
    for i in range(curves_ds.sizes["curve"]):
        kind, surface = str(curves_ds["type"].values[i]), str(curves_ds["surface"].values[i])
        grazed = str(curves_ds["grazed"].values[i]) if "grazed" in curves_ds else ""
        style = _style(kind, surface, contact, others)
        ok = np.isfinite(xs[i])
        ax.plot(xs[i][ok], ys[i][ok], linewidth=linewidth, **style)
        words = _label(kind, surface, model, grazed) + (impacting_words(curves_ds, i) if kind != "grazing" else "")
        entry = (tuple(sorted(style.items())), words)
        if entry not in present:
            present.append(entry)
    kinds = []
    for q in range(curves_ds.sizes.get("codim2", 0)):
        kind = str(curves_ds["codim2_type"].values[q])
        ax.plot(*transform(curves_ds[f"codim2_{names[0]}"].values[q],
                           curves_ds[f"codim2_{names[1]}"].values[q]),
                linestyle="none", marker=_MARKERS.get(kind, "x"), markersize=3.5,
                markerfacecolor="white", markeredgecolor="black", markeredgewidth=0.7)
        if kind not in kinds:
            kinds.append(kind)
    if legend and (present or kinds):
        handles = [Line2D([], [], linewidth=1.2, label=label, **dict(style)) for style, label in present]
        handles += [Line2D([], [], linestyle="none", marker=_MARKERS.get(k, "x"), markersize=4,
                           markerfacecolor="white", markeredgecolor="black", label=k) for k in kinds]
        _legend_off_the_data(ax, handles)
    return ax


def _legend_off_the_data(ax, handles):
    """The curves' legend beside the axes, never over the data: a figure legend at the right
    under constrained layout (beside a colour bar too), else anchored outside the axes."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    style = dict(title="curves", fontsize="x-small", title_fontsize="x-small", frameon=False)
    fig = ax.figure
    if isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine):
        fig.legend(handles=handles, loc="outside right upper", **style)
    else:   # kept as its own artist, so a later ax.legend does not remove it
        ax.add_artist(ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                                borderaxespad=0.0, **style))


def curves_figure(curves_ds, path, box=None, axes=None):
    """The curves alone on the parameter plane, written to ``path``.

    ``axes``: for each of the two parameters (factor, label), the axis drawn as the
    parameter times its factor (Omega in rpm, a clearance in µm for a real pair or
    train); None draws the parameters themselves.
    """
    import matplotlib.pyplot as plt

    from geardyn.plots.style import AXIS_WORDS, save, styled

    names = json.loads(curves_ds.attrs["parameters"])
    axes = axes or tuple((1.0, AXIS_WORDS.get(n, n)) for n in names)
    (fx, xlabel), (fy, ylabel) = axes
    if not all(np.isfinite(f) and f > 0 for f in (fx, fy)):
        raise ValueError(f"curves figure: axis factors must be positive and finite, got {fx}, {fy}")

    @styled
    def draw():
        lims = box or json.loads(curves_ds.attrs["box"])
        fig, ax = plt.subplots(figsize=(7.0, 5.6), layout="constrained")   # the size of a map
        draw_curves(ax, curves_ds, transform=lambda x, y: (x * fx, y * fy))
        ax.set(xlim=[v * fx for v in lims[0]], ylim=[v * fy for v in lims[1]], xlabel=xlabel, ylabel=ylabel,
               title=f"bifurcation curves, {_model_words(curves_ds.attrs)}")
        return fig
    return save(draw(), path)


def _model_words(attrs) -> str:
    """The model in a title: "model sdof", or a train's file ("train two_stage.toml")."""
    from pathlib import Path

    described = attrs.get("model_description")
    if described:
        return f"train {Path(described).name}" if described.endswith(".toml") else described
    return f"model {attrs.get('model', 'gear6')}"
