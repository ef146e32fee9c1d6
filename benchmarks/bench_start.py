"""Start-up cost: the first ``geardyn point`` and a map on a cold numba cache, against warm.

    .venv/bin/python benchmarks/bench_start.py [--src DIR] [--map 41x21]

Each cold run gets a fresh, empty cache directory (NUMBA_CACHE_DIR), which is
what a fresh install sees; the warm run repeats it on the filled cache. The
map runs on two worker processes, so a kernel compiled in every worker
would show as a cold cost of several compilations. ``--src`` points at
another source tree (e.g. an older checkout) to measure it the same way.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed(cmd, env):
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", default=str(Path(__file__).resolve().parent.parent / "src"))
    ap.add_argument("--map", default="41x21", metavar="NxM", help="map size (Omega x b)")
    args = ap.parse_args()
    n, m = (int(v) for v in args.map.split("x"))
    geardyn = [sys.executable, "-m", "geardyn.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        def env(cache):
            return {**os.environ, "PYTHONPATH": args.src, "NUMBA_CACHE_DIR": str(Path(tmp) / cache)}
        point = geardyn + ["point"]
        cold_point = timed(point, env("point"))
        warm_point = timed(point, env("point"))
        grid = ["map", f"--omega=1.0:2.0:{n}", f"--b=0.0:0.5:{m}", "--workers=2", "--no-plot"]
        cold_map = timed(geardyn + grid + ["--out", f"{tmp}/cold.zarr"], env("map"))
        warm_map = timed(geardyn + grid + ["--out", f"{tmp}/warm.zarr"], env("map"))
    print(f"source: {args.src}")
    print(f"geardyn point: {cold_point:.1f} s on a cold cache, {warm_point:.1f} s warm  "
          f"[target cold <= 5 s: {'met' if cold_point <= 5 else 'MISSED'}]")
    print(f"{n} x {m} map, 2 workers: {cold_map:.1f} s cold, {warm_map:.1f} s warm, "
          f"difference {cold_map - warm_map:.1f} s  [target <= 10 s: "
          f"{'met' if cold_map - warm_map <= 10 else 'MISSED'}]")


if __name__ == "__main__":
    main()
