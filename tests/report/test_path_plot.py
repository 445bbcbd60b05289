"""The path picture draws where each tube started (a ring) and ended (a disc) in the
tube's colour, the boards, and a scale bar and a legend."""
import cv2
import numpy as np

from bt_executor.report.path_plot import Board, PathScene, TubeTrack, draw_path

HOTPINK_BGR = np.array([180, 105, 255])


def _image(scene):
    return cv2.imdecode(np.frombuffer(draw_path(scene), np.uint8), cv2.IMREAD_COLOR)


def _pink_pixels(image):
    return int(np.count_nonzero(np.all(np.abs(image.astype(int) - HOTPINK_BGR) < 20, axis=2)))


def test_a_tube_is_drawn_in_its_colour_at_its_start_and_end():
    arena = PathScene(half_x=1.5, half_y=1.0, boards=[Board(1, ((0.0, 0.9), (0.2, 0.9), (0.2, 0.92), (0.0, 0.92)))])
    moved = PathScene(half_x=1.5, half_y=1.0, boards=arena.boards,
                      tubes=[TubeTrack("pink", start=(-1.0, -0.5), end=(1.0, 0.5))])
    legend_only = PathScene(half_x=1.5, half_y=1.0, boards=arena.boards,
                            tubes=[TubeTrack("pink", start=None, end=None)])

    assert _pink_pixels(_image(arena)) == 0
    # The legend's swatch alone is far less than the ring, the disc and the arrow between them.
    assert _pink_pixels(_image(moved)) > _pink_pixels(_image(legend_only)) + 150 > 150


def test_the_picture_reads_at_100_percent():
    image = _image(PathScene(half_x=1.5, half_y=1.0, path=[(0.0, 0.0), (1.0, 0.0)], robot=(1.0, 0.0, 0.0)))

    height, width = image.shape[:2]
    assert 600 <= width <= 1200 and 300 <= height <= 900
