"""``geardyn runup``: the pair integrated through a speed ramp, to NetCDF and a waterfall figure."""

from __future__ import annotations

import math

from geardyn.cli.common import written
from geardyn.cli.verdict_options import add_pair_options, read_pair_and_backlash
from geardyn.errors import GeardynError
from geardyn.store.outputs import figure_file, output_file


def add_parser(sub) -> None:
    cmd = sub.add_parser("runup")
    add_pair_options(cmd)
    cmd.add_argument("--speed-rpm", metavar="START:STOP", required=True,
                     help="start and end speed in rpm (START > STOP: a run-down)")
    cmd.add_argument("--rate", type=float, required=True, metavar="R", help="speed change in rpm/s (> 0)")
    cmd.add_argument("--steady", type=int, default=21, metavar="N",
                     help="speeds of the steady sweeps up and down drawn beside it (21; 0: none)")
    cmd.add_argument("--out", metavar="FILE", help="NetCDF file of the run (.nc)")
    cmd.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    cmd.add_argument("--plot", metavar="FILE", default="figures/runup.png",
                     help="the waterfall figure (figures/runup.png)")
    cmd.set_defaults(run=_cmd_runup)


def _speeds(text: str) -> tuple[float, float]:
    """START:STOP, two different finite speeds in rpm in either order (START > STOP: a run-down)."""
    want = ("expected START:STOP, two different speeds in rpm (START < STOP a run-up, START > STOP "
            f"a run-down), got {text!r}")
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        a, b = float(parts[0]), float(parts[1])
    except ValueError:
        raise GeardynError(f"--speed-rpm: {want}") from None
    if not (math.isfinite(a) and math.isfinite(b)) or a == b:
        raise GeardynError(f"--speed-rpm: {want}")
    return a, b


def _cmd_runup(args) -> int:
    from geardyn.parallel.executors import Progress
    from geardyn.physical.verdict import physical_runup
    from geardyn.plots.runup import rate_words, runup_figure
    from geardyn.store.runup import save_runup

    rpm0, rpm1 = _speeds(args.speed_rpm)
    if min(rpm0, rpm1) <= 0:
        raise GeardynError(f"--speed-rpm: speeds must be > 0 rpm, got {args.speed_rpm!r}")
    if not args.rate > 0:
        raise GeardynError(f"--rate must be > 0 rpm/s, got {args.rate!r}")
    if args.steady < 0 or args.steady == 1:
        raise GeardynError(f"--steady must be 0 or >= 2, got {args.steady}")
    if args.out:
        output_file("--out", args.out, overwrite=args.overwrite, suffixes=(".nc",))
    replaces = figure_file("--plot", args.plot)
    pair, _ = read_pair_and_backlash(args)
    shown = {}        # the stage whose progress is shown, and its bar: one bar at a time

    def progress(stage, done, total):
        if shown.get("stage") != stage:
            if shown:
                shown["bar"].__exit__(None, None, None)
            shown.update(stage=stage, bar=Progress(total=total, desc=f"runup: {stage}",
                                                   unit="mesh cycle" if stage == "run-up" else "sweep"))
        shown["bar"].update(done - shown["bar"].done)

    try:
        rec = physical_runup(pair, rpm0, rpm1, args.rate, steady=args.steady, progress=progress)
    finally:
        if shown:
            shown["bar"].__exit__(None, None, None)
    path = runup_figure(rec, args.plot)
    if args.out:
        save_runup(rec, args.out)
    duration = rec["time_s"][-1]
    print(f"geardyn runup   {rpm0:,.0f} -> {rpm1:,.0f} rpm at {rate_words(args.rate)} rpm/s: {duration:.4g} s, "
          f"{rec['mesh_cycles']:,.0f} mesh cycles, {rec['events']} contact changes; peak mesh force "
          f"{rec['mesh_force_n'].max() / 1e3:.4g} kN (static {rec['static_mesh_force_n'] / 1e3:.4g} kN)")
    print(written(path, replaces) + (f"; run saved to {args.out}" if args.out else ""))
    return 0
