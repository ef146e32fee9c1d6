"""Physical units on the command line: ``--gear FILE`` and ``--speed-rpm`` for every command.

The glue between `geardyn.cli` and `geardyn.physical.gearpair`: options, the base
parameters of a gear-pair file, and the ``physical`` part of the results
(DTE in metres, mesh force in newtons, speed in rpm, mesh frequency in Hz).
The gear-pair modules and pint are imported only when ``--gear`` is used.
"""

from __future__ import annotations

import math

from geardyn.errors import GeardynError


def add_gear_options(cmd, speed_range: bool = False, range_is: str = "the diagram's parameter",
                     backlash: bool = False) -> None:
    """--gear FILE and --speed-rpm (a value, or START:STOP with ``speed_range``); with ``backlash``
    also --backlash, one half backlash with its unit (``geardyn point``)."""
    group = cmd.add_argument_group("physical units (docs/physical.md)")
    group.add_argument("--gear", metavar="FILE", help="gear-pair TOML file in physical units "
                       "(instead of --params; dimensionless options still override it)")
    group.add_argument("--speed-rpm", metavar="N" + (" or START:STOP" if speed_range else ""),
                       help="pinion speed in rpm (needs --gear or --train; sets Omega)"
                       + (f"; START:STOP makes it {range_is}" if speed_range else ""))
    if backlash:
        group.add_argument("--backlash", dest="backlash_length", metavar="LENGTH",
                           help="half backlash along the line of action b_h with its unit, e.g. 8.75um "
                                "(needs --gear; sets b = b_h / L; a plain number is refused)")


def gear_base(args, need_speed: bool = True):
    """The base `GearParams` of ``--gear`` (None without it); --speed-rpm becomes Omega.

    A speed range START:STOP turns into the range of --omega. The pair is
    kept on ``args.gear_pair`` for the physical results. With ``need_speed``
    a pair without a speed (no --speed-rpm, no [load] speed, no --omega, and
    for a resumed map none in its store) is refused: the model's default
    Omega is no speed of this pair.
    """
    gear, speed = getattr(args, "gear", None), getattr(args, "speed_rpm", None)
    length = getattr(args, "backlash_length", None)      # geardyn point --backlash 8.75um
    map_ = hasattr(args, "map_axes")
    need_speed = need_speed and not getattr(args, "speed_in_store", False)
    if gear is None:
        if speed is not None:
            raise GeardynError("--speed-rpm needs --gear FILE (the pair's teeth and natural frequency)")
        if length is not None:
            raise GeardynError(f"--backlash {length}: needs --gear FILE (the pair's length scale turns it "
                               "into b; without a pair give the dimensionless --b)")
        return None
    if getattr(args, "params", None):
        raise GeardynError("--gear and --params exclude each other (give the pair in one file)")
    if speed is not None and getattr(args, "omega", None) is not None:
        raise GeardynError("--speed-rpm and --omega exclude each other (both set the speed)")
    if length is not None and getattr(args, "b", None) is not None:
        raise GeardynError("--backlash and --b exclude each other (both set the backlash)")
    params = _gear_params(args, gear, speed, map_, need_speed)
    return params if length is None else params.replace(b=_backlash(length, args.gear_pair))


def _backlash(text: str, pair) -> float:
    """--backlash LENGTH as the dimensionless b of ``pair``: the rules of map's --backlash axis (a
    unit, the plausible range of a half backlash, b below 100 L), one value."""
    from geardyn.cli.mapaxes import physical_value

    if ":" in text:
        raise GeardynError(f"--backlash: one half backlash for a point (e.g. 8.75um), got {text!r} "
                           "(geardyn map takes START:STOPunit:COUNT)")
    return physical_value("--backlash", "backlash", text, pair)


def _gear_params(args, gear, speed, map_: bool, need_speed: bool):
    """The parameters of --gear at --speed-rpm (a value or a range), before --backlash."""
    from geardyn.physical.gearfile import read_pair

    pair = getattr(args, "gear_pair", None) or read_pair(gear)   # the map has read it already
    args.gear_pair = pair
    if speed is None:
        if need_speed and pair.speed is None and getattr(args, "omega", None) is None:
            raise GeardynError(f"--gear {gear}: no speed; give --speed-rpm {'START:STOP:COUNT' if map_ else 'N'} "
                               "or speed in the file's [load] table (e.g. speed = \"3000 rpm\"); geardyn "
                               "takes no default speed for a real pair")
        return pair.params()
    if ":" in speed:
        lo, hi = _speed_range(speed)
        _plausible(lo), _plausible(hi)
        params = pair.params(lo)      # both ends checked for absurd values
        args.omega = f"{params.omega!r}:{pair.params(hi).omega!r}"
        return params
    return pair.params(_plausible(_number("--speed-rpm", speed)))


def _plausible(rpm: float) -> float:
    """--speed-rpm through the plausibility range of a speed (`geardyn.physical.plausible`)."""
    from geardyn.physical.plausible import RPM, check

    if rpm > 0:          # zero and negative speeds keep their own message (GearPair.params)
        check("--speed-rpm", rpm * RPM, "speed")
    return rpm


def _speed_range(text: str) -> tuple[float, float]:
    parts = text.split(":")
    if len(parts) != 2:
        raise GeardynError(f"--speed-rpm: expected START:STOP, got {text!r}")
    lo, hi = (_number("--speed-rpm", v) for v in parts)
    if not lo < hi:
        raise GeardynError(f"--speed-rpm: need START < STOP, got {text!r}")
    return lo, hi


def _number(name: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise GeardynError(f"{name}: expected a number, got {text!r}") from None


def point_physical(args, params, att) -> dict | None:
    """The ``physical`` key of ``geardyn point`` with --gear (None without it)."""
    pair = getattr(args, "gear_pair", None)
    if pair is None:
        return None
    rec = physical_record(pair.scales(), params, att.metrics)
    if pair.geometry is not None:      # v = omega_1 d_1 / 2 at the reference circle
        rec["pitch_line_velocity_m_per_s"] = (pair.geometry.reference_diameter(1) / 2
                                              * rec["speed_rpm"] * 2 * math.pi / 60)
    return rec


def physical_record(scales, params, metrics) -> dict:
    """The ``physical`` key of ``geardyn point --json``: the attractor in SI units.

    DTE = L x5; the mesh force is the elastic force k_m k(t) f(y3, b_h) (the
    one the DLC measures), its maximum = DLC fm k_m L; the static mesh force
    is F_m = fm k_m L.
    """
    from geardyn.physical.results import dte_quantities

    static = params.fm * scales.force
    L = scales.length
    peak = metrics.dlc * static if math.isfinite(metrics.dlc) else None
    # the DTE quantities by the map store's names and definitions (dte_rms about the mean)
    dte = dte_quantities(metrics.rms, metrics.mean, metrics.contact_min, metrics.contact_max, L,
                         params.b * L)
    return {"speed_rpm": scales.speed_rpm(params.omega),
            "mesh_frequency_hz": scales.mesh_frequency_hz(params.omega),
            **{f"{name}_m": float(v) for name, v in dte.items()},
            "half_backlash_m": params.b * L, "static_deflection_m": params.fm * L,
            "max_mesh_force_n": peak, "static_mesh_force_n": static,
            "kv": peak / static if peak is not None and static != 0 else None, "scales": scales.as_dict()}


def physical_table(rec: dict) -> str:
    """The ``geardyn point --gear`` table in SI units: speed, forces in kN, DTE in µm."""
    um, kn = 1e6, 1e-3
    peak = "n/a" if rec["max_mesh_force_n"] is None else f"{rec['max_mesh_force_n'] * kn:.4f} kN"
    kv = "n/a" if rec["kv"] is None else f"{rec['kv']:.4f}"
    v = rec.get("pitch_line_velocity_m_per_s")
    speed = f"{rec['speed_rpm']:.6g} rpm   (mesh frequency {rec['mesh_frequency_hz']:.6g} Hz"
    speed += f", pitch-line velocity {v:.4g} m/s)" if v is not None else ")"
    # the mean less the half backlash is a mesh deflection only where the drive flanks never part
    mean_note = (f"the half backlash {rec['half_backlash_m'] * um:.4g} µm included: mean mesh deflection "
                 f"{rec['mesh_deflection_mean_m'] * um:.4g} µm" if rec["dte_min_m"] >= rec["half_backlash_m"]
                 else f"the half backlash {rec['half_backlash_m'] * um:.4g} µm included")
    return "\n".join([
        "", "  in SI units",
        f"  speed                 {speed}",
        f"  static mesh force     {rec['static_mesh_force_n'] * kn:.4f} kN   (static deflection "
        f"{rec['static_deflection_m'] * um:.4g} µm, half backlash {rec['half_backlash_m'] * um:.4g} µm)",
        f"  peak mesh force       {peak}   (K_v = peak / static = {kv})",
        f"  DTE                   mean {rec['dte_mean_m'] * um:.4g} µm ({mean_note}), in "
        f"[{rec['dte_min_m'] * um:.4g}, {rec['dte_max_m'] * um:.4g}] µm",
        f"  DTE about its mean    peak to peak {rec['dte_pp_m'] * um:.4g} µm, "
        f"RMS {rec['dte_rms_m'] * um:.4g} µm"])


def diagram_physical(args, d) -> dict | None:
    """The ``physical`` key of ``geardyn diagram --json`` with --gear: the Omega values in rpm."""
    pair = getattr(args, "gear_pair", None)
    if pair is None:
        return None
    s = pair.scales()
    out = {"scales": s.as_dict(), "pair": pair.as_dict()}
    if d.parameter == "omega":
        out["speed_rpm"] = {
            "range": [s.speed_rpm(d.lo), s.speed_rpm(d.hi)],
            "branches": [[s.speed_rpm(w) for w in b.column("values")] for b in d.branches],
            "bifurcations": [s.speed_rpm(b.value) for b in d.bifurcations]}
    return out


def diagram_units(args, d):
    """The `geardyn.plots.diagram.DiagramUnits` of ``diagram --gear`` (None without --gear).

    Along Omega the axis is the pinion speed in rpm, along b the half
    backlash in µm (another parameter keeps its own values); section points
    in µm of DTE; the DLC panel in kN (DLC times the static mesh force).
    """
    pair = getattr(args, "gear_pair", None)
    if pair is None:
        return None
    from geardyn.plots.diagram import DiagramUnits
    s = pair.scales()
    um = s.length * 1e6
    parameter, label = {"omega": (s.omega_n / s.mesh_frequency_per_rpm, "pinion speed (rpm)"),
                        "b": (um, "half backlash (µm)")}.get(d.parameter, (1.0, d.parameter))
    fixed = (f"half backlash {d.params.b * um:.4g} µm" if d.parameter != "b"
             else f"pinion speed {s.speed_rpm(d.params.omega):.5g} rpm")
    return DiagramUnits(parameter=parameter, parameter_label=label, contact=um,
                        force=d.params.fm * s.force / 1e3, fixed=fixed,
                        sweep_word={"omega": "speed", "b": "backlash"}.get(d.parameter, d.parameter))


def diagram_physical_table(args, d) -> str:
    """The bifurcations of ``geardyn diagram`` in rpm ("" without --gear or along another parameter)."""
    rec = diagram_physical(args, d)
    if rec is None or "speed_rpm" not in rec:
        return ""
    lo, hi = rec["speed_rpm"]["range"]
    lines = ["", "", f"  in physical units: pinion speed {lo:.6g} .. {hi:.6g} rpm"]
    for bif, rpm in sorted(zip(d.bifurcations, rec["speed_rpm"]["bifurcations"]), key=lambda t: t[1]):
        lines.append(f"    {bif.type:8s} at {rpm:10.2f} rpm   P{bif.period:<3d} {bif.detail}")
    return "\n".join(lines)
