"""ArUco tags of ``DICT_4X4_50``: which accepted ids are in view, where, and how far.

Two OpenCV APIs exist: 4.7 and later (PyPI, 5.x) have ``cv2.aruco.ArucoDetector``;
4.6 (Ubuntu 24.04's ``python3-opencv``, the course handout) has the free function
``cv2.aruco.detectMarkers``. The detector picks the one this OpenCV has by looking
for the class, not by parsing version strings. Distance comes from ``solvePnP``
with the tag's side length: the camera-to-tag-centre distance, in metres.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass

import cv2
import numpy as np

from bt_executor.perception.bgr_image import require_bgr_image
from bt_executor.perception.camera_model import bearing_from_pixel
from bt_executor.perception.motion_streak import sharpen_streak, sharpening_kernel, streak_length_px
from bt_executor.perception.smeared_tags import SmearLimits, dark_quads, read_smeared_tag

ARUCO_DETECTOR_API = "ArucoDetector"
LEGACY_API = "detectMarkers"

# ArUco's corners come from the contour of the thresholded marker, which runs
# through the centres of its outermost pixels: half a pixel inside its true edges.
# Left alone, that shrinks a 20-pixel tag by 5 % and puts it 5 % too far away.
EDGE_OFFSET_PX = 0.5
# The smeared look's streak lengths in the tuning are pixels of a frame this wide (the
# OAK-D's preview); a wider frame scales them with its width, as a turn's streak and a
# tag's cells both scale with the focal length. (The second look's blur_min_streak_px
# is not scaled: it is about the first look's window, which is a fixed number of pixels.)
STREAK_REFERENCE_WIDTH_PX = 250
# The smallest dark region the smeared look fits, pixels across at that width: two
# pixels a cell, where the shortest streak it runs behind (3 to 4 px) already spans two
# cells; smaller tags hold too little of their 16 bits to read.
MIN_FIT_SIDE_PX = 12.0
# The fit tries streaks this far apart (at the reference width) across its range.
FIT_STREAK_STEP_PX = 1.5
# A frame at least twice the reference width (640x480) is first looked at in a copy
# reduced by a power of two to no less than that width (its tags are then at least as
# many pixels as the preview's), with the second look's bit rules: most of a look's cost
# is thresholding and tracing every pixel, and the copy has a quarter of them. The first
# look then reads only crops around the quads the copy outlines, at full size (its
# corners stay as exact); the second takes the copy's reads (their streak halved with
# it) and reads crops around the quads the copy outlined but could not read (a small
# tag's cells may be too few pixels there). The copy's threshold window and polygon
# accuracy (OpenCV's 0.03 drops a small tag's rounded outline there): on 600 small
# blurred 640x480 frames (test_aruco_tags' kind, seeds 1-3 and 5-7) the looks read 534
# tags at full size, 539 so (520 with OpenCV's 0.03; a 5 px window 540, but distance
# errors up to 5.3 % instead of 2.7 % on the 640x480 suite), with the same recall on
# bench_perception's and the suite's 640x480 frames, at 0.70-0.75x bare detectMarkers
# instead of 0.94-0.96x on bench_perception's.
REDUCED_WINDOW_PX = 7
REDUCED_POLYGON_ACCURACY_RATE = 0.05
# A crop reaches this far past half the threshold window beyond its quad: the
# threshold at the tag's outline then sees only pixels of the crop, as in the whole
# frame, with a few pixels for the copy's coarser outline.
CROP_SLACK_PX = 4


@dataclass(frozen=True)
class DetectorTuning:
    """How OpenCV's ArUco detector looks for candidates; the values, and why, are in
    ``config/perception.yaml`` under ``tags.detector``.

    Args:
        adaptive_threshold_window_px: the one adaptive-threshold window, odd, in pixels
            (``adaptiveThreshWinSizeMin`` and ``adaptiveThreshWinSizeMax``).
        min_marker_distance_rate: ``minMarkerDistanceRate``, a share of the marker's perimeter.
        min_marker_perimeter_rate: ``minMarkerPerimeterRate``, a share of the frame's larger side.
        blur_window_px: the window of a second look, odd, for the tags the first missed;
            0 for none.
        blur_cell_margin_rate: the second look's ``perspectiveRemoveIgnoredMarginPerCell``,
            the share of each cell's side left out around it when its bit is read.
        blur_border_error_rate: the second look's ``maxErroneousBitsInBorderRate``, the
            share of the black border's bits that may read white.
        blur_min_streak_px: the second look runs from this horizontal motion streak
            (estimated per frame, pixels) on; 0 for every frame.
        smear_min_streak_px: from this streak on, the second look reads a sharpened copy
            of the frame and fits smeared tags instead; 0 for never.
        smear_sharpen_streaks_px: the shortest and longest streak the sharpening undoes, pixels.
        smear_window_px: the adaptive-threshold window, odd, of ArUco's look at the
            sharpened copy (otherwise the second look's) and of the dark quads to fit.
        smear_noise_ratio: the sharpening's noise-to-signal power ratio.
        smear_quad_constant: how much darker than its neighbourhood a pixel of a dark
            quad to fit is, grey levels.
        smear_fit_streaks_px: the shortest and longest streak the fit tries, pixels.
        smear_max_fits: at most this many quads are fitted per frame.
        smear_max_bit_error: a fit reads when its cells are within this mean share of the
            contrast of the code's bits ...
        smear_max_fit_error: ... its RMS residual is within this share of the contrast ...
        smear_min_contrast: ... and its paper is at least this many grey levels above its ink.
    """

    adaptive_threshold_window_px: int
    min_marker_distance_rate: float
    min_marker_perimeter_rate: float
    blur_window_px: int
    blur_cell_margin_rate: float
    blur_border_error_rate: float
    blur_min_streak_px: float
    smear_min_streak_px: float
    smear_sharpen_streaks_px: tuple[float, float]
    smear_window_px: int
    smear_noise_ratio: float
    smear_quad_constant: float
    smear_fit_streaks_px: tuple[float, float]
    smear_max_fits: int
    smear_max_bit_error: float
    smear_max_fit_error: float
    smear_min_contrast: float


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
        self.tuning = tuning
        self._detect = self._detector(tuning, tuning.adaptive_threshold_window_px)
        # A motion streak smears a small tag's edges over several pixels: the first
        # look's small window does not outline it at all, a larger window that reads
        # only the cells' centres finds it. The first look's corners are the more
        # exact (distance within 5 %), so the second adds only the ids it missed.
        self._detect_blurred = self._detector(tuning, tuning.blur_window_px, tuning.blur_cell_margin_rate,
                                              tuning.blur_border_error_rate) if tuning.blur_window_px else None
        # A wide frame's whole is looked at only in a reduced copy (REDUCED_WINDOW_PX); its
        # reads, by the second look's bit rules, are the second look's there.
        self._detect_reduced = self._detector(tuning, REDUCED_WINDOW_PX, tuning.blur_cell_margin_rate,
                                              tuning.blur_border_error_rate, REDUCED_POLYGON_ACCURACY_RATE)
        # Sharpening restores edges the second look's larger window was there to bridge.
        self._detect_sharpened = self._detector(tuning, tuning.smear_window_px, tuning.blur_cell_margin_rate,
                                                tuning.blur_border_error_rate) if tuning.smear_min_streak_px else None
        self._smear_limits: dict[int, SmearLimits] = {}

    def _detector(self, tuning: DetectorTuning, window_px: int, cell_margin_rate: float | None = None,
                  border_error_rate: float | None = None, polygon_accuracy_rate: float | None = None):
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
        if polygon_accuracy_rate is not None:
            parameters.polygonalApproxAccuracyRate = polygon_accuracy_rate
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
        factor = _reduction(gray.shape[1])
        if factor == 1:
            reduced = None
            read = _aruco_reads(self._detect(gray))
        else:
            reduced = self._reduced_look(gray, factor)
            read = self._cropped_reads(gray, self._detect, reduced.outlines,
                                       self.tuning.adaptive_threshold_window_px, [])
        if self._detect_blurred is not None:
            read += self._second_look(gray, read, reduced)
        found = []
        for read_one in read:
            if read_one.tag_id not in self.accepted_ids:
                continue
            # ArUco's corners lie half a pixel inside the tag; the fit's lie on its edges.
            quad = read_one.corners if read_one.on_edges else _offset_edges(read_one.corners, EDGE_OFFSET_PX)
            distance = _distance_by_pnp(quad, camera_matrix, tag_size_m)
            if distance is None:
                continue
            cx, cy = _diagonal_crossing(quad)
            found.append(TagDetection(read_one.tag_id, cx, cy, quad, bearing_from_pixel(cx, camera_matrix),
                                      distance))
        found.sort(key=lambda detection: detection.distance_m)
        return found

    def _second_look(self, gray: np.ndarray, read: list[_Read], reduced: _Reduced | None) -> list[_Read]:
        """The ids the first look missed: from the frame as it is, or, behind a long
        horizontal streak, from a sharpened copy and from fitting the smeared-tag model."""
        seen = {one.tag_id for one in read}
        tuning = self.tuning
        if self.accepted_ids <= seen:
            return []
        scale = gray.shape[1] / STREAK_REFERENCE_WIDTH_PX
        # None where the frame has too few edges to tell: then the second look as it is.
        streak = streak_length_px(gray) if tuning.blur_min_streak_px or tuning.smear_min_streak_px else None
        if streak is not None and streak < tuning.blur_min_streak_px:
            return []  # a sharp frame: the first look has seen all there is
        if self._detect_sharpened is None or streak is None or streak < tuning.smear_min_streak_px * scale:
            return [one for one in self._blurred_reads(gray, reduced) if one.tag_id not in seen]
        shortest, longest = tuning.smear_sharpen_streaks_px
        sharp = sharpen_streak(gray, sharpening_kernel(shortest * scale, longest * scale, tuning.smear_noise_ratio))
        more = [one for one in _aruco_reads(self._detect_sharpened(sharp)) if one.tag_id not in seen]
        seen |= {one.tag_id for one in more}
        if self.accepted_ids <= seen:
            return more
        return more + self._fitted(gray, sharp, read + more, scale)

    def _blurred_reads(self, gray: np.ndarray, reduced: _Reduced | None) -> list[_Read]:
        """The second look's reads: of the whole frame, or those of the reduced copy and
        of full-size crops around the quads it outlined but could not read."""
        if reduced is None:
            return _aruco_reads(self._detect_blurred(gray))
        return reduced.reads + self._cropped_reads(gray, self._detect_blurred, reduced.unread,
                                                   self.tuning.blur_window_px, reduced.reads)

    def _reduced_look(self, gray: np.ndarray, factor: int) -> _Reduced:
        """The look at a copy of the frame reduced ``factor`` times, in full-size coordinates."""
        height, width = gray.shape
        copy = cv2.resize(gray, (width // factor, height // factor), interpolation=cv2.INTER_AREA)
        corner_sets, ids, rejected = self._detect_reduced(copy)
        # The edges move out half a pixel of the copy (ArUco's corners lie inside), then to full size.
        reads = [_Read(one.tag_id, _enlarged(_offset_edges(one.corners, EDGE_OFFSET_PX), factor), on_edges=True)
                 for one in _aruco_reads((corner_sets, ids, rejected))]
        unread = [_enlarged(quad.reshape(4, 2), factor) for quad in rejected]
        return _Reduced(reads, [one.corners for one in reads] + unread, unread)

    def _cropped_reads(self, gray: np.ndarray, look, quads: list[np.ndarray], window_px: int,
                       known: list[_Read]) -> list[_Read]:
        """The reads of ``look`` (a ``detectMarkers`` thresholding with ``window_px``) in a
        crop around each quad, but for tags ``known`` already."""
        height, width = gray.shape
        # In a crop ArUco's smallest outline is a share of the crop: the frame's applies.
        least_perimeter = self.tuning.min_marker_perimeter_rate * max(height, width)
        reads: list[_Read] = []
        for left, top, right, bottom in _crops(quads, window_px // 2 + CROP_SLACK_PX, width, height):
            for one in _aruco_reads(look(gray[top:bottom, left:right])):
                corners = one.corners + (left, top)
                if cv2.arcLength(corners.astype(np.float32), True) >= least_perimeter and \
                        not any(_overlaps(corners, other.corners) for other in known + reads):
                    reads.append(_Read(one.tag_id, corners))
        return reads

    def _fitted(self, gray: np.ndarray, sharp: np.ndarray, read: list[_Read], scale: float) -> list[_Read]:
        """Accepted ids read by fitting the smeared-tag model to the sharpened frame's dark
        quads that no look has read (at most ``smear_max_fits`` of them)."""
        tuning = self.tuning
        height, width = gray.shape
        quads = dark_quads(sharp, tuning.smear_window_px, tuning.smear_quad_constant, MIN_FIT_SIDE_PX * scale,
                           max(height, width) / 3.0)
        limits = self._limits(scale)
        image = gray.astype(np.float32)
        known = [one.corners for one in read]  # tags read, of any id
        seen = {one.tag_id for one in read}
        fitted: list[_Read] = []
        tries = 0
        for quad in quads:
            if tries == tuning.smear_max_fits:
                break
            if any(_overlaps(quad, corners) for corners in known):
                continue
            tries += 1
            smeared = read_smeared_tag(image, quad, limits)
            if smeared is None:
                continue
            known.append(smeared.corners)
            if smeared.tag_id in self.accepted_ids and smeared.tag_id not in seen:
                seen.add(smeared.tag_id)
                fitted.append(_Read(smeared.tag_id, smeared.corners, on_edges=True))
        return fitted

    def _limits(self, scale: float) -> SmearLimits:
        """The fit's limits for frames ``scale`` times the reference width."""
        key = round(scale * 1000)
        if key not in self._smear_limits:
            tuning = self.tuning
            shortest, longest = (end * scale for end in tuning.smear_fit_streaks_px)
            count = max(2, int(np.ceil((longest - shortest) / (FIT_STREAK_STEP_PX * scale))) + 1)
            self._smear_limits[key] = SmearLimits(tuple(float(x) for x in np.linspace(shortest, longest, count)),
                                                  tuning.smear_max_bit_error, tuning.smear_max_fit_error,
                                                  tuning.smear_min_contrast)
        return self._smear_limits[key]


@dataclass(frozen=True)
class _Read:
    """A tag id read at some corners (ArUco's order)."""

    tag_id: int
    corners: np.ndarray
    on_edges: bool = False    # True when the corners are on the tag's edges, not half a pixel inside


@dataclass(frozen=True)
class _Reduced:
    """What the look at a reduced copy of a wide frame found, in full-size coordinates."""

    reads: list[_Read]             # read with the second look's bit rules; corners on the edges
    outlines: list[np.ndarray]     # every quad it outlined, read or not
    unread: list[np.ndarray]       # the quads it outlined but could not read


def _aruco_reads(result: tuple) -> list[_Read]:
    """The reads of one ``detectMarkers`` call."""
    corner_sets, ids, _rejected = result
    if ids is None:
        return []
    return [_Read(int(tag_id), corners.reshape(4, 2).astype(np.float64)) for corners, tag_id in
            zip(corner_sets, ids.ravel())]


def _reduction(width_px: int) -> int:
    """The power of two by which a frame ``width_px`` wide is reduced for its first look
    at the whole: the largest that leaves it at least ``STREAK_REFERENCE_WIDTH_PX`` wide
    (1 for the preview, which is looked at as it is)."""
    factor = 1
    while width_px // (2 * factor) >= STREAK_REFERENCE_WIDTH_PX:
        factor *= 2
    return factor


def _enlarged(points: np.ndarray, factor: int) -> np.ndarray:
    """Points of a copy reduced ``factor`` times, in the full-size frame (pixel centres at
    whole coordinates in both: a copy's pixel covers ``factor`` of the frame's)."""
    return (np.asarray(points, np.float64) + 0.5) * factor - 0.5


def _crops(quads: list[np.ndarray], margin_px: int, width: int, height: int) -> list[tuple[int, int, int, int]]:
    """Boxes (left, top, right, bottom; right and bottom exclusive) ``margin_px`` around each
    quad, within the frame, leaving out a box inside another (a tag's inner and outer outline)."""
    if not quads:
        return []
    corners = np.array(quads)
    low = np.maximum(np.floor(corners.min(axis=1) - margin_px), 0).astype(int)
    high = np.minimum(np.ceil(corners.max(axis=1) + margin_px) + 1, (width, height)).astype(int)
    boxes = [tuple(box) for box in np.column_stack([low, high]).tolist()]
    kept: list[tuple[int, int, int, int]] = []
    for box in sorted(boxes, key=lambda b: (b[2] - b[0]) * (b[3] - b[1]), reverse=True):
        if not any(k[0] <= box[0] and k[1] <= box[1] and box[2] <= k[2] and box[3] <= k[3] for k in kept):
            kept.append(box)
    return kept


def _overlaps(quad: np.ndarray, other: np.ndarray) -> bool:
    """Whether two quads are the same tag: each one's centre inside the other's extent."""
    centre, other_centre = quad.mean(axis=0), other.mean(axis=0)
    reach = max(np.ptp(quad, axis=0).max(), np.ptp(other, axis=0).max()) / 2.0
    return bool(np.hypot(*(centre - other_centre)) < reach)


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
    # In plain floats: numpy's cost per call on four points made this 0.1-0.15 ms a tag
    # (about 10 us so), as much as a third of a 250x250 frame's first look.
    points = quad.tolist()
    centre_x, centre_y = sum(x for x, _ in points) / 4.0, sum(y for _, y in points) / 4.0
    anchors, directions = [], []
    for index, (x, y) in enumerate(points):
        next_x, next_y = points[(index + 1) % 4]
        dx, dy = next_x - x, next_y - y  # edge i runs from corner i to corner i + 1
        length = math.hypot(dx, dy)
        normal_x, normal_y = dy / length, -dx / length
        if normal_x * (x - centre_x) + normal_y * (y - centre_y) < 0.0:
            normal_x, normal_y = -normal_x, -normal_y
        anchors.append((x + offset_px * normal_x, y + offset_px * normal_y))
        directions.append((dx, dy))
    corners = []
    for index in range(4):
        # Corner i is where edge i - 1 (through p along d, ending at it) meets edge i
        # (through q along e): p + a d = q + b e, solved for a by Cramer's rule.
        (px, py), (dx, dy) = anchors[index - 1], directions[index - 1]
        (qx, qy), (ex, ey) = anchors[index], directions[index]
        a = (ex * (qy - py) - ey * (qx - px)) / (ex * dy - ey * dx)
        corners.append((px + a * dx, py + a * dy))
    return np.array(corners)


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
