"""``geardyn plot``: the figures of a map store again, from the store."""

from __future__ import annotations

from geardyn.cli.common import add_figure_options
from geardyn.cli.curves import load_curves_file
from geardyn.cli.map import map_figure_names, map_figures
from geardyn.store.outputs import figure_dir


def add_parser(sub) -> None:
    pl = sub.add_parser("plot")
    pl.add_argument("store", help="Zarr store written by geardyn map")
    add_figure_options(pl)
    pl.set_defaults(run=_cmd_plot)



def _cmd_plot(args) -> int:
    from geardyn.store.mapstore import load_map

    curves = load_curves_file(args.curves)
    ds = load_map(args.store)
    figure_dir("--figures", args.figures, map_figure_names(ds.attrs.get("sweep", "up"), args.format,
                                                            "n_attractors" in ds, "mesh_force_max" in ds))
    map_figures(ds, args, curves)
    return 0

