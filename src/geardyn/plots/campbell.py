"""The Campbell diagram of a gear train: natural frequencies against the mesh orders of each stage."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

from geardyn.plots.style import save


def campbell_figure(a, modes, speed, harmonics, hits, path):
    """Natural frequencies (horizontal) against the mesh orders j z n / 60 of each stage (rays)."""
    lo, hi = speed
    rpm = np.linspace(0.0, hi * 1.02, 2)
    per_rpm = [a.mesh_frequency_per_rpm * float(r) / (2 * math.pi) for r in a.ratios]
    top = max(harmonics * per_rpm[0] * hi, float(modes.frequencies.min())) * 1.05
    fig, ax = plt.subplots(figsize=(8, 5.5), layout="constrained")
    shown = [(k, float(f)) for k, f in enumerate(modes.frequencies) if f <= top]
    for _, f in shown:
        ax.axhline(f, color="0.6", lw=0.8, zorder=1)
    styles = ("-", "--", ":", "-.")
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")
    for m, mesh in enumerate(a.train.meshes):
        for j in range(1, harmonics + 1):
            ax.plot(rpm, j * per_rpm[m] * rpm, color=colours[m % len(colours)], ls=styles[(j - 1) % 4],
                    lw=1.3, label=f"{j} x mesh {mesh.name}", zorder=2)
    if hits:
        ax.plot([h[3] for h in hits], [modes.frequencies[h[0]] for h in hits], "o", ms=5, mfc="none",
                mec="tab:red", mew=1.2, label="resonance", zorder=3)
    ax.axvspan(lo, hi, color="0.93", zorder=0, label="speed range")
    ax.set_xlim(0, hi * 1.05)
    ax.set_ylim(0, top)
    ax.set_xlabel("input speed (rpm)")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title("Campbell diagram: natural frequencies (mean mesh stiffness, numbered) and mesh orders",
                 fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    _mode_labels(fig, ax, shown, top)
    return save(fig, path)


def _mode_labels(fig, ax, shown, top, fontsize=7):
    """The mode numbers right of the axes, spread apart where modes lie close (a leader to each line)."""
    if not shown:
        return
    fig.canvas.draw()                           # the axes' final height, for the gap in Hz
    height = ax.get_window_extent().height * 72.0 / fig.dpi      # points
    gap = 1.25 * fontsize * top / max(height, 1.0)
    ys = [f for _, f in shown]
    for i in range(1, len(ys)):                 # upwards: each at least one gap above the last
        ys[i] = max(ys[i], ys[i - 1] + gap)
    if ys[-1] > top:                            # then down from the top where that ran out
        ys[-1] = top
        for i in range(len(ys) - 2, -1, -1):
            ys[i] = min(ys[i], ys[i + 1] - gap)
    trans = ax.get_yaxis_transform()            # x in axes fraction, y in Hz
    for (k, f), y in zip(shown, ys):
        ax.annotate(f"{k + 1}", (1.0, f), xytext=(1.03, y), xycoords=trans, textcoords=trans,
                    va="center", ha="left", fontsize=fontsize, color="0.35", annotation_clip=False,
                    arrowprops={"arrowstyle": "-", "color": "0.6", "lw": 0.5, "shrinkA": 0, "shrinkB": 1})
