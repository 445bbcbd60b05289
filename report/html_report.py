"""The mission report: one folder with an HTML page that opens without a server.

``index.html`` (from the Jinja2 template ``templates/report.html.j2``) ties together
the summary and tables of the tubes and the recoveries, the top-down path
(``topdown.png``) and the timeline (``timeline.svg``), both drawn with matplotlib, the
overview picture of the tree (``tree.svg``, ``tree.dot``), the camera frames at key
moments with perception drawn on them (``frames/``), the mission JSON
(``mission.json``) and what the pictures were drawn from (``report.json``: the scene,
the spans, the recoveries, the frames' labels), from which ``read_report`` gives the
report back, e.g. to redraw it with the simulator's truth. Every file is written
atomically, the page last.
``.report_files`` lists what the report wrote: a later report in the same folder
removes the frames of this one that it does not write again, and never touches a
file no report wrote.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

import cv2
import jinja2
import numpy as np

from bt_executor.common.atomic_files import atomic_write_bytes
from bt_executor.report.path_plot import Board, PathScene, TubeTrack, draw_path
from bt_executor.report.timeline import Span
from bt_executor.report.timeline_plot import draw_timeline


# The list of the files a report wrote, relative to its folder, one a line.
WRITTEN_LIST = ".report_files"
# What the pictures were drawn from, as JSON.
REPORT_DATA = "report.json"
# Summary entries the page shows as tables of their own.
TABLED = frozenset({"recoveries", "tubes", "world", "operator_requests", "plan_why", "collision_events"})

_TEMPLATES = jinja2.Environment(loader=jinja2.PackageLoader("bt_executor.report", "templates"),
                                autoescape=True, undefined=jinja2.StrictUndefined)


@dataclass(frozen=True)
class KeyFrame:
    """A camera frame worth showing, with perception already drawn on it."""

    time_s: float
    label: str
    image: np.ndarray


@dataclass(frozen=True)
class TreePicture:
    """The tree's overview picture: Graphviz dot, and svg when Graphviz made one."""

    dot: str
    svg: Optional[bytes] = None


@dataclass(frozen=True)
class ReportParts:
    """A report's parts, as ``write_report`` takes them."""

    summary: dict[str, Any]
    scene: PathScene
    spans: list[Span]
    recoveries: list[dict[str, Any]]
    frames: list[KeyFrame]
    tree: Optional[TreePicture]


def write_report(out_dir: str | Path, summary: dict[str, Any], scene: PathScene,
                 spans: Sequence[Span], recoveries: Sequence[dict[str, Any]],
                 frames: Sequence[KeyFrame], tree: Optional[TreePicture] = None) -> Path:
    """Writes the report folder.

    Args:
        out_dir: the folder (created if needed).
        summary: the mission JSON (success, final_state, sim_seconds, ...).
        scene: what the top-down picture shows: arena, boards, path, tubes' start and end.
        spans: timeline spans (any depths) from ``TimelineRecorder.intervals``.
        recoveries: recoveries used, each with ``time`` and ``kind``, and ``step``
            and ``cause`` where known.
        frames: key camera frames.
        tree: the tree's overview picture, if any.

    Returns:
        The path of ``index.html``.
    """
    out = Path(out_dir)
    (out / "frames").mkdir(parents=True, exist_ok=True)
    earlier = written_before(out)
    frame_names = [f"frames/{index:02d}_{_slug(frame.label)}.png" for index, frame in enumerate(frames)]
    tree_names = [] if tree is None else ["tree.dot"] + (["tree.svg"] if tree.svg is not None else [])
    names = {"mission.json", REPORT_DATA, "topdown.png", "timeline.svg", "index.html", *tree_names, *frame_names}
    # Listed before they exist: whatever happens next, no file of ours is taken for the user's.
    _write_list(out, earlier | names)
    atomic_write_bytes(out / "mission.json", (json.dumps(summary, indent=2, sort_keys=True) + "\n").encode())
    data = {"scene": asdict(scene), "spans": [asdict(span) for span in spans], "recoveries": list(recoveries),
            "frames": [{"src": name, "label": frame.label, "time_s": frame.time_s}
                       for name, frame in zip(frame_names, frames)]}
    atomic_write_bytes(out / REPORT_DATA, (json.dumps(data, indent=1) + "\n").encode())
    atomic_write_bytes(out / "topdown.png", draw_path(scene))
    atomic_write_bytes(out / "timeline.svg", draw_timeline(spans, recoveries))
    if tree is not None:
        atomic_write_bytes(out / "tree.dot", tree.dot.encode())
        if tree.svg is not None:
            atomic_write_bytes(out / "tree.svg", tree.svg)
    for name, frame in zip(frame_names, frames):
        _write_png(out / name, frame.image)
    page = _TEMPLATES.get_template("report.html.j2").render(
        success=bool(summary.get("success")),
        summary_rows=[(name, plain(value)) for name, value in sorted(summary.items()) if name not in TABLED],
        world_rows=[(name, plain(value)) for name, value in summary.get("world", {"kind": "nominal"}).items()],
        tubes=[{"name": tube.name, "start": _point(tube.start), "end": _point(tube.end),
                "standing": plain(tube.standing), "held": plain(tube.held), "placed_tag": tube.placed_tag or "none"}
               for tube in scene.tubes],
        belief=scene.belief, path_caption=scene.caption, path_picture="topdown.png", timeline_picture="timeline.svg", spans=spans,
        recoveries=[{"time": float(r.get("time", 0.0)), "kind": r.get("kind"), "step": r.get("step", ""),
                     "cause": r.get("cause", "")} for r in recoveries],
        operator_requests=[_request_row(entry) for entry in summary.get("operator_requests", [])],
        collision_events=summary.get("collision_events", []),
        plan_why=[_why_row(entry) for entry in summary.get("plan_why", [])],
        tree_picture="tree.svg" if "tree.svg" in tree_names else None,
        tree_dot="tree.dot" if tree_names else None,
        frames=[{"src": name, "label": frame.label, "time_s": frame.time_s} for frame, name in zip(frames, frame_names)])
    atomic_write_bytes(out / "index.html", page.encode())
    # An earlier report's frames would show up beside this run's; only frames it listed go.
    for name in sorted(earlier - names):
        if Path(name).parent == Path("frames"):
            (out / name).unlink(missing_ok=True)
    _write_list(out, names)
    return out / "index.html"


def _why_row(entry: dict[str, Any]) -> dict[str, Any]:
    """One planned action's choice (``PlannedAction.why_record``) as the page's table shows it."""
    runner_up = entry.get("runner_up")
    return {"action": entry.get("action"), "q": plain(entry.get("q")),
            "runner_up": "none (the only valid action)" if runner_up is None else runner_up,
            "runner_up_q": "" if entry.get("runner_up_q") is None else plain(entry.get("runner_up_q"))}


def _request_row(entry: dict[str, Any]) -> dict[str, Any]:
    """One operator request (``OperatorDesk.history``) as the page's table shows it."""
    answer = entry.get("answer")
    return {"id": entry.get("id"), "time": float(entry.get("time", 0.0)), "kind": entry.get("kind"),
            "action": entry.get("action", ""), "what": entry.get("what", ""), "where": entry.get("where", ""),
            "answer": "not answered" if not answer else answer.get("answer"),
            "answered": "" if not answer else f"{float(answer.get('time', 0.0)):.1f} s, by {answer.get('by')}"}


def read_report(folder: str | Path) -> ReportParts:
    """Returns the parts of the report ``write_report`` wrote in ``folder``.

    Raises:
        OSError: a file of the report is missing.
        ValueError: a file of the report is not what ``write_report`` writes.
    """
    folder = Path(folder)
    data = json.loads((folder / REPORT_DATA).read_text())
    scene = data["scene"]
    frames = []
    for frame in data["frames"]:
        image = cv2.imread(str(folder / frame["src"]))
        if image is None:
            raise ValueError(f"{folder / frame['src']}: not an image")
        frames.append(KeyFrame(time_s=float(frame["time_s"]), label=frame["label"], image=image))
    svg = folder / "tree.svg"
    dot = folder / "tree.dot"
    return ReportParts(
        summary=json.loads((folder / "mission.json").read_text()),
        scene=PathScene(**{**scene, "path": [tuple(point) for point in scene["path"]],
                           "boards": [Board(tag_id=board["tag_id"], corners=tuple(tuple(c) for c in board["corners"]))
                                      for board in scene["boards"]],
                           "tubes": [TubeTrack(**{**tube, "start": _pair(tube["start"]), "end": _pair(tube["end"])})
                                     for tube in scene["tubes"]],
                           "robot": None if scene["robot"] is None else tuple(scene["robot"]),
                           "centre": tuple(scene["centre"]),
                           "clutter": tuple(tuple(tuple(corner) for corner in footprint)
                                            for footprint in scene.get("clutter", ()))}),
        spans=[Span(**span) for span in data["spans"]], recoveries=list(data["recoveries"]), frames=frames,
        tree=TreePicture(dot=dot.read_text(), svg=svg.read_bytes() if svg.is_file() else None)
        if dot.is_file() else None)


def _pair(value: Optional[Sequence[float]]) -> Optional[tuple[float, float]]:
    return None if value is None else (float(value[0]), float(value[1]))


def plain(value: Any) -> str:
    """A summary value as words and numbers a person reads, not JSON."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, dict):
        return "; ".join(f"{key}: {plain(item)}" for key, item in value.items()) or "none"
    if isinstance(value, (list, tuple)):
        return ", ".join(f"({plain(item)})" if isinstance(item, (list, tuple)) else plain(item)
                         for item in value) or "none"
    return str(value)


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


def _point(point: Optional[tuple[float, float]]) -> str:
    return "unknown" if point is None else f"{point[0]:.2f}, {point[1]:.2f}"


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text.lower())[:40]


def _write_png(path: Path, image: np.ndarray) -> None:
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise ValueError(f"{path}: the image could not be encoded as PNG")
    atomic_write_bytes(path, data.tobytes())
