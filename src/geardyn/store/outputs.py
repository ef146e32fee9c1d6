"""Output paths, checked before any work is done.

A run that computes for minutes and then fails to write its result has lost
the work, and an output that replaces a file the user wanted has lost more.
So every output path is checked first, by one set of rules for every output
(map store, ``--figures``, ``--plot``, ``--out``, ``export``):

- **A missing parent directory is refused**, never created: geardyn creates
  the output itself (a file, a store directory, the ``--figures`` directory)
  inside a directory that exists, so a mistyped path costs one line, not a
  tree of new directories. The directory must also be writable (probed by
  creating a temporary file there, which holds for root and read-only file
  systems too, unlike ``os.access``).
- **An existing output is replaced only when geardyn wrote it** (`is_ours`:
  a figure with matplotlib's metadata, a NetCDF file or Zarr directory with
  a ``geardyn_version`` global attribute, geardyn's JSON or CSV) and the
  user said so (``--overwrite``; a figure is replaced by a new one of its
  own command, which says so).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from geardyn.errors import GeardynError

FIGURE_FORMATS = (".png", ".pdf", ".svg")
#: The head element of geardyn report's HTML page that names its generator (`is_ours` looks for it;
#: `geardyn.plots.report` writes it).
REPORT_GENERATOR = '<meta name="generator" content="geardyn report">'
#: How each figure format starts; with "matplotlib" in its metadata it is ours.
_MAGIC = {".png": b"\x89PNG", ".pdf": b"%PDF", ".svg": b"<?xml"}
_LARGEST_FIGURE = 64 * 2**20
_KINDS = {".nc": ".nc (NetCDF)", ".csv": ".csv"}
#: The first columns of the CSV of ``geardyn diagram --out FILE.csv``.
_CSV_HEAD = "branch,period,"


def writable_dir(option: str, path: str | Path) -> Path:
    """Check that ``path`` is a writable directory or can be created as one in an existing
    directory (nothing is created)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise GeardynError(f"{option}: {str(path)!r} is a file, not a directory")
    _probe(option, path if path.exists() else path.parent, path)
    return path


def output_file(option: str, path: str | Path, overwrite: bool = False, suffixes=None) -> Path:
    """Check an output file: suffix, not a directory, writable existing directory; refuse to
    replace one unless ``overwrite``, and with it unless geardyn wrote the file."""
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        kinds = " or ".join(_KINDS.get(x, x) for x in suffixes)
        raise GeardynError(f"{option}: use a {kinds} file, got {str(path)!r}")
    if path.is_dir():
        raise GeardynError(f"{option}: {str(path)!r} is a directory")
    if path.exists() and not overwrite:
        raise GeardynError(f"{option}: {str(path)!r} exists; add --overwrite to replace it")
    if path.exists() and path.suffix.lower() not in FIGURE_FORMATS and not is_ours(path):
        raise GeardynError(f"{option}: {str(path)!r} exists and was not written by geardyn; nothing was "
                           "changed (--overwrite replaces only a file geardyn wrote)")
    _probe(option, path.parent, path)
    return path


def output_dataset(option: str, path: str | Path, overwrite: bool = False) -> Path:
    """Check a dataset output, a ``.nc`` file or a ``.zarr`` directory, by the same rules."""
    path = Path(path)
    if path.suffix.lower() not in (".nc", ".zarr"):
        raise GeardynError(f"{option}: use a .nc or .zarr path, got {str(path)!r}")
    if path.suffix.lower() == ".nc":
        return output_file(option, path, overwrite=overwrite)
    if path.exists() and not overwrite:
        raise GeardynError(f"{option}: {str(path)!r} exists; add --overwrite to replace it")
    if path.exists() and not is_ours(path):
        raise GeardynError(f"{option}: {str(path)!r} exists and was not written by geardyn; nothing was "
                           "changed (--overwrite replaces only a dataset geardyn wrote)")
    return writable_dir(option, path)


def figure_file(option: str, path: str | Path) -> bool:
    """Check a figure path; True when it replaces an earlier figure of ours.

    An existing file that is not a figure written by matplotlib in the same
    format is refused: it is not ours to replace.
    """
    path = output_file(option, path, overwrite=True, suffixes=FIGURE_FORMATS)
    if not path.exists():
        return False
    if not is_figure(path):
        raise GeardynError(f"{option}: {str(path)!r} exists and is not a figure written by geardyn; "
                           "remove it or choose another name")
    return True


def figure_dir(option: str, path: str | Path, names) -> Path:
    """Check a directory of figures: writable (or creatable in an existing directory), and each
    of ``names`` in it absent or ours."""
    path = writable_dir(option, path)
    for name in names:
        if (path / name).exists():
            figure_file(option, path / name)
    return path


def is_figure(path: Path) -> bool:
    """Whether ``path`` is a PNG, PDF or SVG written by matplotlib (its metadata says so)."""
    magic = _MAGIC.get(path.suffix.lower())
    try:
        if magic is None or not path.is_file() or path.stat().st_size > _LARGEST_FIGURE:
            return False
        data = path.read_bytes()
    except OSError:
        return False
    return data.startswith(magic) and b"matplotlib" in data.lower()


def is_ours(path: str | Path) -> bool:
    """Whether geardyn wrote ``path``: by its global attributes (NetCDF, Zarr), its keys (the
    JSON of ``curves``), its header (the CSV of ``diagram``, the HTML of ``report``) or its metadata (figures)."""
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        if suffix in FIGURE_FORMATS:
            return is_figure(path)
        if suffix == ".zarr" or path.is_dir():
            attrs = json.loads((path / ".zattrs").read_text())
            return isinstance(attrs, dict) and "geardyn_version" in attrs
        if suffix == ".nc":
            return _netcdf_is_ours(path)
        if suffix == ".json":
            data = json.loads(path.read_text())
            return isinstance(data, dict) and {"parameters", "curves"} <= set(data)
        if suffix == ".html":   # geardyn report's file names its generator in the head
            with path.open(errors="replace") as f:
                return REPORT_GENERATOR in f.read(4096)
        if suffix == ".csv":
            with path.open() as f:
                return f.readline().startswith(_CSV_HEAD)
    except (OSError, ValueError, UnicodeDecodeError):
        return False
    return False


def _netcdf_is_ours(path: Path) -> bool:
    """A NetCDF-4 (HDF5) file with a ``geardyn_version`` global attribute."""
    import h5py

    try:
        if not h5py.is_hdf5(path):
            return False
        with h5py.File(path, "r") as f:
            return "geardyn_version" in f.attrs
    except OSError:
        return False


#: geardyn's own folder for the outputs it names by default (``map --out results/map.zarr``,
#: ``basins --out results/basins.nc``): created in the current directory when missing, so the
#: defaults work in a fresh one. Every other missing directory is refused.
RESULTS_DIR = "results"


def _probe(option: str, directory: Path, target: Path) -> None:
    """Refuse a missing or unwritable ``directory`` (creating and removing a temporary file in it);
    `RESULTS_DIR` of the current directory is created instead."""
    here = directory.absolute()
    if not here.exists() and here == Path.cwd() / RESULTS_DIR:
        try:
            here.mkdir()
        except OSError as exc:
            raise GeardynError(f"{option}: cannot write {str(target)!r}: cannot create {RESULTS_DIR!r} "
                               f"({exc.strerror})") from None
    if not here.exists():
        missing = here
        while not missing.parent.exists():
            missing = missing.parent
        if missing.parent.is_dir():
            raise GeardynError(f"{option}: cannot write {str(target)!r}: no directory {str(directory)!r} "
                               "(geardyn creates no missing directory; create it first)")
        here = missing.parent
    if not here.is_dir():
        raise GeardynError(f"{option}: cannot write {str(target)!r}: {str(here)!r} is not a directory")
    try:
        with tempfile.TemporaryFile(dir=here):
            pass
    except OSError as exc:
        raise GeardynError(f"{option}: cannot write {str(target)!r}: {exc.strerror} "
                           f"in {str(here)!r}") from None
