"""One name per DTE quantity (geardyn.physical.results.dte_quantities): dte_rms is about the mean.

A user trial read ``dte_rms_m`` of ``point --json`` (43.9 um, the mean included) beside the
map store's ``dte_rms`` (16.0 um, about the mean) at the same point, and a DTE mean of
48 um that includes the 40 um half backlash.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from geardyn.cli import main
from geardyn.physical import results
from geardyn.physical.gearfile import read_pair

PAIR = Path(__file__).resolve().parents[1] / "examples" / "pair.toml"


def test_dte_quantities_by_hand():
    # x5 = 3 + cos(t): mean 3, RMS about the mean 1/sqrt(2), RMS with the mean sqrt(9.5)
    q = results.dte_quantities(rms=np.sqrt(9.5), mean=3.0, contact_min=2.0, contact_max=4.0,
                               length=1e-6, half_backlash=2.5e-6)
    assert set(q) == set(results.DTE_QUANTITIES)
    assert q["dte_rms"] == pytest.approx(np.sqrt(0.5) * 1e-6, rel=1e-14)
    assert q["dte_rms_total"] == pytest.approx(np.sqrt(9.5) * 1e-6, rel=1e-14)
    assert q["dte_pp"] == pytest.approx(2e-6, rel=1e-14)
    assert q["mesh_deflection_mean"] == pytest.approx(0.5e-6, rel=1e-12)     # the mean beyond b_h


def test_the_store_and_point_agree_on_what_each_dte_quantity_is(capsys):
    assert main(["point", "--gear", str(PAIR), "--speed-rpm", "3439", "--b", "0.4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    ph, pair = out["physical"], read_pair(PAIR)
    L = pair.scales().length
    q = results.dte_quantities(out["rms"], ph["dte_mean_m"] / L, out["contact_min"], out["contact_max"],
                               L, ph["half_backlash_m"])
    # point's dte_rms_m is the store's dte_rms (about the mean), dte_rms_total_m the RMS with the mean
    assert ph["dte_rms_m"] == pytest.approx(q["dte_rms"], rel=1e-12)
    assert ph["dte_rms_total_m"] == pytest.approx(q["dte_rms_total"], rel=1e-12)
    assert q["dte_rms"] < 0.6 * q["dte_rms_total"]          # the two differ by the mean: not one quantity
    assert ph["dte_mean_m"] == pytest.approx(q["mesh_deflection_mean"] + ph["half_backlash_m"], rel=1e-12)
    assert "about its mean" in results.VARIABLES["dte_rms"][0]
    assert "half backlash" in results.DTE_QUANTITIES["dte_mean"]
