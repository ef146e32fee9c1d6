"""Two-parameter maps: CPNF against brute force, resume, executors, bad input."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from geardyn.attractor import static_equilibrium
from geardyn.cli import main
from geardyn.maps import Interrupted, compute_map
from geardyn.params import GearParams
from geardyn.status import Status
from geardyn.sweep import FIELDS, MapOptions, brute_line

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
    motion = ds["motion"].values
    window = motion[(b >= 0.2) & (b <= 0.35)][:, (om >= 1.3) & (om <= 1.6)]
    assert np.isin(window, ["QP", "CH"]).any()                        # non-periodic there
    small = ds["period"].values[(b > 0) & (b < 0.2)][:, (om > 1.35) & (om < 1.55)]
    assert (small >= 2).any()                                         # period doubling below 0.2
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
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                      processes=True) as cluster:
        dask = compute_map(**grid, scheduler=cluster.scheduler_address, store=tmp_path / "d.zarr",
                           progress=False)
    _assert_same(one, dask)


def test_resume_after_a_kill_equals_an_uninterrupted_run(tmp_path):
    store = tmp_path / "m.zarr"
    # lines through the chaotic region take a few tenths of a second each
    argv = ["map", "--omega", "1.36:1.46:24", "--b", "0.2:0.34:8", "--workers", "1", "--no-plot",
            "--out", str(store)]
    proc = subprocess.Popen([sys.executable, "-m", "geardyn.cli", *argv],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    done = 0
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.2)
        try:
            done = int(xr.open_zarr(store, consolidated=False)["done"].values.sum())
        except Exception:  # noqa: BLE001 - the store is being created
            continue
        if done >= 2:
            break
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = xr.open_zarr(store, consolidated=False)
    assert 2 <= partial["done"].values.sum() < 8, "the kill should land mid-run"
    assert main([*argv, "--resume"]) == 0
    resumed = xr.open_zarr(store, consolidated=False).load()
    full = compute_map(omega=(1.36, 1.46, 24), b=(0.2, 0.34, 8), workers=1, progress=False)
    assert resumed["done"].values.all()
    _assert_same(resumed, full)


def test_interrupt_leaves_a_resumable_store(tmp_path, monkeypatch):
    import geardyn.maps as maps
    store = tmp_path / "m.zarr"
    real = maps._write_line
    calls = []

    def write_then_stop(*a):
        real(*a)
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(maps, "_write_line", write_then_stop)
    with pytest.raises(Interrupted, match="2 of 4 lines are saved.*--resume"):
        compute_map(omega=(1.4, 1.5, 4), b=(0.1, 0.3, 4), store=store, workers=1, progress=False)
    monkeypatch.setattr(maps, "_write_line", real)
    assert xr.open_zarr(store, consolidated=False)["done"].values.sum() == 2
    done = compute_map(omega=(1.4, 1.5, 4), b=(0.1, 0.3, 4), store=store, resume=True, workers=1,
                       progress=False)
    _assert_same(done, compute_map(omega=(1.4, 1.5, 4), b=(0.1, 0.3, 4), workers=1, progress=False))


def test_store_with_other_parameters_is_refused(tmp_path, capsys):
    store = tmp_path / "m.zarr"
    argv = ["map", "--omega", "1.4:1.5:3", "--b", "0.1:0.2:2", "--workers", "1", "--no-plot",
            "--out", str(store)]
    assert main(argv) == 0
    capsys.readouterr()
    assert main([*argv, "--resume", "--fm", "0.3"]) == 2
    err = capsys.readouterr().err
    assert "computed with another params" in err and "refusing to mix" in err
    assert main([*argv[:2], "1.4:1.5:4", *argv[3:], "--resume"]) == 2
    assert "another omega_grid (1.4:1.5:3 instead of 1.4:1.5:4)" in capsys.readouterr().err
    assert main(argv) == 2
    assert "exists; use --resume" in capsys.readouterr().err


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
    (["map", "--scheduler", "tcp://127.0.0.1:9", "--omega", "1:2:2", "--b", "0:0.1:2",
      "--out", "/tmp/geardyn-unreachable.zarr", "--overwrite"], "--scheduler: cannot reach"),
    (["plot", "/nonexistent.zarr"], "no such map store '/nonexistent.zarr'"),
    (["export", "/nonexistent.zarr", "x.nc"], "no such map store"),
])
def test_bad_grids_and_options(capsys, argv, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err


def test_plot_and_export(tmp_path, capsys, coarse_map):
    store = tmp_path / "m.zarr"
    coarse_map.to_zarr(store, consolidated=False, zarr_format=2)
    figs = tmp_path / "figs"
    assert main(["plot", str(store), "--figures", str(figs), "--format", "pdf"]) == 0
    assert sorted(p.name for p in figs.iterdir()) == ["dc1.pdf", "dc2.pdf", "dlc.pdf", "ip.pdf", "rms.pdf"]
    out = tmp_path / "m.nc"
    assert main(["export", str(store), str(out)]) == 0
    nc = xr.open_dataset(out, engine="h5netcdf")
    assert nc.attrs["method"] == "cpnf" and json.loads(nc.attrs["params"])["fm"] == 0.2
    np.testing.assert_array_equal(nc["label"].values, coarse_map["label"].values)
    assert main(["export", str(store), str(tmp_path / "m.txt")]) == 2


def test_sweep_both_keeps_both_results_and_their_figures(tmp_path):
    ds = compute_map(omega=(1.3, 1.56, 14), b=(0.1, 0.2, 2), sweep="both", workers=1, progress=False)
    assert list(ds["sweep"].values) == ["up", "down"] and ds["done"].values.all()
    # the P2 fold near 1.33 makes the down-sweep keep P2 where the up-sweep has P1
    up, down = ds["period"].sel(sweep="up").values, ds["period"].sel(sweep="down").values
    assert (up != down).any()
    from geardyn.plotting import map_figures
    names = sorted(p.name for p in map_figures(ds, tmp_path))
    assert "ip_up.png" in names and "ip_down.png" in names and len(names) == 10
