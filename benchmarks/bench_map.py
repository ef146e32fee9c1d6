"""The default (Omega, b) map: CPNF wall time, and the ratio to --method brute.

    .venv/bin/python benchmarks/bench_map.py                 # brute force on the full grid (~10 min)
    .venv/bin/python benchmarks/bench_map.py --brute-every 10  # brute force on every 10th b line

Both run on all local cores (process pool) in this run, after a warm-up
that fills the numba cache. With --brute-every K the brute-force time is that
of every K-th line of the same grid, scaled by the number of lines; the
CPNF time for the same subset is printed too, so the ratio compares like
with like.
"""

import argparse
import os
import time

import numpy as np

from geardyn.maps import compute_map


def timed(**kw):
    t0 = time.perf_counter()
    ds = compute_map(progress=False, **kw)
    return time.perf_counter() - t0, ds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--brute-every", type=int, default=1, metavar="K")
    args = ap.parse_args()
    compute_map(omega=(1.3, 1.5, 8), b=(0.1, 0.3, 4), workers=1, progress=False)   # warm-up
    t_cpnf, ds = timed()
    labels, counts = np.unique(ds["label"].values, return_counts=True)
    print(f"cpus: {os.cpu_count()}")
    print(f"CPNF, default 201 x 101 map: {t_cpnf:.1f} s wall  [target < 60 s: "
          f"{'met' if t_cpnf < 60 else 'MISSED'}]")
    print("  I/P shares: " + ", ".join(f"{lab} {c / ds['label'].size:.1%}" for lab, c in
                                        sorted(zip(labels, counts), key=lambda t: -t[1])[:8]))
    k = args.brute_every
    nb = len(np.linspace(0.0, 0.5, 101)[::k])
    b_sub = (0.0, 0.5 if k == 1 else 0.5 * (nb - 1) * k / 100, nb)
    t_brute, br = timed(b=b_sub, method="brute")
    if k == 1:
        t_cpnf_sub = t_cpnf
    else:
        t_cpnf_sub, _ = timed(b=b_sub)
    agree = float(np.mean((br["motion"].values == ds.sel(b=br["b"].values, method="nearest")["motion"].values)))
    print(f"brute force, {nb} of 101 b lines: {t_brute:.1f} s wall; CPNF on the same lines: "
          f"{t_cpnf_sub:.1f} s")
    print(f"ratio brute / CPNF: {t_brute / t_cpnf_sub:.1f}x  (motion class agrees at {agree:.1%} of the points)")


if __name__ == "__main__":
    main()
