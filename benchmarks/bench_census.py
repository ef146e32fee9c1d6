"""Coexisting attractors: basin-portrait wall time and the census-map / plain-map ratio.

    .venv/bin/python benchmarks/bench_census.py [--repeat N] [--no-basins]

1. `geardyn basins` at b = 0.2, Omega = 1.36 (a single-sided and a
   double-sided P2 coexist), 201 x 201 states of the (x5, x6) plane, on all
   local cores; target under 60 s on 2 cores.
2. The 41 x 21 map of the default plane, plain (CPNF) and with a census of
   K = 16 Sobol states per point (``--census 16``), both on all cores;
   target (issue 18): the census map within 4 times the plain one. ``--repeat N``
   times the pair N times, alternately, and prints every ratio and their median.

Wall times, and CPU seconds of this process and its workers (on a shared
machine the CPU time divided by the cores says more than the wall time);
numba is warmed up first.
"""

import argparse
import os
import time

import numpy as np

from geardyn.analyses.basins import BasinSlice, basin_portrait
from geardyn.batch.maps import compute_map
from geardyn.models.params import GearParams
from geardyn.analyses.sweep import MapOptions


def cpu_seconds():
    """CPU time of this process and of its finished worker processes."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def timed(f, *a, **kw):
    t0, c0 = time.perf_counter(), cpu_seconds()
    out = f(*a, **kw)
    return time.perf_counter() - t0, cpu_seconds() - c0, out


def basins():
    """The 201 x 201 portrait at b = 0.2, Omega = 1.36, timed."""
    wall, cpu, pt = timed(basin_portrait, GearParams(b=0.2, omega=1.36), BasinSlice())
    shares = ", ".join(f"{a.label} {f:.1%}" for a, f in zip(pt.attractors, pt.fractions()))
    print(f"basins 201 x 201, b = 0.2, Omega = 1.36: {wall:.1f} s wall, {cpu:.1f} CPU s "
          f"({cpu / os.cpu_count():.1f} s per core)  [target < 60 s: "
          f"{'met' if wall < 60 else 'MISSED'}]; {shares}; not identified "
          f"{int((pt.labels < 0).sum())}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=1, help="plain and census maps N times (1)")
    ap.add_argument("--no-basins", action="store_true", help="skip the basin portrait")
    args = ap.parse_args()
    compute_map(omega=(1.3, 1.5, 4), b=(0.1, 0.3, 2), options=MapOptions(census=2), workers=1,
                progress=False)                                    # warm-up
    print(f"cpus: {os.cpu_count()}; load average {os.getloadavg()[0]:.1f}")
    if not args.no_basins:
        basins()
    grid = dict(omega=(1.0, 2.0, 41), b=(0.0, 0.5, 21), progress=False)
    ratios = []
    for _ in range(args.repeat):
        t_plain, _, plain = timed(compute_map, **grid)
        t_census, _, cen = timed(compute_map, **grid, options=MapOptions(census=16))
        ratios.append(t_census / t_plain)
        print(f"map 41 x 21 on all cores: plain {t_plain:.1f} s, census K = 16 {t_census:.1f} s "
              f"wall; ratio {ratios[-1]:.1f}", flush=True)
    n = cen["n_attractors"].values
    ratio = float(np.median(ratios))
    print(f"census map / plain map, median of {len(ratios)}: {ratio:.1f}  "
          f"[target <= 4: {'met' if ratio <= 4 else 'MISSED'}]")
    print(f"  points with more than one attractor: {np.mean(n > 1):.1%}; where the sweep's "
          f"impact state is below the worst case: "
          f"{np.mean(plain['impact'].values < cen['worst_impact'].values):.1%}")
    # the pool's workers are not waited for, so their CPU time is not counted above: the CPU
    # ratio from every 4th line in this process
    sub = dict(grid, b=(0.0, 0.5, 6), workers=1)
    _, c_plain, _ = timed(compute_map, **sub)
    _, c_census, _ = timed(compute_map, **sub, options=MapOptions(census=16))
    print(f"  in one process, 6 of the 21 lines: plain {c_plain:.1f} CPU s, census "
          f"{c_census:.1f} CPU s; ratio {c_census / c_plain:.1f}")


if __name__ == "__main__":
    main()
