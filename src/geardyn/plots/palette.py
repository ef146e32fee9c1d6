"""The one palette of every map geardyn draws: the figures and the ``geardyn explore`` page.

An I/P label's colour depends on the label alone, never on which other labels a
map holds, so 1/2 has the same green in every map. The hue is the impact state
(blues: none, greens: single-sided, oranges: double-sided), the shade the period
class (1 light .. 7, then one dark shade for periods of 8 and more). Quasi-periodic
cells are a pale tint of their impact state's hue (dotted in the figures),
chaotic cells near-black (striped in the impact state's hue); unresolved points
are a mid grey, failed points white with red crosses, points not computed yet
white.

Plain data and plain functions: no matplotlib, so the page reads it too.
The shades are those of matplotlib's Blues, Greens and Oranges colour maps at
fixed positions (0.30, 0.45, 0.52, 0.60, 0.67, 0.74, 0.81, 0.92 for the periods,
0.14 for QP, 0.80 for the hatches), written out.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Periods from this one up share one shade per impact state.
LONG_PERIOD = 8
#: The period classes in legend order.
PERIOD_CLASSES = ("1", "2", "3", "4", "5", "6", "7", f"≥{LONG_PERIOD}")
IMPACTS = ("0", "1", "2")
IMPACT_NAMES = {"0": "no impact", "1": "single-sided", "2": "double-sided"}

#: Face colour of each (impact state, period class).
SHADES = {
    "0": dict(zip(PERIOD_CLASSES, ("#b7d4ea", "#7fb9da", "#64a9d3", "#4a98c9", "#3686c0", "#2373b6",
                                   "#1561a9", "#08458a"))),
    "1": dict(zip(PERIOD_CLASSES, ("#b8e3b2", "#86cc85", "#6bc072", "#4bb062", "#369f54", "#258d47",
                                   "#127c39", "#005e26"))),
    "2": dict(zip(PERIOD_CLASSES, ("#fdc38d", "#fd9a4e", "#fb8735", "#f3701b", "#e85d0c", "#db4a02",
                                   "#c03f02", "#973003"))),
}
#: The impact state's hue as one colour (hatches, worst-case impact maps).
IMPACT_COLOURS = {"0": "#1764ab", "1": "#157f3b", "2": "#c54102"}
#: Quasi-periodic cells: a pale tint of the impact state's hue.
QP_FACE = {"0": "#dce9f6", "1": "#e2f4dd", "2": "#fee4ca"}
CH_FACE = "#262626"
HATCHES = {"QP": "....", "CH": "////"}
UNRESOLVED_COLOUR = "#8c8c8c"
FAILED_FACE, FAILED_HATCH, FAILED_HATCH_COLOUR = "#ffffff", "xxxx", "#d62728"
PENDING_COLOUR = "#ffffff"
#: The page's colour of a label it has no class for (never one of the above).
OTHER_COLOUR = "#e377c2"
#: Number of attractors at a point (census maps): 1, 2, ..., 8 and more.
COUNT_COLOURS = ("#e6f5b2", "#87d0ba", "#2b9fc2", "#1f7ab5", "#2351a2", "#21308b", "#081d58",
                 "#04102f")


@dataclass(frozen=True, slots=True)
class LabelLook:
    """How one I/P label is drawn: its legend class (``key``, ``text``), face colour and hatch."""

    key: tuple[str, str]     # (impact state, class): class "1".."7", "≥8", "QP", "CH", "?"
    text: str
    face: str
    hatch: str | None = None
    hatch_colour: str | None = None


def ip_class(label: str) -> tuple[str, str]:
    """(impact state, class) of an I/P label; ("", "") for a point not computed."""
    if not label:
        return "", ""
    imp, _, per = label.partition("/")
    if per.isdigit() and int(per) >= LONG_PERIOD:
        per = f"≥{LONG_PERIOD}"
    return imp, per


def label_look(label: str) -> LabelLook:
    """The look of an I/P label ("1/2", "2/QP", "1/?", "?/?", "" for not computed)."""
    key = imp, cls = ip_class(label)
    if imp == "":
        return LabelLook(key, "not computed", PENDING_COLOUR)
    if imp == "?":
        return LabelLook(key, "?/? failed", FAILED_FACE, FAILED_HATCH, FAILED_HATCH_COLOUR)
    if imp in SHADES and cls in SHADES[imp]:
        return LabelLook(key, f"{imp}/{cls}", SHADES[imp][cls])
    if imp in SHADES and cls == "QP":
        return LabelLook(key, f"{imp}/QP", QP_FACE[imp], HATCHES["QP"], IMPACT_COLOURS[imp])
    if imp in SHADES and cls == "CH":
        return LabelLook(key, f"{imp}/CH", CH_FACE, HATCHES["CH"], IMPACT_COLOURS[imp])
    if cls in ("?", "", "unresolved") or imp in SHADES:
        return LabelLook(key, f"{imp}/? unresolved", UNRESOLVED_COLOUR)
    return LabelLook(key, label, OTHER_COLOUR)


def label_colour(label: str) -> str:
    """The face colour of an I/P label (hex)."""
    return label_look(label).face


def count_colour(n: int) -> str:
    """The colour of ``n`` >= 1 coexisting attractors (8 and more share one)."""
    if n < 1:
        raise ValueError(f"a count of attractors is at least 1, got {n}")
    return COUNT_COLOURS[min(n, len(COUNT_COLOURS)) - 1]


def attractor_faces(labels) -> list[str]:
    """A face colour per coexisting attractor of a basin portrait: its I/P label's colour in the maps.

    Two attractors with one label (a symmetric pair, say) cannot both have it: the
    second gets the next shade of its impact state's hue not used yet, so a basin's
    hue still says its impact state; failing that (or a label without a hue),
    the first of `ATTRACTOR_COLOURS` not used.
    """
    faces: list[str] = []
    for label in labels:
        imp, _ = ip_class(label)
        face = label_colour(label)
        spare = [c for c in (*SHADES.get(imp, {}).values(), *ATTRACTOR_COLOURS) if c not in faces]
        faces.append(face if face not in faces else spare[0] if spare else face)
    return faces


#: One colour per coexisting attractor (the page's overlaid attractors), in order.
ATTRACTOR_COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3",
                     "#8c8c8c", "#ccb974", "#64b5cd")
