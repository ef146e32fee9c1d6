"""Two-parameter maps: CPNF against brute force, resume, executors, bad input."""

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
import xarray as xr

from geardyn.analyses.attractor import static_equilibrium
from geardyn.cli import main
from geardyn.store import mapstore
from geardyn.parallel.lines import Interrupted
from geardyn.batch.maps import compute_map
from geardyn.models.params import GearParams
from geardyn.status import Status
from geardyn.analyses.sweep import FIELDS, MapOptions, brute_line

COARSE = dict(omega=(1.0, 2.0, 21), b=(0.0, 0.5, 11))


@pytest.fixture(scope="module")
def coarse_map():
    return compute_map(**COARSE, workers=1, progress=False)


def test_coarse_map_has_the_structure_of_model_md(coarse_map):
    ds = coarse_map.sel(sweep="up")
    imp, om, b = ds["impact"].values, ds["omega"].values, ds["b"].values
    assert (imp[:, om < 1.3] == 0).all() and (imp[:, om > 1.75] == 0).all()
    big_b = imp[b >= 0.36][:, (om > 1.35) & (om < 1.7)]
    assert np.mean(big_b == 1) > 0.9                                  # single-sided above b = 0.35
    at = lambda var, bv, w: ds[var].values[np.isclose(b, bv), np.isclose(om, w)][0]  # noqa: E731
    for bv in (0.2, 0.25, 0.3):                                       # chaos at Omega 1.4 there
        assert at("motion", bv, 1.4) == "CH" and at("period", bv, 1.4) == 0
        assert at("lyapunov", bv, 1.4) > 5e-3 and at("label", bv, 1.4) == "2/CH"
    # period bubbling below b = 0.2: P1 -> P2 -> P4 -> P1 along b = 0.1
    assert [at("period", 0.1, w) for w in (1.3, 1.4, 1.45, 1.5, 1.55)] == [1, 2, 2, 4, 1]
    assert [at("impact", 0.1, w) for w in (1.3, 1.4, 1.45, 1.5, 1.55)] == [0, 2, 2, 1, 1]
    assert not (ds["status"].values == Status.PENDING.code).any()


def test_cpnf_agrees_with_brute_force_where_the_attractor_is_unique(coarse_map):
    # Brute force from several initial states at every point: the state
    # carried along the line, the static equilibrium, and a random state.
    # Where they all find the same attractor (motion class and impact), CPNF
    # must find it too, except within one grid step of a bifurcation (a
    # neighbour of another class).
    ds = coarse_map.sel(sweep="up")
    om, bb = ds["omega"].values, ds["b"].values
    opts = MapOptions()
    rng = np.random.default_rng(7)
    brute = np.empty((len(bb), len(om)), dtype=object)
    unique = np.zeros((len(bb), len(om)), dtype=bool)
    for j, b in enumerate(bb):
        line = [GearParams(b=b, omega=w) for w in om]
        carried = brute_line(line, opts)
        for i, p in enumerate(line):
            found = {(str(carried["motion"][i]), int(carried["impact"][i]))}
            for x0 in (static_equilibrium(p), static_equilibrium(p) + rng.normal(0, 0.3, 6)):
                out = brute_line([p], opts, x0=x0)
                found.add((str(out["motion"][0]), int(out["impact"][0])))
            unique[j, i] = len(found) == 1
            brute[j, i] = found.pop() if len(found) == 1 else None
    checked = 0
    for j in range(len(bb)):
        for i in range(len(om)):
            if not unique[j, i]:
                continue
            near = [brute[jj, ii] for jj in (j - 1, j, j + 1) for ii in (i - 1, i, i + 1)
                    if 0 <= jj < len(bb) and 0 <= ii < len(om)]
            if any(n != brute[j, i] for n in near):
                continue                                     # within a grid step of a change
            cpnf = (str(ds["motion"].values[j, i]), int(ds["impact"].values[j, i]))
            assert cpnf == brute[j, i], (bb[j], om[i], cpnf, brute[j, i])
            checked += 1
    assert checked > 100


def _assert_same(a, b):
    for f in FIELDS:
        np.testing.assert_array_equal(a[f].values, b[f].values, err_msg=f)


def test_results_identical_for_any_executor(tmp_path):
    grid = dict(omega=(1.3, 1.6, 7), b=(0.05, 0.45, 4))
    one = compute_map(**grid, workers=1, progress=False)
    two = compute_map(**grid, workers=2, progress=False)
    _assert_same(one, two)
    from distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=":0",
                      processes=True) as cluster:
        dask = compute_map(**grid, scheduler=cluster.scheduler_address, store=tmp_path / "d.zarr",
                           progress=False)
    _assert_same(one, dask)


def _run_map(argv, signal_after=None, **kw):
    """`geardyn map ...` as a subprocess in its own process group; with ``signal_after``
    = (N, "SIGNAME") it signals itself after writing N lines (the test hook of parallel/lines.py)."""
    env = dict(os.environ)
    if signal_after:
        env["GEARDYN_TEST_SIGNAL_AFTER"] = f"{signal_after[0]}:{signal_after[1]}"
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *argv], env=env, capture_output=True,
                          text=True, start_new_session=True, timeout=300, **kw)


def _group_members(pgid: int) -> list[int]:
    """PIDs of the live processes (not zombies) of process group ``pgid``."""
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            pids.append(int(stat.parent.name))
    return pids


KILL_GRID = ["--omega", "1.36:1.46:6", "--b", "0.2:0.34:6", "--no-plot"]


SIGNAL_GRID = ["--omega", "1.2:1.35:6", "--b", "0.1:0.3:6", "--no-plot"]   # cheap lines, P1 and P2


@pytest.fixture(scope="module")
def kill_grid_map():
    return compute_map(omega=(1.36, 1.46, 6), b=(0.2, 0.34, 6), workers=1, progress=False)


@pytest.fixture(scope="module")
def signal_grid_map():
    return compute_map(omega=(1.2, 1.35, 6), b=(0.1, 0.3, 6), workers=1, progress=False)


def test_resume_after_a_kill_equals_an_uninterrupted_run(tmp_path, kill_grid_map):
    store = tmp_path / "m.zarr"
    argv = ["map", *KILL_GRID, "--workers", "1", "--out", str(store)]
    r = _run_map(argv, signal_after=(2, "SIGKILL"))
    assert r.returncode == -signal.SIGKILL, r.stderr
    partial = xr.open_zarr(store)
    assert partial["done"].values.sum() == 2            # killed right after the 2nd line
    # --resume alone: the grid, parameters and options come from the store
    assert main(["map", "--resume", "--workers", "1", "--no-plot", "--out", str(store)]) == 0
    resumed = xr.open_zarr(store).load()
    assert resumed["done"].values.all()
    _assert_same(resumed, kill_grid_map)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to list a process group")
@pytest.mark.parametrize("signame,status", [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_signal_stops_the_workers_and_leaves_a_resumable_store(tmp_path, signame, status, signal_grid_map):
    store = tmp_path / "m.zarr"
    argv = ["map", *SIGNAL_GRID, "--workers", "2", "--out", str(store)]
    err_file = tmp_path / "stderr"
    with err_file.open("w") as err_out:   # a file, not a pipe: orphaned workers would hold a pipe open
        proc = subprocess.Popen([sys.executable, "-m", "geardyn.cli", *argv], start_new_session=True,
                                env={**os.environ, "GEARDYN_TEST_SIGNAL_AFTER": f"2:{signame}",
                                     "GEARDYN_PROGRESS_EVERY": "3600"},   # the stop message alone
                                stdout=subprocess.DEVNULL, stderr=err_out)
        try:
            proc.wait(timeout=300)
            time.sleep(0.5)                       # a terminated worker needs a moment to be reaped
            left = _group_members(proc.pid)       # the workers share the map's process group
        finally:
            for pid in _group_members(proc.pid):  # never leave workers behind, even when failing
                os.kill(pid, signal.SIGKILL)
    err = err_file.read_text()
    assert left == [], f"workers still alive after {signame}: {left}"
    assert proc.returncode == status, err
    saved = int(xr.open_zarr(store)["done"].values.sum())
    assert 2 <= saved < 6
    assert err == (f"geardyn: stopped by {signame}; {saved} of 6 lines are saved in {str(store)!r}, "
                   f"finish them with geardyn map --resume --out {store}\n")
    assert main(["map", "--resume", "--workers", "1", "--no-plot", "--out", str(store)]) == 0
    _assert_same(xr.open_zarr(store).load(), signal_grid_map)


def test_interrupt_leaves_a_resumable_store(tmp_path, monkeypatch):
    import geardyn.batch.maps as maps
    store = tmp_path / "m.zarr"
    real = maps.write_line
    calls = []

    def write_then_stop(*a):
        real(*a)
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(maps, "write_line", write_then_stop)
    with pytest.raises(Interrupted, match="2 of 4 lines are saved.*--resume"):
        compute_map(omega=(1.4, 1.5, 4), b=(0.1, 0.3, 4), store=store, workers=1, progress=False)
    monkeypatch.setattr(maps, "write_line", real)
    assert xr.open_zarr(store, consolidated=False)["done"].values.sum() == 2
    done = compute_map(omega=(1.4, 1.5, 4), b=(0.1, 0.3, 4), store=store, resume=True, workers=1,
                       progress=False)
    _assert_same(done, compute_map(omega=(1.4, 1.5, 4), b=(0.1, 0.3, 4), workers=1, progress=False))


def test_resume_takes_the_settings_from_the_store_and_names_every_difference(tmp_path, capsys):
    store = tmp_path / "m.zarr"
    argv = ["map", "--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--fm", "0.25", "--sweep", "both",
            "--window", "200", "--max-transient", "500", "--workers", "1", "--no-plot", "--out", str(store)]
    assert main(argv) == 0
    first = xr.open_zarr(store).load()
    stored = json.loads(first.attrs["options"])
    assert (stored["window"], stored["max_transient"], stored["max_period"]) == (200, 500, 32)
    assert json.loads(first.attrs["params"])["fm"] == 0.25 and first.attrs["sweep"] == "both"
    capsys.readouterr()
    # the same settings typed again agree with the store
    assert main([*argv, "--resume"]) == 0
    _assert_same(xr.open_zarr(store).load(), first)
    capsys.readouterr()
    # every disagreement at once, each with both values, nothing else
    assert main(["map", "--resume", "--no-plot", "--out", str(store), "--fm", "0.3", "--omega",
                 "1.4:1.5:4", "--window", "300", "--sweep", "both"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 300
    assert err.endswith("refusing to mix them: omega: store 1.4:1.5:3, asked 1.4:1.5:4; "
                        "fm: store 0.25, asked 0.3; window: store 200, asked 300\n")
    assert main(argv) == 2
    assert "exists; use --resume" in capsys.readouterr().err
    np.testing.assert_array_equal(xr.open_zarr(store)["done"].values, True)   # nothing lost


def test_a_store_started_by_other_code_is_not_resumed(tmp_path, capsys):
    """Lines of two versions of the search would not match: the store's code stamp must agree
    while lines are left to compute (a finished store resumes as a no-op, e.g. make demo)."""
    store = tmp_path / "m.zarr"
    argv = ["map", "--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--workers", "1", "--no-plot",
            "--out", str(store)]
    assert main(argv) == 0
    capsys.readouterr()
    attrs_file = store / ".zattrs"
    attrs = json.loads(attrs_file.read_text())
    assert attrs["code"] == mapstore.code_stamp()
    attrs["code"] = "0123456789abcdef"
    attrs_file.write_text(json.dumps(attrs))
    assert main([*argv, "--resume"]) == 0                      # finished: nothing to mix
    import zarr
    zarr.open_group(store, mode="r+")["done"][0, 1] = False     # one line left to compute
    for stamp, says in (("0123456789abcdef", "code stamp 0123456789abcdef"),
                        (None, "none: an older geardyn")):
        if stamp is None:
            del attrs["code"]
        else:
            attrs["code"] = stamp
        attrs_file.write_text(json.dumps(attrs))
        assert main([*argv, "--resume"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "was started by other geardyn code" in err and says in err
    assert xr.open_zarr(store)["done"].values.sum() == 1                      # nothing lost


def test_overwrite_replaces_only_a_map_store(tmp_path, capsys):
    thesis = tmp_path / "thesis"
    thesis.mkdir()
    (thesis / "chapter1.tex").write_text("years of work")
    base = ["map", "--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--workers", "1", "--no-plot"]
    for flag in ("--overwrite", "--resume"):
        assert main([*base, "--out", str(thesis), flag]) == 2
        assert "is not a geardyn map store; nothing was changed" in capsys.readouterr().err
    assert (thesis / "chapter1.tex").read_text() == "years of work"
    note = tmp_path / "notes.txt"
    note.write_text("keep")
    assert main([*base, "--out", str(note), "--overwrite"]) == 2
    assert "is a file, not a map store" in capsys.readouterr().err and note.read_text() == "keep"
    store = tmp_path / "m.zarr"
    assert main([*base, "--out", str(store)]) == 0
    assert main([*base[:2], "1.4:1.5:4", *base[3:], "--out", str(store), "--overwrite"]) == 0
    assert xr.open_zarr(store).sizes["omega"] == 4               # a map store is replaced


def test_unreachable_scheduler_leaves_no_store(tmp_path, capsys):
    store = tmp_path / "m.zarr"
    assert main(["map", "--scheduler", "tcp://127.0.0.1:9", "--omega", "1:2:2", "--b", "0:0.1:2",
                 "--no-plot", "--out", str(store)]) == 2
    assert "--scheduler: cannot reach 'tcp://127.0.0.1:9'" in capsys.readouterr().err
    assert not store.exists()


def test_spawned_workers_give_the_same_map():
    grid = dict(omega=(1.38, 1.5, 5), b=(0.1, 0.3, 3))
    _assert_same(compute_map(**grid, workers=2, start_method="spawn", progress=False),
                 compute_map(**grid, workers=1, progress=False))


def test_workers_fork_before_the_progress_bar_starts_a_thread():
    # in a fresh interpreter (this one has threads of earlier tests): with a progress
    # bar shown, the workers still fork from a process that runs no other thread, and
    # so does a second map after it (a bar leaves no monitor thread behind); a script
    # without a __main__ guard (this one) would break under spawn
    code = """if True:
        import multiprocessing, threading
        import geardyn.parallel.executors as executors
        from geardyn.batch.maps import compute_map
        seen, real = [], multiprocessing.get_context
        def spy(method=None):
            seen.append((method, threading.active_count()))
            return real(method)
        executors.multiprocessing.get_context = spy
        for _ in range(2):
            ds = compute_map(omega=(1.4, 1.5, 3), b=(0.1, 0.2, 2), workers=2, progress=True)
        print(seen, bool(ds["done"].values.all()))
        """
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.stdout.strip() == "[('fork', 1), ('fork', 1)] True", r.stdout + r.stderr
    assert "map cpnf" in r.stderr                     # the bar was shown


def test_store_opens_without_a_warning_and_has_consolidated_metadata(tmp_path):
    import warnings
    store = tmp_path / "m.zarr"
    compute_map(omega=(1.4, 1.5, 3), b=(0.1, 0.2, 2), store=store, workers=1, progress=False)
    assert (store / ".zmetadata").exists()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_zarr(store)
    assert ds["done"].values.all()


@pytest.mark.parametrize("argv,fragment", [
    (["map", "--omega", "2:1:10"], "--omega: need START < STOP"),
    (["map", "--b", "0:0.5:1"], "--b: COUNT must be >= 2, got 1"),
    (["map", "--b", "0:0.5"], "--b: expected START:STOP:COUNT, got '0:0.5'"),
    (["map", "--b=-0.1:0.5:5"], "b must be >= 0, got -0.1"),
    (["map", "--omega", "0:2:5"], "omega must be > 0, got 0.0"),
    (["map", "--method", "fast"], "invalid choice: 'fast'"),
    (["map", "--workers", "0"], "--workers must be >= 1, got 0"),
    (["map", "--resume", "--overwrite"], "--resume and --overwrite exclude each other"),
    (["map", "--window", "5"], "window must be >= 20 periods, got 5"),
    (["map", "--b", "-0.1:0.5:5"], "b must be >= 0, got -0.1"),
    (["map", "--max-transient", "0"], "max_transient must be >= 1, got 0"),
    (["map", "--omega", "1.5"], "--omega: expected START:STOP:COUNT (the grid), got '1.5'"),
    (["plot", "/nonexistent.zarr"], "no such map store '/nonexistent.zarr'"),
    (["export", "/nonexistent.zarr", "x.nc"], "no such map store"),
])
def test_bad_grids_and_options(capsys, argv, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err



@pytest.mark.parametrize("bad,fragment", [
    (dict(max_period=0), "max_period must be >= 1, got 0"),
    (dict(transient=50, max_transient=40), "max_transient must be >= the transient (50 periods), got 40"),
    (dict(window=0), "window must be >= 1, got 0"),
    (dict(chaos_threshold=0.0), "chaos_threshold must be > 0, got 0.0"),
])
def test_a_map_and_a_search_check_their_shared_settings_alike(bad, fragment):
    """MapOptions and AttractorOptions are one SearchOptions with their own defaults and checks."""
    from geardyn.analyses.attractor import AttractorOptions, SearchOptions
    from geardyn.errors import GeardynError

    for cls in (MapOptions, AttractorOptions):
        assert issubclass(cls, SearchOptions)
        with pytest.raises(GeardynError, match=f"^{re.escape(fragment)}$"):
            cls(**bad)
    m = MapOptions()
    assert (m.transient, m.max_transient, m.window) == (20, 600, 300)
    full = m.attractor_options()
    assert {k: getattr(full, k) for k in ("max_period", "transient", "max_transient", "window",
                                          "chaos_threshold")} == {"max_period": 32, "transient": 20,
                                                                  "max_transient": 600, "window": 300,
                                                                  "chaos_threshold": 5e-3}

def test_plot_and_export(tmp_path, capsys, coarse_map):
    store = tmp_path / "m.zarr"
    coarse_map.to_zarr(store, consolidated=True, zarr_format=2)
    figs = tmp_path / "figs"
    assert main(["plot", str(store), "--figures", str(figs), "--format", "pdf"]) == 0
    assert sorted(p.name for p in figs.iterdir()) == ["dc1.pdf", "dc2.pdf", "dlc.pdf", "ip.pdf", "rms.pdf"]
    out = tmp_path / "m.nc"
    assert main(["export", str(store), str(out)]) == 0
    with xr.open_dataset(out, engine="h5netcdf") as nc:
        nc = nc.load()
    assert nc.attrs["method"] == "cpnf" and json.loads(nc.attrs["params"])["fm"] == 0.2
    np.testing.assert_array_equal(nc["label"].values, coarse_map["label"].values)
    assert main(["export", str(store), str(tmp_path / "m.txt")]) == 2
    assert main(["export", str(store), str(out)]) == 2                   # not replaced unasked
    assert "exists; add --overwrite to replace it" in capsys.readouterr().err
    assert main(["export", str(store), str(out), "--overwrite"]) == 0


def test_sweep_both_keeps_both_results_and_their_figures(tmp_path):
    ds = compute_map(omega=(1.3, 1.56, 14), b=(0.1, 0.2, 2), sweep="both", workers=1, progress=False)
    assert list(ds["sweep"].values) == ["up", "down"] and ds["done"].values.all()
    # the P2 fold near 1.33 makes the down-sweep keep P2 where the up-sweep has P1
    up, down = ds["period"].sel(sweep="up").values, ds["period"].sel(sweep="down").values
    om = ds["omega"].values
    assert om[up[0] != down[0]].tolist() == pytest.approx([1.34])    # b = 0.1: only there
    assert up[0][np.isclose(om, 1.34)] == 1 and down[0][np.isclose(om, 1.34)] == 2
    from geardyn.plots.maps import map_figures
    names = sorted(p.name for p in map_figures(ds, tmp_path))
    assert "ip_up.png" in names and "ip_down.png" in names and len(names) == 10
