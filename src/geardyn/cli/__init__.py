"""The ``geardyn`` command line, one module per command.

=================== ============================================================
``main``            `main` and `build_parser`: every subcommand, errors as one line
``commands``        the table of commands: each one's module and help line
``common``          the parser class, model-parameter options, ranges, states
``point``           ``geardyn point`` (and ``--all``: ``census_report``)
``diagram``         ``geardyn diagram``
``map``             ``geardyn map`` (axes from the command line: ``mapaxes``)
``basins``          ``geardyn basins``
``plot``            ``geardyn plot``
``curves``          ``geardyn curves``
``export``          ``geardyn export``
``convert``         ``geardyn convert``
``summary``         ``geardyn summary``
``models``          ``geardyn models``: the models, their states and parameters
``physical``        ``--gear`` and ``--speed-rpm``: the pair file behind any command
``kv``              ``geardyn kv``
``runup``           ``geardyn runup``
``margin``          ``geardyn margin``
``report``          ``geardyn report``
``verdict_options`` --gear and --backlash of the four verdict commands
``train``           ``--train FILE`` on point, diagram, map, convert; ``geardyn campbell``
=================== ============================================================

The explorer's command (``geardyn explore``) lives with it in `geardyn.explore`.
"""

try:
    from geardyn.cli.main import build_parser, main
except KeyboardInterrupt:   # Ctrl-C while the command starts: its one line, no traceback
    import sys

    print("geardyn: interrupted", file=sys.stderr)
    sys.exit(130)

__all__ = ["build_parser", "main", "map_summary"]


def __getattr__(name):
    if name == "map_summary":   # the map command's module, imported only when asked for
        from geardyn.cli.map import map_summary
        return map_summary
    raise AttributeError(f"module 'geardyn.cli' has no attribute {name!r}")
