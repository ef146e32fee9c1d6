"""The page of ``geardyn explore``: Panel layout, HoloViews/Bokeh plots, background work.

One `Explorer` per browser session, over one store or several side by side
(`StoreView` each: its map, its orbit panel, its command). The maps share
their axes; clicking any of them computes the orbit at that point in every
store, in a worker thread (`geardyn.explore.orbit.orbit_at`, or every
attractor of a census store, `geardyn.explore.orbit.census_orbits`), and
hands the result back to the session's event loop with
``doc.add_next_tick_callback``, so the page keeps answering while it
computes; a stale result (the user clicked again meanwhile) is dropped. The
line diagram runs in its own worker thread with a progress bar. Every
script and stylesheet is served by this server (Bokeh "server" resources):
the page needs no network.
"""

from __future__ import annotations

import html
import logging
import time
import traceback
from concurrent.futures import ThreadPoolExecutor

import holoviews as hv
import numpy as np
import panel as pn
from bokeh.models import CustomJSHover, FixedTicker, HoverTool
from holoviews.plotting.util import process_cmap

from geardyn import models
from geardyn.errors import GeardynError
from geardyn.explore import orbit as orb
from geardyn.explore.figures import OrbitFigures
from geardyn.explore.store import (CURVE_TYPES, axis, categories, codes, curve_paths, grid, is_categorical,
                                   map_variables, safe_name, selector_title, side_by_side, stride, title,
                                   units)
from geardyn.plots.palette import (ATTRACTOR_COLOURS, IMPACT_COLOURS, IMPACT_NAMES, IMPACTS, count_colour,
                                   label_colour)

hv.extension("bokeh", logo=False)
log = logging.getLogger("geardyn.explore")

#: Line styles of the bifurcation curves on the map.
CURVE_STYLE = {"PD": ("#d62728", "solid"), "SN": ("#000000", "dashed"), "NS": ("#9467bd", "dotdash"),
               "grazing": ("#8c8c00", "dotted"), "other": ("#7f7f7f", "solid")}
#: Points of the optional brute-force sweep of a line diagram.
BRUTE_POINTS = 100
_PERIOD_COLOURS = {1: "#1f77b4", 2: "#ff7f0e", 4: "#2ca02c", 8: "#d62728", 16: "#9467bd"}
#: The attractor selector's entry that draws every attractor of a census pixel at once.
ALL_ATTRACTORS = "all, overlaid"
#: Characters per line of the command box (its width over a monospace character's).
COMMAND_CHARS = 120
#: Width of the control column; its texts wrap inside it.
CONTROLS_WIDTH = 340
#: Stylesheets of the page's panes (each Panel component has its own shadow DOM): messages wrap
#: inside their column, the command box is monospace and never scrolls.
WRAP = [".msg, table, td { white-space: normal; overflow-wrap: anywhere; }",
        "table.attractors th, table.attractors td { padding: 0 0.8em 0 0; text-align: left; }"]
COMMAND_CSS = ["textarea { font-family: monospace; font-size: 12px; overflow-y: hidden; }"]


def _background(pool: ThreadPoolExecutor, doc, work, done):
    """Run ``work()`` in ``pool``; ``done(result or exception)`` on the session's event loop."""
    def run():
        try:
            result = work()
        except Exception as exc:  # noqa: BLE001 - shown in the page as a message, logged in full
            log.error("background work failed:\n%s", traceback.format_exc())
            result = exc
        doc.add_next_tick_callback(lambda: done(result))
    return pool.submit(run)


def _name(name: str):
    """A HoloViews hook that names the Bokeh figure (the browser test finds it by that name)."""
    def hook(plot, element):
        plot.state.name = name
    return hook


def _say(pane, text: str):
    """Set a message pane (wrapped, so its text is one element of the page)."""
    pane.object = f"<div class='msg'>{text}</div>"


def _seconds(seconds: float) -> str:
    """A duration as the status line says it: "4 ms", "1.62 s"."""
    return f"{1000 * seconds:.0f} ms" if seconds < 0.1 else f"{seconds:.2f} s"


def _message(exc: BaseException) -> str:
    if isinstance(exc, GeardynError):
        return str(exc)
    return f"internal error ({type(exc).__name__}: {exc}); the server log has the details"


def _number(value, spec: str) -> str:
    """A table cell's number ("n/a" for a missing one)."""
    return "n/a" if value is None or not np.isfinite(value) else format(value, spec)


def map_palette(ds, name: str, cats: list[str]) -> list[str]:
    """The colours of a categorical map's categories: the figures' palette for I/P labels."""
    if name == "label":
        return [label_colour(c) for c in cats]
    return process_cmap("Category10" if len(cats) <= 10 else "Category20", ncolors=max(len(cats), 1),
                        categorical=True)


class StoreView:
    """One store on the page: its map, its clicked pixel, its orbit panel and its command."""

    def __init__(self, ds, name: str, index: int, curves=None):
        self.ds, self.name, self.index, self.grid = ds, name, index, grid(ds)
        self.units = units(ds)
        self.x_name, self.x_title = axis(ds, self.grid.x)
        self.y_name, self.y_title = axis(ds, self.grid.y)
        self.curves = curve_paths(curves, self.grid) if curves is not None else []
        self.variables = map_variables(ds)
        self.census = "att_motion" in ds
        self.orbit: orb.PixelOrbit | None = None
        self.orbits: list[orb.PixelOrbit] = []
        self.pixel: orb.Pixel | None = None
        self._marker = hv.streams.Pipe(data=[])   # the clicked pixel
        self.status = pn.pane.HTML("Click a pixel of the map to compute its orbit.",
                                   css_classes=["orbit-status"], width=430, stylesheets=WRAP)
        self.attractors = pn.pane.HTML("", css_classes=["attractor-table"], width=430,
                                       visible=self.census, stylesheets=WRAP)
        self.pick = pn.widgets.Select(label="Attractor drawn", options=[], width=300, visible=False)
        self.table = pn.pane.HTML("", css_classes=["orbit-table"], width=330)
        # the panel is headed by the store when there are several; a train's draws every mesh's force
        self.figures = OrbitFigures(self.units, meshes=tuple(ds["mesh"].values.tolist()) if "mesh" in ds.coords
                                    else ())
        self.command = pn.widgets.TextAreaInput(label=f"The same orbit from the command line ({name})",
                                                value="", rows=1, auto_grow=True, max_rows=8,
                                                width=1100, css_classes=["orbit-command"],
                                                stylesheets=COMMAND_CSS)
        self.download = pn.widgets.FileDownload(callback=self._csv, filename="orbit.csv",
                                                label="Download orbit CSV", disabled=True,
                                                color="primary", width=CONTROLS_WIDTH - 20)
        self.diagram_pane = pn.pane.HoloViews(sizing_mode="fixed")   # the line diagram of this store
        self.named = False          # several stores on the page: names in labels and file names
        self.pick.param.watch(self._draw_pick, "value")

    # -- the map --------------------------------------------------------------
    def axis_values(self, sub, dim: str) -> np.ndarray:
        name = self.x_name if dim == self.grid.x else self.y_name
        return sub[name].values

    def map_element(self, variable: str, sweep: str):
        """The map image of ``variable``; its compact tooltip gives the point and two values."""
        g, ds = self.grid, self.ds
        if variable not in self.variables:
            variable = self.variables[0]
        sub = ds.sel(sweep=sweep if sweep in ds["sweep"].values else ds["sweep"].values[0])
        step = stride(sub.sizes[g.y], sub.sizes[g.x])
        sub = sub.isel({g.y: slice(None, None, step), g.x: slice(None, None, step)})
        shown = [variable] + (["label"] if variable != "label" and "label" in self.variables else [])
        arrays, dims, tips, formatters = [], [], [], {}
        for v in shown:
            field = "@image" if v == variable else f"@{{{v}}}"
            if is_categorical(ds, v):
                cats = categories(ds[v].values)
                arrays.append(codes(sub[v].values, cats))
                formatters[field] = CustomJSHover(
                    args={"cats": [c or "(pending)" for c in cats]},
                    code="const k = Math.round(value); return k >= 0 && k < cats.length ? cats[k] : '';")
                tips.append((v, field + "{custom}"))
            else:
                arrays.append(sub[v].values.astype(float))
                tips.append((v, field + "{0.[0000]}"))
            dims.append(hv.Dimension(v, label=title(ds, v)))
        tooltips = [(self.x_title, "$x{0.[000]}"), (self.y_title, "$y{0.[000]}")]
        if self.units is not None:     # the dimensionless values beside the physical ones
            for dim, name, field in ((g.x, self.x_name, "$x"), (g.y, self.y_name, "$y")):
                a, c = sub[dim].values, sub[name].values
                if name != dim and c[-1] != 0:
                    formatters[field] = CustomJSHover(args={"f": float(a[-1] / c[-1])}, code=(
                        "return format === 'plain' ? String(Number((value * f).toPrecision(5))) : "
                        "(Math.round(value * 1000) / 1000).toString();"))
                    tooltips.append((dim, field + "{plain}"))
                    tooltips = [(t, v.replace(field + "{0.[000]}", field + "{physical}")) for t, v in tooltips]
        tooltips += tips
        img = hv.Image((self.axis_values(sub, g.x), self.axis_values(sub, g.y), *arrays),
                       kdims=[hv.Dimension(self.x_name, label=self.x_title),
                              hv.Dimension(self.y_name, label=self.y_title)], vdims=dims)
        every = f" (every {step}th pixel)" if step > 1 else ""
        opts = dict(colorbar=True, clabel=title(ds, variable), width=600, height=430,
                    tools=[HoverTool(tooltips=tooltips, formatters=formatters, mode="mouse",
                                     attachment="right")],
                    default_tools=["pan", "wheel_zoom", "box_zoom", "reset", "save"],
                    clipping_colors={"NaN": "#e8e8e8"},
                    hooks=[_name("geardyn-map" + (f"-{self.index + 1}" if self.index else ""))],
                    title=f"{self.name}: {title(ds, variable)}{every}")
        if is_categorical(ds, variable):
            cats = categories(ds[variable].values)
            opts.update(cmap=map_palette(ds, variable, cats), clim=(-0.5, len(cats) - 0.5), colorbar_opts={
                "ticker": FixedTicker(ticks=list(range(len(cats)))),
                "major_label_overrides": {k: c or "(pending)" for k, c in enumerate(cats)}})
        elif variable in ("impact", "worst_impact"):    # the impact states' hues of the figures
            opts.update(cmap=[IMPACT_COLOURS[i] for i in IMPACTS], clim=(-0.5, 2.5),
                        colorbar_opts={"ticker": FixedTicker(ticks=[0, 1, 2]), "major_label_overrides": {
                            int(i): f"{i}: {IMPACT_NAMES[i]}" for i in IMPACTS}})
        elif variable == "n_attractors":    # counts: one class per number, from 1
            top = max(int(np.nanmax(ds[variable].values)), 1)
            opts.update(cmap=[count_colour(n) for n in range(1, top + 1)], clim=(0.5, top + 0.5),
                        colorbar_opts={"ticker": FixedTicker(ticks=list(range(1, top + 1)))})
        else:
            opts.update(cmap="viridis")
        return img.opts(**opts)

    def curve_overlay(self):
        out = []
        for c in self.curves:
            colour, dash = CURVE_STYLE[c["type"]]
            x, y = self._to_axes(c["x"], c["y"])
            out.append(hv.Curve((x, y), self.x_name, self.y_name,
                                label=c["type"] if c["type"] in CURVE_TYPES else "other").opts(
                color=colour, line_dash=dash, line_width=1.5))
        return out

    def _along(self, dim: str, name: str, v):
        """Values of grid dimension ``dim`` in the page's coordinate ``name`` (linear along the axis)."""
        if name == dim:
            return np.asarray(v)
        a, c = self.ds[dim].values, self.ds[name].values
        if len(a) > 1:
            return c[0] + (np.asarray(v) - a[0]) * (c[-1] - c[0]) / (a[-1] - a[0])
        return np.asarray(v) * (c[0] / a[0]) if a[0] != 0 else np.asarray(v)   # one value: c = f a

    def _to_axes(self, x, y):
        """Grid values (e.g. Omega, b) to the page's axes (rpm, µm for a --gear store)."""
        return self._along(self.grid.x, self.x_name, x), self._along(self.grid.y, self.y_name, y)

    def overlay(self, variable: str, sweep: str, on_tap):
        img = self.map_element(variable, sweep)
        tap = hv.streams.Tap(source=img, x=None, y=None)
        tap.add_subscriber(on_tap)
        marker = hv.DynamicMap(lambda data: hv.Points(data, [self.x_name, self.y_name]),
                               streams=[self._marker]).opts(marker="x", size=14, color="red",
                                                            line_width=3)
        return hv.Overlay([img, *self.curve_overlay()]) * marker

    def grid_point(self, x: float, y: float) -> tuple[float, float]:
        """The grid values (y, x) of the pixel nearest a point of the page's axes."""
        g = self.grid
        ix = int(np.argmin(np.abs(self.ds[self.x_name].values - x)))
        iy = int(np.argmin(np.abs(self.ds[self.y_name].values - y)))
        return float(self.ds[g.y].values[iy]), float(self.ds[g.x].values[ix])

    # -- the orbit at a pixel -------------------------------------------------
    def start(self, sweep: str, x: float, y: float):
        """Mark the pixel nearest (x, y) and say that its orbit is being computed."""
        gy, gx = self.grid_point(x, y)
        px = orb.pixel(self.ds, sweep if sweep in self.ds["sweep"].values else
                       str(self.ds["sweep"].values[0]), gy, gx)
        self.pixel = px
        _say(self.status, f"<b>computing the orbit at {html.escape(px.where_words())} ...</b>")
        at = orb.pixel_parameters(self.ds, px.sweep, gy, gx)[0]
        self._marker.send([(float(self.ds[self.x_name].sel({self.grid.x: at[self.grid.x]})),
                            float(self.ds[self.y_name].sel({self.grid.y: at[self.grid.y]})))])
        if self.census:
            rows = orb.stored_attractors(px)
            kv = any(a.kv is not None for a in rows)        # a --gear census store: K_v and kN
            force = any(a.force_kn is not None for a in rows)
            lines = "".join(
                f"<tr><td>{html.escape(a.label)}</td><td>{100 * a.basin:.0f} ± {100 * a.basin_se:.0f} %</td>"
                f"<td>{_number(a.kv if kv else a.dlc, '.3f')}</td>"
                + (f"<td>{_number(a.force_kn, '.3g')}</td>" if force else "")
                + f"<td>{a.impact}</td></tr>" for a in rows)
            head = ("<th>K_v</th>" if kv else "<th>DLC</th>") + ("<th>peak force [kN]</th>" if force else "")
            self.attractors.object = (
                f"<table class='attractors'><tr><th>attractor</th><th>basin</th>{head}"
                f"<th>impact</th></tr>{lines}</table>"
                f"<div class='msg'>{len(rows)} attractor{'s' * (len(rows) != 1)} in the map's census "
                f"here</div>")
        return px

    def work(self, px: orb.Pixel):
        """What the worker thread computes for ``px``: its orbit(s)."""
        if self.census:
            return orb.census_orbits(px)
        return [orb.orbit_at(px)]

    def show(self, result, px: orb.Pixel, seconds: float):
        """Show the worker's result (or its exception) for ``px``."""
        if isinstance(result, BaseException):
            result = [orb.failed_orbit(px, _message(result))]
        if not result:
            result = [orb.failed_orbit(px, "the census at this point found no attractor again")]
        self.orbits = result
        if self.census:
            entries = {f"{k + 1}: {o.attractor.label} ({o.message})": k
                       for k, o in enumerate(result) if o.ok}
            if len(entries) > 1:
                entries[ALL_ATTRACTORS] = -1
            self.pick.options = entries
            self.pick.visible = bool(entries)
            swept = str(px.stored.get("label", ""))      # the attractor the map's pixel shows, if found
            first = next((k for k, o in enumerate(result) if o.ok and o.attractor.label == swept),
                         next(iter(entries.values()), 0))
            if self.pick.value == first:
                self._draw_pick()
            else:
                self.pick.value = first      # draws it
        else:
            self._show_one(result[0])
        shown = self.orbit
        where = html.escape(px.where_words())
        if shown is not None and shown.ok:
            note = f"<br>{html.escape(shown.message)}" if shown.message and not self.census else ""
            found = (f"; {len(self.orbits)} attractor{'s' * (len(self.orbits) != 1)} found again"
                     if self.census else "")
            _say(self.status, f"<b>{html.escape(shown.attractor.label)}</b> at {where} "
                              f"(computed in {_seconds(seconds)}{found}){note}")
        else:
            msg = shown.message if shown is not None else "no orbit"
            _say(self.status, f"<span style='color:#b00'><b>no orbit at {where}:</b> "
                              f"{html.escape(msg)}</span>")
        stem = safe_name(self.name.rsplit("/", 1)[-1].removesuffix(".zarr")) + "_" if self.named else ""
        self.download.filename = f"orbit_{stem}" + "_".join(f"{k}{v:.6g}" for k, v in px.where.items()) + ".csv"
        self.download.disabled = not (shown is not None and shown.ok)

    def _csv(self):
        from io import StringIO
        o = self.orbit
        return StringIO(o.csv() if o is not None and o.ok else "")

    def _draw_pick(self, *_):
        if not self.orbits:
            return
        k = self.pick.value
        if k == -1:
            ok = [o for o in self.orbits if o.ok]
            self.orbit = ok[0]
            self.figures.update_many(ok, [ATTRACTOR_COLOURS[i % len(ATTRACTOR_COLOURS)]
                                          for i in range(len(ok))])
            self._table(ok[0])
            self._set_command("\n".join(o.command() for o in ok))
            return
        self._show_one(self.orbits[k if isinstance(k, int) and 0 <= k < len(self.orbits) else 0])

    def _show_one(self, o: orb.PixelOrbit):
        self.orbit = o
        self._table(o)
        self.figures.update(o)
        self._set_command(o.command())

    def _set_command(self, text: str):
        """The command box holds ``text`` with every line in view (no scroll bar, no empty rows)."""
        rows = sum(max(1, -(-len(line) // COMMAND_CHARS)) for line in text.splitlines() or [""])
        self.command.rows = self.command.max_rows = rows
        self.command.value = text

    def _table(self, o: orb.PixelOrbit):
        rows = "".join(f"<tr><th style='text-align:left;padding-right:1em'>{html.escape(k)}</th>"
                       f"<td class='v-{safe_name(k)}'>{html.escape(v)}</td></tr>" for k, v in o.rows())
        self.table.object = f"<table class='orbit'>{rows}</table>"

    def panel(self):
        """The orbit panel: status, attractors, table and multipliers beside the orbit's figures, its
        command under them; headed by the store's name when the page has several."""
        head = [pn.pane.HTML(f"<h3 style='margin:8px 0 0 0'>{html.escape(self.name)}</h3>")] if self.named else []
        left = pn.Column(self.status, self.attractors, self.pick, self.table, pn.pane.Bokeh(self.figures.mult_layout))
        return pn.Column(*head, pn.Row(left, pn.pane.Bokeh(self.figures.layout)), self.command)

    # -- the diagram along the line ------------------------------------------
    def diagram_plot(self, d, px: orb.Pixel):
        """Section points of the branches (stable opaque, unstable faint), bifurcations, the pixel;
        in the map's axes (rpm, and µm of the contact coordinate, for a --gear store)."""
        model = models.of(d.params)
        c, xc = model.contact_component, model.contact_name
        um = self.units.um if self.units is not None else 1.0
        if d.parameter == self.grid.x:
            along, x_title = (lambda v: self._along(self.grid.x, self.x_name, v)), self.x_title
        else:
            along, x_title = np.asarray, d.parameter
        y_title = f"section {xc}" + (" [µm]" if self.units is not None else "")
        kdim, vdim = hv.Dimension("parameter", label=x_title), hv.Dimension("section", label=y_title)
        layers = []
        for sw in d.sweeps:
            v = np.repeat(along(sw.values), sw.section_contact.shape[1])
            layers.append(hv.Scatter((v, sw.section_contact.ravel() * um), kdim, vdim,
                                     label="brute force").opts(color="#bbbbbb", size=2))
        for br in d.branches:
            lam, sec, stable = along(br.column("values")), br.column("section_contact") * um, br.column("stable")
            colour = _PERIOD_COLOURS.get(br.period, "#7f7f7f")
            for keep, alpha, label in ((stable, 1.0, f"P{br.period}"), (~stable, 0.25, None)):
                if keep.any():
                    pts = (np.repeat(lam[keep], sec.shape[1]), sec[keep].ravel())
                    el = hv.Scatter(pts, kdim, vdim, label=label or "")
                    layers.append(el.opts(color=colour, alpha=alpha, size=3))
        if d.bifurcations:
            bif = hv.Scatter([(float(along(bf.value)), float(bf.state[c]) * um, bf.type) for bf in d.bifurcations],
                             kdim, [vdim, "type"], label="bifurcations")
            layers.append(bif.opts(marker="triangle", size=9, color="black", tools=["hover"]))
        layers.append(hv.VLine(float(along(px.params.as_dict()[d.parameter]))).opts(color="red", line_dash="dashed"))
        name = f"{self.name}: " if self.named else ""
        # the map's extent: Panel links the diagram's x axis to the map's, which would widen the map
        x = self.ds[self.x_name].values
        half = (x[-1] - x[0]) / (2 * (len(x) - 1)) if len(x) > 1 else 0.5 * abs(x[0]) or 0.5
        extent = {"xlim": (float(x[0] - half), float(x[-1] + half))} if d.parameter == self.grid.x else {}
        return hv.Overlay(layers).opts(width=560, height=430, legend_position="right", show_legend=True,
                                       title=f"{name}diagram along the line, {self.line_words(px)}", **extent)

    def line_words(self, px: orb.Pixel) -> str:
        """The fixed value of the line through ``px``: "b = 0.1", or "half backlash = 8.75 µm"."""
        g = self.grid
        if self.y_name != g.y and self.y_name in px.stored:
            words, _, unit = self.y_title.partition(" [")
            return f"{words} = {px.stored[self.y_name]:.6g} {unit.rstrip(']')}"
        return f"{g.y} = {px.where[g.y]:.6g}"


class Explorer:
    """The page for one map store or several (one instance per browser session)."""

    def __init__(self, ds, name: str, curves=None, others=()):
        self.views = [StoreView(ds, name, 0, curves)]
        for k, (other, other_name) in enumerate(others):
            side_by_side(ds, other, (name, other_name))
            self.views.append(StoreView(other, other_name, k + 1))
        for view in self.views if len(self.views) > 1 else ():
            view.named = True
            view.download.label = f"Download orbit CSV ({view.name})"
        first = self.views[0]
        self.ds, self.name, self.grid = ds, name, first.grid
        self.variables = list(dict.fromkeys(v for view in self.views for v in view.variables))
        self._clicks = 0
        self._orbit_pool = ThreadPoolExecutor(1, thread_name_prefix="geardyn-orbit")
        self._diagram_pool = ThreadPoolExecutor(1, thread_name_prefix="geardyn-diagram")
        self._last_progress = 0.0
        self._diagram_running = False

        self.variable = pn.widgets.Select(label="Map variable", value=self.variables[0], width=CONTROLS_WIDTH - 20,
                                          options={selector_title(next(w.ds for w in self.views
                                                                       if v in w.variables), v): v
                                                   for v in self.variables})
        sweeps = list(dict.fromkeys(str(s) for view in self.views for s in view.ds["sweep"].values))
        self.sweep = pn.widgets.Select(label="Sweep", options=sweeps, value=sweeps[0],
                                       visible=len(sweeps) > 1, width=CONTROLS_WIDTH - 20)
        self.map_pane = pn.pane.HoloViews(sizing_mode="fixed")
        self.diagram_button = pn.widgets.Button(label="Diagram along this line", disabled=True,
                                                color="primary", width=200)
        self.with_brute = pn.widgets.Checkbox(label=f"with a brute-force sweep ({BRUTE_POINTS} points)")
        self.progress = pn.indicators.Progress(value=0, max=100, width=CONTROLS_WIDTH - 20, visible=False,
                                               css_classes=["diagram-progress"])
        self.diagram_status = pn.pane.HTML("", css_classes=["diagram-status"], width=CONTROLS_WIDTH - 20,
                                           stylesheets=WRAP)
        self.diagram_button.on_click(self._start_diagram)
        self.variable.param.watch(self._redraw_map, "value")
        self.sweep.param.watch(self._redraw_map, "value")
        self._redraw_map()

    # the first store's pieces, by their old names
    @property
    def figures(self):
        return self.views[0].figures

    @property
    def command(self):
        return self.views[0].command

    @property
    def orbit(self):
        return self.views[0].orbit

    @property
    def pixel(self):
        return self.views[0].pixel

    def map_element(self, variable: str, sweep: str):
        return self.views[0].map_element(variable, sweep)

    def _curve_overlay(self):
        return self.views[0].curve_overlay()

    def _redraw_map(self, *_):
        maps = [view.overlay(self.variable.value, self.sweep.value, self._on_tap).opts(
            legend_position="bottom", legend_cols=4) for view in self.views]
        self.map_pane.object = maps[0] if len(maps) == 1 else hv.Layout(maps).opts(shared_axes=True)

    # -- the orbit at a pixel -------------------------------------------------
    def _on_tap(self, x=None, y=None):
        if x is None or y is None:
            return
        self._clicks += 1
        click = self._clicks
        doc = pn.state.curdoc
        self.diagram_button.disabled = True
        for view in self.views:
            px = view.start(self.sweep.value, x, y)
            started = time.perf_counter()

            def done(result, view=view, px=px, started=started):
                if click != self._clicks:          # the user has clicked elsewhere since
                    return
                view.show(result, px, time.perf_counter() - started)
                self.diagram_button.disabled = self._diagram_running
            _background(self._orbit_pool, doc, lambda view=view, px=px: view.work(px), done)

    def _show_orbit(self, o: orb.PixelOrbit, seconds: float):
        """Show ``o`` in the first store's panel (as a click does)."""
        self.views[0].show([o], o.pixel, seconds)

    # -- the diagram along the line -----------------------------------------
    def _start_diagram(self, *_):
        """The diagram along the clicked line of every store (one after the other, one progress bar)."""
        work = [(view, view.pixel) for view in self.views if view.pixel is not None]
        if not work:
            return
        doc = pn.state.curdoc
        brute = BRUTE_POINTS if self.with_brute.value else 0
        self.diagram_button.disabled = self._diagram_running = True
        self.progress.value, self.progress.visible = 0, True
        lines = ", ".join(view.line_words(px) for view, px in work)
        _say(self.diagram_status, f"computing the diagram along {html.escape(lines)} ...")
        started = time.perf_counter()

        def report(text, fraction):   # worker thread: throttle, then hand over to the page
            now = time.perf_counter()
            if now - self._last_progress < 0.2:
                return
            self._last_progress = now
            doc.add_next_tick_callback(lambda: self._show_progress(text, fraction))

        def compute():
            out = []
            for k, (view, px) in enumerate(work):
                name = f"{view.name}: " if view.named else ""

                def step(text, fraction, k=k, name=name):
                    report(name + text, (k + fraction) / len(work))
                try:         # one store's failure is its own
                    out.append(orb.line_diagram(view.ds, px, brute=brute, progress=step))
                except Exception as exc:  # noqa: BLE001 - shown as that store's message
                    if not isinstance(exc, GeardynError):
                        log.error("the line diagram failed:\n%s", traceback.format_exc())
                    out.append(exc)
            return out

        def done(result):
            self.progress.visible = self._diagram_running = False
            self.diagram_button.disabled = self.pixel is None
            if isinstance(result, BaseException):
                result = [result] * len(work)
            said = []
            for (view, px), d in zip(work, result):
                name = f"{html.escape(view.name)}: " if view.named else ""
                if isinstance(d, BaseException):
                    said.append(f"<span style='color:#b00'>{name}no diagram: {html.escape(_message(d))}</span>")
                    continue
                view.diagram_pane.object = view.diagram_plot(d, px)
                said.append(f"{name}diagram along {html.escape(view.line_words(px))}: {len(d.branches)} "
                            f"branches, {len(d.bifurcations)} bifurcations")
            _say(self.diagram_status, "<br>".join(said) + f" ({time.perf_counter() - started:.1f} s)")

        _background(self._diagram_pool, doc, compute, done)

    def _show_progress(self, text, fraction):
        if self.progress.visible:
            self.progress.value = int(100 * fraction)
            _say(self.diagram_status, html.escape(text))

    def close(self, *_):
        """Stop the worker threads (the session has ended)."""
        self._orbit_pool.shutdown(wait=False, cancel_futures=True)
        self._diagram_pool.shutdown(wait=False, cancel_futures=True)

    # -- layout ---------------------------------------------------------------
    def view(self):
        if pn.state.curdoc is not None:
            pn.state.on_session_destroyed(self.close)
        controls = pn.Column(self.variable, self.sweep, pn.layout.Divider(),
                             self.diagram_button, self.with_brute, self.progress,
                             self.diagram_status, *[view.download for view in self.views],
                             width=CONTROLS_WIDTH)
        names = " and ".join(html.escape(v.name) for v in self.views)
        one = len(self.views) == 1       # one store: its diagram beside the map; several: a row below
        return pn.Column(
            pn.pane.HTML(f"<h2 style='margin:4px 0'>geardyn explore: {names}</h2>"),
            pn.Row(controls, self.map_pane, *([self.views[0].diagram_pane] if one else [])),
            *([] if one else [pn.Row(pn.Spacer(width=CONTROLS_WIDTH), *[v.diagram_pane for v in self.views])]),
            *[view.panel() for view in self.views])
