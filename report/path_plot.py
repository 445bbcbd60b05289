"""The report's top-down picture: arena, boards with their tags, the robot's path, and
where each tube started and ended, with a scale bar and a legend (matplotlib).

The scene is plain data, so a run in the simulator (true positions) and a run on the
robot (odometry, tubes where the camera last saw them) draw the same way.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass
from typing import Optional, Sequence

from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

Point = tuple[float, float]

# Matplotlib colour names for the tubes, and a fallback for any other name.
TUBE_COLOURS = {"pink": "hotpink", "green": "limegreen", "blue": "royalblue"}


@dataclass(frozen=True)
class Board:
    """A tag board: its id and the corners of its footprint (metres)."""

    tag_id: int
    corners: tuple[Point, ...]


@dataclass(frozen=True)
class TubeTrack:
    """Where a tube started and ended (``None`` where not known), and how it ended:
    standing, held, at which tag (0: none)."""

    name: str
    start: Optional[Point]
    end: Optional[Point]
    standing: bool = True
    held: bool = False
    placed_tag: int = 0


@dataclass(frozen=True)
class PathScene:
    """What the path picture shows, in metres, x to the right and y up."""

    half_x: float
    half_y: float
    path: Sequence[Point] = ()
    boards: Sequence[Board] = ()
    tubes: Sequence[TubeTrack] = ()
    robot: Optional[tuple[float, float, float]] = None
    # True on the robot: the boards and tubes are where the tree last saw them, not truth.
    belief: bool = False
    # Where the picture's positions come from, in words, shown under it.
    caption: str = ""
    # The middle of the picture: the arena's centre, or on the robot the middle of what was seen.
    centre: Point = (0.0, 0.0)
    # Footprints of the clutter on the floor (a randomized world's).
    clutter: Sequence[tuple[Point, ...]] = ()


def draw_path(scene: PathScene, dpi: int = 100) -> bytes:
    """Returns the scene drawn as a PNG."""
    margin = 0.15
    # The arena drawn about 6 inches wide; the legend goes beside it.
    aspect = (scene.half_y + margin) / (scene.half_x + margin)
    figure = Figure(figsize=(6.5, 6.0 * aspect + 0.5), dpi=dpi)
    axes = figure.add_subplot()
    axes.set_aspect("equal")
    cx, cy = scene.centre
    axes.set_xlim(cx - scene.half_x - margin, cx + scene.half_x + margin)
    axes.set_ylim(cy - scene.half_y - margin, cy + scene.half_y + margin)
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    if not scene.belief:  # on the robot the walls are not known: the picture only spans what was seen
        axes.add_patch(Rectangle((-scene.half_x, -scene.half_y), 2 * scene.half_x, 2 * scene.half_y, fill=False,
                                 edgecolor="dimgray", linewidth=2))
    for footprint in scene.clutter:
        axes.add_patch(Polygon(footprint, closed=True, facecolor="tan", edgecolor="saddlebrown"))
    for board in scene.boards:
        axes.add_patch(Polygon(board.corners, closed=True, facecolor="black"))
        x = sum(c[0] for c in board.corners) / len(board.corners)
        y = sum(c[1] for c in board.corners) / len(board.corners)
        # Beside the board on the side away from the middle: a tube placed there stands on the other.
        above = y >= cy
        axes.annotate(f"tag {board.tag_id}", (x, y), xytext=(0, 10 if above else -10), textcoords="offset points",
                      ha="center", va="bottom" if above else "top", fontsize=10, fontweight="bold", bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.8})
    if len(scene.path) >= 2:
        xs, ys = zip(*scene.path)
        axes.plot(xs, ys, color="darkorange", linewidth=1.5)
        axes.plot(xs[0], ys[0], marker="s", color="darkorange", markersize=7)
    if scene.robot is not None:
        x, y, yaw = scene.robot
        axes.arrow(x, y, 0.15 * math.cos(yaw), 0.15 * math.sin(yaw), width=0.03, color="dimgray",
                   length_includes_head=True)
    for tube in scene.tubes:
        colour = TUBE_COLOURS.get(tube.name, "gray")
        if tube.start is not None:
            axes.plot(*tube.start, marker="o", markersize=10, markerfacecolor="none", markeredgecolor=colour,
                      markeredgewidth=2)
        if tube.end is not None:
            axes.plot(*tube.end, marker="o" if tube.standing else "X", markersize=10, color=colour,
                      markeredgecolor="black")
        if tube.start is not None and tube.end is not None:
            axes.annotate("", tube.end, xytext=tube.start,
                          arrowprops={"arrowstyle": "->", "color": colour, "linestyle": "--", "shrinkA": 6,
                                      "shrinkB": 6})
    axes.add_artist(AnchoredSizeBar(axes.transData, 0.5, "0.5 m", loc="lower right", pad=0.4, sep=4,
                                    frameon=True, size_vertical=0.02))
    axes.legend(handles=_legend(scene), loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, frameon=False)
    out = io.BytesIO()
    # Tight: the legend beside the arena and the axes' labels are never cut.
    figure.savefig(out, format="png", bbox_inches="tight", pad_inches=0.1)
    return out.getvalue()


def _legend(scene: PathScene) -> list[Line2D]:
    handles = [
        Line2D([], [], color="darkorange", marker="s", markevery=[0], label="robot path (odometry, from start)" if scene.belief else "robot path (from start)"),
        Line2D([], [], linestyle="none", marker=r"$\rightarrow$", color="dimgray", markersize=12,
               label="robot at the end, heading"),
        Line2D([], [], linestyle="none", marker="s", color="black",
               label="tag, where last seen (belief)" if scene.belief else "tag board"),
        Line2D([], [], linestyle="none", marker="o", markerfacecolor="none", markeredgecolor="black",
               markersize=10, label="tube first seen (belief)" if scene.belief else "tube at the start"),
        Line2D([], [], linestyle="none", marker="o", color="gray", markeredgecolor="black", markersize=10,
               label="tube last seen (belief)" if scene.belief else "tube at the end"),
    ]
    if scene.clutter:
        handles.append(Line2D([], [], linestyle="none", marker="s", color="tan", markeredgecolor="saddlebrown",
                              label="clutter"))
    if any(not tube.standing for tube in scene.tubes):
        handles.append(Line2D([], [], linestyle="none", marker="X", color="gray", markeredgecolor="black",
                              markersize=10, label="tube fallen over"))
    handles += [Line2D([], [], color=TUBE_COLOURS.get(tube.name, "gray"), linewidth=4, label=f"{tube.name} tube")
                for tube in scene.tubes]
    return handles

