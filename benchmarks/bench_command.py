"""What a user of ``geardyn map`` waits for, against the computation alone, in the same run.

    .venv/bin/python benchmarks/bench_command.py                     # 41 x 21 and the default map
    .venv/bin/python benchmarks/bench_command.py --grids 41x21 --repeat 2
    .venv/bin/python benchmarks/bench_command.py --base /tmp/base   # the tree to compare with

For each grid, alternately and ``--repeat`` times (the machine may be shared:
only ratios of the same run mean anything):

* ``compute_map(workers=2)`` in memory, timed inside a fresh process (its
  imports not counted): the computation;
* ``geardyn map --workers 2 --no-plot --out ...``, timed from the launch of
  the process to its exit: what the user waits for;

for this tree and for the baseline tree ``--base`` (a ``git worktree`` of the
commit before issue 18, 6425093; made if missing). It prints the command's
wall time over the computation's (the targets: <= 1.15 for the default map,
<= 1.5 for 41 x 21), each against the baseline's, and the medians. Then the
time to create the default store (target <= 0.3 s) and ``geardyn --help``
against ``python -c "import numpy, scipy.linalg"`` (target <= 2x). A grid
``NxMcK`` is a census map (``--census K``) of that grid; the grid ``curves`` is
``geardyn curves --workers 2 --out FILE``, the bifurcation curves of the default
plane (Omega 1..2, b 0..0.5, max period 8), timed the same way and compared with
the same command of the baseline (its number of curves printed beside: the
same curves must be found).
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from baselines import BASE_COMMIT, ROOT, baseline, env_for

IN_MEMORY = """
import sys, time
try:
    from geardyn.batch.maps import compute_map
    from geardyn.analyses.sweep import MapOptions
except ImportError:   # the layout before the rooms (the baseline commit)
    from geardyn.maps import compute_map
    from geardyn.sweep import MapOptions
n, m, k = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
options = MapOptions(census=k) if k else MapOptions()
t0 = time.perf_counter()
compute_map(omega=(1.0, 2.0, n), b=(0.0, 0.5, m), workers=2, progress=False, options=options)
print(time.perf_counter() - t0)
"""

CREATE = """
import shutil, sys, time
from pathlib import Path
try:
    from geardyn.analyses.mapline import Axis
    from geardyn.analyses.sweep import MapOptions
    from geardyn.models.params import GearParams
    from geardyn.store import mapstore
    store_attrs, open_or_create = mapstore.store_attrs, mapstore.open_or_create
except ImportError:   # the layout before the rooms (the baseline commit)
    from geardyn.maps import Axis, _attrs as store_attrs, _open_or_create as open_or_create
    from geardyn.sweep import MapOptions
    from geardyn.params import GearParams
import xarray, zarr   # imported before the clock starts, in both trees
om, b = Axis("omega", 1.0, 2.0, 201), Axis("b", 0.0, 0.5, 101)
attrs = store_attrs(GearParams(), om, b, "cpnf", "up", MapOptions())
times = []
for i in range(int(sys.argv[2])):
    store = Path(sys.argv[1]) / f"s{i}.zarr"
    t0 = time.perf_counter()
    open_or_create(store, om, b, ("up",), attrs, False, False)
    times.append(time.perf_counter() - t0)
print(min(times))
"""




def run(cmd, env, cwd=None) -> tuple[float, str]:
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True, cwd=cwd)
    return time.perf_counter() - t0, out.stdout




def curves_job(trees: dict, py: str, tmp: str, repeat: int) -> None:
    """``geardyn curves`` of the default plane, each tree ``repeat`` times, alternating."""
    walls = {name: [] for name in trees}
    counts = {}
    for r in range(repeat):
        for name, tree in trees.items():
            out = Path(tmp) / f"curves{r}.nc"
            wall, _ = run([py, "-m", "geardyn.cli", "curves", "--workers=2", "--out", str(out),
                           *(["--overwrite"] if out.exists() else [])], env_for(tree))
            walls[name].append(wall)
            _, text = run([py, "-c", "import sys, xarray; ds = xarray.open_dataset(sys.argv[1]); "
                           "print(ds.sizes['curve'], int(ds['npoints'].sum()))", str(out)], env_for(tree))
            counts[name] = text.split()
    print(f"geardyn curves of the default plane, 2 workers ({repeat} runs each, alternating):")
    for name, w in walls.items():
        print(f"  {name:18s} {' '.join(f'{t:6.1f}' for t in w)} s; {counts[name][0]} curves, "
              f"{counts[name][1]} points")
    this, base = (statistics.median(w) for w in walls.values())
    print(f"  this tree / baseline, same run: {this / base:.2f}  [target <= 0.5: "
          f"{'met' if this / base <= 0.5 else 'MISSED'}]")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", default="41x21,201x101",
                    help="Omega x b counts, comma-separated; NxMcK: a census map of K states per point; "
                         "curves: geardyn curves of the default plane; none: only the store and --help")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--base", default="/tmp/base", help=f"a worktree of {BASE_COMMIT} (made if missing)")
    args = ap.parse_args()
    trees = {"this tree": ROOT, f"baseline {BASE_COMMIT}": baseline(Path(args.base))}
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        for tree in trees.values():    # fill each tree's numba cache first
            run([py, "-m", "geardyn.cli", "map", "--omega=1.3:1.5:4", "--b=0.1:0.3:2", "--workers=2",
                 "--no-plot", "--out", f"{tmp}/warm.zarr", "--overwrite"], env_for(tree))
        for grid in [g for g in args.grids.split(",") if g and g != "none"]:
            if grid == "curves":
                curves_job(trees, py, tmp, args.repeat)
                continue
            grid, _, census = grid.partition("c")
            n, m = (int(v) for v in grid.split("x"))
            extra = ["--census", census] if census else []
            rows = {name: {"memory": [], "command": []} for name in trees}
            for r in range(args.repeat):
                for name, tree in trees.items():
                    env = env_for(tree)
                    _, out = run([py, "-c", IN_MEMORY, str(n), str(m), census or "0"], env)
                    rows[name]["memory"].append(float(out.split()[-1]))
                    wall, _ = run([py, "-m", "geardyn.cli", "map", f"--omega=1:2:{n}", f"--b=0:0.5:{m}",
                                   "--workers=2", "--no-plot", "--out", f"{tmp}/{r}.zarr", "--overwrite",
                                   *extra], env)
                    rows[name]["command"].append(wall)
            what = f"{n} x {m} map" + (f" with --census {census}" if census else "")
            print(f"{what}, 2 workers ({args.repeat} runs each, alternating):")
            for name, row in rows.items():
                ratios = [c / mem for c, mem in zip(row["command"], row["memory"])]
                print(f"  {name:18s} compute_map in memory "
                      f"{' '.join(f'{t:6.1f}' for t in row['memory'])} s; geardyn map "
                      f"{' '.join(f'{t:6.1f}' for t in row['command'])} s; command / memory "
                      f"{' '.join(f'{q:.2f}' for q in ratios)} (median {statistics.median(ratios):.2f})")
            this, base = rows["this tree"], rows[f"baseline {BASE_COMMIT}"]
            target = 1.15 if (n, m) == (201, 101) else 1.5   # the (plain maps)
            q = statistics.median(c / mem for c, mem in zip(this["command"], this["memory"]))
            print(f"  command / memory of this tree: {q:.2f}  [target <= {target}: "
                  f"{'met' if q <= target else 'MISSED'}]")
            print(f"  this tree / baseline, same run: in memory "
                  f"{statistics.median(this['memory']) / statistics.median(base['memory']):.2f}, command "
                  f"{statistics.median(this['command']) / statistics.median(base['command']):.2f}")
        for i, (name, tree) in enumerate(trees.items()):
            where = Path(tmp) / f"create{i}"
            where.mkdir()
            _, out = run([py, "-c", CREATE, str(where), "3"], env_for(tree))
            t = float(out.split()[-1])
            print(f"creating the default 201 x 101 store, {name}: {t:.2f} s (best of 3)"
                  + (f"  [target <= 0.3 s: {'met' if t <= 0.3 else 'MISSED'}]" if tree == ROOT else ""))
        for name, tree in trees.items():
            helps, plain = [], []
            for _ in range(5):
                plain.append(run([py, "-c", "import numpy, scipy.linalg"], env_for(tree))[0])
                helps.append(run([py, "-m", "geardyn.cli", "--help"], env_for(tree))[0])
            q = statistics.median(helps) / statistics.median(plain)
            print(f"geardyn --help, {name}: {statistics.median(helps):.2f} s, {q:.1f}x python -c "
                  f"'import numpy, scipy.linalg' ({statistics.median(plain):.2f} s)"
                  + (f"  [target <= 2x: {'met' if q <= 2 else 'MISSED'}]" if tree == ROOT else ""))


if __name__ == "__main__":
    main()
