"""The options the verdict commands (kv, runup, margin, report) share: --gear and --backlash."""

from __future__ import annotations

from geardyn.errors import GeardynError


def add_pair_options(cmd) -> None:
    cmd.add_argument("--gear", metavar="FILE", required=True,
                     help="gear-pair TOML file in physical units (docs/physical.md; [quality]: docs/verdict.md)")
    cmd.add_argument("--backlash", metavar="LENGTH",
                     help="half backlash with its unit, e.g. 10um (default: the file's mesh.backlash)")


def backlash_length(text: str | None, option: str = "--backlash") -> float | None:
    """A half backlash with its unit, in metres; a bare number is refused (its unit would be a guess).

    One value only: kv, margin, runup and report's rated point each run at one half backlash, so a
    range (``0:60um:5``, which pint would read as 0 um) or a list (``1,5um``, read as 15 um) is
    refused, naming the option; a map over backlashes is ``geardyn map --backlash``.
    """
    if text is None:
        return None
    from geardyn.physical.units import si

    if ":" in text or "," in text:
        raise GeardynError(f"{option} = {text!r}: expected one half backlash with its unit (e.g. 10um); "
                           "this command runs at one backlash (a range START:STOPunit:COUNT is for "
                           "geardyn map --backlash)")

    try:
        float(text)
    except ValueError:
        value = si(option, text, "length")
    else:
        raise GeardynError(f"{option} = {text!r}: give the unit, e.g. {text}um")
    if value < 0:
        raise GeardynError(f"{option} = {text!r}: a half backlash must be >= 0")
    return value


def read_pair_and_backlash(args):
    """(pair, tables) of --gear, the pair's half backlash replaced by --backlash when given."""
    from geardyn.physical.gearfile import read_pair_tables
    from geardyn.physical.verdict import pair_params

    pair, tables = read_pair_tables(args.gear)
    backlash = backlash_length(getattr(args, "backlash", None))
    if backlash is not None:
        pair, _ = pair_params(pair, backlash=backlash)
        pair.params()    # an absurd backlash is refused here, naming it
    return pair, tables
