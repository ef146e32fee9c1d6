"""geardyn point --all, geardyn basins and census maps from the command line."""

import json

import pytest

from geardyn.cli import main


def test_point_all_json_lists_every_attractor_with_its_basin_fraction(capsys):
    assert main(["point", "--all", "--samples", "4", "--b", "0.1", "--omega", "1.0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["label"] == "0/1" and out["samples"] == 4 and out["failed"] == 0
    (att,) = out["attractors"]
    assert att["label"] == "0/1" and att["basin_fraction"] == 1.0 and att["hits"] == 4
    assert att["state"] == out["state"] and len(att["section_points"]) == 1


@pytest.mark.parametrize("argv, fragment", [
    (["--all", "--samples", "0"], "--samples must be >= 1, got 0"),
    (["--all", "--period", "2"], "--all finds every attractor"),
])
def test_point_all_mistakes_are_one_line(capsys, argv, fragment):
    assert main(["point", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and fragment in err and err.count("\n") == 1
