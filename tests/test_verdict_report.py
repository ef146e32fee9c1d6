"""geardyn report: one HTML file that opens in headless Chromium offline, every image loaded, no
console error, no request leaving the machine; a second run resumes from its work files."""

from pathlib import Path

import pytest

from geardyn.cli.main import main

PAIR = "examples/pair.toml"
ARGS = ["--gear", PAIR, "--speed-rpm", "2800:3400:3", "--backlash", "5:15um:2", "--rated-rpm", "3000",
        "--census", "2", "--runup-rate", "400000", "--workers", "1"]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report.html"
    assert main(["report", *ARGS, "--out", str(out)]) == 0
    return out


def test_report_is_self_contained_and_says_its_verdict(report):
    text = report.read_text()
    assert "<script" not in text and "http://" not in text and "https://" not in text
    assert text.count('src="data:image/png;base64,') == 3 == text.count('src=')   # map, K_v, run-up
    assert "below the nearest tooth separation boundary, at 3,155 rpm" in text
    for part in ("geardyn map --gear", "geardyn kv --gear", "geardyn margin --gear", "geardyn runup --gear",
                 "geardyn report --gear"):
        assert part in text


def test_report_in_headless_chromium(browser, report, tmp_path):
    errors, left = [], []

    def route(r):
        if r.request.url.startswith("file://"):
            r.continue_()
        else:
            left.append(r.request.url)
            r.abort()

    page = browser.new_page(viewport={"width": 1200, "height": 900})
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.route("**/*", route)
    page.goto(report.resolve().as_uri())
    page.wait_for_load_state("load")
    images = page.evaluate("Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.alt])")
    page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
    page.close()
    assert len(images) == 3 and all(done and width > 300 for done, width, _ in images)
    assert errors == [] and left == []


def test_report_resumes_and_refuses(report, tmp_path, capsys):
    """A second run reads back every unchanged part (the map store resumes as a no-op)."""
    before = report.read_text()
    capsys.readouterr()
    assert main(["report", *ARGS, "--out", str(report), "--overwrite"]) == 0
    err = capsys.readouterr().err
    assert err.count("unchanged, read back") == 3
    assert report.read_text() == before
    assert main(["report", *ARGS, "--out", str(report)]) == 2          # exists, no --overwrite
    assert "--out" in capsys.readouterr().err
    bad = [a if a != "3000" else "9000" for a in ARGS]
    assert main(["report", *bad, "--out", str(tmp_path / "x.html")]) == 2
    assert "outside --speed-rpm" in capsys.readouterr().err
    assert not Path(tmp_path / "x.html").exists()
