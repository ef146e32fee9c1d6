"""kv, margin, runup and report take one half backlash: a range or a list is refused in one line
(pint alone reads '0:60um:5' as 0 um and '1,5um' as 15 um, which ran silently before)."""

import pytest

from geardyn.cli.main import main
from geardyn.cli.verdict_options import backlash_length
from geardyn.errors import GeardynError

PAIR = "examples/pair.toml"


@pytest.mark.parametrize("text", ["0:60um:5", "0:60um", "1,5um"])
def test_backlash_length_refuses_a_range(text):
    with pytest.raises(GeardynError, match=r"--backlash = .*expected one half backlash"):
        backlash_length(text)


def test_backlash_length_reads_one_value():
    assert backlash_length("40um") == pytest.approx(40e-6)
    assert backlash_length(None) is None


@pytest.mark.parametrize("argv, option", [
    (["kv", "--gear", PAIR, "--speed-rpm", "2400:2700:2", "--backlash", "0:60um:5"], "--backlash"),
    (["margin", "--gear", PAIR, "--speed-rpm", "3000", "--backlash", "0:60um:5"], "--backlash"),
    (["runup", "--gear", PAIR, "--speed-rpm", "2400:2500", "--rate", "1000", "--backlash", "0:60um:5"],
     "--backlash"),
    (["report", "--gear", PAIR, "--speed-rpm", "2400:2700:2", "--backlash", "0:17.5um:2", "--rated-rpm", "2500",
      "--rated-backlash", "0:60um:5", "--out", "REPLACED"], "--rated-backlash"),
])
def test_commands_refuse_a_backlash_range(argv, option, capsys, tmp_path):
    argv = [str(tmp_path / "r.html") if a == "REPLACED" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{option} = '0:60um:5'" in err and "one half backlash" in err
    assert not (tmp_path / "r.html.files").exists()
