"""What a train's orbit means per mesh: impact state, DC1, DC2, peak mesh force, K_v (docs/trains.md).

The kernel's statistics follow one contact surface (stage 1's mesh). For every
mesh, `mesh_metrics` takes the times in each region from the located
crossings of its surfaces x_m = +-b_m (exact, as the kernel's), the
extrema of x_m from the kernel's statistics (located where the rate
vanishes) and the peak elastic mesh force k_m(tau) f(x_m, b_m) from the
dense output: sampled at 64 points per mesh period, then sampled again
finely around the largest sample and refined by a parabola through the top
three (agrees with the kernel's located peak of stage 1 to ~1e-9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances, flow, regions
from geardyn.kernel import layout as KL

#: Samples per mesh period of the first pass for the peak force.
SAMPLES = 64
#: Section periods over which a non-periodic point's per-mesh metrics are taken (point's window too).
WINDOW = 64

#: Per-mesh fields of a train's map line, along the store's ``mesh`` dimension (names and long
#: names in `geardyn.store.schema`): name -> (dtype, value before computing).
MESH_FIELDS = {
    "mesh_impact": (np.int8, -1), "mesh_label": ("<U16", ""), "mesh_dc1": (np.float64, np.nan),
    "mesh_dc2": (np.float64, np.nan), "mesh_dlc": (np.float64, np.nan),
    "mesh_peak_force": (np.float64, np.nan), "mesh_min": (np.float64, np.nan),
    "mesh_max": (np.float64, np.nan),
}
#: Per-mesh fields of a train's census map (``map --census K``), along the ``mesh`` dimension: what
#: the census records for a pair's contact (`geardyn.analyses.census_line`), for each mesh. Per point
#: the worst case over the point's attractors; per attractor (``mesh_att_*``, along ``attractor`` too)
#: its own. name -> (dtype, fill, per attractor).
MESH_CENSUS_FIELDS = {
    "mesh_worst_impact": (np.int64, -1, False), "mesh_worst_dc1": (np.float64, np.nan, False),
    "mesh_worst_dlc": (np.float64, np.nan, False), "mesh_worst_peak_force": (np.float64, np.nan, False),
    "mesh_att_impact": (np.int64, -1, True), "mesh_att_dc1": (np.float64, np.nan, True),
    "mesh_att_dc2": (np.float64, np.nan, True), "mesh_att_dlc": (np.float64, np.nan, True),
    "mesh_att_peak_force": (np.float64, np.nan, True),
}


@dataclass(frozen=True, slots=True)
class MeshMetrics:
    """One mesh over a window: DC1 (apart), DC2 (back-side contact), peak force, K_v = peak / static."""

    name: str
    impact: int
    dc1: float
    dc2: float
    peak: float            # max |k_m(tau) f(x_m, b_m)|, units of k_m L
    static: float          # the static mesh force in the same units (fm of the mesh)
    x_min: float
    x_max: float
    peak_force_n: float    # peak in newtons
    static_force_n: float
    length: float          # L (m): the mesh deflection x_m in metres is L x_m (its DTE)

    @property
    def kv(self) -> float:
        """The dynamic factor: the largest elastic mesh force over the static one."""
        return self.peak / self.static


def _stiffness(params, m: int, tau: np.ndarray) -> np.ndarray:
    """k_m(tau) of mesh m (its harmonic block in the flat array)."""
    a = params.assembly
    p = params.to_array()
    from geardyn.models import train_field as F
    nq, nm = int(p[F.NQ]), int(p[F.NM])
    base = int(p[F.CLEAR + nq + nm + m])
    om = a.orders[m] * p[F.OMEGA]
    k = np.ones_like(tau)
    for j in range(int(p[base])):
        ac, as_ = p[base + 1 + 2 * j], p[base + 2 + 2 * j]
        k += ac * np.cos((j + 1) * om * tau) - as_ * np.sin((j + 1) * om * tau)
    return k


def _force(params, m: int, tau: np.ndarray, x: np.ndarray) -> np.ndarray:
    b = getattr(params, models.of(params).surfaces[m].clearance)
    f = np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))
    return _stiffness(params, m, tau) * f


def mesh_forces(params, tau, x) -> np.ndarray:
    """Each mesh's elastic force k_m(tau) f(x_m, b_m) in newtons along samples (tau, x) of the
    train's states: (meshes, samples), negative in back-side contact."""
    a = params.assembly
    tau, x = np.asarray(tau, float), np.asarray(x, float)
    return np.array([_force(params, m, tau, x[:, m]) * a.surface_stiffness[m] * a.length
                     for m in range(a.nm)])


def mesh_metrics(params, x0, periods: int = 1, tol: Tolerances = DEFAULT_TOL) -> tuple[MeshMetrics, ...]:
    """Per-mesh metrics of the trajectory from section point x0 over ``periods`` section periods."""
    a = params.assembly
    T = params.period * periods
    n_samples = SAMPLES * max(a.orders) * periods + 1
    t = np.linspace(0.0, T, n_samples)
    fl = flow(params, x0, periods, stats=True, t_eval=t, max_events=200_000, tol=tol).raise_on_failure()
    if fl.crossings.total > len(fl.crossings.time):
        raise RuntimeError("too many crossings to time every mesh: shorten the window")
    reg0 = regions(params, x0)
    d = params.dimensionless
    out = []
    for m in range(a.nm):
        # times in each region from the located crossings of this mesh's surfaces
        times = {-1: 0.0, 0: 0.0, 1: 0.0}
        r, last = reg0[m], 0.0
        sel = fl.crossings.clearance == m
        for tc, after in zip(fl.crossings.time[sel], fl.crossings.after[sel]):
            times[r] += tc - last
            r, last = int(after), tc
        times[r] += T - last
        force = np.abs(_force(params, m, t, fl.x[:, m]))
        i = int(np.argmax(force))
        h = t[1] - t[0]
        lo, hi = max(t[i] - h, 0.0), min(t[i] + h, T)
        tf = np.linspace(lo, hi, 129)
        fine = flow(params, x0, periods, t_eval=tf, tol=tol).raise_on_failure()
        ff = np.abs(_force(params, m, tf, fine.x[:, m]))
        j = int(np.argmax(ff))
        peak = ff[j]
        if 0 < j < len(tf) - 1 and ff[j - 1] > 0 and ff[j + 1] > 0:
            y0, y1, y2 = ff[j - 1], ff[j], ff[j + 1]
            den = y0 - 2 * y1 + y2
            if den < 0:
                peak = y1 - (y2 - y0) ** 2 / (8 * den)
        static = float(d.fm_mesh[m] * params.fm / d.fm0)
        impact = 2 if times[-1] > 0 else (1 if times[0] > 0 else 0)
        unit = a.surface_stiffness[m] * a.length
        out.append(MeshMetrics(
            name=a.coords[m].split(".", 1)[1], impact=impact, dc1=times[0] / T, dc2=times[-1] / T,
            peak=float(peak), static=static,
            x_min=float(fl.stats[KL.extremum_slot(m, "min")]),
            x_max=float(fl.stats[KL.extremum_slot(m, "max")]),
            peak_force_n=float(peak * unit), static_force_n=static * unit, length=a.length))
    return tuple(out)


def mesh_line(line_params, out: dict, options) -> dict:
    """The per-mesh fields (`MESH_FIELDS`, each (points, meshes)) of a computed map line ``out``.

    Each point whose status is ok is integrated again from its stored section
    point: over its period when periodic, over ``min(options.window, WINDOW)``
    section periods otherwise (as ``geardyn point`` does). A point whose mesh
    metrics fail keeps NaN and its line's status says why (a failure is a value).
    """
    from geardyn.errors import GeardynError
    from geardyn.numerics.metrics import label
    from geardyn.status import Status

    n, nm = len(line_params), len(models.of(line_params[0]).meshes)
    fields = {k: np.full((n, nm), fill, dtype=dtype) for k, (dtype, fill) in MESH_FIELDS.items()}
    for i, p in enumerate(line_params):
        if out["status"][i] != Status.OK.code:
            continue
        period = int(out["period"][i])
        try:
            metrics = mesh_metrics(p, out["state"][i], period or min(options.window, WINDOW))
        except (GeardynError, RuntimeError) as exc:
            out["status"][i], out["message"][i] = Status.FAILED.code, f"failed: per-mesh metrics: {exc}"
            continue
        for m, mm in enumerate(metrics):
            fields["mesh_impact"][i, m] = mm.impact
            fields["mesh_label"][i, m] = label(mm.impact, period or out["motion"][i])
            fields["mesh_dc1"][i, m], fields["mesh_dc2"][i, m] = mm.dc1, mm.dc2
            fields["mesh_dlc"][i, m], fields["mesh_peak_force"][i, m] = mm.kv, mm.peak_force_n
            fields["mesh_min"][i, m], fields["mesh_max"][i, m] = mm.x_min, mm.x_max
    return fields


def mesh_variables(shape: tuple, nm: int, max_attractors: int = 0) -> dict:
    """The per-mesh variables of a map store of ``shape`` (sweep, y, x), filled: name -> (extra
    dimensions, values); the census ones (`MESH_CENSUS_FIELDS`) when ``max_attractors`` > 0."""
    out = {k: (("mesh",), np.full((*shape, nm), fill, dtype=dtype)) for k, (dtype, fill) in MESH_FIELDS.items()}
    if max_attractors:
        for k, (dtype, fill, per_attractor) in MESH_CENSUS_FIELDS.items():
            extra = ("attractor", "mesh") if per_attractor else ("mesh",)
            size = (max_attractors, nm) if per_attractor else (nm,)
            out[k] = (extra, np.full((*shape, *size), fill, dtype=dtype))
    return out


def mesh_census(censuses, out: dict, options) -> dict:
    """The per-mesh census fields (`MESH_CENSUS_FIELDS`) of a census line: ``censuses`` the census of
    each point (`geardyn.analyses.census.census`, in the line's order), ``out`` the line's fields.

    Each attractor of a point (in the census's order, as ``att_*``) is integrated again from its
    section point, over its period when periodic and over ``min(options.window, WINDOW)`` section
    periods otherwise, and measured per mesh by `mesh_metrics`; the worst case of each mesh is over the
    point's attractors. A point whose attractor cannot be measured keeps its fill values and its
    status says why (a failure is a value).
    """
    from geardyn.analyses.attractor import PERIODIC
    from geardyn.errors import GeardynError
    from geardyn.status import Status

    n = len(censuses)
    nm = len(models.of(censuses[0].params).meshes) if n else 0
    k_max = out["att_motion"].shape[1]
    fields = {k: np.full((n, k_max, nm) if per else (n, nm), fill, dtype=dtype)
              for k, (dtype, fill, per) in MESH_CENSUS_FIELDS.items()}
    for i, c in enumerate(censuses):
        members = c.members[:k_max]
        try:
            metrics = [mesh_metrics(c.params, m.attractor.state, m.attractor.period
                                    if m.attractor.kind == PERIODIC else min(options.window, WINDOW))
                       for m in members]
        except (GeardynError, RuntimeError) as exc:
            out["status"][i], out["message"][i] = Status.FAILED.code, f"failed: per-mesh census metrics: {exc}"
            continue
        for a, per_mesh in enumerate(metrics):
            for m, mm in enumerate(per_mesh):
                fields["mesh_att_impact"][i, a, m] = mm.impact
                fields["mesh_att_dc1"][i, a, m], fields["mesh_att_dc2"][i, a, m] = mm.dc1, mm.dc2
                fields["mesh_att_dlc"][i, a, m], fields["mesh_att_peak_force"][i, a, m] = mm.kv, mm.peak_force_n
        if metrics:
            for name, att in (("impact", "mesh_att_impact"), ("dc1", "mesh_att_dc1"), ("dlc", "mesh_att_dlc"),
                              ("peak_force", "mesh_att_peak_force")):
                fields[f"mesh_worst_{name}"][i] = fields[att][i, :len(metrics)].max(axis=0)
    return fields


def branch_meshes(diagram) -> dict:
    """The per-mesh fields (`MESH_FIELDS`, each (points, meshes)) of every point of a diagram's
    branches, the branches one after the other (the order of the diagram's ``point`` dimension)."""
    from geardyn.numerics.metrics import label

    points = [(b.period, p) for b in diagram.branches for p in b.points]
    nm = len(models.of(diagram.params).meshes)
    fields = {k: np.full((len(points), nm), fill, dtype=dtype) for k, (dtype, fill) in MESH_FIELDS.items()}
    for i, (period, pt) in enumerate(points):
        params = diagram.params.replace(**{diagram.parameter: pt.lam})
        for m, mm in enumerate(mesh_metrics(params, pt.x, period)):
            fields["mesh_impact"][i, m] = mm.impact
            fields["mesh_label"][i, m] = label(mm.impact, period)
            fields["mesh_dc1"][i, m], fields["mesh_dc2"][i, m] = mm.dc1, mm.dc2
            fields["mesh_dlc"][i, m], fields["mesh_peak_force"][i, m] = mm.kv, mm.peak_force_n
            fields["mesh_min"][i, m], fields["mesh_max"][i, m] = mm.x_min, mm.x_max
    return fields


def mesh_records(metrics) -> list[dict]:
    return [{"mesh": mm.name, "impact": mm.impact, "dc1": mm.dc1, "dc2": mm.dc2, "kv": mm.kv,
             "peak_force_n": mm.peak_force_n, "static_force_n": mm.static_force_n,
             "x_min": mm.x_min, "x_max": mm.x_max, "dte_min_m": mm.x_min * mm.length,
             "dte_max_m": mm.x_max * mm.length} for mm in metrics]


def mesh_table(metrics) -> str:
    lines = ["  per mesh         impact    DC1        DC2        peak force (N)   static (N)   K_v"]
    for mm in metrics:
        lines.append(f"    {mm.name:14s} {mm.impact:d}         {mm.dc1:.6f}   {mm.dc2:.6f}   "
                     f"{mm.peak_force_n:12.6g}     {mm.static_force_n:10.6g}   {mm.kv:.6f}")
    return "\n".join(lines)


def modes_table(a, modes, count: int | None = None) -> str:
    """Natural frequencies and the largest entries of each mode shape, in words."""
    lines = ["  natural frequencies of the mean-stiffness linear system (rigid rotation excluded)",
             "    mode   frequency (Hz)   largest motions (shape normalised to 1)"]
    k_max = len(modes.frequencies) if count is None else min(count, len(modes.frequencies))
    for k in range(k_max):
        col = modes.shapes[:, k]
        top = np.argsort(-np.abs(col))[:3]
        words = ", ".join(f"{_dof_words(modes.dofs[i], a)} {col[i]:+.3f}" for i in top if abs(col[i]) > 1e-3)
        lines.append(f"    {k + 1:4d}   {modes.frequencies[k]:14.6g}   {words}")
    return "\n".join(lines)


def _dof_words(dof: str, a) -> str:
    kind, body, *rest = dof.split(".")
    if kind == "theta":
        return f"rot {body}"
    direction = a.train.body(body).translation[int(rest[0])]
    return f"{body} @{math.degrees(direction):g}deg"
