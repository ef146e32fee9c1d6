"""Check the map labels that changed against the code before, by a long independent run at each point.

    .venv/bin/python benchmarks/bench_compute.py --changed /tmp/changed.json   # lists them
    .venv/bin/python benchmarks/check_labels.py /tmp/changed.json [--periods 2000]

For every point of the list (Omega, b, the baseline's label, this tree's label;
the default map, swept up in Omega), the state the sweep arrives with (this
tree's section point at the point before on the line) is integrated for
``--periods`` periods with the default tolerances (1e-11), the tangent vector
and the statistics alongside, without the map's search, shooting or early
stopping; the first tenth is dropped. The long run's label is read off by
criteria one can check by hand:

- period n: the smallest n <= 32 with max |x_{k+n} - x_k| <= 1e-6 (1 + max |x|)
  over the last 65 section points;
- else the largest Lyapunov exponent lam +- se (10 blocks) over the kept
  periods: CH when lam > 5e-3 and lam > 3 se, QP when |lam| <= 5e-3, ? else;
- impact: 2 when any time is spent on the back side (x5 < -b) in the kept
  periods, 1 when any time is spent apart (|x5| < b), else 0 (the fractions
  DC2 and DC1 are printed).

Prints, per point, both labels, the long run's, which of the two agrees, and a
count at the end.
"""

import argparse
import json
import math

import numpy as np

from geardyn import models
from geardyn.analyses.mapline import map_line
from geardyn.kernel import layout as L
from geardyn.models.params import GearParams
from geardyn.numerics.integrate import DEFAULT_TOL, tangent_growth

THRESHOLD = 5e-3
MAX_PERIOD = 32


def long_run_label(p: GearParams, x0: np.ndarray, periods: int) -> tuple[str, str]:
    """(label, what it was read from) of ``periods`` periods from x0 (see the module docstring)."""
    v = np.ones(models.of(p).dimension)
    drop = periods // 10
    status, strobe, _, _, v = tangent_growth(p, x0, v, drop, DEFAULT_TOL)
    assert status.success, status
    status, strobe, growth, st, _ = tangent_growth(p, strobe[-1], v, periods - drop, DEFAULT_TOL,
                                                    stats=True)
    assert status.success, status
    total = st[L.ST_TIME]
    dc1, dc2 = st[L.ST_APART] / total, st[L.ST_BACK] / total
    impact = 2 if st[L.ST_BACK] > 0 else (1 if st[L.ST_APART] > 0 else 0)
    tail = strobe[-(2 * MAX_PERIOD + 1):]
    tol = 1e-6 * (1.0 + float(np.max(np.abs(tail[-1]))))
    for n in range(1, MAX_PERIOD + 1):
        if np.max(np.abs(tail[n:] - tail[:-n])) <= tol:
            return f"{impact}/{n}", f"period {n} to {tol:.0e}; DC1 {dc1:.4f}, DC2 {dc2:.2e}"
    blocks = 10
    per = len(growth) // blocks
    est = growth[:per * blocks].reshape(blocks, per).sum(axis=1) / (per * p.period)
    lam = float(growth.sum() / (len(growth) * p.period))
    se = float(est.std(ddof=1) / math.sqrt(blocks))
    kind = ("CH" if lam > THRESHOLD and lam > 3 * se else "QP" if abs(lam) <= THRESHOLD else "?")
    return f"{impact}/{kind}", f"no period <= {MAX_PERIOD}; lam {lam:.4f} +- {se:.4f}; DC1 {dc1:.4f}, DC2 {dc2:.2e}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("changed", help="the JSON list written by bench_compute.py --changed")
    ap.add_argument("--periods", type=int, default=2000)
    args = ap.parse_args()
    points = json.load(open(args.changed))
    omegas, bs = np.linspace(1.0, 2.0, 201), np.linspace(0.0, 0.5, 101)
    lines = {}
    agree = {"this tree": 0, "baseline": 0, "neither": 0}
    print(f"{len(points)} changed labels; long runs of {args.periods} periods (the first "
          f"{args.periods // 10} dropped) from the state the sweep arrives with")
    for pt in points:
        b, i = float(bs[np.argmin(np.abs(bs - pt["b"]))]), int(np.argmin(np.abs(omegas - pt["omega"])))
        if b not in lines:
            lines[b] = map_line(GearParams().as_dict(), b, omegas, "up", "cpnf", {})
        x0 = lines[b]["state"][i - 1] if i > 0 else models.of(GearParams()).static_equilibrium(GearParams())
        assert lines[b]["label"][i] == pt["this"], (pt, lines[b]["label"][i])
        p = GearParams(b=b, omega=float(omegas[i]))
        lab, why = long_run_label(p, np.asarray(x0, float), args.periods)
        who = "this tree" if lab == pt["this"] else "baseline" if lab == pt["base"] else "neither"
        agree[who] += 1
        print(f"  Omega = {omegas[i]:.4f}, b = {b:.4f}: baseline {pt['base']:6s} this tree {pt['this']:6s} "
              f"long run {lab:6s} ({why}): {who}")
    print("agrees with the long run: " + ", ".join(f"{k} {v}" for k, v in agree.items()))


if __name__ == "__main__":
    main()
