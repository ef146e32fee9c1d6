"""The orbit panel as five Bokeh figures made once per session and updated in place.

Changing only the data sources, bands and titles on a click sends a small
patch to the browser instead of a new set of plots, which keeps the answer
to a click well within a second. A physical (``--gear``) store's orbits are
drawn in µm, kN and ms (displacement, mesh force, time), and so is a train's (its
file is in SI), whose force panel draws every mesh's force, labelled by mesh; several coexisting
attractors can be drawn at once, each in its own colour.
"""

from __future__ import annotations

import numpy as np
from bokeh.layouts import gridplot
from bokeh.models import BoxAnnotation, ColumnDataSource, Label, Range1d, Span
from bokeh.plotting import figure

from geardyn import models
from geardyn.analyses.attractor import PERIODIC
from geardyn.explore.orbit import SHOWN_PERIODS, PixelOrbit, mesh_force
from geardyn.explore.store import Units
from geardyn.plots.palette import ATTRACTOR_COLOURS

_APART, _BACK = "#f4d7a1", "#f2a7a7"    # as in the point figure: teeth apart, back-side contact
#: The meshes' colours in a train's force panel (Category10 without black, which draws the orbit).
MESH_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf")
_SIZE = dict(width=430, height=300, tools="pan,wheel_zoom,box_zoom,reset,save")


def _bands(fig, dimension: str) -> tuple[BoxAnnotation, BoxAnnotation]:
    """|x5| < b and x5 < -b as shaded bands (horizontal in a time history, vertical in a portrait),
    hidden until there is an orbit to measure them against."""
    lo, hi = ("bottom", "top") if dimension == "height" else ("left", "right")
    apart = BoxAnnotation(fill_color=_APART, fill_alpha=0.6, line_alpha=0, level="underlay",
                          visible=False, **{lo: 0.0, hi: 0.0})
    back = BoxAnnotation(fill_color=_BACK, fill_alpha=0.5, line_alpha=0, level="underlay",
                         visible=False, **{lo: -1.0, hi: 0.0})
    fig.add_layout(apart)
    fig.add_layout(back)
    return apart, back


class OrbitFigures:
    """Time history of x5 with the +-b bands, mesh force, phase portrait, section points, multipliers."""

    def __init__(self, units: Units | None = None, name: str = "", meshes: tuple = ()):
        self.units, self.prefix, self.meshes = units, name, tuple(meshes)
        # a train's orbits are drawn in µm, mm/s, kN and ms too (its file is in SI): the scales are
        # its assembly's, set at each update
        self.physical = units is not None or bool(self.meshes)
        self.length = units.um if units else 1.0        # µm per unit of x5
        self.time = units.ms if units else 1.0          # ms per unit of tau
        x5 = "x5 [µm]" if self.physical else "x5"
        x6 = "x5 rate [mm/s]" if self.physical else "x6"
        self.names = x5, x6
        self.history = ColumnDataSource({"xs": [], "ys": [], "color": []})
        self.trajectory = ColumnDataSource({"xs": [], "ys": [], "color": []})
        self.section = ColumnDataSource({"x5": [], "x6": [], "color": []})
        self.multipliers = ColumnDataSource({"re": [], "im": [], "color": []})

        self.f_history = figure(title=f"{name}x5 (bands: teeth apart, back-side contact)",
                                x_axis_label="t [ms]" if self.physical else "tau", y_axis_label=x5,
                                y_range=Range1d(-1, 1), **_SIZE)
        self.f_history.multi_line("xs", "ys", source=self.history, color="color")
        self.h_bands = _bands(self.f_history, "height")

        self.kn = units.kn if units else None          # kN per unit of force (over k_m L)
        self.force = ColumnDataSource({"xs": [], "ys": [], "color": []})
        self.f_force = figure(title=f"{name}mesh force (dashed: static)",
                              x_axis_label="t [ms]" if self.physical else "tau",
                              y_axis_label="mesh force [kN]" if self.physical else "mesh force / fm",
                              x_range=self.f_history.x_range, **_SIZE)   # zooms with the time history
        self.f_force.multi_line("xs", "ys", source=self.force, color="color")
        self.static = Span(location=0.0, dimension="width", line_dash="dashed", line_color="grey",
                           visible=False)
        self.f_force.add_layout(self.static)
        # a train: every mesh's force, labelled by mesh, and its static force dashed in its colour
        self.mesh_force = ColumnDataSource({"xs": [], "ys": [], "color": [], "label": []})
        self.mesh_static = ColumnDataSource({"xs": [], "ys": [], "color": []})
        if self.meshes:
            self.f_force.multi_line("xs", "ys", source=self.mesh_force, color="color", line_width=1.2,
                                    legend_field="label")
            self.f_force.multi_line("xs", "ys", source=self.mesh_static, color="color", line_dash="dashed")
            self.f_force.legend.location = "top_right"
            self.f_force.legend.label_text_font_size = "9px"
            self.f_force.legend.click_policy = "hide"

        self.f_phase = figure(title="phase portrait (dots: section tau = 0)", x_axis_label=x5,
                              y_axis_label=x6, x_range=Range1d(-1, 1), **_SIZE)
        self.f_phase.multi_line("xs", "ys", source=self.trajectory, color="color")
        self.f_phase.scatter("x5", "x6", source=self.section, color="color", size=6)
        self.p_bands = _bands(self.f_phase, "width")

        self.f_section = figure(title="Poincare section", x_axis_label=x5, y_axis_label=x6, **_SIZE)
        self.dots = self.f_section.scatter("x5", "x6", source=self.section, color="color", size=6)

        self.f_mult = figure(title="Floquet multipliers", x_axis_label="Re", y_axis_label="Im",
                             x_range=Range1d(-1.15, 1.15), y_range=Range1d(-1.15, 1.15),
                             frame_width=250, frame_height=250, tools=_SIZE["tools"])
        th = np.linspace(0, 2 * np.pi, 361)
        self.f_mult.line(np.cos(th), np.sin(th), color="grey")
        self.f_mult.scatter("re", "im", source=self.multipliers, marker="x", size=12, line_width=2,
                            color="color")
        self.note = Label(x=0, y=0, text="", text_align="center", text_baseline="middle",
                          text_font_size="11px")
        self.f_mult.add_layout(self.note)
        # the multipliers stand apart (the page puts them under the orbit's table)
        self.layout = gridplot([[self.f_history, self.f_force], [self.f_phase, self.f_section]],
                               toolbar_location="right")
        self.mult_layout = gridplot([[self.f_mult]], toolbar_location="right")

    def _mesh_lines(self, o: PixelOrbit, count: int, k: int, lines: dict, statics: dict) -> None:
        """A train orbit's mesh forces in kN over ms (its k-th of ``count`` orbits), each in its
        mesh's colour and labelled by mesh, with its static force (dashed)."""
        from geardyn.analyses.train import mesh_forces

        forces = mesh_forces(o.pixel.params, o.t, o.x) / 1e3
        t = o.t * self.time
        for m, name in enumerate(self.meshes):
            colour = MESH_COLOURS[(m + k * len(self.meshes)) % len(MESH_COLOURS)]
            lines["xs"].append(t)
            lines["ys"].append(forces[m])
            lines["color"].append(colour)
            lines["label"].append(name if count == 1 else f"{name} (attractor {k + 1})")
            if m < len(o.meshes):
                statics["xs"].append([float(t[0]), float(t[-1])])
                statics["ys"].append([o.meshes[m].static_force_n / 1e3] * 2)
                statics["color"].append(colour)

    def clear(self, note: str = ""):
        for src in (self.history, self.force, self.trajectory, self.section, self.multipliers,
                    self.mesh_force, self.mesh_static):
            src.data = {k: [] for k in src.data}
        for band in (*self.h_bands, *self.p_bands):
            band.visible = False
        self.static.visible = False
        self.note.text = note

    def update(self, o: PixelOrbit):
        """Show orbit ``o`` (nothing when it failed)."""
        self.update_many([o], ["black"])

    def update_many(self, orbits: list[PixelOrbit], colours: list[str] | None = None):
        """Show several orbits of one pixel at once (coexisting attractors), each in its colour."""
        ok = [o for o in orbits if o.ok]
        if not ok:
            self.clear("no orbit")
            return
        colours = colours or [ATTRACTOR_COLOURS[k % len(ATTRACTOR_COLOURS)] for k in range(len(ok))]
        L, T = self.length, self.time
        hist, force, traj, sec, mult = ({"xs": [], "ys": [], "color": []}, {"xs": [], "ys": [], "color": []},
                                        {"xs": [], "ys": [], "color": []}, {"x5": [], "x6": [], "color": []},
                                        {"re": [], "im": [], "color": []})
        p = ok[0].pixel.params
        # kN for a --gear store, else over the load fm (its maximum is the DLC)
        per_force = self.kn if self.kn is not None else 1.0 / getattr(p, models.of(p).load)
        model = models.of(ok[0].pixel.params)   # the data keys stay x5, x6; the labels are the model's
        c, v, xc = model.contact_component, model.contact_rate, model.contact_name
        bn = model.contact_clearance
        if self.meshes:         # a train: µm of its length unit L, ms of its time unit N1 / w_n
            a = p.assembly
            L, T = self.length, self.time = a.length * 1e6, a.section / a.omega_n * 1e3
        unit = " [µm]" if self.physical else ""
        self.f_history.yaxis.axis_label = xc + unit
        for fig in (self.f_phase, self.f_section):
            fig.xaxis.axis_label = xc + unit
            fig.yaxis.axis_label = (f"{xc} rate [mm/s]" if self.meshes else self.names[1]) if self.physical \
                else model.state_names[v]
        meshes, statics = {"xs": [], "ys": [], "color": [], "label": []}, {"xs": [], "ys": [], "color": []}
        for k, (o, colour) in enumerate(zip(ok, colours)):
            att = o.attractor
            x5, x6 = o.x[:, c] * L, o.x[:, v] * L / T
            hist["xs"].append(o.t * T)
            hist["ys"].append(x5)
            hist["color"].append(colour)
            f = mesh_force(o.pixel.params, o.t, o.x)
            if self.meshes:
                self._mesh_lines(o, len(ok), k, meshes, statics)
            elif f is not None:
                force["xs"].append(o.t * T)
                force["ys"].append(f * per_force)
                force["color"].append(colour)
            traj["xs"].append(x5)
            traj["ys"].append(x6)
            traj["color"].append(colour)
            sec["x5"] += list(att.strobe[:, c] * L)
            sec["x6"] += list(att.strobe[:, v] * L / T)
            sec["color"] += [colour if len(ok) > 1 else "red"] * len(att.strobe)
            if att.floquet is not None:
                mu = att.floquet.multipliers
                mult["re"] += list(mu.real)
                mult["im"] += list(mu.imag)
                mult["color"] += [colour if len(ok) > 1 else "#1f77b4"] * len(mu)
        self.history.data, self.trajectory.data, self.section.data = hist, traj, sec
        self.force.data = force
        self.mesh_force.data, self.mesh_static.data = meshes, statics
        self.static.location = getattr(p, models.of(p).load) * per_force     # fm: the static mesh force
        self.static.visible = bool(force["xs"])
        self.f_force.title.text = self.prefix + (
            "mesh forces, back side < 0 (dashed: static)" if meshes["xs"] else
            "mesh force (dashed: static)" if force["xs"] else "mesh force: not drawn for this model")
        self.multipliers.data = mult
        b = getattr(ok[0].pixel.params, bn) * L
        every = np.concatenate(traj["xs"])
        lo, hi = min(float(every.min()), -b), max(float(every.max()), b)
        pad = 0.08 * (hi - lo + 1e-9)
        for rng in (self.f_history.y_range, self.f_phase.x_range):   # x5 with both band edges
            rng.start, rng.end = lo - pad, hi + pad
        bottom = lo - 2 * pad - (hi - lo + 1.0)        # the back-side band's lower edge, off screen
        for apart, back, lo_, hi_ in ((*self.h_bands, "bottom", "top"), (*self.p_bands, "left", "right")):
            setattr(apart, lo_, -b)
            setattr(apart, hi_, b)
            setattr(back, lo_, bottom)
            setattr(back, hi_, -b)
            apart.visible = back.visible = True
        att = ok[0].attractor
        n = att.period if att.kind == PERIODIC else SHOWN_PERIODS
        span = f"{len(ok)} attractors" if len(ok) > 1 else f"{n} period{'s' * (n > 1)}"
        title = f"{self.prefix}{xc} over {span} (bands: |{xc}| < {bn}, {xc} < -{bn})"
        if len(title) > 46:         # a train's long names: the panel is 46 characters wide
            title = f"{self.prefix}{xc} over {span}\n(bands: teeth apart, back-side contact)"
        self.f_history.title.text = title
        self.f_section.title.text = f"Poincare section ({len(sec['x5'])} point{'s' * (len(sec['x5']) != 1)})"
        self.dots.glyph.size = 3 if len(sec["x5"]) > 50 else 7
        with_mu = [o.attractor for o in ok if o.attractor.floquet is not None]
        r = max([1.15] + [1.1 * a.floquet.max_modulus for a in with_mu])
        if len(ok) == 1 and with_mu:
            self.note.text = ""
            self.f_mult.title.text = f"multipliers (max |mu| = {att.floquet.max_modulus:.4f})"
        elif len(ok) == 1:
            self.note.text = f"{att.kind}: no multipliers\nLyapunov exponent {att.lyapunov:.3g}"
            self.f_mult.title.text = "Floquet multipliers"
        else:
            self.note.text = "" if with_mu else "no periodic attractor: no multipliers"
            self.f_mult.title.text = f"multipliers ({len(with_mu)} periodic attractors)"
        self.f_mult.x_range.start, self.f_mult.x_range.end = -r, r
        self.f_mult.y_range.start, self.f_mult.y_range.end = -r, r
