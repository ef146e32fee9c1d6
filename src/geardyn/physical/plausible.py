"""What a spur gear pair can be: the plausible range of each physical quantity.

One table for every place a physical value is typed: the keys of the gear-pair
file (`geardyn.physical.gearfile`), ``--speed-rpm`` and the physical map axes
(``--backlash``, ``--x torque=...``). A value outside its range is refused
naming the key (or option), the value and the range: ``module = 2`` without a
unit is 2 m, and a mesh force of 7 N and a DTE of 10 m follow from it
silently otherwise.

The ranges are wide, from instrument gears to mill drives, so that no real pair
is refused; they are narrow enough to catch a unit slip of a factor 1000
(metres for millimetres, millimetres for micrometres). A value of 0 where 0
means "none" (backlash, clearance, torque, preload) is always accepted.
"""

from __future__ import annotations

import math

from geardyn.errors import ParameterError

RPM = 2.0 * math.pi / 60.0

#: quantity -> (lowest, highest, both in SI units; the unit of the message, its size in SI).
#: "backlash" is the half backlash b_h along the line of action.
RANGES = {
    "module": (0.2e-3, 50e-3, "mm", 1e-3),
    "face_width": (0.5e-3, 2.0, "mm", 1e-3),
    "base_radius": (0.5e-3, 5.0, "mm", 1e-3),
    "bore": (0.0, 5.0, "mm", 1e-3),
    "tip_diameter": (1e-3, 12.0, "mm", 1e-3),             # d_a: above 2 x the smallest base radius
    "web_thickness": (0.1e-3, 2.0, "mm", 1e-3),           # b_s of a webbed blank, up to a face width
    "rim_thickness": (0.1e-3, 1.0, "mm", 1e-3),           # s_R below the root circle
    "mass": (1e-3, 1e5, "kg", 1.0),
    "inertia": (1e-9, 1e5, "kg m^2", 1.0),
    "density": (500.0, 25e3, "kg/m^3", 1.0),
    "stiffness": (1e5, 1e11, "N/m", 1.0),                 # the mean mesh stiffness k_m
    "stiffness_per_width": (1e7, 1e11, "N/(mm um)", 1e9),  # ISO's c_gamma: steel about 20
    "bearing_stiffness": (1e5, 1e12, "N/m", 1.0),
    "backlash": (0.0, 2e-3, "um", 1e-6),
    "total_backlash": (0.0, 4e-3, "um", 1e-6),
    "circumferential_backlash": (0.0, 4e-3, "um", 1e-6),
    "bearing_clearance": (0.0, 1e-3, "um", 1e-6),
    "error_amplitude": (0.0, 1e-3, "um", 1e-6),
    "torque": (0.0, 1e7, "N m", 1.0),
    "bearing_preload": (-1e7, 1e7, "N", 1.0),
    "speed": (1.0 * RPM, 1e5 * RPM, "rpm", RPM),
}

#: How a quantity is named in a message, where its key says less.
WORDS = {"backlash": "half backlash (along the line of action)", "stiffness": "mesh stiffness",
         "total_backlash": "total backlash", "speed": "pinion speed", "torque": "pinion torque"}

#: Where 0 means "none" and is accepted below the range.
_ZERO_IS_NONE = {"backlash", "total_backlash", "circumferential_backlash", "bearing_clearance",
                 "error_amplitude", "torque", "bearing_preload", "bore"}


def quantity_of(key: str) -> str:
    """The quantity of a file key: ``pinion.mass`` -> ``mass``, ``mesh.stiffness`` -> ``stiffness``."""
    return key.rsplit(".", 1)[-1]


def check(key: str, value: float, quantity: str | None = None, typed=None) -> float:
    """Refuse ``value`` (SI units) of ``quantity`` (default: from ``key``) outside its range.

    ``typed`` is the value as the user wrote it, quoted in the message. A
    quantity without a range passes unchecked. Returns ``value``.
    """
    quantity = quantity or quantity_of(key)
    if quantity not in RANGES or (value == 0 and quantity in _ZERO_IS_NONE):
        return value
    lo, hi, unit, size = RANGES[quantity]
    if not lo <= value <= hi:
        shown, hint = f"{value / size:.6g} {unit}", ""
        if isinstance(typed, str):
            given = repr(typed)
        elif typed is not None:      # a plain number: SI units, which is where slips come from
            given, hint = f"{typed!r} ({shown})", f" (a plain number is in SI units, {_si_unit(quantity)})"
        else:
            given = shown
        raise ParameterError(f"{key} = {given}: outside the plausible range {lo / size:.3g} .. {hi / size:.3g} "
                             f"{unit} of a gear pair's {WORDS.get(quantity, quantity.replace('_', ' '))}{hint}")
    return value


def check_entry(key: str, value, typed):
    """`check` for a value of the gear-pair file (a number, or a tuple of the harmonic keys)."""
    if isinstance(value, tuple):
        items = typed if isinstance(typed, list) else [typed]
        for v, t in zip(value, items):
            check(key, v, typed=t)
    elif isinstance(value, float):
        check(key, value, typed=typed)
    return value


def _si_unit(quantity: str) -> str:
    from geardyn.physical.units import KINDS

    kinds = {"module": "length", "face_width": "length", "base_radius": "length", "bore": "length",
             "tip_diameter": "length", "web_thickness": "length", "rim_thickness": "length",
             "mass": "mass", "inertia": "inertia", "density": "density", "stiffness": "stiffness",
             "stiffness_per_width": "stiffness_per_width", "bearing_stiffness": "stiffness",
             "torque": "torque", "bearing_preload": "force", "speed": "speed"}
    return KINDS[kinds.get(quantity, "length")][2]
