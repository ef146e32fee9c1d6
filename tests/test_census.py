"""Every attractor at a point: slow transients, census, basin fractions."""

import numpy as np

from geardyn.attractor import PERIODIC, find_attractor, static_equilibrium
from geardyn.integrate import flow
from geardyn.params import GearParams
from geardyn.sweep import MapOptions


def test_a_slow_transient_to_a_stable_p2_is_not_called_quasi_periodic():
    """Issue 10 item 4: at b = 0.025, Omega = 1.5 the map's search window (600 periods) ends
    before the trajectory settles on a P2 with max|mu| 0.966; the window looked 2/QP."""
    p = GearParams(b=0.025, omega=1.5)
    att = find_attractor(p, options=MapOptions().attractor_options())
    assert att.kind == PERIODIC and att.period == 2 and att.label == "2/2"
    assert abs(att.floquet.max_modulus - 0.966) < 1e-3
    m = att.metrics
    assert np.allclose([m.dc1, m.dc2, m.dlc], [0.072, 0.353, 5.68], atol=[1e-3, 1e-3, 1e-2])
    # plain integration, no Newton: 4000 periods from the static equilibrium end on that orbit
    end = flow(p, static_equilibrium(p), 4000).raise_on_failure().end
    orbit = flow(p, att.state, 2).strobe[:2]
    assert np.min(np.max(np.abs(orbit - end), axis=1)) < 1e-6
