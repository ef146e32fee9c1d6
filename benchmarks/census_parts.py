"""Where a census map's time goes, part by part, against its plain map (one process, CPU seconds).

    .venv/bin/python benchmarks/census_parts.py                 # the 41 x 21 map, K = 16
    .venv/bin/python benchmarks/census_parts.py --grid 41x11 --census 8

Each line of the grid (Omega 1..2, b 0..0.5, swept up) is computed twice in
this process: its plain sweep, then the same line with the census. A timer
wraps each part of the census (the starts' transients, the identification of
what a start reached, carrying the attractors, the sweep's attractors rebuilt,
the Sobol samples), and each part is printed in units of the plain map's time:
a census map of at most 4 plain maps (issue 18) leaves its census 3 of them.
CPU time of the process, so another job on the machine changes the ratios
little.
"""

import argparse
import collections
import dataclasses
import time

import numpy as np

import geardyn.analyses.census as census
import geardyn.analyses.census_line as census_line
from geardyn.analyses.mapline import map_line
from geardyn.analyses.sweep import MapOptions
from geardyn.batch.maps import compute_map
from geardyn.models.params import GearParams

PARTS = {census: ("settle_run", "identify", "sobol_states"),
         census_line: ("carry", "sweep_attractor")}


def timed(module, name, seconds, calls):
    """Replace module.name by itself with a CPU timer around it."""
    inner = getattr(module, name)

    def wrapper(*args, **kwargs):
        t0 = time.process_time()
        try:
            return inner(*args, **kwargs)
        finally:
            seconds[name] += time.process_time() - t0
            calls[name] += 1
    setattr(module, name, wrapper)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", default="41x21", help="N x M points (Omega x b)")
    ap.add_argument("--census", type=int, default=16, help="Sobol starts a point (K)")
    args = ap.parse_args()
    n, m = (int(v) for v in args.grid.split("x"))
    # the kernels loaded (or compiled) before anything is timed
    compute_map(omega=(1.3, 1.5, 4), b=(0.1, 0.3, 2), workers=1, progress=False,
                options=MapOptions(census=4))
    seconds, calls = collections.Counter(), collections.Counter()
    for module, names in PARTS.items():
        for name in names:
            timed(module, name, seconds, calls)
    params = {**GearParams().as_dict(), "model": "gear6"}
    omegas = np.linspace(1.0, 2.0, n)
    plain, with_census = 0.0, 0.0
    for b in np.linspace(0.0, 0.5, m):
        for k, options in ((0, MapOptions()), (1, MapOptions(census=args.census))):
            t0 = time.process_time()
            map_line(params, float(b), omegas, "up", "cpnf", dataclasses.asdict(options))
            dt = time.process_time() - t0
            plain, with_census = (plain + dt, with_census) if k == 0 else (plain, with_census + dt)
    print(f"{n} x {m} map, K = {args.census}, one process (CPU s)")
    print(f"  plain lines                {plain:7.2f}   1")
    print(f"  census lines (plain incl.) {with_census:7.2f}   {with_census / plain:5.2f} plain maps")
    for name, s in seconds.most_common():
        print(f"  {name:16s} {calls[name]:6d}x {s:7.2f}   {s / plain:5.2f} plain maps")


if __name__ == "__main__":
    main()
