"""What happens at one pixel of a map: the orbit computed again from the stored state.

Every map point keeps ``state`` (the section point of a periodic attractor,
the last section point of a non-periodic one). A periodic pixel is shot
again from it with its stored period (Newton converges in a step or two, so
the orbit, its multipliers and its metrics are exact, not read off the
store); a non-periodic one gets a fresh statistics window and Lyapunov
exponent from there. Failures are values: `PixelOrbit.message` says what
went wrong and the page shows it.

No Panel, HoloViews or Bokeh here: the page calls these in a worker thread.
"""

from __future__ import annotations

import dataclasses
import io
import json
import shlex
from dataclasses import dataclass

import numpy as np

from geardyn.analyses.attractor import PERIODIC, Attractor, find_attractor, periodic_attractor, static_equilibrium
from geardyn import models
from geardyn.errors import GeardynError
from geardyn.explore.store import Units, grid, line_parameter, nice, pixel_parameters, units
from geardyn.numerics.integrate import flow
from geardyn.numerics.shooting import shoot
from geardyn.status import Status
from geardyn.analyses.sweep import MapOptions

#: Periods of the time history shown for non-periodic motion.
SHOWN_PERIODS = 12
#: Samples per forcing period of the time history.
SAMPLES_PER_PERIOD = 200


@dataclass(frozen=True, slots=True)
class Pixel:
    """One grid point of a map store and what the store says about it."""

    sweep: str
    where: dict             # the grid coordinates of the point, e.g. {"b": 0.1, "omega": 1.5}
    params: object          # the model's parameters (the store's model)
    options: MapOptions
    stored: dict            # every map variable at the point by name (``state``: a (6,) array)
    units: Units | None = None     # a --gear store's physical units

    def where_rows(self) -> list[tuple[str, str]]:
        """The point's coordinates as table rows: rpm and µm first for a --gear store."""
        words = {"speed_rpm": "speed (rpm)", "backlash_um": "half backlash (µm)",
                 "torque_nm": "torque (N m)"}
        phys = [(words[name], f"{self.stored[name]:.6g}") for name in words if name in self.stored]
        return phys + [(name, f"{value:.6g}") for name, value in self.where.items()]

    def where_words(self) -> str:
        """The point in a status line: "3500 rpm, 8.5 µm (Omega = 1.2, b = 0.24)" or "b = 0.1, omega = 1.4"."""
        plain = ", ".join(f"{k} = {v:.6g}" for k, v in self.where.items())
        units = {"speed_rpm": "rpm", "backlash_um": "µm", "torque_nm": "N m"}
        phys = [f"{self.stored[n]:.6g} {u}" for n, u in units.items() if n in self.stored]
        return f"{', '.join(phys)} ({plain})" if phys else plain

    @property
    def state(self) -> np.ndarray | None:
        x = self.stored.get("state")
        return None if x is None or not np.all(np.isfinite(x)) else np.asarray(x, float)


def mesh_force(params, t: np.ndarray, x: np.ndarray) -> np.ndarray | None:
    """The contact force k(tau) f(x_c, b) of the model along samples (t, x) (dimensionless: over the
    mesh stiffness times the length scale, so that max |force| / load is the DLC), or None for a
    model whose stiffness is not k = 1 + sum_j alpha_j cos(j Omega tau + phi_j) (a train)."""
    if not (hasattr(params, "alpha") and hasattr(params, "phi")):
        return None
    from geardyn.analyses.runup import dead_zone, stiffness

    model = models.of(params)
    k = stiffness(params, params.omega * np.asarray(t, float))
    return k * dead_zone(np.asarray(x)[:, model.contact_component], float(getattr(params, model.contact_clearance)))


def store_model(ds) -> models.Model:
    """The model of a map store (its ``model`` attribute; stores from before it: gear6)."""
    return models.get(ds.attrs.get("model", "gear6"))


def store_params(ds):
    """The fixed parameters of a map store (every one but the axes), of the store's model."""
    return store_model(ds).params_class.from_mapping(json.loads(ds.attrs.get("params", "{}")))


def store_options(ds) -> MapOptions:
    """The map options of a store; names this version does not know are ignored."""
    known = {f.name for f in dataclasses.fields(MapOptions)}
    given = json.loads(ds.attrs.get("options", "{}"))
    return MapOptions(**{k: v for k, v in given.items() if k in known})


def pixel(ds, sweep: str, y: float, x: float) -> Pixel:
    """The grid point of ``ds`` nearest (y, x) (e.g. b, omega) in ``sweep``."""
    where, values = pixel_parameters(ds, sweep, y, x)
    at = ds.sel(sweep=sweep).sel(where)
    stored = {}
    for name, var in at.data_vars.items():
        if var.dims == ("component",):
            stored[name] = var.values.astype(float)
        elif var.dims == ("attractor",):        # a census store: every attractor at the point
            stored[name] = var.values
        elif var.ndim == 0:
            stored[name] = var.values.item()
    for name, var in at.coords.items():       # the physical coordinates of a --gear store
        if name not in where and var.ndim == 0 and name in ("speed_rpm", "backlash_um", "torque_nm"):
            stored[name] = float(var)
    return Pixel(sweep, where, store_params(ds).replace(**values), store_options(ds), stored,
                 units(ds))


@dataclass(frozen=True, slots=True)
class PixelOrbit:
    """The orbit at a pixel, ready to draw; ``attractor`` is None when it could not be computed."""

    pixel: Pixel
    attractor: Attractor | None
    message: str                     # why it failed, or a note (empty when all is well)
    t: np.ndarray                    # (k,) sample times of the time history
    x: np.ndarray                    # (k, n) samples of the model's n states
    meshes: tuple = ()               # a train's: each mesh's metrics (geardyn.analyses.train.MeshMetrics)

    @property
    def ok(self) -> bool:
        return self.attractor is not None

    def rows(self) -> list[tuple[str, str]]:
        """(quantity, value) rows of the orbit table."""
        att, st = self.attractor, self.pixel.stored
        rows = self.pixel.where_rows()
        if att is None:
            status = stored_status(st)
            # the map's verdict "ok" beside a failed orbit would contradict the message
            return rows + [("stored label", str(st.get("label", "?"))),
                           ("status", status if status not in ("", "ok") else "failed (the map: ok)")]
        m = att.metrics
        rows += [("period", str(att.period if att.kind == PERIODIC else att.kind)),
                 ("impact", str(m.impact)), ("label", att.label),
                 ("DC1", f"{m.dc1:.6f}"), ("DC2", f"{m.dc2:.6f}"),
                 ("DLC", f"{m.dlc:.6f}"), ("RMS", f"{m.rms:.6f}")]
        u = self.pixel.units
        if u is not None:      # the physical values of a --gear store
            static = self.pixel.params.fm * u.kn
            rows += [("max mesh force", f"{m.dlc * static:.4g} kN"), ("static mesh force", f"{static:.4g} kN"),
                     ("K_v", f"{m.dlc:.4f}"), ("RMS of the DTE", f"{m.rms * u.um:.4g} µm")]
        for mm in self.meshes:      # a train: every mesh, as geardyn point tables them
            rows += [(f"{mm.name} impact", str(mm.impact)), (f"{mm.name} DC1", f"{mm.dc1:.6f}"),
                     (f"{mm.name} DC2", f"{mm.dc2:.6f}"), (f"{mm.name} K_v", f"{mm.kv:.6f}"),
                     (f"{mm.name} peak force", f"{mm.peak_force_n / 1e3:.4g} kN")]
        if att.floquet is not None:
            rows += [(f"multiplier {k + 1}", _complex(z)) for k, z in enumerate(att.floquet.multipliers)]
            rows.append(("max |multiplier|", f"{att.floquet.max_modulus:.6f}"))
        else:
            rows.append(("Lyapunov exponent", f"{att.lyapunov:.4g} +- {att.lyapunov_stderr:.1g}"))
        if str(st.get("label", "")) and st.get("label") != att.label:
            rows.append(("stored label", str(st["label"])))
        return rows

    def command(self) -> str:
        """The ``geardyn point`` command that computes this orbit."""
        return point_command(self.pixel, self.attractor)

    def csv(self) -> str:
        """The time history as CSV (tau and the model's states), the reproducing command as a
        comment line."""
        out = io.StringIO()
        out.write(f"# {self.command()}\n")
        out.write(",".join(("tau", *models.of(self.pixel.params).state_names)) + "\n")
        np.savetxt(out, np.column_stack([self.t, self.x]), delimiter=",", fmt="%.17g")
        return out.getvalue()


def _complex(z: complex) -> str:
    return f"{z.real:+.6f} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.6f}i"


def point_command(px: Pixel, att: Attractor | None) -> str:
    """``geardyn point`` that computes this orbit, its numbers as a reader types them.

    A --gear store whose gear file still describes the map's pair gets
    ``geardyn point --gear FILE --speed-rpm N --backlash Xum`` (plus any parameter
    the map set apart from the file); otherwise every parameter that differs from
    the defaults. A periodic orbit gets ``--period N --guess=...`` (Newton from
    the section point finds the same orbit); other motion starts from its
    stored state.
    """
    own = getattr(models.of(px.params), "point_words", None)   # a model built from a description says how
    words = ["geardyn", "point", *(own(px.params) if own is not None else (_gear_words(px) or _parameter_words(px)))]
    x = att.state if att is not None else px.state
    if att is not None and att.kind == PERIODIC:
        words.append(f"--period={att.period}")
    elif px.options.max_period != 32:
        words.append(f"--max-period={px.options.max_period}")
    if x is not None:
        words.append("--guess=" + ",".join(repr(float(v)) for v in x))
    return " ".join(words)


def _text(value) -> str:
    return ",".join(map(nice, value)) if isinstance(value, (list, tuple)) else nice(value)


def _parameter_words(px: Pixel) -> list[str]:
    model = models.of(px.params)
    words = [f"--model={model.name}"] if model.name != models.NAMES[0] else []
    default = model.params_class().as_dict()
    return words + [f"--{name}={_text(value)}" for name, value in px.params.as_dict().items()
                    if name in model.default_axes or value != default[name]]   # the axes always, for the reader


def _gear_words(px: Pixel) -> list[str] | None:
    """--gear FILE --speed-rpm N --backlash Xum (and what differs from the file), or None when the
    store's gear file is gone or no longer the map's pair."""
    u = px.units
    if u is None or not u.gear_file or "speed_rpm" not in px.stored:
        return None
    from geardyn.physical.gearfile import read_pair

    try:
        pair = read_pair(u.gear_file)
    except (GeardynError, OSError):
        return None
    if json.loads(json.dumps(pair.as_dict(), sort_keys=True)) != u.gear:
        return None
    speed = float(nice(px.stored["speed_rpm"]))
    base = pair.params(speed).as_dict()
    words = ["--gear", shlex.quote(u.gear_file), "--speed-rpm", nice(speed),
             "--backlash", f"{nice(px.params.b * u.um)}um"]
    for name, value in px.params.as_dict().items():
        if name not in ("omega", "b") and not np.allclose(value, base[name], rtol=1e-12, atol=0):
            words.append(f"--{name}={_text(value)}")
    return words


def stored_status(stored: dict) -> str:
    """The stored verdict of a pixel in words: "ok", or its message (else its status name)."""
    code = stored.get("status")
    if code is None:
        return ""
    status = Status.from_code(int(code))
    return "ok" if status.success else (str(stored.get("message") or "") or str(status))


def failed_orbit(px: Pixel, message: str) -> PixelOrbit:
    """The value of an orbit that could not be computed: ``message`` says why."""
    return PixelOrbit(px, None, message, np.empty(0), np.empty((0, models.of(px.params).dimension)))


def orbit_at(px: Pixel) -> PixelOrbit:
    """Compute the attractor at ``px`` from its stored state; never raises on a failed orbit."""
    status = stored_status(px.stored)
    x = px.state
    note = ""
    if x is None and "state" in px.stored:
        return failed_orbit(px, f"no attractor stored at this point: {status or 'no state'}")
    try:
        period = int(px.stored.get("period", 0) or 0)
        if x is not None and period > 0:
            shot = shoot(px.params, x, period)
            if not shot.success:
                return failed_orbit(px, f"period-{period} shooting from the stored section point "
                                        f"failed: {shot.message}")
            att = periodic_attractor(px.params, shot)
        else:
            if x is None:   # a store written before states were kept
                note = ("this store keeps no states; the attractor was searched from the static "
                        "equilibrium and may differ from the map's")
            start = static_equilibrium(px.params) if x is None else x
            # from a stored state the motion is on its attractor: no transient needed
            opts = px.options.attractor_options()
            if x is not None:
                opts = dataclasses.replace(opts, transient=1, chunk=1, max_transient=1)
            att = find_attractor(px.params, start, options=opts)
            if att.kind == PERIODIC and note == "":
                note = "the stored state lies on a periodic orbit now found by period detection"
        shown = att.period if att.kind == PERIODIC else SHOWN_PERIODS
        t = np.linspace(0.0, shown * px.params.period, SAMPLES_PER_PERIOD * shown + 1)
        fl = flow(px.params, att.state, shown, t_eval=t).raise_on_failure()
        meshes = ()
        if models.of(px.params).meshes:      # a train: every mesh's metrics over what is shown
            from geardyn.analyses.train import mesh_metrics
            meshes = mesh_metrics(px.params, att.state, shown)
    except GeardynError as exc:
        return failed_orbit(px, str(exc))
    if att.kind not in (PERIODIC, "QP", "CH"):   # the map's own verdict says more than 1 period
        note = (f"unresolved: {status}" if x is not None and status not in ("", "ok") else att.message)
    return PixelOrbit(px, att, note, fl.t, fl.x, meshes)


def line_diagram(ds, px: Pixel, *, brute: int = 0, max_period: int = 8, progress=None):
    """The one-parameter diagram along the map line through ``px`` (its x axis, y fixed).

    Continuation (`geardyn.analyses.diagram.continue_orbits`) from the stored
    attractor at the start of the line, and with ``brute`` > 0 a brute-force
    up-sweep of that many points behind it. ``progress(text, fraction)`` is
    called as the work goes on. Raises GeardynError when it cannot start.
    """
    from geardyn.analyses.diagram import brute_force, continue_orbits

    found = line_parameter(ds)
    if found is None:
        raise GeardynError("the map's x axis is not a model parameter: no diagram along it")
    name, lo, hi = found
    g = grid(ds)
    first = pixel(ds, px.sweep, px.where[g.y], float(ds[g.x].values[0]))
    period = int(first.stored.get("period", 0) or 0) or None
    report = progress or (lambda text, fraction: None)

    def step(branch, pt):   # the last point of a branch may lie just outside the range
        report(f"continuation: branch {branch.index} (P{branch.period}), {name} = {pt.lam:.5f}",
               min(max((pt.lam - lo) / (hi - lo), 0.0), 1.0))

    d = continue_orbits(px.params, name, lo, hi, period=period if first.state is not None else None,
                        guess=first.state, max_period=max_period, progress=step)
    if brute:
        values = np.linspace(lo, hi, brute)
        d.sweeps.append(brute_force(px.params, name, values, progress=lambda i: report(
            f"brute force: {name} = {values[i]:.5f}", (i + 1) / brute)))
    return d


@dataclass(frozen=True, slots=True)
class StoredAttractor:
    """One attractor of a census store at a pixel, as the store keeps it."""

    label: str
    basin: float            # share of the census's Sobol states that reach it
    basin_se: float         # its binomial standard error
    dlc: float
    impact: int
    kv: float | None = None     # the dynamic factor K_v of a --gear census store (``att_kv``)
    force_kn: float | None = None   # its peak mesh force in kN (a --gear store)

    def words(self) -> str:
        load = f"K_v {self.kv:.3f}" if self.kv is not None else f"DLC {self.dlc:.3f}"
        force = f" ({self.force_kn:.3g} kN)" if self.force_kn is not None else ""
        return f"{self.label}: basin {100 * self.basin:.0f} ± {100 * self.basin_se:.0f} %, {load}{force}"


def stored_attractors(px: Pixel) -> list[StoredAttractor]:
    """The attractors a census store keeps at ``px`` (empty for a plain map store)."""
    st = px.stored
    if "att_motion" not in st:
        return []
    out = []
    for k, motion in enumerate(st["att_motion"]):
        motion = str(motion)
        if not motion:
            continue
        period = int(st["att_period"][k]) if "att_period" in st else 0
        impact = int(st["att_impact"][k])
        label = f"{impact}/{period if period else ('?' if motion == 'unresolved' else motion)}"
        kv = st.get("att_kv")
        dlc = float(st["att_dlc"][k])
        force = dlc * px.params.fm * px.units.kn if px.units is not None and np.isfinite(dlc) else None
        if "att_peak_force" in st and np.isfinite(st["att_peak_force"][k]):    # a train's mesh view: N
            force = float(st["att_peak_force"][k]) / 1e3
        out.append(StoredAttractor(label, float(st["att_basin"][k]), float(st["att_basin_se"][k]), dlc, impact,
                                   float(kv[k]) if kv is not None and np.isfinite(kv[k]) else None, force))
    return out


def census_orbits(px: Pixel) -> list[PixelOrbit]:
    """Every attractor at a census store's pixel, computed again and ready to draw.

    The census of the point (`geardyn.analyses.census.census`) with the map's
    sample size and per-point seed, the stored state as an extra seed; each
    attractor found is drawn from its section point. The map's census also
    carried attractors along its line, so a point on its own may find fewer
    (`stored_attractors` lists what the map found).
    """
    from geardyn.analyses.census import census
    from geardyn.analyses.census_line import LINE_SETTLE_TOL, point_options, point_seed

    p = px.params
    clearance = getattr(p, models.of(p).contact_clearance)       # b
    opts = point_options(px.options, px.options.census or 16, px.options.max_attractors,
                         point_seed(0, clearance, p.omega))
    seeds = [px.state] if px.state is not None else []
    try:
        found = census(px.params, seeds=seeds, options=opts, settle_tol=LINE_SETTLE_TOL)
    except GeardynError as exc:
        return [failed_orbit(px, f"the census at this point failed: {exc}")]
    out = []
    for m in found.members:
        att = m.attractor
        if att.kind not in (PERIODIC, "QP", "CH"):
            continue
        shown = att.period if att.kind == PERIODIC else SHOWN_PERIODS
        t = np.linspace(0.0, shown * px.params.period, SAMPLES_PER_PERIOD * shown + 1)
        try:
            fl = flow(px.params, att.state, shown, t_eval=t).raise_on_failure()
        except GeardynError as exc:
            out.append(failed_orbit(px, str(exc)))
            continue
        out.append(PixelOrbit(px, att, f"basin {100 * m.basin_fraction:.0f} %", fl.t, fl.x))
    return out
