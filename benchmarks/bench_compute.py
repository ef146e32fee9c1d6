"""The computation of a map against the code before issue 18's second target, same run, labels compared.

    .venv/bin/python benchmarks/bench_compute.py                      # default 201 x 101 map
    .venv/bin/python benchmarks/bench_compute.py --grid 41x21 --repeat 3
    .venv/bin/python benchmarks/bench_compute.py --grid 41x21,41x21c16   # census map / plain map
    .venv/bin/python benchmarks/bench_compute.py --base /tmp/base     # the tree to compare with
    .venv/bin/python benchmarks/bench_compute.py --changed /tmp/changed.json   # then check_labels.py

Alternately, ``--repeat`` times, ``compute_map(workers=2)`` in memory for this
tree and for the baseline tree ``--base`` (a ``git worktree`` of 6425093, made
if missing), each in a fresh process (imports and the kernel's cache load not
counted; each tree with its own numba cache). Prints the times, this tree over
the baseline (median; target <= 0.5 for the default map), and compares every
field of the two maps: the labels point by point (every label that changed is
listed with its point), the other fields bit for bit. Several grids
(comma-separated) run alternately in the same loop; a census grid ``NxMcK``
next to its plain ``NxM`` also prints census map / plain map for each tree
(target <= 4).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from baselines import BASE_COMMIT, ROOT, baseline, children_cpu, env_for
#: CPU seconds of each run_in_memory process with its workers, by (tree, n, m, census).
CPU: dict = {}

IN_MEMORY = """
import sys, time
import numpy as np
try:
    from geardyn.batch.maps import compute_map
    from geardyn.analyses.sweep import MapOptions
except ImportError:   # the layout before the rooms
    from geardyn.maps import compute_map
    from geardyn.sweep import MapOptions
n, m, k, out = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
options = MapOptions(census=k) if k else MapOptions()
compute_map(omega=(1.3, 1.5, 4), b=(0.1, 0.3, 2), workers=1, progress=False)   # the kernel loaded
t0 = time.perf_counter()
ds = compute_map(omega=(1.0, 2.0, n), b=(0.0, 0.5, m), workers=2, progress=False, options=options)
print(time.perf_counter() - t0)
np.savez(out, **{v: ds[v].values.astype(str) if ds[v].dtype.kind in "OUT" else ds[v].values
                 for v in ds.data_vars})
"""








def run_in_memory(tree: Path, n: int, m: int, census: str = "0", out: str | None = None) -> float:
    """Seconds of ``compute_map(workers=2)`` on the n x m grid by the code of ``tree``, in a fresh
    process; the map's fields are saved to ``out`` (.npz; None: not kept)."""
    cpu0 = children_cpu()
    with tempfile.TemporaryDirectory() as tmp:
        res = subprocess.run([sys.executable, "-c", IN_MEMORY, str(n), str(m), census,
                              out or f"{tmp}/map.npz"],
                             env=env_for(tree), check=True, capture_output=True, text=True)
    CPU.setdefault((tree, n, m, census), []).append(children_cpu() - cpu0)
    return float(res.stdout.split()[-1])


def compare(this: dict, base: dict, omega: np.ndarray, b: np.ndarray) -> list[dict]:
    """Every label that differs, with its point; the other fields: bit-identical or how many differ.

    Returns the changed labels (omega, b, base, this) for benchmarks/check_labels.py.
    """
    changed = np.argwhere(this["label"] != base["label"])
    print(f"  labels: {changed.shape[0]} of {this['label'].size} points differ from the baseline")
    listed = []
    for k, j, i in changed:
        print(f"    Omega = {omega[i]:.4f}, b = {b[j]:.4f}: {base['label'][k, j, i]} -> {this['label'][k, j, i]}")
        listed.append({"omega": float(omega[i]), "b": float(b[j]), "base": str(base["label"][k, j, i]),
                       "this": str(this["label"][k, j, i])})
    same, differ = [], []
    for f in sorted(set(this) & set(base)):
        a, c = this[f], base[f]
        eq = np.array_equal(a, c, equal_nan=a.dtype.kind == "f")
        (same if eq else differ).append(f if eq else f"{f} ({int(np.sum(~((a == c) | (a != a) & (c != c))))})")
    print(f"  bit-identical fields: {', '.join(same)}")
    if differ:
        print(f"  fields that differ (points): {', '.join(differ)}")
    return listed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", default="201x101",
                    help="Omega x b counts, comma-separated (NxMcK: a census map of K states)")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--base", default="/tmp/base", help=f"a worktree of {BASE_COMMIT} (made if missing)")
    ap.add_argument("--changed", metavar="FILE",
                    help="write the default map's changed labels here (JSON, for check_labels.py)")
    args = ap.parse_args()
    grids = args.grid.split(",")
    trees = {"this tree": ROOT, f"baseline {BASE_COMMIT}": baseline(Path(args.base))}
    times = {(g, name): [] for g in grids for name in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for g in grids:
                grid, _, census = g.partition("c")
                n, m = (int(v) for v in grid.split("x"))
                for name, tree in trees.items():
                    out = f"{tmp}/{g}-{name.split()[0]}.npz"
                    times[g, name].append(run_in_memory(tree, n, m, census or "0", out))
        for g in grids:
            grid, _, census = g.partition("c")
            n, m = (int(v) for v in grid.split("x"))
            what = f"{n} x {m} map" + (f" with --census {census}" if census else "")
            print(f"{what}, compute_map(workers=2) in memory ({args.repeat} runs each, alternating; "
                  f"load average {os.getloadavg()[0]:.1f}):")
            for name in trees:
                t = times[g, name]
                print(f"  {name:18s} {' '.join(f'{x:6.1f}' for x in t)} s (median {statistics.median(t):.1f} s)")
            cpus = {name: CPU[tree, n, m, census or "0"] for name, tree in trees.items()}
            for name, t in cpus.items():
                print(f"  CPU of the process and its workers, {name}: {' '.join(f'{x:.1f}' for x in t)} s")
            qc = statistics.median(cpus["this tree"]) / statistics.median(cpus[f"baseline {BASE_COMMIT}"])
            print(f"  CPU, this tree / baseline: {qc:.2f} (imports and warm-up included; steadier under load)")
            q = statistics.median(times[g, "this tree"]) / statistics.median(times[g, f"baseline {BASE_COMMIT}"])
            print(f"  this tree / baseline: {q:.2f}" + ("  [target <= 0.5: " + ("met]" if q <= 0.5 else "MISSED]")
                                                       if (n, m) == (201, 101) and not census else ""))
            if census and grid in grids:
                for name in trees:
                    r = statistics.median(times[g, name]) / statistics.median(times[grid, name])
                    print(f"  census map / plain map, {name}: {r:.2f}"
                          + (f"  [target <= 4: {'met' if r <= 4 else 'MISSED'}]" if name == "this tree" else ""))
            this, base = (dict(np.load(f"{tmp}/{g}-{w}.npz", allow_pickle=False)) for w in ("this", "baseline"))
            listed = compare(this, base, np.linspace(1.0, 2.0, n), np.linspace(0.0, 0.5, m))
            if args.changed and (n, m) == (201, 101) and not census:
                Path(args.changed).write_text(json.dumps(listed, indent=1))


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"({time.perf_counter() - t0:.0f} s in all)")
