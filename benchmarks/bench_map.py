"""The default (Omega, b) map: CPNF wall time, the ratio to 6425093, where it goes, and the ratio to --method brute.

    .venv/bin/python benchmarks/bench_map.py                 # brute force on the full grid (~10 min)
    .venv/bin/python benchmarks/bench_map.py --brute-every 10  # brute force on every 10th b line
    .venv/bin/python benchmarks/bench_map.py --no-brute --base /tmp/base   # and the ratio to 6425093

Both run on all local cores (process pool) in this run, after a warm-up
that fills the numba cache. With --brute-every K the brute-force time is that
of every K-th line of the same grid, scaled by the number of lines; the
CPNF time for the same subset is printed too, so the ratio compares like
with like. The per-phase breakdown is measured in this process (one core)
on every --phases-every-th b line: the time of each phase excludes the
phases nested inside it.
"""

import argparse
import collections
import functools
import os
import sys
import time
from pathlib import Path

import numpy as np

from geardyn.analyses import attractor, sweep
from geardyn.batch.maps import compute_map

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_compute  # noqa: E402  (the baseline worktree and its in-memory run)

#: (module, function name, phase): where each phase of a CPNF line is spent.
PHASES = ((attractor, "find_attractor", "transient and period search"),
          (sweep, "find_attractor", "transient and period search"),
          (attractor, "shoot", "Newton shooting"), (sweep, "shoot", "Newton shooting"),
          (attractor, "_non_periodic", "window: statistics + Lyapunov (one pass)"),
          (attractor, "periodic_attractor", "orbit metrics"),
          (sweep, "periodic_attractor", "orbit metrics"))


def phase_breakdown(b_lines):
    """Exclusive seconds per phase of the CPNF lines at ``b_lines`` (default Omega grid)."""
    spent, stack = collections.Counter(), []

    def timed_phase(fn, phase):
        @functools.wraps(fn)
        def wrapper(*a, **kw):
            stack.append(0.0)            # time of the phases nested in this call
            t0 = time.perf_counter()
            try:
                return fn(*a, **kw)
            finally:
                total = time.perf_counter() - t0
                nested = stack.pop()
                spent[phase] += total - nested
                if stack:
                    stack[-1] += total
        return wrapper

    saved = [(mod, name, getattr(mod, name)) for mod, name, _ in PHASES]
    try:
        for mod, name, phase in PHASES:
            setattr(mod, name, timed_phase(getattr(mod, name), phase))
        t0 = time.perf_counter()
        compute_map(b=(b_lines[0], b_lines[-1], len(b_lines)), workers=1, progress=False)
        total = time.perf_counter() - t0
    finally:
        for mod, name, fn in saved:
            setattr(mod, name, fn)
    spent["other (line bookkeeping, minimal period, store)"] = total - sum(spent.values())
    return total, spent


def timed(**kw):
    t0 = time.perf_counter()
    ds = compute_map(progress=False, **kw)
    return time.perf_counter() - t0, ds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--brute-every", type=int, default=1, metavar="K")
    ap.add_argument("--phases-every", type=int, default=10, metavar="K")
    ap.add_argument("--no-brute", action="store_true", help="skip the brute-force comparison")
    ap.add_argument("--base", default="/tmp/base",
                    help=f"a worktree of {bench_compute.BASE_COMMIT}, timed right after this tree "
                         "(made if missing; 'none' to skip)")
    args = ap.parse_args()
    compute_map(omega=(1.3, 1.5, 8), b=(0.1, 0.3, 4), workers=1, progress=False)   # warm-up
    t_cpnf, ds = timed()
    if args.base != "none":
        t_base = bench_compute.run_in_memory(bench_compute.baseline(Path(args.base)), 201, 101)
        print(f"the same map by {bench_compute.BASE_COMMIT} (a fresh process, right after): {t_base:.1f} s; "
              f"this tree / {bench_compute.BASE_COMMIT}: {t_cpnf / t_base:.2f}  [issue 18 target <= 0.5: "
              f"{'met' if t_cpnf / t_base <= 0.5 else 'MISSED'}]")
    labels, counts = np.unique(ds["label"].values, return_counts=True)
    print(f"cpus: {os.cpu_count()}")
    print(f"CPNF, default 201 x 101 map: {t_cpnf:.1f} s wall  [target <= 15 s: "
          f"{'met' if t_cpnf <= 15 else 'MISSED'}]")
    print("  I/P shares: " + ", ".join(f"{lab} {c / ds['label'].size:.1%}" for lab, c in
                                        sorted(zip(labels, counts), key=lambda t: -t[1])[:8]))
    b_lines = np.linspace(0.0, 0.5, 101)[::args.phases_every]
    total, spent = phase_breakdown(b_lines)
    print(f"phases, {len(b_lines)} b lines of 201 points on one core in this process ({total:.1f} s):")
    for phase, t in spent.most_common():
        print(f"  {phase:50s} {t:7.2f} s  {t / total:6.1%}")
    if args.no_brute:
        return
    k = args.brute_every
    nb = len(np.linspace(0.0, 0.5, 101)[::k])
    b_sub = (0.0, 0.5 if k == 1 else 0.5 * (nb - 1) * k / 100, nb)
    t_brute, br = timed(b=b_sub, method="brute")
    if k == 1:
        t_cpnf_sub = t_cpnf
    else:
        t_cpnf_sub, _ = timed(b=b_sub)
    agree = float(np.mean(br["motion"].values == ds.sel(b=br["b"].values, method="nearest")["motion"].values))
    print(f"brute force, {nb} of 101 b lines: {t_brute:.1f} s wall; CPNF on the same lines: "
          f"{t_cpnf_sub:.1f} s")
    print(f"ratio brute / CPNF: {t_brute / t_cpnf_sub:.1f}x  (motion class agrees at {agree:.1%} of the points)")


if __name__ == "__main__":
    main()
