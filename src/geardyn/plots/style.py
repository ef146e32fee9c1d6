"""What every figure shares: the style, saving, names of states in TeX, the backlash bands, map axes."""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt

from geardyn.analyses.attractor import Attractor

matplotlib.use("Agg")   # files only, never a window (after the imports: pyplot picks it up lazily)

STYLE = {"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 8,
          "legend.title_fontsize": 8, "hatch.linewidth": 0.8}
DPI = 160
APART, BACK = "#f4d7a1", "#f2a7a7"   # the shaded bands |x| < b and x < -b of the contact x
OMEGA = r"$\Omega$"
IMPACT_WORDS = {0: "no impact", 1: "single-sided impact", 2: "double-sided impact"}


def styled(draw):
    """Run a ``draw_*`` function under the figure style (fonts are fixed when artists are made)."""
    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with plt.rc_context(STYLE):
            return draw(*args, **kwargs)
    return wrapper


def save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- point figure

def motion_words(att: Attractor) -> str:
    """"period 2", "quasi-periodic (QP)", "chaotic (CH)" or "unresolved"."""
    if isinstance(att.period, int):
        return f"period {att.period}"
    return {"QP": "quasi-periodic (QP)", "CH": "chaotic (CH)"}.get(att.period, "unresolved")


def math_name(name: str) -> str:
    """A state name as TeX inside $...$: "x5" -> "x_5", "x" -> "x"."""
    m = re.fullmatch(r"([A-Za-z]+)(\d+)", name)
    return f"{m.group(1)}_{m.group(2)}" if m else name


def contact_names(model) -> tuple[str, str]:
    """TeX names of the contact coordinate and its rate, e.g. ("x_5", "x_6") or ("x", "v")."""
    surf = model.surfaces[model.contact]
    return math_name(model.state_names[surf.component]), math_name(model.state_names[surf.rate])


def shade_backlash(ax, b, horizontal=True, far=None):
    """The bands |x| < b (teeth apart) and x < -b (back-side contact) of the contact x.

    The back-side band reaches down to ``far`` (default -10, below any dimensionless
    contact drawn; in µm give a value below the axis limit).
    """
    span = ax.axhspan if horizontal else ax.axvspan
    span(-b, b, color=APART, alpha=0.6, lw=0)
    span(-10.0 if far is None else far, -b, color=BACK, alpha=0.5, lw=0)


#: Axis labels of the parameter planes (maps and curves); other parameters keep their names.
AXIS_WORDS = {"omega": f"mesh frequency ratio {OMEGA}", "b": "backlash $b$",
              "speed_rpm": "pinion speed (rpm)", "backlash_um": "half backlash (µm)",
              "torque_nm": "pinion torque (N m)"}


_SHORT = {"omega": OMEGA, "speed_rpm": "speed", "backlash_um": "backlash", "torque_nm": "torque"}


def map_axes(ds) -> list[tuple[str, str]]:
    """(variable, label) of the x and y axes: the physical coordinates when the store has them."""
    physical = json.loads(ds.attrs.get("physical_axes", "{}"))
    out = []
    name = next(v for v in ("label", "impact", *ds.data_vars) if v in ds and ds[v].ndim >= 2)
    grid = [d for d in ds[name].dims if d != "component"]   # (sweep, y, x) or (y, x)
    for dim in grid[-2:][::-1]:
        name = physical.get(dim, [dim])[0]
        name = name if name in ds.coords else dim
        attrs = ds[name].attrs
        # a coordinate without words of its own here (a train's) is named by its attributes
        own = f"{attrs['long_name']} ({attrs['units']})" if {"long_name", "units"} <= set(attrs) else name
        out.append((name, AXIS_WORDS.get(name, own)))
    return out


def sweep_words(ds) -> str:
    """The swept axis in a title: "$\\Omega$", "speed", ..."""
    x_name = map_axes(ds)[0][0]
    return _SHORT.get(x_name, ds[x_name].attrs.get("long_name", x_name))


def fit_to_grid(ax, x, y):
    """Axes that end at the grid's first and last values (an axis of one value keeps its cell)."""
    if len(x) > 1:
        ax.set_xlim(x[0], x[-1])
    if len(y) > 1:
        ax.set_ylim(y[0], y[-1])
