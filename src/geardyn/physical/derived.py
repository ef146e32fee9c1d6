"""Everything a gear-pair file implies, in SI units: what ``geardyn convert`` shows (``"derived"``).

`derived` collects, from a `GearPair` (and its `MeshGeometry` when the file
gives the module and face width): the contact ratios and ISO 6336-1
stiffnesses with their factors, the mesh stiffness in N/m and N/(mm um), its
harmonics and the transmission error's (with where each came from), the
bodies (masses and inertias, given or from blanks), the equivalent mass, the
static mesh force, line load and deflection, the mesh mode with rigid
bearings sqrt(k_m / m_e) (the frequency scale, Omega = 1; ISO's n_E1 assumes
it too), the natural frequencies of the model's linear system in contact
(mean mesh stiffness, every clearance closed, undamped: the pair's own modes,
with its bearings) and the speeds at which the mesh frequency meets them, the
length scale and why, and, at a speed, the pitch-line velocity and Omega.
Every value is computed from the pair, never from the length scale, so none
changes with it except ``length_scale_m`` and the dimensionless ones.
"""

from __future__ import annotations

import math

from geardyn.errors import ParameterError
from geardyn.physical import meshstiffness as ms
from geardyn.physical.gearpair import RPM, GearPair, automatic_length

#: N/(mm um) in N/m per metre of face width.
PER_MM_UM = 1e9


def derived(pair: GearPair, speed_rpm: float | None = None) -> dict:
    """The derived values of ``pair`` (JSON-ready; SI units, the unit in each key)."""
    g, m, sc = pair.geometry, pair.mesh, pair.scales()
    how = pair.derivation or {}
    me = pair.equivalent_mass
    fm = pair.static_force
    out: dict = {}
    if g is not None:
        line_load = how.get("line_load_n_per_m")
        out["geometry"] = ms.describe(g, line_load)
        out["geometry"]["face_width_m"] = g.face_width
        out["geometry"]["reference_diameters_m"] = [g.reference_diameter(1), g.reference_diameter(2)]
        out["geometry"]["stiffness_harmonic_count_default"] = _default_count(g)
    out["mesh_stiffness"] = {
        "mean_n_per_m": m.stiffness, "from": how.get("stiffness", "given"),
        "per_width_n_per_mm_um": m.stiffness / g.face_width / PER_MM_UM if g is not None else None,
        "harmonics": {"alpha": list(m.stiffness_variation), "phi_rad": list(m.stiffness_phase),
                      "from": how.get("stiffness_variation", "given")},
    }
    if m.stiffness_variation:
        out["mesh_stiffness"]["harmonics"]["min_max_over_mean"] = _extremes(m.stiffness_variation, m.stiffness_phase)
    if g is not None and m.stiffness_variation and "geometry" in how.get("stiffness_variation", ""):
        out["mesh_stiffness"]["harmonics"]["truncation_rms_over_mean"] = ms.truncation_error(
            g, len(m.stiffness_variation))
    out["transmission_error"] = {"amplitude_m": list(m.error_amplitude), "phase_rad": list(m.error_phase),
                                 "from": how.get("transmission_error", "given")}
    for part in ("pinion", "gear"):
        body = getattr(pair, part)
        out[part] = {"teeth": body.teeth, "mass_kg": body.mass, "inertia_kg_m2": body.inertia,
                     "base_radius_m": body.base_radius, "from": how.get(part, {})}
    out["equivalent_mass_kg"] = me
    out["static_mesh_force_n"] = fm
    if g is not None:
        ft = pair.torque / (g.reference_diameter(1) / 2)
        out["tangential_force_n"] = ft
        out["line_load_n_per_mm"] = ft / g.face_width / 1e3
    out["static_deflection_m"] = fm / m.stiffness
    # sqrt(k_m / m_e): the mesh mode with rigid bearings, the model's frequency scale (not, with
    # compliant bearings, a natural frequency of the model: `contact_modes` below are)
    out["natural_frequency_rigid_bearings_hz"] = sc.omega_n / (2 * math.pi)
    out["omega_1_speed_rpm"] = sc.speed_rpm(1.0)
    if g is not None:
        # ISO 6336-1: n_E1 = 30000 / (pi z1) sqrt(c_gamma_alpha / m_red), m_red the reduced mass per unit
        # face width on the line of action (kg/mm); here m_red = m_e / b of the pair's bodies.
        c_gamma = ms.mesh_stiffness_per_width(g, how.get("line_load_n_per_m"))
        m_red = me / (g.face_width * 1e3)
        out["iso_resonance_speed_rpm"] = 30000.0 / (math.pi * pair.pinion.teeth) * math.sqrt(c_gamma / m_red)
    out["contact_modes"] = pair_modes(pair, speed_rpm)
    out["length_scale_m"] = sc.length
    out["length_scale_from"] = ("[scale] length" if how.get("length") == "scale.length"
                                else "automatic: " + automatic_length(fm, m)[1]) if pair.derivation else "given"
    speed = speed_rpm if speed_rpm is not None else (pair.speed / RPM if pair.speed is not None else None)
    if speed is not None:
        at = {"speed_rpm": speed, "omega": sc.omega(speed), "mesh_frequency_hz": sc.mesh_frequency_hz(sc.omega(speed)),
              "power_w": pair.torque * speed * RPM}
        if g is not None:
            at["pitch_line_velocity_m_per_s"] = g.reference_diameter(1) / 2 * speed * RPM
            at["iso_resonance_ratio"] = speed / out["iso_resonance_speed_rpm"]
        out["at_speed"] = at
    return out


def pair_modes(pair: GearPair, speed_rpm: float | None) -> dict:
    """The undamped natural modes of the pair's model in contact (`geardyn.numerics.modes`), in SI:
    each frequency, the pinion speed at which the mesh frequency (order 1) meets it, the share of
    its strain energy in each spring, its shape."""
    from geardyn import models
    from geardyn.numerics.modes import contact_modes

    params = pair.params(speed_rpm)   # the speed convert checked; the modes depend on none
    model, sc = models.of(params), pair.scales()
    modes = contact_modes(params)
    omega = [float(w) for w in modes.frequencies]        # time unit 1 / omega_n: the Omega of order 1
    return {"system": "linear, in contact: mean mesh stiffness k_m, every clearance closed, undamped",
            "frequency_hz": [sc.mesh_frequency_hz(w) for w in omega],
            "omega": omega,
            "speed_rpm": [sc.speed_rpm(w) for w in omega],
            "coordinates": list(modes.coordinate_words(model)),
            "shapes": modes.shapes.T.tolist(),
            "strain_energy_share": {name: [None if math.isnan(v) else float(v) for v in row]
                                    for name, row in zip(modes.surfaces, modes.energy)},
            "mesh_mode": modes.dominated_by(model.contact) + 1,
            "mesh": modes.surfaces[model.contact]}


def _default_count(g) -> int | None:
    """The default harmonic count, or None where it would be refused (more than MAX_HARMONICS)."""
    try:
        return ms.harmonic_count(g)
    except ParameterError:   # only informative here: the file's own count or harmonics are used
        return None


def _extremes(alpha, phi, samples: int = 4096) -> list[float]:
    """[min, max] over one cycle of 1 + sum_j alpha_j cos(2 pi j u + phi_j)."""
    import numpy as np
    u = np.arange(samples) / samples
    k = 1 + sum(a * np.cos(2 * np.pi * (j + 1) * u + p) for j, (a, p) in enumerate(zip(alpha, phi)))
    return [float(k.min()), float(k.max())]


def _signed(a: float, phase: float) -> str:
    """alpha_j cos(phi_j) when phi_j is 0 or pi (the geometry's waveform), else alpha_j at phi_j."""
    if phase == 0 or phase == math.pi:
        return f"{a * math.cos(phase):+.4f}"
    return f"{a:.4f} at {phase:.4g} rad"


def derived_lines(d: dict) -> list[str]:
    """The ``derived`` block of ``geardyn convert`` as text (units written out)."""
    um = 1e6
    lines = ["  derived (SI)"]
    if "geometry" in d:
        geo = d["geometry"]
        f = geo["iso_factors"]
        lines += [
            f"    contact ratio                eps_alpha {geo['contact_ratio']:.4f}, "
            f"eps_beta {geo['overlap_ratio']:.4f}",
            f"    working pressure angle       {geo['working_pressure_angle_deg']:.4f} deg; centre distance "
            f"{geo['centre_distance_m'] * 1e3:.4f} mm",
            f"    ISO 6336-1 c'                {geo['single_stiffness_n_per_mm_um']:.4g} N/(mm um)   "
            f"(q' {f['q_prime_mm_um_per_n']:.5g} mm um/N, C_M {f['C_M']:g}, C_R {f['C_R']:.4g}, C_B {f['C_B']:.4g}, "
            f"cos beta {f['cos_beta']:.4g}, E ratio {f['E_ratio']:.4g}, light load {f['light_load']:.4g})",
            f"    ISO 6336-1 c_gamma_alpha     {geo['c_gamma_alpha_n_per_mm_um']:.4g} N/(mm um)"]
    k = d["mesh_stiffness"]
    per = "" if k["per_width_n_per_mm_um"] is None else f" = {k['per_width_n_per_mm_um']:.4g} N/(mm um)"
    lines.append(f"    mesh stiffness k_m           {k['mean_n_per_m']:.4g} N/m{per}   ({k['from']})")
    h = k["harmonics"]
    if h["alpha"]:
        amps = ", ".join(_signed(a, p) for a, p in zip(h["alpha"], h["phi_rad"]))
        lines.append(f"    stiffness harmonics          {amps}   ({h['from']})")
        lo, hi = h["min_max_over_mean"]
        extra = (f"; series misses the waveform by {h['truncation_rms_over_mean']:.3g} RMS"
                 if "truncation_rms_over_mean" in h else "")
        lines.append(f"      k(t) / k_m within           {lo:.4f} .. {hi:.4f}{extra}")
    else:
        lines.append(f"    stiffness harmonics          none   ({h['from']})")
    e = d["transmission_error"]
    te = ", ".join(f"{a * um:.4g} um @ {p:.3g} rad" for a, p in zip(e["amplitude_m"], e["phase_rad"])) or "none"
    lines.append(f"    transmission error e_j       {te}   ({e['from']})")
    for part in ("pinion", "gear"):
        b = d[part]
        src = b["from"]
        note = "" if not src else f"   (mass: {src.get('mass', '?')}; inertia: {src.get('inertia', '?')})"
        lines.append(f"    {part:6s} z = {b['teeth']:<4d}        m = {b['mass_kg']:.4g} kg, "
                     f"I = {b['inertia_kg_m2']:.4g} kg m^2, r_b = {b['base_radius_m'] * 1e3:.4f} mm{note}")
    lines.append(f"    equivalent mass m_e          {d['equivalent_mass_kg']:.4g} kg")
    load = f"    static mesh force F_m        {d['static_mesh_force_n']:.5g} N"
    if "tangential_force_n" in d:
        load += f"; F_t {d['tangential_force_n']:.5g} N, line load {d['line_load_n_per_mm']:.4g} N/mm"
    lines.append(load)
    lines.append(f"    static deflection F_m / k_m  {d['static_deflection_m'] * um:.4g} um")
    lines.append(f"    mesh mode, rigid bearings    {d['natural_frequency_rigid_bearings_hz']:.5g} Hz = "
                 f"sqrt(k_m / m_e) / 2 pi (the frequency scale w_n; ISO n_E1's assumption); Omega = 1 at "
                 f"{d['omega_1_speed_rpm']:.5g} rpm")
    if "iso_resonance_speed_rpm" in d:
        lines.append(f"    ISO 6336-1 n_E1              {d['iso_resonance_speed_rpm']:.5g} rpm   "
                     "(ISO's resonance speed, rigid bearings as above)")
    lines += modes_lines(d["contact_modes"])
    lines.append(f"    length scale L               {d['length_scale_m'] * um:.4g} um   ({d['length_scale_from']})")
    if "at_speed" in d:
        a = d["at_speed"]
        v = (f", pitch-line velocity {a['pitch_line_velocity_m_per_s']:.4g} m/s, "
             f"n / n_E1 {a['iso_resonance_ratio']:.4g}" if "pitch_line_velocity_m_per_s" in a else "")
        lines.append(f"    at {a['speed_rpm']:.6g} rpm               Omega {a['omega']:.5g}, mesh frequency "
                     f"{a['mesh_frequency_hz']:.5g} Hz, power {a['power_w'] / 1e3:.4g} kW{v}")
    return lines


def modes_lines(m: dict) -> list[str]:
    """The natural modes in contact (`pair_modes`) as text: one line a mode."""
    mesh = m["strain_energy_share"][m["mesh"]]
    lines = [f"    natural frequencies of the model's linear system in contact ({m['system'].split(': ', 1)[1]})",
             "      mode   frequency (Hz)    Omega   pinion rpm, order 1   mesh energy   "
             "largest motions (shape normalised to 1)"]
    for k, (f, w, rpm, share, shape) in enumerate(zip(m["frequency_hz"], m["omega"], m["speed_rpm"], mesh,
                                                      m["shapes"])):
        top = sorted(range(len(shape)), key=lambda i: -abs(shape[i]))[:3]
        words = ", ".join(f"{m['coordinates'][i]} {shape[i]:+.3f}" for i in top if abs(shape[i]) > 1e-3)
        energy = "n/a" if share is None else f"{100 * share:.1f} %"
        note = "   <- the mesh mode" if k + 1 == m["mesh_mode"] else ""
        lines.append(f"      {k + 1:4d}   {f:14.6g}   {w:6.4f}   {rpm:19.6g}   {energy:>11s}   {words}{note}")
    lines.append("      (pinion rpm, order 1: where the mesh frequency meets the mode; mesh energy: the mode's "
                 "share of strain energy in the mesh spring)")
    return lines
