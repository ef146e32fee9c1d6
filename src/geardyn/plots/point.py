"""The point figure: time history with the backlash bands, phase portrait, section points, multipliers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Patch

from geardyn import models
from geardyn.analyses.attractor import Attractor
from geardyn.numerics.integrate import flow
from geardyn.models.params import GearParams
from geardyn.plots.style import (APART, BACK, IMPACT_WORDS, OMEGA, contact_names, motion_words, save, shade_backlash,
                                 styled)

_SAMPLES = 400   # samples per forcing period in the point figure


@dataclass(frozen=True)
class PointUnits:
    """A point of a --gear pair in the engineer's units: factors from the model's values to the drawn ones.

    ``time`` (ms per unit of tau), ``contact`` (µm per unit of the contact coordinate),
    ``rate`` (mm/s per unit of its tau-derivative), ``force`` (N per unit of DLC: the static
    mesh force); ``speed_rpm`` the pinion speed and ``mesh_hz`` the mesh frequency of the title.
    """

    time: float
    contact: float
    rate: float
    force: float
    speed_rpm: float
    mesh_hz: float

    @classmethod
    def of(cls, scales, params) -> PointUnits:
        """The units of a pair's `geardyn.physical.gearpair.Scales` at ``params``."""
        return cls(time=scales.time * 1e3, contact=scales.length * 1e6,
                   rate=scales.length / scales.time * 1e3, force=params.fm * scales.force,
                   speed_rpm=scales.speed_rpm(params.omega), mesh_hz=scales.mesh_frequency_hz(params.omega))



@styled
def draw_point(params: GearParams, att: Attractor, periods_shown: int | None = None,
               units: PointUnits | None = None):
    """Time history of the contact coordinate (x5 of gear6, x of sdof) with the +-b bands,
    phase portrait, section points, multipliers.

    A periodic orbit is drawn over its period; other motion over ``periods_shown``
    (12) periods from its section point. With ``units`` (a --gear pair) time is in ms,
    the relative displacement (DTE) in µm, its rate in mm/s, and the title gives the
    speed in rpm, the half backlash in µm and the peak mesh force in N.
    """
    n = att.period if isinstance(att.period, int) else (periods_shown or 12)
    t = np.linspace(0.0, n * params.period, _SAMPLES * n + 1)
    fl = flow(params, att.state, n, t_eval=t, max_events=10_000).raise_on_failure()
    model = models.of(params)
    surf = model.surfaces[model.contact]
    c, v = surf.component, surf.rate     # x5, x6 of the 6-state model
    xc, xv = contact_names(model)
    bn = model.contact_clearance           # b
    u = units or PointUnits(1.0, 1.0, 1.0, 1.0, float("nan"), float("nan"))
    b = getattr(params, bn) * u.contact
    x5, x6 = fl.x[:, c] * u.contact, fl.x[:, v] * u.rate
    t = t * u.time
    if units is None:
        tl, xl, vl, bl = r"$\tau$", f"${xc}$", f"${xv} = {xc}'$", f"${bn}$"
    else:
        tl, xl, vl, bl = "time (ms)", f"DTE ${xc}$ (µm)", "DTE rate (mm/s)", "$b_h$"
    pad = 0.08 * (x5.max() - x5.min() + 1e-9)
    x5_range = (min(x5.min(), -b) - pad, max(x5.max(), b) + pad)

    # A periodic orbit's few section points are the red dots of the phase portrait: no panel of
    # their own; the time history then takes the whole top row. Non-periodic motion keeps the
    # section panel for its cloud of points.
    periodic = att.floquet is not None
    mosaic = [["history", "history"], ["phase", "mult"]] if periodic else \
        [["history", "phase"], ["section", "mult"]]
    fig, axes = plt.subplot_mosaic(mosaic, figsize=(9.5, 7.6), layout="constrained")
    ax = axes["history"]
    far = x5_range[0] - 10.0 * (x5_range[1] - x5_range[0])   # below the axis, in any unit
    shade_backlash(ax, b, far=far)
    ax.plot(t, x5, color="k", lw=1.0)
    mesh = fl.crossings.clearance == model.contact
    ax.plot(fl.crossings.time[mesh] * u.time, fl.crossings.state[mesh, c] * u.contact, "o", ms=3,
            color="tab:blue")
    over = f"{n} forcing period{'s' if n > 1 else ''}"
    if units is not None:
        over += f" ({n} mesh period{'s' if n > 1 else ''}, {t[-1]:.4g} ms)"
    ax.set(xlim=(t[0], t[-1]), ylim=x5_range, xlabel=tl,
           ylabel=f"${xc}$ (dynamic transmission error)" if units is None else xl,
           title=f"time history over {over}")

    ax = axes["phase"]
    shade_backlash(ax, b, horizontal=False, far=far)
    ax.plot(x5, x6, color="k", lw=0.9)
    shown = fl.x[::_SAMPLES]   # the section points of the stretch drawn (samples at tau = k T)
    ax.plot(shown[:, c] * u.contact, shown[:, v] * u.rate, "o", ms=4, color="tab:red", zorder=3)
    ax.set(xlim=x5_range, xlabel=xl, ylabel=vl,
           title=f"phase portrait and its {len(att.strobe)} section point"
                 f"{'s' if len(att.strobe) > 1 else ''}" if periodic else "phase portrait")

    if not periodic:
        ax = axes["section"]
        ax.plot(att.strobe[:, c] * u.contact, att.strobe[:, v] * u.rate, ".",
                ms=3 if len(att.strobe) > 50 else 8, color="tab:red")
        ax.set(xlabel=xl, ylabel=vl if units is not None else f"${xv}$",
               title=rf"Poincare section $\tau = 0$ mod $T$ ({len(att.strobe)} point"
                     f"{'s' if len(att.strobe) > 1 else ''})")

    _draw_multipliers(axes["mult"], att)
    bs = bl.strip("$")
    handles = [Patch(color=APART, alpha=0.6, label=f"teeth apart, $|{xc}| < {bs}$"),
               Patch(color=BACK, alpha=0.5, label=f"back-side contact, ${xc} < -{bs}$"),
               plt.Line2D([], [], color="tab:blue", marker="o", ms=3, ls="none",
                          label=f"located crossings of ${xc} = \\pm {bs}$"),
               plt.Line2D([], [], color="tab:red", marker="o", ms=4, ls="none",
                          label=r"section points, $\tau = 0$ mod $T$" if units is None
                          else "section points, once per mesh period")]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, frameon=False)
    m = att.metrics
    if units is None:
        fig.suptitle(f"{bn} = {b:g}, {OMEGA} = {params.omega:g}:  {motion_words(att)}, "
                     f"{IMPACT_WORDS[m.impact]}, I/P {att.label};  DC1 = {m.dc1:.3f}, DC2 = {m.dc2:.3f}, "
                     f"DLC = {m.dlc:.3f}")
    else:
        peak = m.dlc * u.force
        fig.suptitle(f"{u.speed_rpm:.5g} rpm (mesh {u.mesh_hz:.5g} Hz), half backlash {b:.4g} µm:  "
                     f"{motion_words(att)}, {IMPACT_WORDS[m.impact]}, I/P {att.label}\n"
                     f"DC1 = {m.dc1:.3f}, DC2 = {m.dc2:.3f};  peak mesh force "
                     f"{'n/a' if not np.isfinite(peak) else f'{peak:.0f} N'} "
                     f"(static {u.force:.0f} N, K_v = {m.dlc:.3f})")
    return fig


def _draw_multipliers(ax, att: Attractor):
    """Multipliers against the unit circle; for non-periodic motion a sentence instead."""
    fq = att.floquet
    if fq is None:   # no orbit, no multipliers: say so in an empty panel (no axes to overlap)
        ax.set_axis_off()
        lyap = ("" if att.lyapunov is None
                else f"\nlargest Lyapunov exponent {att.lyapunov:.3g} per unit $\\tau$")
        ax.text(0.5, 0.5, f"{motion_words(att)}:\nno periodic orbit, so no Floquet multipliers{lyap}",
                ha="center", va="center", transform=ax.transAxes, wrap=True)
        ax.set_title("Floquet multipliers")
        return
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8)
    ax.axhline(0, color="0.85", lw=0.6)
    ax.axvline(0, color="0.85", lw=0.6)
    mu = fq.multipliers
    ax.plot(mu.real, mu.imag, "x", ms=8, mew=2, color="tab:blue")
    lead = fq.leading
    ax.annotate(f"{lead.real:.4f}" + (f" {'+' if lead.imag >= 0 else '-'} {abs(lead.imag):.4f}i"
                                      if fq.kind == "NS" else ""),
                (lead.real, lead.imag), xytext=(-4 if lead.real < 0 else 0, 12), textcoords="offset points",
                ha="left" if lead.real < 0 else "center",     # inside the panel at the left edge too
                fontsize=8, color="tab:blue")
    state = "stable" if fq.stable else f"unstable ({fq.kind})"
    ax.set_title(rf"Floquet multipliers: max $|\mu|$ = {fq.max_modulus:.4f}, {state}")
    r = max(1.15, 1.1 * fq.max_modulus)
    ax.set(aspect="equal", xlabel="Re", ylabel="Im", xlim=(-r, r), ylim=(-r, r))


def point_figure(params: GearParams, att: Attractor, path: str | Path, periods_shown: int | None = None,
                 units: PointUnits | None = None):
    """Write `draw_point`'s figure to ``path`` (.png, .pdf, .svg); returns the path."""
    return save(draw_point(params, att, periods_shown, units), path)
