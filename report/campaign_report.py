"""The campaign report: one page with a summary table per configuration combination
(success, collisions, sim seconds median and p95, recoveries by kind), and, for a sweep,
a plot of success and mission time against the swept values.

``index.html`` (from ``templates/campaign.html.j2``) sits beside ``campaign.json`` and
``sweep.png`` (matplotlib); every file is written atomically, the page last.
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import Any, Sequence

import jinja2
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bt_executor.common.atomic_files import atomic_write_bytes

_TEMPLATES = jinja2.Environment(loader=jinja2.PackageLoader("bt_executor.report", "templates"),
                                autoescape=True, undefined=jinja2.StrictUndefined)
PLOT = "sweep.png"


def write_campaign_report(out_dir: str | Path, combinations: Sequence[dict[str, Any]],
                          keys: Sequence[str] = ()) -> Path:
    """Writes ``index.html`` (and ``sweep.png`` when ``keys`` are swept) into ``out_dir``.

    Args:
        out_dir: the campaign's folder (it exists: campaign.json is there).
        combinations: one campaign summary each, with its ``settings`` (key -> value).
        keys: the swept keys, in the order of the ``--set`` options.

    Returns:
        The path of ``index.html``.
    """
    out = Path(out_dir)
    plotted = bool(keys) and len(combinations) > 1
    if plotted:
        atomic_write_bytes(out / PLOT, draw_sweep(combinations, keys))
    rows = [{"settings": ", ".join(f"{key} = {summary['settings'][key]}" for key in keys) or "shipped configuration",
             "missions": summary["missions"], "successes": summary["successes"],
             "success_percent": f"{100.0 * summary['success_rate']:.1f}", "collisions": summary["collisions"],
             "median": _seconds(summary["sim_seconds_median"]), "p95": _seconds(summary["sim_seconds_p95"]),
             "recoveries": summary["recoveries_by_kind"], "failures": summary["failure_reasons_by_kind"]}
            for summary in combinations]
    page = _TEMPLATES.get_template("campaign.html.j2").render(rows=rows, keys=list(keys),
                                                               plot=PLOT if plotted else None)
    return atomic_write_bytes(out / "index.html", page.encode())


def draw_sweep(combinations: Sequence[dict[str, Any]], keys: Sequence[str], dpi: int = 96) -> bytes:
    """Returns a PNG of the success rate and the sim seconds per mission (median, with the
    p95 above it) against the swept values: on a numeric axis when one key is swept with
    numbers, else one labelled place per combination."""
    values = [summary["settings"][keys[0]] for summary in combinations]
    numeric = len(keys) == 1 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    x = values if numeric else list(range(len(combinations)))
    labels = [", ".join(str(summary["settings"][key]) for key in keys) for summary in combinations]
    figure = Figure(figsize=(8.0, 5.0), dpi=dpi)
    FigureCanvasAgg(figure)
    success, time = figure.subplots(2, 1, sharex=True)
    success.plot(x, [100.0 * s["success_rate"] for s in combinations], marker="o", color="tab:green")
    success.set_ylabel("success (%)")
    success.set_ylim(0.0, 105.0)
    time.plot(x, [s["sim_seconds_median"] for s in combinations], marker="o", label="median", color="tab:blue")
    time.plot(x, [s["sim_seconds_p95"] for s in combinations], marker="^", linestyle="--", label="p95",
              color="tab:orange")
    time.set_ylabel("sim s per mission")
    time.legend(loc="best")
    time.set_xlabel(keys[0] if len(keys) == 1 else " x ".join(keys))
    if not numeric:
        time.set_xticks(x, labels, rotation=20, ha="right")
    for axes in (success, time):
        axes.grid(True, alpha=0.3)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def _seconds(value: Any) -> str:
    return "none" if value is None else f"{float(value):.1f}"
