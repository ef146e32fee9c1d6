"""``geardyn summary``: the impact ranges and worst DLC of a map store, in words."""

from __future__ import annotations


def add_parser(sub) -> None:
    cmd = sub.add_parser("summary")
    cmd.add_argument("store", help="Zarr store written by geardyn map")
    cmd.set_defaults(run=_cmd_summary)


def _cmd_summary(args) -> int:
    from geardyn.store.mapstore import load_map
    from geardyn.physical.summary import summary_text

    ds = load_map(args.store)
    meshes = None
    if "mesh" in ds.dims:       # a train: each mesh's ranges, not stage 1's alone
        from geardyn.store.trains import mesh_view
        meshes = {str(m): mesh_view(ds, str(m)) for m in ds["mesh"].values}
    print(summary_text(ds, args.store, meshes))
    return 0
