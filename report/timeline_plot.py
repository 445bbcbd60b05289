"""The report's timeline: one row per tree level, a bar per span, a numbered red line
per recovery (matplotlib, drawn as SVG).

A bar is labelled only where its name fits inside it, so labels never overlap or
get cut; the page's table lists every span with its times.
"""
from __future__ import annotations

import io
import zlib
from typing import Any, Sequence

from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bt_executor.report.timeline import Span

# Inches: a figure this wide fits a laptop screen at 100 %.
WIDTH = 11.0
ROW_HEIGHT = 0.45
_PALETTE = "tab20"


def draw_timeline(spans: Sequence[Span], recoveries: Sequence[dict[str, Any]], dpi: int = 96) -> bytes:
    """Returns the timeline as SVG bytes.

    Args:
        spans: the spans, any depths; each depth is a row, the shallowest on top.
        recoveries: each with a ``time``; numbered from 1 in the given order.
        dpi: the scale the sizes of text and bars are reckoned at.
    """
    depths = sorted({span.depth for span in spans})
    t0 = min((span.start for span in spans), default=0.0)
    t1 = max(max((span.end for span in spans), default=0.0), t0 + 1.0)
    height = ROW_HEIGHT * max(len(depths), 1) + 1.1
    figure = Figure(figsize=(WIDTH, height), dpi=dpi)
    canvas = FigureCanvasAgg(figure)
    # Fixed margins rather than a layout engine: the bars' sizes in pixels must be
    # known before drawing to decide which labels fit.
    figure.subplots_adjust(left=0.08, right=0.99, bottom=0.7 / height, top=1.0 - 0.4 / height)
    axes = figure.add_subplot()
    axes.set_xlim(t0, t1)
    axes.set_ylim(max(len(depths), 1) - 0.5, -0.5)
    axes.set_yticks(range(len(depths)), [f"depth {depth}" for depth in depths])
    axes.set_xlabel("mission time (s)")
    palette = colormaps[_PALETTE]
    renderer = canvas.get_renderer()
    for span in spans:
        row = depths.index(span.depth)
        colour = palette(zlib.crc32(span.name.encode()) % 20)
        axes.barh(row, max(span.end - span.start, 1e-6), left=span.start, height=0.8, color=colour,
                  edgecolor="dimgray", linewidth=0.5)
        red, green, blue, _ = colour
        # Dark bars take white text: black on them would not read.
        ink = "white" if 0.299 * red + 0.587 * green + 0.114 * blue < 0.5 else "black"
        label = axes.text(span.start + (span.end - span.start) / 2.0, row, span.name, ha="center", va="center",
                          fontsize=8, color=ink, clip_on=True)
        if label.get_window_extent(renderer).width > _pixels(axes, span.end - span.start) - 4:
            label.remove()
    _mark_recoveries(axes, renderer, [float(recovery.get("time", t0)) for recovery in recoveries])
    out = io.BytesIO()
    figure.savefig(out, format="svg")
    return out.getvalue()


def _mark_recoveries(axes, renderer, times: list[float]) -> None:
    """Draws a line per recovery and its number above the axes; a number that would
    touch one to its left goes up a tier, and the figure grows to hold the tiers."""
    tiers: list[float] = []  # the right edge, in pixels, of the last number in each tier
    for number, time in enumerate(times, start=1):
        axes.axvline(time, color="red", linewidth=1.5)
        text = axes.annotate(str(number), (time, 1.0), xycoords=("data", "axes fraction"), xytext=(0, 3),
                             textcoords="offset points",
                             ha="center", va="bottom", fontsize=8, color="red", fontweight="bold")
        extent = text.get_window_extent(renderer)
        tier = next((index for index, edge in enumerate(tiers) if edge < extent.x0), len(tiers))
        if tier == len(tiers):
            tiers.append(0.0)
        tiers[tier] = extent.x1 + 2
        text.set_position((0, 3 + 11 * tier))
    figure = axes.get_figure()
    top = 0.25 + 0.16 * max(len(tiers), 1)
    figure.set_figheight(figure.get_figheight() + top - 0.4)
    height = figure.get_figheight()
    figure.subplots_adjust(bottom=0.7 / height, top=1.0 - top / height)


def _pixels(axes, seconds: float) -> float:
    (x0, _), (x1, _) = axes.transData.transform([(0.0, 0.0), (seconds, 0.0)])
    return x1 - x0

