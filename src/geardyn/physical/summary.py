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


def _span(values, a, b, unit) -> str:
    return _fmt(values[a], unit) if a == b else f"{_fmt(values[a])} .. {_fmt(values[b], unit)}"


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
                at = (values[a + j], ovalues[i]) if along_x else (ovalues[i], values[a + j])   # (x, y)
                kn = "" if force is None else f" = {_fmt(force_t[:, a:b + 1][i, j] / 1e3, 'kN', 3)}"
                parts.append(f"{_span(values, a, b, unit)} ({other} {_span(ovalues, rows[0], rows[-1], ounit)}; "
                             f"worst DLC {_fmt(worst[i, j], digits=3)}{kn} at {_fmt(at[0], xu)}, {_fmt(at[1], yu)})")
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
    """A --gear store's static load, peak force and resonance speed (none for a dimensionless store)."""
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
    return [f"  {static}{peak}; resonance (Omega = 1) at {_fmt(rpm, 'rpm', 5)}"]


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
        out.append(f"  ({missing} lines not computed yet: finish them with geardyn map --resume)")
    return "\n".join(out)
