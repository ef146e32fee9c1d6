"""Transmission error from data (a table over one mesh cycle, an ISO 1328 grade) and the gear-pair file keys."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from geardyn.physical import meshstiffness as ms
from geardyn.physical import transmission_error as te
from geardyn.errors import ParameterError
from geardyn.physical.gearfile import pair_from_mapping, read_pair

PAIR = Path(__file__).parents[1] / "examples" / "pair.toml"


def known_signal(f):
    """3 + 2 cos(2 pi f + 0.4) + 0.5 cos(4 pi f - 1.2) + 0.05 cos(6 pi f + 2.5), in um."""
    return (3 + 2 * np.cos(2 * np.pi * f + 0.4) + 0.5 * np.cos(4 * np.pi * f - 1.2)
            + 0.05 * np.cos(6 * np.pi * f + 2.5)) * 1e-6


def test_fourier_fit_recovers_a_known_signal_from_uneven_samples():
    rng = np.random.default_rng(3)
    f = np.sort(rng.uniform(0, 1, 41))
    amp, phase, residual = te.fit_harmonics(f, known_signal(f), 3)
    np.testing.assert_allclose(amp, [2e-6, 0.5e-6, 0.05e-6], rtol=1e-10)
    np.testing.assert_allclose(phase, [0.4, -1.2, 2.5], atol=1e-9)
    assert residual < 1e-17
    # two harmonics leave the third as residual: its RMS is 0.05 um / sqrt(2) (up to the uneven sampling)
    _, _, residual2 = te.fit_harmonics(f, known_signal(f), 2)
    assert residual2 == pytest.approx(0.05e-6 / math.sqrt(2), rel=0.2)
    # the default count is the fewest whose residual is <= 1 % of the peak-to-peak (~4 um): two suffice
    assert len(te.default_fit(f, known_signal(f))[0]) == 2
    with pytest.raises(ParameterError, match="needs at least 7 samples"):
        te.fit_harmonics(f[:6], known_signal(f[:6]), 3)


def write_table(path, header, x, y):
    path.write_text(header + "\n" + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(x, y)) + "\n")
    return path


def test_table_in_roll_angle_and_micrometres(tmp_path):
    # 60 pinion teeth: one mesh cycle is 6 deg of roll; 0..6 deg with the end point repeated
    deg = np.linspace(0, 6, 25)
    table = write_table(tmp_path / "te.csv", "roll angle [deg],te [um]", deg, known_signal(deg / 6) * 1e6)
    fraction, values = te.read_table(table, 60)
    assert len(fraction) == 24                                 # the repeated end point dropped
    np.testing.assert_allclose(fraction, deg[:-1] / 6, rtol=1e-14)
    np.testing.assert_allclose(values, known_signal(deg[:-1] / 6), rtol=1e-12)
    frac = write_table(tmp_path / "f.csv", "fraction,te [mm]", deg[:-1] / 6, known_signal(deg[:-1] / 6) * 1e3)
    np.testing.assert_allclose(te.read_table(frac, 60)[1], values, rtol=1e-12)


@pytest.mark.parametrize("header, x, message", [
    ("roll angle [deg],te [um]", np.linspace(0, 3, 10), "span one mesh cycle"),
    ("roll angle [deg],te [um]", np.linspace(0, 12, 10), "span one mesh cycle"),
    ("fraction,te [um]", np.r_[0, 0.5, 0.4, 0.9], "must rise"),
    ("fraction,te [kg]", np.linspace(0, 0.9, 10), "expected a length"),
    ("time [s],te [um]", np.linspace(0, 0.9, 10), "first column must be 'fraction' or 'roll angle"),
])
def test_bad_tables_are_refused(tmp_path, header, x, message):
    table = write_table(tmp_path / "te.csv", header, x, np.zeros(len(x)))
    with pytest.raises(ParameterError, match=message):
        te.read_table(table, 60)


def test_iso1328_single_flank_tolerance_by_hand():
    # grade 5, m = 2 mm, d = 120 mm, eps_gamma = 1.83: K = 0.2 x 5.83 / 1.83 = 0.637158;
    # 9 + 0.3 x 2 + 3.2 sqrt 2 + 0.34 sqrt 120 = 9 + 0.6 + 4.525483 + 3.724513 = 17.849997;
    # f_i' = 0.637158 x 17.849997 = 11.37328 um; each grade up multiplies by sqrt 2.
    assert te.iso1328_single_flank(5, 2e-3, 0.12, 1.83) == pytest.approx(11.37328e-6, rel=1e-6)
    assert te.iso1328_single_flank(7, 2e-3, 0.12, 1.83) == pytest.approx(2 * 11.37328e-6, rel=1e-6)
    # eps_gamma >= 4: K = 0.4
    assert te.iso1328_single_flank(5, 2e-3, 0.12, 4.5) == pytest.approx(0.4 * 17.849997e-6, rel=1e-6)
    # the pair: e_1 = sqrt(f1^2 + f2^2) / 2; the wheel (d = 240 mm): 0.637158 x (9.6 + 4.525483 + 5.267257)
    (e1,), (psi,), (f1, f2) = te.grade_harmonics(5, 2e-3, (0.12, 0.24), 1.83)
    assert f2 == pytest.approx(0.637158 * 19.392740e-6, rel=1e-6)
    assert e1 == pytest.approx(math.hypot(11.37328, 0.637158 * 19.392740) / 2 * 1e-6, rel=1e-6)
    assert psi == math.pi
    for bad, message in ((0, "1 .. 12"), (13, "1 .. 12"), (2.5, "whole number")):
        with pytest.raises(ParameterError, match=message):
            te.iso1328_single_flank(bad, 2e-3, 0.12, 1.83)


# -- the gear-pair file ----------------------------------------------------------------------
def gear_file(**changes) -> dict:
    import tomllib
    data = tomllib.loads(PAIR.read_text())
    for dotted, value in changes.items():
        table, key = dotted.split(".")
        if value is None:
            data[table].pop(key)
        else:
            data.setdefault(table, {})[key] = value
    return data


def test_a_file_without_stiffness_variation_gets_the_geometrys_waveform():
    kept = read_pair(PAIR)
    assert kept.mesh.stiffness_variation == (0.2,)
    assert kept.derivation["stiffness_variation"] == "mesh.stiffness_variation"
    pair = pair_from_mapping(gear_file(**{"mesh.stiffness_variation": None}))
    alpha, phi = ms.stiffness_harmonics(pair.geometry)
    assert pair.mesh.stiffness_variation == alpha and pair.mesh.stiffness_phase == phi
    assert len(alpha) == ms.harmonic_count(pair.geometry) and "geometry" in pair.derivation["stiffness_variation"]
    three = pair_from_mapping(gear_file(**{"mesh.stiffness_variation": None, "mesh.stiffness_harmonics": 3}))
    # the first three of the same series (the quadrature differs only in its panels: rounding)
    np.testing.assert_allclose(three.mesh.stiffness_variation, alpha[:3], rtol=1e-13)
    assert three.mesh.stiffness_phase == phi[:3]
    # the dimensionless model gets them unchanged
    assert three.params().alpha == three.mesh.stiffness_variation
    with pytest.raises(ParameterError, match="give one of them"):
        pair_from_mapping(gear_file(**{"mesh.stiffness_harmonics": 3}))


def test_iso_factors_from_the_file():
    base = read_pair(PAIR).mesh.stiffness
    cast = pair_from_mapping(gear_file(**{"gear.youngs_modulus": "126 GPa"}))
    assert cast.mesh.stiffness == pytest.approx(base * 2 * 206 * 126 / 332 / 206, rel=1e-12)
    webbed = pair_from_mapping(gear_file(**{"gear.web_thickness": "20 mm", "gear.rim_thickness": "6 mm"}))
    assert webbed.mesh.stiffness == pytest.approx(base * (1 + math.log(0.5) / (5 * math.exp(0.6))), rel=1e-12)
    # 400 N m on a 120 mm pinion: F_t = 6667 N, 166.7 N/mm: no light-load factor; 100 N m: 41.7 N/mm
    light = pair_from_mapping(gear_file(**{"load.torque": "100 N m", "scale.length": "10 um"}))
    assert light.derivation["line_load_n_per_m"] == pytest.approx(100 / 0.06 / 0.04, rel=1e-12)
    assert light.mesh.stiffness == pytest.approx(base * (100 / 0.06 / 0.04 / 1e5) ** 0.25, rel=1e-12)
    with pytest.raises(ParameterError, match="mesh.helix_angle describes the teeth"):
        pair_from_mapping(gear_file(**{"mesh.helix_angle": "10 deg", "mesh.face_width": None,
                                       "mesh.stiffness": "9e8 N/m", "pinion.mass": "1 kg",
                                       "gear.mass": "1 kg"}))
    with pytest.raises(ParameterError, match="pinion.profile_shift = 2.0"):
        pair_from_mapping(gear_file(**{"pinion.profile_shift": 2.0}))


def test_helical_pair_uses_the_transverse_geometry():
    pair = pair_from_mapping(gear_file(**{"mesh.helix_angle": "15 deg"}))
    g = pair.geometry
    assert pair.pinion.base_radius == pytest.approx(g.base_diameter(1) / 2, rel=1e-15)
    assert pair.pinion.base_radius == pytest.approx(
        2e-3 / math.cos(15 * math.pi / 180) * 60 * math.cos(g.transverse_pressure_angle) / 2, rel=1e-14)
    assert pair.mesh.stiffness == pytest.approx(ms.mesh_stiffness(g), rel=1e-15)


def test_transmission_error_from_a_table_or_a_grade(tmp_path):
    deg = np.linspace(0, 6, 49)
    write_table(tmp_path / "te.csv", "roll angle [deg],te [um]", deg, known_signal(deg / 6) * 1e6)
    text = PAIR.read_text().replace('error_amplitude = "1.75 um"', 'error_table = "te.csv"')
    (tmp_path / "pair.toml").write_text(text)
    pair = read_pair(tmp_path / "pair.toml")
    np.testing.assert_allclose(pair.mesh.error_amplitude, [2e-6, 0.5e-6], rtol=1e-9)
    np.testing.assert_allclose(pair.mesh.error_phase, [0.4, -1.2], atol=1e-9)
    assert "te.csv" in pair.derivation["transmission_error"]
    (tmp_path / "p3.toml").write_text(text.replace('error_table = "te.csv"',
                                                   'error_table = "te.csv"\nerror_harmonics = 3'))
    assert len(read_pair(tmp_path / "p3.toml").mesh.error_amplitude) == 3
    graded = pair_from_mapping(gear_file(**{"mesh.error_amplitude": None, "mesh.accuracy_grade": 5}))
    eps_g = ms.contact_ratio(graded.geometry)
    f = [te.iso1328_single_flank(5, 2e-3, d, eps_g) for d in (0.12, 0.24)]
    assert graded.mesh.error_amplitude == pytest.approx((math.hypot(*f) / 2,), rel=1e-15)
    assert graded.mesh.error_phase == (math.pi,)
    with pytest.raises(ParameterError, match="given twice"):
        pair_from_mapping(gear_file(**{"mesh.accuracy_grade": 5}))
    with pytest.raises(ParameterError, match="error_harmonics needs mesh.error_table"):
        pair_from_mapping(gear_file(**{"mesh.error_harmonics": 3}))
    with pytest.raises(ParameterError, match="cannot read it"):
        pair_from_mapping(gear_file(**{"mesh.error_amplitude": None, "mesh.error_table": "nope.csv"}), tmp_path)


# -- geardyn convert: what it derived ----------------------------------------------------------
def _numbers(d, prefix=""):
    """Every number of a nested dict/list, by dotted key."""
    out = {}
    items = d.items() if isinstance(d, dict) else enumerate(d)
    for k, v in items:
        key = f"{prefix}{k}"
        if isinstance(v, (dict, list)):
            out.update(_numbers(v, key + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[key] = v
    return out


def test_convert_json_derived_values_by_hand(capsys, tmp_path):
    from geardyn.cli import main
    assert main(["convert", "--gear", str(PAIR), "--speed-rpm", "4000", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["derived"]
    pair = read_pair(PAIR)
    rb1, rb2 = 0.12 * math.cos(math.radians(20)) / 2, 0.24 * math.cos(math.radians(20)) / 2
    me = 1 / (rb1 ** 2 / 0.012 + rb2 ** 2 / 0.13)
    assert d["equivalent_mass_kg"] == pytest.approx(me, rel=1e-14)
    assert d["static_mesh_force_n"] == pytest.approx(400 / rb1, rel=1e-14)
    assert d["tangential_force_n"] == pytest.approx(400 / 0.06, rel=1e-14)
    assert d["line_load_n_per_mm"] == pytest.approx(400 / 0.06 / 40, rel=1e-14)
    assert d["static_deflection_m"] == pytest.approx(400 / rb1 / pair.mesh.stiffness, rel=1e-14)
    assert d["mesh_stiffness"]["per_width_n_per_mm_um"] == pytest.approx(
        d["geometry"]["c_gamma_alpha_n_per_mm_um"], rel=1e-14)
    wn = math.sqrt(pair.mesh.stiffness / me)
    assert d["natural_frequency_rigid_bearings_hz"] == pytest.approx(wn / (2 * math.pi), rel=1e-14)
    assert d["omega_1_speed_rpm"] == pytest.approx(60 * wn / (2 * math.pi * 60), rel=1e-14)
    # ISO's n_E1 with m_red = m_e / b is the same speed when k_m is ISO's c_gamma b
    assert d["iso_resonance_speed_rpm"] == pytest.approx(d["omega_1_speed_rpm"], rel=1e-12)
    assert d["at_speed"]["pitch_line_velocity_m_per_s"] == pytest.approx(0.06 * 4000 * 2 * math.pi / 60, rel=1e-14)
    assert d["at_speed"]["power_w"] == pytest.approx(400 * 4000 * 2 * math.pi / 60, rel=1e-14)
    assert d["geometry"]["contact_ratio"] == pytest.approx(ms.contact_ratio(pair.geometry), rel=1e-15)
    assert d["pinion"]["from"]["mass"] == "pinion.mass"
    assert d["length_scale_from"] == "[scale] length"
    # a file without masses: the blanks are computed and said so
    assert main(["convert", "--gear", str(_write(tmp_path, {"pinion.mass": None, "pinion.inertia": None})),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["derived"]
    assert d["pinion"]["mass_kg"] == pytest.approx(7850 * math.pi * 0.12 ** 2 / 4 * 0.04, rel=1e-14)
    assert d["pinion"]["from"]["mass"].startswith("solid disc")
    assert main(["convert", "--gear", str(PAIR)]) == 0
    text = capsys.readouterr().out
    for words in ("contact ratio", "c_gamma_alpha", "N/(mm um)", "equivalent mass", "static deflection",
                  "line load", "n_E1", "mesh mode, rigid bearings",
                  "natural frequencies of the model's linear system in contact", "length scale"):
        assert words in text


def _write(tmp_path, changes, name="pair.toml"):
    """The example file with ``changes``, written as TOML (tables of numbers, strings and lists)."""
    lines = []
    for table, values in gear_file(**changes).items():
        lines.append(f"[{table}]")
        lines += [f"{key} = {json.dumps(value)}" for key, value in values.items()]
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def test_no_derived_value_depends_on_the_length_scale(capsys, tmp_path):
    """Two length scales (given, and automatic): every SI value of convert is the same."""
    from geardyn.cli import main
    outs = []
    for changes in ({"scale.length": "35 um"}, {"scale.length": None}, {"scale.length": "1 mm"}):
        assert main(["convert", "--gear", str(_write(tmp_path, changes)), "--speed-rpm", "3500", "--json"]) == 0
        outs.append(_numbers(json.loads(capsys.readouterr().out)["derived"]))
    assert outs[1]["length_scale_m"] == pytest.approx(outs[1]["static_deflection_m"], rel=1e-15)
    for other in outs[1:]:
        assert other.keys() == outs[0].keys()
        for key, value in outs[0].items():
            if key != "length_scale_m":
                assert other[key] == pytest.approx(value, rel=1e-13, abs=1e-300), key
