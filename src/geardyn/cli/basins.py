"""``geardyn basins``: a basin portrait, a 2-D slice of initial states coloured by attractor."""

from __future__ import annotations

import dataclasses

from geardyn import models
from geardyn.cli.common import add_param_options, params_from_args, written
from geardyn.errors import GeardynError
from geardyn.store.outputs import figure_file, output_dataset


def add_parser(sub) -> None:
    bs = sub.add_parser("basins")
    add_param_options(bs)
    bs.add_argument("--plane", metavar="xI,xJ",
                    help="the two state components varied (default: the contact coordinate and its "
                         f"rate: {_per_model(lambda m: ','.join(m.state_names[k] for k in m.planes[0]))})")
    bs.add_argument("--range", metavar="LO:HI,LO:HI",
                    help="their ranges (default: the model's window; " + _per_model(_window) + ")")
    bs.add_argument("--grid", default="201x201", metavar="NXxNY", help="pixels (201x201)")
    bs.add_argument("--at", metavar="STATE",
                    help="the other components, one number per state "
                         f"({_per_model(lambda m: m.state_text())}; default: static equilibrium)")
    bs.add_argument("--samples", type=int, default=32, metavar="K", help="census states that find the attractors (32)")
    bs.add_argument("--workers", type=int, metavar="N", help="local processes (default: all cores)")
    bs.add_argument("--out", default="results/basins.nc", metavar="PATH",
                    help="dataset, .nc or .zarr (results/basins.nc)")
    bs.add_argument("--plot", default="figures/basins.png", metavar="FILE", help="figure (figures/basins.png)")
    bs.add_argument("--overwrite", action="store_true", help="replace an existing --out dataset")
    bs.set_defaults(run=_cmd_basins)



def _per_model(text) -> str:
    return "; ".join(f"{m.name} {text(m)}" for m in models.registry())


def _window(m) -> str:
    p = m.params_class()
    return ",".join(f"{lo:g}:{hi:g}" for lo, hi in m.basin_ranges(p, m.planes[0]))


def _cmd_basins(args) -> int:
    from geardyn.analyses.basins import BASIN_OPTIONS, basin_portrait, slice_from_text
    from geardyn.store.basins import portrait_dataset, save_portrait

    params = params_from_args(args)
    sl = slice_from_text(models.get(args.model), args.plane, args.range, args.grid, args.at)
    if args.samples < 1:
        raise GeardynError(f"--samples must be >= 1, got {args.samples}")
    output_dataset("--out", args.out, overwrite=args.overwrite)   # bad outputs before the work
    replaces = figure_file("--plot", args.plot)
    pt = basin_portrait(params, sl, dataclasses.replace(BASIN_OPTIONS, samples=args.samples),
                        workers=args.workers)
    save_portrait(pt, args.out)
    from geardyn.plots.census import basins_figure
    basins_figure(portrait_dataset(pt), args.plot)
    print(written(args.plot, replaces))
    parts = ", ".join(f"{a.label} {100 * f:.1f}%" for a, f in zip(pt.attractors, pt.fractions()))
    model = models.of(params)
    b = model.contact_clearance
    print(f"geardyn basins   {b} = {getattr(params, b):g}   Omega = {params.omega:g}   {sl.grid[0]} x {sl.grid[1]} "
          f"states: {parts}; not identified {int((pt.labels < 0).sum())}\n"
          f"  dataset written to {args.out}")
    return 0

