"""margin's no-boundary words: going down in backlash the search ends at 0, "down to 0 um", in
physical units with --gear (the JSON said "no boundary up to b = 0")."""

from geardyn.analyses.attractor import find_attractor
from geardyn.analyses.margins import Boundary, nearest_boundary
from geardyn.models.params import GearParams
from geardyn.physical.gearfile import read_pair_tables
from geardyn.physical.verdict import _boundary_record


def test_physical_record_says_down_to_0_um():
    pair, _ = read_pair_tables("examples/pair.toml")
    sc = pair.scales()
    bd = Boundary(parameter="b", direction=-1, start=0.2857, limit=0.0, kind="", bifurcation=None, beyond=None,
                  message="no boundary down to b = 0 (step size below ds_min = 1e-05 at b = 2.7283e-06)",
                  reason="step size below ds_min = 1e-05 at b = 2.7283e-06")
    rec = _boundary_record("backlash down", bd, 3000.0, 0.2857, sc, pair.static_force)
    assert rec["message"] == "none found down to 0 um"
    assert rec["reason"] == "no boundary down to 0 um (step size below ds_min = 1e-05 at 9.55e-05 um)"
    up = Boundary(parameter="omega", direction=1, start=1.0, limit=1.2, kind="", bifurcation=None, beyond=None,
                  message="", reason="left the range at omega = 1.21")
    rec = _boundary_record("speed up", up, 2990.18, 0.2857, sc, pair.static_force)
    assert rec["reason"] == f"no boundary up to {sc.speed_rpm(1.2):,.0f} rpm (left the range at 3,618.1 rpm)"


def test_nearest_boundary_down_says_down_to():
    p = GearParams(b=0.3, omega=0.6)
    bd = nearest_boundary(p, find_attractor(p), "b", -1, 0.25)
    assert bd.bifurcation is None
    assert bd.message.startswith("no boundary down to b = 0.25 (") and bd.reason
