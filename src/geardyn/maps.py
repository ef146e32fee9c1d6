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
from geardyn.params import HARMONIC_FIELDS, GearParams
from geardyn.status import flag_attrs
from geardyn.sweep import FIELDS, MapOptions, brute_line, cpnf_line

METHODS = {"cpnf": cpnf_line, "brute": brute_line}
SWEEPS = {"up": ("up",), "down": ("down",), "both": ("up", "down")}
#: CF long_name of every variable and coordinate of the store; all are
#: dimensionless (the model is written in nondimensional time tau and
#: displacements scaled by the characteristic length), so units are "1".
_LONG_NAMES = {
    "sweep": "direction of the Omega sweep along each line",
    "b": "mesh backlash b",
    "omega": "mesh frequency ratio Omega",
    "period": "period of the orbit in forcing periods (0: not periodic)",
    "motion": "motion: Pn, QP (quasi-periodic), CH (chaotic) or unresolved",
    "impact": "impact state",
    "label": "I/P label: impact state / period",
    "dc1": "DC1: fraction of time with the teeth apart, |x5| < b",
    "dc2": "DC2: fraction of time in back-side contact, x5 < -b",
    "dlc": "DLC: max |k(tau) f(x5, b)| / fm, dynamic load coefficient",
    "rms": "RMS of the mesh displacement x5",
    "max_multiplier": "largest Floquet multiplier modulus (periodic points)",
    "lyapunov": "largest Lyapunov exponent per unit tau (non-periodic points)",
    "status": "status of the point",
    "message": "why the point is not ok (empty where it is)",
    "done": "line computed and written",
}
_IMPACT_FLAGS = {"flag_values": np.array([-1, 0, 1, 2], dtype=np.int8),
                 "flag_meanings": "not_computed no_impact single_sided_impact double_sided_impact"}


@dataclass(frozen=True, slots=True)
class Axis:
    """START:STOP:COUNT of one grid axis; one value (START = STOP, COUNT = 1) makes a one-line map."""

    name: str
    start: float
    stop: float
    count: int

    def __post_init__(self):
        single = self.count == 1 and self.start == self.stop
        if not (np.isfinite(self.start) and np.isfinite(self.stop)) or not (self.start < self.stop or single):
            raise GeardynError(f"--{self.name}: need START < STOP, got {self.start}:{self.stop}")
        if int(self.count) != self.count or self.count < (1 if single else 2):
            raise GeardynError(f"--{self.name}: COUNT must be a whole number >= 2, got {self.count}")

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, int(self.count))

    def text(self) -> str:
        return f"{self.start:g}:{self.stop:g}:{self.count}"


class Interrupted(GeardynError):
    """The run was interrupted; the store holds every line finished so far."""


def _line_task(params: dict, b: float, omegas: np.ndarray, direction: str, method: str,
               options: dict, names: tuple[str, str] = ("b", "omega")):
    """One line (picklable, for worker processes and Dask): ``names`` = (y axis, x axis)."""
    base = GearParams.from_mapping({k: v for k, v in params.items() if k not in names})
    order = omegas if direction == "up" else omegas[::-1]
    line = [base.replace(**{names[0]: float(b), names[1]: float(w)}) for w in order]
    out = METHODS[method](line, MapOptions(**options))
    if direction == "down":
        out = {k: v[::-1] for k, v in out.items()}
    return out


def _attrs(params, omega, b, method, sweep, options) -> dict:
    fixed = {k: v for k, v in params.as_dict().items() if k not in (b.name, omega.name)}  # the axes
    # other axes than (Omega, b) are named; a default map's attributes stay as they were
    axes = {} if (omega.name, b.name) == ("omega", "b") else {"x_axis": omega.name, "y_axis": b.name}
    return {"params": json.dumps(fixed, sort_keys=True),
            f"{omega.name}_grid": omega.text(), f"{b.name}_grid": b.text(), "method": method, "sweep": sweep,
            "options": json.dumps(dataclasses.asdict(options), sort_keys=True), **axes}


def _empty_dataset(omega, b, sweeps, attrs):
    import xarray as xr

    shape = (len(sweeps), b.count, omega.count)
    dims = ("sweep", b.name, omega.name)
    data = {f: (dims, np.full(shape, fill, dtype=dtype)) for f, (dtype, fill) in FIELDS.items()}
    data["done"] = (("sweep", b.name), np.zeros(shape[:2], dtype=bool))
    ds = xr.Dataset(data, coords={"sweep": list(sweeps), b.name: b.values, omega.name: omega.values},
                    attrs={**attrs, "geardyn_version": __version__})
    for name in ds.variables:   # an axis other than Omega or b is named by its parameter
        ds[name].attrs.update(long_name=_LONG_NAMES.get(name, f"parameter {name}"), units="1")
    ds["status"].attrs.update(flag_attrs(_LONG_NAMES["status"]))
    ds["impact"].attrs.update(_IMPACT_FLAGS)
    return ds


def _typed_flags(ds):
    """Give flag_values the type of their variable again (CF requires it; Zarr's JSON attributes
    keep only plain numbers)."""
    for var in ds.data_vars.values():
        if "flag_values" in var.attrs:
            var.attrs["flag_values"] = np.asarray(var.attrs["flag_values"], dtype=var.dtype)
    return ds


def to_netcdf(ds, path: Path) -> None:
    """Write a Dataset to NetCDF-4 (h5netcdf), every variable zlib-compressed, strings as
    fixed-width characters.

    h5netcdf writes variable-length strings to the HDF5 global heap, about 24
    bytes per element and uncompressed: 1.4 MB of the default map's 3.4 MB
    for motion, label and message, most of them short or empty. As character
    arrays they compress like the rest; they read back as the same strings.
    """
    ds = ds.copy()
    encoding = {}
    for name, var in list(ds.variables.items()):
        encoding[name] = {"zlib": True, "complevel": 4} if var.dims else {}
        if var.dtype.kind in "OUT":
            encoding[name]["dtype"] = "S1"
        if var.dtype.kind == "T":    # numpy's StringDType (Zarr reads strings so) casts via object
            ds[name] = var.astype(object)
    ds.to_netcdf(path, engine="h5netcdf", encoding=encoding)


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
    encoding = {v: {"chunks": (1, 1, omega.count)} for v in FIELDS}
    encoding["done"] = {"chunks": (1, 1)}
    # Zarr format 2: fixed-width strings (motion, label, status) have a
    # specification there, so other Zarr readers can open the store
    ds.to_zarr(store, mode="w", encoding=encoding, consolidated=False, zarr_format=2)
    return ds


def _write_line(store: Path, k: int, j: int, line: dict, omega_count: int,
                dims: tuple[str, str, str] = ("sweep", "b", "omega")):
    import xarray as xr

    region = {dims[0]: slice(k, k + 1), dims[1]: slice(j, j + 1), dims[2]: slice(0, omega_count)}
    part = xr.Dataset({f: (dims, np.asarray(line[f], dtype=dtype)[None, None, :])
                       for f, (dtype, _) in FIELDS.items()})
    part.to_zarr(store, region=region, consolidated=False)
    # the flag last: a line killed half-written is computed again on resume
    flag = xr.Dataset({"done": (dims[:2], np.ones((1, 1), dtype=bool))})
    flag.to_zarr(store, region={dims[0]: slice(k, k + 1), dims[1]: slice(j, j + 1)}, consolidated=False)


def compute_map(params: GearParams = GearParams(), omega: Axis | tuple = (1.0, 2.0, 201),
                b: Axis | tuple = (0.0, 0.5, 101), *, method: str = "cpnf", sweep: str = "up",
                options: MapOptions = MapOptions(), store: str | Path | None = None,
                resume: bool = False, overwrite: bool = False, workers: int | None = None,
                scheduler: str | None = None, progress: bool | None = None):
    """The (Omega, b) map as an xarray Dataset, written line by line to ``store`` when given.

    ``omega`` and ``b`` are the x and y axes: by default Omega and b, but an
    `Axis` may name any other scalar parameter (``Axis("fm", 0.1, 0.4, 61)``).
    Each line is swept along the x axis with the attractor carried; the
    dataset's dimensions are (sweep, y name, x name).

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
    _check_axes(omega, b)
    params.replace(**{b.name: b.start, omega.name: omega.start})   # the grid's corners must be valid
    params.replace(**{b.name: b.stop, omega.name: omega.stop})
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
        return pdict, float(b.values[j]), om, sweeps[k], method, odict, (b.name, omega.name)

    # progress=None: a bar on a terminal only
    bar = tqdm(total=len(todo), unit="line", desc=f"map {method}",
               disable=None if progress is None else not progress)
    try:
        for (k, j), line in _run(todo, task, workers, scheduler):
            if store is not None:
                _write_line(store, k, j, line, omega.count, ("sweep", b.name, omega.name))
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
        return _typed_flags(xr.open_zarr(store, consolidated=False).load())
    for (k, j), line in results.items():
        for f in FIELDS:
            ds[f].values[k, j] = line[f]
        ds["done"].values[k, j] = True
    return ds


def _check_axes(x: Axis, y: Axis) -> None:
    """Both axes are distinct scalar parameters of `GearParams`."""
    scalars = [f.name for f in dataclasses.fields(GearParams)
               if f.name != "_array" and f.name not in HARMONIC_FIELDS]
    for axis in (x, y):
        if axis.name not in scalars:
            raise GeardynError(f"map axis {axis.name!r}: not a scalar parameter (one of {', '.join(scalars)})")
    if x.name == y.name:
        raise GeardynError(f"map axes: x and y are both {x.name!r}; give two different parameters")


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
        ds = xr.open_zarr(store, consolidated=False).load()
    except Exception as exc:  # noqa: BLE001
        raise GeardynError(f"{str(store)!r} is not a geardyn map store ({exc})") from None
    return _typed_flags(ds)


def export_map(store: str | Path, out: str | Path) -> Path:
    """Write a map store to NetCDF-4."""
    out = Path(out)
    if out.suffix != ".nc":
        raise GeardynError(f"export: the output must be a .nc file, got {str(out)!r}")
    ds = load_map(store)
    out.parent.mkdir(parents=True, exist_ok=True)
    to_netcdf(ds, out)
    return out
