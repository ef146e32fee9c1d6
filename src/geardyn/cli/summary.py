"""``geardyn summary``: the impact ranges and worst DLC of a map store, in words."""

from __future__ import annotations


def add_parser(sub) -> None:
    cmd = sub.add_parser("summary")
    cmd.add_argument("store", help="Zarr store written by geardyn map")
    cmd.set_defaults(run=_cmd_summary)


def _cmd_summary(args) -> int:
    from geardyn.store.mapstore import load_map
    from geardyn.physical.summary import summary_text

    print(summary_text(load_map(args.store), args.store))
    return 0
