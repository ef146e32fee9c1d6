"""A gear train as a piecewise-linear model: assembled from its description (docs/trains.md).

`assemble(train)` turns a `geardyn.physical.trainfile.Train` (SI units) into an
`Assembly`: the generalized coordinates q (each body's rotation and its
translations), the elastic coordinates x = S q - E(tau) (mesh deflections
along their lines of action, including the transmission error, as the pair
model's x5; then the bearing coordinates with a clearance; the other
translations; the shaft twists), the mass, damping and stiffness matrices in
x, the forces and the dimensionless form (tau = w_n t with w_n the stage-1
mesh's natural frequency sqrt(k_m / m_e), lengths over L, Omega the stage-1
mesh frequency over w_n). The rigid rotation of the train (the null vector
phi0 of S) is eliminated by an M-orthogonal right inverse R of S: with
q = R (x + E) + phi0 psi, the equations

    M q'' + S^T Phi(x, x', tau) = F    become    M_x (x'' + E'') + Phi = R^T F,

M_x = R^T M R, and psi'' = 0 decouples (the torques balance). `train_model`
gives the `geardyn.models.Model` of an assembly: its parameter class (one
per train: omega, fm and every clearance by name), whose flat array holds
the matrices, and the generic matrix field `geardyn.models.train_field`,
which reads the sizes too (nx coordinates, Q surfaces) from that array: one
compiled kernel serves every train (`KERNEL`; compiled at install).

The train's period: mesh m runs at rho_m Omega, rho_m a ratio of tooth
numbers; the forcing repeats after N1 stage-1 mesh periods, N1 the least
common multiple of the denominators of rho_m. That is the section period
(the kernel's T); N1 > `MAX_SECTION` is refused.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from geardyn.errors import ParameterError
from geardyn.models import Model, Surface, _excitation, train_field
from geardyn.models.params import GearParams

#: The longest common period accepted, in stage-1 mesh periods (docs/trains.md).
MAX_SECTION = 64
RPM = 2.0 * math.pi / 60.0


@dataclass(frozen=True, eq=False)
class Assembly:
    """The assembled train (see the module docstring); SI matrices and their dimensionless form."""

    train: object
    dofs: tuple[str, ...]          # q: "theta.BODY" or "u.BODY.k"
    coords: tuple[str, ...]        # x
    kinds: tuple[str, ...]         # of each coordinate: "mesh", "bearing", "translation", "shaft"
    S: np.ndarray                  # (nx, nd)
    Mq: np.ndarray                 # (nd, nd)
    phi0: np.ndarray               # (nd,) rigid rotation, input body 1
    R: np.ndarray                  # (nd, nx)
    Mx: np.ndarray
    Cx: np.ndarray
    K0: np.ndarray                 # linear springs (shafts, bearings without clearance)
    surface_stiffness: np.ndarray  # (Q,) N/m: k_m of a mesh, k_b of a bearing
    torque_force: np.ndarray       # (nd,) the input and output torques
    preload_force: np.ndarray      # (nd,) the bearing preloads
    nm: int
    nq: int
    ratios: tuple[Fraction, ...]   # mesh frequency over stage 1's
    section: int                   # N1: stage-1 mesh periods per section period
    orders: tuple[int, ...]        # n_m = rho_m N1
    omega_n: float
    length: float
    scale: np.ndarray              # (nx,) SI units of each coordinate (L, or L / r_ref for a twist)
    mesh_frequency_per_rpm: float  # stage-1 mesh frequency (rad/s) per rpm of the input body
    mesh_speed: tuple[float, ...]  # |phi0| of each mesh's driver (rotation per input rotation)

    @property
    def nx(self) -> int:
        return len(self.coords)

    @property
    def surfaces(self) -> tuple[str, ...]:
        return self.coords[:self.nq]

    @property
    def static_forces(self) -> np.ndarray:
        """R^T F at rest: the force on each coordinate (a mesh's static mesh force, N)."""
        return self.R.T @ (self.torque_force + self.preload_force)

    def omega(self, speed_rpm: float) -> float:
        """Omega (stage 1) at an input speed in rpm."""
        return speed_rpm * self.mesh_frequency_per_rpm / self.omega_n

    def speed_rpm(self, omega: float) -> float:
        return omega * self.omega_n / self.mesh_frequency_per_rpm

    def mean_stiffness(self) -> np.ndarray:
        """K of the mean-stiffness linear system in x (every clearance closed, k_m(tau) = 1)."""
        K = self.K0.copy()
        for q in range(self.nq):
            K[q, q] += self.surface_stiffness[q]
        return K


def _dof_index(bodies):
    dofs, index = [], {}
    for b in bodies:
        index[("theta", b.name)] = len(dofs)
        dofs.append(f"theta.{b.name}")
        for k in range(len(b.translation)):
            index[("u", b.name, k)] = len(dofs)
            dofs.append(f"u.{b.name}.{k}")
    return dofs, index


def rigid_rotation(train) -> dict[str, Fraction]:
    """Each body's rotation per rotation of the input body (exact: ratios of teeth), and the drivers.

    Returns (speeds, drivers): drivers[m] is the gear of mesh m nearer the input.
    """
    speed = {train.input: Fraction(1)}
    drivers = {}
    frontier = [train.input]
    teeth = {b.name: b.teeth for b in train.bodies}
    while frontier:
        nxt = []
        for name in frontier:
            for s in train.shafts:
                for a, b in ((s.a, s.b), (s.b, s.a)):
                    if a == name and b not in speed:
                        speed[b] = speed[a]
                        nxt.append(b)
            for m, mesh in enumerate(train.meshes):
                for a, b in ((mesh.a, mesh.b), (mesh.b, mesh.a)):
                    if a == name and b not in speed:
                        speed[b] = -speed[a] * Fraction(teeth[a], teeth[b])
                        drivers[m] = a
                        nxt.append(b)
        frontier = nxt
    missing = [b.name for b in train.bodies if b.name not in speed]
    if missing:
        raise ParameterError(f"bodies {', '.join(map(repr, missing))} are not connected to the input "
                             f"{train.input!r} by shafts and meshes")
    if len(drivers) != len(train.meshes) or len(train.meshes) + len(train.shafts) != len(train.bodies) - 1:
        raise ParameterError("the shafts and meshes close a loop (a planetary stage, or two paths between "
                             "two bodies): not supported yet (docs/trains.md)")
    return speed, drivers


def assemble(train) -> Assembly:
    """The `Assembly` of a `geardyn.physical.trainfile.Train`."""
    bodies = {b.name: b for b in train.bodies}
    speed, drivers = rigid_rotation(train)
    dofs, index = _dof_index(train.bodies)
    nd = len(dofs)
    rows, names, kinds, scale = [], [], [], []
    L = train.length
    radius = {}
    for mesh in train.meshes:
        for g in (mesh.a, mesh.b):
            radius[g] = mesh.base_radius(bodies[g].teeth)

    def translation_row(body, vector):
        row = np.zeros(nd)
        for k, d in enumerate(body.translation):
            row[index[("u", body.name, k)]] = math.cos(d) * vector[0] + math.sin(d) * vector[1]
        return row

    # meshes: compression along the line of action, positive on the drive side
    for m, mesh in enumerate(train.meshes):
        a = bodies[drivers[m]]
        b = bodies[mesh.b if a.name == mesh.a else mesh.a]
        s = 1.0 if speed[a.name] > 0 else -1.0
        cx, cy = b.position[0] - a.position[0], b.position[1] - a.position[1]
        d = math.hypot(cx, cy)
        cx, cy = cx / d, cy / d
        px, py = -s * cy, s * cx                      # s z x c: the driver's pitch-point velocity
        ca, sa = math.cos(mesh.pressure_angle), math.sin(mesh.pressure_angle)
        n = (ca * px + sa * cx, ca * py + sa * cy)
        row = translation_row(a, n) - translation_row(b, n)
        row[index[("theta", a.name)]] += s * radius[a.name]
        row[index[("theta", b.name)]] += s * radius[b.name]
        rows.append(row)
        names.append(f"mesh.{mesh.name}")
        kinds.append("mesh")
        scale.append(L)
    nm = len(rows)
    bearing_of = {br.body: br for br in train.bearings}
    # bearing coordinates with a clearance (surfaces), then the other translations
    clear, other = [], []
    for b in train.bodies:
        br = bearing_of.get(b.name)
        for k, d in enumerate(b.translation):
            has = br is not None and br.clearance > 0 and abs(math.sin(d - br.clearance_direction)) < 1e-12
            (clear if has else other).append((b, k, br))
    for b, k, br in clear + other:
        row = np.zeros(nd)
        row[index[("u", b.name, k)]] = 1.0
        rows.append(row)
        names.append(f"bearing.{br.name}" if (b, k, br) in clear else f"u.{b.name}.{k}")
        kinds.append("bearing" if (b, k, br) in clear else "translation")
        scale.append(L)
    nq = nm + len(clear)
    r_ref = radius[drivers[0]]
    for sh in train.shafts:
        row = np.zeros(nd)
        row[index[("theta", sh.b)]] = 1.0
        row[index[("theta", sh.a)]] = -1.0
        rows.append(row)
        names.append(f"shaft.{sh.name}")
        kinds.append("shaft")
        scale.append(L / r_ref)
    S = np.array(rows)
    nx = len(rows)
    phi0 = np.zeros(nd)
    for name, v in speed.items():
        phi0[index[("theta", name)]] = float(v)
    if nx != nd - 1 or np.linalg.matrix_rank(S) != nx or np.max(np.abs(S @ phi0)) > 1e-12 * np.max(np.abs(S)):
        raise ParameterError("the train's coordinates do not determine its motion (a loop or a free body)")
    Mq = np.zeros((nd, nd))
    for b in train.bodies:
        Mq[index[("theta", b.name)], index[("theta", b.name)]] = b.inertia
        for k in range(len(b.translation)):
            Mq[index[("u", b.name, k)], index[("u", b.name, k)]] = b.mass
    R0 = np.linalg.pinv(S)
    R = R0 - np.outer(phi0, phi0 @ Mq @ R0) / (phi0 @ Mq @ phi0)
    Mx = R.T @ Mq @ R
    Cx = np.zeros((nx, nx))
    K0 = np.zeros((nx, nx))
    ks = np.zeros(nq)
    for m, mesh in enumerate(train.meshes):
        Cx[m, m] += mesh.damping
        ks[m] = mesh.stiffness
    j = nm
    for _, _, br in clear + other:
        Cx[j, j] += br.damping
        if j < nq:
            ks[j] = br.stiffness
        else:
            K0[j, j] += br.stiffness
        j += 1
    for sh in train.shafts:
        Cx[j, j] += sh.damping
        K0[j, j] += sh.stiffness
        j += 1
    torque = np.zeros(nd)
    i_in, i_out = index[("theta", train.input)], index[("theta", train.output)]
    torque[i_in] = train.torque
    torque[i_out] = -train.torque * phi0[i_in] / phi0[i_out]
    preload = np.zeros(nd)
    for br in train.bearings:
        b = bodies[br.body]
        for k, d in enumerate(b.translation):
            preload[index[("u", b.name, k)]] += br.preload * math.cos(br.preload_direction - d)
    # the reference: stage 1's natural frequency, as the pair's
    m0 = train.meshes[0]
    me0 = 1.0 / sum(radius[g] ** 2 / bodies[g].inertia for g in (m0.a, m0.b))
    wn = math.sqrt(m0.stiffness / me0)
    # the period
    z = {b.name: b.teeth for b in train.bodies}
    rate = [abs(speed[drivers[m]]) * z[drivers[m]] for m in range(nm)]
    ratios = tuple(Fraction(r) / Fraction(rate[0]) for r in rate)
    section = math.lcm(*(r.denominator for r in ratios))
    if section > MAX_SECTION:
        raise ParameterError(
            "the meshes' common period is " f"{section} stage-1 mesh periods (mesh frequency ratios "
            f"{', '.join(str(r) for r in ratios)}), more than {MAX_SECTION}: such a train is not "
            "analysed (choose tooth numbers with a shorter common period; docs/trains.md)")
    orders = tuple(int(r * section) for r in ratios)
    a = Assembly(train=train, dofs=tuple(dofs), coords=tuple(names), kinds=tuple(kinds), S=S, Mq=Mq,
                 phi0=phi0, R=R, Mx=Mx, Cx=Cx, K0=K0, surface_stiffness=ks, torque_force=torque,
                 preload_force=preload, nm=nm, nq=nq, ratios=ratios, section=section, orders=orders,
                 omega_n=wn, length=L, scale=np.array(scale),
                 mesh_frequency_per_rpm=float(rate[0]) * RPM,
                 mesh_speed=tuple(abs(float(speed[drivers[m]])) for m in range(nm)))
    forces = a.static_forces
    for m, mesh in enumerate(train.meshes):
        if not forces[m] > 0:
            raise ParameterError(f"meshes.{mesh.name}: no static mesh force under the input torque "
                                 f"({forces[m]:.3g} N)")
    return a


# -- the dimensionless model ----------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Dimensionless:
    """The dimensionless matrices of an assembly (x' = v, v' = A_x x + A_v v - sum_q G_q ... + c)."""

    Ax: np.ndarray
    Av: np.ndarray
    c_torque: np.ndarray    # at the file's torque; scaled by fm / fm0
    c_preload: np.ndarray
    G: np.ndarray           # (Q, nx)
    fm0: float              # stage 1's static mesh force / (k_m L)
    fm_mesh: np.ndarray     # each mesh's static force / (k_m L)
    clearances: np.ndarray  # (Q,) b_q of the file
    harmonics: tuple[np.ndarray, ...]


def dimensionless(a: Assembly) -> Dimensionless:
    """The matrices in the kernel's time unit N1 / w_n (tau = w_n t / N1; see `train_field`)."""
    w, L = a.omega_n / a.section, a.length
    Minv = np.linalg.inv(a.Mx)
    D = a.scale
    Ax = -(Minv @ a.K0) * D[None, :] / D[:, None] / w ** 2
    Av = -(Minv @ a.Cx) * D[None, :] / D[:, None] / w
    ct = (Minv @ (a.R.T @ a.torque_force)) / D / w ** 2
    cp = (Minv @ (a.R.T @ a.preload_force)) / D / w ** 2
    G = np.array([Minv[:, q] * a.surface_stiffness[q] * L / D / w ** 2 for q in range(a.nq)])
    forces = a.static_forces
    fm_mesh = np.array([forces[m] / (a.surface_stiffness[m] * L) for m in range(a.nm)])
    meshes = a.train.meshes
    bearings = {f"bearing.{br.name}": br for br in a.train.bearings}
    clear = np.array([m.backlash / L for m in meshes]
                     + [bearings[n].clearance / L for n in a.coords[a.nm:a.nq]])
    harm = tuple(_excitation.pack(m.stiffness_variation, m.stiffness_phase,
                                  [e / L for e in m.error_amplitude], m.error_phase) for m in meshes)
    return Dimensionless(Ax, Av, ct, cp, G, float(fm_mesh[0]), fm_mesh, clear, harm)


def clearance_names(a: Assembly) -> tuple[str, ...]:
    """The parameter names of the Q clearances: b_MESH for each mesh, b_BEARING for each bearing."""
    return tuple("b_" + c.split(".", 1)[1] for c in a.coords[:a.nq])


def _pack(self) -> np.ndarray:
    a, d = self.assembly, self.dimensionless
    nx, nm, nq = a.nx, a.nm, a.nq
    head = [self.omega, a.section, self.fm, nx, nm, nq]
    head += [getattr(self, n) for n in clearance_names(a)]
    head += list(a.orders)
    blocks_start = len(head) + nm + 2 * nx * nx + nx + nq * nx
    offsets, pos = [], blocks_start
    for h in d.harmonics:
        offsets.append(pos)
        pos += h.size
    c = d.c_torque * (self.fm / d.fm0) + d.c_preload
    p = np.concatenate([head, offsets, d.Ax.ravel(), d.Av.ravel(), c, d.G.ravel(), *d.harmonics])
    p.setflags(write=False)
    return p


def _post_init(self) -> None:
    for name in ("omega", "fm", *clearance_names(self.assembly)):
        v = getattr(self, name)
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not math.isfinite(v):
            raise ParameterError(f"{name} must be a finite number, got {v!r}")
        object.__setattr__(self, name, float(v))
        if v < 0:
            raise ParameterError(f"{name} must be >= 0, got {v!r}")
    if not self.omega > 0:
        raise ParameterError(f"omega must be > 0, got {self.omega!r}")
    object.__setattr__(self, "_array", _pack(self))


def _as_dict(self) -> dict:
    return {n: getattr(self, n) for n in self.scalar_names}


def _from_mapping(cls, values: dict, base=None):
    known = cls.scalar_names
    for key in values:
        if key not in known:
            raise ParameterError(f"unknown parameter {key!r} (known: {', '.join(known)})")
    return dataclasses.replace(base or cls(), **values)


def params_class(a: Assembly, name: str = "TrainParams") -> type:
    """The frozen, self-checking parameter class of one train: omega, fm and its clearances."""
    d = dimensionless(a)
    speed = a.train.speed
    omega0 = a.omega(speed / RPM) if speed is not None else 1.0
    clear = clearance_names(a)
    fields = [("omega", float, field(default=omega0)), ("fm", float, field(default=d.fm0))]
    fields += [(n, float, field(default=float(v))) for n, v in zip(clear, d.clearances)]
    # the assembly is the class's, not a parameter: init=False keeps it out of the parameters
    fields += [("assembly", object, field(default=a, init=False, repr=False, compare=False)),
               ("dimensionless", object, field(default=d, init=False, repr=False, compare=False)),
               ("_array", object, field(init=False, repr=False, compare=False))]
    ns = {
        "__post_init__": _post_init,
        "__doc__": "Dimensionless parameters of a gear train: omega (stage 1), fm (stage 1's mean "
                   "load; the torques scale with it) and the clearances " + ", ".join(clear) + ".",
        "scalar_names": ("omega", "fm", *clear),
        "period": property(lambda self: 2.0 * math.pi / self.omega,
                           doc="The section period 2 pi / Omega: N1 stage-1 mesh periods, in the "
                               "kernel's time unit N1 / w_n."),
        "trace": property(lambda self: float(np.trace(self.dimensionless.Av))),
        "to_array": lambda self: self._array,
        "replace": lambda self, **changes: dataclasses.replace(self, **changes),
        "as_dict": _as_dict,
        "from_mapping": classmethod(_from_mapping),
        # name = value lines of a TOML file, checked as the pair's (--params)
        "from_toml": classmethod(GearParams.from_toml.__func__),
        "model_of": lambda self: _MODELS[id(a)],
    }
    return dataclasses.make_dataclass(name, fields, frozen=True, eq=True, namespace=ns)


def static_equilibrium(p) -> np.ndarray:
    """Rest under the mean load (k_m = 1, no error): each mesh and bearing on the side its load pushes
    it to (a mesh with no load, on its drive side)."""
    d, a = p.dimensionless, p.assembly
    nx, nq = a.nx, a.nq
    b = np.array([getattr(p, n) for n in clearance_names(a)])
    c = d.c_torque * (p.fm / d.fm0) + d.c_preload
    reg = np.ones(nq)
    x = np.zeros(nx)
    for _ in range(8):
        A = d.Ax.copy()
        rhs = -c.copy()
        for q in range(nq):
            w = abs(reg[q])
            A[:, q] -= d.G[q] * w
            rhs -= d.G[q] * w * reg[q] * b[q]
        x = np.linalg.solve(A, rhs)
        # never region 0: a body resting inside its clearance is put on the side it leans to
        new = np.array([-1.0 if x[q] < 0 else 1.0 for q in range(nq)])
        if np.array_equal(new, reg):
            break
        reg = new
    return np.concatenate([x, np.zeros(nx)])


def census_box(p) -> tuple[np.ndarray, np.ndarray]:
    """The box of initial states of a census (`geardyn.analyses.census.initial_box`), as the pair's.

    Mesh m: x_m in [-(b_m + 4.5 f_m), b_m + 7 f_m] and x_m' in +-5 f_m w_m, with
    f_m its static deflection and w_m = sqrt(k_m / m_e,m) / w_n its own natural
    frequency (1 for stage 1; times N1 in the kernel's time unit). Every other coordinate: the rest state +-5 times
    its static displacement under the torques, and that times its own
    frequency (a bearing's sqrt(k_b / m), a shaft's sqrt(k (1/I_a + 1/I_b)))
    for its rate. For the pair as a train this is the 6-state model's box.
    """
    a, d = p.assembly, p.dimensionless
    nx = a.nx
    eq = static_equilibrium(p)
    rest = static_equilibrium(p.replace(fm=0.0))
    scale = p.fm / d.fm0
    lo, hi = eq.copy(), eq.copy()
    freq = _own_frequencies(a)
    for i in range(nx):
        if i < a.nm:
            f = d.fm_mesh[i] * scale
            b = getattr(p, clearance_names(a)[i])
            lo[i], hi[i] = -(b + 4.5 * f), b + 7 * f
            lo[nx + i], hi[nx + i] = -5 * f * freq[i], 5 * f * freq[i]
            continue
        half = 5 * abs(eq[i] - rest[i]) or 5e-3 * p.fm
        lo[i], hi[i] = eq[i] - half, eq[i] + half
        lo[nx + i], hi[nx + i] = -half * freq[i], half * freq[i]
    return lo, hi


def _own_frequencies(a: Assembly) -> np.ndarray:
    """Each coordinate's own natural frequency in the kernel's time unit N1 / w_n (a mesh's two gears,
    a bearing's body, a shaft)."""
    train, w = a.train, a.omega_n / a.section
    out = np.ones(a.nx)
    bearing = {br.name: br for br in train.bearings}
    held = {br.body: br for br in train.bearings}
    shaft = {s.name: s for s in train.shafts}
    for i, (name, kind) in enumerate(zip(a.coords, a.kinds)):
        what = name.split(".", 1)[1]
        if kind == "mesh":
            m = train.meshes[i]
            me = 1.0 / sum(m.base_radius(train.body(g).teeth) ** 2 / train.body(g).inertia for g in (m.a, m.b))
            out[i] = math.sqrt(m.stiffness / me) / w
        elif kind == "bearing":
            br = bearing[what]
            out[i] = math.sqrt(br.stiffness / train.body(br.body).mass) / w
        elif kind == "translation":
            body = what.rsplit(".", 1)[0]
            out[i] = math.sqrt(held[body].stiffness / train.body(body).mass) / w
        else:
            s = shaft[what]
            out[i] = math.sqrt(s.stiffness * (1 / train.body(s.a).inertia + 1 / train.body(s.b).inertia)) / w
    return out


_MODELS: dict[int, Model] = {}
#: The name of the one compiled kernel of every train (`geardyn.kernel.compiled`).
KERNEL = "train"
#: A small train whose model compiles that kernel at install (``python -m geardyn.kernel``): any
#: train does, the kernel is the same for all.
WARM_UP_TRAIN = {
    "bodies": {"pinion": {"teeth": 20, "mass": "1 kg", "inertia": "1e-3 kg m^2", "position": ["0 mm", "0 mm"]},
               "gear": {"teeth": 40, "mass": "2 kg", "inertia": "8e-3 kg m^2", "position": ["60 mm", "0 mm"]}},
    "meshes": {"mesh": {"gears": ["pinion", "gear"], "module": "2 mm", "face_width": "20 mm",
                        "backlash": "10 um", "stiffness_variation": 0.2, "damping_ratio": 0.05}},
    "load": {"input": "pinion", "output": "gear", "torque": "100 N m"},
    "scale": {"length": "10 um"},
}


def compile_marker(model=None):
    """The file that says the trains' kernel is in the cache for this code (None: no cache). numba
    cannot say whether a call will load or compile; the marker lets a command say which it does."""
    from geardyn.kernel import _cache
    if _cache.CACHE_DIR is None or not _cache.CACHED:
        return None
    return _cache.CACHE_DIR / f"geardyn-{KERNEL}-{_cache.source_stamp()[:16]}.compiled"


@dataclass(frozen=True, eq=False)
class TrainModel(Model):
    """A train's `Model`: named after its description (``train_NXxQ_DIGEST``).

    Every train runs the same compiled kernel, whatever its size (``kernel_name``
    = `KERNEL`: the generic field reads nx and Q from the parameter array); the
    name tells trains apart, so that `geardyn.models.get` (and a map line in a
    forked worker) never takes one train's model for another's.
    """

    kernel_name: str = ""
    source: str = ""        # the train file it was read from, for the commands it prints
    built_from: tuple = ()  # ("geardyn.models.train", (Train, source)): `rebuild` makes it again

    def point_words(self, params) -> list[str]:
        """The options of ``geardyn point`` for these parameters (``--train FILE --omega ... --set ...``)."""
        import shlex
        words = [f"--train={shlex.quote(self.source or 'FILE')}", f"--omega={params.omega!r}"]
        return words + [f"--set={name}={getattr(params, name)!r}" for name in params.scalar_names[1:]]


def train_model(a: Assembly, source: str = "") -> Model:
    """The `Model` of an assembly (one per train; the compiled kernel is every train's)."""
    model = _MODELS.get(id(a))
    if model is not None:
        return model
    nx, nq = a.nx, a.nq
    cls = params_class(a)
    clear = clearance_names(a)
    slots = {"omega": train_field.OMEGA, "fm": train_field.FM}
    slots.update({n: train_field.CLEAR + q for q, n in enumerate(clear)})
    surfaces = tuple(Surface(a.coords[q], q, nx + q, clear[q],
                             "mesh " + a.coords[q][5:] if q < a.nm else "bearing " + a.coords[q][8:])
                     for q in range(nq))
    rng = np.random.default_rng(12345)
    digest = hashlib.sha256(cls().to_array().tobytes() + " ".join(a.coords).encode()).hexdigest()[:10]
    model = TrainModel(
        kernel_name=KERNEL, source=str(source),
        built_from=(__name__, (a.train, str(source))),
        name=f"train_{nx}x{nq}_{digest}",
        description=f"gear train: {a.nm} mesh(es), {nq - a.nm} bearing clearance(s), {nx} coordinates",
        state_names=tuple(a.coords) + tuple(c + "'" for c in a.coords),
        params_class=cls, slots=slots, surfaces=surfaces, contact=0, load="fm",
        exact_sensitivity=("omega", *clear),
        static_equilibrium=static_equilibrium,
        liouville_rate=lambda p: p.trace,
        tangent_seed=tuple(float(v) for v in rng.uniform(-1, 1, 2 * nx)),
        compiled=train_field,
        meshes=tuple(c.split(".", 1)[1] for c in a.coords[:a.nm]),
        descriptions={"omega": "stage 1's mesh frequency over its natural frequency w_n",
                      "fm": "stage 1's static mesh force over k_m L (the torques scale with it)",
                      **{n: f"half clearance of {a.coords[q]} over L" for q, n in enumerate(clear)}},
        census_box=census_box)
    _MODELS[id(a)] = model
    from geardyn import models
    models.register(model)
    return model


def rebuild(description) -> Model:
    """The model of ``description`` = (Train, source), its `TrainModel.built_from`: how a process that
    did not read the train file (a Dask worker) makes the model of a map line."""
    train, source = description
    return load(train, source)


def load(train, source: str = "") -> Model:
    """The model of a `geardyn.physical.trainfile.Train` (assembled, with its parameter class);
    ``source``: the file it came from (the commands the model prints name it)."""
    return train_model(assemble(train), source)


# -- the linear view ---------------------------------------------------------------------

@dataclass(frozen=True)
class Modes:
    """Natural frequencies (Hz) of the mean-stiffness linear system and its mode shapes in q."""

    frequencies: np.ndarray       # (nx,) ascending
    shapes: np.ndarray            # (nd, nx): column k the mode in q, rotations as arc r_b theta
    dofs: tuple[str, ...]


def natural_modes(a: Assembly) -> Modes:
    """Undamped modes of M_x x'' + K x = 0 with the mean stiffness (the rigid rotation excluded)."""
    from scipy.linalg import eigh
    w2, X = eigh(a.mean_stiffness(), a.Mx)
    shapes = (a.R @ X) * display_scale(a)[:, None]
    shapes /= np.abs(shapes).max(axis=0)[None, :]
    for k in range(shapes.shape[1]):
        i = np.argmax(np.abs(shapes[:, k]))
        shapes[:, k] *= np.sign(shapes[i, k])
    return Modes(np.sqrt(np.maximum(w2, 0.0)) / (2 * math.pi), shapes, a.dofs)


def display_scale(a: Assembly) -> np.ndarray:
    """Per dof of q: 1 for a translation, the base radius for a gear's rotation (the stage-1 driver's
    for a disc), so that a mode shape compares metres with metres of arc."""
    train = a.train
    radius = {}
    for mesh in train.meshes:
        for g in (mesh.a, mesh.b):
            radius[g] = mesh.base_radius(train.body(g).teeth)
    ref = radius[train.meshes[0].a]
    return np.array([radius.get(d.split(".")[1], ref) if d.startswith("theta.") else 1.0 for d in a.dofs])


def campbell(a: Assembly, speed_rpm: tuple[float, float], harmonics: int = 2):
    """Resonance speeds: (mode k, mesh m, harmonic j, rpm) where j times mesh m's frequency meets mode k."""
    f = natural_modes(a).frequencies
    out = []
    for m in range(a.nm):
        per_rpm = a.mesh_frequency_per_rpm * float(a.ratios[m]) / (2 * math.pi)   # Hz per rpm
        for j in range(1, harmonics + 1):
            for k, fk in enumerate(f):
                rpm = fk / (j * per_rpm)
                if speed_rpm[0] <= rpm <= speed_rpm[1]:
                    out.append((k, m, j, rpm))
    return sorted(out, key=lambda r: r[3])
