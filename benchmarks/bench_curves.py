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
import math
import os
import shutil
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
         state=ds["state"].values, codim2=np.array(ds.sizes["codim2"]),
         codim2_curve=ds["codim2_curve"].values, codim2_type=ds["codim2_type"].values.astype(str),
         codim2_omega=ds["codim2_omega"].values, codim2_b=ds["codim2_b"].values)
"""








def _to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """The distance of each point (k, 2) to the polyline (m, 2), in the (Omega, b) plane."""
    if len(line) == 1:
        return np.linalg.norm(points - line[0], axis=1)
    a, d = line[:-1], np.diff(line, axis=0)
    t = np.einsum("ksj,sj->ks", points[:, None, :] - a[None], d) / np.maximum(np.einsum("sj,sj->s", d, d), 1e-300)
    foot = a[None] + np.clip(t, 0.0, 1.0)[..., None] * d[None]
    return np.min(np.linalg.norm(points[:, None, :] - foot, axis=2), axis=1)


def where(this: dict, base: dict) -> None:
    """When the two trees' curves differ in their points: whether they are the same curves.

    The curves are the same when every point of each tree lies on a curve of the
    other of its type and period: within 1e-3 of its polyline in the (Omega, b)
    plane (printed beside the largest sagitta, the distance of a point from the
    chord of its two neighbours: how far a chord can be from the curve it samples).
    A curve can then still be cut in two, or two joined, where a corrector stopped
    elsewhere; points off every such curve are where one tree found what the other
    did not. Codimension-two points are looked for in the other set within 1e-5.
    """
    def curves(d):
        return [(str(d["type"][i]), int(d["period"][i]),
                 np.column_stack([d["omega"][i], d["b"][i]])[:int(d["npoints"][i])])
                for i in range(d["type"].size)]

    def sagitta(line):
        return float(np.max(_to_polyline(line[1:-1], line[::2]), initial=0.0)) if len(line) > 2 else 0.0

    def codim2(d):
        return [(str(d["codim2_type"][q]), float(d["codim2_omega"][q]), float(d["codim2_b"][q]))
                for q in range(int(d["codim2"]))]

    sets = {"this tree": curves(this), "the baseline": curves(base)}
    sag = max(sagitta(c) for found in sets.values() for *_, c in found)
    worst = 0.0
    for (name, ours), other in zip(sets.items(), reversed(sets.values())):
        off = []
        for i, (kind, period, line) in enumerate(ours):
            lines = [c for k, n, c in other if (k, n) == (kind, period)]
            d = np.min([_to_polyline(line, c) for c in lines], axis=0) if lines else np.full(len(line), np.inf)
            worst = max(worst, float(np.max(d[d <= 1e-3], initial=0.0)))
            if (d > 1e-3).any():
                off.append(f"{kind} {period} #{i}: {int((d > 1e-3).sum())} of {len(line)} points")
        print(f"  points of {name} off every curve of the other of their type and period: "
              + ("; ".join(off) if off else "none"))
    print(f"  the other points lie on the other tree's curves within {worst:.1e} (largest sagitta {sag:.1e})")
    c_this, c_base = codim2(this), codim2(base)
    for name, ours, other in (("this tree", c_this, c_base), ("the baseline", c_base, c_this)):
        alone = [f"{k} at ({w:.5f}, {b:.5f})" for k, w, b in ours
                 if not any(k == k2 and math.hypot(w - w2, b - b2) < 1e-5 for k2, w2, b2 in other)]
        print(f"  codimension-two points of {name} not in the other's: " + ("; ".join(alone) if alone else "none"))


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
        print("  the curves differ in count, type, period or points per curve; where they lie:")
        where(this, base)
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
    ap.add_argument("--keep", help="a folder to keep both trees' curves in (this.npz, baseline.npz)")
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
        if args.keep:
            Path(args.keep).mkdir(parents=True, exist_ok=True)
            for w in ("this", "baseline"):
                shutil.copy(f"{tmp}/{w}.npz", Path(args.keep) / f"{w}.npz")
        this, base = (dict(np.load(f"{tmp}/{w}.npz", allow_pickle=False)) for w in ("this", "baseline"))
        compare(this, base)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"({time.perf_counter() - t0:.0f} s in all)")
