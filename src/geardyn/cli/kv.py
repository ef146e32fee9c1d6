"""``geardyn kv``: the simulated dynamic factor along a speed range beside ISO 6336-1 method B."""

from __future__ import annotations

import json
import sys

from geardyn.cli.common import parse_range, written
from geardyn.cli.verdict_options import add_pair_options, read_pair_and_backlash
from geardyn.errors import GeardynError
from geardyn.store.outputs import figure_file


def add_parser(sub) -> None:
    cmd = sub.add_parser("kv")
    add_pair_options(cmd)
    cmd.add_argument("--speed-rpm", metavar="START:STOP:COUNT", required=True,
                     help="pinion speeds in rpm, e.g. 2400:6000:37")
    cmd.add_argument("--census", type=int, default=0, metavar="K",
                     help="also a census of K initial states at each speed: the worst K_v (0: none)")
    cmd.add_argument("--json", action="store_true", help="print the record as one JSON object")
    cmd.add_argument("--plot", metavar="FILE", help="write the figure (.png, .pdf or .svg)")
    cmd.set_defaults(run=_cmd_kv)


def _cmd_kv(args) -> int:
    import numpy as np

    from geardyn.parallel.executors import ProgressBar
    from geardyn.physical.verdict import kv_comparison

    lo, hi, n = parse_range("speed-rpm", args.speed_rpm, count=True)
    if lo <= 0:
        raise GeardynError(f"--speed-rpm: speeds must be > 0 rpm, got {args.speed_rpm!r}")
    if args.census < 0:
        raise GeardynError(f"--census must be >= 0, got {args.census}")
    pair, tables = read_pair_and_backlash(args)
    replaces = figure_file("--plot", args.plot) if args.plot else False
    with ProgressBar(total=3 if args.census else 2, desc="kv sweeps", disable=None, leave=False) as bar:
        rec = kv_comparison(pair, tables, np.linspace(lo, hi, n), census=args.census,
                            progress=lambda done, total: bar.update())
    if args.plot:
        from geardyn.plots.kv import kv_figure
        kv_figure(rec, args.plot)
    print(json.dumps(rec) if args.json else kv_table(rec))
    if args.plot:
        print(written(args.plot, replaces), file=sys.stderr if args.json else sys.stdout)
    return 0


def kv_table(rec: dict) -> str:
    iso = rec["iso"]
    q = iso["quality"]
    lines = [f"geardyn kv   half backlash {rec['backlash_um']:.4g} um, static mesh force "
             f"{rec['static_mesh_force_n']:,.0f} N",
             f"  mesh mode on its bearings {rec['mesh_mode_hz']:,.0f} Hz, met by the mesh frequency at "
             f"{rec['mesh_mode_speed_rpm']:,.0f} rpm; with rigid bearings sqrt(k_m/m_e) "
             f"{rec['mesh_mode_rigid_bearings_hz']:,.0f} Hz (Omega = 1 at {rec['omega_1_speed_rpm']:,.0f} rpm)",
             f"  ISO 6336-1 n_E1 {rec['n_e1_rpm']:,.0f} rpm (ISO's resonance speed, rigid bearings)"
             f" (c' {iso['c_single_n_per_mm_um']:.4g}, c_gamma {iso['c_gamma_n_per_mm_um']:.4g} N/(mm um), "
             f"eps_gamma {iso['eps_gamma']:.4g}, line load {iso['line_load_n_per_mm']:.4g} N/mm, N_S {iso['n_s']:.3g})",
             f"  quality: f_pb {q['base_pitch_deviation_um']:.3g} um, f_falpha {q['profile_deviation_um']:.3g} um "
             f"({q['source']}), C_a {q['tip_relief_um']:.3g} um, y_alpha {q['running_in_um']:.3g} um, "
             f"K_A {q['application_factor']:.3g}", ""]
    worst = "kv_worst" in rec
    lines.append("     rpm       N   ISO range        K_v ISO   up  (I/P)      down (I/P)"
                 + ("     worst" if worst else ""))
    fmt = lambda v: "     n/a" if v is None else f"{v:8.3f}"  # noqa: E731
    for i, rpm in enumerate(rec["speed_rpm"]):
        row = (f"  {rpm:7.0f}  {rec['resonance_ratio'][i]:6.3f}   {rec['iso_range'][i]:15s} "
               f"{rec['kv_iso'][i]:7.3f} {fmt(rec['kv_up'][i])} {rec['label_up'][i]:6s} "
               f"{fmt(rec['kv_down'][i])} {rec['label_down'][i]:6s}")
        lines.append((row + (f" {fmt(rec['kv_worst'][i])}" if worst else "")).rstrip())
    return "\n".join(lines)
