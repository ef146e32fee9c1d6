"""What a map command costs besides its computation: the store, the imports, progress without a
terminal, Ctrl-C at start-up, and the code stamp (issue 18; issue 16 items 11 and 16)."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from numcodecs import Zstd
import xarray as xr

from geardyn.analyses.mapline import Axis
from geardyn.analyses.sweep import MapOptions
from geardyn.cli.main import build_parser
from geardyn.models.params import GearParams
from geardyn.models.sdof import SdofParams
from geardyn.parallel.executors import Progress
from geardyn.store import mapstore

PROGRESS = re.compile(r"^map \w+: \d+/\d+ lines, \d+:\d\d elapsed(, about \d+:\d\d left)?$")


def _files(store: Path) -> dict:
    """Every metadata file of a Zarr (format 2) store, parsed, and the names of its chunks."""
    meta = {str(p.relative_to(store)): json.loads(p.read_text())
            for p in store.rglob(".z*") if p.name != ".zmetadata"}
    chunks = sorted(str(p.relative_to(store)) for p in store.rglob("*") if p.is_file() and
                    not p.name.startswith(".z"))
    return {"meta": meta, "chunks": chunks,
            "consolidated": json.loads((store / ".zmetadata").read_text())}


@pytest.mark.parametrize("params,x,y,options", [
    (GearParams(), Axis("omega", 1.0, 2.0, 7), Axis("b", 0.0, 0.5, 3), MapOptions()),
    (GearParams(), Axis("fm", 0.1, 0.3, 4), Axis("b", 0.0, 0.5, 2), MapOptions(census=2, max_attractors=3)),
    (SdofParams(), Axis("omega", 1.0, 2.0, 5), Axis("b", 0.1, 0.5, 2), MapOptions()),
])
def test_the_store_zarr_writes_is_the_one_xarray_writes(tmp_path, params, x, y, options):
    """create_store makes with Zarr alone what xarray's to_zarr made of the empty map before
    (the same metadata, attributes, chunks and values), in a fraction of its time."""
    sweeps = ("up", "down")
    attrs = mapstore.store_attrs(params, x, y, "cpnf", "both", options)
    ds = mapstore.empty_dataset(x, y, sweeps, attrs)
    encoding = {v: {"chunks": (1, 1, x.count) + ds[v].shape[3:]} for v in ds.data_vars if v != "done"}
    encoding["done"] = {"chunks": (1, 1)}
    for v in ds.variables:      # the store's compressor (Zstd, see create_store), not the default Blosc
        encoding.setdefault(v, {})["compressors"] = (Zstd(level=3),)
    ds.to_zarr(tmp_path / "xarray.zarr", mode="w", encoding=encoding, consolidated=True, zarr_format=2)
    mapstore.create_store(tmp_path / "zarr.zarr", x, y, sweeps, attrs)
    by_xarray, by_zarr = _files(tmp_path / "xarray.zarr"), _files(tmp_path / "zarr.zarr")
    assert by_zarr["meta"] == by_xarray["meta"]
    assert by_zarr["consolidated"] == by_xarray["consolidated"]
    assert by_zarr["chunks"] == by_xarray["chunks"]
    a, b = (xr.open_zarr(tmp_path / name).load() for name in ("xarray.zarr", "zarr.zarr"))
    assert a.identical(b) and b.identical(ds.load())


def test_a_line_written_by_zarr_reads_back_as_computed(tmp_path):
    x, y = Axis("omega", 1.3, 1.5, 3), Axis("b", 0.1, 0.2, 2)
    attrs = mapstore.store_attrs(GearParams(), x, y, "cpnf", "up", MapOptions())
    store = tmp_path / "m.zarr"
    mapstore.create_store(store, x, y, ("up",), attrs)
    line = {"period": np.array([1, 2, 0], dtype=np.int32), "motion": np.array(["P", "P", "CH"]),
            "impact": np.array([0, 1, 2], dtype=np.int8), "label": np.array(["0/1", "1/2", "2/CH"]),
            **{f: np.array([0.5, np.nan, 1e-300]) for f in ("dc1", "dc2", "dlc", "rms", "max_multiplier",
                                                           "lyapunov")},
            "status": np.array([0, 0, 6], dtype=np.int8),
            "message": np.array(["", "", "a long message: " + "x" * 40], dtype=object),
            "state": np.arange(18.0).reshape(3, 6)}
    mapstore.write_line(store, 0, 1, line, 3)
    ds = mapstore.load_map(store)
    assert ds["done"].values.tolist() == [[False, True]]
    for f, v in line.items():
        np.testing.assert_array_equal(ds[f].values[0, 1], v)
    assert (ds["status"].values[0, 0] == 8).all() and (ds["impact"].values[0, 0] == -1).all()
    assert np.isnan(ds["dc1"].values[0, 0]).all() and (ds["label"].values[0, 0] == "").all()


def test_the_closure_of_the_code_stamp_is_kept_under_the_sources_hash(tmp_path, monkeypatch):
    """computing_modules keeps its closure in the cache directory under the hash of every source
    file: found again as computed, made again when the file is cut short, and the hash moves
    when a file's contents or name change."""
    monkeypatch.setattr(mapstore, "CACHE_DIR", tmp_path)
    fresh = mapstore._import_closure(Path(mapstore.__file__).resolve().parent.parent)
    assert mapstore.computing_modules() == fresh
    (kept,) = tmp_path.glob("computing-modules-*.json")
    assert mapstore.computing_modules() == fresh        # read back
    kept.write_text('["geardyn.analyses.mapline", ')   # cut short
    assert mapstore.computing_modules() == fresh and kept.read_text().endswith("]")
    src = tmp_path / "src"
    src.mkdir()
    (src / "a.py").write_text("import numpy\n")
    before = mapstore.source_key(src)
    (src / "a.py").write_text("import scipy\n")
    changed = mapstore.source_key(src)
    (src / "a.py").rename(src / "b.py")
    assert len({before, changed, mapstore.source_key(src)}) == 3


def test_the_code_stamp_covers_what_map_lines_run():
    """The stamp's modules are read from the import statements; a fresh process that ran a
    CPNF, a brute-force and a census line must have run no geardyn file outside them."""
    modules = mapstore.computing_modules()
    assert "geardyn.analyses.bifurcations" in modules              # issue 16: missed by the old list
    assert not [m for m in modules if m.split(".")[1:2] and m.split(".")[1] in
                ("store", "cli", "plots", "explore", "batch", "physical", "parallel")]
    code = """
import sys, json
import numpy as np
from geardyn.analyses.mapline import map_line
from geardyn.models.params import GearParams
p = {**GearParams().as_dict(), "model": "gear6"}
om = np.array([1.40, 1.41])
opts = {"max_period": 4, "transient": 20, "max_transient": 60, "window": 40, "brute_transient": 40,
        "chaos_threshold": 5e-3, "census": 0, "max_attractors": 2}
map_line(p, 0.1, om, "up", "cpnf", opts, ("b", "omega"))
map_line(p, 0.1, om, "up", "brute", opts, ("b", "omega"))
map_line(p, 0.1, om[:1], "up", "cpnf", {**opts, "census": 2}, ("b", "omega"))
map_line({**SdofParams().as_dict(), "model": "sdof"}, 0.1, om[:1], "up", "cpnf", opts, ("b", "omega"))
print(json.dumps(sorted({m.__file__ for n, m in list(sys.modules.items())
                         if n.startswith("geardyn") and getattr(m, "__file__", None)})))
""".replace("SdofParams()", "__import__('geardyn.models.sdof', fromlist=['x']).SdofParams()")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         timeout=600).stdout
    ran = {Path(f).resolve() for f in json.loads(out.splitlines()[-1])}
    root = Path(mapstore.__file__).resolve().parent.parent
    stamped = set()
    for name in modules:
        rel = Path(*name.split(".")[1:])
        stamped.add((root / rel / "__init__.py") if (root / rel).is_dir() else (root / rel).with_suffix(".py"))
    assert ran - stamped == set()
    assert root / "kernel" / "template.py" in ran      # executed by the kernel, not imported


def test_progress_without_a_terminal_prints_a_line_every_few_seconds(tmp_path):
    class Log:                                   # a file: no terminal
        def __init__(self):
            self.text = ""

        def write(self, s):
            self.text += s

        def flush(self):
            pass

    log = Log()
    with Progress(total=4, unit="line", desc="map cpnf", every=0.05, stream=log) as bar:
        bar.update()
        time.sleep(0.06)
        bar.update()
        bar.update()
        time.sleep(0.06)
        bar.update()
    lines = log.text.splitlines()
    assert lines[0].startswith("map cpnf: 2/4 lines, 0:00 elapsed, about 0:00 left") and len(lines) == 2
    assert lines[1].startswith("map cpnf: 4/4 lines") and "left" not in lines[1]
    assert all(PROGRESS.match(line) for line in lines)
    quiet = Log()
    with Progress(total=4, unit="line", desc="map cpnf", every=10, stream=quiet) as bar:
        for _ in range(4):
            bar.update()
    assert quiet.text == ""                      # a short run says nothing
    with Progress(total=3, unit="line", desc="map cpnf", enabled=False, every=0, stream=quiet) as bar:
        bar.update()
    assert quiet.text == ""


def test_map_command_without_a_terminal_shows_progress_lines(tmp_path):
    """issue 16 item 16: `make demo > log` shows the lines done and the time left."""
    err = tmp_path / "err"
    with err.open("w") as stream:
        r = subprocess.run([sys.executable, "-m", "geardyn.cli", "map", "--omega", "1.3:1.5:3", "--b",
                            "0.1:0.3:4", "--workers", "1", "--no-plot", "--out", str(tmp_path / "m.zarr")],
                           env={**os.environ, "GEARDYN_PROGRESS_EVERY": "0"}, stdout=subprocess.DEVNULL,
                           stderr=stream, timeout=600)
    lines = err.read_text().splitlines()
    assert r.returncode == 0, lines
    assert [line.split(" lines")[0] for line in lines] == [f"map cpnf: {i}/4" for i in range(1, 5)]
    assert all(PROGRESS.match(line) for line in lines) and "left" in lines[0]
    bad = subprocess.run([sys.executable, "-m", "geardyn.cli", "map", "--omega", "1.3:1.5:3", "--b",
                          "0.1:0.3:2", "--workers", "1", "--no-plot", "--out", str(tmp_path / "n.zarr")],
                         env={**os.environ, "GEARDYN_PROGRESS_EVERY": "often"}, capture_output=True,
                         text=True, timeout=600)
    assert bad.returncode == 2
    assert bad.stderr == ("geardyn: error: GEARDYN_PROGRESS_EVERY must be a number of seconds >= 0, "
                          "got 'often'\n")


def _group_alive(pgid: int, within: float) -> bool:
    """Whether a process of group ``pgid`` is still there after ``within`` seconds (polled)."""
    end = time.monotonic() + within
    while True:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return False
        if time.monotonic() > end:
            return True
        time.sleep(0.1)


@pytest.mark.parametrize("start_method", ["fork", "spawn"])
def test_ctrl_c_at_any_moment_of_the_start_prints_no_traceback(tmp_path, start_method):
    """issue 16 item 11: SIGINT to the process group (what Ctrl-C sends) at several moments of the
    start-up (imports, kernel loading, workers starting or importing numba, the first lines):
    one line of geardyn's, no traceback from this process or a worker, no worker left."""
    code = ("import sys; from geardyn.cli.main import main; "
            f"import geardyn.parallel.executors as e; e.start_method = lambda r=None: {start_method!r}; "
            "sys.exit(main())")    # as the geardyn program runs it
    for i, delay in enumerate((0.5, 1.0, 2.0, 3.5, 5.0)):   # after Python's own start
        store = tmp_path / f"m{i}.zarr"
        with (tmp_path / "err").open("w") as err:
            proc = subprocess.Popen([sys.executable, "-c", code, "map", "--omega", "1.3:1.5:9", "--b",
                                     "0.1:0.3:4", "--workers", "2", "--no-plot", "--out", str(store)],
                                    start_new_session=True, stdout=subprocess.DEVNULL, stderr=err)
            time.sleep(delay)
            try:
                os.killpg(proc.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
            proc.wait(timeout=300)
            left = _group_alive(proc.pid, within=10.0)   # a worker still exiting gets a few seconds
            if left:
                os.killpg(proc.pid, signal.SIGKILL)     # nothing may be left; never leave it behind
        text = (tmp_path / "err").read_text()
        assert "Traceback" not in text and "KeyboardInterrupt" not in text, (delay, text)
        assert proc.returncode in (0, 130), (delay, proc.returncode, text)
        if proc.returncode == 130:
            assert text.count("\n") == 1, text
            assert text.startswith(("geardyn: interrupted", "geardyn: stopped by SIGINT")), text
        assert not left, f"processes left after SIGINT at {delay} s"


def _imported(argv, tmp_path) -> set:
    code = ("import sys, atexit; "
            "atexit.register(lambda: print('MODULES', *sorted({m.split('.')[0] for m in sys.modules}), "
            "file=sys.stderr)); from geardyn.cli.main import main; sys.exit(main(sys.argv[1:]))")
    r = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=600,
                       cwd=tmp_path)
    found = [line for line in r.stderr.splitlines() if line.startswith("MODULES ")]
    assert found, r.stderr
    return set(found[-1].split()[1:])


def test_a_command_imports_what_it_uses(tmp_path):
    heavy = {"numba", "scipy", "xarray", "zarr", "matplotlib", "panel", "dask", "distributed", "pint", "tqdm"}
    assert _imported(["--help"], tmp_path) & heavy == set()
    assert _imported(["point"], tmp_path) & {"zarr", "xarray", "matplotlib", "panel", "dask", "pint"} == set()
    plain = _imported(["map", "--omega", "1.4:1.5:2", "--b", "0.1:0.2:2", "--workers", "1", "--no-plot",
                       "--out", "m.zarr"], tmp_path)
    # a map only stored builds no Dataset: no xarray, and so none of what xarray imports (pandas,
    # and pint and Dask, which its duck-array checks import when installed)
    assert plain & {"xarray", "pandas", "pint", "dask", "matplotlib", "panel", "holoviews", "bokeh",
                    "h5netcdf", "distributed"} == set()
    assert "zarr" in plain


def test_the_summary_read_by_zarr_is_the_datasets(tmp_path):
    from geardyn.batch.maps import compute_map
    from geardyn.cli.map import map_summary, stored_summary

    ds = compute_map(omega=(1.3, 1.6, 4), b=(0.1, 0.3, 2), workers=1, progress=False, store=tmp_path / "m.zarr")
    assert compute_map(omega=(1.3, 1.6, 4), b=(0.1, 0.3, 2), workers=1, progress=False,
                       store=tmp_path / "m.zarr", overwrite=True, load=False) is None
    text = stored_summary(tmp_path / "m.zarr")
    assert text == map_summary(ds, tmp_path / "m.zarr") and "4 x 2 points" in text and "I/P" in text


def test_the_list_of_commands_is_the_commands_own():
    """`geardyn --help` names the commands without importing them: its lines are theirs, written
    once (geardyn.cli.commands), and a command that brings a help line of its own is refused."""
    import argparse

    from geardyn.cli.commands import COMMANDS, add_command

    assert build_parser("").format_help() == build_parser().format_help()
    for name in ("map", "point"):
        assert build_parser(name).format_help() == build_parser().format_help()
    listed = " ".join(build_parser("").format_help().split())
    assert all(" ".join(text.split()) in listed for _, text in COMMANDS.values())

    class Own:
        @staticmethod
        def add_parser(sub):
            sub.add_parser("plot", help="a line of its own")

    sub = argparse.ArgumentParser().add_subparsers()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("importlib.import_module", lambda name: Own)
        with pytest.raises(TypeError, match="'plot': its help line is the one of"):
            add_command(sub, "plot")


def test_lines_are_handed_out_from_the_last_y_value_every_line_once():
    from geardyn.batch.maps import line_order

    todo = [(k, j) for k in range(2) for j in range(5) if (k, j) != (1, 3)]
    order = line_order(todo)
    assert sorted(order) == sorted(todo) and order[:3] == [(0, 4), (1, 4), (0, 3)] and order[-1] == (1, 0)
