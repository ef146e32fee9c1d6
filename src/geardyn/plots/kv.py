"""The dynamic factor figure: simulated K_v up, down and worst beside ISO 6336-1 method B.

Pinion speed (rpm) below, the ISO resonance ratio N = n1 / n_E1 above, the four ISO ranges
shaded, the pair's mesh mode on its bearings marked.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from geardyn.plots.style import save, styled

_RANGE_COLOURS = {"subcritical": "#e8f1fa", "main resonance": "#f9d9d6", "intermediate": "#fbeed5",
                  "supercritical": "#e6f3e3"}


def _nan(values) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


@styled
def kv_figure(rec: dict, path):
    """Draw the record of `geardyn.physical.verdict.kv_comparison` to ``path``.

    The ISO ranges are shaded and named in the legend (below the axes, so no name lies on a
    curve); a dashed line marks where the mesh frequency meets the pair's mesh mode on its
    bearings (``mesh_mode_speed_rpm``), when that speed is in the range. ISO's n_E1 (rigid
    bearings) is N = 1 on the top axis.
    """
    from matplotlib.patches import Patch

    rpm = np.asarray(rec["speed_rpm"])
    n_e1 = rec["n_e1_rpm"]
    fig, ax = plt.subplots(figsize=(7.2, 4.2))
    n_s = rec["iso"]["n_s"]
    edges = [("subcritical", 0.0, n_s), ("main resonance", n_s, 1.15), ("intermediate", 1.15, 1.5),
             ("supercritical", 1.5, np.inf)]
    lo, hi = rpm[0], rpm[-1]
    shaded = []
    for name, a, b in edges:
        x0, x1 = max(a * n_e1, lo), min(b * n_e1, hi)
        if x1 > x0:
            ax.axvspan(x0, x1, color=_RANGE_COLOURS[name], lw=0, zorder=0)
            shaded.append(Patch(facecolor=_RANGE_COLOURS[name], edgecolor="0.6", lw=0.5, label=f"ISO {name}"))
    curve = rec.get("iso_curve", {"speed_rpm": rpm, "kv": rec["kv_iso"]})
    ax.plot(curve["speed_rpm"], curve["kv"], color="k", lw=1.6, label="ISO 6336-1 method B")
    ax.plot(rpm, _nan(rec["kv_up"]), "o-", ms=3, color="tab:blue", lw=1, label="simulated, sweep up")
    ax.plot(rpm, _nan(rec["kv_down"]), "s--", ms=3, mfc="none", color="tab:orange", lw=1,
            label="simulated, sweep down")
    if "kv_worst" in rec:
        ax.plot(rpm, _nan(rec["kv_worst"]), "^:", ms=3, color="tab:red", lw=1,
                label=f"worst of a census ({rec['census_samples']} starts)")
    mode = rec.get("mesh_mode_speed_rpm")
    if mode is not None and lo <= mode <= hi:
        ax.axvline(mode, color="0.25", lw=0.9, ls="--",
                   label=f"mesh mode on its bearings ({rec['mesh_mode_hz']:,.0f} Hz)")
    ax.set_xlim(lo, hi)
    ax.set_xlabel("pinion speed (rpm)")
    ax.set_ylabel("dynamic factor $K_v$ (peak / static mesh force)")
    ax.set_ylim(bottom=min(0.9, ax.get_ylim()[0]))
    top = ax.secondary_xaxis("top", functions=(lambda x: x / n_e1, lambda n: n * n_e1))
    top.set_xlabel(f"resonance ratio $N = n_1 / n_{{E1}}$  (ISO $n_{{E1}}$ = {n_e1:,.0f} rpm, rigid bearings)")
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + shaded, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3,
              fontsize=7, framealpha=0.9)
    ax.set_title(f"Dynamic factor, half backlash {rec['backlash_um']:.3g} µm", pad=28)
    return save(fig, path)
