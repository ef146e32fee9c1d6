"""Physical quantities from configuration values, parsed with pint.

A value is either a plain number, taken to be in SI units (radians for
angles, rad/s for speeds), or a string with a unit: ``"35 mm"``, ``"4.5e-4 kg
m^2"``, ``"12 um"``, ``"3000 rpm"``, ``"2e8 N/m"``, ``"20 deg"``. `si` checks
the dimension against the one the key needs and returns the SI number; a
wrong dimension is refused naming the key (``pinion.mass = '3 m': expected a
mass``).

Two traps of unit strings are closed here rather than left to the user:

- ``"Nm"`` is pint's "number-metre", not a newton metre; it is read as
  ``N*m``, and ``kNm``, ``MNm`` as ``kN*m``, ``MN*m`` (a torque in a wrong
  unit would otherwise be refused, confusingly).
- A rotational speed in ``Hz`` is ambiguous (pint reads 1 Hz as 1 rad/s, an
  engineer means 1 rev/s), so speeds must carry an angle: rpm, rps, rad/s.
"""

from __future__ import annotations

import functools
import math
import re

from geardyn.errors import ParameterError

#: What each kind of value is: (pint dimensionality, words for messages, SI unit).
KINDS = {
    "length": ("[length]", "a length", "m"),
    "mass": ("[mass]", "a mass", "kg"),
    "inertia": ("[mass] * [length] ** 2", "a moment of inertia", "kg*m^2"),
    "stiffness": ("[mass] / [time] ** 2", "a stiffness (force per length)", "N/m"),
    "damping": ("[mass] / [time]", "a damping coefficient (force per velocity)", "N*s/m"),
    "force": ("[mass] * [length] / [time] ** 2", "a force", "N"),
    "torque": ("[mass] * [length] ** 2 / [time] ** 2", "a torque", "N*m"),
    "density": ("[mass] / [length] ** 3", "a density", "kg/m^3"),
    "stiffness_per_width": ("[mass] / [length] / [time] ** 2",
                            "a stiffness per face width (N/(mm um))", "N/m^2"),
    "pressure": ("[mass] / [length] / [time] ** 2", "a modulus (a pressure, e.g. '206 GPa')", "Pa"),
    "torsional_stiffness": ("[mass] * [length] ** 2 / [time] ** 2",
                            "a torsional stiffness (N m/rad)", "N*m"),
    "torsional_damping": ("[mass] * [length] ** 2 / [time]",
                          "a torsional damping (N m s/rad)", "N*m*s"),
    "speed": ("1 / [time]", "a rotational speed (rpm, rps or rad/s)", "rad/s"),
    "angle": ("", "an angle", "rad"),
    "ratio": ("", "a plain number", ""),
}

_NEWTON_METRE = re.compile(r"(?<![A-Za-z_])([kM]?)Nm(?![A-Za-z_])")


@functools.cache
def registry():
    """The one pint registry (built on first use: pint is only needed for unit strings)."""
    import pint
    return pint.UnitRegistry()


def si(key: str, value, kind: str) -> float:
    """``value`` (number in SI, or string with a unit) of ``kind`` as a float in SI units.

    Raises `ParameterError` naming ``key`` and the value when it cannot be
    read, has the wrong dimension, or is not finite.
    """
    dimension, words, unit = KINDS[kind]
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParameterError(f"{key} = {value!r}: expected {words}, as a number in {unit or 'SI'} "
                             "or a string with a unit")
    if isinstance(value, str):
        number = _parse(key, value, dimension, words, unit, kind)
    else:
        number = float(value)
    if not math.isfinite(number):
        raise ParameterError(f"{key} = {value!r}: must be finite")
    return number


def _parse(key, text, dimension, words, unit, kind) -> float:
    # pint evaluates what it is given: "1,5 um" would be 15 um (the comma joins digits) and
    # "0:60um:5" 0 um, "10:60um" 600 um (the colon is slicing); one value is expected here
    if "," in text:
        raise ParameterError(f"{key} = {text!r}: write the decimal point as '.' (a comma is not read "
                             f"as one); expected one value of {words} with its unit")
    if ":" in text:
        raise ParameterError(f"{key} = {text!r}: expected one value of {words} with its unit, "
                             "not a range START:STOP")
    import pint
    ureg = registry()
    try:
        q = ureg.Quantity(_NEWTON_METRE.sub(r"\1N*m", text.strip()))
    except (pint.errors.PintError, ValueError, TypeError, SyntaxError, AttributeError):
        raise ParameterError(f"{key} = {text!r}: not a number with a unit (e.g. '35 mm')") from None
    if not isinstance(q, ureg.Quantity):   # a bare number in a string
        q = ureg.Quantity(float(q))
    if q.dimensionality != _dimensionality(dimension):
        raise ParameterError(f"{key} = {text!r}: expected {words}, got {_words(q.dimensionality)}")
    if kind == "speed" and "radian" not in str(q.to_root_units().units):
        raise ParameterError(f"{key} = {text!r}: give a rotational speed with an angle in its unit "
                             "(rpm, rps or rad/s); Hz is ambiguous")
    return float(q.to(unit or "dimensionless").magnitude)


def _dimensionality(dimension: str):
    ureg = registry()
    return ureg.get_dimensionality(dimension) if dimension else ureg.Quantity(1).dimensionality


def _words(dimensionality) -> str:
    """"a length" for [length]: the message names what was given in the words of KINDS."""
    for dimension, words, _ in KINDS.values():
        if _dimensionality(dimension) == dimensionality:
            return "a plain number or an angle" if not dimension else words
    return f"a quantity of dimension {dimensionality}"
