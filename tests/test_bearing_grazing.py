"""A grazing curve of a bearing clearance (gear6 with b1 = b2 > 0): named for the bearing, and on it
a fresh integration of the orbit touches the clearance (docs/curves.md, "grazing")."""

import pytest

from geardyn.batch.curves import compute_curves
from geardyn.kernel import layout as KL
from geardyn.models.params import GearParams
from geardyn.numerics.integrate import flow


def test_a_bearing_grazing_curve_is_a_grazing_of_that_bearing():
    p = GearParams(b1=0.02, b2=0.02)
    # one diagram along Omega at b = 0.1: its stable P2 grazes bearing 1 (max x1 = b1) near Omega 1.485
    cv = compute_curves(p, (1.475, 1.495), (0.095, 0.105), seeds=1, max_period=2, seed_values=([0.1], []))
    assert cv["type"].values.tolist() == ["grazing"]
    assert (cv["grazed"].values[0], cv["surface"].values[0], cv["test"].values[0]) == ("bearing 1", "+b1",
                                                                                      "x1max-b1")
    k = int(cv["npoints"].values[0])
    assert k >= 3 and int(cv["period"].values[0]) == 2
    for i in range(k):
        q = p.replace(omega=float(cv["omega"].values[0, i]), b=float(cv["b"].values[0, i]))
        fl = flow(q, cv["state"].values[0, i], 2, stats=True)
        assert fl.stats[KL.extremum_slot(0, "max")] == pytest.approx(q.b1, abs=1e-8)      # max x1 = b1
        assert abs(fl.strobe[-1] - fl.strobe[0]).max() < 1e-8                          # a period-2 orbit
    assert cv["b"].values[0, :k].min() < 0.0951 and cv["b"].values[0, :k].max() > 0.1049   # it crosses the box
