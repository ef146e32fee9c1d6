"""The ``geardyn`` command: the parser of every subcommand, and the one place that turns errors
into one line and an exit status.

User mistakes (bad parameter, option or file) print one line
``geardyn: error: ...`` and exit with status 2, a computation that failed
(non-convergence) with status 1, never with a traceback. Every output path
is checked before the work starts. Output to a closed pipe (``| head -1``)
ends quietly with status 1.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading

from geardyn import __version__
from geardyn.cli.commands import COMMANDS, add_command, add_listed
from geardyn.errors import ConvergenceError, GeardynError
from geardyn.parallel.lines import NOTED, Interrupted

#: The commands that also take ``--train FILE`` (added by `geardyn.cli.train.extend`).
TRAIN_OPTIONS = ("point", "diagram", "convert", "map", "curves", "explore")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand (``command`` None), or of ``command`` only, the others
    by name and help line (``command`` "" or unknown: no command's options at all)."""
    from geardyn.cli.common import Parser

    parser = Parser(prog="geardyn", description="Nonlinear dynamics of spur gear pairs with backlash.")
    parser.add_argument("--version", action="version", version=f"geardyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    built = []
    for name in COMMANDS:     # the table of geardyn.cli.commands: one help line per command
        if command is None or name == command:
            add_command(sub, name)
            built.append(name)
        else:
            add_listed(sub, name)
    trains = [name for name in built if name in TRAIN_OPTIONS]
    if trains:      # --train FILE on these commands (docs/trains.md)
        from geardyn.cli import train
        train.extend(sub, trains)
    return parser


def _command(argv: list[str]) -> str:
    """The subcommand ``argv`` names ("" when none: ``--help``, ``--version``, a typo)."""
    first = next((a for a in argv if not a.startswith("-")), "")
    return first if first in COMMANDS else ""


def main(argv=None) -> int:
    """Run the command ``argv`` (default: the process's arguments); its exit status.

    While it runs, a SIGINT is noted as it raises KeyboardInterrupt: a library
    that turns it into another error (NumPy's import makes an ImportError of
    it) still ends the command as an interrupt, in one line.
    """
    interrupts = NOTED       # a map's SignalGuard reads it too
    interrupts.clear()

    def note(signum, frame):
        interrupts.append(signum)
        raise KeyboardInterrupt

    ours = threading.current_thread() is threading.main_thread() and \
        signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if ours:
        signal.signal(signal.SIGINT, note)
    program = argv is None     # the geardyn program itself, not a call from Python
    argv = sys.argv[1:] if program else list(argv)
    try:
        return _run(argv, interrupts)
    finally:
        interrupts.clear()
        if ours:
            # The program has answered: a Ctrl-C while the interpreter exits stops nothing,
            # and would end it by SIGINT with no word instead of with its exit status.
            signal.signal(signal.SIGINT, signal.SIG_IGN if program else signal.default_int_handler)


def _run(argv: list, interrupts: list) -> int:
    try:
        parser = build_parser(_command(argv))
        if not argv:   # bare `geardyn`: the list of commands
            parser.print_help()
            return 2
        args = parser.parse_args(argv)
        status = args.run(args)
        sys.stdout.flush()   # a closed pipe shows here, not at exit
        return status
    except BrokenPipeError:
        # the reader went away (`geardyn point | head -1`): nothing left to say to it
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except Interrupted as exc:
        print(f"geardyn: {exc}", file=sys.stderr)
        return exc.exit_status
    except GeardynError as exc:
        print(f"geardyn: error: {exc}", file=sys.stderr)
        return 1 if isinstance(exc, ConvergenceError) else 2
    except OSError as exc:   # a file problem not caught by the checks above: still one line
        where = f": {exc.filename!r}" if exc.filename else ""
        print(f"geardyn: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("geardyn: interrupted", file=sys.stderr)
        return 130
    except Exception:
        if interrupts:       # Ctrl-C, turned into another error by the code it stopped
            print("geardyn: interrupted", file=sys.stderr)
            return 130
        raise

