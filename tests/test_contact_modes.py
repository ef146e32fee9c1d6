"""The undamped natural modes in contact (`geardyn.numerics.modes`) and what `geardyn convert` says
of them, checked against the equations of docs/model.md solved here without the model's field (a
cubic's roots, a quadratic's), against a train's assembled K and M, and in the limits where the
answer is known (sdof: exactly omega_n; stiff bearings: the mesh mode tends to omega_n)."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from geardyn import GearParams, SdofParams, ShaftParams, models
from geardyn.cli import main
from geardyn.numerics.modes import contact_modes
from geardyn.physical.derived import derived
from geardyn.physical.gearfile import read_pair

EXAMPLES = Path(__file__).parents[1] / "examples"
PAIR = EXAMPLES / "pair.toml"


def _pair_modes_by_hand(p: GearParams):
    """Squared frequencies and shapes (x1, x3, x5) of docs/model.md's equations, undamped, k = 1, in
    contact: x1'' + k11 x1 + k13 x5 = 0, x3'' + k22 x3 - k23 x5 = 0, x5'' + x5 - x1'' + x3'' = 0.

    det(K - lam M) = (k11 - lam) ((k22 - lam)(1 - lam) - k23 lam) - k13 lam (k22 - lam), a cubic in
    lam = w^2; the shape of a root from the first two rows with x5 = 1."""
    P = np.polynomial.Polynomial
    lam = P([0, 1])
    det = (p.k11 - lam) * ((p.k22 - lam) * (1 - lam) - p.k23 * lam) - p.k13 * lam * (p.k22 - lam)
    roots = np.sort(det.roots().real)
    shapes = np.array([[-p.k13 / (p.k11 - r), p.k23 / (p.k22 - r), 1.0] for r in roots]).T
    return roots, shapes


def _mesh_energy_by_hand(p: GearParams, shape) -> float:
    """The mesh's share of the strain energy (units m_e w_n^2 L^2): the bearing springs store
    k_b y^2 / 2 = (k11 / k13) x1^2 / 2 (k13 = m_e / m_1), (k22 / k23) x3^2 / 2, the mesh x5^2 / 2."""
    x1, x3, x5 = shape
    return x5 ** 2 / (p.k11 / p.k13 * x1 ** 2 + p.k22 / p.k23 * x3 ** 2 + x5 ** 2)


def test_the_pairs_modes_are_the_roots_of_the_cubic_of_its_equations():
    p = read_pair(PAIR).params(4000)
    assert (p.k11, p.k22, p.k13, p.k23) == pytest.approx((0.567, 0.189, 0.276, 0.092), abs=5e-4)
    m = contact_modes(p)
    lam, shapes = _pair_modes_by_hand(p)
    np.testing.assert_allclose(m.frequencies ** 2, lam, rtol=1e-12)
    np.testing.assert_allclose(m.frequencies, (0.409, 0.644, 1.241), atol=5e-4)
    assert m.coordinates == ("x1", "x3", "x5") and m.surfaces == ("bearing 1", "bearing 2", "mesh")
    for k in range(3):        # the same shape, up to its scale
        ref = shapes[:, k] / shapes[np.argmax(np.abs(shapes[:, k])), k]
        np.testing.assert_allclose(m.shapes[:, k], ref, rtol=1e-9, atol=1e-12)
        assert m.energy[2, k] == pytest.approx(_mesh_energy_by_hand(p, shapes[:, k]), rel=1e-9)
    np.testing.assert_allclose(m.energy.sum(axis=0), 1.0, rtol=1e-12)   # every spring is a surface's
    assert m.dominated_by(2) == 2 and m.energy[2, 2] > 0.8          # the top mode is the mesh's


def test_a_bearing_clearance_is_closed_and_the_damping_dropped():
    p = read_pair(PAIR).params(4000)
    ref = contact_modes(p).frequencies
    for q in (p.replace(b1=0.3, b2=0.2), p.replace(z11=0.3, z22=0.0, z13=0.2, z33=0.4)):
        np.testing.assert_allclose(contact_modes(q).frequencies, ref, rtol=1e-13)


def test_stiff_bearings_leave_the_mesh_mode_at_omega_n():
    p = read_pair(PAIR).params(4000)
    gaps, shares = [], []
    for scale in (1e2, 1e4, 1e6):
        m = contact_modes(p.replace(k11=scale * p.k11, k22=scale * p.k22))
        mesh = m.dominated_by(2)
        gaps.append(abs(m.frequencies[mesh] - 1.0))
        shares.append(m.energy[2, mesh])
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 1e-6
    assert 0.98 < shares[0] < shares[1] < shares[2] and shares[2] > 1 - 1e-6
    # the same in SI: bearings 500 times stiffer (1e12 N/m) put the mesh mode within 0.1 % of 2990 Hz
    pair = read_pair(PAIR)
    stiff = pair.replace(pinion=dataclasses.replace(pair.pinion, bearing_stiffness=1e12),
                         gear=dataclasses.replace(pair.gear, bearing_stiffness=1e12))
    d = derived(stiff)
    cm = d["contact_modes"]
    f_mesh = cm["frequency_hz"][cm["mesh_mode"] - 1]
    assert d["natural_frequency_rigid_bearings_hz"] == pytest.approx(2990.18, abs=0.01)
    assert f_mesh == pytest.approx(d["natural_frequency_rigid_bearings_hz"], rel=1e-3)
    assert f_mesh != pytest.approx(d["natural_frequency_rigid_bearings_hz"], rel=1e-6)


@pytest.mark.parametrize("alpha", [(), (0.2,), (0.3, 0.1, 0.05)])
def test_the_sdof_models_one_mode_is_omega_n(alpha):
    m = contact_modes(SdofParams(alpha=alpha, phi=(0.4,) * len(alpha), omega=1.37))
    assert m.frequencies == pytest.approx([1.0], rel=1e-14)
    assert m.energy[0, 0] == pytest.approx(1.0, rel=1e-14) and m.shapes[0, 0] == 1.0


def test_the_shaft_models_modes_solve_its_quadratic():
    # undamped, k = 1, in contact: q'' = -ws^2 q + gamma x, x'' = ws^2 q - x, so
    # lam^2 - (1 + ws^2) lam + ws^2 (1 - gamma) = 0
    for p in (ShaftParams(), ShaftParams(ws=1.3, gamma=0.2, zs=0.1)):
        s, disc = 1 + p.ws ** 2, math.sqrt((1 + p.ws ** 2) ** 2 - 4 * p.ws ** 2 * (1 - p.gamma))
        expect = np.sqrt([(s - disc) / 2, (s + disc) / 2])
        np.testing.assert_allclose(contact_modes(p).frequencies, expect, rtol=1e-13)
    np.testing.assert_allclose(contact_modes(ShaftParams()).frequencies, (0.33, 1.07), atol=5e-3)  # docs/models.md


def test_the_6_state_defaults_keep_the_decoupled_bearing_mode():
    # docs/model.md: k11 = k22, k13 = k23, ...: y1 + y2 obeys its own equation, w = sqrt(k11), no mesh motion
    p = GearParams()
    m = contact_modes(p)
    k = int(np.argmin(np.abs(m.frequencies - math.sqrt(p.k11))))
    assert m.frequencies[k] == pytest.approx(math.sqrt(p.k11), rel=1e-13)
    assert m.energy[2, k] == pytest.approx(0.0, abs=1e-13)
    lam, _ = _pair_modes_by_hand(p)
    np.testing.assert_allclose(m.frequencies ** 2, lam, rtol=1e-12)


def test_every_registered_model_has_its_modes():
    for model in models.registry():
        m = contact_modes(model.params_class())
        assert len(m.frequencies) * 2 == model.dimension and np.all(np.diff(m.frequencies) >= 0)
        assert np.all(m.frequencies > 0)


def _train(name):
    from geardyn.models import train as T
    from geardyn.physical.trainfile import Train
    a = T.assemble(Train.from_toml(EXAMPLES / name))
    return T, a, T.train_model(a).params_class()


@pytest.mark.parametrize("name", ["two_stage.toml", "pair_as_train.toml"])
def test_a_trains_modes_are_those_of_its_assembled_stiffness_and_mass(name):
    T, a, p = _train(name)
    m = contact_modes(p)
    hz = m.frequencies * a.omega_n / a.section / (2 * math.pi)    # the kernel's time unit is N1 / w_n
    np.testing.assert_allclose(hz, T.natural_modes(a).frequencies, rtol=1e-10)


def test_the_pair_and_the_pair_as_a_train_have_the_same_modes():
    """Two assemblies of one pair (the 6-state model's field, the train's K and M): one set of modes."""
    T, a, p = _train("pair_as_train.toml")
    d = derived(read_pair(PAIR))["contact_modes"]
    np.testing.assert_allclose(d["frequency_hz"], T.natural_modes(a).frequencies, rtol=1e-10)
    np.testing.assert_allclose(d["frequency_hz"], (1223.45, 1925.99, 3711.65), atol=0.01)
    np.testing.assert_allclose(d["strain_energy_share"]["mesh"], contact_modes(p).energy[0], rtol=1e-9)


# -- geardyn convert ---------------------------------------------------------------------------
def test_convert_names_the_rigid_bearing_frequency_and_lists_the_modes(capsys):
    assert main(["convert", "--gear", str(PAIR), "--speed-rpm", "4000"]) == 0
    text = capsys.readouterr().out
    assert "resonance (Omega = 1)" not in text and "natural frequency " not in text
    assert ("mesh mode, rigid bearings    2990.2 Hz = sqrt(k_m / m_e) / 2 pi (the frequency scale w_n; "
            "ISO n_E1's assumption); Omega = 1 at 2990.2 rpm") in text
    assert "ISO 6336-1 n_E1              2990.2 rpm   (ISO's resonance speed, rigid bearings as above)" in text
    assert ("natural frequencies of the model's linear system in contact (mean mesh stiffness k_m, every "
            "clearance closed, undamped)") in text
    rows = [line.split() for line in text.splitlines() if line.startswith("         ")
            and line.split()[0] in ("1", "2", "3")]
    assert [r[:4] for r in rows] == [["1", "1223.45", "0.4092", "1223.45"], ["2", "1925.99", "0.6441", "1925.99"],
                                     ["3", "3711.65", "1.2413", "3711.65"]]
    assert text.count("<- the mesh mode") == 1 and "85.2 %   mesh x5 +1.000" in text
    assert "omega_n / 2 pi               2990.18 Hz (the mesh mode if the bearings were rigid" in text


def test_convert_json_has_the_modes_with_their_units(capsys):
    assert main(["convert", "--gear", str(PAIR), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["derived"]
    assert "natural_frequency_hz" not in d and "resonance_speed_rpm" not in d
    cm = d["contact_modes"]
    assert set(cm) == {"system", "frequency_hz", "omega", "speed_rpm", "coordinates", "shapes",
                       "strain_energy_share", "mesh_mode", "mesh"}
    assert cm["mesh_mode"] == 3 and cm["mesh"] == "mesh"
    assert cm["coordinates"] == ["bearing 1 x1", "bearing 2 x3", "mesh x5"]
    # 60 teeth: the mesh frequency in Hz is the pinion speed in rpm
    np.testing.assert_allclose(cm["speed_rpm"], cm["frequency_hz"], rtol=1e-14)
    np.testing.assert_allclose(np.array(cm["omega"]) * d["natural_frequency_rigid_bearings_hz"],
                               cm["frequency_hz"], rtol=1e-14)
    assert d["omega_1_speed_rpm"] == pytest.approx(2990.18, abs=0.01)
