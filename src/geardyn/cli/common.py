"""What every command shares: the parser class, the model-parameter options, ranges, states.

User mistakes raise `GeardynError`; `geardyn.cli.main` prints them as one line.
"""

from __future__ import annotations

import argparse
import re

import numpy as np

from geardyn import models
from geardyn.cli import physical
from geardyn.errors import GeardynError

IMPACT_WORDS = {0: "no impact", 1: "single-sided impact", 2: "double-sided impact"}


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage dump), taking negative numbers as values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # "--guess -0.07,..." and "--b -0.1:0.5:11" as a user types them: anything
        # starting with "-" and a digit is a value (no option of geardyn looks like that)
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message):
        raise GeardynError(message)


def model_parameters() -> dict:
    """Every parameter of every model, by name: [(model, `geardyn.models.Parameter`), ...] in
    the order of `geardyn.models.NAMES` (the options of the command line are generated from it)."""
    out: dict = {}
    for model in models.registry():
        for p in model.parameters():
            out.setdefault(p.name, []).append((model, p))
    return out


def param_fields():
    """The names of the model-parameter options: every model's parameters."""
    return list(model_parameters())


def number(v) -> str:
    """A default as the user would type it: 0.0125, 0.2,0.05 (never a Python tuple)."""
    if isinstance(v, (tuple, list)):
        return ",".join(number(x) for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def _option_help(name: str, entries, ranges: bool) -> str:
    """The help of --NAME: the first model's words, the models that have it, their defaults."""
    words = next((p.description for _, p in entries if p.description), name)
    if entries[0][1].harmonic:
        words += "; one value per harmonic, comma-separated"
    elif ranges:
        words += "; START:STOP makes it the diagram's parameter"
    defaults = {number(p.default) for _, p in entries}
    names = [m.name for m, _ in entries]
    where = "" if len(names) == len(models.NAMES) else f" [{', '.join(names)}]"
    if len(defaults) == 1:
        return f"{words} ({defaults.pop()}){where}"
    return f"{words} ({', '.join(f'{m.name} {number(p.default)}' for m, p in entries)}){where}"


def add_param_options(cmd, ranges: bool = False):
    group = cmd.add_argument_group("model parameters (docs/models.md; the default in parentheses; "
                                   "`geardyn models` lists them by model)")
    for name, entries in model_parameters().items():
        group.add_argument(f"--{name}", metavar="X", help=_option_help(name, entries, ranges))
    cmd.add_argument("--params", metavar="FILE",
                     help="TOML file of parameters, e.g. examples/gear.toml (options override it)")
    cmd.add_argument("--model", choices=models.NAMES, default=models.NAMES[0],
                     help="; ".join(f"{m.name}: {m.description}" for m in models.registry())
                          + f" (default {models.NAMES[0]})")


def add_attractor_options(cmd, defaults):
    """--max-transient and --window, with the defaults of ``defaults`` (an options dataclass)."""
    cmd.add_argument("--max-transient", type=int, metavar="N",
                     help=f"periods integrated before motion without a period counts as "
                          f"non-periodic ({defaults.max_transient})")
    cmd.add_argument("--window", type=int, metavar="N",
                     help="periods of the statistics window of non-periodic motion; a motion whose "
                          f"class is still undecided gets up to as many again ({defaults.window})")


def add_figure_options(cmd, stored: str = ""):
    """--figures, --format and --curves; ``stored``: when the store's folder and format apply
    instead of figures/ and png ("with --resume"), their defaults then set by
    `geardyn.cli.map.figure_settings`."""
    tail = f"; {stored}: the store's" if stored else ""
    cmd.add_argument("--figures", metavar="DIR", default=None if stored else "figures",
                     help=f"directory of the figures, made in an existing directory (figures{tail})")
    cmd.add_argument("--format", choices=("png", "pdf", "svg"), default=None if stored else "png",
                     help=f"png, or pdf/svg for vector figures (png{tail})")
    cmd.add_argument("--curves", metavar="FILE", help="draw the curves of FILE (from geardyn curves --out)")


def parse_range(name: str, text: str, count: bool = False):
    """START:STOP (or START:STOP:COUNT with ``count``) as floats (and an int)."""
    parts = text.split(":")
    want = "START:STOP:COUNT" if count else "START:STOP"
    try:
        if len(parts) != (3 if count else 2):
            raise ValueError
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2]) if count else None
    except ValueError:
        raise GeardynError(f"--{name}: expected {want}, got {text!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
        raise GeardynError(f"--{name}: need START < STOP (finite), got {text!r}")
    if count and n < 2:
        raise GeardynError(f"--{name}: COUNT must be >= 2, got {n}")
    return (lo, hi, n) if count else (lo, hi)


def params_from_args(args, ranges: dict | None = None, base=None):
    """Parameters of ``--model`` from ``base``, --gear or --params, and the options; options given
    as ranges go into ``ranges``."""
    cls = models.get(args.model).params_class
    gear = physical.gear_base(args)      # None without --gear
    if gear is not None and not isinstance(gear, cls):
        raise GeardynError(f"--gear describes a {models.of(gear).name} gear pair; it cannot be used "
                           f"with --model {args.model}")
    base = gear or (cls.from_toml(args.params, base) if args.params else (base or cls()))
    given = {}
    for name in param_fields():
        value = getattr(args, name)
        if value is None:
            continue
        if not hasattr(base, name):
            raise GeardynError(f"--{name}: not a parameter of --model {args.model}")
        if ranges is not None and isinstance(value, str) and ":" in value:
            ranges[name] = value
            continue
        given[name] = value
    params = base.replace(**given)
    if ranges:   # the range must be valid for the parameter too: check both ends
        for name, text in ranges.items():
            lo, hi = parse_range(name, text, count=text.count(":") == 2)[:2]
            base.replace(**{**given, name: lo})
            base.replace(**{**given, name: hi})
    return params


def parse_state(text: str, model, option: str = "--guess") -> np.ndarray:
    """One number per state of ``model`` (a `geardyn.models.Model`), comma-separated."""
    n = model.dimension
    want = f"{n} finite comma-separated numbers ({','.join(model.state_names)}, model {model.name})"
    try:
        x = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise GeardynError(f"{option}: expected {want}, got {text!r}") from None
    if x.shape != (n,) or not np.all(np.isfinite(x)):
        raise GeardynError(f"{option}: expected {want}, got {text!r}")
    return x


def state_help() -> str:
    """The state each model takes, for the help of --guess: "gear6 x1,...,x6; sdof x,v; ..."."""
    return "; ".join(f"{m.name} {m.state_text()}" for m in models.registry())


def given(args, **fields) -> dict:
    """{field: value} of the options in ``fields`` (field=dest) that have a value."""
    return {f: getattr(args, d) for f, d in fields.items() if getattr(args, d, None) is not None}


def written(path, replaces: bool) -> str:
    return f"figure written to {path}" + (" (replacing the earlier figure)" if replaces else "")

