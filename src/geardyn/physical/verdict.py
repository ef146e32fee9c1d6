"""The engineer's questions answered in physical units: K_v beside ISO 6336-1, margins in rpm and um.

`kv_comparison` runs `geardyn.analyses.kv.kv_sweeps` over a speed range of a real pair and
puts ISO 6336-1 method B's K_v (`geardyn.physical.dynamic_factor`) beside it; `physical_margins`
turns `geardyn.analyses.margins` into rpm, um and per cent. Every value carries its unit
in its key.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from geardyn.analyses.kv import kv_sweeps
from geardyn.analyses.sweep import MapOptions
from geardyn.errors import ParameterError
from geardyn.physical.dynamic_factor import iso_inputs

UM = 1e6


def pair_params(pair, speed_rpm: float | None = None, backlash: float | None = None):
    """The dimensionless parameters of ``pair`` at a speed (rpm) and a half backlash (m)."""
    if backlash is not None:
        if not (math.isfinite(backlash) and backlash >= 0):
            raise ParameterError(f"--backlash must be a length >= 0, got {backlash!r} m")
        pair = pair.replace(mesh=dataclasses.replace(pair.mesh, backlash=backlash))
    return pair, pair.params(speed_rpm)


def kv_comparison(pair, tables: dict, speeds_rpm, *, census: int = 0,
                  options: MapOptions = MapOptions(), progress=None) -> dict:
    """Simulated K_v up, down (and worst) beside ISO 6336-1 method B's, along ``speeds_rpm``."""
    speeds = np.asarray(speeds_rpm, dtype=float)
    iso = iso_inputs(pair, tables)
    params = pair.params(float(speeds[0]))
    for s in (speeds[0], speeds[-1]):       # both ends checked for absurd speeds
        pair.params(float(s))
    scales = pair.scales()
    omegas = np.array([scales.omega(s) for s in speeds])
    sw = kv_sweeps(params, "omega", omegas, options, census, progress)
    ratio = speeds / iso.n_e1
    out = {"speed_rpm": speeds.tolist(), "resonance_ratio": ratio.tolist(),
           "kv_up": _list(sw.kv_up), "kv_down": _list(sw.kv_down),
           "label_up": sw.label_up.tolist(), "label_down": sw.label_down.tolist(),
           "kv_iso": iso.kv(ratio).tolist(), "iso_curve": _iso_curve(iso, speeds),
           "iso_range": [iso.range_of(n) for n in ratio],
           "n_e1_rpm": iso.n_e1, "iso": iso.as_dict(),
           "backlash_um": pair.mesh.backlash * UM, "static_mesh_force_n": pair.static_force}
    out.update(mesh_modes(pair, scales))
    if census:
        out["kv_worst"] = _list(sw.kv_worst)
        out["attractors"] = sw.attractors.tolist()
        out["census_samples"] = census
    return out


def mesh_modes(pair, scales=None) -> dict:
    """The pair's frequency scale and its natural modes, in the words of ``geardyn convert``.

    sqrt(k_m / m_e) is the mesh mode with rigid bearings: the model's frequency scale (Omega = 1)
    and the assumption of ISO's n_E1, not a natural frequency of a pair on compliant bearings.
    The pair's own modes are those of `geardyn.numerics.modes.contact_modes` (linear, in
    contact, undamped); the mesh mode is the one with the largest share of strain energy in the
    mesh spring, met by the mesh frequency (order 1) at ``mesh_mode_speed_rpm``.
    """
    from geardyn.physical.derived import pair_modes

    sc = scales or pair.scales()
    modes = pair_modes(pair, None)
    k = modes["mesh_mode"] - 1
    return {"mesh_mode_rigid_bearings_hz": sc.omega_n / (2 * math.pi),
            "omega_1_speed_rpm": sc.speed_rpm(1.0),
            "mesh_mode_hz": modes["frequency_hz"][k], "mesh_mode_speed_rpm": modes["speed_rpm"][k],
            "modes": {"frequency_hz": modes["frequency_hz"], "speed_rpm": modes["speed_rpm"],
                      "mesh_energy_share": modes["strain_energy_share"][modes["mesh"]],
                      "mesh_mode": modes["mesh_mode"], "system": modes["system"]}}


def _iso_curve(iso, speeds) -> dict:
    """ISO K_v on a fine grid with every range edge in it, so that a figure shows its kinks."""
    n_e1 = iso.n_e1
    edges = [n * n_e1 for n in (iso.n_s, 1.15, 1.5) if speeds[0] < n * n_e1 < speeds[-1]]
    rpm = np.unique(np.r_[np.linspace(speeds[0], speeds[-1], 400), edges])
    return {"speed_rpm": rpm.tolist(), "kv": iso.kv(rpm / n_e1).tolist()}


def _list(a) -> list:
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, float)]


# --------------------------------------------------------------------------- margins

#: The four directions of `physical_margins`: (name, parameter, sign).
DIRECTIONS = (("speed up", "omega", 1), ("speed down", "omega", -1),
              ("backlash up", "b", 1), ("backlash down", "b", -1))


def attractor_record(att, static_force: float, scales) -> dict:
    """An attractor in the engineer's words: motion, I/P label, impact, K_v, peak force, DTE range."""
    from geardyn.analyses.attractor import PERIODIC

    m = att.metrics
    kv = m.dlc if math.isfinite(m.dlc) else None
    return {"motion": f"P{att.period}" if att.kind == PERIODIC else att.kind, "label": att.label,
            "impact": m.impact, "kv": kv, "mesh_force_max_n": None if kv is None else kv * static_force,
            "dte_min_um": m.contact_min * scales.length * UM, "dte_max_um": m.contact_max * scales.length * UM}


def physical_margins(pair, speed_rpm: float, *, search: float = 0.5, census: int = 0,
                     options=None, progress=None) -> dict:
    """The nearest boundary in each direction from the rated point, and the attractors there.

    ``search``: the speed range searched, as a fraction of the rated speed either way; the
    backlash is searched from 0 to 3 times the rated one plus 10 um. ``census`` > 0 adds
    the attractors of a census of that many initial states at the rated point, with basins.
    """
    from geardyn.analyses.attractor import find_attractor
    from geardyn.analyses.census import CensusOptions
    from geardyn.analyses.census import census as run_census
    from geardyn.analyses.margins import nearest_boundary
    from geardyn.numerics.continuation import ContinuationOptions

    if not 0 < search < 1:
        raise ParameterError(f"--search must be in (0, 1) (a fraction of the rated speed), got {search!r}")
    options = options or ContinuationOptions()
    params = pair.params(speed_rpm)
    sc = pair.scales()
    b0, L = params.b, sc.length
    limits = {("omega", 1): sc.omega(min(speed_rpm * (1 + search), sc.speed_rpm(9.99))),
              ("omega", -1): sc.omega(speed_rpm * (1 - search)),
              ("b", 1): 3 * b0 + 10e-6 / L, ("b", -1): 0.0}
    rated = find_attractor(params)
    out = {"rated": {"speed_rpm": speed_rpm, "backlash_um": b0 * L * UM,
                     "attractor": attractor_record(rated, pair.static_force, sc)},
           "boundaries": [], "attractors": []}
    for name, parameter, sign in DIRECTIONS:
        if parameter == "b" and sign < 0 and b0 == 0:
            out["boundaries"].append({"direction": name, "kind": None, "speed_rpm": None, "backlash_um": None,
                                      "distance": None, "beyond": None, "message": "the backlash is 0 already"})
            continue
        bd = nearest_boundary(params, rated, parameter, sign, limits[parameter, sign], options=options,
                              progress=(lambda lam, name=name: progress(name, lam)) if progress else None)
        out["boundaries"].append(_boundary_record(name, bd, speed_rpm, b0, sc, pair.static_force))
    if census:
        c = run_census(params, (rated.state,), CensusOptions(samples=census))
        for m in c.members:
            rec = attractor_record(m.attractor, pair.static_force, sc)
            out["attractors"].append(rec | {"basin": m.basin_fraction, "basin_se": m.basin_stderr})
        out["census_samples"] = census
    else:
        out["attractors"].append(attractor_record(rated, pair.static_force, sc) | {"basin": None,
                                                                                 "basin_se": None})
    return out


def _physical_words(text: str, parameter: str, sc) -> str:
    """The continuation's stop reason with its parameter values in rpm or um ("at b = 2.7e-06" ->
    "at 9.55e-05 um"); a value it cannot read is left as it is."""
    import re

    def value(m):
        v = float(m.group(1))
        return (f"{sc.speed_rpm(v):,.1f} rpm" if parameter == "omega" else f"{v * sc.length * UM:.3g} um")
    return re.sub(rf"\b{re.escape(parameter)} = ([-+0-9.eE]+)", value, text)


def _boundary_record(name, bd, rated_rpm, b0, sc, static_force) -> dict:
    L = sc.length
    rec = {"direction": name, "kind": bd.kind or None, "speed_rpm": None, "backlash_um": None,
           "distance": None, "beyond": None}
    if bd.bifurcation is None:
        limit = (f"{sc.speed_rpm(bd.limit):,.0f} rpm" if bd.parameter == "omega"
                 else f"{bd.limit * L * UM:.3g} um")
        word = "up to" if bd.direction > 0 else "down to"
        if not bd.reason:                   # the search did not start (no branch to continue)
            return rec | {"message": f"none found {word} {limit}", "reason": bd.message}
        reason = _physical_words(bd.reason, bd.parameter, sc)
        return rec | {"message": f"none found {word} {limit}", "reason": f"no boundary {word} {limit} ({reason})"}
    bif = bd.bifurcation
    if bd.parameter == "omega":
        rpm = sc.speed_rpm(bif.value)
        rec.update(speed_rpm=rpm, backlash_um=b0 * L * UM,
                   distance={"rpm": abs(rpm - rated_rpm), "percent": 100 * abs(rpm - rated_rpm) / rated_rpm})
    else:
        um = bif.value * L * UM
        rec.update(speed_rpm=rated_rpm, backlash_um=um,
                   distance={"um": abs(um - b0 * L * UM),
                             "percent": 100 * abs(bif.value - b0) / b0 if b0 > 0 else None})
    rec["beyond"] = None if bd.beyond is None else attractor_record(bd.beyond, static_force, sc)
    rec.update(type=bif.type, detail=bif.detail, located=bif.located, residual=bif.residual,
               parameter_value=bif.value)
    return rec


# --------------------------------------------------------------------------- run-up

def physical_runup(pair, rpm0: float, rpm1: float, rate_rpm_s: float, *, samples_per_cycle: int = 32,
                   steady: int = 0, progress=None) -> dict:
    """A run-up (rpm0 < rpm1) or run-down of ``pair`` at ``rate_rpm_s``, in SI, with its order spectrum.

    The ramp in rpm/s becomes dOmega/dtau = rate (mesh rad/s per rpm) / w_n^2. ``steady`` > 0
    adds the steady sweeps up and down at that many speeds (mesh-order amplitudes of their
    attractors) for comparison. ``progress(stage, done, total)``: "run-up" in mesh cycles (the
    work is about proportional to them), then "steady sweeps" in sweeps.
    """
    from geardyn.analyses.orders import order_track
    from geardyn.analyses.runup import Ramp, run_up, steady_order_amplitudes
    from geardyn.analyses.sweep import cpnf_line

    if not (math.isfinite(rate_rpm_s) and rate_rpm_s > 0):
        raise ParameterError(f"--rate must be > 0 rpm/s, got {rate_rpm_s!r}")
    sc = pair.scales()
    params = pair.params(rpm0)
    pair.params(rpm1)          # both ends checked
    slope = rate_rpm_s * sc.mesh_frequency_per_rpm / sc.omega_n ** 2
    ramp = Ramp.between(sc.omega(rpm0), sc.omega(rpm1), slope)
    cycles = (ramp.phase(ramp.duration) / (2 * math.pi))
    if cycles > 2e5:
        raise ParameterError(f"--rate {rate_rpm_s:g} rpm/s: the run takes {cycles:,.0f} mesh cycles "
                             "(more than 200,000); raise the rate or shorten the speed range")
    total = max(1, math.ceil(cycles))
    ramp_progress = None if progress is None else (
        lambda frac: progress("run-up", min(total, int(ramp.phase(frac * ramp.duration) / (2 * math.pi))), total))
    ru = run_up(params, ramp, samples_per_cycle=samples_per_cycle, progress=ramp_progress)
    L, F = sc.length, sc.force
    x5 = ru.x[:, ru.contact]
    out = {"time_s": ru.tau * sc.time, "speed_rpm": np.array([sc.speed_rpm(w) for w in ru.omega]),
           "mesh_phase_rad": ru.phase, "dte_m": x5 * L, "mesh_force_n": ru.force * F,
           "rate_rpm_s": rate_rpm_s, "rpm0": rpm0, "rpm1": rpm1, "events": ru.events,
           "mesh_cycles": cycles, "static_mesh_force_n": pair.static_force, "pair": pair.as_dict(),
           "scales": sc.as_dict(), "teeth": pair.pinion.teeth}
    cycles_per_window = int(min(32, max(4, cycles // 40)))
    spec = order_track(ru.tau, ru.phase, x5 * L, samples_per_cycle=16, cycles_per_window=cycles_per_window)
    out["orders"] = {"order": spec.orders, "speed_rpm": np.array([sc.speed_rpm(w) for w in ramp.omega(spec.tau)]),
                     "amplitude_m": spec.amplitude, "cycles_per_window": cycles_per_window}
    if steady:
        grid = np.linspace(min(rpm0, rpm1), max(rpm0, rpm1), steady)
        line = [pair.params(float(s)) for s in grid]
        sweeps = {}
        for k, (name, order) in enumerate((("up", slice(None)), ("down", slice(None, None, -1)))):
            res = cpnf_line(line[order])
            amp = steady_order_amplitudes(line[order], res["state"], res["period"], (1.0,))[:, 0]
            sweeps[name] = {"amplitude_m": (amp * L)[order], "label": res["label"][order].tolist()}
            if progress is not None:
                progress("steady sweeps", k + 1, 2)
        out["steady"] = {"speed_rpm": grid, **sweeps}
    return out


# --------------------------------------------------------------------------- the verdict in sentences

def _fmt_rpm(v: float) -> str:
    return f"{v:,.0f} rpm"


def separation_ranges(kv: dict) -> list[tuple[float, float, int]]:
    """(first rpm, last rpm, worst impact) of the runs of grid speeds where the sweep up separates."""
    rpm = kv["speed_rpm"]
    impact = [int(lab.split("/")[0]) if lab and lab[0].isdigit() else -1 for lab in kv["label_up"]]
    out, start = [], None
    for i, imp in enumerate(impact + [0]):
        if imp >= 1 and start is None:
            start = i
        elif imp < 1 and start is not None:
            out.append((rpm[start], rpm[i - 1], max(impact[start:i])))
            start = None
    return out


#: Two periodic orbits of the same label at a speed are different motions when their K_v differ
#: by more than this fraction of the larger.
KV_APART = 0.02


def different_motions(kv: dict) -> tuple[list[float], list[float]]:
    """The grid speeds where the sweeps up and down end on different motions, and those where both
    end on the same label of a motion that is not periodic (CH, QP, ?).

    Different: the I/P labels differ (impact state or period), or both are periodic of one period
    and their K_v differ by more than `KV_APART` (two orbits of one period coexist). A chaotic
    motion's K_v is the peak over a finite sample of it and differs between two samples of one
    attractor, so two such motions of one label are not called different (nor the same: labels
    cannot tell)."""
    jumps, same = [], []
    for r, lu, ld, a, b in zip(kv["speed_rpm"], kv["label_up"], kv["label_down"], kv["kv_up"], kv["kv_down"]):
        if not lu or not ld:           # no motion found on a sweep: nothing to compare
            continue
        if lu != ld:
            jumps.append(r)
        elif not lu.split("/")[-1].isdigit():
            same.append(r)
        elif a is not None and b is not None and abs(a - b) > KV_APART * max(a, b):
            jumps.append(r)
    return jumps, same


def _rpm_list(speeds: list[float]) -> str:
    """6,000 rpm; 6,000 and 9,000 rpm; 6,000, 9,000 and 11,400 rpm (a long list elided in its middle)."""
    words = [f"{v:,.0f}" for v in speeds]
    if len(words) > 8:
        words = words[:3] + ["...", words[-1]]
        return ", ".join(words) + " rpm"
    return (words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]) + " rpm"


def verdict_sentences(kv: dict, margins: dict) -> list[str]:
    """The verdict in plain sentences, every number read from the kv and margin records."""
    out = []
    rated = margins["rated"]
    rpm0, b0 = rated["speed_rpm"], rated["backlash_um"]
    runs = separation_ranges(kv)
    if runs:
        parts = [(f"at {_fmt_rpm(a)}" if a == b else f"between {_fmt_rpm(a)} and {_fmt_rpm(b)}")
                 + (" (with back-flank contact)" if imp == 2 else "") for a, b, imp in runs]
        out.append(f"Sweeping the speed up at {kv['backlash_um']:.3g} um half backlash, the teeth separate "
                   + "; ".join(parts) + f" (on the grid of {len(kv['speed_rpm'])} speeds).")
    else:
        out.append(f"Sweeping the speed up at {kv['backlash_um']:.3g} um half backlash, the teeth stay in contact "
                   f"from {_fmt_rpm(kv['speed_rpm'][0])} to {_fmt_rpm(kv['speed_rpm'][-1])}.")
    att = rated["attractor"]
    state = {0: "the teeth stay in contact", 1: "the teeth separate once per cycle",
             2: "the back flanks are hit"}.get(att["impact"], "the impact state is unresolved")
    kvtxt = "" if att["kv"] is None else (f", K_v = {att['kv']:.2f} (peak mesh force "
                                          f"{att['mesh_force_max_n'] / 1e3:.3g} kN)")
    out.append(f"At the rated {_fmt_rpm(rpm0)} and {b0:.3g} um the motion is {att['motion']}: {state}{kvtxt}.")
    for b in margins["boundaries"]:
        if b["kind"] is None:
            if b["direction"].startswith("backlash"):
                out.append(f"{b['direction'].capitalize()}: no boundary ({b['message']})"
                           + ("; while the teeth stay in contact the backlash does not enter the motion."
                              if rated["attractor"]["impact"] == 0 else "."))
            else:
                out.append(f"{b['direction'].capitalize()}: no boundary ({b['message']}).")
            continue
        d = b["distance"]
        beyond = "" if b["beyond"] is None else (f"; beyond it the motion is {b['beyond']['motion']} "
                                                 f"({b['beyond']['label']}), K_v = {b['beyond']['kv']:.2f}")
        if b["direction"].startswith("speed"):
            side = "below" if b["direction"] == "speed up" else "above"
            out.append(f"The rated point is {d['rpm']:,.0f} rpm ({d['percent']:.1f} %) {side} the nearest "
                       f"{b['kind']} boundary, at {b['speed_rpm']:,.0f} rpm{beyond}.")
        else:
            verb = "Wear to" if b["direction"] == "backlash up" else "Tightening to"
            out.append(f"{verb} {b['backlash_um']:.3g} um half backlash ({d['um']:.3g} um from the rated "
                       f"{b0:.3g} um) reaches {b['kind']}{beyond}.")
    worst = [(v, r) for v, r in zip(kv.get("kv_worst") or kv["kv_up"], kv["speed_rpm"]) if v is not None]
    if worst:
        v, r = max(worst)
        iso = kv["kv_iso"][kv["speed_rpm"].index(r)]
        out.append(f"The largest simulated K_v over {_fmt_rpm(kv['speed_rpm'][0])} to {_fmt_rpm(kv['speed_rpm'][-1])} "
                   f"is {v:.2f} at {_fmt_rpm(r)}, where ISO 6336-1 method B gives {iso:.2f} "
                   f"({'the simulation exceeds it' if v > iso else 'the standard covers it'}); "
                   f"ISO's resonance speed n_E1 is {_fmt_rpm(kv['n_e1_rpm'])} (ISO assumes rigid bearings)"
                   + (f"; on its bearings the pair's mesh mode, {kv['mesh_mode_hz']:,.0f} Hz, is met by the "
                      f"mesh frequency at {_fmt_rpm(kv['mesh_mode_speed_rpm'])}." if "mesh_mode_hz" in kv else "."))
    jumps, same = different_motions(kv)
    if jumps:
        out.append(f"Sweeping up and down end on different motions at {len(jumps)} of the "
                   f"{len(kv['speed_rpm'])} speeds, {_rpm_list(jumps)} (a different impact state or period, "
                   f"or periodic orbits of one period with K_v more than {100 * KV_APART:.0f} % apart): two "
                   "attractors coexist there, and which one the pair runs on depends on how it got there.")
    if same:
        out.append(f"At {_rpm_list(same)} both sweeps end on a motion of the same label that is not periodic "
                   "(chaotic, quasi-periodic or unresolved); its K_v is a sample of the motion, so the "
                   "sweeps are not counted as different there, nor shown to be the same attractor.")
    atts = margins["attractors"]
    if len(atts) > 1:
        desc = ", ".join(f"{a['motion']} ({a['label']}, K_v {a['kv']:.2f}, basin {100 * a['basin']:.0f} %)"
                         for a in atts if a["kv"] is not None)
        out.append(f"At the rated point {len(atts)} attractors coexist: {desc}.")
    elif atts and atts[0].get("basin") is not None:
        out.append(f"A census of {margins.get('census_samples')} initial states at the rated point finds only this "
                   "attractor.")
    return out
