"""The tree a benchmark compares with, and how a benchmark runs either tree in a fresh process.

Shared by bench_command.py, bench_compute.py and bench_curves.py (run as scripts from this
folder, which puts it on their path).
"""

import os
import resource
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The code before issue 18, every same-run ratio's baseline.
BASE_COMMIT = "6425093"


def env_for(src: Path) -> dict:
    """The environment that makes ``python`` import the tree ``src`` with its own numba cache."""
    return {**os.environ, "PYTHONPATH": str(src / "src"), "NUMBA_CACHE_DIR": str(src / ".numba-cache")}


def baseline(path: Path) -> Path:
    """A worktree of `BASE_COMMIT` at ``path``, made if missing."""
    if not (path / "src" / "geardyn").is_dir():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), BASE_COMMIT],
                       check=True)
    return path


def children_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes and theirs, so far."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime
