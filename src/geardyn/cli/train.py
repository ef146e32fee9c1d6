"""Gear trains on the command line: ``--train FILE`` for point, diagram, map and convert; ``campbell``.

`extend(sub, names)` adds ``--train FILE`` (and ``--set NAME=VALUE``) to the point,
diagram, map and convert commands (a train's own parameters: omega, fm and its
clearances b_MESH, b_BEARING) and the ``campbell`` command. With ``--train``
the command runs here; without it, as before. A pair option (``--b``,
``--k11``, ``--gear``, ``--params``, ``--model``) given with ``--train`` is
refused naming it.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from geardyn.errors import GeardynError

HARMONICS = 2
#: As for a pair (geardyn.physical.gearpair): a speed beyond this Omega is taken for a units slip.
OMEGA_MAX = 10.0


def _train_model(args):
    from geardyn.models import train as T
    from geardyn.physical.trainfile import Train
    return T.load(Train.from_toml(args.train), args.train)


#: The first compile of the trains' kernel (one for every train), measured (docs/trains.md). The
#: install step (``python -m geardyn.kernel``) compiles it, so a command compiles it only on a
#: machine where that step did not run, or after a change of geardyn's kernel or model sources.
COMPILE_SECONDS = 30


def compile_train(model, stream=None) -> float | None:
    """Compile (or load) the trains' kernel now; the first time on this machine (nothing in the
    cache) say so on ``stream`` (stderr) before and how long it took after. Returns the seconds it
    took when it compiled, else None."""
    import time

    from geardyn.models.train import compile_marker
    from geardyn.numerics.integrate import warm_up
    stream = sys.stderr if stream is None else stream
    marker = compile_marker(model)
    if marker is not None and marker.exists():
        warm_up(model)
        return None
    print(f"geardyn: compiling the trains' kernel ({model.kernel_name}: one for every train; first time "
          f"on this machine, ~{COMPILE_SECONDS} s; cached for later runs)", file=stream, flush=True)
    t0 = time.perf_counter()
    warm_up(model)
    seconds = time.perf_counter() - t0
    if marker is not None:
        marker.touch()
    print(f"geardyn: compiled in {seconds:.0f} s", file=stream, flush=True)
    return seconds


def _refuse_pair_options(args, allowed=()):
    from geardyn.cli.common import param_fields
    for name in param_fields():
        if name not in allowed and getattr(args, name, None) is not None:
            raise GeardynError(f"--{name}: not a parameter of a train (its parameters: --omega, "
                               "--speed-rpm and --set NAME=VALUE for fm and the clearances)")
    for opt in ("gear", "params"):
        if getattr(args, opt, None):
            raise GeardynError(f"--train and --{opt} exclude each other (one description at a time)")
    if getattr(args, "model", "gear6") != "gear6":
        raise GeardynError("--train and --model exclude each other (the train is its own model)")


def _number(option: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise GeardynError(f"{option}: expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise GeardynError(f"{option}: expected a finite number, got {text!r}")
    return v


def train_params(args, model, ranges: dict | None = None):
    """The train's parameters from --speed-rpm / --omega and --set; START:STOP values go to ``ranges``."""
    a = model.params_class().assembly
    values = {}
    for item in getattr(args, "set", None) or ():
        name, eq, value = item.partition("=")
        if not eq or name not in model.params_class.scalar_names or name == "omega":
            raise GeardynError(f"--set {item!r}: expected NAME=VALUE with NAME one of "
                               f"{', '.join(model.params_class.scalar_names[1:])}")
        values[name] = value
    speed, omega = getattr(args, "speed_rpm", None), getattr(args, "omega", None)
    if speed is not None and omega is not None:
        raise GeardynError("--speed-rpm and --omega exclude each other (both set the speed)")
    if speed is not None:
        if ":" in speed and ranges is not None:
            lo, hi = (_number("--speed-rpm", v) for v in speed.split(":", 1))
            values["omega"] = f"{a.omega(lo)!r}:{a.omega(hi)!r}"
        else:
            rpm = _number("--speed-rpm", speed)
            if not rpm > 0:
                raise GeardynError(f"--speed-rpm must be > 0, got {speed!r}")
            if not a.omega(rpm) < OMEGA_MAX:
                raise GeardynError(
                    f"--speed-rpm {speed}: gives Omega = {a.omega(rpm):.6g} (stage-1 mesh frequency over its "
                    f"natural frequency {a.omega_n / (2 * math.pi):.6g} Hz), outside (0, {OMEGA_MAX:g}): "
                    "check the speed, the mesh stiffness and the inertias")
            values["omega"] = repr(a.omega(rpm))
    elif omega is not None:
        values["omega"] = omega
    if speed is None and omega is None and model.params_class().assembly.train.speed is None:
        raise GeardynError("give --speed-rpm (rpm of the input body) or --omega: the train file has no "
                           "load.speed")
    given = {}
    for name, text in values.items():
        if ranges is not None and ":" in str(text):
            ranges[name] = text
        else:
            given[name] = _number(f"--{name}" if name == "omega" else f"--set {name}", str(text))
    params = model.params_class().replace(**given)
    for name, text in (ranges or {}).items():
        parts = str(text).split(":")
        if len(parts) != 2:
            raise GeardynError(f"--{name}: expected START:STOP, got {text!r}")
        lo, hi = (_number(name, v) for v in parts)
        if not lo < hi:
            raise GeardynError(f"--{name}: need START < STOP, got {text!r}")
        params.replace(**{name: lo})
        params.replace(**{name: hi})
    return params


# -- point ----------------------------------------------------------------------------
def _point(args) -> int:
    from geardyn.analyses.attractor import PERIODIC, AttractorOptions, find_attractor, periodic_attractor
    from geardyn.analyses.train import mesh_metrics, mesh_records, mesh_table
    from geardyn.cli.common import given as _given, parse_state as _parse_state, written as _written
    from geardyn.cli.point import point_record
    from geardyn.numerics.integrate import flow
    from geardyn.numerics.shooting import shoot_or_raise

    _refuse_pair_options(args, allowed=("omega",))
    from geardyn.store.outputs import figure_file
    replaces = figure_file("--plot", args.plot) if args.plot and not args.all else False
    model = _train_model(args)
    params = train_params(args, model)
    a = params.assembly
    if args.period is not None and args.period < 1:
        raise GeardynError(f"--period must be >= 1, got {args.period}")
    guess = _parse_state(args.guess, model) if args.guess else None
    if args.all:
        if args.period is not None or args.plot:
            raise GeardynError("--all finds every attractor: it takes neither --period nor --plot")
        if args.samples < 1:
            raise GeardynError(f"--samples must be >= 1, got {args.samples}")
        compile_train(model)
        return _point_census(args, params, guess)
    compile_train(model)
    options = AttractorOptions(**_given(args, max_period="max_period", max_transient="max_transient",
                                        window="window"))
    if args.period is not None:
        if guess is None:
            guess = flow(params, model.static_equilibrium(params), 100).raise_on_failure().end
        att = periodic_attractor(params, shoot_or_raise(params, guess, args.period))
    else:
        att = find_attractor(params, guess, options=options)
    periods = att.period if att.kind == PERIODIC else min(options.window, 64)
    meshes = mesh_metrics(params, att.state, int(periods))
    if args.plot:       # stage 1's mesh coordinate: time history, phase portrait, section, multipliers
        from geardyn.plots.point import point_figure
        point_figure(params, att, args.plot)
    if args.json:
        rec = point_record(params, att)
        rec.update(meshes=mesh_records(meshes), speed_rpm=a.speed_rpm(params.omega),
                   section_mesh_periods=a.section)
        print(json.dumps(rec))
        if args.plot:
            print(_written(args.plot, replaces), file=sys.stderr)
        return 0
    lines = [f"geardyn point   train {args.train}   Omega = {params.omega:g} (stage 1)   "
             f"{a.speed_rpm(params.omega):.6g} rpm at the input",
             f"  section period  {a.section} stage-1 mesh periods (T = {params.period:.6f} in the time unit "
             f"N1 / w_n = {a.section / a.omega_n:.6g} s); mesh "
             "frequencies over stage 1's: " + ", ".join(str(r) for r in a.ratios), ""]
    what = f"period {att.period}" if att.kind == PERIODIC else att.kind
    lines.append(f"  attractor       {what}   ({att.message})")
    if att.floquet is not None:
        fq = att.floquet
        lines.append(f"  Floquet         {len(fq.multipliers)} multipliers; the largest moduli: "
                     + ", ".join(f"{r:.6f}" for r in fq.moduli[:4]))
        lines.append(f"  stability       {'stable' if fq.stable else 'unstable'}; leading {fq.kind}-type, "
                     f"|mu| = {fq.max_modulus:.6f}")
    elif att.lyapunov is not None:
        lines.append(f"  Lyapunov        {att.lyapunov:.4g} +- {att.lyapunov_stderr:.1g} (largest, per unit tau)")
    lines.append(mesh_table(meshes))
    lines.append("  section point   " + "  ".join(f"{v:+.6f}" for v in att.state[:a.nq])
                 + f"   ({', '.join(a.coords[:a.nq])}; all {model.dimension} with --json)")
    print("\n".join(lines))
    if args.plot:
        print(_written(args.plot, replaces))
    return 0


def _point_census(args, params, guess) -> int:
    """point --all on a train: every attractor (census), each with its per-mesh table."""
    import dataclasses

    from geardyn.analyses.attractor import PERIODIC
    from geardyn.analyses.census import CensusOptions, census
    from geardyn.analyses.train import mesh_metrics, mesh_records, mesh_table
    from geardyn.cli.census_report import census_record
    from geardyn.cli.common import given as _given
    from geardyn.cli.point import point_record

    options = CensusOptions(samples=args.samples, search=dataclasses.replace(
        CensusOptions().search, **_given(args, max_period="max_period", max_transient="max_transient",
                                         window="window")))
    c = census(params, () if guess is None else (guess,), options)
    a = params.assembly
    per_mesh = [mesh_metrics(params, m.attractor.state, m.attractor.period)
                if m.attractor.kind == PERIODIC else None for m in c.members]
    if args.json:
        rec = census_record(c, point_record)
        for r, mm in zip(rec["attractors"], per_mesh):
            r["meshes"] = mesh_records(mm) if mm else None
        print(json.dumps(rec))
        return 0
    k = len(c.starts) - c.n_seeds
    lines = [f"geardyn point --all   train {args.train}   Omega = {params.omega:g} (stage 1)   "
             f"{a.speed_rpm(params.omega):.6g} rpm   {len(c.members)} attractor(s) from the static "
             f"equilibrium, {c.n_seeds - 1} given state(s) and {k} Sobol states", ""]
    for i, (m, mm) in enumerate(zip(c.members, per_mesh)):
        at = m.attractor
        what = f"max|mu| {at.floquet.max_modulus:.6f}" if at.floquet is not None else \
            f"Lyapunov {at.lyapunov:.4g} +- {at.lyapunov_stderr:.1g}"
        lines.append(f"  [{i}] I/P {at.label:<8s} (stage 1) basin {m.basin_fraction:.3f} +- "
                     f"{m.basin_stderr:.3f}   ({m.hits} of {k}; {what})")
        lines.append(mesh_table(mm) if mm else "      (not periodic: no per-mesh table)")
    if c.failed:
        lines.append(f"  {c.failed} start(s) failed: " + "; ".join(sorted({m for m in c.messages if m})))
    print("\n".join(lines))
    return 0


# -- diagram ----------------------------------------------------------------------------
def choose_mesh(model, mesh: str) -> int:
    """The index of mesh ``mesh`` of a train's model (its name, or its number 1..M in the file)."""
    names = model.meshes
    if mesh in names:
        return names.index(mesh)
    if mesh.isdigit() and 1 <= int(mesh) <= len(names):
        return int(mesh) - 1
    raise GeardynError(f"--mesh {mesh}: expected one of {', '.join(names)} or 1..{len(names)}")


def diagram_units(args, d):
    """The `geardyn.plots.diagram.DiagramUnits` of ``diagram --train``: SI unless the speed was given
    as --omega. Along Omega the axis is the input body's speed in rpm, along a clearance its value in
    µm (fm keeps its own values); deflections in µm, forces in kN (the sweeps' DLC times stage 1's
    static force); ``fixed`` the speed and the bearing clearances held (each mesh's backlash titles its
    panels). None (the dimensionless figure) with --omega."""
    if getattr(args, "omega", None) is not None:
        return None
    from geardyn.plots.diagram import DiagramUnits
    p = d.params
    a = p.assembly
    um = a.length * 1e6
    clear = [n for n in p.scalar_names if n.startswith("b_")]
    words = clearance_words(p)
    parameter, label = {"omega": (a.speed_rpm(1.0), f"{a.train.input} speed (rpm)"),
                        **{n: (um, f"{words[n]} (µm)") for n in clear}}.get(d.parameter, (1.0, d.parameter))
    fixed = [f"{a.train.input} {a.speed_rpm(p.omega):.5g} rpm"] if d.parameter != "omega" else []
    fixed += [f"{words[n]} {getattr(p, n) * um:.4g} µm" for n in clear[a.nm:] if n != d.parameter]
    force = p.fm * a.surface_stiffness[0] * a.length / 1e3       # stage 1's static force (kN)
    return DiagramUnits(parameter=parameter, parameter_label=label, contact=um, force=force,
                        fixed=", ".join(fixed), sweep_word="speed" if d.parameter == "omega" else d.parameter)


def _diagram(args) -> int:
    from geardyn.analyses.diagram import brute_force, continue_orbits
    from geardyn.cli.common import parse_state as _parse_state, written as _written
    from geardyn.cli.diagram import diagram_record, diagram_table
    from geardyn.numerics.continuation import ContinuationOptions
    from geardyn.plots.diagram import train_diagram_figure
    from geardyn.store.outputs import figure_file, output_file
    from geardyn.store.results import save_diagram

    _refuse_pair_options(args, allowed=("omega",))
    model = _train_model(args)
    drawn = None if args.mesh is None else [choose_mesh(model, args.mesh)]
    ranges: dict = {}
    params = train_params(args, model, ranges)
    if len(ranges) != 1:
        raise GeardynError("diagram: give exactly one parameter as a range START:STOP, e.g. --speed-rpm "
                           f"4000:8000 or --set b_NAME=0:0.5 (got {len(ranges)})")
    (name, text), = ranges.items()
    lo, hi = (float(v) for v in str(text).split(":"))
    if args.max_period < 1 or args.brute < 0:
        raise GeardynError(f"--max-period must be >= 1 and --brute >= 0, got {args.max_period}, {args.brute}")
    if args.out:
        output_file("--out", args.out, overwrite=args.overwrite, suffixes=(".nc", ".csv"))
    replaces = figure_file("--plot", args.plot)
    options = ContinuationOptions(locate_tol=args.locate_tol, ds_max=args.ds_max, ds=min(0.01, args.ds_max))
    guess = _parse_state(args.guess, model) if args.guess else None
    compile_train(model)
    from geardyn.parallel.executors import Progress, ProgressBar as tqdm
    with tqdm(desc="continuation", unit=" orbits", disable=None, leave=False) as bar:
        def progress(branch, pt):
            bar.set_postfix_str(f"P{branch.period} {name}={pt.lam:.5f}", refresh=False)
            bar.update()
        d = continue_orbits(params.replace(**{name: lo}), name, lo, hi, period=args.period, guess=guess,
                            max_period=args.max_period, options=options, progress=progress)
    if args.brute:
        # 300 section periods settle each value, as a pair's: for two_stage.toml that is 1500 stage-1
        # mesh periods and 7 of the diagram's 7.5 minutes, but 60 (300 mesh periods) left beats of
        # the two meshes unsettled, read as false period changes 7 <-> 14 at 1.227 .. 1.238
        grid = np.linspace(lo, hi, args.brute)
        for direction in (("up", "down") if args.sweep == "both" else (args.sweep,)):
            values = grid if direction == "up" else grid[::-1]
            # a bar on a terminal, else a line every few seconds: this is most of the diagram's time
            with Progress(total=len(values), unit="value", desc=f"diagram brute force {direction}") as bar:
                d.sweeps.append(brute_force(params, name, values, progress=lambda i: bar.update()))
    path = train_diagram_figure(d, args.plot, diagram_units(args, d), drawn)
    if args.out:
        save_diagram(d, args.out)
    if args.json:       # every mesh at every branch point, the branches one after the other
        rec = diagram_record(d)
        rec["meshes"] = {"names": list(model.meshes), **{k: v.tolist() for k, v in d.meshes.items()}}
        print(json.dumps(rec))
    else:
        print(diagram_table(d))
    print(_written(path, replaces) + (f"; branches saved to {args.out}" if args.out else ""),
          file=sys.stderr if args.json else sys.stdout)
    return 0


# -- map ------------------------------------------------------------------------------
def _grid(option: str, text: str):
    parts = str(text).split(":")
    if len(parts) != 3:
        raise GeardynError(f"{option}: expected START:STOP:COUNT, got {text!r}")
    lo, hi = (_number(option, v) for v in parts[:2])
    try:
        n = int(parts[2])
    except ValueError:
        raise GeardynError(f"{option}: COUNT must be a whole number, got {parts[2]!r}") from None
    if not lo < hi or n < 2:
        raise GeardynError(f"{option}: need START < STOP and COUNT >= 2, got {text!r}")
    return lo, hi, n


def _y_grid(name: str, grid: str, a):
    """``--y NAME=START:STOP:COUNT``; a clearance's (``b_NAME``) also as lengths, ``10um:30um:5``:
    the half backlash of a mesh or half clearance of a bearing, b = b_h / L (the train's scale
    length). A unit on STOP is START's too; a plain grid is the dimensionless b."""
    from geardyn.cli.mapaxes import _unit
    from geardyn.physical.units import si

    parts = grid.split(":")
    if not (name.startswith("b_") and len(parts) == 3 and _unit(parts[1])):
        return _grid("--y", grid)
    where, unit = f"--y {name}", _unit(parts[1])
    lo_m, hi_m = (si(where, v if _unit(v) else f"{v} {unit}", "length") for v in parts[:2])
    if not 0 <= lo_m < hi_m:
        raise GeardynError(f"{where}: need 0 <= START < STOP, got {grid!r}")
    _, _, n = _grid("--y", f"0:1:{parts[2]}")
    return lo_m / a.length, hi_m / a.length, n


def _stored_map(args, model):
    """The settings of the store ``--out`` that ``--resume`` finishes (`read_settings`), once it is
    known to be this train's (a store of another train, or of a changed file, is refused naming both)."""
    import json
    from pathlib import Path

    from geardyn.store.mapstore import is_map_store, read_settings
    if not is_map_store(args.out):
        return read_settings(args.out)      # refused, naming it, before anything else is asked
    stored = json.loads((Path(args.out) / ".zattrs").read_text()).get("model")
    if stored != model.name:
        raise GeardynError(f"--resume: the store {args.out} was made by model {stored!r}, the train "
                           f"{args.train} is model {model.name!r} (another train, or the file changed)")
    return read_settings(args.out)


def _map(args) -> int:
    import dataclasses

    from geardyn.analyses.mapline import Axis
    from geardyn.analyses.sweep import MapOptions
    from geardyn.batch.maps import compute_map
    from geardyn.cli.common import given as _given
    from geardyn.cli.map import figure_settings, map_figure_names, map_summary, store_mode
    from geardyn.parallel.lines import Interrupted
    from geardyn.store.outputs import figure_dir

    _refuse_pair_options(args, allowed=("omega",))
    for opt in ("backlash", "curves"):
        if getattr(args, opt, None):
            raise GeardynError(f"map --train takes no --{opt} (a train's clearances are --y b_NAME=START:"
                               "STOP:COUNT, dimensionless or as lengths, e.g. --y b_stage1=10um:30um:5)")
    store_mode(args)
    model = _train_model(args)
    base = model.params_class()
    a = base.assembly
    # --resume finishes the store with its own grid, method, sweep, options and figures; a setting
    # typed is compared with the store's (compute_map refuses one that differs)
    stored = _stored_map(args, model) if args.resume else None
    if args.x is not None:
        raise GeardynError("map --train: the x axis is the speed, --speed-rpm START:STOP:COUNT (input rpm) "
                           "or --omega START:STOP:COUNT (stage 1)")
    if args.speed_rpm is not None and args.omega is not None:
        raise GeardynError("--speed-rpm and --omega exclude each other (both set the x axis)")
    if args.speed_rpm is not None:
        lo, hi, n = _grid("--speed-rpm", args.speed_rpm)
        x = Axis("omega", a.omega(lo), a.omega(hi), n)
    elif args.omega is not None or stored is None:
        x = Axis("omega", *_grid("--omega", args.omega or "0.5:2:151"))
    else:
        x = stored["omega"]
    if args.y is None and stored is not None:
        y = stored["b"]
    else:
        name, eq, grid = (args.y or "").partition("=")
        if not eq or name not in base.scalar_names or name == "omega":
            raise GeardynError(f"map --train: give the y axis as --y NAME=START:STOP:COUNT, NAME one of "
                               f"{', '.join(base.scalar_names[1:])}")
        y = Axis(name, *_y_grid(name, grid, a))
    typed = _given(args, max_period="max_period", max_transient="max_transient", window="window",
                   census="census", max_attractors="max_attractors")
    options = dataclasses.replace(stored["options"], **typed) if stored else MapOptions(**typed)
    method = args.method or (stored["method"] if stored else "cpnf")
    sweep = args.sweep or (stored["sweep"] if stored else "up")
    figures = figure_settings(args, stored.get("figures") if stored else None)
    if args.figures:
        figure_dir("--figures", args.figures, map_figure_names(sweep, args.format, options.census > 0,
                                                                meshes=model.meshes))
    if args.scheduler:
        from geardyn.parallel.lines import connect
        with connect(args.scheduler):       # an unreachable scheduler is refused before the compile
            pass
    compile_train(model)
    # forked workers inherit the train's model (models.register); spawned and Dask workers build it
    # again from its description (TrainModel.built_from), the same model to the bit.
    # A train's store is resumed with --resume and the train file: the model is built from the file
    # again (a store of another model is refused above), and the store refuses any setting typed
    # that differs from its own (its parameters, grid, method and options are compared).
    try:
        ds = compute_map(base, x, y, method=method, sweep=sweep, options=options, store=args.out,
                         resume=bool(args.resume), overwrite=args.overwrite, workers=args.workers,
                         scheduler=args.scheduler, figures=figures)
    except Interrupted as exc:
        from pathlib import Path
        pair_hint = f"geardyn map --resume --out {Path(args.out)}"      # as compute_map says it
        raise Interrupted(str(exc).replace(pair_hint, f"geardyn map --train {args.train} --resume --out "
                                                      f"{args.out}"), exc.exit_status - 128) from None
    ds = _physical_axes(ds, base, args.out)
    print(map_summary(ds, args.out))
    if args.figures:
        from geardyn.plots.maps import map_figures
        paths = map_figures(ds, args.figures, args.format)
        print(f"figures written to {args.figures}/: " + ", ".join(p.name for p in paths))
    elif not args.no_plot:
        print(f"no figures: {args.out} was started with --no-plot (give --figures DIR to draw them)")
    return 0


def clearance_words(params) -> dict[str, str]:
    """Each clearance parameter in words: ``b_stage1`` "half backlash of stage1" (the meshes come
    first among the ``b_`` parameters), ``b_wheel2`` "half clearance of wheel2" (a bearing)."""
    clear = [n for n in params.scalar_names if n.startswith("b_")]
    return {n: ("half backlash of " if i < params.assembly.nm else "half clearance of ") + n[2:]
            for i, n in enumerate(clear)}


def _physical_axes(ds, params, store):
    """The train map with the input's speed in rpm along Omega and, for a clearance axis, the half
    backlash (or bearing clearance) in µm along it, written to ``store`` too: the figures and the
    summary draw and name these, as a pair's ``--gear`` map's (``physical_axes``)."""
    from geardyn.cli.mapaxes import _write_physical

    a = params.assembly
    y = ds["impact"].dims[1]
    words = clearance_words(params)
    coords = {"input_speed_rpm": ("omega", ds["omega"].values * a.speed_rpm(1.0),
                            {"units": "rpm", "long_name": f"{a.train.input} speed"})}
    axes = {"omega": ["input_speed_rpm", "rpm"]}
    if y in words:
        coords[f"{y}_um"] = (y, ds[y].values * a.length * 1e6, {"units": "µm", "long_name": words[y]})
        axes[y] = [f"{y}_um", "µm"]
    ds = ds.assign_coords({n: (d, v, attrs) for n, (d, v, attrs) in coords.items()})
    ds.attrs["physical_axes"] = json.dumps(axes)
    if store is not None:
        _write_physical(store, ds, list(coords), {"physical_axes": ds.attrs["physical_axes"]})
    return ds


# -- curves -----------------------------------------------------------------------------
def _curves(args) -> int:
    from geardyn.cli.curves import run_curves

    _refuse_pair_options(args, allowed=("omega",))
    model = _train_model(args)
    ranges: dict = {}
    params = train_params(args, model, ranges)
    if len(ranges) != 2 or "omega" not in ranges:
        raise GeardynError("curves --train: give the speed range (--speed-rpm START:STOP or --omega "
                           "START:STOP) and one more as --set NAME=START:STOP, e.g. b_stage1=0:0.5")
    other = next(n for n in ranges if n != "omega")
    box = [tuple(float(v) for v in str(ranges[n]).split(":")) for n in ("omega", other)]
    # one process unless told: the seeding diagrams' workers get the train's parameters pickled
    return run_curves(args, params, ("omega", other), box, workers=args.workers or 1,
                      prepare=lambda: compile_train(model), axes=_train_axes(args, params, other))


def _train_axes(args, params, other):
    """The curves figure's axes of a train: the input speed in rpm (unless typed as --omega) and a
    clearance in µm (another parameter as it is), as the train's map and diagram draw them."""
    from geardyn.plots.style import AXIS_WORDS

    a = params.assembly
    words = clearance_words(params)
    omega = (1.0, AXIS_WORDS["omega"]) if getattr(args, "omega", None) is not None else \
        (a.speed_rpm(1.0), f"{a.train.input} speed (rpm)")
    return omega, ((a.length * 1e6, f"{words[other]} (µm)") if other in words else (1.0, other))


# -- convert ----------------------------------------------------------------------------
def _convert(args) -> int:
    from geardyn.analyses.train import modes_table
    from geardyn.models import train as T

    model = _train_model(args)
    a = model.params_class().assembly
    params = train_params(args, model) if (args.speed_rpm or a.train.speed) else model.params_class()
    modes = T.natural_modes(a)
    if args.json:
        print(json.dumps({"params": params.as_dict(), "omega_n": a.omega_n, "length": a.length,
                          "speed_rpm": a.speed_rpm(params.omega), "section_mesh_periods": a.section,
                          "mesh_ratios": [str(r) for r in a.ratios], "coordinates": list(a.coords),
                          "natural_frequencies_hz": modes.frequencies.tolist(),
                          "mode_dofs": list(modes.dofs), "mode_shapes": modes.shapes.T.tolist()}))
        return 0
    rpm = a.mesh_frequency_per_rpm / (2 * math.pi)
    lines = [f"geardyn convert   train {args.train}", "",
             f"  {len(a.train.bodies)} bodies, {len(a.train.shafts)} shafts, {len(a.train.bearings)} bearings, "
             f"{a.nm} meshes: {a.nx} coordinates ({', '.join(a.coords)})",
             f"  switching surfaces  {', '.join(a.coords[:a.nq])}",
             f"  stage 1             w_n = {a.omega_n:.9g} rad/s ({a.omega_n / (2 * math.pi):.6g} Hz); "
             f"Omega = 1 at {a.speed_rpm(1.0):.6g} rpm of the input; L = {a.length:.6g} m",
             "  meshes              " + "; ".join(
                 f"{m.name}: {rpm * float(r):.6g} Hz per rpm, static force {f:.6g} N, k_m {m.stiffness:.4g} N/m"
                 for m, r, f in zip(a.train.meshes, a.ratios, a.static_forces[:a.nm])),
             f"  section period      {a.section} stage-1 mesh periods (the meshes' common period; "
             f"ratios {', '.join(str(r) for r in a.ratios)})", ""]
    lines.append(modes_table(a, modes))
    lines += ["", f"  dimensionless parameters (Omega at {a.speed_rpm(params.omega):.6g} rpm)"]
    lines += [f"    {k:12s} {v!r}" for k, v in params.as_dict().items()]
    print("\n".join(lines))
    return 0


# -- campbell ---------------------------------------------------------------------------
def _campbell(args) -> int:
    from geardyn.models import train as T
    from geardyn.plots.campbell import campbell_figure
    from geardyn.store.outputs import figure_file

    model = _train_model(args)
    a = model.params_class().assembly
    parts = (args.speed_rpm or "").split(":")
    if len(parts) != 2:
        raise GeardynError(f"--speed-rpm: expected START:STOP in rpm of the input, got {args.speed_rpm!r}")
    lo, hi = (_number("--speed-rpm", v) for v in parts)
    if not 0 < lo < hi:
        raise GeardynError(f"--speed-rpm: need 0 < START < STOP, got {args.speed_rpm!r}")
    if not 1 <= args.harmonics <= 10:
        raise GeardynError(f"--harmonics must be in 1..10, got {args.harmonics}")
    replaces = figure_file("--plot", args.plot)
    modes = T.natural_modes(a)
    hits = T.campbell(a, (lo, hi), args.harmonics)
    campbell_figure(a, modes, (lo, hi), args.harmonics, hits, args.plot)
    names = [m.name for m in a.train.meshes]
    if args.json:
        print(json.dumps({"natural_frequencies_hz": modes.frequencies.tolist(),
                          "resonances": [{"mode": k + 1, "mesh": names[m], "harmonic": j, "speed_rpm": rpm,
                                          "frequency_hz": float(modes.frequencies[k])}
                                         for k, m, j, rpm in hits]}))
    else:
        lines = [f"geardyn campbell   train {args.train}   {lo:g}..{hi:g} rpm at the input", "",
                 "  resonance speeds (a mesh harmonic meets a natural frequency)",
                 "    speed (rpm)   mode   frequency (Hz)   excitation"]
        for k, m, j, rpm in hits:
            lines.append(f"    {rpm:11.6g}   {k + 1:4d}   {modes.frequencies[k]:14.6g}   "
                         f"{j} x mesh {names[m]}")
        if not hits:
            lines.append("    none in this speed range")
        print("\n".join(lines))
    print(f"figure written to {args.plot}" + (" (replacing the earlier figure)" if replaces else ""),
          file=sys.stderr if args.json else sys.stdout)
    return 0


# -- explore ----------------------------------------------------------------------------
def _explore(args) -> int:
    """explore --train: load the train's model (registered under its name), then serve the store."""
    from geardyn.explore import serve
    from geardyn.store.mapstore import load_map

    model = _train_model(args)
    stores = args.store if isinstance(args.store, list) else [args.store]   # explore takes one or more
    if args.mesh is not None:
        from geardyn.store.trains import choose_mesh
        args.mesh = choose_mesh(load_map(stores[0]), args.mesh)          # refused here, in one line
    for store in stores:
        stored = load_map(store).attrs.get("model")
        if stored != model.name:
            raise GeardynError(f"explore --train {args.train}: the store {store} was made by model {stored!r}, "
                               f"this file's model is {model.name!r} (another train, or the file changed)")
    compile_train(model)
    return serve(stores, curves=args.curves, port=args.port, address=args.address,
                 show=not args.no_browser, mesh=args.mesh)


# -- registration -----------------------------------------------------------------------
def _wrap(parser, runner) -> None:
    original = parser.get_default("run")

    def run(args):
        if getattr(args, "mesh", None) is not None and not getattr(args, "train", None):
            raise GeardynError(f"--mesh {args.mesh}: a train's option, give --train FILE (the train of the store)")
        return runner(args) if getattr(args, "train", None) else original(args)
    parser.set_defaults(run=run)


def extend(sub, names) -> None:
    """--train FILE on the commands ``names`` (of point, diagram, convert, map, curves, explore)."""
    runners = {"point": _point, "diagram": _diagram, "convert": _convert, "map": _map, "curves": _curves}
    for name in names:
        parser = sub.choices[name]
        if name == "explore":
            parser.add_argument("--train", metavar="FILE", help="the train file of a store written by map "
                                "--train (its model is rebuilt from the file; a store of another train is refused)")
            parser.add_argument("--mesh", metavar="NAME", help="with --train: the maps of this mesh (its name, or "
                                "1..M; default: stage 1's); a click tables every mesh")
            _wrap(parser, _explore)
            continue
        group = parser.add_argument_group("gear trains (docs/trains.md)")
        group.add_argument("--train", metavar="FILE", help="gear-train TOML file (bodies, shafts, bearings, "
                           "meshes); --speed-rpm is the input body's speed, Omega that of stage 1")
        if name not in ("convert", "map"):
            group.add_argument("--set", action="append", metavar="NAME=VALUE",
                               help="with --train: fm or a clearance b_MESH / b_BEARING (dimensionless); "
                                    "NAME=START:STOP makes it the diagram's parameter")
        if name == "diagram":
            group.add_argument("--mesh", metavar="NAME", help="with --train: draw this mesh only (its name, "
                               "or 1..M); default: a block of panels per mesh")
        _wrap(parser, runners[name])


def add_parser(sub) -> None:
    """The campbell command."""
    cmd = sub.add_parser("campbell")
    cmd.add_argument("--train", metavar="FILE", required=True, help="gear-train TOML file")
    cmd.add_argument("--speed-rpm", metavar="START:STOP", required=True, help="input speed range in rpm")
    cmd.add_argument("--harmonics", type=int, default=HARMONICS, metavar="N",
                     help=f"mesh harmonics drawn and searched ({HARMONICS})")
    cmd.add_argument("--plot", metavar="FILE", default="figures/campbell.png",
                     help="the figure (.png, .pdf or .svg; figures/campbell.png)")
    cmd.add_argument("--json", action="store_true", help="print one JSON object")
    cmd.set_defaults(run=_campbell)
