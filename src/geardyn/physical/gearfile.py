"""The gear-pair file: [pinion] [gear] [mesh] [load] [scale] into a `GearPair`.

Every value is a number in SI units or a string with a unit (`geardyn.physical.units`).
Unknown tables and keys are refused, as are wrong dimensions, naming the key.
Where a file leaves out a base radius, a mass, an inertia or the mesh
stiffness, the helpers of `geardyn.physical.geometry` compute it from the module,
pressure angle, face width and bores (docs/physical.md says when they hold).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from geardyn.errors import ParameterError
from geardyn.models.params import read_toml
from geardyn.physical import geometry, meshstiffness, plausible, transmission_error
from geardyn.physical.dynamic_factor import QUALITY_KEYS
from geardyn.physical.gearpair import Gear, GearPair, Mesh, check_value
from geardyn.physical.meshstiffness import MeshGeometry
from geardyn.physical.units import si

#: The keys of each table and the kind of value each takes (`geardyn.physical.units.KINDS`).
GEAR_KEYS = {
    "teeth": "count", "mass": "mass", "inertia": "inertia", "base_radius": "length",
    "bearing_stiffness": "stiffness", "bearing_damping": "damping", "bearing_damping_ratio": "ratio",
    "bearing_clearance": "length", "bearing_preload": "force", "bore": "length", "density": "density",
    "profile_shift": "ratio", "tip_diameter": "length", "web_thickness": "length", "rim_thickness": "length",
    "youngs_modulus": "pressure",
}
MESH_KEYS = {
    "stiffness": "stiffness", "stiffness_per_width": "stiffness_per_width",
    "stiffness_variation": "ratio list", "stiffness_phase": "angle list",
    "damping": "damping", "damping_ratio": "ratio", "backlash": "length",
    "total_backlash": "length", "circumferential_backlash": "length",
    "error_amplitude": "length list", "error_phase": "angle list",
    "module": "length", "pressure_angle": "angle", "face_width": "length",
    "helix_angle": "angle", "addendum_coefficient": "ratio", "dedendum_coefficient": "ratio",
    "stiffness_harmonics": "count", "error_table": "path", "error_harmonics": "count", "accuracy_grade": "count",
}
#: Keys that describe the teeth for `geardyn.physical.meshstiffness` only: they need the module and face width.
GEOMETRY_KEYS = {"pinion": ("profile_shift", "tip_diameter", "web_thickness", "rim_thickness", "youngs_modulus"),
                 "mesh": ("helix_angle", "addendum_coefficient", "dedendum_coefficient", "stiffness_harmonics",
                          "accuracy_grade")}
TABLES = {"pinion": GEAR_KEYS, "gear": GEAR_KEYS, "mesh": MESH_KEYS,
          "load": {"torque": "torque", "speed": "speed"}, "scale": {"length": "length"},
          "quality": QUALITY_KEYS}     # read by geardyn kv (ISO 6336-1), not by the model
REQUIRED = {"pinion": ("teeth", "bearing_stiffness"), "gear": ("teeth", "bearing_stiffness"),
            "load": ("torque",)}

DEFAULT_PRESSURE_ANGLE = math.radians(20.0)


def read_tables(data: dict, base_dir: Path | None = None) -> dict[str, dict]:
    """Every value of the file in SI units, by table and key (lists for the harmonic keys)."""
    for table, value in data.items():
        if not isinstance(value, dict):      # a top-level key = value, not a [table]
            where = f"[{table}] must be a table" if table in TABLES else f"unknown top-level key {table}"
            raise ParameterError(f"{where} (= {value!r}): a gear-pair file has only the tables "
                                 f"{', '.join(f'[{t}]' for t in TABLES)} at its top level, no keys; "
                                 "each key belongs in one of them")
        if table not in TABLES:
            raise ParameterError(f"unknown table [{table}] (known: {', '.join(f'[{t}]' for t in TABLES)})")
    out: dict[str, dict] = {}
    for table, keys in TABLES.items():
        given = data.get(table, {})
        out[table] = {}
        for key, value in given.items():
            if key not in keys:
                raise ParameterError(f"unknown key {table}.{key} (known in [{table}]: {', '.join(keys)})")
            out[table][key] = plausible.check_entry(f"{table}.{key}",
                                                    _value(f"{table}.{key}", value, keys[key], base_dir), value)
        for key in REQUIRED.get(table, ()):
            if key not in out[table]:
                raise ParameterError(f"{table}.{key} is missing")
    return out


def _value(key: str, value, kind: str, base_dir: Path | None = None):
    if kind == "path":
        if not isinstance(value, str) or not value:
            raise ParameterError(f"{key} = {value!r}: expected a file name (relative to the gear-pair file)")
        return Path(base_dir or ".") / value
    if kind == "speed" and isinstance(value, (int, float)) and not isinstance(value, bool):
        # A plain number is rad/s, which no one means (9000 would be 85944 rpm) and which no
        # range can tell from rpm (a factor 9.55): a speed must carry its unit.
        raise ParameterError(f"{key} = {value!r}: a speed needs its unit, e.g. '{value!r} rpm' (a plain "
                             f"number would be {value!r} rad/s = {float(value) / plausible.RPM:.6g} rpm)")
    if kind == "count":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{key} = {value!r}: expected a whole number")
        return value
    if kind.endswith(" list"):
        items = value if isinstance(value, list) else [value]
        return tuple(si(key, v, kind[:-5]) for v in items)
    return si(key, value, kind)


def pair_from_mapping(data: dict, base_dir: Path | None = None) -> GearPair:
    """A `GearPair` from the tables of a gear-pair file (as `tomllib` reads it).

    ``base_dir`` is where a relative ``mesh.error_table`` is looked for (the
    file's folder). The pair's ``geometry`` is the `MeshGeometry` when the
    file gives the module and face width, and ``derivation`` says where the
    stiffness, its waveform and the transmission error came from.
    """
    t = read_tables(data, base_dir)
    mesh = t["mesh"]
    alpha = mesh.get("pressure_angle", DEFAULT_PRESSURE_ANGLE)
    if not 0 < alpha < math.radians(45):
        raise ParameterError(f"mesh.pressure_angle = {math.degrees(alpha):g} deg: must be in (0, 45) deg "
                             "(a plain number is in radians: write '20 deg')")
    geom = _geometry(t, alpha)
    bodies = {name: _body(name, t[name], mesh, alpha) for name in ("pinion", "gear")}
    torque = t["load"]["torque"]
    line_load = None
    if geom is not None and torque > 0:      # F_t / b at the reference circle, for ISO's light-load factor
        line_load = torque / (geom.reference_diameter(1) / 2.0) / geom.face_width
    stiffness, stiffness_from = _mesh_stiffness(mesh, geom, line_load, torque)
    for name, b in bodies.items():
        _check_gyration(name, b, t[name], geom, mesh, alpha)
    me = 1.0 / sum(b["base_radius"] ** 2 / b["inertia"] for b in bodies.values())
    wn = math.sqrt(stiffness / me)
    gears = {}
    for name, b in bodies.items():
        damping = _either(t[name], f"{name}.bearing_damping", "bearing_damping", "bearing_damping_ratio",
                          2.0 * b["mass"] * wn)
        gears[name] = Gear(name=name, teeth=b["teeth"], mass=b["mass"], inertia=b["inertia"],
                           base_radius=b["base_radius"], bearing_stiffness=t[name]["bearing_stiffness"],
                           bearing_damping=damping,
                           bearing_clearance=t[name].get("bearing_clearance", 0.0),
                           bearing_preload=t[name].get("bearing_preload", 0.0))
    variation, stiffness_phase, variation_from = _stiffness_variation(mesh, geom)
    error, error_phase, error_from = _error(mesh, geom, bodies["pinion"]["teeth"])
    m = Mesh(stiffness=stiffness, damping=_either(mesh, "mesh.damping", "damping", "damping_ratio", 2.0 * me * wn),
             backlash=half_backlash(mesh, alpha), stiffness_variation=variation, stiffness_phase=stiffness_phase,
             error_amplitude=error, error_phase=error_phase)
    derivation = {"stiffness": stiffness_from, "stiffness_variation": variation_from,
                  "transmission_error": error_from, "line_load_n_per_m": line_load,
                  "pinion": bodies["pinion"]["from"], "gear": bodies["gear"]["from"],
                  "length": "scale.length" if "length" in t["scale"] else "automatic"}
    return GearPair(pinion=gears["pinion"], gear=gears["gear"], mesh=m, torque=torque,
                    speed=t["load"].get("speed"), length=t["scale"].get("length"), geometry=geom,
                    derivation=derivation)


def _check_gyration(name: str, body: dict, given: dict, geom: MeshGeometry | None, mesh: dict,
                    alpha: float) -> None:
    """sqrt(I / m) against the wheel's tip radius (`plausible.check_gyration`)."""
    i = 1 if name == "pinion" else 2
    if geom is not None:
        tip, tip_from = geom.tip_diameter(i) / 2.0, "d_a / 2"
    else:       # a 20-degree standard tooth: r_a = r_b / cos(20 deg) + m, m = 2 r_b / (z cos 20 deg)
        z = body["teeth"]
        tip = body["base_radius"] / math.cos(math.radians(20.0)) * (1.0 + 2.0 / z)
        tip_from = "estimated from the base radius"
    plausible.check_gyration(name, body["mass"], body["inertia"], tip, tip_from,
                             body["from"]["mass"], body["from"]["inertia"])


def _geometry(t: dict, alpha: float) -> MeshGeometry | None:
    """The `MeshGeometry` of the file (None without module or face width; its keys then refused)."""
    mesh = t["mesh"]
    if "module" not in mesh or "face_width" not in mesh:
        given = [f"mesh.{k}" for k in GEOMETRY_KEYS["mesh"] if k in mesh]
        given += [f"{n}.{k}" for n in ("pinion", "gear") for k in GEOMETRY_KEYS["pinion"] if k in t[n]]
        if given:
            raise ParameterError(f"{given[0]} describes the teeth: it needs mesh.module and mesh.face_width")
        return None
    values = dict(teeth1=t["pinion"]["teeth"], teeth2=t["gear"]["teeth"], module=mesh["module"],
                  face_width=mesh["face_width"], pressure_angle=alpha,
                  helix_angle=mesh.get("helix_angle", 0.0),
                  addendum=mesh.get("addendum_coefficient", 1.0), dedendum=mesh.get("dedendum_coefficient", 1.25))
    for i, name in ((1, "pinion"), (2, "gear")):
        gear = t[name]
        values.update({f"shift{i}": gear.get("profile_shift", 0.0), f"tip_diameter{i}": gear.get("tip_diameter"),
                       f"web_thickness{i}": gear.get("web_thickness"), f"rim_thickness{i}": gear.get("rim_thickness"),
                       f"youngs_modulus{i}": gear.get("youngs_modulus", meshstiffness.E_STEEL)})
    try:
        return MeshGeometry(**values)
    except ParameterError as err:        # name the file's key, not the dataclass field
        raise ParameterError(_file_key(str(err))) from None


#: `MeshGeometry` fields in the words of the file.
_FIELD_KEYS = {"teeth1": "pinion.teeth", "teeth2": "gear.teeth", "module": "mesh.module",
               "face_width": "mesh.face_width", "pressure_angle": "mesh.pressure_angle",
               "helix_angle": "mesh.helix_angle", "addendum": "mesh.addendum_coefficient",
               "dedendum": "mesh.dedendum_coefficient"}
for _i, _name in ((1, "pinion"), (2, "gear")):
    _FIELD_KEYS.update({f"shift{_i}": f"{_name}.profile_shift", f"tip_diameter{_i}": f"{_name}.tip_diameter",
                        f"web_thickness{_i}": f"{_name}.web_thickness",
                        f"rim_thickness{_i}": f"{_name}.rim_thickness",
                        f"youngs_modulus{_i}": f"{_name}.youngs_modulus"})


def _file_key(message: str) -> str:
    for field_name, key in sorted(_FIELD_KEYS.items(), key=lambda kv: -len(kv[0])):
        message = re.sub(rf"\b{field_name}\b", key, message)
    return message


def _stiffness_variation(mesh: dict, geom: MeshGeometry | None):
    """alpha_j, phi_j and where they came from: the file's, else the geometry's waveform, else none."""
    if "stiffness_variation" in mesh:
        for key in ("stiffness_harmonics",):
            if key in mesh:
                raise ParameterError(f"mesh.{key}: expands the geometry's waveform, but mesh.stiffness_variation "
                                     "gives the harmonics; give one of them")
        variation = mesh["stiffness_variation"]
        return variation, mesh.get("stiffness_phase", (0.0,) * len(variation)), "mesh.stiffness_variation"
    if "stiffness_phase" in mesh:
        raise ParameterError("mesh.stiffness_phase needs mesh.stiffness_variation")
    if geom is None:
        return (), (), "none (no mesh.stiffness_variation, and no module and face width for the waveform)"
    count = mesh.get("stiffness_harmonics")
    alpha, phi = meshstiffness.stiffness_harmonics(geom, count)
    how = "given" if count is not None else "every omitted one below 1 % of the mean"
    return alpha, phi, f"geometry: {len(alpha)} harmonics of the waveform ({how})"


def _error(mesh: dict, geom: MeshGeometry | None, z1: int):
    """e_j, psi_j (m, rad) and where they came from: harmonics, a table, an ISO 1328 grade, or none."""
    given = [k for k in ("error_amplitude", "error_table", "accuracy_grade") if k in mesh]
    if len(given) > 1:
        raise ParameterError(f"mesh.{given[1]}: the transmission error is given twice (mesh.{given[0]}); "
                             "give one of error_amplitude, error_table, accuracy_grade")
    if "error_phase" in mesh and "error_amplitude" not in mesh:
        raise ParameterError("mesh.error_phase needs mesh.error_amplitude (a table or grade sets the phases)")
    if "error_harmonics" in mesh and "error_table" not in mesh:
        raise ParameterError("mesh.error_harmonics needs mesh.error_table (the number of harmonics fitted)")
    if "error_amplitude" in mesh:
        error = mesh["error_amplitude"]
        return error, mesh.get("error_phase", (math.pi,) * len(error)), "mesh.error_amplitude"
    if "error_table" in mesh:
        path = mesh["error_table"]
        fraction, te = transmission_error.read_table(path, z1)
        if "error_harmonics" in mesh:
            amp, phase, residual = transmission_error.fit_harmonics(fraction, te, mesh["error_harmonics"])
        else:
            amp, phase, residual = transmission_error.default_fit(fraction, te)
        return amp, phase, (f"mesh.error_table {path.name}: {len(te)} samples, {len(amp)} harmonics, "
                            f"fit residual RMS {residual * 1e6:.3g} um")
    if "accuracy_grade" in mesh:
        grade = mesh["accuracy_grade"]
        eps_gamma = meshstiffness.contact_ratio(geom) + meshstiffness.overlap_ratio(geom)
        amp, phase, f = transmission_error.grade_harmonics(
            grade, geom.module, (geom.reference_diameter(1), geom.reference_diameter(2)), eps_gamma)
        return amp, phase, (f"ISO 1328 grade {grade}: f_i' = {f[0] * 1e6:.3g} and {f[1] * 1e6:.3g} um, "
                            f"e_1 = sqrt(f1^2 + f2^2) / 2")
    return (), (), "none"


#: The backlash keys of [mesh] and what each is, as a multiple of the half backlash b_h along the
#: line of action (with alpha the pressure angle): b_h = factor * value.
BACKLASH_KEYS = {"backlash": "the half backlash b_h along the line of action",
                 "total_backlash": "the total backlash along the line of action, 2 b_h",
                 "circumferential_backlash": "the circumferential backlash j_t on the reference circle, "
                                             "2 b_h / cos(alpha)"}


def half_backlash(mesh: dict, alpha: float) -> float:
    """b_h from whichever one of the backlash keys the file gives (0 without one)."""
    given = [k for k in BACKLASH_KEYS if k in mesh]
    if len(given) > 1:
        raise ParameterError(f"mesh: give one of {', '.join(given)} (each is a backlash: "
                             f"{'; '.join(f'{k}: {BACKLASH_KEYS[k]}' for k in given)})")
    if not given:
        return 0.0
    value = mesh[given[0]]
    factor = {"backlash": 1.0, "total_backlash": 0.5, "circumferential_backlash": 0.5 * math.cos(alpha)}
    return plausible.check("mesh.backlash", factor[given[0]] * value, "backlash")


def _either(table: dict, key: str, value_key: str, ratio_key: str, per_ratio: float) -> float:
    """A damping given as a value (N s/m) or as a ratio of ``per_ratio`` (docs/physical.md)."""
    if value_key in table and ratio_key in table:
        raise ParameterError(f"{key}: give {value_key} or {ratio_key}, not both")
    if ratio_key in table:
        if table[ratio_key] < 0:
            raise ParameterError(f"{key}_ratio must be >= 0, got {table[ratio_key]!r}")
        return table[ratio_key] * per_ratio
    return table.get(value_key, 0.0)


def _body(name: str, gear: dict, mesh: dict, alpha: float) -> dict:
    """Teeth, base radius, mass and inertia: given, or from the module, face width and bore."""
    z = gear["teeth"]
    if z < 5:
        raise ParameterError(f"{name}.teeth must be >= 5, got {z}")
    out = {"teeth": z, "from": {}}
    if "base_radius" in gear:
        out["base_radius"] = gear["base_radius"]
        out["from"]["base_radius"] = f"{name}.base_radius"
    else:
        out["from"]["base_radius"] = "involute: m_t z cos(alpha_t) / 2"
        _need(mesh, "module", f"{name}.base_radius")
        module, angle = _transverse(mesh, alpha)
        out["base_radius"] = geometry.base_radius(module, z, angle)
    if "mass" in gear and "inertia" in gear:
        out.update(mass=gear["mass"], inertia=gear["inertia"])
        out["from"].update(mass=f"{name}.mass", inertia=f"{name}.inertia")
        return _positive(name, out)
    what = f"{name}.{'inertia' if 'mass' in gear else 'mass'}"
    _need(mesh, "module", what)
    _need(mesh, "face_width", what)
    diameter = geometry.reference_diameter(_transverse(mesh, alpha)[0], z)
    bore = gear.get("bore", 0.0)
    if not 0 <= bore < diameter:
        raise ParameterError(f"{name}.bore = {bore!r} m: must be below the reference diameter {diameter!r} m")
    mass, inertia = geometry.disc(diameter, bore, mesh["face_width"], gear.get("density", geometry.STEEL_DENSITY))
    out.update(mass=gear.get("mass", mass), inertia=gear.get("inertia", inertia))
    disc = f"solid disc d = {diameter * 1e3:.4g} mm, bore {bore * 1e3:.4g} mm"
    out["from"].update(mass=f"{name}.mass" if "mass" in gear else disc,
                       inertia=f"{name}.inertia" if "inertia" in gear else disc)
    return _positive(name, out)


def _positive(name: str, body: dict) -> dict:
    """The values that w_n is computed from must be checked before it is."""
    for key in ("mass", "inertia", "base_radius"):
        check_value(f"{name}.{key}", body[key], positive=True)
    return body


def _transverse(mesh: dict, alpha: float) -> tuple[float, float]:
    """(m_t, alpha_t): the transverse module and pressure angle (the normal ones for spur teeth)."""
    beta = mesh.get("helix_angle", 0.0)
    return mesh["module"] / math.cos(beta), math.atan(math.tan(alpha) / math.cos(beta))


def _mesh_stiffness(mesh: dict, geom: MeshGeometry | None, line_load: float | None, torque: float):
    if "stiffness" in mesh:
        if "stiffness_per_width" in mesh:
            raise ParameterError("mesh.stiffness: give stiffness or stiffness_per_width, not both")
        check_value("mesh.stiffness", mesh["stiffness"], positive=True)
        return mesh["stiffness"], "mesh.stiffness"
    _need(mesh, "face_width", "mesh.stiffness")
    if "stiffness_per_width" in mesh:
        return mesh["stiffness_per_width"] * mesh["face_width"], "mesh.stiffness_per_width x face_width"
    _need(mesh, "module", "mesh.stiffness")
    eps = meshstiffness.contact_ratio(geom)
    if not eps >= 1.2:
        raise ParameterError(f"mesh.stiffness: the ISO 6336-1 estimate needs a contact ratio >= 1.2, these "
                             f"teeth give {eps:.3f}; give mesh.stiffness")
    if torque == 0:
        raise ParameterError("mesh.stiffness: the ISO 6336-1 estimate depends on the load (light-load "
                             "factor) and load.torque is 0; give mesh.stiffness")
    return meshstiffness.mesh_stiffness(geom, line_load), "ISO 6336-1 c_gamma_alpha x face_width"


def _need(table: dict, key: str, what: str) -> None:
    if key not in table:
        raise ParameterError(f"{what} is missing (give it, or mesh.{key} to compute it; docs/physical.md)")


def read_pair(path) -> GearPair:
    """Read a gear-pair file ([pinion] [gear] [mesh] [load] [scale] tables; docs/physical.md).

    Parameters
    ----------
    path : str or path-like
        The TOML file. Each value is a number in SI units or a string with a
        unit (``"35 mm"``, ``"2e9 N/m"``); missing base radii, masses, inertias
        and the mesh stiffness are computed from the geometry.

    Returns
    -------
    GearPair
        The pair.

    Raises
    ------
    ParameterError
        A missing or unknown key, a value with the wrong unit or outside its
        domain; the message names the key and the value.

    Examples
    --------
    >>> from geardyn import read_pair
    >>> pair = read_pair("examples/pair.toml")
    >>> pair.pinion.teeth, pair.gear.teeth
    (60, 120)
    """
    return pair_from_mapping(read_toml(path, "--gear"), Path(path).parent)


def read_pair_tables(path) -> tuple[GearPair, dict[str, dict]]:
    """The pair and every table of its file in SI units (for values the pair does not keep)."""
    data = read_toml(path, "--gear")
    return pair_from_mapping(data, Path(path).parent), read_tables(data, Path(path).parent)
