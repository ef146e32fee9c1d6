"""``geardyn explore``: a map store as an interactive page in the browser.

================ ============================================================
``store``        which variables and axes a store has, colour codes, curves
``orbit``        the orbit at a pixel from its stored state; the line diagram
``figures``      the orbit panel: four Bokeh figures updated in place
``page``         the Panel page (HoloViews/Bokeh plots, background threads)
================ ============================================================

This module itself imports neither Panel nor the numerics, so the ``geardyn``
command starts fast; `serve` loads them.
"""

from __future__ import annotations

import socket
import sys
from pathlib import Path

from geardyn.errors import GeardynError

LOOPBACK = "127.0.0.1"


def add_parser(sub):
    """The ``explore`` subcommand (called by `geardyn.cli.build_parser`)."""
    ex = sub.add_parser("explore")
    ex.add_argument("store", nargs="+", help="Zarr store written by geardyn map; two or more are shown "
                                             "side by side, linked (same axes, a click computes the "
                                             "orbit in each)")
    ex.add_argument("--curves", metavar="FILE", help="bifurcation curves to draw on the map (.nc)")
    ex.add_argument("--port", type=int, default=5006, metavar="N", help="port of the page (5006)")
    ex.add_argument("--address", default=LOOPBACK, metavar="HOST",
                    help=f"address to listen on ({LOOPBACK}: this machine only)")
    ex.add_argument("--no-browser", action="store_true", help="do not open a browser")
    ex.set_defaults(run=lambda args: serve(args.store, curves=args.curves, port=args.port,
                                           address=args.address, show=not args.no_browser))


def _check_port(address: str, port: int):
    if not 0 < port < 65536:
        raise GeardynError(f"--port must be in 1..65535, got {port}")
    with socket.socket(socket.AF_INET6 if ":" in address else socket.AF_INET) as s:
        try:
            s.bind((address, port))
        except OSError as exc:
            raise GeardynError(f"--port: cannot listen on {address}:{port} ({exc.strerror})") from None


def serve(store, *, curves=None, port: int = 5006, address: str = LOOPBACK, show: bool = True,
          mesh: str | None = None) -> int:
    """Serve the page of ``store`` (a path, or a list of paths shown side by side) until
    interrupted (Ctrl-C); ``mesh``: a train's store through that mesh (`geardyn.store.trains.mesh_view`;
    by default its stage 1)."""
    from geardyn.explore.store import grid, load_curves, side_by_side
    from geardyn.store.mapstore import load_map

    paths = [store] if isinstance(store, (str, Path)) else list(store)
    datasets = [load_map(p) for p in paths]
    if mesh is not None:
        from geardyn.store.trains import mesh_view
        datasets = [mesh_view(ds, mesh) for ds in datasets]
    for ds in datasets:
        grid(ds)
    for path, other in zip(paths[1:], datasets[1:]):
        side_by_side(datasets[0], other, (str(paths[0]), str(path)))
    ds = datasets[0]
    cv = load_curves(curves, ds) if curves else None
    _check_port(address, port)
    loopback = address in (LOOPBACK, "localhost", "::1")
    if not loopback:
        print(f"geardyn: warning: --address {address}: the page (which runs computations on this "
              "machine) is reachable from other machines", file=sys.stderr)

    from geardyn.analyses.attractor import static_equilibrium
    from geardyn.numerics.integrate import flow
    from geardyn.explore.orbit import store_params
    p = store_params(ds)     # load the store model's compiled kernels now, not at the first click
    flow(p, static_equilibrium(p), 1, monodromy=True, stats=True, t_eval=[0.0])

    from bokeh.settings import settings
    settings.resources = "server"     # every script from this server: no CDN, works offline
    import panel as pn

    from geardyn.explore.page import Explorer

    names = [Path(p).name for p in paths]
    if len(set(names)) < len(names):      # the same file name in two folders: say which
        names = [str(p) for p in paths]
    name = names[0]
    others = list(zip(datasets[1:], names[1:]))
    host = f"[{address}]" if ":" in address else address
    origins = [f"{LOOPBACK}:{port}", f"localhost:{port}", f"{host}:{port}"] if loopback else ["*"]
    shown = " and ".join(names)
    print(f"geardyn explore: {shown} at http://{host}:{port}/ (Ctrl-C stops)", flush=True)
    pn.serve({"/": lambda: Explorer(ds, name, cv, others).view()}, port=port, address=address, show=show,
             websocket_origin=origins, title=f"geardyn explore: {shown}", verbose=False)
    return 0
