"""The mission report: one folder with an HTML page that opens without a server.

``index.html`` ties together the top-down path (``topdown.png``), a timeline of the
subtrees and recoveries (inline SVG), the camera frames at key moments with
perception drawn on them (``frames/``), and the mission JSON (``mission.json``).
Every file is written atomically, the page last. ``.report_files`` lists what the
report wrote: a later report in the same folder removes the frames of this one that
it does not write again, and never touches a file no report wrote.
"""
from __future__ import annotations

import hashlib
import html
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import cv2
import numpy as np

from bt_executor.common.atomic_files import atomic_write_bytes
from bt_executor.report.timeline import Span


# The list of the files a report wrote, relative to its folder, one a line.
WRITTEN_LIST = ".report_files"


@dataclass(frozen=True)
class KeyFrame:
    """A camera frame worth showing, with perception already drawn on it."""

    time_s: float
    label: str
    image: np.ndarray


def write_report(out_dir: str | Path, summary: dict[str, Any], topdown: np.ndarray,
                 spans: Sequence[Span], recoveries: Sequence[dict[str, Any]],
                 frames: Sequence[KeyFrame]) -> Path:
    """Writes the report folder.

    Args:
        out_dir: the folder (created if needed).
        summary: the mission JSON (success, final_state, sim_seconds, ...).
        topdown: BGR top-down picture of the world and the robot's path.
        spans: timeline spans (any depths) from ``TimelineRecorder.intervals``.
        recoveries: recoveries used, each with at least ``time`` and ``kind``.
        frames: key camera frames.

    Returns:
        The path of ``index.html``.
    """
    out = Path(out_dir)
    (out / "frames").mkdir(parents=True, exist_ok=True)
    earlier = written_before(out)
    frame_names = [f"frames/{index:02d}_{_slug(frame.label)}.png" for index, frame in enumerate(frames)]
    names = {"mission.json", "topdown.png", "index.html", *frame_names}
    # Listed before they exist: whatever happens next, no file of ours is taken for the user's.
    _write_list(out, earlier | names)
    atomic_write_bytes(out / "mission.json", (json.dumps(summary, indent=2, sort_keys=True) + "\n").encode())
    _write_png(out / "topdown.png", topdown)
    for name, frame in zip(frame_names, frames):
        _write_png(out / name, frame.image)
    page = _page(summary, spans, recoveries, frames, frame_names)
    atomic_write_bytes(out / "index.html", page.encode())
    # An earlier report's frames would show up beside this run's; only frames it listed go.
    for name in sorted(earlier - names):
        if Path(name).parent == Path("frames"):
            (out / name).unlink(missing_ok=True)
    _write_list(out, names)
    return out / "index.html"


def written_before(out_dir: str | Path) -> set[str]:
    """Returns the files (relative to ``out_dir``) an earlier report there listed as its own."""
    try:
        return set((Path(out_dir) / WRITTEN_LIST).read_text().split())
    except FileNotFoundError:
        return set()


def foreign_frames(out_dir: str | Path) -> list[Path]:
    """Returns what ``out_dir/frames`` holds that no report wrote: a new report there could
    replace such a file with a frame of the same name, so a caller refuses the folder."""
    frames = Path(out_dir) / "frames"
    if not frames.is_dir():
        return []
    ours = written_before(out_dir)
    return sorted(path for path in frames.iterdir() if f"frames/{path.name}" not in ours)


def _write_list(out: Path, names: set[str]) -> None:
    atomic_write_bytes(out / WRITTEN_LIST, "".join(f"{name}\n" for name in sorted(names)).encode())


def _page(summary, spans, recoveries, frames, frame_names) -> str:
    success = bool(summary.get("success"))
    verdict = "succeeded" if success else "failed"
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(json.dumps(v))}</td></tr>"
                   for k, v in sorted(summary.items()))
    recovery_items = "".join(
        f"<li>{float(r.get('time', 0.0)):.1f} s: {html.escape(str(r.get('kind')))}"
        f"{' - ' + html.escape(str(r['detail'])) if r.get('detail') else ''}</li>" for r in recoveries
    ) or "<li>none</li>"
    figures = "".join(
        f'<figure class="keyframe"><img src="{name}" alt="{html.escape(f.label)}">'
        f"<figcaption>{f.time_s:.1f} s: {html.escape(f.label)}</figcaption></figure>"
        for f, name in zip(frames, frame_names))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Mission report</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; color: #222; }}
.verdict.ok {{ color: #1a7f37; }} .verdict.fail {{ color: #b42318; }}
table {{ border-collapse: collapse; }} th, td {{ border: 1px solid #ccc; padding: 2px 8px; text-align: left; }}
.keyframe {{ display: inline-block; margin: 4px; }} .keyframe img {{ width: 250px; }}
</style></head>
<body>
<h1>Mission report: <span id="verdict" class="verdict {'ok' if success else 'fail'}">{verdict}</span></h1>
<section id="summary"><h2>Summary</h2><table>{rows}</table>
<p><a href="mission.json">mission.json</a></p></section>
<section id="path"><h2>Path</h2><img id="topdown" src="topdown.png" alt="top-down view of the robot's path"></section>
<section id="timeline"><h2>Timeline</h2>{_timeline_svg(spans, recoveries)}
<ul id="recoveries">{recovery_items}</ul></section>
<section id="frames"><h2>Camera at key moments</h2>{figures or '<p>no frames</p>'}</section>
<script>
// Marks how many pictures decoded, so a reader (or a test) can tell a broken link.
window.addEventListener("load", function () {{
  var ok = Array.prototype.filter.call(document.images, function (i) {{ return i.complete && i.naturalWidth > 0; }});
  document.body.setAttribute("data-images-loaded", String(ok.length));
  document.body.setAttribute("data-images-total", String(document.images.length));
}});
</script>
</body></html>
"""


def _timeline_svg(spans: Sequence[Span], recoveries: Sequence[dict[str, Any]]) -> str:
    if not spans:
        return "<p>no timeline</p>"
    depths = sorted({s.depth for s in spans})
    t0 = min(s.start for s in spans)
    t1 = max(max(s.end for s in spans), t0 + 1e-6)
    width, row, left = 900.0, 26.0, 4.0
    scale = (width - 2 * left) / (t1 - t0)
    height = row * len(depths) + 24
    parts = [f'<svg id="timeline-svg" xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" '
             f'height="{height:.0f}" font-size="10">']
    for span in spans:
        y = depths.index(span.depth) * row
        x = left + (span.start - t0) * scale
        w = max((span.end - span.start) * scale, 1.0)
        colour = "#" + hashlib.md5(span.name.encode()).hexdigest()[:6]
        label = html.escape(span.name)
        parts.append(f'<g class="span"><title>{label}: {span.start:.1f}-{span.end:.1f} s</title>'
                     f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{row - 4:.0f}" '
                     f'fill="{colour}" fill-opacity="0.45" stroke="#333" stroke-width="0.5"/>'
                     f'<text x="{x + 2:.1f}" y="{y + 15:.1f}">{label if w > 40 else ""}</text></g>')
    for recovery in recoveries:
        x = left + (float(recovery.get("time", t0)) - t0) * scale
        parts.append(f'<g class="recovery"><title>{html.escape(str(recovery.get("kind")))}</title>'
                     f'<line x1="{x:.1f}" y1="0" x2="{x:.1f}" y2="{height - 20:.0f}" stroke="#d00" '
                     f'stroke-width="2"/></g>')
    parts.append(f'<text x="{left}" y="{height - 6:.0f}">{t0:.0f} s</text>'
                 f'<text x="{width - 40:.0f}" y="{height - 6:.0f}">{t1:.0f} s</text></svg>')
    return "".join(parts)


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text.lower())[:40]


def _write_png(path: Path, image: np.ndarray) -> None:
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise ValueError(f"{path}: the image could not be encoded as PNG")
    atomic_write_bytes(path, data.tobytes())
