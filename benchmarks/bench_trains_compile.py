"""The trains' kernel: where its first compile goes, what loading it costs, and its results against
the per-size kernels it replaced (a5a4d3c), bit for bit.

    .venv/bin/python benchmarks/bench_trains_compile.py                 # compile events, load, compare
    .venv/bin/python benchmarks/bench_trains_compile.py --no-compare    # this tree only
    .venv/bin/python benchmarks/bench_trains_compile.py --base /tmp/base-trains

1. In a fresh process with an empty numba cache, the first use of
   examples/two_stage.toml (13 coordinates, 3 surfaces): wall and CPU time,
   the time numba held its LLVM lock, and the functions that took longest
   (numba's compile events, each function's own time without its callees').
2. Then examples/pair_as_train.toml (3 coordinates, 1 surface) from that cache,
   in another fresh process: it loads the one kernel every train shares.
3. With a base tree (a ``git worktree`` of a5a4d3c, made if missing; its
   kernels were compiled per train size, each tree with its own cache): flows
   (section points, samples, monodromy, statistics, crossings), sensitivity
   columns and shooting of both trains and of every registered model, compared
   bit for bit.
"""

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASE_COMMIT = "a5a4d3c"
EXAMPLES = ROOT / "examples"

FIRST_USE = r"""
import collections, sys, time
from numba.core import event as ev
t0, c0 = time.perf_counter(), time.process_time()
from geardyn.models import train as T
from geardyn.numerics.integrate import warm_up
from geardyn.physical.trainfile import Train
model = T.load(Train.from_toml(sys.argv[1]), sys.argv[1])
stack, own = [], collections.Counter()

class Listener(ev.Listener):
    def on_start(self, event):
        stack.append([event, time.perf_counter(), 0.0])

    def on_end(self, event):
        e, start, inner = stack.pop()
        dt = time.perf_counter() - start
        f = getattr(e.data.get("dispatcher"), "py_func", None)
        own[f"{f.__module__}.{f.__qualname__}" if f else "?"] += dt - inner
        if stack:
            stack[-1][2] += dt

ev.register("numba:compile", Listener())
t1, c1 = time.perf_counter(), time.process_time()
with ev.install_recorder("numba:llvm_lock") as rec:
    warm_up(model)
wall, cpu = time.perf_counter() - t1, time.process_time() - c1
lock, began = 0.0, None
for ts, e in rec.buffer:
    if e.is_start:
        began = ts
    else:
        lock += ts - began
print(f"  {sys.argv[1].rsplit('/', 1)[-1]}: imports and assembly {t1 - t0:.1f} s; kernel {wall:.1f} s wall, "
      f"{cpu:.1f} s CPU ({model.kernel_name}: {model.dimension} states; LLVM lock held {lock:.1f} s)")
for name, s in own.most_common(int(sys.argv[2])):
    print(f"    {s:6.2f} s  {name}")
"""

OUTPUTS = r"""
import sys
import numpy as np
from geardyn import models
from geardyn.models import train as T
from geardyn.numerics.integrate import flow
from geardyn.numerics.shooting import shoot
from geardyn.physical.trainfile import Train
cases = []
for f, omega, b in (("two_stage.toml", 1.3, ("b_stage1", 0.1)), ("two_stage.toml", 1.25, ("b_wheel2", 0.02)),
                    ("pair_as_train.toml", 1.5, ("b_mesh", 0.1)), ("pair_as_train.toml", 1.2, ("b_mesh", 0.1))):
    m = T.load(Train.from_toml(f"{sys.argv[2]}/{f}"))
    cases.append((f"{f} omega={omega} {b[0]}={b[1]}", m.params_class(omega=omega, **{b[0]: b[1]})))
cases += [(name, models.get(name).params_class(omega=1.4)) for name in models.NAMES]
out = {}
for key, p in cases:
    x0 = np.asarray(models.of(p).static_equilibrium(p), float)
    fl = flow(p, x0, 3, monodromy=True, stats=True, t_eval=np.linspace(0, 3 * p.period, 301), max_events=500)
    out[key + "/samples"], out[key + "/monodromy"], out[key + "/stats"] = fl.x, fl.monodromy, fl.stats
    out[key + "/crossings"] = fl.crossings.time
    out[key + "/sensitivity"] = flow(p, x0, 2, sensitivity="omega").sensitivity
    sh = shoot(p, fl.x[-1], 1)
    out[key + "/shoot"] = np.concatenate([sh.state, np.ravel(sh.monodromy), [sh.iterations, sh.residual]])
np.savez(sys.argv[1], **out)
"""


def run(tree: Path, cache: str, code: str, *args) -> str:
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "NUMBA_CACHE_DIR": cache}
    r = subprocess.run([sys.executable, "-c", code, *map(str, args)], env=env, capture_output=True, text=True)
    if r.returncode:
        raise SystemExit(f"{tree}: {r.stderr}")
    return r.stdout


def main() -> None:
    import numpy as np

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="/tmp/base-trains", help=f"a worktree of {BASE_COMMIT} (made if missing)")
    ap.add_argument("--no-compare", action="store_true", help="skip the comparison with the base tree")
    ap.add_argument("--top", type=int, default=12, help="functions listed (12)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cache = f"{tmp}/cache"
        print("first use, empty cache:")
        print(run(ROOT, cache, FIRST_USE, EXAMPLES / "two_stage.toml", args.top), end="")
        print("another train, from that cache:")
        print(run(ROOT, cache, FIRST_USE, EXAMPLES / "pair_as_train.toml", 0), end="")
        if args.no_compare:
            return
        base = Path(args.base)
        if not base.exists():
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), BASE_COMMIT],
                           check=True, capture_output=True)
        run(ROOT, cache, OUTPUTS, f"{tmp}/this.npz", EXAMPLES)
        run(base, f"{tmp}/base-cache", OUTPUTS, f"{tmp}/base.npz", EXAMPLES)
        a, b = np.load(f"{tmp}/this.npz"), np.load(f"{tmp}/base.npz")
        differ = [k for k in a.files if a[k].shape != b[k].shape or not np.array_equal(a[k], b[k], equal_nan=True)]
        print(f"against {BASE_COMMIT}: {len(a.files)} arrays of {len({k.split('/')[0] for k in a.files})} cases, "
              f"{len(a.files) - len(differ)} bit-identical" + "".join(f"\n  differs: {k}" for k in differ))


if __name__ == "__main__":
    main()
