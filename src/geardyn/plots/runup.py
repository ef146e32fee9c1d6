"""The run-up figure: the order spectrum over speed (waterfall), the mesh-order amplitude beside
the steady sweeps up and down, and the mesh force over speed."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

from geardyn.plots.style import save, styled

UM = 1e6


def order_label(k: float) -> str:
    """"mesh" for 1, "2 x mesh", "1/2 mesh" (the subharmonic), "3/2 mesh" (a sideband of 1 and 2)."""
    if k == 1:
        return "mesh"
    if float(k).is_integer():
        return f"{int(k)} x mesh"
    return f"{int(round(2 * k))}/2 mesh"


def rate_words(rate: float) -> str:
    """A rate in rpm/s as an engineer writes it: 50,000 (not 5e+04), 1,250, 12.5."""
    return f"{rate:,.0f}" if abs(rate) >= 100 else f"{rate:.4g}"


@styled
def runup_figure(rec: dict, path, max_order: float = 4.0):
    """Draw a run-up record (`physical_runup` or `load_runup`) to ``path``."""
    o = rec["orders"]
    orders, rpm_w, amp = np.asarray(o["order"]), np.asarray(o["speed_rpm"]), np.asarray(o["amplitude_m"]) * UM
    keep = (orders > 0) & (orders <= max_order)
    fig, (a0, a1, a2) = plt.subplots(3, 1, figsize=(7.4, 9.0), sharex=True,
                                     gridspec_kw={"height_ratios": [1.5, 1, 0.8]})
    order_rpm = np.argsort(rpm_w)
    z = amp[order_rpm][:, keep]
    top = np.nanmax(z) if z.size else 1.0
    mesh = a0.pcolormesh(rpm_w[order_rpm], orders[keep], z.T, shading="nearest", cmap="magma_r",
                         norm=LogNorm(vmin=max(top * 1e-4, 1e-9), vmax=top))
    fig.colorbar(mesh, cax=a0.inset_axes([1.01, 0.0, 0.025, 1.0]), label="DTE amplitude (µm)")
    for k in np.arange(0.5, max_order + 0.25, 0.5):
        a0.axhline(k, color="tab:blue" if float(k).is_integer() else "tab:green", lw=0.5, ls=":", alpha=0.8)
        a0.text(0.005, k, order_label(k), transform=a0.get_yaxis_transform(), va="bottom", ha="left",
                fontsize=7, color="tab:blue" if float(k).is_integer() else "tab:green",
                bbox={"facecolor": "white", "alpha": 0.7, "lw": 0, "pad": 0.5})
    a0.set_ylabel("order of the mesh frequency")
    direction = "run-up" if rec["rpm1"] > rec["rpm0"] else "run-down"
    a0.set_title(f"{direction} {rec['rpm0']:,.0f} -> {rec['rpm1']:,.0f} rpm at {rate_words(rec['rate_rpm_s'])} rpm/s "
                 f"(order tracking, {o['cycles_per_window']} mesh cycles per window; "
                 f"pinion order = {rec['teeth']} x mesh order)", fontsize=8)
    i1 = int(np.argmin(np.abs(orders - 1.0)))
    a1.plot(rpm_w[order_rpm], amp[order_rpm, i1], color="k", lw=1.2, label=f"{direction} (mesh order)")
    if "steady" in rec:
        s = rec["steady"]
        a1.plot(s["speed_rpm"], np.asarray(s["up"]["amplitude_m"]) * UM, "o", ms=3.5, color="tab:blue",
                label="steady, sweep up")
        a1.plot(s["speed_rpm"], np.asarray(s["down"]["amplitude_m"]) * UM, "s", ms=4.5, mfc="none",
                color="tab:orange", label="steady, sweep down")
    a1.set_ylabel("mesh-order DTE amplitude (µm)")
    a1.legend(loc="best")
    rpm = np.asarray(rec["speed_rpm"])
    a2.plot(rpm, np.asarray(rec["mesh_force_n"]) / 1e3, color="0.3", lw=0.3)
    a2.axhline(rec["static_mesh_force_n"] / 1e3, color="tab:red", lw=0.8, ls="--", label="static mesh force")
    a2.set_ylabel("mesh force (kN)")
    a2.set_xlabel("pinion speed (rpm)")
    a2.legend(loc="upper right")
    a2.set_xlim(min(rec["rpm0"], rec["rpm1"]), max(rec["rpm0"], rec["rpm1"]))
    return save(fig, path)
