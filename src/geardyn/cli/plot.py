"""``geardyn plot``: the figures of a map store again, from the store."""

from __future__ import annotations

from geardyn.cli.common import add_figure_options
from geardyn.cli.curves import load_curves_file
from geardyn.cli.map import map_figure_names, map_figures
from geardyn.store.outputs import figure_dir


def add_parser(sub) -> None:
    pl = sub.add_parser("plot", help="figures of a map store")
    pl.add_argument("store", help="Zarr store written by geardyn map")
    add_figure_options(pl)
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
    figure_dir("--figures", args.figures, map_figure_names(ds.attrs.get("sweep", "up"), args.format,
                                                            "n_attractors" in ds, "mesh_force_max" in ds,
                                                            (args.mesh,) if args.mesh else meshes(ds)))
    map_figures(ds, args, curves)
    return 0

