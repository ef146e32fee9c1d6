"""A branch found twice (from both of its PDs) is listed once."""

from types import SimpleNamespace

import numpy as np

from geardyn import GearParams
from geardyn.analyses.diagram import Branch, continue_orbits, same_branch


def _branch(lams, period, shift=0.0, roll=0):
    """A synthetic period-``period`` branch: section points a smooth function of the parameter."""
    pts = []
    for lam in lams:
        sec = np.array([[np.sin(lam + k) + shift, np.cos(2 * lam + k)] for k in range(period)])
        pts.append(SimpleNamespace(lam=float(lam), section=np.roll(sec, roll, axis=0)))
    return Branch(0, "omega", period, pts, None)


def test_same_branch_recognises_a_repeat_in_reverse_and_another_phase():
    a = _branch(np.linspace(1.0, 1.5, 60), 4)
    b = _branch(np.linspace(1.49, 1.01, 41), 4, roll=1)    # other direction, other first section point
    assert same_branch(a, b)


def test_same_branch_tells_other_orbits_and_periods_apart():
    a = _branch(np.linspace(1.0, 1.5, 60), 4)
    assert not same_branch(a, _branch(np.linspace(1.0, 1.5, 60), 4, shift=0.05))   # other orbits
    assert not same_branch(a, _branch(np.linspace(1.0, 1.5, 60), 2))               # other period
    assert not same_branch(a, _branch(np.linspace(1.6, 1.9, 30), 4))               # no common values


def test_p4_bubble_found_from_both_pds_is_listed_once():
    # b = 0.3: the P4 branch switched at the P2 branch's PD 1.3752 was lost near its other PD,
    # 1.5054, from which it was found again and listed a second time (with its SN and PDs)
    d = continue_orbits(GearParams(b=0.3), "omega", 1.0, 2.0, max_period=4)
    p4 = [b for b in d.branches if b.period == 4]
    assert len(p4) == 1
    assert p4[0].end.startswith("merges")
    assert [b.index for b in d.branches] == list(range(len(d.branches)))
    kinds = sorted((f.type, round(f.value, 6)) for f in d.bifurcations if f.period == 4)
    assert kinds == sorted(set(kinds))                  # each of its SN/PD points once
    assert all(f.branch == p4[0].index for f in d.bifurcations if f.period == 4)


def test_gear_diagram_prints_the_brute_force_changes_in_rpm():
    import tomllib
    from pathlib import Path

    from geardyn.analyses.diagram import Diagram, Sweep
    from geardyn.cli.diagram import _sweeps_rpm
    from geardyn.physical.gearfile import pair_from_mapping

    toml = Path(__file__).resolve().parents[1] / "examples" / "pair.toml"
    pair = pair_from_mapping(tomllib.loads(toml.read_text()), toml.parent)
    rpm = pair.scales().speed_rpm
    values = np.array([1.0, 1.2, 1.4])
    nan = np.full(3, np.nan)
    sweep = Sweep("omega", "up", values, np.full((3, 4), np.nan), np.array([1, 2, 2]), np.zeros(3, int),
                  nan, nan, nan, nan)
    d = Diagram(GearParams(), "omega", 1.0, 1.4, sweeps=[sweep])
    text = _sweeps_rpm(SimpleNamespace(gear_pair=pair), d)
    assert f"brute force up: period changes 1->2 at {rpm(1.1):.1f} rpm" in text
    assert _sweeps_rpm(SimpleNamespace(gear_pair=None), d) == ""        # without --gear: Omega only
