"""Gear trains (docs/trains.md): checked against what cannot be fooled.

- examples/pair_as_train.toml through the train model gives the orbits, multipliers and
  metrics of examples/pair.toml through the 6-state pair model (1e-8);
- a two-stage train with a (nearly) rigid intermediate shaft and a linear, stiff second
  stage reduces to the single-degree-of-freedom pair with the combined inertia;
- the monodromy matrix of an impacting train orbit against finite differences and the
  Liouville determinant, and the exact backlash sensitivity against finite differences;
- the equations of motion written here in SI units in the generalized coordinates (each
  body's rotation and translations), independently of the assembly, integrated with
  scipy, against the train model's orbit and per-mesh forces at three operating points;
- the natural frequencies against scipy.linalg.eigh of the stiffness and mass matrices
  built here in the generalized coordinates.
"""

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

from geardyn.analyses.attractor import find_attractor
from geardyn.analyses.train import mesh_metrics
from geardyn.errors import ParameterError
from geardyn.models import sdof, train as T
from geardyn.numerics.integrate import flow
from geardyn.numerics.metrics import metrics_from_stats
from geardyn.numerics.shooting import shoot
from geardyn.physical.gearfile import read_pair
from geardyn.physical.trainfile import Train, train_from_mapping

EXAMPLES = Path(__file__).parents[1] / "examples"
PAIR_PERM = [4, 0, 2, 5, 1, 3]     # the pair's (x1, x2, x3, x4, x5, x6) in the train's order


def _mapping(name):
    with open(EXAMPLES / name, "rb") as fh:
        return tomllib.load(fh)


@pytest.fixture(scope="module")
def two_stage():
    return T.load(Train.from_toml(EXAMPLES / "two_stage.toml"))


@pytest.mark.parametrize("omega", [1.5, 1.2])
def test_pair_as_train_equals_the_pair(omega):
    gp = read_pair(EXAMPLES / "pair.toml").params().replace(omega=omega)
    model = T.load(Train.from_toml(EXAMPLES / "pair_as_train.toml"))
    tp = model.params_class(omega=omega)
    for name in ("fm", "b_mesh"):
        assert getattr(tp, name) == pytest.approx(getattr(gp, "b" if name == "b_mesh" else name), rel=1e-13)
    pair, train = find_attractor(gp), find_attractor(tp)
    assert pair.period == train.period and pair.label == train.label
    np.testing.assert_allclose(train.state, pair.state[PAIR_PERM], rtol=0, atol=1e-8)
    np.testing.assert_allclose(train.floquet.multipliers, pair.floquet.multipliers, rtol=0, atol=1e-8)
    for key in ("dc1", "dc2", "dlc", "rms", "mean", "contact_min", "contact_max"):
        assert getattr(train.metrics, key) == pytest.approx(getattr(pair.metrics, key), rel=1e-8, abs=1e-12)
    (mm,) = mesh_metrics(tp, train.state, train.period)
    assert mm.kv == pytest.approx(pair.metrics.dlc, rel=1e-8)
    assert (mm.impact, mm.dc1, mm.dc2) == (pair.metrics.impact, pytest.approx(pair.metrics.dc1, rel=1e-10),
                                           pytest.approx(pair.metrics.dc2, abs=1e-12))


def _reduction_train(stiff: float):
    """p1 -- stage 1 (backlash) -- w1 == shaft (stiff) == p2 -- stage 2 (linear, stiff) -- w2."""
    k1 = 6e8
    return {
        "bodies": {"p1": {"teeth": 20, "mass": "2 kg", "inertia": "2e-3 kg m^2", "position": [0, 0]},
                   "w1": {"teeth": 40, "mass": "5 kg", "inertia": "0.01 kg m^2", "position": [0.09, 0]},
                   "p2": {"teeth": 40, "mass": "5 kg", "inertia": "0.012 kg m^2", "position": [0.09, 0]},
                   "w2": {"teeth": 80, "mass": "20 kg", "inertia": "0.1 kg m^2", "position": [0.09, 0.18]}},
        "shafts": {"mid": {"between": ["w1", "p2"], "stiffness": stiff * k1 * 0.0564 ** 2,
                           "damping_ratio": 0.05}},
        "meshes": {"s1": {"gears": ["p1", "w1"], "module": "3 mm", "stiffness": k1, "damping_ratio": 0.05,
                          "backlash": "10 um", "stiffness_variation": 0.2, "error_amplitude": "1.5 um"},
                   "s2": {"gears": ["p2", "w2"], "module": "3 mm", "stiffness": stiff * k1,
                          "damping_ratio": 0.05}},
        "load": {"input": "p1", "output": "w2", "torque": "150 N m"},
        "scale": {"length": "30 um"}}


def test_rigid_shaft_and_linear_stiff_second_stage_reduce_to_one_pair():
    stiff = 1e4
    train = train_from_mapping(_reduction_train(stiff))
    model = T.load(train)
    a = model.params_class().assembly
    m1 = train.meshes[0]
    r1, r2 = m1.base_radius(20), m1.base_radius(40)
    r3, r4 = m1.base_radius(40), m1.base_radius(80)
    i_comb = 0.01 + 0.012 + 0.1 * (r3 / r4) ** 2           # wheel 1, pinion 2 and wheel 2 seen at wheel 1
    me = 1.0 / (r1 ** 2 / 2e-3 + r2 ** 2 / i_comb)
    wn = math.sqrt(m1.stiffness / me)
    L = 30e-6
    scale = a.omega_n / wn                                  # train's tau over the pair's
    omega = 0.9 / scale                                     # the pair's Omega = 0.9: single-sided impacts
    sp = sdof.SdofParams(z33=m1.damping / (2 * me * wn), fm=150 / r1 / (m1.stiffness * L), b=10e-6 / L,
                         omega=0.9, alpha=(0.2,), phi=(0.0,), fah=(1.5e-6 / L,), psi=(math.pi,))
    ref = find_attractor(sp)
    assert ref.period == 1 and ref.metrics.impact == 1
    tp = model.params_class(omega=omega)
    guess = model.static_equilibrium(tp)
    guess[0], guess[a.nx] = ref.state[0], ref.state[1] / scale     # dx/dtau' = scale dx/dtau
    shot = shoot(tp, guess, 1)
    assert shot.success
    assert shot.state[0] == pytest.approx(ref.state[0], rel=2e-4)
    assert shot.state[a.nx] * scale == pytest.approx(ref.state[1], rel=2e-3, abs=2e-4)
    lead = shot.floquet.multipliers[:2]
    np.testing.assert_allclose(np.sort_complex(lead), np.sort_complex(ref.floquet.multipliers), atol=2e-3)
    assert np.all(shot.floquet.moduli[2:] < 0.05)          # the stiff modes die out within a period
    met = metrics_from_stats(tp, flow(tp, shot.state, 1, stats=True).stats)
    for key in ("dc1", "dlc", "contact_min", "contact_max"):
        assert getattr(met, key) == pytest.approx(getattr(ref.metrics, key), rel=2e-3)


def test_monodromy_against_finite_differences_and_liouville(two_stage):
    p = two_stage.params_class(omega=1.3)
    att = find_attractor(p)
    assert att.period == 1 and att.metrics.impact == 1
    fl = flow(p, att.state, 1, monodromy=True, max_events=100)
    assert fl.crossings.total >= 2                           # the orbit crosses the backlash surfaces
    M = fl.monodromy
    assert np.linalg.det(M) == pytest.approx(math.exp(p.trace * p.period), rel=1e-7)
    h = 1e-6
    fd = np.empty_like(M)
    for j in range(len(att.state)):
        e = np.zeros(len(att.state))
        e[j] = h
        fd[:, j] = (flow(p, att.state + e, 1).end - flow(p, att.state - e, 1).end) / (2 * h)
    np.testing.assert_allclose(M, fd, rtol=0, atol=1e-6 * np.abs(M).max())
    d = 1e-6
    for name in ("b_stage1", "omega"):       # the exact sensitivity columns (Omega: every mesh's phase)
        s = flow(p, att.state, 1, sensitivity=name).sensitivity
        fd_s = (flow(p.replace(**{name: getattr(p, name) + d}), att.state, 1).end
                - flow(p.replace(**{name: getattr(p, name) - d}), att.state, 1).end) / (2 * d)
        np.testing.assert_allclose(s, fd_s, rtol=0, atol=1e-6 * np.abs(s).max())


class SITrain:
    """M q'' = F - sum_e s_e Phi_e in SI units, q = each body's rotation and translations.

    Written from the description alone: a mesh's deflection along its line of action
    (driver a turning with sense s: n = cos(alpha) s z x c + sin(alpha) c, c from a to b)
    delta = s r_a theta_a + s r_b theta_b + (u_a - u_b) . n - e(t); its force
    c_m delta' + k_m k(t) f(delta, b); bearings k_b f(u_d, b_b) + c_b u' along each
    translation; shafts k (theta_b - theta_a) + c (...)'.
    """

    def __init__(self, train: Train, drivers: dict, speed_rpm: float):
        self.t = train
        self.idx, n = {}, 0
        for b in train.bodies:
            self.idx[("theta", b.name)] = n
            n += 1
            for k in range(len(b.translation)):
                self.idx[("u", b.name, k)] = n
                n += 1
        self.n = n
        self.M = np.zeros(n)
        for b in train.bodies:
            self.M[self.idx[("theta", b.name)]] = b.inertia
            for k in range(len(b.translation)):
                self.M[self.idx[("u", b.name, k)]] = b.mass
        self.rows, self.mesh_freq = [], []
        w_in = speed_rpm * 2 * math.pi / 60
        speed = {train.input: 1.0}
        for _ in train.bodies:       # rotation per input rotation
            for sh in train.shafts:
                for x, y in ((sh.a, sh.b), (sh.b, sh.a)):
                    if x in speed:
                        speed[y] = speed[x]
            for m in train.meshes:
                for x, y in ((m.a, m.b), (m.b, m.a)):
                    if x in speed:
                        speed[y] = -speed[x] * train.body(x).teeth / train.body(y).teeth
        for m in train.meshes:
            a = train.body(drivers[m.name][0])
            b = train.body(m.b if a.name == m.a else m.a)
            s = drivers[m.name][1]
            c = np.subtract(b.position, a.position)
            c = c / np.linalg.norm(c)
            perp = s * np.array([-c[1], c[0]])
            nvec = math.cos(m.pressure_angle) * perp + math.sin(m.pressure_angle) * c
            row = np.zeros(n)
            row[self.idx[("theta", a.name)]] = s * m.base_radius(a.teeth)
            row[self.idx[("theta", b.name)]] = s * m.base_radius(b.teeth)
            for body, sign in ((a, 1.0), (b, -1.0)):
                for k, d in enumerate(body.translation):
                    row[self.idx[("u", body.name, k)]] += sign * (math.cos(d) * nvec[0] + math.sin(d) * nvec[1])
            self.rows.append(row)
            self.mesh_freq.append(a.teeth * abs(speed[a.name]) * w_in)
        self.F = np.zeros(n)
        i_in, i_out = self.idx[("theta", train.input)], self.idx[("theta", train.output)]
        self.F[i_in] = train.torque
        self.F[i_out] = -train.torque / speed[train.output]
        for br in train.bearings:
            b = train.body(br.body)
            for k, d in enumerate(b.translation):
                self.F[self.idx[("u", b.name, k)]] += br.preload * math.cos(br.preload_direction - d)

    def e(self, m, t, deriv=0):
        mesh = self.t.meshes[m]
        out = 0.0
        for j, (amp, ph) in enumerate(zip(mesh.error_amplitude, mesh.error_phase), 1):
            w = j * self.mesh_freq[m]
            out += amp * w ** deriv * math.cos(w * t + ph + deriv * math.pi / 2)
        return out

    def k(self, m, t):
        mesh = self.t.meshes[m]
        return 1.0 + sum(a * math.cos(j * self.mesh_freq[m] * t + ph)
                         for j, (a, ph) in enumerate(zip(mesh.stiffness_variation, mesh.stiffness_phase), 1))

    def mesh_force(self, m, t, q):
        d = self.rows[m] @ q - self.e(m, t)
        b = self.t.meshes[m].backlash
        return self.t.meshes[m].stiffness * self.k(m, t) * (d - b if d > b else (d + b if d < -b else 0.0))

    def rhs(self, t, y):
        n = self.n
        q, v = y[:n], y[n:]
        f = self.F.copy()
        for m, mesh in enumerate(self.t.meshes):
            fm = mesh.damping * (self.rows[m] @ v - self.e(m, t, 1)) + self.mesh_force(m, t, q)
            f -= self.rows[m] * fm
        for br in self.t.bearings:
            b = self.t.body(br.body)
            for k, d in enumerate(b.translation):
                i = self.idx[("u", b.name, k)]
                u = q[i]
                if br.clearance > 0 and abs(math.sin(d - br.clearance_direction)) < 1e-12:
                    cl = br.clearance
                    u = u - cl if u > cl else (u + cl if u < -cl else 0.0)
                f[i] -= br.stiffness * u + br.damping * v[i]
        for sh in self.t.shafts:
            ia, ib = self.idx[("theta", sh.a)], self.idx[("theta", sh.b)]
            tq = sh.stiffness * (q[ib] - q[ia]) + sh.damping * (v[ib] - v[ia])
            f[ib] -= tq
            f[ia] += tq
        return np.concatenate([v, f / self.M])

    def surfaces(self):
        """(row, clearance) of every switching coordinate: meshes and bearing clearances."""
        out = [(self.rows[m], mesh.backlash, m) for m, mesh in enumerate(self.t.meshes)]
        for br in self.t.bearings:
            if br.clearance > 0:
                b = self.t.body(br.body)
                for k, d in enumerate(b.translation):
                    if abs(math.sin(d - br.clearance_direction)) < 1e-12:
                        row = np.zeros(self.n)
                        row[self.idx[("u", b.name, k)]] = 1.0
                        out.append((row, br.clearance, None))
        return out

    def run(self, y0, t1, scale_q):
        """Integrate [0, t1] with every crossing a terminal event; the end state and each mesh's
        largest elastic force (located on the dense output)."""
        y, t = y0.copy(), 0.0
        peaks = [0.0] * len(self.t.meshes)
        surf = self.surfaces()
        atol = np.concatenate([scale_q, scale_q * 1e4]) * 1e-13
        while t < t1:
            events = []
            for row, cl, m in surf:
                for level in (cl, -cl):
                    def ev(tt, yy, row=row, level=level, m=m):
                        off = self.e(m, tt) if m is not None else 0.0
                        return row @ yy[:self.n] - off - level
                    ev.terminal = True
                    events.append(ev)
            sol = solve_ivp(self.rhs, (t, t1), y, method="DOP853", rtol=1e-12, atol=atol, events=events,
                            dense_output=True)
            assert sol.status >= 0, sol.message
            ts = np.linspace(t, sol.t[-1], 400)
            for m in range(len(peaks)):
                fs = [abs(self.mesh_force(m, tt, sol.sol(tt)[:self.n])) for tt in ts]
                i = int(np.argmax(fs))
                from scipy.optimize import minimize_scalar
                lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
                r = minimize_scalar(lambda tt: -abs(self.mesh_force(m, tt, sol.sol(tt)[:self.n])),
                                    bounds=(lo, hi), method="bounded", options={"xatol": 1e-14})
                peaks[m] = max(peaks[m], fs[i], -r.fun)
            t, y = sol.t[-1], sol.y[:, -1].copy()
            if sol.status == 1:
                t_next = t + 1e-10 * t1
                y = y + (t_next - t) * self.rhs(t, y)
                t = t_next
        return y, peaks


@pytest.mark.parametrize("omega, fm, events", [(0.6, None, 0), (1.3, None, 10), (0.6, 0.05, 8)])
def test_si_equations_in_generalized_coordinates_match_the_train(two_stage, omega, fm, events):
    p = two_stage.params_class(omega=omega) if fm is None else two_stage.params_class(omega=omega, fm=fm)
    a = p.assembly
    train = copy.copy(a.train)
    if fm is not None:   # the torque that gives this fm
        import dataclasses
        train = dataclasses.replace(train, torque=train.torque * fm / p.dimensionless.fm0)
    att = find_attractor(p)
    assert att.period == 1
    assert flow(p, att.state, 1, max_events=100).crossings.total == events
    mm = mesh_metrics(p, att.state, 1)
    si = SITrain(train, {"stage1": ("pinion1", 1.0), "stage2": ("pinion2", -1.0)}, a.speed_rpm(omega))
    wn, L = a.omega_n, a.length
    r_ref = a.train.meshes[0].base_radius(20)
    D = np.array([L if not c.startswith("shaft.") else L / r_ref for c in a.coords])
    # rows of the coordinates, built here from their names (docs/trains.md)
    rows = []
    for c in a.coords:
        kind, name = c.split(".", 1)
        row = np.zeros(si.n)
        if kind == "mesh":
            row = si.rows[[m.name for m in train.meshes].index(name)]
        elif kind == "bearing":
            br = next(b for b in train.bearings if b.name == name)
            body = train.body(br.body)
            k = next(k for k, d in enumerate(body.translation) if abs(math.sin(d - br.clearance_direction)) < 1e-12)
            row[si.idx[("u", body.name, k)]] = 1.0
        elif kind == "u":
            body, k = name.rsplit(".", 1)
            row[si.idx[("u", body, int(k))]] = 1.0
        else:
            sh = next(s for s in train.shafts if s.name == name)
            row[si.idx[("theta", sh.b)]] = 1.0
            row[si.idx[("theta", sh.a)]] = -1.0
        rows.append(row)
    S = np.array(rows)
    nx = len(rows)

    def offsets(t, deriv):
        return np.array([si.e(m, t, deriv) for m in range(a.nm)] + [0.0] * (nx - a.nm))

    tu = a.section / wn                                    # the kernel's time unit N1 / w_n, s
    x, v = att.state[:nx] * D, att.state[nx:] * D / tu
    q0 = np.linalg.lstsq(S, x + offsets(0.0, 0), rcond=None)[0]
    v0 = np.linalg.lstsq(S, v + offsets(0.0, 1), rcond=None)[0]
    T = p.period * tu
    assert T == pytest.approx(2 * math.pi * a.section / si.mesh_freq[0], rel=1e-14)
    scale_q = np.ones(si.n) * 1e-6
    for key, i in si.idx.items():
        if key[0] == "theta":
            scale_q[i] = 1e-6 / r_ref
    y_end, peaks = si.run(np.concatenate([q0, v0]), T, scale_q)
    x_end = (S @ y_end[:si.n] - offsets(T, 0)) / D
    v_end = (S @ y_end[si.n:] - offsets(T, 1)) / (D / tu)
    np.testing.assert_allclose(x_end, att.state[:nx], rtol=0, atol=1e-7)
    np.testing.assert_allclose(v_end, att.state[nx:], rtol=0, atol=1e-7)
    for m in range(a.nm):
        assert peaks[m] == pytest.approx(mm[m].peak_force_n, rel=1e-7)


def test_natural_frequencies_against_a_direct_eigen_solve(two_stage):
    a = two_stage.params_class().assembly
    train = a.train
    si = SITrain(train, {"stage1": ("pinion1", 1.0), "stage2": ("pinion2", -1.0)}, 6000.0)
    K = np.zeros((si.n, si.n))
    for m, mesh in enumerate(train.meshes):
        K += mesh.stiffness * np.outer(si.rows[m], si.rows[m])
    for br in train.bearings:
        b = train.body(br.body)
        for k in range(len(b.translation)):
            i = si.idx[("u", b.name, k)]
            K[i, i] += br.stiffness
    for sh in train.shafts:
        ia, ib = si.idx[("theta", sh.a)], si.idx[("theta", sh.b)]
        K[np.ix_([ia, ib], [ia, ib])] += sh.stiffness * np.array([[1, -1], [-1, 1]])
    w2 = eigh(K, np.diag(si.M), eigvals_only=True)
    assert abs(w2[0]) < 1e-6 * w2[1]                        # the rigid rotation
    direct = np.sqrt(w2[1:]) / (2 * math.pi)
    np.testing.assert_allclose(T.natural_modes(a).frequencies, direct, rtol=1e-9)


def test_the_section_period_is_the_common_period_of_the_meshes(two_stage):
    p = two_stage.params_class(omega=1.0)
    a = p.assembly
    assert a.ratios == (1, T.Fraction(2, 5)) and a.section == 5 and a.orders == (5, 2)
    seconds = p.period * a.section / a.omega_n              # in the kernel's time unit N1 / w_n
    f1 = p.omega * a.omega_n / (2 * math.pi)                # stage 1's mesh frequency, Hz
    assert seconds == pytest.approx(5 / f1, rel=1e-14)       # 5 stage-1 mesh periods
    assert seconds == pytest.approx(2 / (f1 * 2 / 5), rel=1e-14)   # = 2 stage-2 mesh periods


def _refused(data, match):
    with pytest.raises(ParameterError, match=match):
        T.assemble(train_from_mapping(data))


def test_train_file_refusals():
    base = _mapping("two_stage.toml")
    d = copy.deepcopy(base)
    d["meshes"]["stage1"]["colour"] = "red"
    _refused(d, r"unknown key meshes.stage1.colour")
    d = copy.deepcopy(base)
    d["gearbox"] = {}
    _refused(d, r"unknown table \[gearbox\]")
    d = copy.deepcopy(base)
    d["bodies"]["wheel1"]["mass"] = "3 m"
    _refused(d, r"bodies.wheel1.mass = '3 m': expected a mass")
    d = copy.deepcopy(base)      # 20/67 then 24/72: stage 2 runs at 24/67 of stage 1's mesh frequency
    d["bodies"]["wheel1"]["teeth"] = 67
    d["bodies"]["wheel1"]["position"] = ["130.5 mm", "0 mm"]
    d["bodies"]["pinion2"]["position"] = ["130.5 mm", "0 mm"]
    d["bodies"]["wheel2"]["position"] = ["130.5 mm", "192 mm"]
    d["bodies"]["load"]["position"] = ["130.5 mm", "192 mm"]
    _refused(d, r"common period is 67 stage-1 mesh periods .* more than 64")
    d = copy.deepcopy(base)
    d["bodies"]["wheel2"]["position"] = ["120 mm", "200 mm"]
    _refused(d, r"standard centre distance")
    d = copy.deepcopy(base)
    d["bodies"]["load"]["kind"] = "carrier"
    _refused(d, r"planetary stages are not supported yet")
    d = copy.deepcopy(base)
    d["shafts"]["loop"] = {"between": ["motor", "pinion1"], "stiffness": 1e4}
    _refused(d, r"close a loop")
    d = copy.deepcopy(base)
    d["bearings"]["wheel2"]["clearance_direction"] = "45 deg"
    _refused(d, r"clearance_direction = 45 deg: must be one of the translation directions")
    d = copy.deepcopy(base)
    del d["bearings"]["wheel1"]
    _refused(d, r"no bearing holds it")


def test_census_box_of_the_pair_as_a_train_is_the_pairs():
    from geardyn.analyses.census import initial_box
    gp = read_pair(EXAMPLES / "pair.toml").params().replace(omega=1.2)
    tp = T.load(Train.from_toml(EXAMPLES / "pair_as_train.toml")).params_class(omega=1.2)
    (lo, hi), (lt, ht) = initial_box(gp), initial_box(tp)
    np.testing.assert_allclose(lt, lo[PAIR_PERM], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(ht, hi[PAIR_PERM], rtol=1e-13, atol=1e-15)


def test_curves_of_the_pair_as_a_train_are_the_pairs():
    from geardyn.batch.curves import compute_curves
    gp = read_pair(EXAMPLES / "pair.toml").params().replace(omega=1.2)
    tp = T.load(Train.from_toml(EXAMPLES / "pair_as_train.toml")).params_class(omega=1.2)
    box = ((1.1, 1.4), (0.2, 0.35))
    pair = compute_curves(gp, *box, names=("omega", "b"), seeds=2, max_period=2)
    train = compute_curves(tp, *box, names=("omega", "b_mesh"), seeds=2, max_period=2)
    assert list(train["type"].values) == list(pair["type"].values) == ["PD", "PD"]
    for i in range(2):
        k = int(pair["npoints"].values[i])
        assert int(train["npoints"].values[i]) == k
        np.testing.assert_allclose(train["omega"].values[i, :k], pair["omega"].values[i, :k], rtol=1e-8)
        np.testing.assert_allclose(train["b_mesh"].values[i, :k], pair["b"].values[i, :k], rtol=1e-8)
        for j in (0, k - 1):    # the mesh's impact state on the curve, as point measures it
            p = tp.replace(omega=float(train["omega"].values[i, j]), b_mesh=float(train["b_mesh"].values[i, j]))
            (mm,) = mesh_metrics(p, train["state"].values[i, j], int(train["period"].values[i]))
            assert train["mesh_impact"].values[i, j, 0] == mm.impact
    from geardyn.cli.curves import curves_table
    assert "PD (mesh impacting)" in curves_table(train)     # a PD curve of the train names its meshes


def test_trains_of_one_size_share_the_kernel_but_not_the_name():
    from geardyn import models
    base = _mapping("two_stage.toml")
    other = copy.deepcopy(base)
    other["meshes"]["stage2"]["backlash"] = "30 um"
    m1, m2 = (T.load(train_from_mapping(d)) for d in (base, other))
    assert m1.kernel() is m2.kernel() and m1.name != m2.name
    assert models.get(m1.name) is m1 and models.get(m2.name) is m2     # a map line finds its own train
    assert T.load(train_from_mapping(base)).name == m1.name            # the name is the description's


@pytest.mark.parametrize("torque", ["400 N m", "40 N m"])     # 177 and 17.7 N/mm: ISO's light-load factor
def test_the_mesh_stiffness_estimate_is_the_pair_files(torque):
    from geardyn.physical.gearfile import pair_from_mapping
    pair_data, train_data = _mapping("pair.toml"), _mapping("pair_as_train.toml")
    pair_data["load"]["torque"] = train_data["load"]["torque"] = torque
    k_pair = pair_from_mapping(pair_data).mesh.stiffness
    assert train_from_mapping(train_data).meshes[0].stiffness == pytest.approx(k_pair, rel=1e-13)
