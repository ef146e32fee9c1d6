"""Command line: ``geardyn point`` (more subcommands join here).

User mistakes (bad parameter, option, file, non-convergence) print one line
``geardyn: error: ...`` and exit non-zero, without a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys

import numpy as np

from geardyn import __version__
from geardyn.attractor import (AttractorOptions, PERIODIC, find_attractor, periodic_attractor,
                               static_equilibrium)
from geardyn.errors import GeardynError
from geardyn.integrate import flow
from geardyn.params import HARMONIC_FIELDS, GearParams
from geardyn.shooting import shoot_or_raise

_IMPACT_WORDS = {0: "no impact", 1: "single-sided impact", 2: "double-sided impact"}


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage dump)."""

    def error(self, message):
        raise GeardynError(message)


def _param_fields():
    return [f.name for f in dataclasses.fields(GearParams) if f.name != "_array"]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="geardyn", description="Nonlinear dynamics of spur gear pairs with backlash.")
    parser.add_argument("--version", action="version", version=f"geardyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    point = sub.add_parser("point", help="find and describe the attractor (or a period-N orbit) at one point")
    group = point.add_argument_group("model parameters (MODEL.md section 2; defaults there)")
    defaults = GearParams()
    for name in _param_fields():
        helptext = f"default {getattr(defaults, name)}"
        if name in HARMONIC_FIELDS:
            helptext += "; one value per harmonic, comma-separated"
        group.add_argument(f"--{name}", metavar="X", help=helptext)
    point.add_argument("--params", metavar="FILE", help="TOML file of parameters (options override it)")
    point.add_argument("--period", type=int, metavar="N", help="shoot for the period-N orbit (stable or not)")
    point.add_argument("--guess", metavar="x1,...,x6", help="initial guess (with --period) or initial state")
    point.add_argument("--max-period", type=int, default=32, metavar="N", help="largest period detected (32)")
    point.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    point.add_argument("--plot", metavar="FILE", help="write the figure (.png, .pdf or .svg)")
    point.set_defaults(run=_cmd_point)
    return parser


def params_from_args(args) -> GearParams:
    base = GearParams.from_toml(args.params) if args.params else GearParams()
    given = {name: getattr(args, name) for name in _param_fields() if getattr(args, name) is not None}
    return base.replace(**given)


def _parse_state(text: str) -> np.ndarray:
    try:
        x = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise GeardynError(f"--guess: expected 6 comma-separated numbers, got {text!r}") from None
    if x.shape != (6,) or not np.all(np.isfinite(x)):
        raise GeardynError(f"--guess: expected 6 finite comma-separated numbers, got {text!r}")
    return x


def _cmd_point(args) -> int:
    params = params_from_args(args)
    if args.max_period is not None and args.max_period < 1:
        raise GeardynError(f"--max-period must be >= 1, got {args.max_period}")
    if args.period is not None and args.period < 1:
        raise GeardynError(f"--period must be >= 1, got {args.period}")
    guess = _parse_state(args.guess) if args.guess else None
    if args.period is not None:
        if guess is None:  # a point of the attractor's basin after a short transient
            guess = flow(params, static_equilibrium(params), 100).raise_on_failure().end
        att = periodic_attractor(params, shoot_or_raise(params, guess, args.period))
    else:
        att = find_attractor(params, guess, options=AttractorOptions(max_period=args.max_period))
    if args.plot:
        from geardyn.plotting import point_figure
        point_figure(params, att, args.plot)
    if args.json:
        print(json.dumps(point_record(params, att)))
    else:
        print(point_table(params, att))
        if args.plot:
            print(f"figure written to {args.plot}")
    return 0


def point_record(params: GearParams, att) -> dict:
    """The JSON object of ``geardyn point --json``."""
    fq = att.floquet
    m = att.metrics
    finite = lambda v: v if v is None or math.isfinite(v) else None  # noqa: E731
    return {
        "period": att.period,
        "kind": att.kind,
        "impact": m.impact,
        "label": att.label,
        "multipliers": [[float(z.real), float(z.imag)] for z in fq.multipliers] if fq else [],
        "moduli": [float(v) for v in fq.moduli] if fq else [],
        "stable": bool(fq.stable) if fq else None,
        "critical": fq.critical if fq else None,
        "leading_kind": fq.kind if fq else None,
        "dc1": m.dc1, "dc2": m.dc2, "dlc": finite(m.dlc), "rms": m.rms,
        "contact_ratio": m.contact_ratio, "x5_min": m.x5_min, "x5_max": m.x5_max,
        "state": [float(v) for v in att.state],
        "residual": float(att.shot.residual) if att.shot else None,
        "lyapunov": att.lyapunov,
        "status": "ok" if att.period is not None else "unresolved",
        "message": att.message,
        "params": params.as_dict(),
    }


def point_table(params: GearParams, att) -> str:
    m = att.metrics
    lines = [f"geardyn point   b = {params.b:g}   Omega = {params.omega:g}   (T = {params.period:.6f})", ""]
    what = f"period {att.period}" if att.kind == PERIODIC else att.kind
    lines.append(f"  attractor       {what}   ({att.message})")
    lines.append(f"  impact          {m.impact} ({_IMPACT_WORDS[m.impact]})   I/P {att.label}")
    if att.floquet is not None:
        fq = att.floquet
        lines.append("  Floquet multipliers                       modulus")
        for z, r in zip(fq.multipliers, fq.moduli):
            lines.append(f"    {z.real:+.6f} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.6f}i"
                         f"              {r:.6f}")
        stab = "stable" if fq.stable else "unstable"
        lines.append(f"  stability       {stab}; leading multiplier kind {fq.kind}; "
                     f"critical: {fq.critical or 'none'}")
    else:
        lines.append(f"  Lyapunov        {att.lyapunov:.4g} +- {att.lyapunov_stderr:.1g} (largest, per unit tau)")
    lines += [
        f"  DC1             {m.dc1:.6f}   (teeth apart; contact ratio {m.contact_ratio:.6f})",
        f"  DC2             {m.dc2:.6f}   (back-side contact)",
        f"  DLC             {m.dlc:.6f}",
        f"  RMS(x5)         {m.rms:.6f}   (x5 in [{m.x5_min:.6f}, {m.x5_max:.6f}])",
        "  section point   " + "  ".join(f"{v:+.8f}" for v in att.state),
    ]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return args.run(args)
    except GeardynError as exc:
        print(f"geardyn: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("geardyn: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
