"""The table of geardyn's commands: each one's module and help line, said once.

``geardyn --help`` lists the commands from this table without importing any of
them (it must start fast). A command's module adds its options in
``add_parser(sub)`` and names the command without a help line
(``sub.add_parser("point")``); `add_command` hands it a ``sub`` that fills the
line in from `COMMANDS`, so the module, ``geardyn --help`` and ``geardyn NAME
--help`` cannot say different things. This module imports nothing.
"""

from __future__ import annotations

import importlib

#: Every subcommand in the order ``geardyn --help`` lists them: name -> (the module whose
#: ``add_parser`` adds it, its one-line help).
COMMANDS = {
    "point": ("geardyn.cli.point", "find and describe the attractor (or a period-N orbit) at one point"),
    "diagram": ("geardyn.cli.diagram", "bifurcation diagram along one parameter (continuation + brute force)"),
    "map": ("geardyn.cli.map", "(Omega, b) map of motion, impact, DC1, DC2, DLC, RMS (the main job)"),
    "basins": ("geardyn.cli.basins", "basin portrait: a 2-D slice of initial states coloured by attractor"),
    "plot": ("geardyn.cli.plot", "figures of a map store"),
    "curves": ("geardyn.cli.curves", "two-parameter curves of PD, fold, NS and grazing bifurcations"),
    "export": ("geardyn.cli.export", "write a map store to NetCDF"),
    "convert": ("geardyn.cli.convert", "a gear-pair file in physical units -> dimensionless parameters"),
    "summary": ("geardyn.cli.summary", "the impact ranges and worst DLC of a map store, in words"),
    "models": ("geardyn.cli.models", "list the models (--model) with their states and parameters"),
    "explore": ("geardyn.explore", "the map as an interactive page: click a pixel, see its orbit"),
    "kv": ("geardyn.cli.kv", "dynamic factor K_v along a speed range, simulated (up, down, census) "
                             "beside ISO 6336-1 method B (docs/verdict.md)"),
    "runup": ("geardyn.cli.runup", "run-up or run-down through a speed range: DTE and mesh force over time "
                                   "(NetCDF), order spectrum (waterfall) beside the steady sweeps"),
    "margin": ("geardyn.cli.margin", "nearest boundary (separation, back-flank contact, PD, fold, torus) "
                                     "from the rated point, up and down in speed and backlash"),
    "report": ("geardyn.cli.report", "one self-contained HTML report: inputs, map, K_v vs ISO, margins, "
                                     "attractors, run-up, verdict, and the commands that reproduce it"),
    "campbell": ("geardyn.cli.train", "Campbell diagram of a gear train: natural frequencies against the mesh "
                                      "orders, and the resonance speeds"),
}


class _WithHelp:
    """A subparsers action whose ``add_parser(name)`` gives the command its line of `COMMANDS`."""

    def __init__(self, sub):
        self._sub = sub

    def add_parser(self, name: str, **kwargs):
        if "help" in kwargs:
            raise TypeError(f"command {name!r}: its help line is the one of geardyn.cli.commands.COMMANDS")
        return self._sub.add_parser(name, help=COMMANDS[name][1], **kwargs)


def add_command(sub, name: str) -> None:
    """Add command ``name`` with all its options to ``sub`` (a subparsers action)."""
    importlib.import_module(COMMANDS[name][0]).add_parser(_WithHelp(sub))


def add_listed(sub, name: str) -> None:
    """Add command ``name`` by its name and help line only, importing nothing (``geardyn --help``)."""
    sub.add_parser(name, help=COMMANDS[name][1])
