"""Two-parameter maps over (Omega, b): tasks, executors, and the Zarr store.

The map is cut into lines (Omega swept at fixed b, in the sweep direction),
each line one task computed by `geardyn.sweep` on a local process pool or on
a Dask distributed cluster. The store is an xarray Dataset in Zarr with
dimensions (sweep, b, omega): every finished line is written into its own
chunk and then flagged in ``done``, so a killed run leaves a store that
``resume=True`` completes, and the result equals an uninterrupted run (every
line is deterministic and independent of the others). A store made with
other parameters, grid, method, sweep or options is refused, never mixed.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geardyn import __version__
from geardyn.errors import GeardynError
from geardyn.params import GearParams
from geardyn.sweep import FIELDS, MapOptions, brute_line, cpnf_line

METHODS = {"cpnf": cpnf_line, "brute": brute_line}
SWEEPS = {"up": ("up",), "down": ("down",), "both": ("up", "down")}
_FILL = {"period": 0, "impact": -1, "motion": "", "label": "", "status": "pending"}


@dataclass(frozen=True, slots=True)
class Axis:
    """START:STOP:COUNT of one grid axis."""

    name: str
    start: float
    stop: float
    count: int

    def __post_init__(self):
        if not (np.isfinite(self.start) and np.isfinite(self.stop)) or not self.start < self.stop:
            raise GeardynError(f"--{self.name}: need START < STOP, got {self.start}:{self.stop}")
        if int(self.count) != self.count or self.count < 2:
            raise GeardynError(f"--{self.name}: COUNT must be a whole number >= 2, got {self.count}")

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, int(self.count))

    def text(self) -> str:
        return f"{self.start:g}:{self.stop:g}:{self.count}"


class Interrupted(GeardynError):
    """The run was interrupted; the store holds every line finished so far."""


def _line_task(params: dict, b: float, omegas: np.ndarray, direction: str, method: str,
               options: dict):
    """One line (picklable, for worker processes and Dask)."""
    base = GearParams.from_mapping({k: v for k, v in params.items() if k not in ("b", "omega")})
    order = omegas if direction == "up" else omegas[::-1]
    line = [base.replace(b=float(b), omega=float(w)) for w in order]
    opts = MapOptions(**options)
    out = METHODS[method](line, opts)
    if opts.census:
        from geardyn.census_line import census_line
        out.update(census_line(line, opts, opts.census, opts.max_attractors))
    if direction == "down":
        out = {k: v[::-1] for k, v in out.items()}
    return out


def _attrs(params, omega, b, method, sweep, options) -> dict:
    fixed = {k: v for k, v in params.as_dict().items() if k not in ("b", "omega")}  # the axes
    return {"params": json.dumps(fixed, sort_keys=True),
            "omega_grid": omega.text(), "b_grid": b.text(), "method": method, "sweep": sweep,
            "options": json.dumps(dataclasses.asdict(options), sort_keys=True)}


def _empty_dataset(omega, b, sweeps, attrs):
    import xarray as xr

    shape = (len(sweeps), b.count, omega.count)
    dims = ("sweep", "b", "omega")
    data = {}
    for f in FIELDS:
        if f in ("motion", "label"):
            data[f] = (dims, np.full(shape, _FILL[f], dtype="<U16"))
        elif f == "status":
            data[f] = (dims, np.full(shape, _FILL[f], dtype="<U160"))
        elif f in ("period", "impact"):
            data[f] = (dims, np.full(shape, _FILL[f], dtype=np.int64))
        else:
            data[f] = (dims, np.full(shape, np.nan))
    data["done"] = (("sweep", "b"), np.zeros(shape[:2], dtype=bool))
    options = json.loads(attrs["options"])
    if options.get("census"):
        from geardyn.census_line import store_variables
        data.update(store_variables(shape, options["max_attractors"]))
    ds = xr.Dataset(data, coords={"sweep": list(sweeps), "b": b.values, "omega": omega.values},
                    attrs={**attrs, "geardyn_version": __version__})
    ds["omega"].attrs["long_name"] = "mesh frequency ratio Omega"
    ds["b"].attrs["long_name"] = "mesh backlash b"
    return ds


def _open_or_create(store: Path, omega, b, sweeps, attrs, resume: bool, overwrite: bool):
    import xarray as xr

    if store.exists() and not (resume or overwrite):
        raise GeardynError(f"--out: {str(store)!r} exists; use --resume to finish it or --overwrite")
    if store.exists() and resume:
        try:
            old = xr.open_zarr(store, consolidated=False)
        except Exception as exc:  # noqa: BLE001 - any unreadable store is the user's file problem
            raise GeardynError(f"--resume: {str(store)!r} is not a geardyn map store ({exc})") from None
        for key, value in attrs.items():
            if old.attrs.get(key) != value:
                raise GeardynError(f"--resume: {str(store)!r} was computed with another {key} "
                                   f"({old.attrs.get(key)} instead of {value}); refusing to mix them")
        return old
    if store.exists():
        shutil.rmtree(store)
    ds = _empty_dataset(omega, b, sweeps, attrs)
    encoding = {v: {"chunks": (1, 1, omega.count) + ds[v].shape[3:]} for v in _line_vars(ds)}
    encoding["done"] = {"chunks": (1, 1)}
    # Zarr format 2: fixed-width strings (motion, label, status) have a
    # specification there, so other Zarr readers can open the store
    ds.to_zarr(store, mode="w", encoding=encoding, consolidated=False, zarr_format=2)
    return ds


def _line_vars(ds) -> list[str]:
    """The variables a line writes: FIELDS, and the census variables of a census map."""
    return [v for v in ds.data_vars if v != "done"]


def _write_line(store: Path, k: int, j: int, line: dict, omega_count: int):
    import xarray as xr

    dims = ("sweep", "b", "omega")
    region = {"sweep": slice(k, k + 1), "b": slice(j, j + 1), "omega": slice(0, omega_count)}
    part = xr.Dataset({f: (dims + (("attractor",) if np.ndim(v) == 2 else ()),
                           np.asarray(v)[None, None]) for f, v in line.items()})
    part.to_zarr(store, region=region, consolidated=False)
    # the flag last: a line killed half-written is computed again on resume
    flag = xr.Dataset({"done": (("sweep", "b"), np.ones((1, 1), dtype=bool))})
    flag.to_zarr(store, region={"sweep": slice(k, k + 1), "b": slice(j, j + 1)}, consolidated=False)


def compute_map(params: GearParams = GearParams(), omega: Axis | tuple = (1.0, 2.0, 201),
                b: Axis | tuple = (0.0, 0.5, 101), *, method: str = "cpnf", sweep: str = "up",
                options: MapOptions = MapOptions(), store: str | Path | None = None,
                resume: bool = False, overwrite: bool = False, workers: int | None = None,
                scheduler: str | None = None, progress: bool | None = None):
    """The (Omega, b) map as an xarray Dataset, written line by line to ``store`` when given.

    ``workers``: local processes (default: all cores; 1 runs in this
    process). ``scheduler``: address of a Dask distributed scheduler, used
    instead of the local pool. Every other parameter comes from ``params``.
    """
    import xarray as xr
    from tqdm import tqdm

    omega = omega if isinstance(omega, Axis) else Axis("omega", *omega)
    b = b if isinstance(b, Axis) else Axis("b", *b)
    if method not in METHODS:
        raise GeardynError(f"--method must be one of {', '.join(METHODS)}, got {method!r}")
    if sweep not in SWEEPS:
        raise GeardynError(f"--sweep must be one of {', '.join(SWEEPS)}, got {sweep!r}")
    if workers is not None and workers < 1:
        raise GeardynError(f"--workers must be >= 1, got {workers}")
    params.replace(b=b.start, omega=omega.start)   # the grid's corners must be valid parameters
    params.replace(b=b.stop, omega=omega.stop)
    sweeps = SWEEPS[sweep]
    attrs = _attrs(params, omega, b, method, sweep, options)
    if store is not None:
        store = Path(store)
        ds = _open_or_create(store, omega, b, sweeps, attrs, resume, overwrite)
        done = ds["done"].values.copy()
    else:
        ds = _empty_dataset(omega, b, sweeps, attrs)
        done = np.zeros((len(sweeps), b.count), dtype=bool)
    results = {}
    todo = [(k, j) for k in range(len(sweeps)) for j in range(b.count) if not done[k, j]]
    pdict, odict, om = params.as_dict(), dataclasses.asdict(options), omega.values

    def task(k, j):
        return pdict, float(b.values[j]), om, sweeps[k], method, odict

    # progress=None: a bar on a terminal only
    bar = tqdm(total=len(todo), unit="line", desc=f"map {method}",
               disable=None if progress is None else not progress)
    try:
        for (k, j), line in _run(todo, task, workers, scheduler):
            if store is not None:
                _write_line(store, k, j, line, omega.count)
            else:
                results[(k, j)] = line
            bar.update()
    except KeyboardInterrupt:
        where = ""
        if store is not None:
            saved = int(xr.open_zarr(store, consolidated=False)["done"].values.sum())
            where = f"; {saved} of {done.size} lines are saved in {store}, finish with --resume"
        raise Interrupted(f"interrupted{where}") from None
    finally:
        bar.close()
    if store is not None:
        return xr.open_zarr(store, consolidated=False).load()
    for (k, j), line in results.items():
        for f, v in line.items():
            ds[f].values[k, j] = v
        ds["done"].values[k, j] = True
    return ds


def _run(todo, task, workers, scheduler):
    """Yield ((k, j), line) as lines finish, on Dask, a process pool, or in-process."""
    if scheduler is not None:
        from distributed import Client, as_completed as dask_completed
        try:
            client = Client(scheduler, timeout="3s")
        except (OSError, TimeoutError) as exc:
            raise GeardynError(f"--scheduler: cannot reach {scheduler!r} ({exc})") from None
        try:
            futures = {client.submit(_line_task, *task(k, j), pure=False): (k, j) for k, j in todo}
            for fut in dask_completed(futures):
                yield futures[fut], fut.result()
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n == 1 or len(todo) <= 1:
        for k, j in todo:
            yield (k, j), _line_task(*task(k, j))
        return
    # The platform's default start method (fork on Linux) lets scripts call
    # compute_map without a __main__ guard; the kernels start no threads.
    pool = ProcessPoolExecutor(max_workers=n)
    try:
        futures = {pool.submit(_line_task, *task(k, j)): (k, j) for k, j in todo}
        for fut in as_completed(futures):
            yield futures[fut], fut.result()
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


def load_map(store: str | Path):
    """Open a map store (Zarr) as a Dataset."""
    import xarray as xr

    store = Path(store)
    if not store.exists():
        raise GeardynError(f"no such map store {str(store)!r}")
    try:
        return xr.open_zarr(store, consolidated=False).load()
    except Exception as exc:  # noqa: BLE001
        raise GeardynError(f"{str(store)!r} is not a geardyn map store ({exc})") from None


def export_map(store: str | Path, out: str | Path) -> Path:
    """Write a map store to NetCDF-4."""
    out = Path(out)
    if out.suffix != ".nc":
        raise GeardynError(f"export: the output must be a .nc file, got {str(out)!r}")
    ds = load_map(store)
    out.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(out, engine="h5netcdf")
    return out
