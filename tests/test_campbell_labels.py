"""The Campbell figure's mode numbers do not overlap where modes lie close (4/5, 9/10/11)."""

from pathlib import Path

from matplotlib.text import Text

from geardyn.cli import main

TRAIN = str(Path(__file__).resolve().parents[1] / "examples" / "two_stage.toml")


def test_mode_numbers_do_not_overlap(monkeypatch, tmp_path, capsys):
    import geardyn.plots.campbell as campbell
    figs = []
    monkeypatch.setattr(campbell, "save", lambda fig, path: figs.append(fig) or path)
    assert main(["campbell", "--train", TRAIN, "--speed-rpm", "2000:14000",
                 "--plot", str(tmp_path / "c.png")]) == 0
    fig = figs[0]
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    labels = [t for t in fig.axes[0].texts if t.get_text().isdigit()]
    assert len(labels) >= 11
    # the text alone, not its leader line
    boxes = sorted((Text.get_window_extent(t, r) for t in labels), key=lambda b: b.y0)
    for a, b in zip(boxes, boxes[1:]):
        assert b.y0 >= a.y1 - 0.5, (a, b)
