"""Two exact sensitivity columns in one flow (the curves' corrector), in every model of the registry."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from geardyn import models
from geardyn.errors import GeardynError
from geardyn.models import train
from geardyn.numerics.integrate import DEFAULT_TOL, flow
from geardyn.physical.trainfile import Train

TWO_STAGE = Path(__file__).parents[1] / "examples" / "two_stage.toml"


def _model(name):
    return train.load(Train.from_toml(TWO_STAGE)) if name == "two-stage train" else models.get(name)


#: (Omega, b) where each model's motion crosses its switching surfaces (the test checks it)
CROSSING = {"gear6": (1.5, 0.1), "sdof": (1.2, 0.1), "shaft": (1.2, 0.1), "two-stage train": (1.3, None)}


def _on_the_attractor(model, name="gear6"):
    omega, b = CROSSING[name]
    p = model.params_class().replace(omega=omega)
    p = p if b is None else p.replace(b=b)
    x = np.asarray(model.static_equilibrium(p), dtype=float)
    return p, flow(p, x, 30).end       # after the transient: the flows cross the surfaces


@pytest.mark.parametrize("name", [*models.NAMES, "two-stage train"])
def test_two_sensitivity_columns_in_one_flow_are_the_single_flows_columns(name):
    """With the error controlled on the state alone the two-column flow takes the single flows'
    steps, so its state, monodromy and each column are theirs bit for bit; with the default
    control (every column, so other steps) they agree to the integration's accuracy."""
    model = _model(name)
    first, second = model.exact_sensitivity[:2]
    p, x = _on_the_attractor(model, name)
    for tol, exact in ((dataclasses.replace(DEFAULT_TOL, variational=False), True), (DEFAULT_TOL, False)):
        one = flow(p, x, 2, monodromy=True, sensitivity=first, tol=tol)
        two = flow(p, x, 2, monodromy=True, sensitivity=second, tol=tol)
        both = flow(p, x, 2, monodromy=True, sensitivity=(first, second), tol=tol)
        assert both.success and both.sensitivity.shape == (model.dimension, 2)
        pairs = ((both.sensitivity[:, 0], one.sensitivity), (both.sensitivity[:, 1], two.sensitivity),
                 (both.monodromy, two.monodromy), (both.end, two.end))
        for got, want in pairs:
            if exact:
                assert np.array_equal(got, want), name
            else:
                assert np.allclose(got, want, rtol=1e-8, atol=1e-9), (name, np.abs(got - want).max())
        assert np.min(np.max(np.abs(both.sensitivity), axis=0)) > 1e-3      # no column is empty
    assert flow(p, x, 2, max_events=50).crossings.total >= 2, name      # the flows cross surfaces


@pytest.mark.parametrize("sensitivity", [("b", "b"), ("b", "omega", "b"), ("b", "k11"), ("omega",)])
def test_a_pair_of_sensitivities_must_be_two_different_exact_ones(sensitivity):
    p, x = _on_the_attractor(models.get("gear6"))
    with pytest.raises(GeardynError, match="sensitivity must be one of"):
        flow(p, x, 1, sensitivity=sensitivity)
