"""The one-file report: an HTML page with every figure embedded as a data URI.

Nothing on the page is fetched: no script, no style sheet, no font, no image from anywhere
else (the images are base64 PNGs in the page itself), so it opens offline and can be mailed.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

from geardyn.plots.maps import _overlay, draw_ip_map
from geardyn.plots.style import save
from geardyn.store.outputs import REPORT_GENERATOR

_STYLE = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; line-height: 1.45; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; font-size: 0.9em; } td, th { border: 1px solid #ddd; padding: 2px 8px; }
th { background: #f4f4f4; text-align: left; } td.n { text-align: right; font-variant-numeric: tabular-nums; }
img { max-width: 100%; border: 1px solid #eee; } pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; }
.verdict li { margin: 0.3em 0; }
"""


def rated_map_figure(part, rated_rpm: float, rated_um: float, boundaries: list[dict], path, curves=None):
    """The I/P map (physical axes) with the curves, the rated point and the located margins."""
    fig = _overlay(draw_ip_map(part, ", speed swept up"), curves, part)
    ax = fig.axes[0]
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    ax.plot([rated_rpm], [rated_um], marker="*", ms=16, mfc="gold", mec="k", ls="none", zorder=5,
            label="rated point")
    for b in boundaries:
        if b["kind"] is None or not (xlim[0] <= b["speed_rpm"] <= xlim[1] and ylim[0] <= b["backlash_um"] <= ylim[1]):
            continue          # none, or outside the map (the table of margins has it)
        ax.plot([rated_rpm, b["speed_rpm"]], [rated_um, b["backlash_um"]], color="k", lw=0.8, ls="--", zorder=4)
        ax.plot([b["speed_rpm"]], [b["backlash_um"]], marker="o", ms=6, mfc="white", mec="k", ls="none", zorder=5)
        ax.annotate(f"{b['kind']}\n{b['speed_rpm']:,.0f} rpm, {b['backlash_um']:.3g} um",
                    (b["speed_rpm"], b["backlash_um"]), textcoords="offset points", xytext=(4, 6), fontsize=7,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1})
    ax.set(xlim=xlim, ylim=ylim)
    ax.legend(loc="upper right", fontsize=8)
    return save(fig, path)


def data_uri(path) -> str:
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def table(rows: list[tuple], head: tuple | None = None) -> str:
    def cell(v, tag="td"):
        if isinstance(v, float):
            return f'<{tag} class="n">{v:,.6g}</{tag}>'
        return f"<{tag}>{html.escape(str(v))}</{tag}>"
    out = ["<table>"]
    if head:
        out.append("<tr>" + "".join(cell(h, "th") for h in head) + "</tr>")
    out += ["<tr>" + "".join(cell(v) for v in row) + "</tr>" for row in rows]
    return "\n".join(out + ["</table>"])


def report_html(title: str, sections: list[dict]) -> str:
    """The page: each section a dict with ``title`` and any of ``html`` (trusted markup made by
    geardyn), ``sentences``, ``image`` (a PNG path, embedded), ``alt`` and ``commands``."""
    body = [f"<h1>{html.escape(title)}</h1>"]
    for s in sections:
        body.append(f"<h2>{html.escape(s['title'])}</h2>")
        if "sentences" in s:
            body.append('<ul class="verdict">' + "".join(f"<li>{html.escape(t)}</li>" for t in s["sentences"])
                        + "</ul>")
        if "html" in s:
            body.append(s["html"])
        if "image" in s:
            body.append(f'<p><img src="{data_uri(s["image"])}" alt="{html.escape(s.get("alt", s["title"]))}"></p>')
        if s.get("commands"):
            body.append("<p>Reproduce:</p><pre>" + html.escape("\n".join(s["commands"])) + "</pre>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            + REPORT_GENERATOR +
            f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>\n<body>\n"
            + "\n".join(body) + "\n</body></html>\n")
