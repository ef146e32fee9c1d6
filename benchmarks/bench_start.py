"""Start-up cost: the first ``geardyn point`` and a map on a cold numba cache, against warm.

    .venv/bin/python benchmarks/bench_start.py [--src DIR] [--map 41x21]
    .venv/bin/python benchmarks/bench_start.py --fresh-venv [--map 41x21]

Each cold run gets a fresh, empty cache directory (NUMBA_CACHE_DIR), which is
what a fresh install sees; the warm run repeats it on the filled cache. The
install step (``python -m geardyn.kernel``, which the Makefile runs after
pip) is timed on an empty cache too, and the first ``geardyn point`` after
it. The map runs on two worker processes, so a kernel compiled in every
worker would show as a cold cost of several compilations.

The default mode runs the source tree ``--src`` (e.g. an older checkout, to
measure it the same way) with this interpreter. ``--fresh-venv`` measures
what a new user gets: a new virtual environment in a temporary directory,
the project installed into it by pip (not editable, versions pinned by
constraints.txt; this downloads or takes from pip's cache every dependency
and takes minutes), and every command run by that environment's Python.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(cmd, env):
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def fresh_venv(tmp: Path, project: Path, constraints: Path) -> str:
    """A new venv under tmp with the project pip-installed into it; returns its Python."""
    venv = tmp / "venv"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    subprocess.run([python, "-m", "pip", "install", "--quiet", "-c", str(constraints), str(project)],
                   check=True)
    print(f"fresh venv with the project installed by pip in {time.perf_counter() - t0:.0f} s")
    return python


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", default=str(ROOT / "src"), help="source tree (default mode)")
    ap.add_argument("--fresh-venv", action="store_true",
                    help="install the project into a new venv and measure that instead")
    ap.add_argument("--project", default=str(ROOT), help="project to install (--fresh-venv)")
    ap.add_argument("--constraints", default=str(ROOT / "constraints.txt"))
    ap.add_argument("--map", default="41x21", metavar="NxM", help="map size (Omega x b)")
    args = ap.parse_args()
    n, m = (int(v) for v in args.map.split("x"))
    with tempfile.TemporaryDirectory() as tmp:
        base = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
        if args.fresh_venv:
            python = fresh_venv(Path(tmp), Path(args.project), Path(args.constraints))
            what = f"fresh venv of {args.project}"
        else:
            python = sys.executable
            base["PYTHONPATH"] = args.src
            what = f"source {args.src}"

        def env(cache):
            return {**base, "NUMBA_CACHE_DIR": str(Path(tmp) / cache)}

        point = [python, "-m", "geardyn.cli", "point"]
        cold_point = timed(point, env("point"))
        warm_point = timed(point, env("point"))
        # an older tree (--src) may have no install step
        has_step = args.fresh_venv or (Path(args.src) / "geardyn" / "kernel" / "__main__.py").exists()
        if has_step:
            install = timed([python, "-m", "geardyn.kernel"], env("installed"))
            installed_point = timed(point, env("installed"))
        grid = [python, "-m", "geardyn.cli", "map", f"--omega=1.0:2.0:{n}", f"--b=0.0:0.5:{m}",
                "--workers=2", "--no-plot"]
        cold_map = timed(grid + ["--out", f"{tmp}/cold.zarr"], env("map"))
        warm_map = timed(grid + ["--out", f"{tmp}/warm.zarr"], env("map"))
    print(what)
    print(f"geardyn point: {cold_point:.1f} s on a cold cache, {warm_point:.1f} s warm  "
          f"[target cold <= 5 s: {'met' if cold_point <= 5 else 'MISSED'}]")
    if has_step:
        print(f"install step (python -m geardyn.kernel, every model) on a cold cache: "
              f"{install:.1f} s; then the first geardyn point: {installed_point:.1f} s  "
              f"[target <= 5 s: {'met' if installed_point <= 5 else 'MISSED'}]")
    else:
        print("no install step (python -m geardyn.kernel) in this tree")
    print(f"{n} x {m} map, 2 workers: {cold_map:.1f} s cold, {warm_map:.1f} s warm, "
          f"difference {cold_map - warm_map:.1f} s  [target <= 10 s: "
          f"{'met' if cold_map - warm_map <= 10 else 'MISSED'}]")


if __name__ == "__main__":
    main()
