"""One schema of names, CF long names and units for every dataset geardyn writes.

Map stores, census maps, diagrams, curves and basin portraits share their
variable names (``period`` means the same in all of them), and each name has
one ``long_name`` here. A long name that speaks of the contact coordinate
says the model's own (``x5`` for the 6-state pair, ``x`` for the SDOF one):
the templates hold ``{x}`` (the contact coordinate), ``{b}`` (its clearance
parameter), ``{load}`` (the parameter that normalises the contact force) and
``{states}`` (the state names). Every quantity of the model is
dimensionless (time tau, displacements over the length scale), so
``units`` is "1" (but a train's peak mesh force, in newtons); a physical store adds its own coordinates in SI units.
"""

from __future__ import annotations

#: long_name templates by variable name.
VARIABLES = {
    # coordinates and bookkeeping
    "sweep": "direction of the sweep along each line",
    "component": "state component",
    "done": "line computed and written",
    "status": "status of the point",
    "message": "why the point is not ok (empty where it is)",
    # the attractor at a point
    "period": "period of the orbit in forcing periods (0: not periodic)",
    "motion": "motion: Pn, QP (quasi-periodic), CH (chaotic) or unresolved",
    "impact": "impact state (0 no impact, 1 single-sided, 2 double-sided)",
    "label": "I/P label: impact state / period",
    "dc1": "DC1: fraction of time with the teeth apart, |{x}| < {b}",
    "dc2": "DC2: fraction of time in back-side contact, {x} < -{b}",
    "dlc": "DLC: max |k(tau) f({x}, {b})| / {load}, dynamic load coefficient",
    "rms": "RMS of the mesh displacement {x}",
    "contact_min": "minimum of {x} along the orbit",
    "contact_max": "maximum of {x} along the orbit",
    "contact_mean": "time mean of {x} along the orbit",
    "max_multiplier": "largest Floquet multiplier modulus (periodic points)",
    "lyapunov": "largest Lyapunov exponent per unit tau (non-periodic points)",
    "state": "section point ({states}) at tau = 0 (mod T): the orbit's, or the last one of non-periodic motion",
    "section_contact": "{x} at the section points tau = 0 (mod T) of the orbit",
    # census maps: every attractor at a point
    "n_attractors": "number of attractors found at the point",
    "worst_impact": "worst impact state over the attractors of the point",
    "worst_dlc": "largest DLC over the attractors of the point",
    "worst_dc1": "largest DC1 over the attractors of the point",
    "att_motion": "motion of the attractor: Pn, QP, CH or unresolved ('' : none)",
    "att_period": "period of the attractor in forcing periods (0: not periodic)",
    "att_impact": "impact state of the attractor (-1: none)",
    "att_dc1": "DC1 of the attractor",
    "att_dc2": "DC2 of the attractor",
    "att_dlc": "DLC of the attractor",
    "att_basin": "share of the census's Sobol states that reach the attractor",
    "att_basin_se": "binomial standard error of att_basin",
    # a train's maps: each mesh along the mesh dimension (docs/trains.md)
    "mesh": "mesh of the train (its name in the train file)",
    "mesh_impact": "impact state of the mesh (0 no impact, 1 single-sided, 2 double-sided)",
    "mesh_label": "I/P label of the mesh: its impact state / the period",
    "mesh_dc1": "DC1 of the mesh: fraction of time with its teeth apart, |x_m| < b_m",
    "mesh_dc2": "DC2 of the mesh: fraction of time in back-side contact, x_m < -b_m",
    "mesh_dlc": "DLC of the mesh: max |k_m(tau) f(x_m, b_m)| over its static mesh force (its K_v)",
    "mesh_peak_force": "peak elastic mesh force max |k_m k_m(tau) f(x_m, b_m)| L",
    "mesh_min": "minimum of the mesh deflection x_m along the orbit",
    "mesh_max": "maximum of the mesh deflection x_m along the orbit",
    "mesh_worst_impact": "worst impact state of the mesh over the attractors of the point",
    "mesh_worst_dc1": "largest DC1 of the mesh over the attractors of the point",
    "mesh_worst_dlc": "largest DLC of the mesh (its K_v) over the attractors of the point",
    "mesh_worst_peak_force": "largest peak elastic mesh force over the attractors of the point",
    "mesh_att_impact": "impact state of the mesh on the attractor (-1: none)",
    "mesh_att_dc1": "DC1 of the mesh on the attractor",
    "mesh_att_dc2": "DC2 of the mesh on the attractor",
    "mesh_att_dlc": "DLC of the mesh on the attractor (its K_v)",
    "mesh_att_peak_force": "peak elastic mesh force on the attractor",
    # diagrams
    "branch": "index of the branch",
    "stable": "orbit is stable (all multipliers inside the unit circle)",
    "multiplier_re": "Floquet multiplier, real part",
    "multiplier_im": "Floquet multiplier, imaginary part",
    "bifurcation_type": "type of the bifurcation: PD, SN, NS or grazing",
    "bifurcation_period": "period of the orbit at the bifurcation",
    "bifurcation_branch": "index of the branch of the bifurcation",
    "bifurcation_located": "defining condition holds to the promised residual",
    "bifurcation_residual": "residual of the defining condition: |mu + 1| (PD), |mu - 1| (SN), "
                            "||mu| - 1| (NS), |extremum -+ clearance| (grazing)",
    # curves
    "type": "bifurcation type: PD, SN (fold), NS or grazing",
    "npoints": "number of points of the curve",
    "end": "why the curve stops at its first and last point",
    "codim2_curve": "curve on which the codimension-two point lies",
    "codim2_type": "codimension-two point: PD-grazing, SN-grazing, NS-grazing, R1, R2, cusp",
    # basin portraits
    "basin": "index of the attractor reached (along attractor; -1: not identified)",
    "att_label": "I/P label of the attractor",
    "att_fraction": "share of the slice's states that reach the attractor",
    "att_section": "section points of the attractor",
}

#: Units of the variables that are not dimensionless (every other one: "1").
UNITS = {"mesh_peak_force": "N", "mesh_worst_peak_force": "N", "mesh_att_peak_force": "N"}

#: Parameters that are no field of the model's description, by name.
_PARAMETERS = {"omega": "mesh frequency ratio Omega", "b": "mesh backlash b"}


def _words(model) -> dict:
    surface = model.surfaces[model.contact]
    return {"x": model.state_names[surface.component], "b": surface.clearance, "load": model.load,
            "states": ", ".join(model.state_names)}


def long_name(name: str, model) -> str:
    """The CF long_name of variable ``name`` in a dataset of ``model`` (a `geardyn.models.Model`);
    a parameter's name gets its description."""
    if name in VARIABLES:
        return VARIABLES[name].format(**_words(model))
    if name in model.state_names:
        return f"state component {name}"
    return parameter_long_name(name, model)


def parameter_long_name(name: str, model) -> str:
    """The long_name of parameter ``name`` of ``model``: "mesh backlash b", "parameter fm: mean ..."."""
    if name in _PARAMETERS:
        return _PARAMETERS[name]
    described = getattr(model, "descriptions", None) or {}
    return f"parameter {name}" + (f": {described[name]}" if name in described else "")


def cf_attrs(name: str, model) -> dict:
    """``{"long_name": ..., "units": "1"}`` of variable ``name`` (every model quantity is dimensionless,
    but for the few of `UNITS`)."""
    return {"long_name": long_name(name, model), "units": UNITS.get(name, "1")}
