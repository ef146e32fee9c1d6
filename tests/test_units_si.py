"""The dimensional equations integrated in SI units agree with geardyn mapped back.

The equations of motion of docs/physical.md are written out here in metres,
newtons and seconds, independently of the package, and integrated with
scipy's solve_ivp (DOP853, every contact change a terminal event so that no
step straddles a kink). Started from geardyn's periodic orbit (section point
mapped to SI), the SI trajectory must come back to it after whole periods,
and its DTE extremes and RMS (metres) and elastic mesh-force maximum
(newtons) must equal geardyn's dimensionless metrics mapped back through the
scales, at a no-impact, a single-sided and a double-sided operating point.
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from geardyn.analyses.attractor import find_attractor
from geardyn.physical.gearpair import GearPair
from geardyn.physical.gearfile import read_pair
from geardyn.cli.physical import physical_record

PAIR = Path(__file__).parents[1] / "examples" / "pair.toml"


def dead_zone(x, b):
    return x - b if x > b else (x + b if x < -b else 0.0)


class SIModel:
    """m1 y1'' = -F_b1 - c_b1 y1' - k_b1 f(y1) - F_h, m2 y2'' = F_b2 - ... + F_h,
    y3'' = (F_m - F_h)/m_e - e'' + y1'' - y2'', F_h = c_m y3' + k_m k(t) f(y3, b_h).

    State (y1, y1', y2, y2', y3, y3', integral of y3^2, integral of y3).
    """

    def __init__(self, pair: GearPair, speed_rpm: float):
        p, g, m = pair.pinion, pair.gear, pair.mesh
        self.pair, self.p, self.g, self.m = pair, p, g, m
        self.me = 1.0 / (p.base_radius ** 2 / p.inertia + g.base_radius ** 2 / g.inertia)
        self.wh = p.teeth * 2 * np.pi * speed_rpm / 60.0
        self.Fm = pair.torque / p.base_radius
        self.j_k = np.arange(1, len(m.stiffness_variation) + 1)
        self.j_e = np.arange(1, len(m.error_amplitude) + 1)

    def k(self, t):
        m = self.m
        return 1.0 + np.sum(np.multiply(m.stiffness_variation, np.cos(self.j_k * self.wh * t + m.stiffness_phase)))

    def dk(self, t):
        m = self.m
        return -np.sum(np.multiply(m.stiffness_variation, self.j_k * self.wh
                                   * np.sin(self.j_k * self.wh * t + m.stiffness_phase)))

    def e_dd(self, t):
        m = self.m
        w = self.j_e * self.wh
        return -np.sum(np.multiply(m.error_amplitude, w ** 2 * np.cos(w * t + m.error_phase)))

    def elastic_force(self, t, y3):
        return self.m.stiffness * self.k(t) * dead_zone(y3, self.m.backlash)

    def rhs(self, t, y):
        p, g, m = self.p, self.g, self.m
        Fh = m.damping * y[5] + self.elastic_force(t, y[4])
        a1 = (-p.bearing_preload - p.bearing_damping * y[1]
              - p.bearing_stiffness * dead_zone(y[0], p.bearing_clearance) - Fh) / p.mass
        a2 = (g.bearing_preload - g.bearing_damping * y[3]
              - g.bearing_stiffness * dead_zone(y[2], g.bearing_clearance) + Fh) / g.mass
        a3 = (self.Fm - Fh) / self.me - self.e_dd(t) + a1 - a2
        return [y[1], a1, y[3], a2, y[5], a3, y[4] ** 2, y[4]]

    @staticmethod
    def _level(level):
        """A terminal event at y3 = level: leaving the contact region ends the segment."""
        def event(t, y):
            return y[4] - level
        event.terminal = True
        return event

    def run(self, y0, t0, t1, scale):
        """Integrate [t0, t1]; return the end state and the located DTE and force extrema."""
        b = self.m.backlash
        atol = 1e-13 * np.array([scale[0], scale[0] * scale[1]] * 3 + [scale[0] ** 2 / scale[1], scale[0] / scale[1]])
        y, t = np.array(y0, float), t0
        dte, force = [y[4]], [abs(self.elastic_force(t, y[4]))]
        while t < t1:
            side = 1 if y[4] > b else (-1 if y[4] < -b else 0)
            events = [self._level(b), self._level(-b), lambda tt, yy: yy[5]]   # DTE extrema
            if side:   # extrema of the elastic force k(t) (y3 -+ b) while in contact
                events.append(lambda tt, yy, s=side: self.dk(tt) * (yy[4] - s * b) + self.k(tt) * yy[5])
            sol = solve_ivp(self.rhs, (t, t1), y, method="DOP853", rtol=1e-13, atol=atol,
                            events=events)
            assert sol.status >= 0, sol.message
            dte += [float(v[4]) for v in sol.y_events[2]]
            if side:
                force += [abs(self.elastic_force(tt, v[4])) for tt, v in zip(sol.t_events[3], sol.y_events[3])]
            t, y = sol.t[-1], sol.y[:, -1].copy()
            if sol.status == 1:   # on a crossing: step just past it, into the next region
                t_next = t + 1e-9 * (t1 - t0)
                y = y + (t_next - t) * np.asarray(self.rhs(t, y))
                t = t_next
            dte.append(y[4])
        return y, np.array(dte), np.array(force)


@pytest.mark.parametrize("speed_rpm, b_um, impact", [
    (2990.0, 3.5, 0),      # Omega ~ 1.0, b = 0.1: teeth always in contact
    (4186.0, 3.5, 1),      # Omega ~ 1.4: single-sided impact
    (3439.0, 3.5, 2),      # Omega ~ 1.15: back-flank hits
])
def test_si_integration_matches_dimensionless_run(speed_rpm, b_um, impact):
    pair = read_pair(PAIR)
    pair = pair.replace(mesh=dataclasses.replace(pair.mesh, backlash=b_um * 1e-6))
    params = pair.params(speed_rpm)
    att = find_attractor(params)
    assert att.period == 1 and att.metrics.impact == impact
    sc = pair.scales()
    L, wn = sc.length, sc.omega_n
    x = att.state
    y0 = np.array([x[0] * L, x[1] * L * wn, x[2] * L, x[3] * L * wn, x[4] * L, x[5] * L * wn, 0.0, 0.0])
    model = SIModel(pair, speed_rpm)
    T = 2 * np.pi / model.wh
    assert np.isclose(T, params.period / wn, rtol=1e-14)
    settle, window = 3, 2
    y_start, _, _ = model.run(y0, 0.0, settle * T, (L, wn))
    y_end, dte, force = model.run(np.r_[y_start[:6], 0.0, 0.0], settle * T, (settle + window) * T, (L, wn))
    # the same periodic orbit: SI section points at whole periods equal geardyn's, mapped
    for y in (y_start, y_end):
        np.testing.assert_allclose(y[:6:2] / L, x[::2], rtol=0, atol=1e-8)
        np.testing.assert_allclose(y[1:6:2] / (L * wn), x[1::2], rtol=0, atol=1e-8)
    phys = physical_record(sc, params, att.metrics)
    rms = np.sqrt(y_end[6] / (window * T))
    assert rms == pytest.approx(phys["dte_rms_total_m"], rel=1e-8)
    assert dte.min() == pytest.approx(phys["dte_min_m"], rel=1e-8)
    assert dte.max() == pytest.approx(phys["dte_max_m"], rel=1e-8)
    assert force.max() == pytest.approx(phys["max_mesh_force_n"], rel=1e-8)
    assert force.max() / (pair.torque / pair.pinion.base_radius) == pytest.approx(phys["kv"], rel=1e-8)
    mean = y_end[7] / (window * T)
    assert mean == pytest.approx(phys["dte_mean_m"], rel=1e-8)
    assert dte.max() - dte.min() == pytest.approx(phys["dte_pp_m"], rel=1e-8)
    assert np.sqrt(rms ** 2 - mean ** 2) == pytest.approx(phys["dte_rms_m"], rel=1e-7)
    assert phys["static_mesh_force_n"] == pytest.approx(pair.torque / pair.pinion.base_radius, rel=1e-14)
