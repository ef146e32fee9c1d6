"""Where the compiled kernels are cached, and the decorator that compiles them.

numba's own cache locators write next to the source (``__pycache__``) or
under the home directory; on a read-only install run by another user
neither is writable and ``cache=True`` fails at import. geardyn therefore
brings its own locator for its kernel files: ``NUMBA_CACHE_DIR`` when the
user set it, else a per-user cache directory, else a directory in the
system's temporary directory, else no cache (with one warning).

The locator also stamps every cached kernel with one hash of all the
kernel and model sources. The generic kernel is compiled once per model
(`geardyn.kernel.compiled`) and calls functions defined in other files,
and numba's per-file stamp would keep a stale kernel when only a model
file changed.

Two of the names used are private to numba: the locator hooks
(``numba.core.caching._CacheLocator``, ``CacheImpl._locator_classes``) and
the target option ``_nrt``. Each has a fallback with one warning: without
the hooks the kernels are not cached (numba's own locators would key the
per-model instances of the one template file alike), without ``_nrt``
`jit_noalloc` compiles with reference counting (slower, the same numbers).
pyproject.toml bounds numba to the minor release tested with both.
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
import warnings
from pathlib import Path

from numba import config, njit

_PACKAGE = Path(__file__).resolve().parent.parent
#: The files whose contents stamp the cache: a change to any of them recompiles all kernels.
SOURCES = tuple(sorted([*(_PACKAGE / "kernel").glob("*.py"), *(_PACKAGE / "models").glob("*.py")]))


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def candidate_dirs() -> list[Path]:
    """Cache directories in order of preference (the first writable one is used)."""
    out = []
    if config.CACHE_DIR:
        out.append(Path(config.CACHE_DIR))
    try:
        out.append(Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "geardyn")
    except RuntimeError:        # no home directory at all
        pass
    user = os.getuid() if hasattr(os, "getuid") else "user"
    out.append(Path(tempfile.gettempdir()) / f"geardyn-{user}")
    return out


def choose_cache_dir(candidates=None) -> Path | None:
    """The first writable directory of ``candidates`` (default `candidate_dirs`), or None."""
    for path in candidate_dirs() if candidates is None else candidates:
        if _writable(path):
            return path
    return None


CACHE_DIR = choose_cache_dir()


@functools.lru_cache(maxsize=1)
def source_stamp() -> str:
    digest = hashlib.sha256()
    for path in SOURCES:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cache_hooks():
    """numba's cache-locator hooks, ``(caching._CacheLocator, caching.CacheImpl._locator_classes)``,
    or None when this numba lacks them (both are private: a release may rename them)."""
    try:
        from numba.core import caching
        base, classes = caching._CacheLocator, caching.CacheImpl._locator_classes
    except (ImportError, AttributeError):
        return None
    return (base, classes) if isinstance(base, type) and isinstance(classes, list) else None


def nrt_option() -> dict:
    """``{"_nrt": False}`` when this numba has the private target option ``_nrt``, else {}."""
    try:
        from numba.core.cpu import CPUTargetOptions
    except ImportError:
        return {}
    return {"_nrt": False} if hasattr(CPUTargetOptions, "_nrt") else {}


def make_locator(base):
    """geardyn's locator class on numba's ``base`` locator class."""

    class _Locator(base):
        """Caches geardyn's kernel files under `CACHE_DIR`, stamped by `source_stamp`."""

        def __init__(self, py_func, py_file):
            # numba reads _py_file (e.g. for its "cannot cache" warning)
            self._py_file = py_file
            self._path = str(CACHE_DIR / self.get_suitable_cache_subpath(py_file))
            # The generic kernel is instantiated once per model from one file:
            # its module name tells the instances apart.
            self._name = f"{py_func.__module__}-{py_func.__code__.co_firstlineno}"

        def get_cache_path(self):
            return self._path

        def get_source_stamp(self):
            return source_stamp()

        def get_disambiguator(self):
            return self._name

        @classmethod
        def from_function(cls, py_func, py_file):
            if CACHE_DIR is None or Path(py_file).resolve() not in SOURCES:
                return None
            return cls(py_func, py_file)

    return _Locator


def install_locator(hooks) -> bool:
    """Put geardyn's locator first among numba's (``hooks`` from `cache_hooks`); False (and one
    warning) when there is no cache directory or numba lacks the hooks: kernels are then
    compiled in every process. numba's own locators are no fallback: they key a cache entry by
    file and function, and the generic kernel is one file compiled once per model."""
    if CACHE_DIR is None:
        warnings.warn("geardyn: no writable cache directory (tried "
                      f"{', '.join(map(str, candidate_dirs()))}); kernels are compiled in every process",
                      RuntimeWarning, stacklevel=2)
        return False
    if hooks is None:
        import numba
        warnings.warn(f"geardyn: numba {numba.__version__} has no numba.core.caching._CacheLocator / "
                      "CacheImpl._locator_classes; kernels are not cached and are compiled in every "
                      "process", RuntimeWarning, stacklevel=2)
        return False
    global _Locator
    base, classes = hooks
    if _Locator is None or not issubclass(_Locator, base):
        _Locator = make_locator(base)
    if _Locator not in classes:
        classes.insert(0, _Locator)
    return True


def noalloc_options() -> dict:
    """The options of `jit_noalloc`: without numba's reference counting where numba offers it
    (the private ``_nrt`` option), else plain (one warning; slower, the same numbers)."""
    opts = nrt_option()
    if not opts:
        import numba
        warnings.warn(f"geardyn: numba {numba.__version__} has no _nrt target option; kernels are "
                      "compiled with reference counting (slower, the same results)",
                      RuntimeWarning, stacklevel=2)
    return opts


#: geardyn's locator class (None until `install_locator` made it).
_Locator = None
CACHED = install_locator(cache_hooks())

# No fastmath: with reassociation a function compiled fresh and the same
# function loaded from the cache can round differently, and a map must be
# bit-identical whichever process (or Dask worker) computes a line. nogil:
# Dask threads run kernels in parallel.
jit = njit(cache=CACHED, error_model="numpy", nogil=True)
#: For the functions that allocate nothing (every kernel function but the
#: entry points): compiled without numba's reference counting (NRT). numba
#: increfs and decrefs every array argument of a function that calls
#: another, an atomic update each; in the stage loop of a step that was a
#: third of the run time. Not cached on their own: an entry point's cache
#: entry holds their code, and writing ~30 files of their own costs time on
#: the first (cold) compile.
jit_noalloc = njit(error_model="numpy", nogil=True, **noalloc_options())
#: `jit_noalloc`, and inlined into its callers by numba (its IR, before LLVM): for the small
#: functions a field calls at every stage of every step, where a call that LLVM does not
#: inline keeps the caller's loop from being optimised across it (the excitation's harmonics
#: cost a quarter of a step as a call). Inlining changes no operation: the same numbers.
jit_inline = njit(inline="always", error_model="numpy", nogil=True, **noalloc_options())
