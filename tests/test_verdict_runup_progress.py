"""geardyn runup shows its progress (in mesh cycles, with the time left) on a terminal and in a
log, also through a run without contact changes (one integrator call to the end before), and says
what --speed-rpm accepts."""

import pytest

from geardyn.analyses import runup as R
from geardyn.cli.main import main
from geardyn.models.params import GearParams

PAIR = "examples/pair.toml"


def test_run_up_reports_progress_between_contact_changes(monkeypatch):
    monkeypatch.setattr(R, "PIECE_CYCLES", 5)
    p = GearParams(b=2.0, omega=0.8, fah=(0.0,))        # a wide backlash: in contact throughout
    ramp = R.Ramp.between(0.8, 0.81, 0.01 / (30 * 2 * 3.14159 / 0.81))   # about 30 mesh cycles
    seen = []
    ru = R.run_up(p, ramp, progress=seen.append)
    assert ru.events == 0
    assert len(seen) >= 5 and seen == sorted(seen) and seen[-1] == pytest.approx(1.0)
    assert ru.tau[-1] == pytest.approx(ramp.duration, abs=ramp.duration / 100)
    assert (ru.tau[1:] > ru.tau[:-1]).all()              # each sample once across the pieces


def test_runup_cli_prints_progress_lines_in_a_log(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GEARDYN_PROGRESS_EVERY", "0")
    assert main(["runup", "--gear", PAIR, "--speed-rpm", "3000:3100", "--rate", "50000", "--steady", "2",
                 "--plot", str(tmp_path / "r.png")]) == 0
    err = capsys.readouterr().err
    assert "runup: run-up: " in err and " mesh cycles, " in err and "left" in err
    assert "runup: steady sweeps: 2/2 sweeps" in err


@pytest.mark.parametrize("text", ["9000:9000", "9000", "1:2:3", "a:b"])
def test_runup_speed_message_says_what_it_accepts(text, capsys):
    assert main(["runup", "--gear", PAIR, "--speed-rpm", text, "--rate", "100"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"got {text!r}" in err
    assert "START < STOP a run-up, START > STOP a run-down" in err


@pytest.mark.parametrize("rate, words", [(50000.0, "50,000"), (1000.0, "1,000"), (123456.7, "123,457"),
                                         (12.5, "12.5"), (0.5, "0.5")])
def test_rate_words(rate, words):
    from geardyn.plots.runup import rate_words
    assert rate_words(rate) == words
