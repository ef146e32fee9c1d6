"""Figures: what a reader needs at a glance, checked on the figure objects.

Each test names the defect it guards against (issue 7, items 16 to 19).
"""

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr
from conftest import VALIDATION_STATE
from matplotlib.collections import QuadMesh
from matplotlib.colors import same_color, to_rgb

from geardyn.plots import diagram as plot_diagram
from geardyn.plots import maps as plot_maps
from geardyn.plots import point as plot_point
from geardyn.analyses.attractor import CHAOTIC, Attractor, periodic_attractor
from geardyn.analyses.diagram import brute_force, continue_orbits
from geardyn.numerics.integrate import flow
from geardyn.numerics.metrics import orbit_metrics
from geardyn.models.params import GearParams
from geardyn.numerics.shooting import shoot

# every kind of label a map produces, long periods included
LABELS = ["0/1", "1/1", "1/2", "1/4", "1/8", "1/CH", "1/QP", "2/1", "2/2", "2/4", "2/8", "2/10",
          "2/16", "2/30", "2/QP", "2/CH", "2/?", "?/?"]


def _map_part(var_values=None, labels=None):
    """A small (b, omega) Dataset shaped like one sweep of a map store."""
    om, bb = np.linspace(1.0, 2.0, 9), np.linspace(0.0, 0.5, 6)
    shape = (len(bb), len(om))
    lab = np.resize(np.array(labels or LABELS, dtype="<U16"), shape)
    data = {"label": (("b", "omega"), lab)}
    for k, v in (var_values or {}).items():
        data[k] = (("b", "omega"), np.resize(np.asarray(v, dtype=float), shape))
    return xr.Dataset(data, coords={"b": bb, "omega": om})


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _legends_clear_of_axes(fig):
    """No legend inside an axes, and every figure legend clear of every data axes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    data_axes = [ax for ax in fig.axes if ax.axison and ax.get_label() != "<colorbar>"]
    assert all(ax.get_legend() is None for ax in fig.axes)
    assert fig.legends
    for leg in fig.legends:
        box = leg.get_window_extent(renderer)
        for ax in data_axes:
            assert not _overlaps(box, ax.get_window_extent(renderer)), (leg, ax.get_title())


def _all_text(fig):
    return [t.get_text() for t in fig.findobj(matplotlib.text.Text)]


# --------------------------------------------------------------------------- I/P map (item 16)

def test_ip_long_periods_are_one_entry_per_impact_state():
    classes = plot_maps.ip_classes(LABELS)
    texts = [c["text"] for c in classes]
    long2 = [c for c in classes if c["key"] == ("2", "≥8")]
    assert len(long2) == 1 and sorted(long2[0]["labels"]) == ["2/10", "2/16", "2/30", "2/8"]
    assert "≥8" in long2[0]["text"] and "P8" in long2[0]["text"] and "P30" in long2[0]["text"]
    assert not any(t.startswith(("2/10", "2/16", "2/30")) for t in texts)
    assert [c["key"] for c in classes if c["key"][0] == "1"] == [
        ("1", "1"), ("1", "2"), ("1", "4"), ("1", "≥8"), ("1", "QP"), ("1", "CH")]
    assert len(classes) == 15


def test_ip_one_hue_family_per_impact_state_lightness_by_period():
    classes = [c for c in plot_maps.ip_classes(LABELS) if c["hatch"] is None and c["key"][0] != "?"
               and c["key"][1] != "?"]
    for c in classes:
        r, g, b = to_rgb(c["face"])
        imp = c["key"][0]
        assert {"0": b > max(r, g), "1": g > max(r, b), "2": r > g > b}[imp], c["text"]
    for imp in "012":   # longer period, darker shade
        lum = [sum(to_rgb(c["face"])) for c in classes if c["key"][0] == imp]
        assert lum == sorted(lum, reverse=True) and len(set(lum)) == len(lum)


def test_ip_non_periodic_hatched_unresolved_grey_all_distinct():
    classes = plot_maps.ip_classes(LABELS)
    by = {c["key"]: c for c in classes}
    for key in (("1", "QP"), ("2", "QP"), ("1", "CH"), ("2", "CH")):
        assert by[key]["hatch"]
    # 1/CH and 2/CH differ in their hatch colour, the impact state's hue
    assert not same_color(by[("1", "CH")]["hatch_colour"], by[("2", "CH")]["hatch_colour"])
    grey = to_rgb(by[("2", "?")]["face"])
    assert grey[0] == grey[1] == grey[2] and 0.4 < grey[0] < 0.8 and "unresolved" in by[("2", "?")]["text"]
    looks = {(to_rgb(c["face"]), c["hatch"], c["hatch_colour"]) for c in classes}
    assert len(looks) == len(classes)
    faces = [to_rgb(c["face"]) for c in classes if c["hatch"] is None]
    assert min(np.abs(np.subtract(a, b)).sum() for i, a in enumerate(faces) for b in faces[i + 1:]) > 0.08


def test_ip_map_legend_title_says_what_impact_means_and_titles_are_clean():
    fig = plot_maps.draw_ip_map(_map_part(), ", $\\Omega$ swept up")
    try:
        _legends_clear_of_axes(fig)
        leg = fig.legends[0]
        title = leg.get_title().get_text()
        assert "0: the teeth never separate" in title and "no back-side contact" in title
        assert "2: back-side contact" in title
        texts = [t.get_text() for t in leg.get_texts()]
        assert "2/QP" in texts and "2/CH" in texts and "2/? unresolved" in texts
        assert len([t for t in texts if t.startswith("2/≥8")]) == 1
        ax_title = fig.axes[0].get_title()
        assert "((" not in ax_title and ") (" not in ax_title and "$\\Omega$" in ax_title
        assert not any("Omega" in t.replace("\\Omega", "") for t in _all_text(fig))
        # hatches drawn over the chaotic, quasi-periodic and failed cells
        hatched = [p for p in fig.axes[0].patches if p.get_hatch()]
        assert {p.get_hatch() for p in hatched} == {"....", "////", "xxxx"} and len(hatched) == 5
    finally:
        plt.close(fig)


def test_ip_failed_and_pending_points_are_marked_apart_from_the_rest():
    classes = plot_maps.ip_classes(["1/2", "", "?/?", "0/1"])
    assert [c["text"] for c in classes] == ["0/1", "1/2", "?/? failed", "not computed"]
    failed, pending = classes[2], classes[3]
    assert failed["hatch"] and not pending["hatch"] and failed["labels"] == ["?/?"]
    _, texts, ncol, height = plot_maps._legend_columns(classes)
    assert ncol == 3 and texts[2 * height:2 * height + 3] == ["other", "?/? failed", "not computed"]
    fig = plot_maps.draw_ip_map(_map_part(labels=[""]))   # a map with nothing computed yet
    try:
        assert [t.get_text() for t in fig.legends[0].get_texts()] == ["other", "not computed"]
    finally:
        plt.close(fig)


def test_cells_path_covers_exactly_the_marked_cells():
    mask = np.array([[0, 1, 1, 0, 1], [1, 1, 1, 1, 1]], dtype=bool)
    xe, ye = np.arange(6.0), np.arange(3.0)
    path = plot_maps._cells_path(mask, xe, ye)
    centres = [(i + 0.5, j + 0.5) for j in range(2) for i in range(5)]
    polygons = [matplotlib.path.Path(poly) for poly in path.to_polygons()]
    inside = [any(poly.contains_point(c) for poly in polygons) for c in centres]
    assert inside == mask.ravel().tolist()
    assert len(path.to_polygons()) == 3   # runs merged: (1-2), (4), (0-4)


# --------------------------------------------------------------------------- DC maps (item 17)

def test_zero_dc2_masked_as_its_own_neutral_colour():
    values = [0.0, 1e-4, 0.02, 0.3, 0.0, 0.1]
    part = _map_part({"dc2": values})
    fig = plot_maps.draw_field_map(part, "dc2")
    try:
        meshes = [c for c in fig.axes[0].collections if isinstance(c, QuadMesh)]
        zero_layer, data = meshes
        v = part["dc2"].values
        arr = data.get_array()
        assert np.array_equal(np.ma.getmaskarray(arr).reshape(v.shape), v == 0.0)  # zero not colour-mapped
        assert not np.ma.getmaskarray(arr).reshape(v.shape)[v > 0].any()           # 1e-4 is
        zero_rgba = zero_layer.to_rgba(zero_layer.get_array())
        assert np.ma.count(zero_layer.get_array()) == (v == 0).sum()
        assert same_color(zero_rgba[~np.ma.getmaskarray(zero_layer.get_array())][0], plot_maps.ZERO_COLOUR)
        cmap = data.get_cmap()
        assert cmap.name == "magma" and not same_color(cmap(0.0), plot_maps.ZERO_COLOUR)
        assert data.norm.vmin == 0.0
        colourbar_ax = next(ax for ax in fig.axes if ax is not fig.axes[0])
        assert "DC2" in colourbar_ax.get_ylabel() and "x_5 < -b" in colourbar_ax.get_ylabel()
        assert any("DC2 = 0: no back-side contact" in t for t in _all_text(fig))
        _legends_clear_of_axes(fig)
    finally:
        plt.close(fig)


def test_all_zero_dc2_map_is_neutral_with_a_scale_from_zero():
    # a zoom into a single-sided region: no back-side contact anywhere
    fig = plot_maps.draw_field_map(_map_part({"dc2": [0.0]}), "dc2")
    try:
        zero_layer, data = [c for c in fig.axes[0].collections if isinstance(c, QuadMesh)]
        assert np.ma.getmaskarray(data.get_array()).all() and np.ma.count(zero_layer.get_array()) == 54
        assert (data.norm.vmin, data.norm.vmax) == (0.0, 1.0)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("var", list(plot_maps.FIELDS))
def test_field_maps_perceptually_uniform_and_labelled(var):
    fig = plot_maps.draw_field_map(_map_part({var: [0.0, 0.2, 0.5, 1.0]}), var)
    try:
        mesh = [c for c in fig.axes[0].collections if isinstance(c, QuadMesh)][-1]
        assert mesh.get_cmap().name in ("viridis", "magma", "inferno", "cividis", "plasma")
        label = fig.axes[-1].get_ylabel()
        assert label == plot_maps.FIELDS[var][0] and (var.upper() in label or "RMS" in label)
    finally:
        plt.close(fig)


def test_map_figures_write_every_file(tmp_path):
    part = _map_part({k: [0.0, 0.1, 0.4] for k in plot_maps.FIELDS})
    ds = part.expand_dims(sweep=["up"])
    names = sorted(p.name for p in plot_maps.map_figures(ds, tmp_path))
    assert names == ["dc1.png", "dc2.png", "dlc.png", "ip.png", "rms.png"]
    assert all((tmp_path / n).stat().st_size > 10_000 for n in names)


# --------------------------------------------------------------------------- point figure (item 18)

@pytest.fixture(scope="module")
def validation_orbit():
    p = GearParams(b=0.1, omega=1.5275)
    return p, periodic_attractor(p, shoot(p, VALIDATION_STATE, 1))


@pytest.fixture(scope="module")
def chaotic_motion():
    """A non-periodic Attractor as find_attractor returns it at b = 0.2, Omega = 1.4 (2/CH); built
    from a short run, since only the figure's layout is under test here."""
    p = GearParams(b=0.2, omega=1.4)
    x = flow(p, VALIDATION_STATE, 200).raise_on_failure().end
    strobe = flow(p, x, 300).raise_on_failure().strobe
    return p, Attractor(CHAOTIC, CHAOTIC, x, orbit_metrics(p, x, 300), strobe, lyapunov=0.0207,
                        lyapunov_stderr=0.001, message="test")


def test_point_title_names_the_period_and_legend_is_outside(validation_orbit):
    p, att = validation_orbit
    fig = plot_point.draw_point(p, att)
    try:
        title = fig._suptitle.get_text()
        assert "period 1" in title and "periodic" not in title and "$\\Omega$ = 1.5275" in title
        assert "-1.0015" in _all_text(fig)           # the PD multiplier, written next to it
        _legends_clear_of_axes(fig)
    finally:
        plt.close(fig)


def test_point_non_periodic_text_clear_of_axes(chaotic_motion):
    p, att = chaotic_motion
    fig = plot_point.draw_point(p, att)
    try:
        _legends_clear_of_axes(fig)
        assert "chaotic (CH)" in fig._suptitle.get_text()
        panel = fig.axes[3]
        assert not panel.axison and not panel.lines        # no circle or axis lines to run into
        renderer = fig.canvas.get_renderer()
        (text,) = panel.texts
        assert "no Floquet multipliers" in text.get_text() and "0.0207" in text.get_text()
        box, cell = text.get_window_extent(renderer), panel.get_window_extent(renderer)
        assert cell.x0 <= box.x0 and box.x1 <= cell.x1 and cell.y0 <= box.y0 and box.y1 <= cell.y1
    finally:
        plt.close(fig)


# --------------------------------------------------------------------------- diagram (item 19)

@pytest.fixture(scope="module")
def small_diagram():
    p = GearParams(b=0.1)
    d = continue_orbits(p, "omega", 1.49, 1.56, max_period=2)
    for values in (np.linspace(1.49, 1.56, 8), np.linspace(1.56, 1.49, 8)):
        d.sweeps.append(brute_force(p, "omega", values))
    return d


def test_diagram_legend_words_and_colours():
    handles = plot_diagram.diagram_legend_handles({1, 2, 4, 8}, {"PD", "SN", "NS", "grazing"}, {"up", "down"})
    labels = [h.get_label() for h in handles]
    assert "grazing" in labels and "G" not in labels
    assert any("bifurcation values" in lab for lab in labels)          # the faint vertical lines
    assert sum("brute-force" in lab for lab in labels) == 2
    pd_colour = plot_diagram.BIFURCATION_STYLE["PD"][1]
    ns_colour = plot_diagram.BIFURCATION_STYLE["NS"][1]
    for n in (1, 2, 4, 8, 16, 32):
        assert not same_color(plot_diagram.period_colour(n), pd_colour)
        assert not same_color(plot_diagram.period_colour(n), ns_colour)


def test_diagram_brute_force_on_top_plain_mu_ticks_legend_outside(small_diagram):
    fig = plot_diagram.draw_diagram(small_diagram)
    try:
        _legends_clear_of_axes(fig)
        top = fig.axes[0]
        branch_z = [ln.get_zorder() for ln in top.lines if ln.get_linestyle() in ("-", "--")]
        brute_z = [ln.get_zorder() for ln in top.lines if ln.get_gid() == "brute-force"]
        assert branch_z and len(brute_z) == 2 and min(brute_z) > max(branch_z)
        mu_ax = fig.axes[1]
        labels = [t.get_text() for t in mu_ax.get_yticklabels() if t.get_text()]
        values = [float(t) for t in labels]                     # plain numbers, no 10^x
        assert any(v > 1 for v in values) and 1.0 in values
        lo, hi = mu_ax.get_ylim()
        assert all(lo <= v <= hi for v in values)
        assert top.get_title() == "bifurcation diagram along $\\Omega$, $b$ = 0.1"
        assert any(ln.get_linestyle() == ":" for ln in fig.axes[2].lines)   # bifurcation values
    finally:
        plt.close(fig)


@pytest.mark.parametrize("model, name, rate", [("gear6", "x_5", "x_6"), ("sdof", "x", "v")])
def test_point_and_diagram_name_the_models_contact_coordinate(model, name, rate):
    """The axes say the model's contact coordinate (x5 of gear6, x of sdof), not always x5."""
    from geardyn.analyses.attractor import find_attractor
    from geardyn.models import get

    p = get(model).params_class(b=0.1, omega=0.95 if model == "sdof" else 1.5275)
    fig = plot_point.draw_point(p, find_attractor(p))
    labels = [ax.get_xlabel() + " " + ax.get_ylabel() for ax in fig.axes]
    legend = " ".join(t.get_text() for t in fig.legends[0].get_texts())
    plt.close(fig)
    assert f"${name}$ (dynamic transmission error)" in labels[0]
    assert f"${rate} = {name}'$" in labels[1] and f"|{name}| < b" in legend
    d = continue_orbits(p.replace(omega=1.2), "omega", 1.2, 1.25, max_period=1)
    fig = plot_diagram.draw_diagram(d)
    assert fig.axes[0].get_ylabel().startswith(f"${name}$ at")
    plt.close(fig)
    other = "x_5" if model == "sdof" else "$x$"
    assert other not in " ".join(labels) + legend
    part = _map_part({"dc1": [0.0, 0.5]}).assign_attrs(model=model)
    fig = plot_maps.draw_field_map(part, "dc1")
    assert fig.axes[-1].get_ylabel() == f"DC1: fraction of time with $|{name}| < b$"
    plt.close(fig)


# --------------------------------------------------------------------------- issue 16, items 13 and 14

def _faces(fig):
    """{legend text: face colour} of an I/P map figure's legend."""
    leg = fig.legends[0]
    return {t.get_text(): h.get_facecolor() for t, h in zip(leg.get_texts(), leg.legend_handles)
            if t.get_text()}


def test_a_label_has_the_same_colour_in_every_map():
    """1/2 is not mid-green in one map and dark green in another: the colour is the label's."""
    from geardyn.plots import palette

    few = plot_maps.draw_ip_map(_map_part(labels=["1/1", "1/2", "2/2", "0/1"]))
    many = plot_maps.draw_ip_map(_map_part(labels=["1/2", "1/4", "1/8", "2/1", "2/2", "2/4", "2/QP"]))
    try:
        a, b = _faces(few), _faces(many)
        for text in ("1/2", "2/2"):
            assert same_color(a[text], b[text]) and same_color(a[text], palette.label_colour(text))
        # and the cells drawn have the colour of their class in both
        for fig in (few, many):
            mesh = [c for c in fig.axes[0].collections if isinstance(c, QuadMesh)][0]
            lab = _map_part(labels=["1/1", "1/2", "2/2", "0/1"] if fig is few else
                            ["1/2", "1/4", "1/8", "2/1", "2/2", "2/4", "2/QP"])["label"].values
            rgba = mesh.to_rgba(mesh.get_array().reshape(lab.shape))
            for (j, i), text in np.ndenumerate(lab):
                assert same_color(rgba[j, i], palette.label_colour(text)), text
    finally:
        plt.close(few)
        plt.close(many)


def test_qp_takes_its_impact_hue_and_unresolved_grey_is_visible():
    from geardyn.plots import palette

    for imp, channel in (("0", 2), ("1", 1), ("2", 0)):
        rgb = to_rgb(palette.label_colour(f"{imp}/QP"))
        assert int(np.argmax(rgb)) == channel, imp          # the hue of its impact state
        assert same_color(palette.label_look(f"{imp}/QP").hatch_colour, palette.IMPACT_COLOURS[imp])
    grey = to_rgb(palette.label_colour("2/?"))
    assert grey[0] == grey[1] == grey[2]
    for other in ("", "?/?", "0/1", "1/1", "2/1", "1/QP", "2/QP", "2/CH"):   # white, pale, dark
        assert np.abs(np.subtract(grey, to_rgb(palette.label_colour(other)))).max() > 0.2, other
    assert not same_color(palette.UNRESOLVED_COLOUR, "#e8e8e8")          # the page's NaN colour
    # the shades do not depend on what else is there: a fixed table
    assert palette.label_colour("1/16") == palette.label_colour("1/8") == palette.SHADES["1"]["≥8"]


def test_map_axes_end_at_the_grid_range():
    part = _map_part({"dc1": [0.0, 0.5]})
    for fig in (plot_maps.draw_ip_map(part), plot_maps.draw_field_map(part, "dc1")):
        ax = fig.axes[0]
        assert ax.get_xlim() == (1.0, 2.0) and ax.get_ylim() == (0.0, 0.5)
        plt.close(fig)


def test_census_colour_bars_are_labelled_and_start_at_one_attractor():
    from geardyn.plots.census import draw_census_map
    part = _map_part({"n_attractors": [1, 2, 3, 1], "worst_impact": [0, 1, 2], "worst_dlc": [1.1, 2.5]})
    for name, word in (("n_attractors", "attractors"), ("worst_impact", "impact"), ("worst_dlc", "DLC")):
        fig = draw_census_map(part, name, "")
        try:
            bar = fig.axes[-1]
            assert word in bar.get_ylabel(), name
            ticks = [t.get_text() for t in bar.get_yticklabels()]
            if name == "n_attractors":
                assert ticks == ["1", "2", "3"]
            if name == "worst_impact":
                assert ticks == ["0: no impact", "1: single-sided", "2: double-sided"]
            assert fig.axes[0].get_xlim() == (1.0, 2.0)
        finally:
            plt.close(fig)


def test_a_periodic_point_figure_spends_no_panel_on_its_section_points(validation_orbit, chaotic_motion):
    p, att = validation_orbit
    fig = plot_point.draw_point(p, att)
    titles = [ax.get_title() for ax in fig.axes]
    plt.close(fig)
    assert len(fig.axes) == 3 and not any("Poincare" in t for t in titles)
    assert "1 section point" in titles[1]
    p, att = chaotic_motion
    fig = plot_point.draw_point(p, att)
    plt.close(fig)
    assert len(fig.axes) == 4 and any("Poincare" in ax.get_title() for ax in fig.axes)


def test_diagram_axis_words_and_log_scale(small_diagram):
    """The x label is a word with its symbol; the max |mu| panel says it is on a log scale (the
    --gear diagram in rpm and µm: tests/test_units_si_map.py)."""
    fig = plot_diagram.draw_diagram(small_diagram)
    try:
        assert fig.axes[-1].get_xlabel() == "mesh frequency ratio $\\Omega$"
        assert "log scale" in fig.axes[1].get_ylabel()
    finally:
        plt.close(fig)


def test_physical_axes_say_micrometres():
    from geardyn.plots.style import AXIS_WORDS
    assert AXIS_WORDS["backlash_um"] == "half backlash (µm)"
    assert not any("(um)" in w for w in AXIS_WORDS.values())


def test_the_curves_legend_is_off_the_data():
    from geardyn.plots.curves import draw_curves
    cv = xr.Dataset({"omega": (("curve", "point"), [[1.2, 1.5, 1.8]]),
                     "b": (("curve", "point"), [[0.1, 0.2, 0.3]]),
                     "type": (("curve",), ["PD"]), "surface": (("curve",), [""])},
                    attrs={"parameters": '["omega", "b"]', "model": "gear6"})
    for layout in ("constrained", None):
        fig, ax = plt.subplots(layout=layout)
        ax.set(xlim=(1, 2), ylim=(0, 0.5))
        draw_curves(ax, cv)
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        legends = list({id(a): a for a in fig.legends + ax.get_children()
                        if isinstance(a, matplotlib.legend.Legend)}.values())
        assert len(legends) == 1
        assert not _overlaps(legends[0].get_window_extent(r), ax.get_window_extent(r)), layout
        plt.close(fig)


def test_the_basins_title_names_the_point_and_the_legend_sits_under_it():
    from geardyn.plots.census import draw_basins
    n, u, v = 2, np.linspace(-0.5, 1.5, 4), np.linspace(-1.5, 1.5, 3)
    ds = xr.Dataset({"basin": (("x6", "x5"), [[0, 1, 1, 0], [0, 0, 1, -1], [1, 1, 0, 0]]),
                     "att_section": (("attractor", "k", "component"), np.zeros((n, 2, 6))),
                     "att_period": (("attractor",), [1, 2]), "att_label": (("attractor",), ["0/1", "2/2"]),
                     "att_fraction": (("attractor",), [0.5, 0.4])},
                    coords={"x5": u, "x6": v, "component": [f"x{k}" for k in range(1, 7)]},
                    attrs={"params": '{"b": 0.1, "omega": 1.4}'})
    fig = draw_basins(ds)
    try:
        ax = fig.axes[0]
        assert ax.get_title() == "basins of attraction at b = 0.1, $\\Omega$ = 1.4"
        assert ax.get_xlim() == (-0.5, 1.5) and ax.get_legend() is None
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        box, axbox = fig.legends[0].get_window_extent(r), ax.get_window_extent(r)
        assert box.y1 < axbox.y0 and box.x0 >= axbox.x0 - 80     # below the slice, not beside it
        # each basin in its attractor's colour of the I/P maps (0/1 light blue, 2/2 orange)
        from geardyn.plots.palette import SHADES
        mesh = next(c for c in ax.get_children() if isinstance(c, QuadMesh))
        assert [same_color(mesh.cmap(i), SHADES[imp][per]) for i, (imp, per) in
                enumerate([("0", "1"), ("2", "2")])] == [True, True]
    finally:
        plt.close(fig)


def test_attractors_sharing_a_label_get_shades_of_its_impact_hue():
    """Basin colours: the label's map colour, then unused shades of the same impact state's hue."""
    from geardyn.plots.palette import SHADES, attractor_faces, label_colour
    faces = attractor_faces(["1/2", "2/2", "1/2", "1/2"])
    assert faces[:2] == [label_colour("1/2"), label_colour("2/2")]
    assert len(set(faces)) == 4 and all(f in SHADES["1"].values() for f in (faces[0], *faces[2:]))


def test_the_palette_reads_without_matplotlib():
    """The page reads the same palette as the figures, without loading matplotlib."""
    import subprocess
    import sys
    code = ("import sys, geardyn.plots.palette as p; p.label_colour('1/2'); "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_curves_figure_has_the_size_of_the_map_figures(tmp_path):
    """geardyn curves --plot (either model) at the DPI and size of a map figure, legend beside."""
    from PIL import Image

    from geardyn.plots.curves import curves_figure
    sizes = []
    for model in ("gear6", "sdof"):
        cv = xr.Dataset({"omega": (("curve", "point"), [[1.2, 1.5, 1.8]]),
                         "b": (("curve", "point"), [[0.1, 0.2, 0.3]]),
                         "type": (("curve",), ["grazing"]), "surface": (("curve",), ["-b"])},
                        attrs={"parameters": '["omega", "b"]', "model": model, "box": "[[1, 2], [0, 0.5]]"})
        sizes.append(Image.open(curves_figure(cv, tmp_path / f"{model}.png")).size)
    part = _map_part({"dc1": [0.0, 0.5]})
    plot_maps.save(plot_maps.draw_field_map(part, "dc1"), tmp_path / "dc1.png")
    ref = Image.open(tmp_path / "dc1.png").size
    for w, h in sizes:
        assert abs(h - ref[1]) / ref[1] < 0.1 and abs(w - ref[0]) / ref[0] < 0.15, (w, h, ref)
