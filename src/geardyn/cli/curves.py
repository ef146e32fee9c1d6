"""``geardyn curves``: two-parameter curves of PD, fold, NS and grazing bifurcations."""

from __future__ import annotations

import json
import os
import sys

from geardyn import models
from geardyn.cli.common import add_param_options, params_from_args, parse_range, written
from geardyn.errors import GeardynError
from geardyn.store.outputs import figure_file, output_file


def add_parser(sub) -> None:
    cv = sub.add_parser("curves")
    add_param_options(cv, ranges=True)
    cv.add_argument("--max-period", type=int, default=8, metavar="N",
                    help="largest period of the seeding diagrams and the curves (8)")
    cv.add_argument("--seeds", type=int, default=5, metavar="N",
                    help="one-parameter diagrams along each axis that seed the curves (5)")
    cv.add_argument("--workers", type=int, metavar="N",
                    help="local processes for the seeding diagrams and the curves (default: all cores)")
    cv.add_argument("--out", metavar="FILE", help="save the curves (.nc NetCDF or .json)")
    cv.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    cv.add_argument("--json", action="store_true", help="print the curves as JSON")
    cv.add_argument("--plot", metavar="FILE", help="write a figure of the curves (.png, .pdf or .svg)")
    from geardyn.cli import physical
    # --gear F --speed-rpm A:B: the Omega range in rpm (with --train: the input speed's)
    physical.add_gear_options(cv, speed_range=True, range_is="the curves' first axis")
    cv.set_defaults(run=_cmd_curves)



def load_curves_file(path):
    if path is None:
        return None
    from geardyn.store.curves import load_curves
    return load_curves(path)


def _cmd_curves(args) -> int:
    ranges: dict = {}
    params = params_from_args(args, ranges)
    axes = models.of(params).default_axes        # Omega and the contact clearance
    defaults = dict(zip(axes, ("1:2", "0:0.5")))
    if set(ranges) <= set(defaults):            # the (Omega, b) plane, by default the whole one
        typed = {n: getattr(args, n, None) for n in defaults}
        if "omega" in typed:
            typed["omega"] = typed["omega"] or getattr(args, "speed_rpm", None)
        scalar = [n for n in defaults if n not in ranges and typed[n] is not None]
        if scalar:   # a value typed is never replaced by a default range
            n = scalar[0]
            option = "--speed-rpm" if n == "omega" and getattr(args, "omega", None) is None else f"--{n}"
            raise GeardynError(f"curves: {option} {typed[n]} is one value, and a curves run needs two "
                               f"ranges START:STOP (e.g. --{n} {defaults[n]}); geardyn diagram is the "
                               "one-parameter tool")
        ranges = {**defaults, **ranges}
    if len(ranges) != 2:
        raise GeardynError(f"curves: give two parameters as ranges START:STOP (default --{axes[0]} 1:2 "
                           f"--{axes[1]} 0:0.5), got {len(ranges)}: {', '.join(ranges) or 'none'}"
                           + ("; geardyn diagram is the one-parameter tool" if len(ranges) == 1 else ""))
    names = axes if set(ranges) == set(defaults) else tuple(ranges)
    box = [parse_range(n, ranges[n]) for n in names]
    return run_curves(args, params, names, box, workers=args.workers or os.cpu_count() or 1,
                      axes=_pair_axes(args, names))


def _pair_axes(args, names):
    """The figure's axes of ``curves --gear``: Omega in rpm when the speed was given in rpm, b as the
    half backlash in µm (another parameter as it is); None without --gear."""
    pair = getattr(args, "gear_pair", None)
    if pair is None:
        return None
    from geardyn.plots.style import AXIS_WORDS
    s = pair.scales()
    physical = {"b": (s.length * 1e6, "half backlash (µm)")}
    if getattr(args, "speed_rpm", None) is not None:
        physical["omega"] = (s.omega_n / s.mesh_frequency_per_rpm, "pinion speed (rpm)")
    return tuple(physical.get(n, (1.0, AXIS_WORDS.get(n, n))) for n in names)


def run_curves(args, params, names, box, workers: int, prepare=None, axes=None) -> int:
    """The curves in the plane ``names`` over ``box`` ((lo, hi) each), saved, drawn and printed as
    the options say: what ``geardyn curves`` does once the plane is known (a pair's or, with
    ``--train``, a train's: `geardyn.cli.train`). ``prepare``: called once every option is
    checked, before the work (a train compiles its kernel there); ``axes``: the figure's
    (factor, label) of each parameter (`geardyn.plots.curves.curves_figure`)."""
    from geardyn.batch.curves import compute_curves
    from geardyn.store.curves import curves_record, save_curves

    if args.max_period < 1 or args.seeds < 1:
        raise GeardynError(f"--max-period and --seeds must be >= 1, got {args.max_period}, {args.seeds}")
    # every output checked before the work, not after it
    if args.out:
        output_file("--out", args.out, overwrite=args.overwrite, suffixes=(".nc", ".json"))
    replaces = figure_file("--plot", args.plot) if args.plot else False
    if prepare is not None:
        prepare()
    ds = compute_curves(params, box[0], box[1], names=tuple(names), seeds=args.seeds,
                        max_period=args.max_period, workers=workers)
    if args.out:
        save_curves(ds, args.out)
    if args.plot:
        from geardyn.plots.curves import curves_figure
        curves_figure(ds, args.plot, axes=axes)
    print(json.dumps(curves_record(ds)) if args.json else curves_table(ds))
    if args.plot:
        print(written(args.plot, replaces), file=sys.stderr if args.json else sys.stdout)
    return 0


def curves_table(ds) -> str:
    names = json.loads(ds.attrs["parameters"])
    lines = [f"geardyn curves   {ds.sizes['curve']} curves in ({names[0]}, {names[1]})"]
    for i in range(ds.sizes["curve"]):
        k = int(ds["npoints"].values[i])
        x, y = ds[names[0]].values[i, :k], ds[names[1]].values[i, :k]
        kind = str(ds["type"].values[i]) + (f" {ds['surface'].values[i]}" if ds["surface"].values[i] else "")
        grazed = str(ds["grazed"].values[i]) if "grazed" in ds else ""
        kind += f" ({grazed})" if grazed not in ("", "mesh") else ""     # a train's mesh, a bearing
        if "mesh_impact" in ds and not grazed:           # a train's PD, SN, NS curve: its impacting meshes
            from geardyn.store.curves import impacting_words
            kind += impacting_words(ds, i)
        lines.append(f"  {i:3d}  {kind:11s} P{int(ds['period'].values[i]):<3d} {k:5d} points  "
                     f"{names[0]} {x.min():.5f} .. {x.max():.5f}  {names[1]} {y.min():.5f} .. {y.max():.5f}")
    for q in range(ds.sizes["codim2"]):
        lines.append(f"  codim-2 {ds['codim2_type'].values[q]:11s} on curve {int(ds['codim2_curve'].values[q])}: "
                     f"{names[0]} = {ds[f'codim2_{names[0]}'].values[q]:.7f}, "
                     f"{names[1]} = {ds[f'codim2_{names[1]}'].values[q]:.7f}")
    return "\n".join(lines)

