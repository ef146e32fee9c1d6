"""``geardyn plot``: the figures of a map store again, from the store.

They go where and as ``geardyn map --figures DIR --format F`` drew them (the store
records both), unless ``--figures`` or ``--format`` says otherwise; a store begun
with ``--no-plot`` or older than that record draws into figures/ as PNG.
"""

from __future__ import annotations

from geardyn.cli.common import add_figure_options
from geardyn.cli.curves import load_curves_file
from geardyn.cli.map import figure_settings, map_figure_names, map_figures
from geardyn.store.outputs import figure_dir


def add_parser(sub) -> None:
    pl = sub.add_parser("plot")
    pl.add_argument("store", help="Zarr store written by geardyn map")
    add_figure_options(pl, stored="by default")
    pl.add_argument("--mesh", metavar="NAME", help="a train's store: the figures of this mesh only (its name in "
                    "the train file, or 1..M); default: every mesh's (ip_NAME.png, dc1_NAME.png, ...)")
    pl.set_defaults(run=_cmd_plot)


def _cmd_plot(args) -> int:
    from geardyn.store.mapstore import load_map
    from geardyn.store.trains import choose_mesh, meshes

    curves = load_curves_file(args.curves)
    ds = load_map(args.store)
    if args.mesh is not None:
        args.mesh = choose_mesh(ds, args.mesh)        # a name or 1..M, refused naming the meshes
    typed = args.figures is not None
    figure_settings(args, {"dir": ds.attrs.get("figures") or "figures",
                           "format": ds.attrs.get("figure_format") or "png"})
    figure_dir("--figures" if typed else f"the figure folder {args.store!r} records (map --figures)",
               args.figures, map_figure_names(ds.attrs.get("sweep", "up"), args.format,
                                              "n_attractors" in ds, "mesh_force_max" in ds,
                                              (args.mesh,) if args.mesh else meshes(ds)))
    map_figures(ds, args, curves)
    return 0
