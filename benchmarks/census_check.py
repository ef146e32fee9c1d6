"""Which attractor each census start reaches by a long plain run: the check of a census map's changes.

    .venv/bin/python benchmarks/census_check.py [--periods 2000] [--points B,OMEGA;B,OMEGA ...]
                                                [--samples 16] [--seed 0]

At each point (b, Omega) of the default model the census's starts (the static
equilibrium and the K Sobol states of `geardyn.analyses.census_line.point_seed`,
the starts of ``geardyn map --census K`` there) are each integrated
``--periods`` periods with the default tolerances, independently and with no
proximity test, Newton or census logic; then a 300-period window with
statistics gives the impact state and the period read off the section points
(<= 32, to 1e-6), and a motion without one its largest Lyapunov exponent (QP
or CH by the census's own threshold). The labels reached, with how many of the K
Sobol starts reach each, are printed per point: the attractors a census there
should find (an attractor with a small basin may be reached by none of them;
a census also finds attractors by continuation from the neighbouring point).

The default points are those where the 41 x 21 census map of this tree and of
the code before differ (docs/speed.md, "Census map").
"""

import argparse
import collections

import numpy as np

from geardyn.analyses.attractor import (
    classify_non_periodic,
    detect_period,
    lyapunov_exponent,
    static_equilibrium,
)
from geardyn.analyses.census import sobol_states
from geardyn.analyses.census_line import point_seed
from geardyn.analyses.sweep import MapOptions
from geardyn.models.params import GearParams
from geardyn.numerics.integrate import flow
from geardyn.numerics.metrics import metrics_from_stats

#: Where the census map of 41 x 21 changed (b, Omega as the grid has them), docs/speed.md: the
#: census4 changes (the P6 found again at b = 0.3, Omega = 1.375; the equilibrium's 2/QP of
#: basin 0 gone at b = 0.05, Omega = 1.525), then census3's (b = 0.35 and 0.375 at Omega = 1.45:
#: the same attractors, other basin fractions).
CHANGED = ("0.30000000000000004,1.375;0.05,1.525;0.225,1.375;0.30000000000000004,1.45;0.325,1.45;"
           "0.35000000000000003,1.45;0.375,1.45")


def reached(p, x0, periods: int, window: int = 300) -> tuple[str, float | None]:
    """The label of the motion ``periods`` periods after x0, by plain integration, and the
    Lyapunov exponent of a non-periodic one."""
    end = flow(p, x0, periods).raise_on_failure().end
    win = flow(p, end, window, stats=True).raise_on_failure()
    impact = metrics_from_stats(p, win.stats).impact
    n = detect_period(win.strobe, 32, 1e-6 * (1.0 + float(np.max(np.abs(win.end)))))
    if n is not None:
        return f"{impact}/{n}", None
    lam, se = lyapunov_exponent(p, win.end, 2 * window)
    kind, _ = classify_non_periodic(lam, se, MapOptions().chaos_threshold, "no period")
    return f"{impact}/{kind if kind != 'unresolved' else '?'}", lam


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", default=CHANGED, help="B,OMEGA;B,OMEGA;... (default: the changes)")
    ap.add_argument("--periods", type=int, default=2000)
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    for text in args.points.split(";"):
        b, omega = (float(v) for v in text.split(","))
        p = GearParams(b=b, omega=omega)
        starts = sobol_states(p, args.samples, point_seed(args.seed, b, omega))
        eq, _ = reached(p, static_equilibrium(p), args.periods)
        runs = [reached(p, x0, args.periods) for x0 in starts]
        counts = collections.Counter(lab for lab, _ in runs)
        shares = ", ".join(f"{lab}: {k}/{args.samples}" for lab, k in sorted(counts.items()))
        lams = [lam for _, lam in runs if lam is not None]
        spread = f"; their Lyapunov exponents {min(lams):.3g} to {max(lams):.3g}" if lams else ""
        print(f"b = {b:g}, Omega = {omega:g}: the {args.samples} Sobol starts after {args.periods} "
              f"periods reach {shares}{spread}; the equilibrium reaches {eq}", flush=True)


if __name__ == "__main__":
    main()
