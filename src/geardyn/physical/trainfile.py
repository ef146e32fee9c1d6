"""The gear-train file (docs/trains.md): bodies, shafts, bearings, meshes, load, scale, in SI units.

`Train` (frozen, self-checking) holds the description in SI units; `read_train`
reads a TOML file into it, every value a number in SI units or a string with
a unit (`geardyn.physical.units`); unknown tables and keys are refused naming them. The
assembly into a piecewise-linear model is `geardyn.models.train`.

The mesh stiffness and the transmission error come from `mesh_stiffness` and
the file's harmonics, as for the pair file (ISO 6336-1 in `geardyn.physical.geometry`):
the one place to switch to another estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from geardyn.physical import geometry, meshstiffness
from geardyn.errors import ParameterError
from geardyn.physical.gearfile import _value
from geardyn.physical.gearpair import check_value

BODY_KEYS = {"kind": "text", "teeth": "count", "mass": "mass", "inertia": "inertia",
             "position": "length list", "translation": "angle list"}
SHAFT_KEYS = {"between": "text list", "stiffness": "torsional_stiffness", "damping": "torsional_damping",
              "damping_ratio": "ratio"}
BEARING_KEYS = {"body": "text", "on": "text", "stiffness": "stiffness", "damping": "damping",
                "damping_ratio": "ratio", "preload": "force", "preload_direction": "angle",
                "clearance": "length", "clearance_direction": "angle"}
MESH_KEYS = {"gears": "text list", "module": "length", "pressure_angle": "angle", "face_width": "length",
             "stiffness": "stiffness", "stiffness_per_width": "stiffness_per_width",
             "stiffness_variation": "ratio list", "stiffness_phase": "angle list",
             "damping": "damping", "damping_ratio": "ratio", "backlash": "length",
             "error_amplitude": "length list", "error_phase": "angle list"}
NAMED = {"bodies": BODY_KEYS, "shafts": SHAFT_KEYS, "bearings": BEARING_KEYS, "meshes": MESH_KEYS}
PLAIN = {"load": {"input": "text", "output": "text", "torque": "torque", "speed": "speed"},
         "scale": {"length": "length"}}
KINDS = ("gear", "disc")
#: Reserved for the planetary stage (docs/trains.md): refused with that reason today.
PLANETARY_KINDS = ("ring", "carrier", "planet", "sun")


@dataclass(frozen=True, slots=True)
class Body:
    """A rigid body turning about its axis at ``position``; optional translations along ``translation``."""

    name: str
    kind: str
    mass: float
    inertia: float
    position: tuple[float, float]
    translation: tuple[float, ...]     # directions (rad from the x axis) of its translational dofs
    teeth: int | None = None


@dataclass(frozen=True, slots=True)
class Shaft:
    """A torsional spring and damper between two coaxial bodies."""

    name: str
    a: str
    b: str
    stiffness: float
    damping: float


@dataclass(frozen=True, slots=True)
class Bearing:
    """Supports a body's translations: isotropic stiffness and damping, a preload, a clearance."""

    name: str
    body: str
    stiffness: float
    damping: float
    preload: float = 0.0
    preload_direction: float = 0.0
    clearance: float = 0.0
    clearance_direction: float | None = None


@dataclass(frozen=True, slots=True)
class TrainMesh:
    """A spur mesh between two gears; harmonic j is entry j-1 of each tuple (as `gearpair.Mesh`)."""

    name: str
    a: str
    b: str
    module: float
    pressure_angle: float
    stiffness: float
    damping: float
    backlash: float
    stiffness_variation: tuple[float, ...] = ()
    stiffness_phase: tuple[float, ...] = ()
    error_amplitude: tuple[float, ...] = ()
    error_phase: tuple[float, ...] = ()

    def base_radius(self, teeth: int) -> float:
        return geometry.base_radius(self.module, teeth, self.pressure_angle)


@dataclass(frozen=True, slots=True)
class Train:
    """A gear train in SI units: the tables of the file, checked (see docs/trains.md).

    Mesh 0 (the first in the file) is stage 1: Omega refers to it.
    ``torque`` acts on ``input``; the output torque balances it.
    """

    bodies: tuple[Body, ...]
    shafts: tuple[Shaft, ...]
    bearings: tuple[Bearing, ...]
    meshes: tuple[TrainMesh, ...]
    input: str
    output: str
    torque: float
    length: float
    speed: float | None = None

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise ParameterError(f"no body named {name!r} (bodies: {', '.join(b.name for b in self.bodies)})")

    @classmethod
    def from_toml(cls, path: str | Path, option: str = "--train") -> Train:
        from geardyn.models.params import read_toml
        return train_from_mapping(read_toml(path, option))


def is_train_file(data: dict) -> bool:
    """A file with [bodies.*] tables is a train file (a pair file has [pinion] and [gear])."""
    return "bodies" in data


def mesh_stiffness(table: dict, key: str, z1: int, z2: int, alpha: float, pinion_torque: float | None = None) -> float:
    """Mean mesh stiffness k_m in N/m: given, per face width, or ISO 6336-1 from the geometry.

    The estimate is the pair file's (`geardyn.physical.meshstiffness`: c_gamma_alpha b of a
    standard solid steel spur mesh, z1 the pinion, with ISO's light-load factor from the
    line load F_t / b of ``pinion_torque`` at the pinion's reference circle).
    """
    if "stiffness" in table:
        if "stiffness_per_width" in table:
            raise ParameterError(f"{key}.stiffness: give stiffness or stiffness_per_width, not both")
        check_value(f"{key}.stiffness", table["stiffness"], positive=True)
        return table["stiffness"]
    if "face_width" not in table:
        raise ParameterError(f"{key}.stiffness is missing (give it, or {key}.face_width to compute it)")
    check_value(f"{key}.face_width", table["face_width"], positive=True)
    if "stiffness_per_width" in table:
        return table["stiffness_per_width"] * table["face_width"]
    g = meshstiffness.MeshGeometry(teeth1=z1, teeth2=z2, module=table["module"],
                                   face_width=table["face_width"], pressure_angle=alpha)
    eps = meshstiffness.contact_ratio(g)
    if not eps >= 1.2:
        raise ParameterError(f"{key}.stiffness: the ISO 6336-1 estimate needs a contact ratio >= 1.2, "
                             f"these teeth give {eps:.3f}; give {key}.stiffness")
    line_load = None if pinion_torque is None else pinion_torque / (table["module"] * z1 / 2.0) / table["face_width"]
    return meshstiffness.mesh_stiffness(g, line_load)


def default_length(mesh: TrainMesh, static_force: float | None) -> float:
    """L without [scale] length: the static mesh deflection F_m / k_m of stage 1 (the first mesh).

    The pair file's rule (`geardyn.physical.gearpair.automatic_length`): F_m is the input torque
    carried to the mesh's pinion, over its base radius. Refused, saying what to give, when the
    input torque does not reach stage 1 through the file's shafts and meshes.
    """
    if static_force is None or static_force <= 0:
        raise ParameterError(
            f"scale.length is missing and cannot be defaulted: the input torque does not reach stage 1 "
            f"(meshes.{mesh.name}) through the shafts and meshes, so its static deflection F_m / k_m is "
            "unknown; give [scale] length = a few static mesh deflections, e.g. '35 um'")
    return static_force / mesh.stiffness


def _read(where: str, table, keys: dict) -> dict:
    if not isinstance(table, dict):
        raise ParameterError(f"{where} must be a table, got {table!r}")
    out = {}
    for key, value in table.items():
        if key not in keys:
            raise ParameterError(f"unknown key {where}.{key} (known: {', '.join(keys)})")
        kind = keys[key]
        if kind == "text":
            if not isinstance(value, str):
                raise ParameterError(f"{where}.{key} = {value!r}: expected a name (a string)")
            out[key] = value
        elif kind == "text list":
            if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
                raise ParameterError(f"{where}.{key} = {value!r}: expected a list of names")
            out[key] = tuple(value)
        else:
            out[key] = _value(f"{where}.{key}", value, kind)
    return out


def _damping(t: dict, where: str, per_ratio: float) -> float:
    if "damping" in t and "damping_ratio" in t:
        raise ParameterError(f"{where}: give damping or damping_ratio, not both")
    if "damping_ratio" in t:
        check_value(f"{where}.damping_ratio", t["damping_ratio"])
        return t["damping_ratio"] * per_ratio
    value = t.get("damping", 0.0)
    check_value(f"{where}.damping", value)
    return value


def _need(t: dict, where: str, *keys) -> None:
    for key in keys:
        if key not in t:
            raise ParameterError(f"{where}.{key} is missing")


def train_from_mapping(data: dict) -> Train:
    """A `Train` from the tables of a train file (as `tomllib` reads it)."""
    for table, value in data.items():
        if table not in NAMED and table not in PLAIN:
            raise ParameterError(f"unknown table [{table}] (known: {', '.join([*NAMED, *PLAIN])})")
        if not isinstance(value, dict):
            raise ParameterError(f"[{table}] must be a table, got {value!r}")
    named = {t: {name: _read(f"{t}.{name}", v, NAMED[t]) for name, v in data.get(t, {}).items()}
             for t in NAMED}
    plain = {t: _read(t, data.get(t, {}), PLAIN[t]) for t in PLAIN}
    if not named["bodies"]:
        raise ParameterError("a train file needs [bodies.NAME] tables")
    if not named["meshes"]:
        raise ParameterError("a train needs at least one [meshes.NAME] table")
    meshes_raw = named["meshes"]
    # -- meshes first: the gears' base radii come from their meshes
    radius: dict[str, float] = {}
    meshes_pre = []
    for name, t in meshes_raw.items():
        where = f"meshes.{name}"
        _need(t, where, "gears", "module")
        if len(t["gears"]) != 2 or t["gears"][0] == t["gears"][1]:
            raise ParameterError(f"{where}.gears = {list(t['gears'])}: expected two different gears")
        alpha = t.get("pressure_angle", math.radians(20.0))
        if not 0 < alpha < math.radians(45):
            raise ParameterError(f"{where}.pressure_angle = {math.degrees(alpha):g} deg: must be in "
                                 "(0, 45) deg (a plain number is in radians: write '20 deg')")
        check_value(f"{where}.module", t["module"], positive=True)
        meshes_pre.append((name, t, alpha))
    bodies = []
    for name, t in named["bodies"].items():
        where = f"bodies.{name}"
        kind = t.get("kind", "gear" if "teeth" in t else "disc")
        if kind in PLANETARY_KINDS:
            raise ParameterError(f"{where}.kind = {kind!r}: planetary stages are not supported yet "
                                 "(docs/trains.md says what they need)")
        if kind not in KINDS:
            raise ParameterError(f"{where}.kind = {kind!r}: expected one of {', '.join(KINDS)}")
        _need(t, where, "mass", "inertia")
        check_value(f"{where}.mass", t["mass"], positive=True)
        check_value(f"{where}.inertia", t["inertia"], positive=True)
        teeth = t.get("teeth")
        if kind == "gear":
            _need(t, where, "teeth")
            if teeth < 5:
                raise ParameterError(f"{where}.teeth must be >= 5, got {teeth}")
        elif teeth is not None:
            raise ParameterError(f"{where}.teeth: a disc has no teeth (give kind = 'gear')")
        position = t.get("position", (0.0, 0.0))
        if len(position) != 2:
            raise ParameterError(f"{where}.position = {list(position)}: expected [x, y]")
        translation = t.get("translation", ())
        if len(translation) > 2:
            raise ParameterError(f"{where}.translation: at most two directions in the plane, got "
                                 f"{len(translation)}")
        if len(translation) == 2 and abs(math.cos(translation[0] - translation[1])) > 1e-12:
            raise ParameterError(f"{where}.translation: the two directions must be perpendicular, got "
                                 f"{math.degrees(translation[0]):g} and {math.degrees(translation[1]):g} deg")
        bodies.append(Body(name, kind, t["mass"], t["inertia"], tuple(position), tuple(translation),
                           teeth))
    by_name = {b.name: b for b in bodies}
    load = plain["load"]
    _need(load, "load", "input", "output", "torque")
    for key in ("input", "output"):
        if load[key] not in by_name:
            raise ParameterError(f"load.{key} = {load[key]!r}: no such body "
                                 f"(bodies: {', '.join(by_name)})")
    if load["input"] == load["output"]:
        raise ParameterError("load.input and load.output must be different bodies")
    check_value("load.torque", load["torque"], positive=True)
    if "speed" in load:
        check_value("load.speed", load["speed"], positive=True)
    # -- each gear's turns per turn of the input (for the line loads of the stiffness estimate)
    teeth = {b.name: b.teeth for b in bodies}
    turn = {load["input"]: 1.0}
    for _ in bodies:
        for t in named["shafts"].values():
            pair = t.get("between", ())
            for x, y in (tuple(pair), tuple(pair)[::-1]) if len(pair) == 2 else ():
                if x in turn and y in teeth and y not in turn:
                    turn[y] = turn[x]
        for t in meshes_raw.values():
            pair = t["gears"]
            for x, y in ((pair[0], pair[1]), (pair[1], pair[0])):
                if x in turn and y not in turn and teeth.get(x) and teeth.get(y):
                    turn[y] = turn[x] * teeth[x] / teeth[y]
    # -- meshes
    meshes = []
    static_force = {}       # F_m = T / r_b of each mesh's pinion (None: no torque path from the input)
    for name, t, alpha in meshes_pre:
        where = f"meshes.{name}"
        for g in t["gears"]:
            if g not in by_name:
                raise ParameterError(f"{where}.gears: no body named {g!r}")
            if by_name[g].kind != "gear":
                raise ParameterError(f"{where}.gears: {g!r} is a {by_name[g].kind}, not a gear")
        ga, gb = (by_name[g] for g in t["gears"])
        for g in (ga, gb):
            r = geometry.base_radius(t["module"], g.teeth, alpha)
            if g.name in radius and not math.isclose(radius[g.name], r, rel_tol=1e-9):
                raise ParameterError(f"{where}: gear {g.name!r} has base radius {radius[g.name]:.6g} m in "
                                     f"another mesh and {r:.6g} m in this one (module or pressure angle)")
            radius[g.name] = r
        centre = math.dist(ga.position, gb.position)
        want = t["module"] * (ga.teeth + gb.teeth) / 2.0
        if not math.isclose(centre, want, rel_tol=1e-3):
            raise ParameterError(
                f"{where}: the positions of {ga.name!r} and {gb.name!r} are {centre * 1e3:.6g} mm apart, "
                f"the standard centre distance m (z1 + z2) / 2 is {want * 1e3:.6g} mm (profile shift is "
                "not supported)")
        small, large = sorted((ga, gb), key=lambda g: g.teeth)       # ISO's z1 is the pinion
        turns = turn.get(small.name)
        stiffness = mesh_stiffness(t, where, small.teeth, large.teeth, alpha,
                                   load["torque"] / turns if turns else None)
        ra, rb = geometry.base_radius(t["module"], ga.teeth, alpha), geometry.base_radius(t["module"], gb.teeth, alpha)
        static_force[name] = (load["torque"] / turns / geometry.base_radius(t["module"], small.teeth, alpha)
                              if turns else None)
        me = 1.0 / (ra ** 2 / ga.inertia + rb ** 2 / gb.inertia)
        variation = t.get("stiffness_variation", ())
        error = t.get("error_amplitude", ())
        phase_k = t.get("stiffness_phase", (0.0,) * len(variation))
        phase_e = t.get("error_phase", (math.pi,) * len(error))
        for amp, ph, what in ((variation, phase_k, "stiffness"), (error, phase_e, "error")):
            if len(amp) != len(ph):
                raise ParameterError(f"{where}: {what} amplitudes and phases need one entry per harmonic, "
                                     f"got {len(amp)} and {len(ph)}")
        for v in (*variation, *error):
            check_value(f"{where} harmonic amplitude", v)
        if sum(variation) >= 1:
            raise ParameterError(f"{where}.stiffness_variation: the amplitudes must add up to less than 1, "
                                 f"got {list(variation)}")
        backlash = t.get("backlash", 0.0)
        check_value(f"{where}.backlash", backlash)
        meshes.append(TrainMesh(name, ga.name, gb.name, t["module"], alpha, stiffness,
                                _damping(t, where, 2.0 * me * math.sqrt(stiffness / me)), backlash,
                                tuple(variation), tuple(phase_k), tuple(error), tuple(phase_e)))
    # the reference frequency of the bearing damping ratios: stage 1's, as in the pair file
    m0 = meshes[0]
    me0 = 1.0 / sum(m0.base_radius(by_name[g].teeth) ** 2 / by_name[g].inertia for g in (m0.a, m0.b))
    wn0 = math.sqrt(m0.stiffness / me0)
    for b in bodies:
        if b.kind == "gear" and b.name not in radius:
            raise ParameterError(f"bodies.{b.name}: a gear in no mesh (give kind = 'disc')")
    # -- shafts
    shafts = []
    for name, t in named["shafts"].items():
        where = f"shafts.{name}"
        _need(t, where, "between", "stiffness")
        if len(t["between"]) != 2 or t["between"][0] == t["between"][1]:
            raise ParameterError(f"{where}.between = {list(t['between'])}: expected two different bodies")
        for g in t["between"]:
            if g not in by_name:
                raise ParameterError(f"{where}.between: no body named {g!r}")
        a, b = (by_name[g] for g in t["between"])
        if math.dist(a.position, b.position) > 1e-9:
            raise ParameterError(f"{where}: {a.name!r} and {b.name!r} are not coaxial (positions differ)")
        check_value(f"{where}.stiffness", t["stiffness"], positive=True)
        ieq = a.inertia * b.inertia / (a.inertia + b.inertia)
        shafts.append(Shaft(name, a.name, b.name, t["stiffness"],
                            _damping(t, where, 2.0 * math.sqrt(t["stiffness"] * ieq))))
    # -- bearings
    bearings = []
    held = set()
    for name, t in named["bearings"].items():
        where = f"bearings.{name}"
        _need(t, where, "body", "stiffness")
        if t.get("on", "ground") != "ground":
            raise ParameterError(f"{where}.on = {t['on']!r}: only bearings on the ground (the housing) are "
                                 "supported yet (a bearing on a carrier is the planetary stage's)")
        if t["body"] not in by_name:
            raise ParameterError(f"{where}.body: no body named {t['body']!r}")
        body = by_name[t["body"]]
        if not body.translation:
            raise ParameterError(f"{where}: body {body.name!r} has no translation (give bodies.{body.name}."
                                 "translation, the directions its bearing lets it move in)")
        if body.name in held:
            raise ParameterError(f"{where}: body {body.name!r} has another bearing already")
        held.add(body.name)
        check_value(f"{where}.stiffness", t["stiffness"], positive=True)
        clearance = t.get("clearance", 0.0)
        check_value(f"{where}.clearance", clearance)
        direction = t.get("clearance_direction")
        if clearance > 0:
            if direction is None:
                raise ParameterError(f"{where}.clearance_direction is missing (a clearance acts along one "
                                     "of the body's translation directions)")
            if not any(abs(math.sin(direction - d)) < 1e-12 and math.cos(direction - d) > 0
                       for d in body.translation):
                raise ParameterError(
                    f"{where}.clearance_direction = {math.degrees(direction):g} deg: must be one of the "
                    f"translation directions of {body.name!r} "
                    f"({', '.join(f'{math.degrees(d):g} deg' for d in body.translation)})")
        preload = t.get("preload", 0.0)
        check_value(f"{where}.preload", preload)
        bearings.append(Bearing(name, body.name, t["stiffness"], _damping(t, where, 2.0 * body.mass * wn0),
                                preload, t.get("preload_direction", -math.pi / 2), clearance,
                                direction if clearance > 0 else None))
    for b in bodies:
        if b.translation and b.name not in held:
            raise ParameterError(f"bodies.{b.name}: translates along {len(b.translation)} direction(s) "
                                 "but no bearing holds it (add a [bearings.NAME] with body = "
                                 f"{b.name!r})")
    length = plain["scale"].get("length")
    if length is None:      # the pair file's rule: the static mesh deflection F_m / k_m, of stage 1
        length = default_length(meshes[0], static_force[meshes[0].name])
    check_value("scale.length", length, positive=True)
    return Train(tuple(bodies), tuple(shafts), tuple(bearings), tuple(meshes), load["input"],
                 load["output"], load["torque"], length, load.get("speed"))
