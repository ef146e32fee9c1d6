"""``geardyn point``: the attractor (or a period-N orbit) at one point, as a table or JSON."""

from __future__ import annotations

import dataclasses
import json
import math
import sys

from geardyn import models
from geardyn.analyses.attractor import (PERIODIC, AttractorOptions, find_attractor, periodic_attractor,
                                        static_equilibrium)
from geardyn.cli import physical
from geardyn.cli.common import (IMPACT_WORDS, add_attractor_options, add_param_options, given, params_from_args,
                                parse_state, state_help, written)
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import flow
from geardyn.numerics.shooting import shoot_or_raise
from geardyn.store.outputs import figure_file


def add_parser(sub) -> None:
    point = sub.add_parser("point")
    add_param_options(point)
    point.add_argument("--period", type=int, metavar="N", help="shoot for the period-N orbit (stable or not)")
    point.add_argument("--guess", metavar="STATE",
                       help=f"initial guess (with --period) or initial state, one number per state ({state_help()})")
    point.add_argument("--max-period", type=int, default=32, metavar="N", help="largest period detected (32)")
    add_attractor_options(point, AttractorOptions())
    point.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    point.add_argument("--plot", metavar="FILE", help="write the figure (.png, .pdf or .svg)")
    physical.add_gear_options(point, backlash=True)
    point.add_argument("--all", action="store_true",
                       help="every attractor reached from the equilibrium, --guess and --samples states")
    point.add_argument("--samples", type=int, default=32, metavar="K",
                       help="with --all: Sobol initial states in the box of docs/attractors.md (32)")
    point.set_defaults(run=_cmd_point)



def _cmd_point(args) -> int:
    params = params_from_args(args)
    if args.max_period is not None and args.max_period < 1:
        raise GeardynError(f"--max-period must be >= 1, got {args.max_period}")
    if args.period is not None and args.period < 1:
        raise GeardynError(f"--period must be >= 1, got {args.period}")
    guess = parse_state(args.guess, models.of(params)) if args.guess else None
    if args.all:
        return _point_census(args, params, guess)
    options = AttractorOptions(**given(args, max_period="max_period", max_transient="max_transient",
                                        window="window"))
    replaces = figure_file("--plot", args.plot) if args.plot else False
    if args.period is not None:
        if guess is None:  # a point of the attractor's basin after a short transient
            guess = flow(params, static_equilibrium(params), 100).raise_on_failure().end
        att = periodic_attractor(params, shoot_or_raise(params, guess, args.period))
    else:
        att = find_attractor(params, guess, options=options)
    if args.plot:
        from geardyn.plots.point import PointUnits, point_figure
        pair = getattr(args, "gear_pair", None)       # with --gear: ms, µm, N, rpm
        point_figure(params, att, args.plot,
                     units=None if pair is None else PointUnits.of(pair.scales(), params))
    phys = physical.point_physical(args, params, att)    # None without --gear
    if args.json:
        print(json.dumps(point_record(params, att) | ({"physical": phys} if phys else {})))
    else:
        print(point_table(params, att) + (f"\n{physical.physical_table(phys)}" if phys else ""))
    if args.plot:   # on stderr with --json, so that stdout stays one JSON object
        print(written(args.plot, replaces), file=sys.stderr if args.json else sys.stdout)
    return 0


def _point_census(args, params, guess) -> int:
    from geardyn.analyses.census import CensusOptions, census
    from geardyn.cli.census_report import census_record, census_table

    if args.period is not None or args.plot:
        raise GeardynError("--all finds every attractor: it takes neither --period nor --plot "
                           "(geardyn basins draws them)")
    if args.samples < 1:
        raise GeardynError(f"--samples must be >= 1, got {args.samples}")
    options = CensusOptions(samples=args.samples, search=dataclasses.replace(
        CensusOptions().search, **given(args, max_period="max_period",
                                         max_transient="max_transient", window="window")))
    c = census(params, () if guess is None else (guess,), options)
    print(json.dumps(census_record(c, point_record)) if args.json else census_table(c))
    return 0


def point_record(params, att) -> dict:
    """The JSON object of ``geardyn point --json``."""
    fq = att.floquet
    m = att.metrics
    finite = lambda v: v if v is None or math.isfinite(v) else None  # noqa: E731
    periodic = att.kind == PERIODIC
    return {
        "period": int(att.period) if periodic else None,   # a number or null, never "CH"
        "motion": f"P{att.period}" if periodic else att.kind,
        "kind": att.kind,
        "impact": m.impact,
        "label": att.label,
        "multipliers": [[float(z.real), float(z.imag)] for z in fq.multipliers] if fq else [],
        "moduli": [float(v) for v in fq.moduli] if fq else [],
        "stable": bool(fq.stable) if fq else None,
        "critical": fq.kind if fq and not fq.stable else None,   # only on or outside the circle
        "leading_kind": fq.kind if fq else None,
        "dc1": m.dc1, "dc2": m.dc2, "dlc": finite(m.dlc), "rms": m.rms,
        "contact_fraction": m.contact_fraction, "contact_min": m.contact_min, "contact_max": m.contact_max,
        "state": [float(v) for v in att.state],
        "residual": float(att.shot.residual) if att.shot else None,
        "lyapunov": att.lyapunov,
        "status": str(att.status),
        "message": att.message,
        "params": params.as_dict(),
    }


def point_table(params, att) -> str:
    m = att.metrics
    model = models.of(params)
    xc = model.contact_name     # x5, or x for the SDOF model
    b = model.contact_clearance
    lines = [f"geardyn point   {b} = {getattr(params, b):g}   Omega = {params.omega:g}   (T = {params.period:.6f})", ""]
    what = f"period {att.period}" if att.kind == PERIODIC else att.kind
    lines.append(f"  attractor       {what}   ({att.message})")
    lines.append(f"  impact          {m.impact} ({IMPACT_WORDS[m.impact]})   I/P {att.label}")
    if att.floquet is not None:
        fq = att.floquet
        lines.append("  Floquet multipliers                       modulus")
        for z, r in zip(fq.multipliers, fq.moduli):
            lines.append(f"    {z.real:+.6f} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.6f}i"
                         f"              {r:.6f}")
        if fq.stable:
            lines.append(f"  stability       stable; multiplier nearest the unit circle: {fq.kind}-type, "
                         f"|mu| = {fq.max_modulus:.6f}")
        else:
            lines.append(f"  stability       unstable; critical: {fq.kind} (|mu| = {fq.max_modulus:.6f})")
    elif att.lyapunov is not None:
        lines.append(f"  Lyapunov        {att.lyapunov:.4g} +- {att.lyapunov_stderr:.1g} (largest, per unit tau)")
    lines += [
        f"  DC1             {m.dc1:.6f}   (teeth apart; contact duty 1 - DC1 = {m.contact_fraction:.6f})",
        f"  DC2             {m.dc2:.6f}   (back-side contact)",
        f"  DLC             {m.dlc:.6f}",
        f"  RMS({xc}){' ' * (11 - len(xc))}{m.rms:.6f}   ({xc} in [{m.contact_min:.6f}, {m.contact_max:.6f}])",
        "  section point   " + "  ".join(f"{v:+.8f}" for v in att.state),
    ]
    return "\n".join(lines)

