"""``geardyn curves --gear`` and ``curves --train`` draw the curves in the drawing's units: the speed
in rpm (when typed in rpm) and a clearance in µm, each the parameter times the pair's (or train's) scale."""

import argparse
from pathlib import Path

import numpy as np
import pytest

import geardyn.plots.style as style
from geardyn.cli.main import main
from geardyn.physical.gearfile import read_pair
from geardyn.store.curves import load_curves

EXAMPLES = Path(__file__).parents[1] / "examples"


def test_the_curves_of_a_pair_are_drawn_in_rpm_and_um(tmp_path, monkeypatch):
    drawn = []
    save = style.save
    monkeypatch.setattr(style, "save", lambda fig, path: (drawn.append(fig.axes[0]), save(fig, path))[1])
    argv = ["curves", "--gear", str(EXAMPLES / "pair.toml"), "--speed-rpm", "4000:5000", "--b", "0.2:0.35",
            "--max-period", "1", "--seeds", "1", "--workers", "1", "--plot", str(tmp_path / "c.png"),
            "--out", str(tmp_path / "c.nc")]
    assert main(argv) == 0
    s = read_pair(EXAMPLES / "pair.toml").scales()
    rpm, um = s.omega_n / s.mesh_frequency_per_rpm, s.length * 1e6
    ax, cv = drawn[0], load_curves(tmp_path / "c.nc")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("pinion speed (rpm)", "half backlash (µm)")
    assert ax.get_xlim() == pytest.approx((4000.0, 5000.0), rel=1e-12)
    assert ax.get_ylim() == pytest.approx((0.2 * um, 0.35 * um), rel=1e-12)
    assert cv.sizes["curve"] >= 1
    k = int(cv["npoints"].values[0])
    x, y = ax.lines[0].get_data()
    np.testing.assert_allclose(x, cv["omega"].values[0, :k] * rpm, rtol=1e-12)   # each point's Omega in rpm
    np.testing.assert_allclose(y, cv["b"].values[0, :k] * um, rtol=1e-12)
    assert s.speed_rpm(float(cv["omega"].values[0, 0])) == pytest.approx(x[0], rel=1e-12)


def test_a_trains_curves_axes_are_its_input_speed_and_a_clearance_in_um():
    from geardyn.cli.train import _train_axes
    from geardyn.models import train as T
    from geardyn.physical.trainfile import Train

    path = EXAMPLES / "two_stage.toml"
    p = T.load(Train.from_toml(path), str(path)).params_class()
    a = p.assembly
    (fx, xl), (fy, yl) = _train_axes(argparse.Namespace(omega=None), p, "b_stage2")
    assert fx * p.omega == pytest.approx(a.speed_rpm(p.omega), rel=1e-12) and xl == f"{a.train.input} speed (rpm)"
    assert (fy, yl) == (a.length * 1e6, "half backlash of stage2 (µm)")
    assert _train_axes(argparse.Namespace(omega="1:2"), p, "fm") == ((1.0, style.AXIS_WORDS["omega"]), (1.0, "fm"))
