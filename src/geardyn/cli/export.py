"""``geardyn export``: a map store to NetCDF."""

from __future__ import annotations


def add_parser(sub) -> None:
    ex = sub.add_parser("export")
    ex.add_argument("store", help="Zarr store written by geardyn map")
    ex.add_argument("out", help="NetCDF file (.nc)")
    ex.add_argument("--overwrite", action="store_true", help="replace an existing file")
    ex.set_defaults(run=_cmd_export)


def _cmd_export(args) -> int:
    from geardyn.store.mapstore import export_map

    print(f"written {export_map(args.store, args.out, overwrite=args.overwrite)}")
    return 0

