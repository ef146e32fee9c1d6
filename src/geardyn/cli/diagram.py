"""``geardyn diagram``: a bifurcation diagram along one parameter (continuation + brute force)."""

from __future__ import annotations

import json
import sys

import numpy as np

from geardyn import models
from geardyn.cli import physical
from geardyn.cli.common import (add_param_options, params_from_args, parse_range, parse_state, state_help,
                                written)
from geardyn.errors import GeardynError
from geardyn.store.outputs import figure_file, output_file


def add_parser(sub) -> None:
    diag = sub.add_parser("diagram")
    add_param_options(diag, ranges=True)
    diag.add_argument("--period", type=int, metavar="N", help="start from the period-N orbit (default: the attractor)")
    diag.add_argument("--guess", metavar="STATE",
                      help=f"initial state or guess at the range start, one number per state ({state_help()})")
    diag.add_argument("--max-period", type=int, default=8, metavar="N",
                      help="follow period doublings up to this period (8)")
    diag.add_argument("--brute", type=int, default=200, metavar="N",
                      help="points of each brute-force sweep (200; 0: none)")
    diag.add_argument("--sweep", choices=("up", "down", "both"), default="both",
                      help="brute-force sweep direction (both)")
    diag.add_argument("--locate-tol", type=float, default=1e-6, metavar="X",
                      help="parameter tolerance of located bifurcations (1e-6)")
    diag.add_argument("--ds-max", type=float, default=0.04, metavar="X", help="largest arclength step (0.04)")
    diag.add_argument("--plot", metavar="FILE", default="figures/diagram.png",
                      help="figure file (figures/diagram.png; .pdf/.svg for vector)")
    diag.add_argument("--out", metavar="FILE", help="save branches and sweeps (.nc NetCDF or .csv)")
    diag.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    diag.add_argument("--json", action="store_true", help="print branches and bifurcations as JSON")
    physical.add_gear_options(diag, speed_range=True)
    diag.set_defaults(run=_cmd_diagram)



def _cmd_diagram(args) -> int:
    from geardyn.parallel.executors import ProgressBar as tqdm

    from geardyn.numerics.continuation import ContinuationOptions
    from geardyn.analyses.diagram import brute_force, continue_orbits
    from geardyn.plots.diagram import diagram_figure
    from geardyn.store.results import save_diagram

    ranges: dict = {}
    params = params_from_args(args, ranges)
    if len(ranges) != 1:
        raise GeardynError("diagram: give exactly one parameter as a range START:STOP, e.g. --omega 1:2"
                           f" (got {len(ranges)}: {', '.join(ranges) or 'none'})")
    (name, text), = ranges.items()
    lo, hi = parse_range(name, text)
    if args.max_period < 1 or args.brute < 0:
        raise GeardynError(f"--max-period must be >= 1 and --brute >= 0, got {args.max_period}, {args.brute}")
    # every output checked before the work, not after it
    if args.out:
        output_file("--out", args.out, overwrite=args.overwrite, suffixes=(".nc", ".csv"))
    replaces = figure_file("--plot", args.plot)
    options = ContinuationOptions(locate_tol=args.locate_tol, ds_max=args.ds_max,
                                  ds=min(0.01, args.ds_max))
    guess = parse_state(args.guess, models.of(params)) if args.guess else None
    with tqdm(desc="continuation", unit=" orbits", disable=None, leave=False) as bar:
        def progress(branch, pt):
            bar.set_postfix_str(f"P{branch.period} {name}={pt.lam:.5f}", refresh=False)
            bar.update()
        d = continue_orbits(params, name, lo, hi, period=args.period, guess=guess,
                            max_period=args.max_period, options=options, progress=progress)
    if args.brute:
        grid = np.linspace(lo, hi, args.brute)
        for direction in (("up", "down") if args.sweep == "both" else (args.sweep,)):
            values = grid if direction == "up" else grid[::-1]
            with tqdm(total=len(values), desc=f"brute force {direction}", disable=None, leave=False) as bar:
                d.sweeps.append(brute_force(params, name, values, progress=lambda i: bar.update()))
    path = diagram_figure(d, args.plot, physical.diagram_units(args, d))   # SI axes with --gear
    if args.out:
        save_diagram(d, args.out)
    if args.json:
        phys = physical.diagram_physical(args, d)      # None without --gear
        print(json.dumps(diagram_record(d) | ({"physical": phys} if phys else {})))
    else:
        print(diagram_table(d) + physical.diagram_physical_table(args, d) + _sweeps_rpm(args, d))
    print(written(path, replaces) + (f"; branches saved to {args.out}" if args.out else ""),
          file=sys.stderr if args.json else sys.stdout)
    return 0


def diagram_record(d) -> dict:
    branches = []
    for b in d.branches:
        branches.append({
            "index": b.index, "period": b.period, "parent": b.parent, "end": b.end,
            "values": b.column("values").tolist(), "stable": b.column("stable").tolist(),
            "max_multiplier": b.column("max_multiplier").tolist(),
            **{k: b.column(k).tolist() for k in ("impact", "dc1", "dc2", "dlc", "rms")},
            "section_contact": b.column("section_contact").tolist()})
    sweeps = [{"direction": s.direction, "values": s.values.tolist(), "period": s.period.tolist(),
               "section_contact": np.where(np.isnan(s.section_contact), None, s.section_contact).tolist()}
              for s in d.sweeps]
    return {"parameter": d.parameter, "range": [d.lo, d.hi], "params": d.params.as_dict(),
            "branches": branches, "bifurcations": [b.record() for b in d.bifurcations],
            "brute_force": sweeps}


def diagram_table(d) -> str:
    lines = [f"geardyn diagram   {d.parameter} from {d.lo:g} to {d.hi:g}", "", "  branches"]
    for b in d.branches:
        lam = b.column("values")
        frm = "" if b.parent is None else f" from branch {b.parent}"
        lines.append(f"    {b.index:3d}  P{b.period:<3d} {len(lam):5d} orbits  {d.parameter} "
                     f"{lam.min():.5f} .. {lam.max():.5f}{frm}; {b.end}")
    lines += ["", "  bifurcations"]
    for bif in sorted(d.bifurcations, key=lambda x: x.value):
        flag = "" if bif.located else f"   NOT LOCATED (residual {bif.residual:.1e})"
        lines.append(f"    {bif.type:8s} {d.parameter} = {bif.value:.7f}   P{bif.period:<3d} {bif.detail}{flag}")
    lines += _sweep_lines(d, lambda v: f"{v:.4f}")
    return "\n".join(lines)


def _sweep_lines(d, where) -> list[str]:
    """A line per brute-force sweep: its period changes, each at ``where(parameter value)``."""
    return [f"  brute force {s.direction}: period changes "
            + (", ".join(f"{a}->{b} at {where(v)}" for v, a, b in s.period_changes()) or "none")
            for s in d.sweeps]


def _sweeps_rpm(args, d) -> str:
    """The brute-force period changes in rpm, under the bifurcations in rpm ("" unless --gear along Omega)."""
    pair = getattr(args, "gear_pair", None)
    if pair is None or d.parameter != "omega" or not d.sweeps:
        return ""
    rpm = pair.scales().speed_rpm
    return "\n".join([""] + _sweep_lines(d, lambda v: f"{rpm(v):.1f} rpm"))
