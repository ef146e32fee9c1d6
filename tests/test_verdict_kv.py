"""geardyn kv: ISO 6336-1 method B against a worked example by hand, the simulated K_v against
the attractor of `geardyn point`, and the refusals."""

import json
import math
import shutil

import numpy as np
import pytest

from geardyn.cli.main import main
from geardyn.errors import ParameterError
from geardyn.physical.dynamic_factor import IsoInputs, Quality, iso1328_tolerances, iso_inputs
from geardyn.physical.gearfile import read_pair_tables

PAIR = "examples/pair.toml"


def _example_with_quality(tmp_path, quality: str):
    path = tmp_path / "pair.toml"
    shutil.copy(PAIR, path)
    with open(path, "a") as f:
        f.write("\n[quality]\n" + quality)
    return path


def test_iso_6336_method_b_worked_example(tmp_path):
    """The example pair (60/120 teeth, m = 2 mm, b = 40 mm, 400 N m) with f_pb = 10 um,
    f_falpha = 8 um, no tip relief, no running-in, K_A = 1, by hand from ISO 6336-1:2006:

    clause 9 (method B), single stiffness:
      q' = 0.04723 + 0.15551/60 + 0.25791/120 = 0.0519711 mm um/N
      c' = C_M C_R C_B / q' = 0.8 * 1 * 0.975 / 0.0519711 = 15.0083 N/(mm um)
      eps_alpha (standard pair, addendum m): r_b1 = 28.1908, r_a1 = 31, r_b2 = 56.3816,
        r_a2 = 61, a = 90 mm: [sqrt(31^2 - 28.1908^2) + sqrt(61^2 - 56.3816^2)
        - 90 sin 20deg] / (pi 2 cos 20deg) = 1.82804
      c_gamma_alpha = c' (0.75 eps_alpha + 0.25) = 15.0083 * 1.62103 = 24.3290 N/(mm um)
    clause 6.5.9, reduced mass: r_b1 = 56.3816 mm, r_b2 = 112.763 mm on the line of action,
      m_e = 1 / (0.0563816^2 / 0.012 + 0.112763^2 / 0.13) = 2.75696 kg, m_red = m_e / 40 mm
      = 0.0689240 kg/mm
    clause 6.5.3, resonance speed: n_E1 = 30000 / (pi 60) sqrt(24.3290 / 0.0689240) = 2990.18 rpm
    line load F_t / b = (400 / 0.060) / 40 = 166.667 N/mm >= 100, so N_S = 0.85 (clause 6.5.4)
    B_p = c' f_pb / (F_t / b) = 15.0083 * 10 / 166.667 = 0.900501
    B_f = 15.0083 * 8 / 166.667 = 0.720401;  B_k = |1 - c' * 0 / 166.667| = 1
    C_v for 1 < eps_gamma = 1.828 <= 2 (table 8): 0.32, 0.34, 0.23, 0.90, 0.47, 0.47, and
      C_v7 = 0.125 sin(pi (1.82804 - 2)) + 0.875 = 0.810709 (1.5 < eps_gamma <= 2.5)
    subcritical (clause 6.5.4), N = 0.5: K_v = 0.5 (0.32 B_p + 0.34 B_f + 0.23) + 1 = 1.381548
    main resonance (clause 6.5.5), N = 1: K_v = 0.32 B_p + 0.34 B_f + 0.90 + 1 = 2.433096
    supercritical (clause 6.5.6), N = 2: K_v = 0.47 B_p + 0.47 B_f + C_v7 = 1.572533
    intermediate (clause 6.5.7), N = 1.3: K_v = 1.572533 + (2.433096 - 1.572533) (0.2 / 0.35)
      = 2.064283
    """
    pair, tables = read_pair_tables(_example_with_quality(
        tmp_path, 'base_pitch_deviation = "10 um"\nprofile_deviation = "8 um"\n'))
    iso = iso_inputs(pair, tables)
    assert iso.c_single == pytest.approx(15.0083, rel=1e-5)
    assert iso.eps_gamma == pytest.approx(1.82804, rel=1e-5)
    assert iso.c_gamma == pytest.approx(24.3290, rel=1e-5)
    assert iso.m_red == pytest.approx(0.0689240, rel=1e-5)
    assert iso.n_e1 == pytest.approx(2990.18, rel=1e-5)
    assert iso.line_load == pytest.approx(166.667, rel=1e-5)
    assert iso.n_s == 0.85
    assert iso.b_factors() == pytest.approx((0.900501, 0.720401, 1.0), rel=1e-5)
    assert iso.coefficients()[-1] == pytest.approx(0.810709, rel=1e-5)
    kv = iso.kv([0.5, 1.0, 2.0, 1.3])
    assert kv == pytest.approx([1.381548, 2.433096, 1.572533, 2.064283], rel=1e-6)
    # the intermediate range joins its neighbours at 1.15 and 1.5 (ISO's K_v jumps at N_S)
    assert iso.kv(1.15 + 1e-12) == pytest.approx(iso.kv(1.0), rel=1e-9)
    assert iso.kv(1.5 - 1e-12) == pytest.approx(iso.kv(1.5), rel=1e-9)
    assert [iso.range_of(n) for n in (0.85, 0.86, 1.2, 1.5)] == [
        "subcritical", "main resonance", "intermediate", "supercritical"]
    # the ISO resonance speed is the model's Omega = 1 when k_m is ISO's estimate (it is here)
    assert pair.scales().speed_rpm(1.0) == pytest.approx(iso.n_e1, rel=1e-9)


def test_light_load_and_large_contact_ratio_branches():
    """Line load 64 N/mm: N_S = 0.5 + 0.35 sqrt(0.64) = 0.78 (ISO 6336-1 eq. 11); eps_gamma = 2.2:
    C_v2 = 0.57 / 1.9 = 0.3, C_v3 = 0.096 / 0.64 = 0.15, C_v4 = 0.46 / 0.76 = 0.605263,
    C_v6 = 0.12 / 0.46 = 0.260870, C_v7 = 0.125 sin(0.2 pi) + 0.875 = 0.948473."""
    iso = IsoInputs(teeth1=30, eps_gamma=2.2, c_single=14.0, c_gamma=20.0, m_red=0.05, line_load=64.0,
                    quality=Quality(base_pitch_deviation=5.0, profile_deviation=5.0))
    assert iso.n_s == pytest.approx(0.78)
    assert iso.coefficients() == pytest.approx((0.32, 0.3, 0.15, 0.605263, 0.47, 0.260870, 0.948473),
                                               rel=1e-5)


def test_iso_1328_tolerances_by_hand():
    """Grade 6, m = 2 mm, d = 240 mm: sqrt(240) = 15.4919;
    f_pt = (0.3 (2 + 0.4 * 15.4919) + 4) sqrt(2) = 6.45903 * 1.41421 = 9.13451 um,
    f_falpha = (2.5 sqrt(2) + 0.17 * 15.4919 + 0.5) sqrt(2) = 6.66916 * 1.41421 = 9.43168 um."""
    assert iso1328_tolerances(6, 2.0, 240.0) == pytest.approx((9.13451, 9.43168), rel=1e-5)
    with pytest.raises(ParameterError, match="grade"):
        iso1328_tolerances(13, 2.0, 240.0)


@pytest.mark.parametrize("quality, match", [
    ('base_pitch_deviation = 10\n', "quality.base_pitch_deviation = 1e+07 um"),   # a bare number is metres
    ('application_factor = 0.8\n', "application_factor must be >= 1"),
    ('running_in = "20 um"\n', "running_in"),
    ('base_pitch_deviation = "10 um"\nprofile_deviation = "8 um"\naccuracy_grade = 5\n', "ignored"),
    ('colour = "red"\n', "unknown key quality.colour"),
    ('base_pitch_deviation = "10 kg"\n', "expected a length"),
])
def test_quality_refusals(tmp_path, capsys, quality, match):
    path = _example_with_quality(tmp_path, quality)
    assert main(["kv", "--gear", str(path), "--speed-rpm", "3000:3100:2"]) == 2
    assert match in capsys.readouterr().err


@pytest.mark.parametrize("argv, match", [
    (["--speed-rpm", "3000:2000:3"], "START < STOP"),
    (["--speed-rpm", "3000:4000"], "START:STOP:COUNT"),
    (["--speed-rpm", "0:4000:3"], "> 0 rpm"),
    (["--speed-rpm", "3000:4000:3", "--backlash", "10"], "give the unit"),
    (["--speed-rpm", "3000:4000:3", "--backlash", "10 kg"], "expected a length"),
    (["--speed-rpm", "3000:4000:3", "--census", "-1"], "--census must be >= 0"),
    (["--speed-rpm", "100:40000:3"], "outside (0, 10)"),
])
def test_kv_refuses_bad_input(capsys, argv, match):
    assert main(["kv", "--gear", PAIR, *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err


def test_kv_json_against_point(capsys, tmp_path):
    """K_v up and down equal the DLC of `geardyn point` at the same speed (no coexistence there);
    ISO's K_v is the one of the formulas at the speed's N."""
    plot = tmp_path / "kv.png"
    assert main(["kv", "--gear", PAIR, "--speed-rpm", "2400:2700:2", "--json", "--plot", str(plot)]) == 0
    out = capsys.readouterr()
    rec = json.loads(out.out)
    for key in ("speed_rpm", "kv_up", "kv_down", "kv_iso", "omega_1_speed_rpm", "n_e1_rpm"):
        assert key in rec
    assert "kv_worst" not in rec and plot.exists()
    assert main(["point", "--gear", PAIR, "--speed-rpm", "2700", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    assert rec["kv_up"][1] == pytest.approx(point["dlc"], rel=1e-7)
    assert rec["kv_down"][1] == pytest.approx(point["dlc"], rel=1e-7)
    n = np.array(rec["speed_rpm"]) / rec["n_e1_rpm"]
    pair, tables = read_pair_tables(PAIR)
    assert rec["kv_iso"] == pytest.approx(iso_inputs(pair, tables).kv(n).tolist(), rel=1e-12)
    assert math.isclose(rec["omega_1_speed_rpm"], 2990.18, rel_tol=1e-5)


def test_kv_census_takes_the_worst_coexisting_attractor(capsys):
    """At 3100 rpm the contact orbit (K_v 1.66, reached sweeping up) and the separating one
    (K_v 3.20, sweeping down) coexist: the sweeps differ, the census finds both, and the worst
    is the larger."""
    assert main(["kv", "--gear", PAIR, "--speed-rpm", "3100:3200:2", "--census", "4", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["kv_up"][0] == pytest.approx(1.6612, rel=1e-3)
    assert rec["kv_down"][0] == pytest.approx(3.1978, rel=1e-3)
    assert rec["attractors"][0] == 2
    assert rec["kv_worst"][0] == pytest.approx(rec["kv_down"][0], rel=1e-9)
    assert all(w >= max(u, d) for w, u, d in zip(rec["kv_worst"], rec["kv_up"], rec["kv_down"]))
