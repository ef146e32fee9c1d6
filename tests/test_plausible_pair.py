"""Impossible gear pairs are refused, not computed (geardyn.physical.plausible).

A user trial (23/71 teeth, module 3, 30 mm face, 150 N m) found a torque in N mm, an
inertia in kg mm^2, a mass in g and a speed without its unit accepted silently; a train
file without [scale] length refused where a pair file defaults it; and a top-level key
reported as an unknown table.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import pytest

from geardyn.errors import ParameterError
from geardyn.physical.gearfile import pair_from_mapping
from geardyn.physical.trainfile import train_from_mapping

ROOT = Path(__file__).resolve().parents[1]
PAIR = ROOT / "examples" / "pair.toml"
PAIR_AS_TRAIN = ROOT / "examples" / "pair_as_train.toml"


def trial_pair(**changes) -> dict:
    """The trial's pair: examples/pair.toml with 23/71 teeth, module 3, 30 mm, 150 N m, 40 um, no [scale]."""
    data = tomllib.loads(PAIR.read_text())
    data["pinion"]["teeth"], data["gear"]["teeth"] = 23, 71
    data["mesh"].update(module="3 mm", face_width="30 mm", backlash="40 um")
    data["load"]["torque"] = "150 N m"
    del data["scale"]
    for key, value in changes.items():
        table, name = key.split(".")
        if value is None:
            data[table].pop(name, None)
        else:
            data.setdefault(table, {})[name] = value
    return data


def test_the_trial_pair_itself_is_accepted():
    pair = pair_from_mapping(trial_pair())
    p = pair.params(speed_rpm=6000)
    assert p.fm == pytest.approx(1.0)              # L is the static deflection
    assert pair.length == pytest.approx(7.469e-6, rel=1e-3)


def test_a_torque_in_n_mm_is_refused_by_the_static_deflection_against_the_module():
    pair = pair_from_mapping(trial_pair(**{"load.torque": 150000}))    # meant N mm
    with pytest.raises(ParameterError, match=r"load.torque = 150000 N m: gives a static mesh deflection "
                       r"F_m / k_m = 7469 um .* over 0.1 x the module 3 mm \(mesh.module\) = 300 um.* N mm"):
        pair.params(speed_rpm=6000)


def test_a_line_load_no_steel_tooth_carries_is_refused():
    # a very stiff mesh keeps the deflection small (1.5 um): the line load 4831 N/mm still refuses it
    pair = pair_from_mapping(trial_pair(**{"load.torque": "5000 N m", "mesh.stiffness": "1e11 N/m"}))
    with pytest.raises(ParameterError, match=r"load.torque = 5000 N m: gives a line load F_t / b = 4831 N/mm "
                       r"\(nominal root stress F_t / \(b m_n\) = 1610 N/mm\^2\), over the 3000 N/mm"):
        pair.params(speed_rpm=3000)
    pair_from_mapping(trial_pair(**{"load.torque": "1500 N m", "mesh.stiffness": "1e11 N/m"})).params(speed_rpm=3000)


def test_without_a_module_the_deflection_is_held_against_the_module_the_base_radius_gives():
    data = trial_pair(**{"mesh.module": None, "mesh.face_width": None, "mesh.stiffness": "6e8 N/m",
                         "pinion.base_radius": "32.42 mm", "gear.base_radius": "100.08 mm"})
    pair_from_mapping(data).params(speed_rpm=3000)
    data["load"]["torque"] = "150 kN m"
    with pytest.raises(ParameterError, match=r"load.torque = 150000 N m: .* module 3 mm \(estimated as "
                       r"2 r_b1 / \(z1 cos 20 deg\)\)"):
        pair_from_mapping(data).params(speed_rpm=3000)


def test_the_100_l_check_still_fires_with_a_given_length_scale():
    pair = pair_from_mapping(trial_pair(**{"load.torque": "400 N m", "scale.length": "0.01 um",
                                              "mesh.backlash": None, "mesh.error_amplitude": None}))
    with pytest.raises(ParameterError, match=r"load.torque: gives fm = "):
        pair.params(speed_rpm=3000)


@pytest.mark.parametrize("changes, match", [
    ({"pinion.inertia": "1.5e-3 kg mm^2"},
     r"pinion.mass = 10 kg and pinion.inertia = 1.5e-09 kg m\^2: radius of gyration sqrt\(I / m\) = 0.01225 mm "
     r"is 0.000327 x the tip radius 37.5 mm"),
    ({"pinion.mass": "3.5 g", "pinion.inertia": "1.5e-3 kg m^2"},
     r"pinion.mass = 0.0035 kg and pinion.inertia = 0.0015 kg m\^2: radius of gyration .* = 654.7 mm is 17.5 x"),
    ({"gear.mass": "30 g"}, r"gear.mass = 0.03 kg and gear.inertia = 0.13 kg m\^2: .* outside 0.05 .. 3 x"),
    ({"gear.inertia": None, "gear.mass": "3 g"}, r"gear.inertia = .* \(solid disc d = 213 mm, bore 0 mm\)"),
])
def test_a_radius_of_gyration_that_does_not_fit_the_wheel_is_refused_naming_both_keys(changes, match):
    with pytest.raises(ParameterError, match=match):
        pair_from_mapping(trial_pair(**changes))


def test_the_solid_disc_of_the_helpers_has_a_plausible_radius_of_gyration():
    pair_from_mapping(trial_pair(**{"pinion.mass": None, "pinion.inertia": None,
                                    "gear.mass": None, "gear.inertia": None}))


def test_a_speed_without_its_unit_is_refused_in_a_pair_and_a_train_file():
    with pytest.raises(ParameterError, match=r"load.speed = 9000: a speed needs its unit, e.g. '9000 rpm' "
                       r"\(a plain number would be 9000 rad/s = 85943.7 rpm\)"):
        pair_from_mapping(trial_pair(**{"load.speed": 9000}))
    assert pair_from_mapping(trial_pair(**{"load.speed": "3000 rpm"})).speed == pytest.approx(3000 * math.pi / 30)
    train = tomllib.loads(PAIR_AS_TRAIN.read_text())
    train["load"]["speed"] = 300.0
    with pytest.raises(ParameterError, match=r"load.speed = 300.0: a speed needs its unit"):
        train_from_mapping(train)


def test_a_pitch_line_velocity_no_gear_runs_at_is_refused():
    # a stiff mesh puts Omega = 10 far up, so that only the pitch-line velocity is left to refuse 40000 rpm
    # (and a length scale of its own: the automatic one, 0.05 um, would make the 40 um backlash b = 865)
    pair = pair_from_mapping(trial_pair(**{"mesh.stiffness": "1e11 N/m", "scale.length": "10 um"}))
    pair.params(speed_rpm=50000)                   # 181 m/s
    with pytest.raises(ParameterError, match=r"--speed-rpm = 60000 rpm: gives a pitch-line velocity 216.8 m/s "
                       r"\(at the reference radius d1 / 2 = 34.5 mm\), over the 200 m/s"):
        pair.params(speed_rpm=60000)
    fast = pair_from_mapping(trial_pair(**{"mesh.stiffness": "1e11 N/m", "load.speed": "60000 rpm",
                                              "scale.length": "10 um"}))
    with pytest.raises(ParameterError, match=r"load.speed = 60000 rpm: gives a pitch-line velocity"):
        fast.params()


def test_a_top_level_key_is_called_a_key_and_the_tables_are_listed():
    data = trial_pair()
    data["x"] = 1
    with pytest.raises(ParameterError, match=r"unknown top-level key x \(= 1\): a gear-pair file has only the "
                       r"tables \[pinion\], \[gear\], \[mesh\], \[load\], \[scale\], \[quality\] at its top level"):
        pair_from_mapping(data)
    data = trial_pair()
    data["load"] = 3
    with pytest.raises(ParameterError, match=r"\[load\] must be a table \(= 3\)"):
        pair_from_mapping(data)
    data = trial_pair()
    data["loads"] = {"torque": "1 N m"}
    with pytest.raises(ParameterError, match=r"unknown table \[loads\] \(known: \[pinion\]"):
        pair_from_mapping(data)


def test_a_train_file_defaults_its_length_scale_as_a_pair_file_does():
    data = tomllib.loads(PAIR_AS_TRAIN.read_text())
    given = train_from_mapping(copy.deepcopy(data)).length
    del data["scale"]
    train = train_from_mapping(data)
    pair = tomllib.loads(PAIR.read_text())
    del pair["scale"]
    assert train.length == pytest.approx(pair_from_mapping(pair).length, rel=1e-12)
    assert train.length != given
