"""The map store: an xarray Dataset in Zarr (format 2) with CF attributes, written line by line.

Dimensions (sweep, y, x): every finished line is written into its own chunk
and then flagged in ``done``, so a killed run leaves a store that a resume
completes, and the result equals an uninterrupted run. A store made with
other parameters, grid, method, sweep, options or code is refused, never
mixed, and only a directory that is a geardyn store (by its attributes) is
ever replaced.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import hashlib
import json
import os
import shutil
from pathlib import Path

import numpy as np

from geardyn import __version__, models
from geardyn.analyses.census_line import ATTRACTOR_FIELDS, POINT_FIELDS
from geardyn.analyses.mapline import Axis, _exact
from geardyn.analyses.sweep import FIELDS, VECTOR_FIELDS, MapOptions
from geardyn.errors import GeardynError, StoreMismatch
from geardyn.kernel._cache import CACHE_DIR
from geardyn.status import flag_attrs
from geardyn.store.schema import cf_attrs, long_name

_IMPACT_FLAGS = {"flag_values": np.array([-1, 0, 1, 2], dtype=np.int8),
                 "flag_meanings": "not_computed no_impact single_sided_impact double_sided_impact"}


#: The functions the workers run for a map: its lines (a census map's too), and the kernel's
#: template, which `geardyn.kernel.compiled` executes from its source, once per model.
_LINE_MODULES = ("geardyn.analyses.mapline", "geardyn.analyses.census_line", "geardyn.kernel.template")


def source_key(root: Path) -> str:
    """A hash of every Python file under ``root`` (names and contents): what the closure of
    `computing_modules` depends on."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def computing_modules() -> tuple[str, ...]:
    """Every geardyn module that a map line can run: the import closure of `_LINE_MODULES`,
    read from the source (every ``import`` statement, inside functions too), with the
    packages each module's import runs (their ``__init__``) and the models the registry
    loads by name. tests/test_maps.py checks it against the files of ``sys.modules`` after map
    lines ran in a fresh process.

    Parsing the sources costs every map command 0.2 to 0.3 s before its first line, so the
    closure is kept in the kernels' cache directory under the hash of the sources
    (`source_key`): found again until a file changes.
    """
    root = Path(__file__).resolve().parent.parent
    cached = None if CACHE_DIR is None else CACHE_DIR / f"computing-modules-{source_key(root)}.json"
    if cached is not None:
        try:
            return tuple(json.loads(cached.read_text()))
        except (OSError, ValueError):      # not there yet, or cut short: made again
            pass
    found = _import_closure(root)
    if cached is not None:
        try:        # whole or not at all: another process may read it meanwhile
            part = cached.with_name(f"{cached.name}.{os.getpid()}")
            part.write_text(json.dumps(found))
            os.replace(part, cached)
        except OSError:
            pass
    return found


def _import_closure(root: Path) -> tuple[str, ...]:

    def path(name: str) -> Path | None:
        rel = Path(*name.split(".")[1:])
        for candidate in (root / rel / "__init__.py", (root / rel).with_suffix(".py")):
            if name.startswith("geardyn") and candidate.is_file():
                return candidate
        return None

    found, queue = set(), list(_LINE_MODULES)
    queue += [f"geardyn.models.{name}" for name in models.NAMES]   # importlib.import_module by name
    while queue:
        name = queue.pop()
        if name in found or path(name) is None:
            continue
        found.add(name)
        parts = name.split(".")
        queue += [".".join(parts[:i]) for i in range(1, len(parts))]   # the packages above it
        for node in ast.walk(ast.parse(path(name).read_text())):
            if isinstance(node, ast.Import):
                queue += [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                queue.append(node.module)
                queue += [f"{node.module}.{alias.name}" for alias in node.names]   # a module or a name
    return tuple(sorted(found))


@functools.cache
def code_stamp() -> str:
    """A hash of the code that computes a map.

    A store started by other code is not resumed, since its finished lines would not
    match the new ones.
    """
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for name in computing_modules():
        rel = Path(*name.split(".")[1:])
        part = root / rel / "__init__.py" if (root / rel).is_dir() else (root / rel).with_suffix(".py")
        digest.update(name.encode())
        digest.update(part.read_bytes())
    return digest.hexdigest()[:16]


def store_attrs(params, omega, b, method, sweep, options, figures: dict | None = None) -> dict:
    """The attributes of a map store: every parameter, the grid, the method, sweep and options."""
    fixed = {k: v for k, v in params.as_dict().items() if k not in (b.name, omega.name)}  # the axes
    # other axes than (Omega, b) are named; a default map's attributes stay as they were
    axes = {} if (omega.name, b.name) == ("omega", "b") else {"x_axis": omega.name, "y_axis": b.name}
    return {"model": models.of(params).name, "params": json.dumps(fixed, sort_keys=True),
            f"{omega.name}_grid": omega.text(), f"{b.name}_grid": b.text(), "method": method,
            "sweep": sweep, "options": json.dumps(dataclasses.asdict(options), sort_keys=True),
            "code": code_stamp(), **axes, **_figure_attrs(figures)}


def _figure_attrs(figures: dict | None) -> dict:
    """How the map is drawn: its figure folder and format, and for a ``--gear`` map the pair
    (``gear``, ``gear_file``: `geardyn.cli.mapaxes.pair_record`), which sets the figures' units and
    lets ``--resume`` alone finish the map in them."""
    if figures is None:
        return {}
    return {"figures": str(figures["dir"]), "figure_format": figures["format"],
            **{k: figures[k] for k in ("gear", "gear_file") if k in figures}}


def store_variables(omega, b, sweeps, attrs) -> tuple[dict, dict]:
    """The empty map's coordinates and variables, ``name -> (dims, values, attributes)``, in the
    order the dataset lists them: what `empty_dataset` builds with xarray and
    `create_store` writes with Zarr alone."""
    shape = (len(sweeps), b.count, omega.count)
    dims = ("sweep", b.name, omega.name)
    model = models.get(attrs["model"])
    components = model.state_names
    data = {}
    for f, (dtype, fill) in FIELDS.items():
        extra = VECTOR_FIELDS.get(f)
        data[f] = ((*dims, extra) if extra else dims,
                   np.full((*shape, len(components)) if extra else shape, fill, dtype=dtype),
                   cf_attrs(f, model))
    data["done"] = (("sweep", b.name), np.zeros(shape[:2], dtype=bool), cf_attrs("done", model))
    data["status"][2].update(flag_attrs(long_name("status", model)))
    data["impact"][2].update(_IMPACT_FLAGS)
    options = json.loads(attrs["options"])
    if options.get("census"):   # a census map: the attractor dimension (census_line)
        data.update(census_variables(shape, options["max_attractors"], dims, model))
    if model.meshes:            # a train: every mesh's metrics (and census) along the mesh dimension
        from geardyn.analyses.train import mesh_variables
        per_mesh = mesh_variables(shape, len(model.meshes), options["max_attractors"] if options.get("census") else 0)
        data.update({k: ((*dims, *extra), values, cf_attrs(k, model)) for k, (extra, values) in per_mesh.items()})
        data["mesh_impact"][2].update(_IMPACT_FLAGS)
    # an axis other than Omega or b is named by its parameter
    coords = {"sweep": (("sweep",), np.array(list(sweeps)), cf_attrs("sweep", model)),
              b.name: ((b.name,), b.values, cf_attrs(b.name, model)),
              omega.name: ((omega.name,), omega.values, cf_attrs(omega.name, model)),
              "component": (("component",), np.array(list(components)), cf_attrs("component", model))}
    if model.meshes:
        coords["mesh"] = (("mesh",), np.array(list(model.meshes)), cf_attrs("mesh", model))
    return coords, data


def empty_dataset(omega, b, sweeps, attrs):
    """The map Dataset of a grid with every point pending."""
    import xarray as xr

    coords, data = store_variables(omega, b, sweeps, attrs)
    return xr.Dataset(data, coords=coords, attrs={**attrs, "geardyn_version": __version__})


def typed_flags(ds):
    """Give flag_values the type of their variable again.

    CF requires it; Zarr's JSON attributes keep only plain numbers.
    """
    for var in ds.data_vars.values():
        if "flag_values" in var.attrs:
            var.attrs["flag_values"] = np.asarray(var.attrs["flag_values"], dtype=var.dtype)
    return ds


def to_netcdf(ds, path: Path) -> None:
    """Write a Dataset to NetCDF-4 (h5netcdf), every variable zlib-compressed, strings as characters.

    h5netcdf writes variable-length strings to the HDF5 global heap, about 24
    bytes per element and uncompressed: 1.4 MB of the default map's 3.4 MB
    for motion, label and message, most of them short or empty. As fixed-width
    character arrays they compress like the rest; they read back as the same strings.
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


#: Attributes every geardyn map store has; a directory without them is not ours.
_STORE_KEYS = ("geardyn_version", "method", "params", "options")


def open_zarr(store: Path):
    """The store as a lazy Dataset.

    A store without consolidated metadata (an older geardyn's, or one another tool
    rewrote) is read without it, silently: xarray's multi-line warning about the
    slower open would bury geardyn's one-line messages.
    """
    import warnings

    import xarray as xr

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Failed to open Zarr store with consolidated",
                                category=RuntimeWarning)
        return xr.open_zarr(store, chunks=None)   # NumPy-backed: no Dask for a plain read


def is_map_store(path: str | Path) -> bool:
    """Whether ``path`` is a directory holding a geardyn map store (by its attributes)."""
    attrs = Path(path) / ".zattrs"   # Zarr format 2 group attributes, readable without zarr
    try:
        found = json.loads(attrs.read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(found, dict):
        return False
    grids = (f"{found.get('x_axis', 'omega')}_grid", f"{found.get('y_axis', 'b')}_grid")   # the axes by name
    return all(k in found for k in _STORE_KEYS + grids)


def read_settings(store: str | Path) -> dict:
    """The settings a store was computed with, as keyword arguments of `compute_map` (``figures``:
    None for a store that does not record them)."""
    store = Path(store)
    if not is_map_store(store):
        raise GeardynError(f"{str(store)!r} is not a geardyn map store")
    attrs = json.loads((store / ".zattrs").read_text())
    try:
        cls = models.get(attrs.get("model", "gear6")).params_class
        x, y = attrs.get("x_axis", "omega"), attrs.get("y_axis", "b")   # the axes' parameters
        return {"params": cls.from_mapping(json.loads(attrs["params"])),
                "omega": Axis.parse(x, attrs[f"{x}_grid"]),
                "b": Axis.parse(y, attrs[f"{y}_grid"]), "method": attrs["method"],
                "sweep": attrs["sweep"], "options": MapOptions(**json.loads(attrs["options"])),
                "figures": ({"dir": attrs["figures"], "format": attrs.get("figure_format", "png")}
                            if "figures" in attrs else None)}
    except (GeardynError, KeyError, TypeError, ValueError) as exc:
        raise GeardynError(f"{str(store)!r}: unreadable settings ({exc})") from None


def differences(stored: dict, wanted: dict) -> list[str]:
    """'key: store X, asked Y' for every setting (parameter, grid, option) that differs."""
    def flat(attrs):
        x, y = attrs.get("x_axis", "omega"), attrs.get("y_axis", "b")
        out = {"x axis": x, "y axis": y, x: attrs.get(f"{x}_grid"), y: attrs.get(f"{y}_grid"),
               "method": attrs.get("method"), "sweep": attrs.get("sweep")}
        for group in ("params", "options"):
            try:
                out.update(json.loads(attrs.get(group, "{}")))
            except ValueError:
                out[group] = attrs.get(group)
        return out

    old, new = flat(stored), flat(wanted)
    return [f"{k}: store {_show(old.get(k))}, asked {_show(new.get(k))}"
            for k in new if old.get(k) != new[k]]


def _show(v) -> str:
    if isinstance(v, list):
        return ",".join(_show(x) for x in v)
    return _exact(v) if isinstance(v, float) else str(v)


def open_group(store: Path, mode: str = "r"):
    """The store as a Zarr group (no xarray: what the workers write with, and what a resume
    reads its ``done`` flags from)."""
    import zarr

    return zarr.open_group(store, mode=mode, zarr_format=2)


def done_flags(store: Path) -> np.ndarray:
    """The store's ``done`` flags, (sweep, y): which lines are written."""
    return np.asarray(open_group(store)["done"][...], dtype=bool)


def open_or_create(store: Path, omega, b, sweeps, attrs, resume: bool, overwrite: bool) -> np.ndarray:
    """Open the store to resume, or create it; refuse anything that would lose a file. Returns
    the ``done`` flags of its lines (all False for a new store)."""
    name = str(store)
    if store.exists() and not store.is_dir():
        raise GeardynError(f"--out: {name!r} is a file, not a map store (a directory)")
    ours = store.exists() and is_map_store(store)
    if store.exists() and not ours and (resume or overwrite or any(store.iterdir())):
        raise GeardynError(f"--out: {name!r} is not a geardyn map store; nothing was changed "
                           "(--overwrite replaces only a map store)")
    if ours and not (resume or overwrite):
        raise GeardynError(f"--out: {name!r} exists; use --resume to finish it or --overwrite")
    from geardyn.store.outputs import writable_dir
    writable_dir("--out", store)
    if ours and resume:
        stored = json.loads((store / ".zattrs").read_text())
        diff = differences(stored, attrs)
        if diff:
            raise StoreMismatch(f"--resume: {name!r} was computed with other settings; refusing to "
                               f"mix them: {'; '.join(diff)}")
        try:
            old = open_group(store)
            variables = set(old.array_keys())
            done = np.asarray(old["done"][...], dtype=bool)
        except Exception as exc:  # noqa: BLE001 - a damaged store is the user's file problem
            raise GeardynError(f"--resume: cannot read the store {name!r} ({exc})") from None
        missing = [f for f in FIELDS if f not in variables]   # written by an older geardyn
        if missing:
            raise GeardynError(f"--resume: {name!r} has no {', '.join(missing)} (an older "
                               "geardyn wrote it); finish it with that version or use --overwrite")
        if stored.get("code") != attrs["code"] and not done.all():
            raise GeardynError(f"--resume: {name!r} was started by other geardyn code (code stamp "
                               f"{stored.get('code', 'none: an older geardyn')}, this code "
                               f"{attrs['code']}); its lines would not match new ones: finish it "
                               "with that code, or start again with --overwrite")
        return done
    if ours:
        shutil.rmtree(store)
    create_store(store, omega, b, sweeps, attrs)
    return np.zeros((len(sweeps), b.count), dtype=bool)


def _plain(value):
    """An attribute value as JSON takes it (NumPy arrays and scalars as lists and numbers)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value.item() if isinstance(value, np.generic) else value


def create_store(store: Path, omega, b, sweeps, attrs) -> None:
    """Write the empty map as a Zarr (format 2) store, the metadata consolidated once.

    The store is the one xarray's ``to_zarr`` writes for `empty_dataset` (the
    same arrays, dtypes, fill values, attributes and ``_ARRAY_DIMENSIONS``; a
    test compares the two), made by Zarr alone from `store_variables`: only
    the coordinates and the variables whose starting value is not Zarr's
    default fill (status pending, impact not computed) are written, so the
    default store takes a fraction of a second instead of seconds, and no
    xarray Dataset is built before the workers start. Every line variable is
    chunked by line, ``done`` by (sweep, y): each line is its own set of
    chunks, which is what lets every worker write its own lines. Lines write
    data only, never metadata, so the consolidated metadata stays valid
    through every write, a kill and a resume.
    """
    import zarr

    from numcodecs import Zstd

    # Zstd, not zarr's default Blosc: numcodecs' Blosc makes a multiprocessing lock (a named
    # semaphore) in each process that writes, and a worker stopped by SIGTERM leaves it to
    # the resource tracker's "leaked semaphore" warning at the end of an interrupted map.
    compressor = Zstd(level=3)
    coords, data = store_variables(omega, b, sweeps, attrs)
    group = zarr.open_group(store, mode="w", zarr_format=2, attributes={   # one write
        k: _plain(v) for k, v in {**attrs, "geardyn_version": __version__}.items()})
    for name, (dims, values, var_attrs) in {**data, **coords}.items():
        if name in coords:
            chunks = values.shape
        elif name == "done":
            chunks = (1, 1)
        else:
            chunks = (1, 1, omega.count) + values.shape[3:]
        floating = values.dtype.kind == "f"
        array = group.create_array(
            name, shape=values.shape, chunks=chunks, compressors=compressor,
            dtype=str if values.dtype == object else values.dtype,
            fill_value=np.nan if floating else None,   # xarray's fill values: NaN for floats
            attributes={**{k: _plain(v) for k, v in var_attrs.items()}, "_ARRAY_DIMENSIONS": list(dims)})
        default = np.isnan(values).all() if floating else not values.any()
        if name in coords or not default:
            array[...] = values
    zarr.consolidate_metadata(store)


def _line_vars(ds) -> list[str]:
    """The variables a line writes: FIELDS, and the census variables of a census map."""
    return [v for v in ds.data_vars if v != "done"]


def write_line(store: Path, k: int, j: int, line: dict, omega_count: int,
               dims: tuple[str, str, str] = ("sweep", "b", "omega")):
    """Write one finished line (sweep k, line j) into the store."""
    del omega_count, dims   # a line is its whole chunk: the store knows its shape and dimensions
    group = open_group(store, mode="r+")
    for f, v in line.items():
        array = group[f]
        dtype = FIELDS[f][0] if f in FIELDS else (array.dtype if array.dtype.kind in "US" else None)
        array[k, j] = np.asarray(v, dtype=dtype)
    group["done"][k, j] = True


def load_map(store: str | Path):
    """Open a map store (Zarr) as an xarray Dataset.

    Parameters
    ----------
    store : str or path-like
        The store `compute_map` or ``geardyn map`` wrote.

    Returns
    -------
    xarray.Dataset
        The map, lazily loaded.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from geardyn import GearParams, compute_map, load_map
    >>> store = pathlib.Path(tempfile.mkdtemp()) / "m.zarr"
    >>> _ = compute_map(GearParams(), omega=(1.3, 1.6, 4), b=(0.1, 0.1, 1), workers=1, progress=False, store=store)
    >>> load_map(store)["label"].shape
    (1, 1, 4)
    """
    store = Path(store)
    if not store.exists():
        raise GeardynError(f"no such map store {str(store)!r}")
    if not is_map_store(store):
        raise GeardynError(f"{str(store)!r} is not a geardyn map store")
    try:
        ds = open_zarr(store).load()
    except Exception as exc:  # noqa: BLE001
        raise GeardynError(f"cannot read the map store {str(store)!r} ({exc})") from None
    return typed_flags(ds)


def export_map(store: str | Path, out: str | Path, overwrite: bool = False) -> Path:
    """Write a map store to NetCDF-4, every variable zlib-compressed.

    Parameters
    ----------
    store : str or path-like
        The Zarr map store.
    out : str or path-like
        The NetCDF file.
    overwrite : bool
        Replace an existing ``out``.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    GeardynError
        ``out`` exists and ``overwrite`` is false, or ``store`` is not a map store.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from geardyn import GearParams, compute_map, export_map
    >>> store = pathlib.Path(tempfile.mkdtemp()) / "m.zarr"
    >>> _ = compute_map(GearParams(), omega=(1.3, 1.6, 4), b=(0.1, 0.1, 1), workers=1, progress=False, store=store)
    >>> export_map(store, store.with_suffix(".nc")).name
    'm.nc'
    """
    from geardyn.store.outputs import output_file

    out = output_file("export", out, overwrite=overwrite, suffixes=(".nc",))
    ds = load_map(store)
    to_netcdf(ds, out)
    return out


def census_variables(shape: tuple, max_attractors: int, dims, model) -> dict:
    """The census variables of a map store of ``shape`` over ``dims`` (sweep, y axis, x axis).

    Filled, with their long names (all dimensionless).
    """
    data = {k: (dims, np.full(shape, v), cf_attrs(k, model))
            for k, v in POINT_FIELDS.items()}
    for k, v in ATTRACTOR_FIELDS.items():
        data[k] = ((*dims, "attractor"),
                   np.full(shape + (max_attractors,), v, dtype="<U16" if isinstance(v, str) else None),
                   cf_attrs(k, model))
    return data
