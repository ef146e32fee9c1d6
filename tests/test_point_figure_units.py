"""`geardyn point --gear ... --plot` draws the pair in its units: ms, µm, mm/s, N and rpm."""

from pathlib import Path

import pytest

from geardyn.cli import main

PAIR = str(Path(__file__).resolve().parents[1] / "examples" / "pair.toml")


@pytest.fixture
def drawn(monkeypatch):
    import geardyn.plots.point as point_plots
    figs = []
    monkeypatch.setattr(point_plots, "save", lambda fig, path: figs.append(fig) or path)
    return figs


def _texts(fig):
    axes = fig.axes
    return (fig._suptitle.get_text(), [a.get_xlabel() for a in axes], [a.get_ylabel() for a in axes])


def test_gear_point_figure_is_in_rpm_um_and_n(drawn, tmp_path, capsys):
    assert main(["point", "--gear", PAIR, "--speed-rpm", "3439", "--plot", str(tmp_path / "p.png")]) == 0
    title, xlabels, ylabels = _texts(drawn[0])
    assert "3439 rpm" in title and "half backlash 10 µm" in title and " N " in title
    assert "time (ms)" in xlabels and "DTE $x_5$ (µm)" in xlabels
    assert "DTE rate (mm/s)" in ylabels
    assert not any("tau" in s for s in xlabels) and "Omega" not in title and "b = " not in title


def test_dimensionless_point_figure_keeps_tau_and_b(drawn, tmp_path, capsys):
    assert main(["point", "--b", "0.1", "--omega", "1.5", "--plot", str(tmp_path / "p.png")]) == 0
    title, xlabels, _ = _texts(drawn[0])
    assert title.startswith("b = 0.1, $\\Omega$ = 1.5") or title.startswith("b = 0.1,")
    assert r"$\tau$" in xlabels
