"""Gear pairs in physical units: parsing, the dimensionless map and its inverse, helpers, CLI."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from geardyn.physical import geometry
from geardyn.analyses.attractor import find_attractor
from geardyn.cli import main
from geardyn.errors import ParameterError
from geardyn.physical.gearfile import pair_from_mapping
from geardyn.physical.gearpair import Gear, GearPair, Mesh
from geardyn.physical.gearfile import read_pair
from geardyn.models.params import GearParams
from geardyn.cli.physical import physical_record
from geardyn.physical.units import si

PAIR = Path(__file__).parents[1] / "examples" / "pair.toml"


def article_pair() -> GearPair:
    """A pair built by hand from the table of docs/physical.md to give the model's defaults (docs/model.md).

    r1 = r2 = 1 m, I1 = I2 = 2 kg m^2: m_e = 1 kg; k_m = 1 N/m: w_n = 1 rad/s; L = 1 m.
    m1 = m2 = 4 kg: k13 = k23 = 0.25; k_b = 1.25 m1 w_n^2 = 5; c_b = 2 z11 m1 w_n = 0.16;
    c_m = 2 z33 m_e w_n = 0.1 (z13 = 0.1 / 8 = 0.0125); F_m = fm k_m L = 0.2 N = T1 / r1;
    F_b = fb m1 L w_n^2 = 0.4 N; b_h = 0.1 m; e_1 = 0.05 m.
    """
    body = {"mass": 4.0, "inertia": 2.0, "base_radius": 1.0, "bearing_stiffness": 5.0,
            "bearing_damping": 0.16, "bearing_preload": 0.4}
    mesh = Mesh(stiffness=1.0, damping=0.1, backlash=0.1, stiffness_variation=(0.2,), stiffness_phase=(0.0,),
                error_amplitude=(0.05,), error_phase=(math.pi,))
    # Omega = z1 n 2 pi / 60 / w_n = 1.5275
    return GearPair(pinion=Gear("pinion", 20, **body), gear=Gear("gear", 40, **body), mesh=mesh,
                    torque=0.2, speed=1.5275 / 20, length=1.0)


def test_the_table_of_the_issue_evaluated_by_hand_gives_the_model_defaults():
    got = article_pair().params()
    want = GearParams()
    for name, value in want.as_dict().items():
        np.testing.assert_allclose(getattr(got, name), value, rtol=1e-14, atol=1e-16, err_msg=name)
    sc = article_pair().scales()
    assert (sc.omega_n, sc.length, sc.time, sc.force) == (1.0, 1.0, 1.0, 1.0)
    assert sc.mesh_frequency_per_rpm == pytest.approx(20 * 2 * math.pi / 60, rel=1e-15)


def test_default_length_is_the_static_deflection():
    pair = article_pair().replace(length=None)
    assert pair.length == pytest.approx(0.2)        # F_m / k_m
    assert pair.params().fm == pytest.approx(1.0, rel=1e-15)
    # without load: the half backlash, else the largest error harmonic, else refused
    assert article_pair().replace(length=None, torque=0.0).length == 0.1
    no_backlash = dataclasses.replace(article_pair().mesh, backlash=0.0, error_amplitude=(0.03, 0.05),
                                      error_phase=(0.0, 0.0))
    assert article_pair().replace(length=None, torque=0.0, mesh=no_backlash).length == 0.05
    with pytest.raises(ParameterError, match="scale.length"):
        article_pair().replace(length=None, torque=0.0, mesh=Mesh(stiffness=1.0))


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


@pytest.mark.parametrize("speed_rpm", [2400.0, 3439.0, 6000.0])
def test_round_trip_physical_dimensionless_physical(speed_rpm):
    pair = read_pair(PAIR).replace(speed=speed_rpm * 2 * math.pi / 60)
    pair = pair.replace(pinion=dataclasses.replace(pair.pinion, bearing_clearance=3e-6),
                        gear=dataclasses.replace(pair.gear, bearing_clearance=1e-6, bearing_preload=-250.0))
    params, scales = pair.params(), pair.scales()
    # the inverse reads only the bodies and L: give it a pair whose every other value is wrong
    bodies_only = pair.replace(mesh=Mesh(stiffness=1.0), torque=1.0, speed=None,
                               pinion=Gear("pinion", 60, pair.pinion.mass, pair.pinion.inertia,
                                           pair.pinion.base_radius, 7.0),
                               gear=Gear("gear", 120, pair.gear.mass, pair.gear.inertia,
                                         pair.gear.base_radius, 7.0))
    back = bodies_only.with_params(params, omega_n=scales.omega_n)
    want, got = _flat(pair.as_dict()), _flat(back.as_dict())
    assert want.keys() == got.keys()
    for key, value in want.items():
        np.testing.assert_allclose(got[key], value, rtol=1e-12, atol=0, err_msg=key)
    # results: speed <-> Omega, and the scales of lengths, forces, times
    assert scales.speed_rpm(scales.omega(speed_rpm)) == pytest.approx(speed_rpm, rel=1e-14)
    assert scales.omega(speed_rpm) == pytest.approx(params.omega, rel=1e-14)
    assert scales.mesh_frequency_hz(params.omega) == pytest.approx(60 * speed_rpm / 60, rel=1e-13)
    assert scales.force == pytest.approx(pair.mesh.stiffness * pair.length, rel=1e-15)
    assert scales.time * scales.omega_n == pytest.approx(1.0, rel=1e-15)


def test_inverse_refuses_parameters_no_pair_has():
    pair = read_pair(PAIR)
    with pytest.raises(ParameterError, match="k13"):
        pair.with_params(GearParams())
    with pytest.raises(ParameterError, match="z13"):
        pair.with_params(pair.params().replace(z13=0.01))


def gear_file(**changes) -> dict:
    """The example file as tomllib reads it, with ``changes`` ("table.key": value; None deletes)."""
    import tomllib
    data = tomllib.loads(PAIR.read_text())
    for dotted, value in changes.items():
        table, key = dotted.split(".")
        if value is None:
            data[table].pop(key)
        else:
            data.setdefault(table, {})[key] = value
    return data


@pytest.mark.parametrize("text, kind, want", [
    ("35 mm", "length", 0.035), ("12 um", "length", 12e-6), ("4.5e-4 kg m^2", "inertia", 4.5e-4),
    ("3000 rpm", "speed", 100 * math.pi), ("50 rps", "speed", 100 * math.pi), ("314 rad/s", "speed", 314.0),
    ("2e8 N/m", "stiffness", 2e8), ("450 Nm", "torque", 450.0), ("450 N m", "torque", 450.0),
    ("20 deg", "angle", math.radians(20)), ("3 kN", "force", 3000.0), ("20 N/(mm um)", "stiffness_per_width", 2e10),
    ("1500 N s/m", "damping", 1500.0), ("7.85 g/cm^3", "density", 7850.0), (0.035, "length", 0.035),
    (3, "mass", 3.0),
])
def test_unit_forms(text, kind, want):
    assert si("key", text, kind) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("text, kind, message", [
    ("3 m", "mass", "pinion.mass = '3 m': expected a mass, got a length"),
    ("3", "mass", "expected a mass, got a plain number"),
    ("50 Hz", "speed", "Hz is ambiguous"),
    ("12 blorgs", "length", "not a number with a unit"),
    ("2e8 N", "stiffness", "expected a stiffness"),
    ("inf mm", "length", "must be finite"),
    (True, "length", "expected a length"),
    # pint would read these as 15 um, 0 um and 600 um
    ("1,5 um", "length", "write the decimal point as '.'"),
    ("0:60um:5", "length", "not a range START:STOP"),
    ("10:60um", "length", "not a range START:STOP"),
])
def test_wrong_values_are_refused_naming_the_key(text, kind, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(")) as err:
        si("pinion.mass", text, kind)
    assert "pinion.mass" in str(err.value)


@pytest.mark.parametrize("changes, message", [
    ({"pinion.mass": "3 m"}, r"pinion.mass = '3 m': expected a mass"),
    ({"gear.colour": "red"}, r"unknown key gear.colour"),
    ({"shaft.length": "1 m"}, r"unknown table \[shaft\]"),
    ({"load.torque": None}, r"load.torque is missing"),
    ({"pinion.bearing_damping": "10 N s/m"}, r"give bearing_damping or bearing_damping_ratio, not both"),
    ({"pinion.inertia": None, "mesh.face_width": None}, r"pinion.inertia is missing .*mesh.face_width"),
    ({"pinion.bearing_stiffness": "-1e9 N/m"}, r"pinion.bearing_stiffness = '-1e9 N/m': outside the plausible"),
    ({"mesh.stiffness": "-4e8 N/m"}, r"mesh.stiffness = '-4e8 N/m': outside the plausible range 1e\+05"),
    ({"mesh.pressure_angle": 20}, r"mesh.pressure_angle = 1145.92 deg"),
    ({"pinion.teeth": 25.5}, r"pinion.teeth = 25.5: expected a whole number"),
    ({"mesh.stiffness_variation": [0.6, 0.5]}, r"stiffness_variation: the amplitudes must add up"),
    ({"mesh.error_phase": ["180 deg", "0 deg"]}, r"mesh.error_amplitude and mesh.error_phase need one entry"),
    ({"load.speed": "50 Hz"}, r"load.speed = '50 Hz'"),
])
def test_bad_files_are_refused_naming_the_key(changes, message):
    with pytest.raises(ParameterError, match=message):
        pair_from_mapping(gear_file(**changes))


@pytest.mark.parametrize("changes, speed, message", [
    ({}, 40000.0, r"--speed-rpm: the speed gives Omega = 13.37"),
    ({"load.speed": "40000 rpm"}, None, r"load.speed: the speed gives Omega"),
    # plausible lengths (geardyn.physical.plausible) that are absurd on a length scale of 1 um
    ({"mesh.backlash": "0.5 mm", "scale.length": "1 um"}, None, r"mesh.backlash: gives b = 500"),
    ({"pinion.bearing_clearance": "0.2 mm", "scale.length": "1 um"}, None,
     r"pinion.bearing_clearance: gives b1 = 200"),
    ({"mesh.error_amplitude": ["2 um", "0.3 mm"], "scale.length": "1 um"}, None,
     r"mesh.error_amplitude: gives fah = 300"),
    ({"load.torque": "300 kN m"}, None, r"load.torque: gives fm = 156.2"),
])
def test_absurd_dimensionless_values_name_the_physical_input(changes, speed, message):
    pair = pair_from_mapping(gear_file(**changes))
    with pytest.raises(ParameterError, match=message):
        pair.params(speed)


def test_geometry_helpers_against_closed_forms():
    alpha = math.radians(20)
    assert geometry.base_radius(4e-3, 30, alpha) == pytest.approx(0.06 * math.cos(alpha), rel=1e-15)
    # disc: mass and polar inertia against the integrals of rho 2 pi r b dr and rho 2 pi r^3 b dr
    D, d, b = 0.24, 0.06, 0.04
    m, inertia = geometry.disc(D, d, b)
    assert m == pytest.approx(quad(lambda r: 7850 * 2 * math.pi * r * b, d / 2, D / 2)[0], rel=1e-12)
    assert inertia == pytest.approx(quad(lambda r: 7850 * 2 * math.pi * r ** 3 * b, d / 2, D / 2)[0], rel=1e-12)
    # contact ratio of two standard 20-tooth, 20-degree gears: 1.557 (textbook value)
    assert geometry.contact_ratio(20, 20, alpha) == pytest.approx(1.557, abs=1e-3)
    # and from the path of contact measured on the drawn line of action, for 30/60 teeth
    rb1, rb2 = 15 * math.cos(alpha), 30 * math.cos(alpha)
    path = math.sqrt(16 ** 2 - rb1 ** 2) + math.sqrt(31 ** 2 - rb2 ** 2) - 45 * math.sin(alpha)
    assert geometry.contact_ratio(30, 60, alpha) == pytest.approx(path / (math.pi * math.cos(alpha)), rel=1e-14)


def test_iso_mesh_stiffness_is_in_isos_range_for_standard_pairs():
    alpha = math.radians(20)
    # c'_th = 1 / q' with q' = 0.04723 + 0.15551/z1 + 0.25791/z2 (mm um/N), times C_M C_B = 0.8 * 0.975
    assert geometry.iso_single_stiffness(30, 60) == pytest.approx(
        0.78 / (0.04723 + 0.15551 / 30 + 0.25791 / 60), rel=1e-14)
    # ISO 6336-1 quotes c' ~ 14 and c_gamma ~ 20 N/(mm um) for standard solid steel pairs
    for z1, z2 in ((20, 40), (30, 60), (25, 100)):
        c1 = geometry.iso_single_stiffness(z1, z2)
        c_gamma = geometry.iso_mesh_stiffness(z1, z2, alpha, 1.0) / 1e9
        assert 12.5 < c1 < 15.5 and 18 < c_gamma < 23, (z1, z2, c1, c_gamma)
    assert geometry.iso_mesh_stiffness(30, 60, alpha, 0.04) == pytest.approx(
        0.04e9 * geometry.iso_single_stiffness(30, 60) * (0.75 * geometry.contact_ratio(30, 60, alpha) + 0.25))


def test_example_pair_resolves_its_helpers():
    pair = read_pair(PAIR)
    assert pair.pinion.base_radius == pytest.approx(geometry.base_radius(2e-3, 60, math.radians(20)))
    assert pair.mesh.stiffness == pytest.approx(geometry.iso_mesh_stiffness(60, 120, math.radians(20), 0.04))
    # damping ratios are those of the model: z11 = c_b1 / (2 m1 w_n), z33 = c_m / (2 m_e w_n)
    params = pair.params()
    assert (params.z11, params.z22, params.z33) == pytest.approx((0.02, 0.02, 0.05), rel=1e-14)
    assert params.z13 == pytest.approx(params.k13 * params.z33, rel=1e-14)
    assert params.z23 == pytest.approx(params.k23 * params.z33, rel=1e-14)


# -- the command line ----------------------------------------------------------------
def test_convert_json(capsys):
    assert main(["convert", "--gear", str(PAIR), "--speed-rpm", "4000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    pair = read_pair(PAIR)
    assert set(out) >= {"params", "scales"}
    assert set(out["params"]) == set(GearParams().as_dict())
    assert out["params"]["omega"] == pytest.approx(60 * 4000 * 2 * math.pi / 60 / pair.omega_n, rel=1e-14)
    assert out["scales"] == pytest.approx(pair.scales().as_dict(), rel=1e-15)
    assert set(out["scales"]) == {"omega_n", "length", "time", "force", "mesh_frequency_per_rpm"}
    assert main(["convert", "--gear", str(PAIR)]) == 0
    assert "mesh mode, rigid bearings" in capsys.readouterr().out


def test_point_physical_key(capsys):
    assert main(["point", "--gear", str(PAIR), "--speed-rpm", "3439", "--b", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    ph, sc = out["physical"], read_pair(PAIR).scales()
    assert out["label"] == "2/1"
    assert ph["speed_rpm"] == pytest.approx(3439.0, rel=1e-14)
    assert ph["mesh_frequency_hz"] == pytest.approx(60 * 3439.0 / 60, rel=1e-13)
    assert ph["dte_max_m"] == pytest.approx(out["contact_max"] * sc.length, rel=1e-15)
    assert ph["dte_min_m"] == pytest.approx(out["contact_min"] * sc.length, rel=1e-15)
    assert ph["dte_rms_total_m"] == pytest.approx(out["rms"] * sc.length, rel=1e-15)
    assert ph["max_mesh_force_n"] == pytest.approx(out["dlc"] * ph["static_mesh_force_n"], rel=1e-15)
    assert ph["kv"] == pytest.approx(out["dlc"], rel=1e-15)
    assert ph["dte_pp_m"] == pytest.approx((out["contact_max"] - out["contact_min"]) * sc.length, rel=1e-14)
    assert ph["half_backlash_m"] == pytest.approx(0.1 * sc.length, rel=1e-15)
    assert ph["pitch_line_velocity_m_per_s"] == pytest.approx(0.06 * 3439 * 2 * math.pi / 60, rel=1e-14)
    assert ph["static_mesh_force_n"] == pytest.approx(400 / read_pair(PAIR).pinion.base_radius)


def test_point_takes_a_physical_backlash(capsys):
    """--backlash 5um is the pair with a 5 um half backlash: the same attractor as the pair whose file
    says so, and b = b_h / L."""
    assert main(["point", "--gear", str(PAIR), "--speed-rpm", "3439", "--backlash", "5um", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    pair = read_pair(PAIR)
    assert out["physical"]["half_backlash_m"] == pytest.approx(5e-6, rel=1e-14)
    assert out["params"]["b"] == pytest.approx(5e-6 / pair.scales().length, rel=1e-14)
    att = find_attractor(pair.replace(mesh=dataclasses.replace(pair.mesh, backlash=5e-6)).params(3439.0))
    assert out["label"] == att.label and out["dlc"] == pytest.approx(att.metrics.dlc, rel=1e-9)
    assert main(["point", "--gear", str(PAIR), "--speed-rpm", "3439", "--backlash", "0.005 mm", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["params"]["b"] == pytest.approx(out["params"]["b"], rel=1e-14)


@pytest.mark.parametrize("argv, message", [
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--backlash", "8.75"], "--backlash: '8.75' has no unit"),
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--backlash", "8.75mm"],
     "--backlash = '8.75mm': outside the plausible range"),
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--backlash", "-1um"], "outside the plausible range"),
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--backlash", "3kg"], "expected a length, got a mass"),
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--backlash", "0:3um:3"], "one half backlash for a point"),
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--backlash", "3um", "--b", "0.1"],
     "--backlash and --b exclude each other"),
    (["point", "--backlash", "3um"], "--backlash 3um: needs --gear FILE"),
])
def test_point_backlash_mistakes_are_one_line(capsys, argv, message):
    assert_one_line_error(capsys, argv, message)


@pytest.mark.parametrize("argv, message", [
    (["point", "--gear", "PAIR", "--speed-rpm", "abc"], "--speed-rpm: expected a number, got 'abc'"),
    (["point", "--speed-rpm", "3000"], "--speed-rpm needs --gear"),
    (["point", "--gear", "PAIR", "--speed-rpm", "3000", "--omega", "1.2"], "exclude each other"),
    (["point", "--gear", "nope.toml"], "--gear: no such file 'nope.toml'"),
    (["point", "--gear", "/tmp"], "--gear '/tmp': cannot read it"),
    (["point", "--gear", "PAIR", "--speed-rpm", "99000"], "--speed-rpm: the speed gives Omega"),
    (["convert"], "convert: --gear FILE is required"),
    (["diagram", "--gear", "PAIR", "--speed-rpm", "5000:3000"], "--speed-rpm: need START < STOP"),
])
def test_cli_mistakes_are_one_line(capsys, argv, message):
    assert_one_line_error(capsys, argv, message)


def assert_one_line_error(capsys, argv, message):
    """``geardyn ARGV`` (PAIR: the example file) exits 2 with one line naming ``message``."""
    argv = [str(PAIR) if a == "PAIR" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("geardyn: error: ") and message in err and err.count("\n") == 1


def test_diagram_speed_range_in_rpm(capsys, tmp_path):
    argv = ["diagram", "--gear", str(PAIR), "--speed-rpm", "2500:2900", "--b", "0.1", "--brute", "0",
            "--json", "--plot", str(tmp_path / "d.png")]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    sc = read_pair(PAIR).scales()
    assert out["parameter"] == "omega"
    assert out["range"] == pytest.approx([sc.omega(2500), sc.omega(2900)], rel=1e-15)
    rpm = out["physical"]["speed_rpm"]
    assert rpm["range"] == pytest.approx([2500, 2900], rel=1e-14)
    for branch, speeds in zip(out["branches"], rpm["branches"]):
        assert speeds == pytest.approx([sc.speed_rpm(w) for w in branch["values"]], rel=1e-15)
    assert out["physical"]["scales"] == pytest.approx(sc.as_dict(), rel=1e-15)


def test_physical_results_do_not_depend_on_the_length_scale(capsys):
    """L is a choice of units: the DTE in metres and the force in newtons must not change with it."""
    records = []
    for length in ("35 um", None, "1 mm"):
        pair = pair_from_mapping(gear_file(**{"scale.length": length}))
        params = pair.params(4186.0)
        records.append(physical_record(pair.scales(), params, find_attractor(params).metrics))
    for rec in records[1:]:
        for key in ("speed_rpm", "mesh_frequency_hz", "dte_rms_m", "dte_min_m", "dte_max_m",
                    "max_mesh_force_n", "static_mesh_force_n"):
            assert rec[key] == pytest.approx(records[0][key], rel=1e-8), key


def test_point_prints_an_si_table(capsys):
    assert main(["point", "--gear", str(PAIR), "--speed-rpm", "3439", "--b", "0.1", "--json"]) == 0
    ph = json.loads(capsys.readouterr().out)["physical"]
    assert main(["point", "--gear", str(PAIR), "--speed-rpm", "3439", "--b", "0.1"]) == 0
    text = capsys.readouterr().out.split("in SI units")[1]
    assert f"static mesh force     {ph['static_mesh_force_n'] / 1e3:.4f} kN" in text
    assert (f"peak mesh force       {ph['max_mesh_force_n'] / 1e3:.4f} kN   "
            f"(K_v = peak / static = {ph['kv']:.4f})") in text
    assert f"peak to peak {ph['dte_pp_m'] * 1e6:.4g} µm, RMS {ph['dte_rms_m'] * 1e6:.4g} µm" in text
    assert "pitch-line velocity 21.61 m/s" in text
