"""A read-only install run by another user imports and computes (issue: no numba cache locator)."""

import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import geardyn

NOBODY = 65534


def _read_only_copy() -> Path:
    """The package copied to a directory nobody may write, but everybody may read."""
    root = Path(tempfile.mkdtemp(prefix="geardyn-ro-"))
    shutil.copytree(Path(geardyn.__file__).parent, root / "geardyn",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for path in [root, *root.rglob("*")]:
        mode = stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH
        if path.is_dir():
            mode |= stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH
        path.chmod(mode)
    return root


def _as_nobody(root: Path, code: str, tmp: Path) -> subprocess.CompletedProcess:
    """Run ``code`` as nobody, with ``tmp`` as its temporary directory (TMPDIR)."""
    env = {"PATH": "/usr/bin:/bin", "HOME": "/nonexistent", "PYTHONPATH": str(root),
           "PYTHONDONTWRITEBYTECODE": "1", "TMPDIR": str(tmp)}
    return subprocess.run(["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups",
                           sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=900)


pytestmark = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("setpriv") is None,
                                reason="needs root and setpriv to run as another user")


def _nobody_reaches_the_interpreter() -> str | None:
    """Why nobody cannot run this interpreter with its packages (None when it can).

    The tests run the venv's Python as another user: a checkout under a directory closed to
    others (mode 700, e.g. ``mktemp -d``) hides the venv's site-packages from that user, and
    every run would fail on ``import numpy`` for a reason that is not geardyn's."""
    run = subprocess.run(["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups",
                          sys.executable, "-c", "import numpy, numba"], env={"PATH": "/usr/bin:/bin"},
                         capture_output=True, text=True, timeout=300)
    if run.returncode == 0:
        return None
    last = (run.stderr.strip().splitlines() or ["no message"])[-1]
    return (f"user nobody cannot run {sys.executable} with its packages ({last}): the checkout lies in a "
            "directory other users may not enter; clone it where they may (chmod 755 on its parents)")


@pytest.fixture(scope="module")
def read_only_root():
    why = _nobody_reaches_the_interpreter()
    if why is not None:         # on CI a failure that says why; elsewhere a skip that says why
        (pytest.fail if os.environ.get("CI") == "true" else pytest.skip)(why)
    root = _read_only_copy()
    yield root
    for path in [root, *root.rglob("*")]:
        path.chmod(0o700)
    shutil.rmtree(root)


@pytest.fixture
def nobody_tmp():
    """A temporary directory of this test alone that nobody may write: two runs of the suite on
    one machine never share (or remove) each other's cache. pytest's tmp_path lies under a
    directory only its owner may enter, so this one is made beside it, in the system's."""
    path = Path(tempfile.mkdtemp(prefix="geardyn-nobody-"))
    path.chmod(0o1777)
    yield path
    shutil.rmtree(path)


def test_read_only_install_caches_in_a_temporary_directory(read_only_root, nobody_tmp):
    code = ("import geardyn, tempfile; from geardyn.kernel import _cache; "
            "from geardyn.models.sdof import SdofParams; from geardyn.numerics.integrate import flow; "
            "fl = flow(SdofParams(omega=1.0), [0.3, 0.0], 2, monodromy=True); "
            "print(fl.status, _cache.CACHE_DIR, tempfile.gettempdir())")
    run = _as_nobody(read_only_root, code, nobody_tmp)
    assert run.returncode == 0, run.stderr
    status, cache_dir, tmp = run.stdout.split()
    assert tmp == str(nobody_tmp)
    assert status == "ok" and cache_dir == f"{tmp}/geardyn-{NOBODY}"
    assert "Warning" not in run.stderr
    assert any(Path(cache_dir).rglob("*.nbi")), "the kernels should have been cached there"


def test_no_writable_directory_at_all_warns_once_and_runs_uncached(read_only_root, nobody_tmp):
    code = ("import tempfile; tempfile.tempdir = '/nonexistent'; import geardyn; "
            "from geardyn.kernel import _cache; print(_cache.CACHE_DIR)")
    run = _as_nobody(read_only_root, code, nobody_tmp)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["None"]
    warning = [line for line in run.stderr.splitlines() if "RuntimeWarning" in line]
    assert len(warning) == 1 and "no writable cache directory" in warning[0]
