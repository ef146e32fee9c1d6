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


# -- bounds on combinations of values: what a gear of this size can carry, weigh and run at ----------

#: The static mesh deflection F_m / k_m of a running pair is a few micrometres (7 um for the
#: example's 2 mm module): far below the tooth height 2.25 m_n. Over this fraction of the module
#: the teeth would be bent past their height (a torque or stiffness in the wrong unit).
MAX_DEFLECTION_PER_MODULE = 0.1
#: The nominal root stress F_t / (b m_n) (the bending stress without ISO's form factors, which
#: multiply it by 4 to 5): steel teeth break far below 1000 N/mm^2 of it (ISO 6336-5's best
#: case-hardened steels allow about 500 N/mm^2 of the full stress). Over this the pair does
#: not run; as a line load F_t / b it is 1000 N/mm per mm of module.
MAX_NOMINAL_ROOT_STRESS = 1000e6
#: sqrt(I / m) over the tip radius: about 0.35 for a solid disc, up to 0.7 for a thin rim; a
#: shaft and hubs bring it down, a flywheel or coupling turning with the wheel up.
GYRATION_RANGE = (0.05, 3.0)
#: Pitch-line velocity (m/s) above which no spur gear runs (turbo gears reach about 150 m/s).
MAX_PITCH_LINE_VELOCITY = 200.0
_COS20 = math.cos(math.radians(20.0))


def estimated_module(base_radius: float, teeth: int) -> float:
    """m = 2 r_b / (z cos 20 deg): the module of a 20-degree gear of this base radius (no module given)."""
    return 2.0 * base_radius / (teeth * _COS20)


def check_load(torque: float, static_force: float, stiffness: float, module: float, *,
               face_width: float | None = None, reference_radius: float | None = None,
               module_from: str = "mesh.module", torque_key: str = "load.torque") -> None:
    """Refuse a load no gear of this module (and face width) can carry, naming the torque.

    Two bounds: the static deflection F_m / k_m over `MAX_DEFLECTION_PER_MODULE` m_n, and,
    with the face width, the nominal root stress F_t / (b m_n) over `MAX_NOMINAL_ROOT_STRESS`
    (F_t = T1 / (d1 / 2)).
    """
    if torque == 0:
        return
    given = f"{torque:.6g} N m"
    slip = " (a torque in N mm written as N m, or a plain number meant in N mm? or a mesh stiffness too low)"
    deflection = abs(static_force) / stiffness
    bound = MAX_DEFLECTION_PER_MODULE * module
    if deflection > bound:
        raise ParameterError(
            f"{torque_key} = {given}: gives a static mesh deflection F_m / k_m = {deflection * 1e6:.4g} um "
            f"(F_m = {abs(static_force):.4g} N, k_m = {stiffness:.4g} N/m), over {MAX_DEFLECTION_PER_MODULE:g} "
            f"x the module {module * 1e3:.4g} mm ({module_from}) = {bound * 1e6:.4g} um; the teeth are "
            f"2.25 modules high{slip}")
    if face_width is not None and reference_radius is not None:
        line_load = abs(torque) / reference_radius / face_width
        limit = MAX_NOMINAL_ROOT_STRESS * module
        if line_load > limit:
            raise ParameterError(
                f"{torque_key} = {given}: gives a line load F_t / b = {line_load * 1e-3:.4g} N/mm (nominal root "
                f"stress F_t / (b m_n) = {line_load / module * 1e-6:.4g} N/mm^2), over the "
                f"{limit * 1e-3:.4g} N/mm ({MAX_NOMINAL_ROOT_STRESS * 1e-6:g} N/mm^2 x m_n {module * 1e3:.4g} mm) "
                f"that steel teeth can carry{slip}")


def check_gyration(name: str, mass: float, inertia: float, tip_radius: float, tip_from: str,
                   mass_from: str = "", inertia_from: str = "") -> None:
    """Refuse a mass and inertia whose radius of gyration sqrt(I / m) does not fit the wheel."""
    lo, hi = GYRATION_RANGE
    radius = math.sqrt(inertia / mass)
    ratio = radius / tip_radius
    if not lo <= ratio <= hi:
        m_from = "" if mass_from in ("", f"{name}.mass") else f" ({mass_from})"
        i_from = "" if inertia_from in ("", f"{name}.inertia") else f" ({inertia_from})"
        raise ParameterError(
            f"{name}.mass = {mass:.6g} kg{m_from} and {name}.inertia = {inertia:.6g} kg m^2{i_from}: "
            f"radius of gyration sqrt(I / m) = {radius * 1e3:.4g} mm is {ratio:.3g} x the tip "
            f"radius {tip_radius * 1e3:.4g} mm ({tip_from}), outside {lo:g} .. {hi:g} x of a wheel with its "
            "shaft and hubs (a unit slip in one of them? g for kg, kg mm^2 for kg m^2)")


def check_pitch_line_velocity(key: str, speed: float, radius: float, radius_from: str, typed=None) -> None:
    """Refuse a pinion speed (rad/s) whose pitch-line velocity omega r exceeds `MAX_PITCH_LINE_VELOCITY`."""
    v = abs(speed) * radius
    if v > MAX_PITCH_LINE_VELOCITY:
        given = f"{typed!r} ({speed / RPM:.6g} rpm)" if typed is not None else f"{speed / RPM:.6g} rpm"
        raise ParameterError(
            f"{key} = {given}: gives a pitch-line velocity {v:.4g} m/s (at the {radius_from} = "
            f"{radius * 1e3:.4g} mm), over the {MAX_PITCH_LINE_VELOCITY:g} m/s that any spur gear runs at "
            "(a speed in the wrong unit?)")
