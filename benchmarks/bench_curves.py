"""The bifurcation curves of the default plane at max-period 8: time against the code before, and how well
they explain a map.

    .venv/bin/python benchmarks/bench_curves.py [--repeat 2] [--base /tmp/base]
    .venv/bin/python benchmarks/bench_curves.py --explain [--map-store results/map101x51.zarr]

Alternately, ``--repeat`` times, `compute_curves` on Omega 1..2, b 0..0.5 (5
seeding diagrams along each axis on two processes, max period 8, after a
warm-up) for this tree and for the baseline tree ``--base`` (a ``git worktree``
of 6425093, made if missing), each in a fresh process with its own numba cache.
Prints the wall times, this tree over the baseline (median; issue 18's target
<= 0.5), the CPU seconds of each process with its workers (imports and warm-up
included; on a loaded machine a steadier ratio than wall time), and compares
the curves found: their count, types and periods, the points of each curve,
and the largest distance between the two trees' points (in the two parameters
and the section state). With ``--explain`` it also writes this
tree's curves to results/curves.nc, computes (or reuses) the 101 x 51 CPNF map
with two workers and prints the fraction of pixel pairs with a different period
or impact state that have a curve between them (target: at least 95 %).
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from baselines import BASE_COMMIT, ROOT, baseline, children_cpu, env_for

CURVES = """
import sys, time
import numpy as np
try:
    from geardyn.batch.curves import compute_curves
    from geardyn.models.params import GearParams
except ImportError:   # the layout before the rooms
    from geardyn.curves import compute_curves
    from geardyn.params import GearParams
max_period, out = int(sys.argv[1]), sys.argv[2]
p = GearParams()
compute_curves(p, (1.5, 1.55), (0.05, 0.1), seeds=1, max_period=1)    # the kernel loaded
t0 = time.perf_counter()
ds = compute_curves(p, (1.0, 2.0), (0.0, 0.5), seeds=5, max_period=max_period, workers=2)
print(time.perf_counter() - t0)
np.savez(out, type=ds["type"].values.astype(str), period=ds["period"].values,
         npoints=ds["npoints"].values, omega=ds["omega"].values, b=ds["b"].values,
         state=ds["state"].values, codim2=np.array(ds.sizes["codim2"]))
"""








def compare(this: dict, base: dict) -> None:
    """The curves found by both trees: counts, and the largest distance between matching points."""
    def summary(d):
        kinds = {k: int((d["type"] == k).sum()) for k in ("PD", "SN", "NS", "grazing")}
        return f"{d['type'].size} curves {kinds}, {int(d['npoints'].sum())} points, {int(d['codim2'])} codim-2"
    print(f"  this tree: {summary(this)}")
    print(f"  baseline:  {summary(base)}")
    same = (this["type"].size == base["type"].size and np.array_equal(this["type"], base["type"])
            and np.array_equal(this["period"], base["period"]) and np.array_equal(this["npoints"], base["npoints"]))
    if not same:
        print("  the curves differ in count, type, period or points per curve")
        return
    worst = {}
    for name in ("omega", "b", "state"):
        a, c = this[name], base[name]
        both = np.isfinite(a) & np.isfinite(c)
        worst[name] = float(np.max(np.abs(a[both] - c[both]), initial=0.0))
        if not np.array_equal(np.isfinite(a), np.isfinite(c)):
            worst[name] = np.inf
    print("  same curves, types, periods and points per curve; largest difference of a point: "
          + ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
          + ("  (bit-identical)" if max(worst.values()) == 0 else ""))


def explain(args) -> None:
    from geardyn.analyses.curves_check import explained_fraction
    from geardyn.batch.curves import compute_curves
    from geardyn.batch.maps import compute_map
    from geardyn.models.params import GearParams
    from geardyn.store.curves import save_curves
    from geardyn.store.mapstore import load_map

    p = GearParams()
    ds = compute_curves(p, (1.0, 2.0), (0.0, 0.5), seeds=5, max_period=args.max_period, workers=2)
    save_curves(ds, "results/curves.nc")
    store = Path(args.map_store)
    t0 = time.perf_counter()
    if store.exists():
        mp = load_map(store)
        print(f"map: reused {store}")
    else:
        mp = compute_map(p, (1.0, 2.0, 101), (0.0, 0.5, 51), store=store, workers=2, progress=False)
        print(f"map 101 x 51, 2 workers: {time.perf_counter() - t0:.1f} s")
    frac, n, missed = explained_fraction(mp, ds, args.max_period)
    print(f"pixel pairs with different period or impact (periodic, period <= {args.max_period}): {n}; "
          f"with a curve between them: {100 * frac:.1f} % (target >= 95 %)")
    for (a, b) in missed[:20]:
        print(f"  unexplained: ({a[0]:.3f}, {a[1]:.3f}) - ({b[0]:.3f}, {b[1]:.3f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--base", default="/tmp/base", help=f"a worktree of {BASE_COMMIT} (made if missing)")
    ap.add_argument("--max-period", type=int, default=8)
    ap.add_argument("--explain", action="store_true", help="also: how well the curves explain a map")
    ap.add_argument("--map-store", default="results/map101x51.zarr")
    args = ap.parse_args()
    if args.explain:
        explain(args)
        return
    trees = {"this tree": ROOT, f"baseline {BASE_COMMIT}": baseline(Path(args.base))}
    times = {name: [] for name in trees}
    cpu = {name: [] for name in trees}     # the whole process: its imports and warm-up too
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for name, tree in trees.items():
                out = f"{tmp}/{name.split()[0]}.npz"
                cpu0 = children_cpu()
                res = subprocess.run([sys.executable, "-c", CURVES, str(args.max_period), out],
                                     env=env_for(tree), check=True, capture_output=True, text=True)
                times[name].append(float(res.stdout.split()[-1]))
                cpu[name].append(children_cpu() - cpu0)
        print(f"curves of the default plane, max period {args.max_period}, 5 seeding diagrams a side on "
              f"2 processes ({args.repeat} runs each, alternating; load average {os.getloadavg()[0]:.1f}):")
        for name, t in times.items():
            print(f"  {name:18s} {' '.join(f'{x:6.1f}' for x in t)} s (median {statistics.median(t):.1f} s)")
        q = statistics.median(times["this tree"]) / statistics.median(times[f"baseline {BASE_COMMIT}"])
        print(f"  this tree / baseline: {q:.2f}  [target <= 0.5: {'met' if q <= 0.5 else 'MISSED'}]")
        for name, t in cpu.items():
            print(f"  CPU of the process and its workers, {name:18s} {' '.join(f'{x:6.1f}' for x in t)} s")
        qc = statistics.median(cpu["this tree"]) / statistics.median(cpu[f"baseline {BASE_COMMIT}"])
        print(f"  CPU, this tree / baseline: {qc:.2f} (less sensitive to the load than wall time)")
        this, base = (dict(np.load(f"{tmp}/{w}.npz", allow_pickle=False)) for w in ("this", "baseline"))
        compare(this, base)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"({time.perf_counter() - t0:.0f} s in all)")
