"""``geardyn convert``: a gear-pair file in physical units -> what it implies (SI), the scales, the parameters."""

from __future__ import annotations

import json
import math

from geardyn.cli.physical import add_gear_options, gear_base
from geardyn.errors import GeardynError
from geardyn.physical.derived import derived, derived_lines


def add_parser(sub) -> None:
    cmd = sub.add_parser("convert")
    add_gear_options(cmd)
    cmd.add_argument("--json", action="store_true", help="print one JSON object {params, scales, speed_rpm, derived}")
    cmd.set_defaults(run=_cmd_convert, params=None)


def _cmd_convert(args) -> int:
    if args.gear is None:
        raise GeardynError("convert: --gear FILE is required")
    params = gear_base(args, need_speed=False)   # the scales need no speed; the table says so
    pair, scales = args.gear_pair, args.gear_pair.scales()
    speed = scales.speed_rpm(params.omega) if args.speed_rpm is not None or pair.speed is not None else None
    info = derived(pair, speed)
    if args.json:
        print(json.dumps({"params": params.as_dict(), "scales": scales.as_dict(), "speed_rpm": speed,
                          "derived": info}))
        return 0
    lines = [f"geardyn convert   {args.gear}", ""] + derived_lines(info) + ["", "  scales"]
    lines += [f"    {k:28s} {v:.9g}" for k, v in zip(
        ("omega_n (rad/s)", "length (m)", "time (s)", "force (N)", "mesh freq. (rad/s per rpm)"),
        scales.as_dict().values())]
    lines.append(f"    omega_n / 2 pi               {scales.omega_n / (2 * math.pi):.6g} Hz (the mesh mode if the "
                 f"bearings were rigid; the pair's modes are listed above); Omega = 1 at "
                 f"{scales.speed_rpm(1.0):.6g} rpm")
    lines += ["", "  dimensionless parameters" + ("" if speed is not None else
                                                   "   (no speed given: omega is the default)")]
    lines += [f"    {k:6s} {v}" for k, v in params.as_dict().items()]
    print("\n".join(lines))
    return 0
