"""geardyn report after the pair file is edited: no part is read back from the work folder (they
were keyed by the command line only, so kv and margin came back stale), the work folder's map is
recomputed with --overwrite, and without it the refusal says what to do."""

import shutil

from geardyn.cli.main import main


def test_report_recomputes_after_the_pair_file_changes(tmp_path, capsys):
    pair = tmp_path / "pair.toml"
    shutil.copy("examples/pair.toml", pair)
    out = tmp_path / "rp.html"
    args = ["report", "--gear", str(pair), "--speed-rpm", "2800:3000:2", "--backlash", "5:15um:2",
            "--rated-rpm", "2900", "--census", "0", "--workers", "1", "--out", str(out)]
    assert main(args) == 0
    assert "400 N m" in out.read_text()
    pair.write_text(pair.read_text().replace('torque = "400 N m"', 'torque = "300 N m"'))
    capsys.readouterr()

    out.unlink()                               # an interrupted re-run: no page, the old work folder
    assert main(args) == 2
    err = capsys.readouterr().err
    last = err.splitlines()[-1]          # after the part's "[1/3] map: ..." line
    assert last.startswith("geardyn: error: report: the work folder's map")
    assert "computed with other settings" in last and "add --overwrite" in last
    assert not out.exists()

    assert main(args + ["--overwrite"]) == 0
    err = capsys.readouterr().err
    assert "recomputing it (--overwrite)" in err and "read back" not in err
    assert "300 N m" in out.read_text() and "400 N m" not in out.read_text()
    assert main(args + ["--overwrite"]) == 0   # unchanged now: every part read back
    assert capsys.readouterr().err.count("unchanged, read back") == 2
