"""``geardyn margin``: how far the rated point is from the nearest boundary in each direction."""

from __future__ import annotations

import json

from geardyn.cli.verdict_options import add_pair_options, read_pair_and_backlash
from geardyn.errors import GeardynError


def add_parser(sub) -> None:
    cmd = sub.add_parser("margin")
    add_pair_options(cmd)
    cmd.add_argument("--speed-rpm", metavar="N", required=True, help="rated pinion speed in rpm")
    cmd.add_argument("--search", type=float, default=0.5, metavar="F",
                     help="search the speed within +-F of the rated speed (0.5)")
    cmd.add_argument("--census", type=int, default=32, metavar="K",
                     help="initial states of the census of attractors at the rated point (32; 0: none)")
    cmd.add_argument("--json", action="store_true", help="print the record as one JSON object")
    cmd.set_defaults(run=_cmd_margin)


def speed_value(text: str, option: str = "--speed-rpm") -> float:
    try:
        value = float(text)
    except ValueError:
        raise GeardynError(f"{option}: expected one speed in rpm, got {text!r}") from None
    if not value > 0:
        raise GeardynError(f"{option}: the speed must be > 0 rpm, got {text!r}")
    return value


def _cmd_margin(args) -> int:
    from geardyn.parallel.executors import ProgressBar
    from geardyn.physical.verdict import physical_margins

    rpm = speed_value(args.speed_rpm)
    if args.census < 0:
        raise GeardynError(f"--census must be >= 0, got {args.census}")
    if not 0 < args.search < 1:
        raise GeardynError(f"--search must be in (0, 1), got {args.search}")
    pair, _ = read_pair_and_backlash(args)
    pair.params(rpm)       # an absurd speed is refused before the work
    with ProgressBar(desc="margins", unit=" orbits", disable=None, leave=False) as bar:
        def progress(direction, lam):
            bar.set_postfix_str(direction, refresh=False)
            bar.update()
        rec = physical_margins(pair, rpm, search=args.search, census=args.census, progress=progress)
    print(json.dumps(rec) if args.json else margin_table(rec))
    return 0


def _attractor(a: dict) -> str:
    kv = "n/a" if a["kv"] is None else f"{a['kv']:.3f}"
    return f"{a['motion']} ({a['label']}), K_v {kv}"


def margin_table(rec: dict) -> str:
    r = rec["rated"]
    lines = [f"geardyn margin   rated {r['speed_rpm']:,.0f} rpm, half backlash {r['backlash_um']:.4g} um: "
             f"{_attractor(r['attractor'])}", ""]
    for b in rec["boundaries"]:
        if b["kind"] is None:
            lines.append(f"  {b['direction']:14s} {b['message']}")
            continue
        where = (f"at {b['speed_rpm']:,.1f} rpm" if b["direction"].startswith("speed")
                 else f"at {b['backlash_um']:.4g} um")
        d = b["distance"]
        far = (f"{d['rpm']:,.1f} rpm ({d['percent']:.1f} %)" if "rpm" in d
               else f"{d['um']:.3g} um" + ("" if d["percent"] is None else f" ({d['percent']:.0f} %)"))
        beyond = "not identified" if b["beyond"] is None else _attractor(b["beyond"])
        flag = "" if b["located"] else f"  NOT LOCATED (residual {b['residual']:.1e})"
        lines.append(f"  {b['direction']:14s} {b['kind']:18s} {where:16s} {far:24s} beyond: {beyond}{flag}")
    lines += ["", "  attractors at the rated point" + (f" (census of {rec['census_samples']} starts)"
                                                       if "census_samples" in rec else "")]
    for a in rec["attractors"]:
        basin = "" if a["basin"] is None else f"   basin {100 * a['basin']:.0f} +- {100 * a['basin_se']:.0f} %"
        lines.append(f"    {_attractor(a)}   impact {a['impact']}{basin}")
    return "\n".join(lines)
