"""kv names sqrt(k_m/m_e) what it is, the mesh mode with rigid bearings (Omega = 1, ISO n_E1's
assumption), and shows the pair's mesh mode on its bearings (3712 Hz for the example pair, not
2990 Hz); the old key `resonance_rpm` is gone, so a script reading it fails loudly."""

import json

import pytest

from geardyn.cli.kv import kv_table
from geardyn.cli.main import main
from geardyn.physical.verdict import verdict_sentences

PAIR = "examples/pair.toml"


def test_kv_record_has_the_mesh_mode_on_its_bearings(capsys):
    assert main(["kv", "--gear", PAIR, "--speed-rpm", "2400:2700:2", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert "resonance_rpm" not in rec
    assert rec["mesh_mode_rigid_bearings_hz"] == pytest.approx(2990.18, rel=1e-5)
    assert rec["omega_1_speed_rpm"] == pytest.approx(2990.18, rel=1e-5)
    assert rec["mesh_mode_hz"] == pytest.approx(3711.65, rel=1e-5)
    assert rec["mesh_mode_speed_rpm"] == pytest.approx(3711.65, rel=1e-5)     # 60 teeth: rpm = Hz
    assert rec["modes"]["mesh_mode"] == 3 and len(rec["modes"]["frequency_hz"]) == 3
    text = kv_table(rec)
    assert "resonance (Omega = 1)" not in text
    assert "mesh mode on its bearings 3,712 Hz" in text and "rigid bearings sqrt(k_m/m_e) 2,990 Hz" in text
    assert "n_E1 2,990 rpm (ISO's resonance speed, rigid bearings)" in text
    margins = {"rated": {"speed_rpm": 2400.0, "backlash_um": 10.0,
                         "attractor": {"motion": "P1", "label": "0/1", "impact": 0, "kv": 1.1,
                                       "mesh_force_max_n": 7800.0}},
               "boundaries": [], "attractors": []}
    words = " ".join(verdict_sentences(rec, margins))
    assert "n_E1 is 2,990 rpm (ISO assumes rigid bearings)" in words
    assert "mesh mode, 3,712 Hz, is met by the mesh frequency at 3,712 rpm" in words
