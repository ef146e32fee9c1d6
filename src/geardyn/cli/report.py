"""``geardyn report``: one self-contained HTML file with the engineer's verdict on a gear pair.

Each part is computed by the geardyn command that the page prints under it (run in-process),
so the page says exactly how to reproduce it: the map (``geardyn map``, which resumes its
store), K_v against ISO (``geardyn kv``), the margins and the attractors at the rated point
(``geardyn margin``) and, when asked, a run-up (``geardyn runup``). Their outputs are kept in
a work directory next to the page (``REPORT.files/``); a part whose command has not changed is
read back from there, so an interrupted report resumes where it stopped.
"""

from __future__ import annotations

import io
import json
import math
import shlex
import sys
from contextlib import redirect_stdout
from pathlib import Path

from geardyn.cli.common import parse_range
from geardyn.cli.verdict_options import backlash_length
from geardyn.errors import GeardynError, StoreMismatch
from geardyn.store.outputs import output_file

UM = 1e6


def add_parser(sub) -> None:
    cmd = sub.add_parser("report")
    cmd.add_argument("--gear", metavar="FILE", required=True, help="gear-pair TOML file (docs/physical.md)")
    cmd.add_argument("--speed-rpm", metavar="START:STOP:COUNT", required=True, help="speeds of the map and of K_v")
    cmd.add_argument("--backlash", metavar="START:STOP[unit]:COUNT", required=True,
                     help="half backlashes of the map, e.g. 0:17.5um:36")
    cmd.add_argument("--rated-rpm", metavar="N", required=True, help="rated pinion speed in rpm")
    cmd.add_argument("--rated-backlash", metavar="LENGTH",
                     help="rated half backlash with its unit (default: the file's mesh.backlash)")
    cmd.add_argument("--census", type=int, default=16, metavar="K",
                     help="initial states of the census at the rated point (16)")
    cmd.add_argument("--runup-rate", type=float, metavar="R",
                     help="also a run-up over the speed range at R rpm/s, with its waterfall")
    cmd.add_argument("--curves", action="store_true",
                     help="also the bifurcation curves over the map (geardyn curves; a minute or more)")
    cmd.add_argument("--workers", type=int, metavar="N",
                     help="local processes of the map and the curves (default: all cores)")
    cmd.add_argument("--out", metavar="FILE", required=True, help="the HTML file (its work files go to FILE.files/)")
    cmd.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    cmd.set_defaults(run=_cmd_report)


class _Steps:
    """Runs the parts as geardyn commands, keeping their output; reuses a part whose command is unchanged."""

    def __init__(self, work: Path, total: int, stamp: str = ""):
        self.work, self.total, self.done, self.stamp = work, total, 0, stamp

    def run(self, name: str, argv: list[str], outputs=(), always: bool = False) -> str:
        self.done += 1
        line = "geardyn " + shlex.join(argv)
        key = line + self.stamp     # the command and the gear file's content: an edited file is recomputed
        cmd, out = self.work / f"{name}.cmd", self.work / f"{name}.out"
        if (not always and cmd.exists() and cmd.read_text() == key and out.exists()
                and all(Path(o).exists() for o in outputs)):
            print(f"[{self.done}/{self.total}] {name}: unchanged, read back from {self.work}/", file=sys.stderr)
            return out.read_text()
        print(f"[{self.done}/{self.total}] {name}: {line}", file=sys.stderr)
        cmd.unlink(missing_ok=True)           # a part interrupted half-way is not reused
        buf = io.StringIO()
        parsed = _parts_parser().parse_args(argv)
        with redirect_stdout(buf):          # a mistake raises, and `geardyn` prints it as one line
            status = parsed.run(parsed)
        if status != 0:
            raise GeardynError(f"report: the {name} part failed (exit status {status}): {line}")
        out.write_text(buf.getvalue())
        cmd.write_text(key)
        return buf.getvalue()


def _parts_parser():
    """The parser of the commands a report runs (not `geardyn.cli.main`'s: main imports this module)."""
    from geardyn.cli.commands import add_command
    from geardyn.cli.common import Parser

    parser = Parser(prog="geardyn")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in ("map", "curves", "kv", "margin", "runup"):
        add_command(sub, command)
    return parser


def _cmd_report(args) -> int:
    from geardyn.physical.gearfile import read_pair_tables

    lo, hi, n = parse_range("speed-rpm", args.speed_rpm, count=True)
    if lo <= 0:
        raise GeardynError(f"--speed-rpm: speeds must be > 0 rpm, got {args.speed_rpm!r}")
    try:
        rated = float(args.rated_rpm)
    except ValueError:
        raise GeardynError(f"--rated-rpm: expected a speed in rpm, got {args.rated_rpm!r}") from None
    if not lo <= rated <= hi:
        raise GeardynError(f"--rated-rpm {rated:g} lies outside --speed-rpm {lo:g}..{hi:g}: the map and K_v "
                           "must contain the rated point")
    if args.census < 0:
        raise GeardynError(f"--census must be >= 0, got {args.census}")
    if args.runup_rate is not None and not (math.isfinite(args.runup_rate) and args.runup_rate > 0):
        raise GeardynError(f"--runup-rate must be > 0 rpm/s, got {args.runup_rate!r}")
    out = output_file("--out", args.out, overwrite=args.overwrite, suffixes=(".html",))
    pair, tables = read_pair_tables(args.gear)
    rated_b = backlash_length(args.rated_backlash, "--rated-backlash")
    rated_b = pair.mesh.backlash if rated_b is None else rated_b
    b_text = f"{rated_b * UM:.10g}um"
    work = out.with_name(out.name + ".files")
    work.mkdir(parents=True, exist_ok=True)
    if out.exists():         # --overwrite (output_file checked it): no stale page if a part fails
        out.unlink()
    steps = _Steps(work, 3 + bool(args.runup_rate) + bool(args.curves), _stamp(args.gear))
    gear = ["--gear", args.gear]
    store = str(work / "map.zarr")
    map_argv = ["map", *gear, "--speed-rpm", args.speed_rpm, "--backlash", args.backlash, "--out", store,
                "--resume-or-start", "--no-plot"] + (["--workers", str(args.workers)] if args.workers else [])
    map_text = _run_map(steps, map_argv, store, args.overwrite)
    curves_argv = None
    if args.curves:                  # over the map's own (Omega, b) box
        from geardyn.store.mapstore import load_map
        ds = load_map(store)
        b = ds["b"].values
        nc = str(work / "curves.nc")
        curves_argv = ["curves", *gear, "--speed-rpm", f"{lo:.10g}:{hi:.10g}",
                       "--b", f"{float(b.min())!r}:{float(b.max())!r}", "--seeds", "3", "--max-period", "2",
                       "--out", nc, "--overwrite"] + (["--workers", str(args.workers)] if args.workers else [])
        steps.run("curves", curves_argv, outputs=(nc,))
    kv_png = str(work / "kv.png")
    kv_argv = ["kv", *gear, "--speed-rpm", args.speed_rpm, "--backlash", b_text, "--json", "--plot", kv_png]
    kv = json.loads(steps.run("kv", kv_argv, outputs=(kv_png,)).splitlines()[-1])
    margin_argv = ["margin", *gear, "--speed-rpm", f"{rated:.10g}", "--backlash", b_text,
                   "--census", str(args.census), "--json"]
    margins = json.loads(steps.run("margin", margin_argv))
    runup_argv = None
    if args.runup_rate:
        ru_png, ru_nc = str(work / "runup.png"), str(work / "runup.nc")
        runup_argv = ["runup", *gear, "--speed-rpm", f"{lo:.10g}:{hi:.10g}", "--rate", f"{args.runup_rate:g}",
                      "--backlash", b_text, "--out", ru_nc, "--overwrite", "--plot", ru_png]
        steps.run("runup", runup_argv, outputs=(ru_png, ru_nc))
    page = _page(args, pair, tables, kv, margins, map_text, store, work,
                 {"map": map_argv, "kv": kv_argv, "margin": margin_argv, "runup": runup_argv,
                  "curves": curves_argv})
    out.write_text(page, encoding="utf-8")
    print(f"report written to {out} ({len(page) / 1e6:.2f} MB, self-contained; work files in {work}/)")
    return 0


def _stamp(gear: str) -> str:
    """The gear file's content as a line of a part's key: a part is read back only for the same file."""
    import hashlib

    return "\n# --gear sha256 " + hashlib.sha256(Path(gear).read_bytes()).hexdigest()


def _run_map(steps: _Steps, argv: list[str], store: str, overwrite: bool) -> str:
    """The map part: its store resumes by itself; a store of the work folder computed with other
    settings (the pair file edited, other axes) is recomputed with --overwrite, else refused with
    what to do."""
    try:
        return steps.run("map", argv, always=True)
    except StoreMismatch as exc:
        if not Path(store).exists():
            raise
        if not overwrite:
            raise GeardynError(f"report: the work folder's map {store!r} was computed with other settings "
                               f"({exc}); add --overwrite to recompute the report's "
                               "work files, or give another --out") from None
    print(f"report: the work folder's map {store!r} was computed with other settings: recomputing it "
          "(--overwrite)", file=sys.stderr)
    steps.done -= 1
    fresh = [a for a in argv if a != "--resume-or-start"] + ["--overwrite"]
    return steps.run("map", fresh, always=True)


def _page(args, pair, tables, kv, margins, map_text, store, work, argv) -> str:
    from geardyn.physical.verdict import verdict_sentences
    from geardyn.plots.report import rated_map_figure, report_html, table
    from geardyn.store.mapstore import load_map

    cmd = lambda a: "geardyn " + shlex.join(a)  # noqa: E731
    sc = pair.scales()
    iso = kv["iso"]
    q = iso["quality"]
    inputs = [("pinion / gear teeth", f"{pair.pinion.teeth} / {pair.gear.teeth}"),
              ("pinion torque", f"{pair.torque:g} N m"),
              ("half backlash (rated)", f"{margins['rated']['backlash_um']:.4g} um"),
              ("masses", f"{pair.pinion.mass:g} kg / {pair.gear.mass:g} kg"),
              ("inertias", f"{pair.pinion.inertia:g} / {pair.gear.inertia:g} kg m^2"),
              ("base radii", f"{pair.pinion.base_radius * 1e3:.5g} / {pair.gear.base_radius * 1e3:.5g} mm"),
              ("mean mesh stiffness k_m", f"{pair.mesh.stiffness:.4g} N/m"),
              ("stiffness variation", ", ".join(f"{a:g}" for a in pair.mesh.stiffness_variation) or "none"),
              ("transmission error", ", ".join(f"{e * UM:.3g} um" for e in pair.mesh.error_amplitude) or "none"),
              ("quality", f"f_pb {q['base_pitch_deviation_um']:.3g} um, f_falpha {q['profile_deviation_um']:.3g} um "
                          f"({q['source']}), C_a {q['tip_relief_um']:.3g} um, K_A {q['application_factor']:g}")]
    derived = [("equivalent mass m_e", f"{pair.equivalent_mass:.5g} kg"),
               ("mesh mode on its bearings (the pair's modes: geardyn convert)",
                f"{kv['mesh_mode_hz']:,.5g} Hz, met by the mesh frequency at {kv['mesh_mode_speed_rpm']:,.5g} rpm"),
               ("natural modes in contact", ", ".join(
                   f"{f:,.5g} Hz" + (" (mesh mode)" if k + 1 == kv["modes"]["mesh_mode"] else "")
                   for k, f in enumerate(kv["modes"]["frequency_hz"]))),
               ("mesh mode with rigid bearings sqrt(k_m / m_e) (the frequency scale)",
                f"{kv['mesh_mode_rigid_bearings_hz']:,.5g} Hz, Omega = 1 at {kv['omega_1_speed_rpm']:,.5g} rpm"),
               ("ISO 6336-1 resonance speed n_E1 (rigid bearings)", f"{kv['n_e1_rpm']:,.5g} rpm"),
               ("static mesh force F_m = T1 / r_b1", f"{pair.static_force:,.5g} N"),
               ("static deflection F_m / k_m", f"{pair.static_force / pair.mesh.stiffness * UM:.4g} um"),
               ("ISO line load K_A F_t / b", f"{iso['line_load_n_per_mm']:.4g} N/mm"),
               ("ISO c' / c_gamma_alpha", f"{iso['c_single_n_per_mm_um']:.4g} / {iso['c_gamma_n_per_mm_um']:.4g} "
                                          "N/(mm um)"),
               ("contact ratio eps_alpha", f"{iso['eps_gamma']:.4g}"),
               ("length scale L", f"{sc.length * UM:.4g} um")]
    ds = load_map(store)
    map_png = work / "map.png"
    curves = None
    if argv["curves"]:
        from geardyn.store.curves import load_curves
        curves = load_curves(work / "curves.nc")
    rated_map_figure(ds.isel(sweep=0), margins["rated"]["speed_rpm"], margins["rated"]["backlash_um"],
                     margins["boundaries"], map_png, curves=curves)
    bound_rows = []
    for b in margins["boundaries"]:
        if b["kind"] is None:
            bound_rows.append((b["direction"], "none", "", "", b["message"]))
            continue
        d = b["distance"]
        far = (f"{d['rpm']:,.1f} rpm ({d['percent']:.1f} %)" if "rpm" in d
               else f"{d['um']:.3g} um" + ("" if d["percent"] is None else f" ({d['percent']:.0f} %)"))
        beyond = "" if b["beyond"] is None else f"{b['beyond']['motion']} ({b['beyond']['label']}), K_v " \
                                                f"{b['beyond']['kv']:.3f}"
        bound_rows.append((b["direction"], b["kind"], f"{b['speed_rpm']:,.1f} rpm, {b['backlash_um']:.4g} um",
                           far, beyond))
    att_rows = [(a["motion"], a["label"], a["impact"], "n/a" if a["kv"] is None else f"{a['kv']:.3f}",
                 "" if a["mesh_force_max_n"] is None else f"{a['mesh_force_max_n'] / 1e3:.4g} kN",
                 "" if a["basin"] is None else f"{100 * a['basin']:.0f} +- {100 * a['basin_se']:.0f} %")
                for a in margins["attractors"]]
    kv_rows = [(f"{r:,.0f}", f"{nr:.3f}", rng, f"{k:.3f}", "n/a" if u is None else f"{u:.3f}", lu,
                "n/a" if d is None else f"{d:.3f}", ld)
               for r, nr, rng, k, u, lu, d, ld in zip(kv["speed_rpm"], kv["resonance_ratio"], kv["iso_range"],
                                                      kv["kv_iso"], kv["kv_up"], kv["label_up"], kv["kv_down"],
                                                      kv["label_down"])]
    sections = [
        {"title": "Verdict", "sentences": verdict_sentences(kv, margins)},
        {"title": "The pair: inputs and derived values",
         "html": table(inputs, ("input", "value")) + "<p></p>" + table(derived, ("derived", "value")),
         "commands": [f"geardyn convert --gear {shlex.quote(args.gear)}"]},
        {"title": "Map: impact state and period over speed and half backlash", "image": str(map_png),
         "alt": "I/P map with the rated point and the nearest boundaries",
         "html": "<pre>" + _escape(map_text.strip()) + "</pre>",
         "commands": [cmd(argv["map"])] + ([cmd(argv["curves"])] if argv["curves"] else [])},
        {"title": "Dynamic factor K_v against ISO 6336-1 method B", "image": kv["plot"] if "plot" in kv else
         str(work / "kv.png"), "alt": "K_v over speed",
         "html": table(kv_rows, ("rpm", "N", "ISO range", "K_v ISO", "up", "I/P", "down", "I/P")),
         "commands": [cmd(argv["kv"])]},
        {"title": "Margins from the rated point",
         "html": table(bound_rows, ("direction", "boundary", "where", "how far", "beyond")),
         "commands": [cmd(argv["margin"])]},
        {"title": "Coexisting attractors at the rated point",
         "html": table(att_rows, ("motion", "I/P", "impact", "K_v", "peak mesh force", "basin")),
         "commands": [cmd(argv["margin"])]},
    ]
    if argv["runup"]:
        sections.append({"title": "Run-up: order spectrum over speed", "image": str(work / "runup.png"),
                         "alt": "run-up waterfall", "commands": [cmd(argv["runup"])]})
    sections.append({"title": "Reproduce the whole report",
                     "commands": ["geardyn " + shlex.join(sys.argv[1:]) if sys.argv[1:2] == ["report"]
                                  else _report_command(args)]})
    return report_html(f"geardyn report: {Path(args.gear).name}, rated {float(args.rated_rpm):,.0f} rpm", sections)


def _report_command(args) -> str:
    argv = ["report", "--gear", args.gear, "--speed-rpm", args.speed_rpm, "--backlash", args.backlash,
            "--rated-rpm", args.rated_rpm, "--census", str(args.census), "--out", args.out]
    if args.rated_backlash:
        argv += ["--rated-backlash", args.rated_backlash]
    if args.runup_rate:
        argv += ["--runup-rate", f"{args.runup_rate:g}"]
    if args.curves:
        argv += ["--curves"]
    return "geardyn " + shlex.join(argv)


def _escape(text: str) -> str:
    import html
    return html.escape(text)
