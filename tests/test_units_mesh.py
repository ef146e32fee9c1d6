"""Mesh stiffness from the geometry: contact ratio, ISO 6336-1 factors, the waveform and its harmonics.

Every reference value is worked by hand in the comment beside it (or is a
published one), not taken from the code under test.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from geardyn.physical import meshstiffness as ms
from geardyn.errors import ParameterError
from geardyn.physical.meshstiffness import MeshGeometry

DEG = math.pi / 180


def test_contact_ratio_of_a_standard_pair_by_hand():
    # z1 = z2 = 20, m = 1, alpha = 20 deg, addendum 1:
    # r_a = 11, r_b = 10 cos 20 = 9.396926, sqrt(11^2 - 9.396926^2) = sqrt(32.6978) = 5.718197;
    # a sin(alpha) = 20 x 0.342020 = 6.840403; p_b = pi cos 20 = 2.952131;
    # eps = (2 x 5.718197 - 6.840403) / 2.952131 = 1.556838 (the textbook 1.557).
    g = MeshGeometry(20, 20, module=1e-3, face_width=0.01)
    assert ms.contact_ratio(g) == pytest.approx((2 * 5.718197 - 6.840403) / 2.952131, rel=1e-6)
    assert ms.contact_ratio(g) == pytest.approx(1.557, abs=5e-4)
    assert ms.overlap_ratio(g) == 0.0


def test_shifted_pair_against_the_published_worked_example():
    # The KHK technical reference's profile-shifted pair: m = 3 mm, 20 deg, z = 12 / 24,
    # x = 0.6 / 0.36: inv(alpha_w) = 0.034316, alpha_w = 26.0886 deg, a = 56.4999 mm.
    g = MeshGeometry(12, 24, module=3e-3, face_width=0.03, shift1=0.6, shift2=0.36)
    assert ms._inv(g.working_pressure_angle) == pytest.approx(0.034316, abs=1e-6)
    assert g.working_pressure_angle / DEG == pytest.approx(26.0886, abs=1e-4)
    assert g.centre_distance == pytest.approx(56.4999e-3, abs=1e-7)
    # tips without shortening: d_a = 36 + 6 x 1.6 = 45.6 mm, 72 + 6 x 1.36 = 80.16 mm;
    # d_b = 33.8289 / 67.6579 mm; legs sqrt(d_a^2 - d_b^2) / 2 = 15.28858 / 21.49441 mm;
    # a_w sin(alpha_w) = 56.49987 x 0.439761 = 24.84638 mm; p_b = 3 pi cos 20 = 8.856394 mm:
    # eps = (15.28858 + 21.49441 - 24.84638) / 8.856394 = 1.347796.
    assert (g.tip_diameter(1), g.tip_diameter(2)) == pytest.approx((45.6e-3, 80.16e-3), rel=1e-12)
    assert ms.contact_ratio(g) == pytest.approx((15.28858 + 21.49441 - 24.84638) / 8.856394, rel=1e-6)
    # a given tip diameter is used as it is: a 44 mm pinion tip shortens the path
    # to sqrt(44^2 - 33.82893^2) / 2 = 14.06772 mm
    short = ms.replace(g, tip_diameter1=44e-3)
    assert ms.contact_ratio(short) == pytest.approx((14.06772 + 21.49441 - 24.84638) / 8.856394, rel=1e-6)


def test_helical_transverse_geometry_by_hand():
    # beta = 15 deg: m_t = 2 / cos 15 = 2.070552 mm, alpha_t = atan(tan 20 / cos 15) = 20.646896 deg;
    # eps_beta = b sin(beta) / (pi m_n) = 40 x 0.258819 / (2 pi) = 1.647693
    g = MeshGeometry(30, 60, module=2e-3, face_width=0.04, helix_angle=15 * DEG)
    assert g.transverse_module == pytest.approx(2.070552e-3, rel=1e-6)
    assert g.transverse_pressure_angle / DEG == pytest.approx(20.646896, abs=1e-6)
    assert ms.overlap_ratio(g) == pytest.approx(1.647693, rel=1e-6)


def test_interference_and_no_continuous_contact_are_refused():
    with pytest.raises(ParameterError, match="interference"):
        ms.contact_ratio(MeshGeometry(8, 60, module=2e-3, face_width=0.02))
    with pytest.raises(ParameterError, match="contact ratio is"):
        ms.contact_ratio(MeshGeometry(30, 60, module=2e-3, face_width=0.02, addendum=0.4))


# -- ISO 6336-1 factors, each against a value worked by hand --------------------------------
STD = MeshGeometry(30, 60, module=2e-3, face_width=0.04)
# q' = 0.04723 + 0.15551 / 30 + 0.25791 / 60 = 0.0567122 mm um / N: 1/q' = 17.63290
# c' = 17.63290 x 0.8 x 0.975 = 13.75366 N/(mm um)
C_STD = 13.75366


def test_single_stiffness_of_a_standard_pair():
    assert ms.flexibility(STD) == pytest.approx(0.0567122, rel=1e-6)
    assert ms.single_stiffness(STD) == pytest.approx(C_STD, rel=1e-6)
    assert ms.basic_rack_factor(STD) == pytest.approx(0.975, rel=1e-15)


def test_webbed_blank_factor():
    # b_s / b = 20 / 40 = 0.5, s_R / m_n = 6 / 2 = 3: C_R = 1 + ln 0.5 / (5 e^0.6)
    # = 1 - 0.693147 / 9.110594 = 0.923919
    g = ms.replace(STD, web_thickness2=0.02, rim_thickness2=0.006)
    assert ms.blank_factor(g) == pytest.approx(0.923919, rel=1e-6)
    assert ms.single_stiffness(g) == pytest.approx(C_STD * 0.923919, rel=2e-6)
    # ISO's limits: a 4 mm web (b_s/b = 0.1) counts as 0.2; a 1 mm rim (s_R/m_n = 0.5) as 1:
    # 1 + ln 0.2 / (5 e^0.2) = 1 - 1.609438 / 6.107014 = 0.736461
    thin = ms.replace(STD, web_thickness1=0.004, rim_thickness1=0.001)
    assert ms.blank_factor(thin) == pytest.approx(0.736461, rel=1e-6)
    with pytest.raises(ParameterError, match="needs both"):
        ms.replace(STD, web_thickness1=0.01)


def test_material_factor():
    # steel 206 GPa on grey cast iron 126 GPa: E = 2 x 206 x 126 / 332 = 156.3614 GPa, ratio 0.759036
    g = ms.replace(STD, youngs_modulus2=126e9)
    assert ms.material_factor(g) == pytest.approx(0.759036, rel=1e-6)
    assert ms.single_stiffness(g) == pytest.approx(C_STD * 0.759036, rel=2e-6)


def test_light_load_factor():
    # 50 N/mm: (50 / 100)^0.25 = 0.840896; at and above 100 N/mm: 1
    assert ms.single_stiffness(STD, line_load=50e3) == pytest.approx(C_STD * 0.840896, rel=2e-6)
    assert ms.single_stiffness(STD, line_load=100e3) == ms.single_stiffness(STD)
    assert ms.single_stiffness(STD, line_load=300e3) == ms.single_stiffness(STD)


def test_helix_angle_and_profile_shift_in_q():
    # beta = 15 deg: beta_b = atan(tan 15 cos 20.646896) = 14.076095 deg;
    # z_n = z / (cos^2 beta_b cos beta) = 30 / (0.940849 x 0.965926) = 33.01092, 66.02185;
    # q' = 0.04723 + 0.15551 / 33.01092 + 0.25791 / 66.02185 = 0.0558473; c' = 0.78 cos 15 / q' = 13.49075
    g = ms.replace(STD, helix_angle=15 * DEG)
    assert ms.virtual_teeth(g, 1) == pytest.approx(33.01092, rel=1e-6)
    assert ms.single_stiffness(g) == pytest.approx(13.49075, rel=1e-6)
    # x1 = 0.3, x2 = -0.3: q' += -0.00635 x 0.3 - 0.11654 x 0.3 / 30 - 0.00193 x (-0.3)
    #   - 0.24188 x (-0.3) / 60 + 0.00529 x 0.09 + 0.00182 x 0.09 = -0.0006421; q' = 0.0560701
    s = ms.replace(STD, shift1=0.3, shift2=-0.3)
    assert ms.flexibility(s) == pytest.approx(0.0560701, rel=1e-6)
    # basic rack: dedendum 1.4 m, 25 deg: C_B = (1 + 0.5 (1.2 - 1.4)) (1 - 0.02 (20 - 25)) = 0.9 x 1.1 = 0.99
    assert ms.basic_rack_factor(ms.replace(STD, dedendum=1.4, pressure_angle=25 * DEG)) == pytest.approx(0.99)


def test_c_gamma_is_isos_formula():
    eps = ms.contact_ratio(STD)
    assert ms.mesh_stiffness_per_width(STD) == pytest.approx(C_STD * (0.75 * eps + 0.25), rel=1e-6)
    assert ms.mesh_stiffness(STD) == pytest.approx(ms.mesh_stiffness_per_width(STD) * 1e9 * 0.04, rel=1e-15)


# -- the waveform ----------------------------------------------------------------------------
@pytest.mark.parametrize("g", [STD, MeshGeometry(20, 40, 3e-3, 0.03), MeshGeometry(25, 30, 2e-3, 0.05, shift1=0.4),
                               ms.replace(STD, helix_angle=8 * DEG),
                               ms.replace(STD, web_thickness2=0.02, rim_thickness2=0.006)])
def test_waveform_mean_is_c_gamma_alpha(g):
    k = ms.stiffness_waveform
    # the waveform jumps (spur) or kinks (helical) where a pair enters or leaves: integrate between those points
    breaks = np.unique(np.r_[ms.breakpoints(g), 0.0, 1.0])
    mean = sum(quad(lambda u: float(k(g, u)), a, b, epsabs=0)[0] for a, b in zip(breaks, breaks[1:]))
    assert mean == pytest.approx(ms.mesh_stiffness(g), rel=1e-12)


def test_waveform_shape_worked_by_hand():
    # docs/physical.md section 6: one pair c(s) = c' b (1 - a (2 s/eps - 1)^2), a = 0.75 (1 - 1/eps).
    # At t = 0 (middle of the double zone) the pairs are at s = (eps -+ 1) / 2, 2 s / eps - 1 = -+1/eps:
    #   k(0) = c' b (2 - 2 a / eps^2);
    # half a cycle later one pair is at mid-path s = eps/2: k(1/2) = c' b, ISO's single stiffness;
    # just after a pair enters (s = 0 and s = 1): k = c' b [(1 - a) + 1 - a (2/eps - 1)^2].
    eps = ms.contact_ratio(STD)          # 1.719114 for 30/60
    a = 0.75 * (1 - 1 / eps)
    cb = C_STD * 1e9 * 0.04
    k = ms.stiffness_waveform
    assert float(k(STD, 0.0)) == pytest.approx(cb * (2 - 2 * a / eps ** 2), rel=1e-6)
    assert float(k(STD, 0.5)) == pytest.approx(cb, rel=1e-6)
    entry = -ms.cycle_origin(eps) + 1e-12
    assert float(k(STD, entry)) == pytest.approx(cb * ((1 - a) + 1 - a * (2 / eps - 1) ** 2), rel=1e-6)
    # the waveform repeats every mesh cycle and is symmetric about t = 0
    u = np.linspace(-0.5, 0.5, 101)
    np.testing.assert_allclose(k(STD, u), k(STD, -u), rtol=1e-13)
    np.testing.assert_allclose(k(STD, u), k(STD, u + 3.0), rtol=1e-12)


def test_harmonics_against_direct_fourier_integrals():
    g = STD
    eps = ms.contact_ratio(g)
    alpha, phi = ms.stiffness_harmonics(g, 6)
    km = ms.mesh_stiffness(g)
    breaks = np.unique(np.r_[ms.breakpoints(g), 0.0, 1.0])
    # the jumps are where a pair enters and leaves the path, found here from the contact ratio
    u0 = (eps - 1) / 2
    np.testing.assert_allclose(ms.breakpoints(g), sorted([(-u0) % 1.0, (eps - 1 - u0) % 1.0]), rtol=1e-14)
    for j in range(1, 7):
        def integrand(u, j=j, trig=math.cos):
            return float(ms.stiffness_waveform(g, u)) / km * trig(2 * math.pi * j * u)
        c = 2 * sum(quad(integrand, lo, hi, limit=200)[0] for lo, hi in zip(breaks, breaks[1:]))
        s = 2 * sum(quad(lambda u, j=j: integrand(u, j, math.sin), lo, hi, limit=200)[0]
                    for lo, hi in zip(breaks, breaks[1:]))
        assert alpha[j - 1] * math.cos(phi[j - 1]) == pytest.approx(c, abs=1e-9), j
        assert abs(s) < 1e-9            # even about t = 0: phases 0 or pi only
    # Parseval: the truncation error falls as harmonics are added, and matches the residual computed directly
    def residual(u):
        series = 1 + sum(a_ * np.cos(2 * np.pi * (j + 1) * u + p_) for j, (a_, p_) in enumerate(zip(alpha, phi)))
        return (float(ms.stiffness_waveform(g, u)) / km - series) ** 2
    direct = math.sqrt(sum(quad(residual, lo, hi, limit=200)[0] for lo, hi in zip(breaks, breaks[1:])))
    assert ms.truncation_error(g, 6) == pytest.approx(direct, rel=1e-8)
    assert ms.truncation_error(g, 20) < ms.truncation_error(g, 6)


def test_default_harmonic_count_keeps_every_harmonic_above_one_percent():
    n = ms.harmonic_count(STD)
    amp = np.abs(ms._coefficients(STD, 4 * ms.MAX_HARMONICS))
    assert amp[n - 1] >= 0.01 and (amp[n:] < 0.01).all()
    alpha, _ = ms.stiffness_harmonics(STD)
    assert len(alpha) == n
    # helical teeth: the face average smooths the waveform (sinc(j eps_beta)), fewer harmonics
    assert ms.harmonic_count(ms.replace(STD, helix_angle=15 * DEG)) < n
    with pytest.raises(ParameterError, match="stiffness_harmonics = 0"):
        ms.stiffness_harmonics(STD, 0)


def test_helical_waveform_is_the_spur_one_averaged_over_the_face():
    g = ms.replace(STD, helix_angle=15 * DEG)
    spur = ms.replace(STD, module=g.transverse_module, pressure_angle=g.transverse_pressure_angle,
                      tip_diameter1=g.tip_diameter(1), tip_diameter2=g.tip_diameter(2))
    eps_b, ratio = ms.overlap_ratio(g), ms.mesh_stiffness(g) / ms.mesh_stiffness(spur)
    breaks = np.unique(np.r_[ms.breakpoints(spur), ms.breakpoints(spur) + 1, ms.breakpoints(spur) - 1])
    for t in (0.0, 0.13, 0.5):
        lo, hi = t - eps_b / 2, t + eps_b / 2
        edges = np.r_[lo, breaks[(breaks > lo) & (breaks < hi)], hi]
        avg = sum(quad(lambda u: float(ms.stiffness_waveform(spur, u)), a, b)[0]
                  for a, b in zip(edges, edges[1:])) / eps_b
        assert float(ms.stiffness_waveform(g, t)) == pytest.approx(avg * ratio, rel=1e-10)


def test_helical_harmonics_are_the_spur_ones_times_the_face_sinc():
    g = ms.replace(STD, helix_angle=15 * DEG)
    # a spur pair with the same transverse geometry (module, pressure angle, tips) ...
    spur = ms.replace(STD, module=g.transverse_module, pressure_angle=g.transverse_pressure_angle,
                      tip_diameter1=g.tip_diameter(1), tip_diameter2=g.tip_diameter(2))
    assert ms.contact_ratio(spur) == pytest.approx(ms.contact_ratio(g), rel=1e-14)
    # ... has the same harmonics before the face average, which multiplies each by sin(pi j eps_b) / (pi j eps_b)
    eps_b = ms.overlap_ratio(g)
    a_h, a_s = ms._coefficients(g, 5), ms._coefficients(spur, 5)
    j = np.arange(1, 6)
    np.testing.assert_allclose(a_h, a_s * np.sin(np.pi * j * eps_b) / (np.pi * j * eps_b), rtol=1e-9, atol=1e-14)


def test_the_last_default_harmonic_still_moves_the_answer():
    """docs/physical.md, "What the harmonics cost": the geometry's 21 harmonics of the example pair
    cost five times the steps of one, but none can be dropped at the solver's accuracy: without
    only the 21st (1.2 % of k_m) the DLC of the 1/1 orbit at 3439 rpm moves by about 0.015."""
    import tomllib
    from pathlib import Path

    from geardyn import find_attractor
    from geardyn.physical.gearfile import pair_from_mapping

    data = tomllib.loads((Path(__file__).resolve().parent.parent / "examples" / "pair.toml").read_text())
    del data["mesh"]["stiffness_variation"]
    p = pair_from_mapping(data).params(speed_rpm=3439)
    assert len(p.alpha) == 21 and p.alpha[-1] == pytest.approx(0.0116, abs=5e-5)
    full = find_attractor(p)
    cut = find_attractor(p.replace(alpha=p.alpha[:-1], phi=p.phi[:-1]))
    assert full.label == cut.label == "1/1"
    assert 5e-3 < abs(full.metrics.dlc - cut.metrics.dlc) < 5e-2
