"""Figures (presentation layer; the numerics never import this module)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from geardyn.attractor import Attractor  # noqa: E402
from geardyn.integrate import flow  # noqa: E402
from geardyn.params import GearParams  # noqa: E402

_STYLE = {"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 8,
          "savefig.dpi": 160, "savefig.bbox": "tight"}
_CONTACT_BANDS = (("#f4d7a1", "teeth apart, |x5| < b"), ("#f2a7a7", "back-side contact, x5 < -b"))


def _shade_backlash(ax, b, horizontal=True):
    span = ax.axhspan if horizontal else ax.axvspan
    lo = -10.0
    span(-b, b, color=_CONTACT_BANDS[0][0], alpha=0.6, lw=0, label=_CONTACT_BANDS[0][1])
    span(lo, -b, color=_CONTACT_BANDS[1][0], alpha=0.5, lw=0, label=_CONTACT_BANDS[1][1])


def point_figure(params: GearParams, att: Attractor, path: str | Path, periods_shown: int | None = None):
    """Time history of x5 with the +-b bands, phase portrait, section points, multipliers."""
    n = att.period if isinstance(att.period, int) else (periods_shown or 12)
    samples = 400 * n
    t = np.linspace(0.0, n * params.period, samples + 1)
    fl = flow(params, att.state, n, t_eval=t, max_events=10_000).raise_on_failure()
    x5, x6 = fl.x[:, 4], fl.x[:, 5]
    pad = 0.08 * (x5.max() - x5.min() + 1e-9)
    ylim = (min(x5.min(), -params.b) - pad, max(x5.max(), params.b) + pad)

    with plt.rc_context(_STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(9.5, 7.2), layout="constrained")
        ax = axes[0, 0]
        _shade_backlash(ax, params.b)
        ax.plot(t, x5, color="k", lw=1.0)
        ev = fl.crossings
        mesh = ev.clearance == 2
        ax.plot(ev.time[mesh], ev.state[mesh, 4], "o", ms=3, color="tab:blue", label="located crossings")
        ax.set(xlim=(t[0], t[-1]), ylim=ylim, xlabel=r"$\tau$", ylabel=r"$x_5$ (DTE)",
               title=f"time history over {n} period{'s' if n > 1 else ''}")
        ax.legend(loc="best", framealpha=0.9)

        ax = axes[0, 1]
        _shade_backlash(ax, params.b, horizontal=False)
        ax.plot(x5, x6, color="k", lw=0.9)
        ax.plot(att.strobe[:, 4], att.strobe[:, 5], "o", ms=4, color="tab:red", label=r"section $\tau = 0$")
        ax.set(xlim=ylim, xlabel=r"$x_5$", ylabel=r"$x_6 = x_5'$", title="phase portrait")
        ax.legend(loc="best", framealpha=0.9)

        ax = axes[1, 0]
        ax.plot(att.strobe[:, 4], att.strobe[:, 5], ".", ms=3 if len(att.strobe) > 50 else 8,
                color="tab:red")
        ax.set(xlabel=r"$x_5$", ylabel=r"$x_6$",
               title=f"Poincare section ({len(att.strobe)} points)")

        ax = axes[1, 1]
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8)
        ax.axhline(0, color="0.8", lw=0.6)
        ax.axvline(0, color="0.8", lw=0.6)
        if att.floquet is not None:
            mu = att.floquet.multipliers
            ax.plot(mu.real, mu.imag, "x", ms=8, mew=2, color="tab:blue")
            ax.set_title(f"Floquet multipliers (max |mu| = {att.floquet.max_modulus:.4f})")
        else:
            ax.text(0, 0, f"{att.kind}: no multipliers\nlargest Lyapunov exponent {att.lyapunov:.3g}",
                    ha="center", va="center")
            ax.set_title("Floquet multipliers")
        ax.set(aspect="equal", xlabel="Re", ylabel="Im")
        r = max(1.15, 1.1 * (att.floquet.max_modulus if att.floquet is not None else 1))
        ax.set(xlim=(-r, r), ylim=(-r, r))
        fig.suptitle(f"b = {params.b:g}, $\\Omega$ = {params.omega:g}:  {att.kind}, I/P {att.label}, "
                     f"DC1 = {att.metrics.dc1:.3f}, DC2 = {att.metrics.dc2:.3f}, "
                     f"DLC = {att.metrics.dlc:.3f}")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
        plt.close(fig)
    return path
