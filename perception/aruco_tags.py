"""ArUco tags of ``DICT_4X4_50``: which accepted ids are in view, where, and how far.

Two OpenCV APIs exist: 4.7 and later (PyPI, 5.x) have ``cv2.aruco.ArucoDetector``;
4.6 (Ubuntu 24.04's ``python3-opencv``, the course handout) has the free function
``cv2.aruco.detectMarkers``. The detector picks the one this OpenCV has by looking
for the class, not by parsing version strings. Distance comes from ``solvePnP``
with the tag's side length: the camera-to-tag-centre distance, in metres.
"""
from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass

import cv2
import numpy as np

from bt_executor.perception.bgr_image import require_bgr_image
from bt_executor.perception.camera_model import bearing_from_pixel

ARUCO_DETECTOR_API = "ArucoDetector"
LEGACY_API = "detectMarkers"

# ArUco's corners come from the contour of the thresholded marker, which runs
# through the centres of its outermost pixels: half a pixel inside its true edges.
# Left alone, that shrinks a 20-pixel tag by 5 % and puts it 5 % too far away.
EDGE_OFFSET_PX = 0.5


@dataclass(frozen=True)
class DetectorTuning:
    """How OpenCV's ArUco detector looks for candidates; the values, and why, are in
    ``config/perception.yaml`` under ``tags.detector``.

    Args:
        adaptive_threshold_window_px: the one adaptive-threshold window, odd, in pixels
            (``adaptiveThreshWinSizeMin`` and ``adaptiveThreshWinSizeMax``).
        min_marker_distance_rate: ``minMarkerDistanceRate``, a share of the marker's perimeter.
        min_marker_perimeter_rate: ``minMarkerPerimeterRate``, a share of the frame's larger side.
        blur_window_px: the window of a second look at every frame, odd, for the tags
            the first missed; 0 for none.
        blur_cell_margin_rate: the second look's ``perspectiveRemoveIgnoredMarginPerCell``,
            the share of each cell's side left out around it when its bit is read.
        blur_border_error_rate: the second look's ``maxErroneousBitsInBorderRate``, the
            share of the black border's bits that may read white.
    """

    adaptive_threshold_window_px: int
    min_marker_distance_rate: float
    min_marker_perimeter_rate: float
    blur_window_px: int
    blur_cell_margin_rate: float
    blur_border_error_rate: float


@dataclass(frozen=True)
class TagDetection:
    """One accepted tag.

    Args:
        tag_id: the ArUco id.
        cx: column of the tag's centre (where its diagonals cross), pixels.
        cy: row of the tag's centre, pixels.
        corners: 4x2 float array, the tag's corners clockwise from its top-left.
        bearing_rad: bearing of the centre, positive to the left.
        distance_m: distance from the camera to the tag's centre.
    """

    tag_id: int
    cx: float
    cy: float
    corners: np.ndarray
    bearing_rad: float
    distance_m: float


def aruco_api() -> str:
    """Returns which OpenCV ArUco API this process uses: ``ARUCO_DETECTOR_API`` or ``LEGACY_API``."""
    return ARUCO_DETECTOR_API if hasattr(cv2.aruco, "ArucoDetector") else LEGACY_API


class TagDetector:
    """A ``DICT_4X4_50`` detector built once and reused frame after frame.

    Args:
        accepted_ids: the ids reported; every other id (other groups' tags) is ignored.
        tuning: the detector's parameters (``tags.detector`` of the perception config).
    """

    def __init__(self, accepted_ids: Iterable[int] = (1, 2, 3), *, tuning: DetectorTuning) -> None:
        self.accepted_ids = frozenset(int(tag_id) for tag_id in accepted_ids)
        self.api = aruco_api()
        self._detect = self._detector(tuning, tuning.adaptive_threshold_window_px)
        # A motion streak smears a small tag's edges over several pixels: the first
        # look's small window does not outline it at all, a larger window that reads
        # only the cells' centres finds it. The first look's corners are the more
        # exact (distance within 5 %), so the second adds only the ids it missed.
        self._detect_blurred = self._detector(tuning, tuning.blur_window_px, tuning.blur_cell_margin_rate,
                                              tuning.blur_border_error_rate) if tuning.blur_window_px else None

    def _detector(self, tuning: DetectorTuning, window_px: int, cell_margin_rate: float | None = None,
                  border_error_rate: float | None = None):
        """One ``detectMarkers`` of this OpenCV's API, with one adaptive-threshold window."""
        dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
        if self.api == ARUCO_DETECTOR_API:
            parameters = cv2.aruco.DetectorParameters()
        else:
            parameters = cv2.aruco.DetectorParameters_create()
        parameters.adaptiveThreshWinSizeMin = window_px
        parameters.adaptiveThreshWinSizeMax = window_px
        parameters.minMarkerDistanceRate = tuning.min_marker_distance_rate
        parameters.minMarkerPerimeterRate = tuning.min_marker_perimeter_rate
        if cell_margin_rate is not None:
            parameters.perspectiveRemoveIgnoredMarginPerCell = cell_margin_rate
        if border_error_rate is not None:
            parameters.maxErroneousBitsInBorderRate = border_error_rate
            # Its corners, from the larger window's smeared outline, are fitted to
            # the contour's edges: unrefined, a distance came out 17 % short.
            parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_CONTOUR
        if self.api == ARUCO_DETECTOR_API:
            return cv2.aruco.ArucoDetector(dictionary, parameters).detectMarkers
        return functools.partial(cv2.aruco.detectMarkers, dictionary=dictionary, parameters=parameters)

    def detect(self, image_bgr: np.ndarray, camera_matrix: np.ndarray, tag_size_m: float) -> list[TagDetection]:
        """Finds the accepted tags in a frame.

        Args:
            image_bgr: HxWx3 uint8 BGR image.
            camera_matrix: 3x3 intrinsics (no lens distortion assumed).
            tag_size_m: side length of the black square of a tag, metres.

        Returns:
            One detection per accepted tag seen, nearest first.
        """
        require_bgr_image(image_bgr)
        if not tag_size_m > 0.0:
            raise ValueError(f"tag side length must be positive, got {tag_size_m} m")
        gray = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY)
        corner_sets, ids, _rejected = self._detect(gray)
        read = [] if ids is None else list(zip(corner_sets, ids.ravel()))
        if self._detect_blurred is not None:
            seen = {int(tag_id) for _, tag_id in read}
            more_corners, more_ids, _ = self._detect_blurred(gray)
            if more_ids is not None:
                read += [(corners, tag_id) for corners, tag_id in zip(more_corners, more_ids.ravel())
                         if int(tag_id) not in seen]
        found = []
        for corners, tag_id in read:
            if int(tag_id) not in self.accepted_ids:
                continue
            quad = _offset_edges(corners.reshape(4, 2).astype(np.float64), EDGE_OFFSET_PX)
            distance = _distance_by_pnp(quad, camera_matrix, tag_size_m)
            if distance is None:
                continue
            cx, cy = _diagonal_crossing(quad)
            found.append(TagDetection(int(tag_id), cx, cy, quad, bearing_from_pixel(cx, camera_matrix), distance))
        found.sort(key=lambda detection: detection.distance_m)
        return found


@functools.lru_cache(maxsize=8)
def _cached_detector(accepted_ids: tuple[int, ...], tuning: DetectorTuning) -> TagDetector:
    return TagDetector(accepted_ids, tuning=tuning)


def detect_tags(
    image_bgr: np.ndarray,
    camera_matrix: np.ndarray,
    tag_size_m: float,
    accepted_ids: Iterable[int] = (1, 2, 3),
    *,
    tuning: DetectorTuning,
) -> list[TagDetection]:
    """Finds the accepted tags in a frame with a detector cached per set of ids and tuning.

    Args:
        image_bgr: HxWx3 uint8 BGR image.
        camera_matrix: 3x3 intrinsics.
        tag_size_m: side length of a tag's black square, metres.
        accepted_ids: ids to report.
        tuning: the detector's parameters.

    Returns:
        One detection per accepted tag seen, nearest first.
    """
    return _cached_detector(tuple(sorted(set(int(i) for i in accepted_ids))), tuning).detect(
        image_bgr, camera_matrix, tag_size_m
    )


def _tag_model_points(tag_size_m: float) -> np.ndarray:
    """The tag's corners in its own frame, in the order ArUco reports them
    (top-left, top-right, bottom-right, bottom-left), as ``SOLVEPNP_IPPE_SQUARE`` needs."""
    half = tag_size_m / 2.0
    return np.array([[-half, half, 0.0], [half, half, 0.0], [half, -half, 0.0], [-half, -half, 0.0]])


def _distance_by_pnp(quad: np.ndarray, camera_matrix: np.ndarray, tag_size_m: float) -> float | None:
    """Returns the camera-to-centre distance, or None when no pose puts the tag in front."""
    solved, _rotation, translation = cv2.solvePnP(
        _tag_model_points(tag_size_m),
        quad,
        np.asarray(camera_matrix, dtype=np.float64),
        None,
        flags=cv2.SOLVEPNP_IPPE_SQUARE,
    )
    # IPPE has no answer for a square seen exactly head-on (a rendered frame can show
    # one: nominal seed 2530 with all faults gave a distance of NaN, which steered the
    # approach by NaN); the iterative solver, started from nothing, has one.
    if solved and not np.all(np.isfinite(translation)):
        solved, _rotation, translation = cv2.solvePnP(
            _tag_model_points(tag_size_m), quad, np.asarray(camera_matrix, dtype=np.float64), None,
            flags=cv2.SOLVEPNP_ITERATIVE)
    if not solved or not np.all(np.isfinite(translation)) or translation[2, 0] <= 0.0:
        return None
    return float(np.linalg.norm(translation))


def _offset_edges(quad: np.ndarray, offset_px: float) -> np.ndarray:
    """Moves each edge of a convex quad outward by ``offset_px`` and returns the new corners."""
    directions = np.roll(quad, -1, axis=0) - quad  # edge i runs from corner i to corner i + 1
    normals = np.column_stack([directions[:, 1], -directions[:, 0]]) / np.hypot(directions[:, 0],
                                                                                directions[:, 1])[:, None]
    inward = np.einsum("ij,ij->i", normals, quad - quad.mean(axis=0)) < 0.0
    normals[inward] *= -1.0
    anchors = quad + offset_px * normals
    # Corner i is where edge i - 1 (through p along d, ending at it) meets edge i (through q
    # along e): p + a d = q + b e, solved for a by Cramer's rule.
    p, d = np.roll(anchors, 1, axis=0), np.roll(directions, 1, axis=0)
    q, e = anchors, directions
    r = q - p
    a = (e[:, 0] * r[:, 1] - e[:, 1] * r[:, 0]) / (e[:, 0] * d[:, 1] - e[:, 1] * d[:, 0])
    return p + a[:, None] * d


def _diagonal_crossing(quad: np.ndarray) -> tuple[float, float]:
    """The projected centre of a square is where the images of its diagonals cross
    (ArUco's quads are convex, so they always do)."""
    p0, p1, p2, p3 = quad
    d02 = p2 - p0
    d13 = p3 - p1
    denominator = d02[0] * d13[1] - d02[1] * d13[0]
    t = ((p1[0] - p0[0]) * d13[1] - (p1[1] - p0[1]) * d13[0]) / denominator
    centre = p0 + t * d02
    return float(centre[0]), float(centre[1])
