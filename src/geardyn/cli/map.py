"""``geardyn map``: the main job, a map over two parameters into a Zarr store, and its figures."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from geardyn.analyses.sweep import MapOptions
from geardyn.cli import mapaxes
from geardyn.cli.common import (add_attractor_options, add_figure_options, add_param_options, given,
                                params_from_args, parse_range)
from geardyn.cli.curves import load_curves_file
from geardyn.errors import GeardynError
from geardyn.store.outputs import figure_dir


def add_parser(sub) -> None:
    mp_ = sub.add_parser("map")
    add_map_options(mp_)
    mp_.add_argument("--census", type=int, metavar="K",
                     help="also find every attractor: follow each along the line, K Sobol states per point (0: off)")
    mp_.add_argument("--max-attractors", type=int, metavar="N",
                     help="with --census: attractors kept per point (8)")
    add_figure_options(mp_, stored="with --resume")
    mapaxes.add_map_options(mp_)
    mp_.set_defaults(run=_cmd_map)



#: Defaults of the map's settings. They are applied after parsing, so that with
#: --resume only the options the user typed are compared with the store.
MAP_DEFAULTS = {"omega": "1:2:201", "b": "0:0.5:101", "method": "cpnf", "sweep": "up",
                 **{k: getattr(MapOptions(), k) for k in ("max_period", "max_transient", "window")}}


def add_map_options(cmd):
    add_param_options(cmd)
    for action in cmd._actions:   # the grid axes take START:STOP:COUNT here
        if action.dest in ("omega", "b"):
            words = action.help.rsplit(" (", 1)[0]
            action.help = f"{words}: grid START:STOP:COUNT ({MAP_DEFAULTS[action.dest]})"
    cmd.add_argument("--method", choices=("cpnf", "brute"),
                     help="cpnf: continuation + Newton + Floquet (default); brute: plain simulation")
    cmd.add_argument("--sweep", choices=("up", "down", "both"),
                     help="direction of Omega along each line (up; both: two results, for hysteresis)")
    cmd.add_argument("--out", metavar="PATH", default="results/map.zarr", help="Zarr store (results/map.zarr)")
    cmd.add_argument("--resume", action="store_true",
                     help="finish the missing lines of the store --out with its settings, figure folder "
                          "and format (a store that does not exist is refused)")
    cmd.add_argument("--resume-or-start", action="store_true",
                     help="--resume when the store --out exists, else start it (what make demo does)")
    cmd.add_argument("--overwrite", action="store_true", help="replace an existing map store (only a map store)")
    cmd.add_argument("--workers", type=int, metavar="N", help="local processes (default: all cores)")
    cmd.add_argument("--scheduler", metavar="ADDRESS", help="run the lines on this Dask distributed scheduler")
    cmd.add_argument("--max-period", type=int, metavar="N", help=f"largest period ({MAP_DEFAULTS['max_period']})")
    add_attractor_options(cmd, MapOptions())
    cmd.add_argument("--no-plot", action="store_true", help="do not write the figures")


def _cmd_map(args) -> int:
    from geardyn.batch.maps import compute_map

    store_mode(args)
    mapaxes.prepare_map(args)      # --x/--y (physical ones too) into the options of the two axes
    settings = map_settings(args)
    settings["figures"] = figure_settings(args, settings.get("figures"))
    pair = getattr(args, "gear_pair", None)     # --gear's, or the one a resumed store records
    if pair is not None:           # recorded as the store is begun: --resume alone keeps its units
        settings["figures"].update(mapaxes.pair_record(pair, args.gear_file))
    curves = load_curves_file(args.curves)   # a bad file is refused before the map is computed
    if args.figures:
        figure_dir("--figures", args.figures, map_figure_names(settings["sweep"], args.format,
                                                                settings["options"].census > 0,
                                                                pair is not None))
    # a map that is only stored needs no Dataset: no xarray (nor pandas, pint, Dask) is imported
    dataset = bool(args.figures) or getattr(args, "gear_pair", None) is not None or args.out is None
    ds = compute_map(**settings, store=args.out, resume=args.resume, overwrite=args.overwrite,
                     workers=args.workers, scheduler=args.scheduler, load=dataset)
    if ds is None:
        print(stored_summary(args.out))
    else:
        ds = mapaxes.annotate_map(ds, args, args.out)
        print(map_summary(ds, args.out))
    if args.figures:
        map_figures(ds, args, curves)
    elif not args.no_plot:
        print(f"no figures: {args.out} was started with --no-plot (give --figures DIR to draw them)")
    return 0


def store_mode(args) -> None:
    """--resume, --resume-or-start and --overwrite exclude each other; --resume-or-start becomes
    --resume when the store exists; --resume on a missing store is refused (no map starts on a typo)."""
    modes = [o for o, on in (("--resume", args.resume), ("--resume-or-start", args.resume_or_start),
                             ("--overwrite", args.overwrite)) if on]
    if len(modes) > 1:
        raise GeardynError(f"{' and '.join(modes)} exclude each other")
    if args.resume_or_start:
        args.resume = Path(args.out).exists()
    elif args.resume and not Path(args.out).exists():
        raise GeardynError(f"no map store at {args.out!r}; leave out --resume to start one")


def figure_settings(args, stored: dict | None) -> dict:
    """Where and how the map is drawn: the options typed, else a resumed store's own folder and
    format, else figures/ and png. Sets ``args.figures`` (None: no figures) and ``args.format``;
    returns what the store records ({"dir": absolute path or "", "format"})."""
    if getattr(args, "no_plot", False):
        typed = [f"{o} {v}" for o, v in (("--figures", args.figures), ("--format", args.format)) if v is not None]
        if typed:       # the parser's defaults are None here: these were typed
            raise GeardynError(f"--no-plot and {' and '.join(typed)} contradict each other: --no-plot draws "
                               "no figure; leave out one")
        args.figures = None
    elif args.figures is None:
        args.figures = (stored["dir"] or None) if stored else "figures"
    if args.format is None:
        args.format = stored["format"] if stored else "png"
    return {"dir": str(Path(args.figures).absolute()) if args.figures else "", "format": args.format}


def map_settings(args) -> dict:
    """compute_map's settings: the options typed, over the store's settings with --resume
    (a store is finished as it was begun), over the defaults."""
    from geardyn.analyses.mapline import Axis
    from geardyn.store.mapstore import is_map_store, read_settings

    stored = read_settings(args.out) if args.resume and is_map_store(args.out) else None
    args.speed_in_store = stored is not None       # a resumed map's Omega is the store's
    if stored and not getattr(args, "x", None) and not getattr(args, "y", None) and args.speed_rpm is None \
            and getattr(args, "backlash", None) is None:
        args.map_axes = (stored["omega"].name, stored["b"].name)   # a store is finished on its own axes
    ranges: dict = {}
    params = params_from_args(args, ranges, base=stored["params"] if stored else None)
    axes = mapaxes.typed_axes(args, ranges)    # {"omega": x Axis, "b": y Axis} of the axes typed
    typed = {**given(args, method="method", sweep="sweep"), **axes}
    options = given(args, max_period="max_period", max_transient="max_transient", window="window",
                     census="census", max_attractors="max_attractors")
    if stored:
        return {**stored, **typed, "params": params,
                "options": dataclasses.replace(stored["options"], **options)}
    from geardyn import models
    names = models.get(args.model).default_axes      # Omega and the contact clearance
    if getattr(args, "gear_pair", None) is not None:
        _refuse_default_axes(args, axes, names)
    defaults = {"method": MAP_DEFAULTS["method"], "sweep": MAP_DEFAULTS["sweep"],
                **{key: Axis(name, *parse_range(name, MAP_DEFAULTS[key], count=True))
                   for key, name in zip(("omega", "b"), names)}}
    return {**defaults, **typed, "params": params, "options": MapOptions(**options)}


def _refuse_default_axes(args, axes: dict, names) -> None:
    """A --gear map takes no dimensionless default grid: Omega 1..2 and b 0..0.5 are no speeds or
    backlashes of this pair (b 0..0.5 is 0..0.5 L, whatever the file's backlash)."""
    pair = args.gear_pair
    if "omega" not in axes and names[0] == "omega":
        raise GeardynError(f"map --gear {args.gear}: give the speed grid, --speed-rpm START:STOP:COUNT (e.g. "
                           "--speed-rpm 2400:6000:145), or another x axis with --x NAME=START:STOP:COUNT; "
                           "a --gear map takes no dimensionless default grid")
    if "b" not in axes and names[1] == "b":
        um = pair.mesh.backlash * 1e6
        raise GeardynError(f"map --gear {args.gear}: give the half backlash grid with a unit, --backlash "
                           f"START:STOP:COUNT (e.g. --backlash 0:{2 * um:.4g}um:21, up to twice the file's "
                           f"{um:.4g} um), or one value (--backlash {um:.4g}um: the file's, a one-line map), or "
                           "another y axis with --y NAME=START:STOP:COUNT; a --gear map takes no "
                           "dimensionless default grid")


def map_figure_names(sweep: str, fmt: str, census: bool = False, gear: bool = False,
                     meshes: tuple[str, ...] = ()) -> list[str]:
    """The figures a map writes; a train's (``meshes``: the meshes drawn) ip_NAME, dc1_NAME, ... per mesh."""
    suffixes = ("_up", "_down") if sweep == "both" else ("",)
    census_names = ("n_attractors", "worst_impact", "worst_dlc") if census else ()
    if meshes:     # a census map: each mesh's worst cases, the train's number of attractors once
        return [f"{v}_{m}{s}.{fmt}" for m in meshes for s in suffixes
                for v in ("ip", "dc1", "dc2", "dlc") + census_names[1:]] + \
            [f"{v}{s}.{fmt}" for s in suffixes for v in census_names[:1]]
    names = ("ip", "dc1", "dc2", "dlc", "rms") + census_names + (("mesh_force_max", "dte_pp") if gear else ())
    return [f"{v}{s}.{fmt}" for s in suffixes for v in names]


def map_figures(ds, args, curves=None) -> None:
    from geardyn.plots.maps import map_figures

    mesh = getattr(args, "mesh", None)
    paths = map_figures(ds, args.figures, args.format, curves=curves, mesh=(mesh,) if mesh else ())
    print(f"figures written to {args.figures}/: " + ", ".join(p.name for p in paths))


def share(count: int, total: int) -> str:
    share = 100 * count / total
    return "<0.1%" if 0 < share < 0.1 else f"{share:.1f}%"


def map_summary(ds, store) -> str:
    """The summary lines of a map Dataset."""
    return _summary(ds["label"].values, ds["motion"].values, ds.attrs, store)


def stored_summary(store) -> str:
    """The same lines read from the store by Zarr alone (no xarray)."""
    from geardyn.store.mapstore import open_group

    group = open_group(Path(store))
    return _summary(np.asarray(group["label"][...]).astype(str), np.asarray(group["motion"][...]).astype(str),
                    dict(group.attrs), store)


def _summary(labels, motion, attrs, store) -> str:
    ny, nx = labels.shape[-2:]        # (sweep, y, x)
    labels, counts = np.unique(labels, return_counts=True)
    total = int(motion.size)
    parts = ", ".join(f"{lab} {c} ({share(c, total)})" for lab, c in
                      sorted(zip(labels, counts), key=lambda t: (-t[1], t[0])))
    unresolved = int((motion == "unresolved").sum())
    return (f"geardyn map   {nx} x {ny} points, method {attrs['method']}, "
            f"sweep {attrs['sweep']}, stored in {store}\n  I/P (points, share): {parts}\n"
            f"  unresolved points: {unresolved} ({share(unresolved, total)})")

