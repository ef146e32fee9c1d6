"""The two axes of ``geardyn map``: any two scalar parameters, dimensionless or physical.

``--x NAME=START:STOP:COUNT`` and ``--y NAME=START:STOP:COUNT`` name the axes
(default: Omega along x, b along y; ``--omega``/``--b`` keep working). NAME is
a scalar parameter of the model (``omega``, ``fm``, ``z33``, ``k11``, ...) or,
with ``--gear FILE``, a physical one that maps linearly onto a single
dimensionless parameter:

============== ================ ============ =============================
name           unit of START..  becomes      coordinate in the store
============== ================ ============ =============================
speed_rpm      rpm              omega        speed_rpm (rpm)
backlash       a length, "um"   b            backlash_um (um)
total_backlash a length, "um"   b (halved)   backlash_um (um)
torque         a torque, "Nm"   fm           torque_nm (N m)
============== ================ ============ =============================

``backlash`` is the half backlash b_h along the line of action (the model's
b = b_h / L); ``total_backlash`` the whole of it, 2 b_h, converted. A length
or torque needs its unit (``0:17.5um:71``): a plain number is refused, and
every value passes the plausibility ranges of the gear-pair file. One value
(``--backlash 10um``) makes a one-line map. ``--speed-rpm A:B:N`` and
``--backlash A:B:N`` are the shorthands of ``--x speed_rpm=...`` and
``--y backlash=...``. A physical grid is turned into
the dimensionless grid through the pair's scales (evenly spaced stays evenly
spaced); the store keeps the dimensionless dimensions and gets the physical
coordinates along them, with the pair and its scales in its attributes.
"""

from __future__ import annotations

import json
import math

from geardyn.errors import GeardynError, StoreMismatch

#: Physical axis name -> (dimensionless parameter, store coordinate, its unit, quantity of
#: `geardyn.physical.plausible`, unit kind of `geardyn.physical.units` (None: a plain number in
#: the unit of the name), the SI value of the typed one per unit).
PHYSICAL = {"speed_rpm": ("omega", "speed_rpm", "rpm", "speed", None, 1.0),
            "backlash": ("b", "backlash_um", "um", "backlash", "length", 1.0),
            "total_backlash": ("b", "backlash_um", "um", "total_backlash", "length", 0.5),
            "torque": ("fm", "torque_nm", "N m", "torque", "torque", 1.0)}
_COORD = {dim: (coord, unit) for dim, coord, unit, *_ in PHYSICAL.values()}


def add_map_options(cmd) -> None:
    """--x, --y, and the physical-units options of ``geardyn map``."""
    cmd.add_argument("--x", metavar="NAME=START:STOP:COUNT",
                     help="x axis, swept along each line (default omega); any scalar parameter, or with "
                          "--gear speed_rpm (rpm), backlash (half, with a unit), total_backlash, torque "
                          "(with a unit), e.g. --x speed_rpm=2400:6000:145")
    cmd.add_argument("--y", metavar="NAME=START:STOP:COUNT",
                     help="y axis, one line per value (default b), e.g. --y fm=0.1:0.4:61 or "
                          "--y torque=100:600Nm:41")
    group = cmd.add_argument_group("physical units (docs/physical.md)")
    group.add_argument("--gear", metavar="FILE", help="gear-pair TOML file in physical units")
    group.add_argument("--speed-rpm", metavar="START:STOP:COUNT",
                       help="shorthand of --x speed_rpm=START:STOP:COUNT (needs --gear)")
    group.add_argument("--backlash", metavar="START:STOPunit:COUNT",
                       help="half backlash along the line of action (b_h; b = b_h / L): shorthand of --y "
                            "backlash=START:STOP:COUNT, e.g. 0:17.5um:71, or one value (10um: a one-line map); "
                            "a unit is needed (needs --gear); --y total_backlash=... takes the total 2 b_h")
    # the parser's default grids, to tell them from grids the user typed (see prepare_map)
    cmd.set_defaults(grid_defaults={k: cmd.get_default(k) for k in ("omega", "b")})


def prepare_map(args) -> None:
    """Resolve --x/--y (and the shorthands) into the options of the two dimensionless axes.

    Sets ``args.map_axes`` = (x parameter, y parameter), ``args.gear_pair``
    with --gear, and the range option of each axis parameter (``args.fm =
    "0.1:0.4:61"``); a default Omega or b grid that is not an axis is dropped.
    """
    specs = {"x": getattr(args, "x", None), "y": getattr(args, "y", None)}
    origin = {"x": "--x", "y": "--y"}       # the option named in messages
    for key, name in (("x", "speed_rpm"), ("y", "backlash")):
        value = getattr(args, name, None)
        if value is not None:
            option = f"--{name.replace('_', '-')}"
            if specs[key] is not None:
                raise GeardynError(f"{option} and --{key} both set the {key} axis; give one")
            specs[key], origin[key] = f"{name}={value}", option
    pair = gear_pair(args)
    args.speed_rpm = None             # a grid here, never the speed of one point
    axes = []
    from geardyn import models
    for key, default in zip(("x", "y"), models.get(getattr(args, "model", models.NAMES[0])).default_axes):
        if specs[key] is None:
            axes.append(default)
            continue
        name, grid = _split(key, specs[key])
        if name in PHYSICAL:
            if pair is None:
                raise GeardynError(f"{origin[key]}: the physical axis {name} needs --gear FILE")
            where = origin[key] if origin[key] != f"--{key}" else f"--{key} {name}"
            name, grid = PHYSICAL[name][0], _to_dimensionless(where, name, grid, pair)
        known = scalar_parameters(args)
        if name not in known:
            raise GeardynError(f"{origin[key]}: {name!r} is not a scalar parameter of the model "
                               f"(one of {', '.join(known + sorted(PHYSICAL))})")
        if name not in axes and getattr(args, name, None) is not None:   # typed too: one would be dropped
            typed, _, value = specs[key].partition("=")
            axis = origin[key] if origin[key] != f"--{key}" else f"--{key} {typed.strip()}"
            raise GeardynError(f"{axis} and --{name} both set {name} (the {key} axis), {value!r} and "
                               f"{getattr(args, name)!r}; give one")
        setattr(args, name, grid)
        axes.append(name)
    if axes[0] == axes[1]:
        raise GeardynError(f"map: x and y are both {axes[0]!r}; give two different parameters")
    for name, default in getattr(args, "grid_defaults", {}).items():
        if name not in axes and default is not None and getattr(args, name, None) == default:
            setattr(args, name, None)
    args.map_axes = tuple(axes)


def gear_pair(args):
    """The pair of a map (None: a dimensionless map): --gear FILE's, or on --resume the one the store
    records (attribute ``gear``, written when the store is begun), so that ``--resume --out STORE``
    finishes a --gear map in its units. --gear typed with --resume must be the store's pair.
    Sets ``args.gear_pair`` and ``args.gear_file`` (the file the pair was read from)."""
    recorded, file = recorded_pair(args.out) if getattr(args, "resume", False) else (None, None)
    if getattr(args, "gear", None) is None:
        args.gear_pair, args.gear_file = recorded, file
        return recorded
    from geardyn.physical.gearfile import read_pair
    pair = read_pair(args.gear)
    if recorded is not None and pair.as_dict() != recorded.as_dict():
        old, new = _flat(recorded.as_dict()), _flat(pair.as_dict())
        diff = sorted(k for k in old if old[k] != new.get(k))
        raise StoreMismatch(f"--gear {args.gear}: not the pair {args.out!r} was begun with ({file}); they "
                           f"differ in {', '.join(diff)}; leave out --gear to finish it with its own pair")
    args.gear_pair, args.gear_file = pair, str(args.gear)
    return pair


def _flat(d: dict) -> dict:
    """{"pinion.mass": ..., "torque": ...} of `GearPair.as_dict`."""
    return {f"{k}.{q}" if isinstance(v, dict) else k: w for k, v in d.items()
            for q, w in (v.items() if isinstance(v, dict) else [(None, v)])}


def pair_record(pair, file) -> dict:
    """The attributes by which a map store knows its pair: ``gear`` (every SI value,
    `GearPair.as_dict`) and ``gear_file``."""
    return {"gear": json.dumps(pair.as_dict(), sort_keys=True), "gear_file": str(file)}


def recorded_pair(store):
    """(pair, file) of the store's ``gear`` attribute ((None, None) without one): the pair rebuilt
    from its SI values, the same scales to the bit (its tooth geometry is not recorded; no
    conversion of a map uses it)."""
    from pathlib import Path

    attrs_file = Path(store) / ".zattrs"
    try:
        attrs = json.loads(attrs_file.read_text())
    except (OSError, ValueError):
        return None, None            # not a store: refused where it is opened
    if "gear" not in attrs:
        return None, None
    from geardyn.physical.gearpair import GearPair
    try:
        pair = GearPair.from_dict(json.loads(attrs["gear"]))
    except (ValueError, TypeError, KeyError) as exc:
        raise GeardynError(f"--resume: {str(store)!r} records an unreadable gear pair ({exc}); finish it "
                           "with --gear FILE, the file it was begun with") from None
    return pair, attrs.get("gear_file", "")


def scalar_parameters(args) -> list[str]:
    """The scalar parameters of ``--model``: the names a map axis can take."""
    from geardyn import models
    model = models.get(getattr(args, "model", models.NAMES[0]))
    return [p.name for p in model.parameters() if not p.harmonic]


def typed_axes(args, ranges: dict) -> dict:
    """The axes the options typed, as `compute_map`'s ``omega`` (x) and ``b`` (y) arguments.

    A y axis given one value (``--b 0.025``) is an axis of one value: a
    one-line map. Any other parameter given as a range is refused.
    """
    from geardyn.analyses.mapline import Axis

    from geardyn import models
    x, y = getattr(args, "map_axes", None) or models.get(getattr(args, "model", models.NAMES[0])).default_axes
    if not set(ranges) <= {x, y}:
        raise GeardynError(f"map: --{x} and --{y} are the grid (START:STOP:COUNT; choose others with --x and "
                           f"--y); other parameters take one value (got ranges for {', '.join(sorted(ranges))})")
    out = {}
    for key, name in (("omega", x), ("b", y)):
        value = getattr(args, name, None)
        if name in ranges:
            lo, hi, n = _grid(name, ranges[name])
            out[key] = Axis(name, _number(name, lo), _number(name, hi), n)
        elif value is not None:
            if key == "omega":      # the line needs points
                raise GeardynError(f"--{name}: expected START:STOP:COUNT (the grid), got {value!r}")
            v = _number(name, value)
            out[key] = Axis(name, v, v, 1)
    return out


def _split(key: str, spec: str) -> tuple[str, str]:
    name, sep, grid = spec.partition("=")
    if not sep or not name.strip():
        raise GeardynError(f"--{key}: expected NAME=START:STOP:COUNT, got {spec!r}")
    return name.strip(), grid


def _to_dimensionless(where: str, name: str, grid: str, pair) -> str:
    """A physical START:STOP[unit]:COUNT (or one VALUE[unit]) as the grid of its parameter.

    The rule of every physical value typed (docs/physical.md): a length or a
    torque carries its unit (on START or STOP: the unit of one end is the other's too); a plain number
    is refused asking for one, since only the speed's name says its unit
    (rpm). Each value passes the plausibility checks of the file
    (`geardyn.physical.plausible`) and the absurd-value checks of the
    dimensionless model (`geardyn.physical.gearpair`).
    """
    from geardyn.physical.units import si

    parts = grid.split(":")
    if len(parts) == 1 and parts[0].strip():     # one value: a one-line map (the y axis)
        lo = hi = parts[0].strip()
        n = None
    else:
        lo, hi, n = _grid(where, grid)
        if n < 2:
            raise GeardynError(f"{_option(where)}: COUNT must be >= 2, got {n} in {grid!r}"
                               + (" (one value without COUNT makes a one-line map)" if name != "speed_rpm" else ""))
    quantity, kind = PHYSICAL[name][3:5]
    if kind is not None:
        unit = _unit(hi) or _unit(lo)              # the unit of either end is the other's too
        if not unit:
            example = f"{lo}:{hi}um:{n}" if n is not None else f"{hi}um"
            if kind == "torque":
                example = f"{lo}:{hi}Nm:{n}" if n is not None else f"{hi}Nm"
            raise GeardynError(f"{_option(where)}: {grid!r} has no unit; a {name.replace('_', ' ')} needs one "
                               f"(e.g. {example}); geardyn reads no plain number as metres or newton metres")
        values = [si(where, v if _unit(v) else f"{v} {unit}", kind) for v in (lo, hi)]
    else:                                        # the speed: rpm, by its name
        values = [_number(where, lo), _number(where, hi)]
    if n is not None and not values[0] < values[1]:   # the user's values, before any conversion
        raise GeardynError(f"{_option(where)}: need START < STOP, got {grid!r}")
    from geardyn.physical.plausible import RPM, check
    for v, typed in zip(values, (lo, hi)):
        check(_option(where), v * RPM if quantity == "speed" else v, quantity,
              typed=f"{typed} rpm" if quantity == "speed" else typed)
    lo_d, hi_d = (_from_si(pair, PHYSICAL[name][0], v * PHYSICAL[name][5]) for v in values)
    for v, d in zip(values, (lo_d, hi_d)):
        _refuse_absurd(where, PHYSICAL[name][0], v, d, pair)
    return repr(lo_d) if n is None else f"{lo_d!r}:{hi_d!r}:{n}"


def physical_value(where: str, name: str, text: str, pair) -> float:
    """One physical value typed (``8.75um`` for ``backlash``) as its dimensionless parameter, by the
    rules of a physical axis (`_to_dimensionless`): its unit, the plausible range, no absurd value."""
    return float(_to_dimensionless(where, name, text.strip(), pair))


def _refuse_absurd(where: str, dim: str, value: float, dimensionless: float, pair) -> None:
    """The checks of `GearPair.params` for an axis value: Omega in (0, 10), b and fm below 100."""
    from geardyn.physical.gearpair import OMEGA_MAX, RATIO_MAX

    s = pair.scales()
    if dim == "omega" and not 0 < dimensionless < OMEGA_MAX:
        raise GeardynError(f"{_option(where)}: {value:g} rpm gives Omega = {dimensionless:.6g} (mesh frequency "
                           f"{s.mesh_frequency_hz(dimensionless):.6g} Hz over the natural frequency "
                           f"{s.omega_n / (2 * math.pi):.6g} Hz), outside (0, {OMEGA_MAX:g})")
    if dim != "omega" and abs(dimensionless) > RATIO_MAX:
        raise GeardynError(f"{_option(where)}: gives {dim} = {dimensionless:.6g} > {RATIO_MAX:g}, in units of "
                           f"the length scale L = {s.length:.6g} m (a units slip? else set a larger [scale] "
                           "length)")


def _from_si(pair, dim: str, value: float) -> float:
    """The dimensionless value of a speed (rpm), a half backlash (m) or a torque (N m)."""
    s = pair.scales()
    if dim == "omega":
        return s.omega(value)
    if dim == "b":
        return value / s.length                          # as GearPair.params: b = b_h / L
    return value / pair.pinion.base_radius / s.force      # fm = (T1 / r1) / (k_m L)


def _factors(pair) -> dict[str, float]:
    """Physical coordinate per unit of each dimensionless parameter (rpm, um, N m)."""
    s = pair.scales()
    return {"omega": s.omega_n / s.mesh_frequency_per_rpm, "b": s.length * 1e6,
            "fm": s.force * pair.pinion.base_radius}


def _unit(text: str) -> str:
    """The unit after a number: "17.5um" -> "um", "1e-5" -> ""."""
    return text.lstrip("0123456789.eE+-").strip()


def _grid(where: str, text: str) -> tuple[str, str, int]:
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        return parts[0].strip(), parts[1].strip(), int(parts[2])
    except ValueError:
        raise GeardynError(f"{_option(where)}: expected START:STOP:COUNT, got {text!r}") from None


def _number(where: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise GeardynError(f"{_option(where)}: expected a number, got {text!r}") from None


def _option(where: str) -> str:
    """"--omega" for a parameter name, the option itself when given one."""
    return where if where.startswith("--") else f"--{where}"


def annotate_map(ds, args, store=None):
    """The map with physical coordinates and the pair's description (also written to ``store``).

    With --gear, every axis among omega, b and fm gets its physical coordinate
    (speed_rpm, backlash_um, torque_nm) along it, and the attributes ``gear``
    (the pair's SI values), ``scales``, ``physical_axes`` ({dimension:
    [coordinate, unit]}) and ``gear_file`` let the store know its own units;
    ``ds.swap_dims(omega="speed_rpm")`` gives physical axes. Without --gear
    the map is returned as it is.
    """
    pair = getattr(args, "gear_pair", None)
    if pair is None:
        return ds
    factors = _factors(pair)
    dims = [d for d in ds["impact"].dims[1:] if d in _COORD]
    coords = {_COORD[d][0]: (d, ds[d].values * factors[d]) for d in dims}
    file = getattr(args, "gear_file", None) or args.gear
    attrs = {**pair_record(pair, file), "scales": json.dumps(pair.scales().as_dict()),
             "physical_axes": json.dumps({d: list(_COORD[d]) for d in dims})}
    ds = ds.assign_coords(coords)
    from geardyn.physical.results import COORD_NAMES, gear_map_variables
    for d in dims:
        ds[_COORD[d][0]].attrs.update(units=_COORD[d][1], long_name=COORD_NAMES[_COORD[d][0]])
    variables = gear_map_variables(ds, pair.scales())   # per point in N, m (docs/physical.md section 7)
    ds = ds.assign(variables)
    ds.attrs.update(attrs)
    if store is not None:
        _write_physical(store, ds, list(coords), attrs, list(variables))
    return ds


def _write_physical(store, ds, names, attrs, variables=()) -> None:
    from pathlib import Path

    import xarray as xr
    import zarr

    kept = dict(zarr.open_group(str(store), mode="r").attrs)   # to_zarr(mode="a") replaces them
    extra = xr.Dataset({v: ds[v].variable for v in variables}, coords={n: ds[n].variable for n in names})
    extra.to_zarr(store, mode="a", consolidated=False)
    zarr.open_group(str(store), mode="r+").attrs.update({**kept, **attrs})
    if (Path(store) / ".zmetadata").exists():   # a consolidated store: keep its metadata true
        zarr.consolidate_metadata(str(store))
