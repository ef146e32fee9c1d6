"""Every user-facing error of every subcommand: one line ``geardyn: error: ...``, status 2
(1 for a failed computation), no traceback, and nothing computed before an output is known
to be writable.

Unwritable and unreadable places are ones that even root cannot use (tests run as root
in CI, where a chmod'ed directory proves nothing): /sys refuses new files, /proc/version is
a file (so nothing can be created under it), /proc/sys/vm/drop_caches is write-only.
"""

import os
import subprocess
import sys

import pytest

from geardyn.cli import main
from geardyn.batch.maps import compute_map

UNWRITABLE = "/sys/geardyn-test"
UNREADABLE = "/proc/sys/vm/drop_caches"
NOT_A_DIR = "/proc/version"
TINY = ["--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--workers", "1"]

# (argv, exit status, fragment of the message, run as a subprocess). Placeholders:
# {tmp} an empty directory, {file} a regular file, {dir} a directory holding a file,
# {store} a map store, {foreign} a PNG-named file that is not a figure.
CASES = [
    # PermissionError: outputs in a directory nobody may write
    (["map", *TINY, "--out", f"{UNWRITABLE}/m.zarr", "--no-plot"], 2,
     f"--out: cannot write '{UNWRITABLE}/m.zarr'", True),
    (["map", *TINY, "--out", "{tmp}/m.zarr", "--figures", UNWRITABLE], 2,
     f"--figures: cannot write '{UNWRITABLE}'", False),
    (["point", "--plot", f"{UNWRITABLE}/p.png"], 2, f"--plot: cannot write '{UNWRITABLE}/p.png'", False),
    (["diagram", "--omega", "1.4:1.5", "--plot", f"{UNWRITABLE}/d.png"], 2,
     f"--plot: cannot write '{UNWRITABLE}/d.png'", False),
    (["diagram", "--omega", "1.4:1.5", "--plot", "{tmp}/d.png", "--out", f"{UNWRITABLE}/d.nc"], 2,
     f"--out: cannot write '{UNWRITABLE}/d.nc'", False),
    (["export", "{store}", f"{UNWRITABLE}/m.nc"], 2, f"export: cannot write '{UNWRITABLE}/m.nc'", False),
    (["plot", "{store}", "--figures", f"{UNWRITABLE}/figs"], 2,
     f"--figures: cannot write '{UNWRITABLE}/figs'", False),
    # PermissionError / IsADirectoryError: --params that cannot be read
    (["point", "--params", UNREADABLE], 2, f"--params '{UNREADABLE}': cannot read it (Permission denied)", True),
    (["point", "--params", "{dir}"], 2, "cannot read it (Is a directory)", False),
    # NotADirectoryError: a store or figure directory under a file, --overwrite onto a file
    (["map", *TINY, "--out", f"{NOT_A_DIR}/m.zarr", "--no-plot"], 2,
     f"'{NOT_A_DIR}' is not a directory", False),
    (["map", *TINY, "--out", "{file}", "--overwrite", "--no-plot"], 2, "is a file, not a map store", False),
    # FileExistsError: --figures names a file (checked before the map is computed)
    (["map", *TINY, "--out", "{tmp}/m.zarr", "--figures", "{file}"], 2, "is a file, not a directory", False),
    (["plot", "{store}", "--figures", "{file}"], 2, "is a file, not a directory", False),
    # a file that is not ours is never replaced
    (["point", "--plot", "{foreign}"], 2, "exists and is not a figure written by geardyn", False),
    (["map", *TINY, "--out", "{dir}", "--overwrite", "--no-plot"], 2, "is not a geardyn map store", False),
    (["export", "{store}", "{file}.nc"], 2, "exists; add --overwrite to replace it", False),
    (["point", "--plot", "{tmp}/p.txt"], 2, "--plot: use a .png or .pdf or .svg file", False),
    # stores that are not stores
    (["plot", "{dir}"], 2, "is not a geardyn map store", False),
    (["map", "--resume", "--out", "{dir}"], 2, "is not a geardyn map store", False),
    # a failed computation: status 1
    (["diagram", "--b", "0.2", "--omega", "1.4:1.41", "--brute", "0", "--plot", "{tmp}/d.png"], 1,
     "the attractor at omega = 1.4 is CH, not periodic", True),
]


@pytest.fixture(scope="module")
def places(tmp_path_factory):
    root = tmp_path_factory.mktemp("places")
    (root / "dir").mkdir()
    (root / "dir" / "thesis.tex").write_text("years of work")
    (root / "file").write_text("a file")
    (root / "file.nc").write_text("someone's NetCDF")
    (root / "foreign.png").write_text("not a figure")
    compute_map(omega=(1.4, 1.5, 3), b=(0.1, 0.2, 2), store=root / "store.zarr", workers=1, progress=False)
    return root


def _fill(argv, places, tmp):
    names = {"tmp": str(tmp), "file": str(places / "file"), "dir": str(places / "dir"),
             "store": str(places / "store.zarr"), "foreign": str(places / "foreign.png")}
    return [a.format(**names) for a in argv]


def _run(argv, subprocess_: bool, capsys):
    if not subprocess_:
        status = main(argv)
        return status, capsys.readouterr().err
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", *argv], capture_output=True, text=True,
                       timeout=300)
    return r.returncode, r.stderr


@pytest.mark.parametrize("argv,status,fragment,as_subprocess", CASES,
                         ids=[f"{c[0][0]}: {c[2][:50]}" for c in CASES])
def test_every_error_is_one_line(argv, status, fragment, as_subprocess, places, tmp_path, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in places.iterdir()}
    got, err = _run(_fill(argv, places, tmp_path), as_subprocess, capsys)
    assert got == status, err
    assert err.startswith("geardyn: error: ") and err.count("\n") == 1, err
    assert fragment in err and "Traceback" not in err, err
    assert not (tmp_path / "m.zarr").exists()            # nothing begun before the check failed
    assert {p.name: p.stat().st_mtime_ns for p in places.iterdir()} == before   # nothing touched
    assert (places / "dir" / "thesis.tex").read_text() == "years of work"


def test_a_closed_pipe_ends_quietly():
    # `geardyn point | head -1`, deterministic: the reading end is closed before the run
    read, write = os.pipe()
    os.close(read)
    try:
        r = subprocess.run([sys.executable, "-m", "geardyn.cli", "point", "--omega", "1.2"],
                           stdout=write, stderr=subprocess.PIPE, text=True, timeout=300)
    finally:
        os.close(write)
    assert r.returncode == 1 and r.stderr == ""


def test_an_unexpected_file_error_is_still_one_line(capsys, tmp_path, places, monkeypatch):
    # an OSError the checks did not foresee (here: the NetCDF writer fails) is reported
    # in one line naming the file, never as a traceback
    import xarray as xr

    def refuse(self, path, **kw):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(xr.Dataset, "to_netcdf", refuse)
    assert main(["export", str(places / "store.zarr"), str(tmp_path / "m.nc")]) == 2
    assert capsys.readouterr().err == f"geardyn: error: Permission denied: '{tmp_path / 'm.nc'}'\n"


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_only_figures_written_by_matplotlib_count_as_ours(tmp_path, fmt):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from geardyn.store.outputs import is_figure
    fig, ax = plt.subplots()
    ax.plot([0, 1])
    ours = tmp_path / f"ours.{fmt}"
    fig.savefig(ours)
    plt.close(fig)
    assert is_figure(ours)
    other = tmp_path / f"other.{fmt}"
    other.write_bytes(ours.read_bytes()[:8] + b" a file that only starts like a figure")
    assert not is_figure(other)
    renamed = tmp_path / "ours.png" if fmt != "png" else tmp_path / "ours.pdf"
    renamed.write_bytes(ours.read_bytes())            # content and name must agree
    assert not is_figure(renamed)


def test_only_a_page_geardyn_report_wrote_counts_as_ours(tmp_path):
    """The report's page names its generator as `is_ours` looks for it (one constant for both)."""
    from geardyn.plots.report import report_html
    from geardyn.store.outputs import is_ours

    ours = tmp_path / "report.html"
    ours.write_text(report_html("a report", [{"title": "inputs", "html": "<p>x</p>"}]))
    assert is_ours(ours)
    other = tmp_path / "other.html"
    other.write_text('<!DOCTYPE html>\n<html><head><meta name="generator" content="hugo"></head></html>\n')
    assert not is_ours(other)
