"""A real gear pair in SI units, and its map onto the dimensionless model.

`GearPair` (frozen, self-checking) holds the pinion and gear (`Gear`), the
mesh (`Mesh`), the pinion torque, an optional pinion speed and the length
scale L, every value in SI units. `geardyn.physical.gearfile.read_pair` reads the
[pinion] [gear] [mesh] [load] [scale] file of docs/physical.md, with values
as SI numbers or unit strings, and the optional geometry helpers of
`geardyn.physical.geometry`. `GearPair.params` gives the dimensionless `GearParams`
and `GearPair.scales` the `Scales` that map results back to metres, newtons,
rpm and Hz; `GearPair.with_params` is the inverse map.

The non-dimensionalisation (docs/physical.md): m_e = 1 / (r1^2/I1 + r2^2/I2),
w_n = sqrt(k_m / m_e), tau = w_n t, lengths over L, forces over k_m L, and
Omega = w_h / w_n with w_h = z1 2 pi n1 / 60.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from geardyn.errors import ParameterError
from geardyn.models.params import GearParams
from geardyn.physical import plausible

#: Dimensionless values beyond these are refused as a units slip (docs/physical.md).
OMEGA_MAX = 10.0
RATIO_MAX = 100.0

#: rad/s of pinion speed per rpm.
RPM = 2.0 * math.pi / 60.0


@dataclass(frozen=True, slots=True)
class Gear:
    """One wheel on its bearing, SI units.

    ``bearing_preload`` is F_b of docs/physical.md (the pinion's acts in -y1,
    the gear's in +y2); ``bearing_clearance`` is the half clearance b_b.
    """

    name: str
    teeth: int
    mass: float
    inertia: float
    base_radius: float
    bearing_stiffness: float
    bearing_damping: float = 0.0
    bearing_clearance: float = 0.0
    bearing_preload: float = 0.0

    def __post_init__(self):
        if isinstance(self.teeth, bool) or int(self.teeth) != self.teeth or self.teeth < 5:
            raise ParameterError(f"{self.name}.teeth must be a whole number >= 5, got {self.teeth!r}")
        object.__setattr__(self, "teeth", int(self.teeth))
        for key in ("mass", "inertia", "base_radius"):
            check_value(f"{self.name}.{key}", getattr(self, key), positive=True)
        for key in ("bearing_stiffness", "bearing_damping", "bearing_clearance"):
            check_value(f"{self.name}.{key}", getattr(self, key))
        check_value(f"{self.name}.bearing_preload", self.bearing_preload, signed=True)


@dataclass(frozen=True, slots=True)
class Mesh:
    """The tooth mesh, SI units; harmonic j is entry j-1 of each tuple.

    ``backlash`` is the half backlash b_h along the line of action;
    ``stiffness`` the mean mesh stiffness k_m, modulated by
    1 + sum_j stiffness_variation_j cos(j w_h t + stiffness_phase_j); the
    static transmission error is sum_j error_amplitude_j cos(j w_h t + error_phase_j).
    """

    stiffness: float
    damping: float = 0.0
    backlash: float = 0.0
    stiffness_variation: tuple[float, ...] = ()
    stiffness_phase: tuple[float, ...] = ()
    error_amplitude: tuple[float, ...] = ()
    error_phase: tuple[float, ...] = ()

    def __post_init__(self):
        check_value("mesh.stiffness", self.stiffness, positive=True)
        check_value("mesh.damping", self.damping)
        check_value("mesh.backlash", self.backlash)
        for amp, phase in (("stiffness_variation", "stiffness_phase"), ("error_amplitude", "error_phase")):
            for key in (amp, phase):
                object.__setattr__(self, key, tuple(float(v) for v in getattr(self, key)))
                for v in getattr(self, key):
                    check_value(f"mesh.{key}", v, signed=key != amp)
            if len(getattr(self, amp)) != len(getattr(self, phase)):
                raise ParameterError(f"mesh.{amp} and mesh.{phase} need one entry per harmonic, got "
                                     f"{list(getattr(self, amp))} and {list(getattr(self, phase))}")
        if sum(self.stiffness_variation) >= 1:
            raise ParameterError("mesh.stiffness_variation: the amplitudes must add up to less than 1 "
                                 f"(the stiffness must stay positive), got {list(self.stiffness_variation)}")


@dataclass(frozen=True, slots=True)
class Scales:
    """The units of the dimensionless model, and the maps of results back to SI.

    omega_n (rad/s) = sqrt(k_m / m_e); time (s) = 1 / omega_n; length (m) = L;
    force (N) = k_m L; mesh_frequency_per_rpm (rad/s per rpm) = z1 2 pi / 60.
    """

    omega_n: float
    length: float
    force: float
    mesh_frequency_per_rpm: float

    @property
    def time(self) -> float:
        """The time unit 1 / omega_n (s)."""
        return 1.0 / self.omega_n

    def omega(self, speed_rpm: float) -> float:
        """Frequency ratio Omega of a pinion speed in rpm."""
        return speed_rpm * self.mesh_frequency_per_rpm / self.omega_n

    def speed_rpm(self, omega: float) -> float:
        """Pinion speed (rpm) at frequency ratio ``omega``."""
        return omega * self.omega_n / self.mesh_frequency_per_rpm

    def mesh_frequency_hz(self, omega: float) -> float:
        """Mesh frequency (Hz) at frequency ratio ``omega``."""
        return omega * self.omega_n / (2.0 * math.pi)

    def as_dict(self) -> dict:
        """The scales by name, in SI units."""
        return {"omega_n": self.omega_n, "length": self.length, "time": self.time,
                "force": self.force, "mesh_frequency_per_rpm": self.mesh_frequency_per_rpm}


@dataclass(frozen=True, slots=True)
class GearPair:
    """A spur gear pair in SI units, and the dimensionless model it gives (docs/physical.md).

    Usually read from a file with `read_pair`. The non-dimensionalisation uses the
    equivalent mass of the mesh, its natural frequency ``omega_n`` and the length
    scale; ``params`` gives the `GearParams` at a speed and ``scales`` the factors
    that map results back to metres, newtons and rpm.

    Parameters
    ----------
    pinion, gear : Gear
        Teeth, mass, inertia, base radius, bearing stiffness, damping and preload.
    mesh : Mesh
        Mesh stiffness and its variation, damping, backlash, transmission error.
    torque : float
        Torque on the pinion (N m).
    speed : float or None
        Pinion speed in rad/s (None: not given).
    length : float or None
        The length scale L (m); None takes the static mesh deflection F_m / k_m
        (so that fm = 1), which needs a torque > 0.
    geometry : MeshGeometry or None
        The tooth geometry `geardyn.physical.gearfile` read (contact ratio, ISO
        factors); it describes the pair and takes no part in its map.
    derivation : dict or None
        Where the file's derived values came from.

    See Also
    --------
    read_pair : a pair from its TOML file.

    Examples
    --------
    >>> import math
    >>> from geardyn import read_pair
    >>> pair = read_pair("examples/pair.toml")
    >>> round(pair.scales().omega_n / (2 * math.pi), 2)        # natural frequency, Hz
    2990.18
    >>> round(pair.params(speed_rpm=3439).omega, 4), round(pair.params().b, 4)
    (1.1501, 0.2857)
    """

    pinion: Gear
    gear: Gear
    mesh: Mesh
    torque: float
    speed: float | None = None
    length: float | None = None
    geometry: object | None = dataclasses.field(default=None, compare=False)
    derivation: dict | None = dataclasses.field(default=None, compare=False)

    def __post_init__(self):
        check_value("load.torque", self.torque)
        if self.speed is not None:
            check_value("load.speed", self.speed, positive=True)
        if self.length is None:
            object.__setattr__(self, "length", automatic_length(self.static_force, self.mesh)[0])
        check_value("scale.length", self.length, positive=True)

    def _refuse_implausible(self, speed_key: str, speed: float | None) -> None:
        """Refuse a load the teeth cannot carry and a speed no gear runs at (`geardyn.physical.plausible`).

        Only for a pair of real teeth: one read from a file (``derivation``) or with a ``geometry``;
        a pair built by hand may be in any system of units. The module is the geometry's, else
        estimated from the pinion's base radius and teeth.
        """
        g = self.geometry
        if g is not None:
            module, module_from = g.module, "mesh.module"
            width, r1, where = g.face_width, g.reference_diameter(1) / 2.0, "reference radius d1 / 2"
        elif self.derivation is not None:
            module = plausible.estimated_module(self.pinion.base_radius, self.pinion.teeth)
            module_from, width = "estimated as 2 r_b1 / (z1 cos 20 deg)", None
            r1, where = self.pinion.base_radius, "base radius r_b1"
        else:
            return
        plausible.check_load(self.torque, self.static_force, self.mesh.stiffness, module, face_width=width,
                             reference_radius=None if width is None else r1, module_from=module_from)
        if speed is not None:
            plausible.check_pitch_line_velocity(speed_key, speed, r1, where)

    # -- derived quantities -----------------------------------------------------
    @property
    def equivalent_mass(self) -> float:
        """m_e = 1 / (r1^2/I1 + r2^2/I2), kg: the mass of the relative (DTE) coordinate."""
        p, g = self.pinion, self.gear
        return 1.0 / (p.base_radius ** 2 / p.inertia + g.base_radius ** 2 / g.inertia)

    @property
    def omega_n(self) -> float:
        """w_n = sqrt(k_m / m_e), rad/s."""
        return math.sqrt(self.mesh.stiffness / self.equivalent_mass)

    @property
    def static_force(self) -> float:
        """F_m = T1 / r1, N: the static mesh force."""
        return self.torque / self.pinion.base_radius

    def scales(self) -> Scales:
        """The factors from the dimensionless model to SI units (`Scales`)."""
        return Scales(omega_n=self.omega_n, length=self.length, force=self.mesh.stiffness * self.length,
                      mesh_frequency_per_rpm=self.pinion.teeth * RPM)

    def replace(self, **changes) -> GearPair:
        """A copy with ``changes`` applied."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """Every value in SI units (JSON-ready; harmonics as lists)."""
        out = {f.name: dataclasses.asdict(getattr(self, f.name)) if f.name in ("pinion", "gear", "mesh")
               else getattr(self, f.name) for f in dataclasses.fields(self)
               if f.name not in ("geometry", "derivation")}
        for part in ("pinion", "gear"):
            out[part].pop("name")
        out["mesh"] = {k: list(v) if isinstance(v, tuple) else v for k, v in out["mesh"].items()}
        return out

    @classmethod
    def from_dict(cls, d: dict) -> GearPair:
        """The pair of `as_dict`'s values (a map store's ``gear`` attribute): the same SI values and
        scales, without the tooth geometry and derivation that `as_dict` leaves out."""
        return cls(pinion=Gear(name="pinion", **d["pinion"]), gear=Gear(name="gear", **d["gear"]),
                   mesh=Mesh(**d["mesh"]), torque=d["torque"], speed=d["speed"], length=d["length"])

    # -- the map onto the dimensionless model -----------------------------------
    def params(self, speed_rpm: float | None = None, base: GearParams | None = None) -> GearParams:
        """The dimensionless parameters at ``speed_rpm`` (default: ``speed``; else base's omega).

        Absurd values (Omega outside (0, 10), a length over 100 L, a force
        over 100 k_m L) are refused naming the physical input; so are, for a
        pair read from a file, a static deflection over 0.1 module, a nominal
        root stress F_t / (b m_n) over 1000 N/mm^2 and a pitch-line velocity
        over 200 m/s (`geardyn.physical.plausible`).
        """
        p, g, m, L = self.pinion, self.gear, self.mesh, self.length
        wn, me = self.omega_n, self.equivalent_mass
        z33 = m.damping / (2.0 * me * wn)
        values = dict(
            z11=p.bearing_damping / (2.0 * p.mass * wn), z22=g.bearing_damping / (2.0 * g.mass * wn),
            z13=m.damping / (2.0 * p.mass * wn), z23=m.damping / (2.0 * g.mass * wn), z33=z33,
            k11=p.bearing_stiffness / (p.mass * wn ** 2), k22=g.bearing_stiffness / (g.mass * wn ** 2),
            k13=me / p.mass, k23=me / g.mass,
            fm=self.static_force / (m.stiffness * L),
            fb1=p.bearing_preload / (p.mass * L * wn ** 2), fb2=g.bearing_preload / (g.mass * L * wn ** 2),
            b1=p.bearing_clearance / L, b2=g.bearing_clearance / L, b=m.backlash / L,
            alpha=m.stiffness_variation, phi=m.stiffness_phase,
            fah=tuple(e / L for e in m.error_amplitude), psi=m.error_phase)
        speed_key = "load.speed"
        if speed_rpm is not None:
            check_value("--speed-rpm", speed_rpm, positive=True)
            speed_key, values["omega"] = "--speed-rpm", self.scales().omega(speed_rpm)
        elif self.speed is not None:
            values["omega"] = self.scales().omega(self.speed / RPM)
        _refuse_absurd(values, speed_key, self.scales())
        self._refuse_implausible(speed_key, speed_rpm * RPM if speed_rpm is not None else self.speed)
        return (base or GearParams()).replace(**values)

    def with_params(self, params: GearParams, omega_n: float | None = None) -> GearPair:
        """The pair whose `params` are ``params``: the inverse map.

        Keeps this pair's bodies (teeth, masses, inertias, base radii) and
        length scale; the mesh stiffness follows from ``omega_n`` (default:
        this pair's), every other value from ``params``, the speed from
        ``params.omega``. Parameters that no pair with these bodies has
        (k13 != m_e/m1, or mesh damping terms with z13 != k13 z33) are refused.
        """
        wn = self.omega_n if omega_n is None else float(omega_n)
        me, L, q = self.equivalent_mass, self.length, params
        k_m = me * wn ** 2
        c_m = 2.0 * q.z33 * me * wn
        for name, want in (("k13", me / self.pinion.mass), ("k23", me / self.gear.mass),
                           ("z13", q.z33 * me / self.pinion.mass), ("z23", q.z33 * me / self.gear.mass)):
            if not math.isclose(getattr(q, name), want, rel_tol=1e-9, abs_tol=1e-15):
                raise ParameterError(f"{name} = {getattr(q, name)!r} has no pair with these bodies: it "
                                     f"must be {want!r} (docs/physical.md)")

        def body(gear: Gear, z, k, fb, b) -> Gear:
            return dataclasses.replace(gear, bearing_damping=2.0 * z * gear.mass * wn,
                                       bearing_stiffness=k * gear.mass * wn ** 2,
                                       bearing_preload=fb * gear.mass * L * wn ** 2, bearing_clearance=b * L)

        mesh = Mesh(stiffness=k_m, damping=c_m, backlash=q.b * L, stiffness_variation=q.alpha,
                    stiffness_phase=q.phi, error_amplitude=tuple(e * L for e in q.fah), error_phase=q.psi)
        return GearPair(pinion=body(self.pinion, q.z11, q.k11, q.fb1, q.b1),
                        gear=body(self.gear, q.z22, q.k22, q.fb2, q.b2), mesh=mesh,
                        torque=q.fm * k_m * L * self.pinion.base_radius,
                        speed=q.omega * wn / self.pinion.teeth, length=L, geometry=self.geometry)


def automatic_length(static_force: float, mesh: Mesh) -> tuple[float, str]:
    """(L, why) for a file without [scale]: the static deflection, else the backlash, else the TE.

    L = F_m / k_m makes fm = 1 and the states of order one whatever the
    pair's size (docs/physical.md section 3). Without load, the half
    backlash, else the largest transmission-error harmonic, is the length
    the motion is measured against; with none of the three L is refused.
    """
    if static_force != 0:
        return abs(static_force) / mesh.stiffness, "the static mesh deflection F_m / k_m"
    if mesh.backlash > 0:
        return mesh.backlash, "the half backlash (no load)"
    if any(e > 0 for e in mesh.error_amplitude):
        return max(mesh.error_amplitude), "the largest transmission-error harmonic (no load, no backlash)"
    raise ParameterError("scale.length: give a length scale: with load.torque 0, no backlash and no "
                         "transmission error there is no length to measure the motion against")


def check_value(key: str, value, positive: bool = False, signed: bool = False) -> None:
    """Refuse a non-finite value, a value <= 0 (``positive``) or < 0 (unless ``signed``), naming ``key``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{key} must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise ParameterError(f"{key} must be > 0, got {value!r}")
    if not signed and value < 0:
        raise ParameterError(f"{key} must be >= 0, got {value!r}")


#: Which physical input each checked dimensionless value comes from.
_SOURCES = {"b": "mesh.backlash", "b1": "pinion.bearing_clearance", "b2": "gear.bearing_clearance",
            "fm": "load.torque", "fb1": "pinion.bearing_preload", "fb2": "gear.bearing_preload"}


def _refuse_absurd(values: dict, speed_key: str, scales: Scales) -> None:
    if "omega" in values and not 0 < values["omega"] < OMEGA_MAX:
        raise ParameterError(
            f"{speed_key}: the speed gives Omega = {values['omega']:.6g} (mesh frequency "
            f"{scales.mesh_frequency_hz(values['omega']):.6g} Hz over the natural frequency "
            f"{scales.omega_n / (2 * math.pi):.6g} Hz), outside (0, {OMEGA_MAX:g}): check the speed, "
            "the mesh stiffness and the inertias")
    checks = [(name, values[name], key) for name, key in _SOURCES.items()]
    checks += [("fah", v, "mesh.error_amplitude") for v in values["fah"]]
    for name, v, key in checks:
        if abs(v) > RATIO_MAX:
            raise ParameterError(
                f"{key}: gives {name} = {v:.6g} > {RATIO_MAX:g}, in units of the length scale "
                f"L = {scales.length:.6g} m (a units slip? else set a larger [scale] length)")
