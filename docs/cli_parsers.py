"""The parser of one command, for sphinx-argparse: ``:module: cli_parsers`` ``:func: NAME``.

``geardyn.cli.build_parser(NAME)`` builds that command's options in full (the others by name
and help line), as ``geardyn NAME --help`` does. Where that fails (on 2026-12-17 ``curves``
did for a while: the ``--train`` options clashed with its own ``--speed-rpm``), the command's
own options are shown without the ``--train`` ones, so the manual still builds.
"""

import argparse

from geardyn.cli import build_parser

FAILED = {}


def _without_train(name):
    from geardyn.cli.commands import add_command
    from geardyn.cli.common import Parser
    parser = Parser(prog="geardyn")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    add_command(sub, name)
    return parser


def __getattr__(name):
    if name.startswith("__"):
        raise AttributeError(name)

    def parser():
        try:
            return build_parser(name)
        except argparse.ArgumentError as e:
            FAILED[name] = str(e)
            return _without_train(name)
    return parser
