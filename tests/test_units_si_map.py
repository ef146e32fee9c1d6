"""The SI variables of a --gear map store against the SI equations integrated directly with scipy.

A one-line map of the example pair at b = 0.1 (3.5 um) over 2990, 3588 and
4186 rpm holds a no-impact, a double-sided and a single-sided period-1
orbit. From each point's stored section point, mapped to SI, the equations
of docs/physical.md section 1 are integrated in metres and newtons
(`test_units_si.SIModel`: scipy's DOP853, every contact change an event),
and the located extremes of the DTE and of the elastic mesh force, and the
DTE's mean and RMS, give mesh_force_max, kv, dte_pp and dte_rms
independently of geardyn's metrics.
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from test_units_si import SIModel

from geardyn.cli import main
from geardyn.physical.gearfile import read_pair
from geardyn.store.mapstore import load_map

PAIR = Path(__file__).parents[1] / "examples" / "pair.toml"


@pytest.fixture(scope="module")
def si_map(tmp_path_factory):
    store = tmp_path_factory.mktemp("si") / "si.zarr"
    assert main(["map", "--gear", str(PAIR), "--speed-rpm", "2990:4186:3", "--b", "0.1", "--out", str(store),
                 "--workers", "1", "--no-plot"]) == 0
    return load_map(store)


def test_store_variables_have_cf_units(si_map):
    ds = si_map
    assert ds["mesh_force_max"].attrs["units"] == "N" and ds["kv"].attrs["units"] == "1"
    assert ds["dte_pp"].attrs["units"] == "m" and ds["dte_rms"].attrs["units"] == "m"
    for name in ("speed_rpm", "backlash_um", "mesh_force_max", "kv", "dte_pp", "dte_rms"):
        assert ds[name].attrs["long_name"], name
    assert list(ds["impact"].values.ravel()) == [0, 2, 1]        # the three cases
    assert list(ds["period"].values.ravel()) == [1, 1, 1]


@pytest.mark.parametrize("k", [0, 1, 2])
def test_mesh_force_and_dte_against_the_si_equations(si_map, k):
    ds = si_map
    pair = read_pair(PAIR)
    pair = pair.replace(mesh=dataclasses.replace(pair.mesh, backlash=float(ds["backlash_um"][0]) * 1e-6))
    sc = pair.scales()
    L, wn = sc.length, sc.omega_n
    speed = float(ds["speed_rpm"][k])
    x = ds["state"].values[0, 0, k]
    model = SIModel(pair, speed)
    T = 2 * np.pi / model.wh
    y0 = np.array([x[0] * L, x[1] * L * wn, x[2] * L, x[3] * L * wn, x[4] * L, x[5] * L * wn, 0.0, 0.0])
    window = 2 * int(ds["period"].values[0, 0, k])     # whole periods of the orbit
    y_end, dte, force = model.run(y0, 0.0, window * T, (L, wn))
    # the stored point is on the periodic orbit: the SI state comes back to it
    np.testing.assert_allclose(y_end[:6:2] / L, x[::2], rtol=0, atol=1e-8)
    mean = y_end[7] / (window * T)
    rms_about_mean = np.sqrt(y_end[6] / (window * T) - mean ** 2)
    static = pair.torque / pair.pinion.base_radius
    point = {v: float(ds[v].values[0, 0, k]) for v in ("mesh_force_max", "kv", "dte_pp", "dte_rms")}
    assert point["mesh_force_max"] == pytest.approx(force.max(), rel=1e-8)
    assert point["kv"] == pytest.approx(force.max() / static, rel=1e-8)
    assert point["dte_pp"] == pytest.approx(dte.max() - dte.min(), rel=1e-8)
    assert point["dte_rms"] == pytest.approx(rms_about_mean, rel=1e-7)


def test_store_variables_do_not_depend_on_the_length_scale(tmp_path):
    """The same map with L = 35 um and with the automatic L: the same newtons and metres."""
    text = PAIR.read_text()
    (tmp_path / "auto.toml").write_text(text.replace('length = "35 um"', ""))
    stores = []
    for name, pair_file in (("a", PAIR), ("b", tmp_path / "auto.toml")):
        store = tmp_path / f"{name}.zarr"
        assert main(["map", "--gear", str(pair_file), "--speed-rpm", "3300:4200:2", "--backlash", "2um:8um:2",
                     "--out", str(store), "--workers", "1", "--no-plot"]) == 0
        stores.append(load_map(store))
    a, b = stores
    assert a.attrs["scales"] != b.attrs["scales"]
    for v in ("mesh_force_max", "kv", "dte_pp", "dte_rms"):
        np.testing.assert_allclose(b[v].values, a[v].values, rtol=1e-7, err_msg=v)
    np.testing.assert_allclose(b["speed_rpm"].values, a["speed_rpm"].values, rtol=1e-13)
    np.testing.assert_allclose(b["backlash_um"].values, a["backlash_um"].values, rtol=1e-13)


def test_summary_in_kilonewtons_and_rpm(si_map):
    from geardyn.physical.summary import summary_text
    text = summary_text(si_map, "si.zarr")
    pair = read_pair(PAIR)
    static = pair.torque / pair.pinion.base_radius
    force = si_map["mesh_force_max"].values.ravel()
    assert f"static mesh force {static / 1e3:.4g} kN" in text
    assert f"peak dynamic mesh force {force.max() / 1e3:.4g} kN" in text
    # Omega = 1 named for what it is (one format: no 2,990), and the pair's mesh mode on its bearings
    assert f"Omega = 1 at {pair.scales().speed_rpm(1.0):.5g} rpm: sqrt(k_m / m_e)" in text
    assert "mesh mode with rigid bearings" in text and "resonance (Omega = 1)" not in text
    assert "the pair's mesh mode on its bearings: 3711.7 Hz" in text
    # each worst DLC is given in kN too: DLC x F_m
    dlc = si_map["dlc"].values.ravel()
    for k in range(3):
        assert f"worst DLC {dlc[k]:.3g} = {dlc[k] * static / 1e3:.3g} kN" in text


@pytest.mark.parametrize("name, unit", [("mesh_force_max", "(kN)"), ("dte_pp", "(µm)"), ("rms", "(µm)"),
                                        ("dlc", "K_v")])
def test_figures_of_a_gear_store_have_physical_axes_and_colour_bars(si_map, name, unit):
    import matplotlib.pyplot as plt

    from geardyn.plots.maps import draw_physical_map
    fig = draw_physical_map(si_map.sel(sweep="up"), name)
    ax, cbar = fig.axes
    assert ax.get_xlabel() == "pinion speed (rpm)" and ax.get_ylabel() == "half backlash (µm)"
    assert unit in cbar.get_ylabel()
    # the colour bar spans the SI values (kN, um) of the store
    factor = {"mesh_force_max": 1e-3, "dte_pp": 1e6, "rms": 1e6, "dlc": 1.0}[name]
    var = {"rms": "dte_rms", "dlc": "kv"}.get(name, name)
    lo, hi = cbar.get_ylim()
    values = si_map[var].values.ravel() * factor
    assert lo == pytest.approx(values.min(), rel=1e-9) and hi == pytest.approx(values.max(), rel=1e-9)
    plt.close(fig)


def test_diagram_of_a_gear_pair_is_drawn_in_rpm_um_and_kn():
    import argparse

    import matplotlib.pyplot as plt

    from geardyn.analyses.diagram import continue_orbits
    from geardyn.cli.physical import diagram_units
    from geardyn.plots.diagram import draw_diagram
    pair = read_pair(PAIR)
    sc = pair.scales()
    params = pair.params(2500.0)
    d = continue_orbits(params, "omega", sc.omega(2500.0), sc.omega(2900.0))
    units = diagram_units(argparse.Namespace(gear_pair=pair), d)
    fig = draw_diagram(d, units)
    top, bottom = fig.axes[0], fig.axes[4]
    assert bottom.get_xlabel() == "pinion speed (rpm)" and bottom.get_ylabel() == "peak mesh force (kN)"
    assert "µm" in top.get_ylabel() and "half backlash 10 µm" in top.get_title()
    assert bottom.get_xlim() == pytest.approx((2500.0, 2900.0), rel=1e-12)
    # the first branch as drawn: rpm, um of DTE, kN
    br = d.branches[0]
    x, y = top.lines[0].get_data()
    n = len(x)
    np.testing.assert_allclose(x, [sc.speed_rpm(w) for w in br.column("values")[:n]], rtol=1e-12)
    np.testing.assert_allclose(np.ravel(y), br.column("section_contact")[:n, 0] * sc.length * 1e6, rtol=1e-12)
    static = pair.torque / pair.pinion.base_radius
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), br.column("dlc")[:n] * static / 1e3, rtol=1e-12)
    plt.close(fig)
