"""What a map says, in sentences: ``geardyn summary STORE``.

Along each axis of a map, the ranges over which each impact state occurs
(contiguous runs of grid values at which some point of the other axis has
that state), the extent of the other axis inside each run, and the worst
DLC there; then the ranges where the dynamic load exceeds 2 and 3 times the
static load. A store made with ``--gear`` is read in its physical
coordinates (rpm, um, N m); any other in its own parameters. Every number printed is
read from the map: the README's engineering sentences are this output.
"""

from __future__ import annotations

import json

import numpy as np

IMPACT_WORDS = {0: "the teeth stay in contact (no impact)",
                1: "the teeth separate (single-sided impact)",
                2: "the back flank is hit (double-sided impact)"}
DLC_LEVELS = (2.0, 3.0)
#: How the axes are named in sentences.
#: backlash_um is the half backlash b_h along the line of action (docs/physical.md).
WORDS = {"speed_rpm": "speed", "backlash_um": "half backlash", "torque_nm": "torque", "omega": "Omega",
         "b": "b"}


def axes(ds) -> list[tuple[str, str, np.ndarray, str]]:
    """(dimension, name in words, values, unit) of the x and y axes, physical when stored."""
    physical = json.loads(ds.attrs.get("physical_axes", "{}"))
    out = []
    for dim in ds["impact"].dims[1:][::-1]:        # dims are (sweep, y, x)
        name, unit = physical.get(dim, (dim, ""))
        if name not in ds.coords:
            name, unit = dim, ""
        out.append((dim, WORDS.get(name, ds[name].attrs.get("long_name", name)), ds[name].values, unit))
    return out


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) indices of the runs of True in a 1-d boolean array."""
    edges = np.diff(np.r_[0, mask.astype(int), 0])
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


def _fmt(v: float, unit: str = "", digits: int = 4) -> str:
    """One format for every number: ``digits`` significant digits, written out in full
    (2400, 20000, 0.25, 17.5; never 2,400 or 2e+04)."""
    text = np.format_float_positional(float(f"{v:.{digits}g}"), trim="-")
    return f"{text} {unit}".strip()


#: Significant digits of a grid value, at least: 6 (12075 rpm, never 12070, for a stored 12074.9999).
GRID_DIGITS = 6


def grid_digits(values) -> int:
    """Significant digits that write every value of a grid as that value: 6, more when the grid's
    step is finer than the 4th digit of its largest value (neighbours never print alike)."""
    v = np.abs(np.asarray(values, dtype=float))
    steps = np.abs(np.diff(np.asarray(values, dtype=float)))
    steps = steps[steps > 0]
    if not steps.size or not v.max() > 0:
        return GRID_DIGITS
    return max(GRID_DIGITS, int(np.ceil(np.log10(v.max() / steps.min()))) + 3)


def _span(values, a, b, unit) -> str:
    """Grid values a .. b, each written as the grid's value (`grid_digits`)."""
    d = grid_digits(values)
    return _fmt(values[a], unit, d) if a == b else f"{_fmt(values[a], digits=d)} .. {_fmt(values[b], unit, d)}"


#: DLC values within this fraction of the worst are the worst too (a motion without impact does not
#: depend on the backlash: its DLC is the same at every backlash of a speed, to rounding).
TIE = 1e-9


def _worst_place(worst, i, j, a, values, ovalues, unit, ounit, along_x) -> str:
    """Where the worst of ``worst`` (other axis, this axis from its index a) is taken, "x, y": where
    it is taken along a whole run of one axis at one value of the other (a tie, to TIE), that run,
    not one of its points picked by rounding; where the ties are scattered, the first and how many
    more."""
    top = worst[i, j]
    ti, tj = np.nonzero(worst >= top - TIE * abs(top))
    this, that = _fmt(values[a + j], unit, grid_digits(values)), _fmt(ovalues[i], ounit, grid_digits(ovalues))
    # a tie along one run of grid points: every point between the first and the last
    one_column = bool(np.all(tj == j)) and ti.max() - ti.min() + 1 == ti.size
    one_row = bool(np.all(ti == i)) and tj.max() - tj.min() + 1 == tj.size
    if ti.size > 1 and one_column:
        that = _span(ovalues, ti.min(), ti.max(), ounit)
    elif ti.size > 1 and one_row:
        this = _span(values, a + tj.min(), a + tj.max(), unit)
    place = f"{this}, {that}" if along_x else f"{that}, {this}"          # always x, then y
    if ti.size > 1 and not (one_column or one_row):
        place += f" (and at {ti.size - 1} more points)"
    return place


def summarise(ds, sweep: int = 0) -> list[str]:
    """The summary lines of one sweep of a map Dataset (dims sweep, y, x)."""
    (_, xn, xv, xu), (_, yn, yv, yu) = axes(ds)
    impact = ds["impact"].values[sweep]            # (y, x)
    dlc = ds["dlc"].values[sweep]
    force = ds["mesh_force_max"].values[sweep] if "mesh_force_max" in ds else None   # N, a --gear store
    done = ds["done"].values[sweep] if "done" in ds else np.ones(impact.shape[0], bool)
    valid = (impact >= 0) & done[:, None]
    lines = []
    for along_x in (True, False):
        # arrays as (other axis, this axis): the same code reads both directions
        name, values, unit, other, ovalues, ounit = ((xn, xv, xu, yn, yv, yu) if along_x
                                                     else (yn, yv, yu, xn, xv, xu))
        imp, load, ok = (impact, dlc, valid) if along_x else (impact.T, dlc.T, valid.T)
        force_t = None if force is None else (force if along_x else force.T)
        lines.append(f"  along {name}:")
        for state, words in IMPACT_WORDS.items():
            mask = ok & (imp == state)
            parts = []
            for a, b in runs(mask.any(axis=0)):
                sub = mask[:, a:b + 1]
                rows = np.flatnonzero(sub.any(axis=1))
                worst = np.where(sub, load[:, a:b + 1], -np.inf)
                i, j = np.unravel_index(np.argmax(worst), worst.shape)
                kn = "" if force is None else f" = {_fmt(force_t[:, a:b + 1][i, j] / 1e3, 'kN', 3)}"
                parts.append(f"{_span(values, a, b, unit)} ({other} {_span(ovalues, rows[0], rows[-1], ounit)}; "
                             f"worst DLC {_fmt(worst[i, j], digits=3)}{kn} at "
                             f"{_worst_place(worst, i, j, a, values, ovalues, unit, ounit, along_x)})")
            if parts:
                lines.append(f"    {words}: " + "; ".join(parts))
    for level in DLC_LEVELS:
        over = valid & (dlc > level)
        if over.any():
            spans = [_span(xv, a, b, xu) for a, b in runs(over.any(axis=0))]
            rows = np.flatnonzero(over.any(axis=1))
            lines.append(f"  the dynamic load exceeds {level:g}x static at {xn} " + ", ".join(spans)
                         + f" ({yn} {_span(yv, rows[0], rows[-1], yu)})")
        else:
            lines.append(f"  the dynamic load stays below {level:g}x static everywhere")
    return lines


def physical_lines(ds) -> list[str]:
    """A --gear store's static load and peak force, then the speed of Omega = 1 (sqrt(k_m / m_e), the
    mesh mode with rigid bearings: the frequency scale, not the pair's resonance) and the pair's mesh
    mode on its bearings (`mesh_mode`); none for a dimensionless store."""
    if "mesh_force_max" not in ds or "scales" not in ds.attrs:
        return []
    scales = json.loads(ds.attrs["scales"])
    params = json.loads(ds.attrs.get("params", "{}"))
    if "fm" in params:
        static = f"static mesh force {_fmt(params['fm'] * scales['force'] / 1e3, 'kN')}"
    else:                                           # a torque axis: fm is a dimension
        lo, hi = ds["fm"].values[[0, -1]] * scales["force"] / 1e3
        static = f"static mesh force {_fmt(lo)} .. {_fmt(hi, 'kN')}"
    done = ds["done"].values[:, :, None] if "done" in ds else True
    force = np.where(done & (ds["impact"].values >= 0), ds["mesh_force_max"].values, np.nan)
    rpm = scales["omega_n"] / scales["mesh_frequency_per_rpm"]
    peak = f"; peak dynamic mesh force {_fmt(np.nanmax(force) / 1e3, 'kN')}" if np.isfinite(force).any() else ""
    hz = scales["omega_n"] / (2 * np.pi)
    lines = [f"  {static}{peak}",
             f"  Omega = 1 at {_fmt(rpm, 'rpm', 5)}: sqrt(k_m / m_e) / 2 pi = {_fmt(hz, 'Hz', 5)}, the mesh mode "
             "with rigid bearings (the frequency scale, not the pair's resonance)"]
    mode = mesh_mode(ds)
    if mode is not None:
        w, k, n = mode
        lines.append(f"  the pair's mesh mode on its bearings: {_fmt(w * hz, 'Hz', 5)} (Omega {_fmt(w, digits=4)}, "
                     f"mode {k} of {n} in contact), met by the mesh frequency at {_fmt(w * rpm, 'rpm', 5)}")
    return lines


def mesh_mode(ds) -> tuple[float, int, int] | None:
    """(Omega, number, count) of the natural mode in contact that the mesh spring dominates
    (`geardyn.numerics.modes.contact_modes`, as ``geardyn convert`` marks it), of the model the
    store's parameters give; None when the store does not record them. The modes depend on no map
    axis (Omega, b or fm: the linear system in contact, mean stiffness), so the grid's first values
    fill the axes in."""
    from geardyn import models

    name = ds.attrs.get("model")
    if "params" not in ds.attrs or name not in models.NAMES:
        return None
    from geardyn.numerics.modes import contact_modes

    params = models.get(name).params_class.from_mapping(json.loads(ds.attrs["params"]))
    params = params.replace(**{d: float(ds[d].values[0]) for d in ds["impact"].dims[1:]})
    modes = contact_modes(params)
    k = modes.dominated_by(models.of(params).contact)
    return float(modes.frequencies[k]), k + 1, len(modes.frequencies)


def summary_text(ds, store: str, meshes: dict | None = None) -> str:
    """The summary in words; ``meshes`` (a train's, name -> the store's view of that mesh,
    `geardyn.store.trains.mesh_view`): the impact ranges and loads of each mesh in turn."""
    (_, xn, xv, xu), (_, yn, yv, yu) = axes(ds)
    head = (f"geardyn summary   {store}: {xn} {_span(xv, 0, len(xv) - 1, xu)} ({len(xv)} points) x "
            f"{yn} {_span(yv, 0, len(yv) - 1, yu)} ({len(yv)} points)")
    out = [head] + physical_lines(ds)
    for k, sweep in enumerate(ds["sweep"].values):
        if len(ds["sweep"]) > 1:
            out.append(f" sweep {sweep}:")
        for name, view in (meshes or {None: ds}).items():
            if name is not None:
                out.append(f" mesh {name}:")
            out += summarise(view, k)
    missing = int((~ds["done"].values).sum()) if "done" in ds else 0
    if missing:
        out.append(f"  ({missing} lines not computed yet: finish them with geardyn map --resume --out {store})")
    return "\n".join(out)
