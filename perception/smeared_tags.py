"""Reading a small tag that a horizontal motion streak has smeared past what ArUco's
bit sampling can read.

When the streak is as long as two of a tag's cells, each pixel is an average of cells
along its row: no threshold recovers the bits, and the white quiet zone on the tag's
left and right is averaged into its neighbours, so ArUco often does not even outline
the tag. The picture is still a known linear function of the tag, though: given the
tag's corners and the streak's length, every pixel is a weighted sum of the cells'
grey levels. This module fits that model to the frame (the 16 inner cells, the black
border, the white quiet zone and a light gradient, by least squares) while it moves the
corners to where the model fits best, and reads the bits from the fitted cells.

Everything is done in the tag's own frame: the image is sampled on a grid of cell
coordinates, where a cell is a square and the streak is one short segment.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import cv2
import numpy as np

# Cell coordinates (u, v): the black square is [0, 6] x [0, 6], its quiet zone the ring
# out to [-1, 7]. The image is sampled at SAMPLES_PER_CELL points per cell across the
# ring: about a pixel apart on the smallest tags read (20 px).
SAMPLES_PER_CELL = 3
_AXIS = -1.0 + (np.arange(8 * SAMPLES_PER_CELL) + 0.5) / SAMPLES_PER_CELL
GRID = np.stack(np.meshgrid(_AXIS, _AXIS), axis=-1).reshape(-1, 2)  # (u, v) of every sample
_GRADIENT = GRID - 3.0  # the light-gradient columns of the model: offsets from the tag's centre
# Points along the streak through each sample that the streak averages, on three lines
# half a pixel apart across it (a pixel sums light over its height, and the optics
# soften the cells' horizontal edges further: modelled so, the fit read 0.5 % more of
# the tags of tuning seeds 13 to 23, and 0.2 % more on the others).
STREAK_TAPS = 9
_ALONG = (np.arange(STREAK_TAPS) + 0.5) / STREAK_TAPS - 0.5
_ACROSS = np.array([-0.5, 0.0, 0.5])
# What each cell of a 16 x 16 map (index floor(u) + 5, which streaks up to 4 cells
# long stay inside) is: the inner cells 0..15 row by row, then the black border, the
# quiet zone, and the unknown scene beyond.
BORDER, QUIET, BEYOND = 16, 17, 18
CLASSES = 19
_MAP_OFFSET = 5
_CELL_CLASS = np.full((16, 16), BEYOND, np.int64)
_CELL_CLASS[4:12, 4:12] = QUIET
_CELL_CLASS[5:11, 5:11] = BORDER
_CELL_CLASS[6:10, 6:10] = np.arange(16).reshape(4, 4)
_CELL_CLASS = _CELL_CLASS.ravel()
_SAMPLE_ROWS = np.arange(len(GRID))[:, None] * CLASSES
# Samples whose streak reaches beyond the quiet zone by more than this share are left
# out of the fit: what lies there is not part of the model.
MAX_BEYOND_SHARE = 0.02
# Corner moves per Gauss-Newton step are capped (pixels): the fit is linearised.
MAX_CORNER_STEP_PX = 1.0
# Steps of the corners: a third read 0.1 % more tags of the tuning frames than two, a
# fourth none more.
GAUSS_NEWTON_STEPS = 3
_SQUARE = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]], np.float32)
_RING = np.array([[-1.0, -1.0], [7.0, -1.0], [7.0, 7.0], [-1.0, 7.0]])
# Points along the middle of the quiet zone's top strip, the border's top row, its
# bottom row and the quiet zone's bottom strip: a horizontal streak leaves these as they are.
_STRIPS = np.array([[[u, v] for v in (-0.5, 0.5, 5.5, 6.5) for u in np.linspace(0.5, 5.5, 6)]])
# The first fit, at the rough corners, may be this many bits off a code and still be
# worth refining: of the tags the fit read on tuning seeds 1 and 99, 38 of 39 started 0 to
# 2 bits off, while most quads that read as nothing started 3 or more off.
MAX_START_BIT_ERRORS = 2


@dataclass(frozen=True)
class SmearLimits:
    """When a fitted tag is taken as read (``tags.detector`` of the perception config).

    Args:
        streaks_px: the streak lengths tried, pixels; the corners are refined with the best.
        max_bit_error: the largest mean distance of the fitted cells from the code read,
            a share of the ink-to-paper contrast (0 is a perfect fit).
        max_fit_error: the largest RMS residual of the fit, a share of that contrast.
        min_contrast: the least grey-level difference between paper and ink.
    """

    streaks_px: tuple[float, ...]
    max_bit_error: float
    max_fit_error: float
    min_contrast: float


@dataclass(frozen=True)
class SmearedRead:
    """A tag read by the fit.

    Args:
        tag_id: the dictionary id.
        corners: 4x2 corners of the black square, in ArUco's order (the marker's
            top-left first, clockwise), on the tag's edges.
        streak_px: the streak length that fitted best.
    """

    tag_id: int
    corners: np.ndarray
    streak_px: float


@functools.lru_cache(maxsize=1)
def dictionary_codes() -> np.ndarray:
    """The 4x4 inner bits (1 white) of every ``DICT_4X4_50`` id in its four rotations,
    shaped (50, 4, 4, 4): ``codes[i, k]`` is id ``i`` turned ``k`` quarter turns
    anticlockwise (``np.rot90``)."""
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    # OpenCV 4.7 renamed drawMarker to generateImageMarker; 4.6 has only the first.
    draw = getattr(cv2.aruco, "generateImageMarker", None) or cv2.aruco.drawMarker
    codes = [(draw(dictionary, tag_id, 6) > 127)[1:5, 1:5] for tag_id in range(50)]
    return np.array([[np.rot90(code, turns) for turns in range(4)] for code in codes], np.uint8)


def dark_quads(gray: np.ndarray, window_px: int, constant: float, min_side_px: float,
               max_side_px: float) -> list[np.ndarray]:
    """Convex four-cornered outlines of the dark regions of a frame: where a tag's black
    square may be.

    Unlike ArUco's candidates, a region whose outline is rounded or notched (a smeared
    corner, a quiet zone averaged away on one side) still gives a quad: the corners of
    its convex hull.

    Args:
        gray: HxW uint8 grey image (a sharpened one).
        window_px: the adaptive threshold's window, odd.
        constant: how much darker than its neighbourhood's mean a pixel must be.
        min_side_px: the shortest side of a region's bounding box kept.
        max_side_px: the longest.

    Returns:
        Quads (4x2 float64), clockwise in the image (y down), each from its top-most
        corner, smallest first (a tag before the darker wall around its quiet zone).
    """
    dark = cv2.adaptiveThreshold(gray, 255, cv2.ADAPTIVE_THRESH_MEAN_C, cv2.THRESH_BINARY_INV, window_px, constant)
    # 16-bit labels halve the labelling's time; they hold any count of a 250 px frame's regions.
    labels_type = cv2.CV_16U if dark.size < 2 ** 16 else cv2.CV_32S
    _, labels, stats, _ = cv2.connectedComponentsWithStats(dark, connectivity=8, ltype=labels_type)
    left, top, width, height, area = (stats[1:, column] for column in range(5))
    # Sizes first, for all regions at once: a frame has hundreds, mostly specks of noise.
    # A tag's dark region (border and black cells) covers at least a fifth of its box.
    sized = (np.minimum(width, height) >= min_side_px) & (np.maximum(width, height) <= max_side_px) & \
        (area >= 0.2 * width * height)
    quads = []
    for index in sorted(np.flatnonzero(sized), key=lambda region: int(width[region]) * int(height[region])):
        x, y, w, h = int(left[index]), int(top[index]), int(width[index]), int(height[index])
        region = (labels[y:y + h, x:x + w] == index + 1).astype(np.uint8)
        outline, _ = cv2.findContours(region, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        hull = cv2.convexHull(max(outline, key=len))
        corners = cv2.approxPolyDP(hull, 0.05 * cv2.arcLength(hull, True), True)
        if len(corners) == 4:
            quads.append(_clockwise(corners.reshape(4, 2).astype(np.float64) + [x, y]))
    return quads


def read_smeared_tag(image: np.ndarray, quad: np.ndarray, limits: SmearLimits) -> SmearedRead | None:
    """Fits the smeared-tag model around ``quad`` and reads the tag's id.

    Args:
        image: HxW float32 grey frame (the original, not a sharpened one: the model
            includes the streak).
        quad: 4x2 rough corners of the black square, clockwise in the image.
        limits: when the fit counts as a read.

    Returns:
        The read, or None when the fit does not read as a dictionary code clearly
        enough (the quad is not a tag, or too little of it survived).
    """
    quad = np.asarray(quad, np.float64)
    if _strip_contrast(image, quad) <= 0.0:
        return None  # no paper above and below a black border: not a tag
    cropped = _patch(image, quad, max(limits.streaks_px))
    if cropped is None:
        return None
    patch, origin = cropped
    fit = None
    samples = _sample(patch, _to_image(quad - origin))
    if samples is None:
        return None
    streaks = np.array([_in_cells(samples.to_image, streak, 0.0) for streak in limits.streaks_px])
    pixel_height = _in_cells(samples.to_image, 0.0, 1.0)
    for streak, shares in zip(limits.streaks_px, _class_shares(streaks, pixel_height)):
        candidate = _fit_levels(samples, streak, shares)
        if candidate is not None and (fit is None or candidate.rms < fit.rms):
            fit = candidate
    if fit is None or _code_distance(fit) > MAX_START_BIT_ERRORS:
        return None  # nothing like a tag there: not worth moving the corners for
    for _ in range(GAUSS_NEWTON_STEPS):
        # The streak's share of each cell hardly changes as the corners move a pixel:
        # the shares stay those of the first fit, only where the samples are taken moves.
        samples = _sample(patch, _moved(fit))
        fit = None if samples is None else _fit_levels(samples, fit.streak_px, fit.shares)
        if fit is None:
            return None
    read = _read(fit, limits)
    return None if read is None else SmearedRead(read.tag_id, read.corners + origin, read.streak_px)


@dataclass(frozen=True)
class _Samples:
    """The frame at the sampling grid for one placement of the tag."""

    to_image: np.ndarray      # 3x3 homography from cell coordinates to the patch
    points: np.ndarray        # (N, 2) where each sample was taken in the patch
    values: np.ndarray        # (N, 3) grey level and its two derivatives there


@dataclass(frozen=True)
class _LevelFit:
    """The cells' grey levels that best explain the samples for one streak length."""

    samples: _Samples
    streak_px: float
    shares: np.ndarray        # (N, CLASSES): each class's share of every sample's streak
    design: np.ndarray        # (N, 20): the model's columns (cells, border, quiet zone, gradient)
    used: np.ndarray          # the samples whose streak stays on the tag and its quiet zone
    levels: np.ndarray        # grey level of the 16 inner cells, the border and the quiet zone
    rms: float

    @property
    def quad(self) -> np.ndarray:
        """The corners of the black square in the patch."""
        return cv2.perspectiveTransform(_SQUARE[None].astype(np.float64), self.samples.to_image)[0]


def _strip_contrast(image: np.ndarray, quad: np.ndarray) -> float:
    """How much brighter the quiet zone's strips above and below the quad are than the
    border's rows next to them (the lesser of the two), grey levels. A rough quad's
    corners may be more than a pixel off, which on a small tag mixes strip and row: a
    tag can show only a few grey levels here, but not fewer than none."""
    points = cv2.perspectiveTransform(_STRIPS, _to_image(quad))[0].astype(np.float32)
    height, width = image.shape
    if points.min() < 0.0 or points[:, 0].max() > width - 1.0 or points[:, 1].max() > height - 1.0:
        return -np.inf
    above, top, bottom, below = cv2.remap(image, points.reshape(-1, 1, 2), None, cv2.INTER_LINEAR).reshape(4, -1).mean(1)
    return float(min(above - top, below - bottom))


def _patch(image: np.ndarray, quad: np.ndarray, longest_streak_px: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The part of the frame the fit can sample (the tag, its quiet zone, the streak and
    a few pixels the corners may move), with its two derivatives: HxWx3 float32, and
    the patch's top-left corner in the frame."""
    ring = cv2.perspectiveTransform(_RING[None], _to_image(quad))[0]
    height, width = image.shape
    if ring.min() < 1.0 or ring[:, 0].max() > width - 2.0 or ring[:, 1].max() > height - 2.0:
        return None  # the tag and its quiet zone must be whole in the frame
    margin = np.array([longest_streak_px / 2.0 + 4.0, 4.0])
    low = np.maximum(np.floor(ring.min(axis=0) - margin), 0).astype(int)
    high = np.minimum(np.ceil(ring.max(axis=0) + margin), [width - 1, height - 1]).astype(int)
    grey = image[low[1]:high[1] + 1, low[0]:high[0] + 1]
    gradient_x = cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3, scale=0.125)
    gradient_y = cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3, scale=0.125)
    return cv2.merge([grey, gradient_x, gradient_y]), low.astype(np.float64)


def _to_image(quad: np.ndarray) -> np.ndarray:
    """The homography from cell coordinates to the image for a black square at ``quad``."""
    return cv2.getPerspectiveTransform(_SQUARE, quad.astype(np.float32)).astype(np.float64)


def _sample(patch: np.ndarray, to_image: np.ndarray) -> _Samples | None:
    """The patch's grey level and derivatives at every grid point, or None off the patch."""
    points = cv2.perspectiveTransform(GRID[None], to_image)[0]
    height, width = patch.shape[:2]
    if points.min() < 1.0 or points[:, 0].max() > width - 2.0 or points[:, 1].max() > height - 2.0:
        return None  # the corners wandered off: not a tag the model explains
    values = cv2.remap(patch, points.astype(np.float32).reshape(-1, 1, 2), None, cv2.INTER_LINEAR)
    return _Samples(to_image, points, values.reshape(-1, 3).astype(np.float64))


def _fit_levels(samples: _Samples, streak_px: float, shares: np.ndarray) -> _LevelFit | None:
    """The least-squares cell levels behind a ``streak_px`` streak whose ``_class_shares`` are ``shares``."""
    used = shares[:, BEYOND] <= MAX_BEYOND_SHARE
    if np.count_nonzero(used) < 4 * 20:
        return None
    # A light gradient across the tag (uneven light, a shadow's soft edge): two more columns.
    design = np.column_stack([shares[:, :BEYOND], _GRADIENT])
    grey, columns = samples.values[used, 0], design[used]
    solution = _least_squares(columns, grey)
    if solution is None:
        return None
    residual = grey - columns @ solution
    return _LevelFit(samples, streak_px, shares, design, used, solution[:BEYOND],
                     float(np.sqrt(residual @ residual / residual.size)))


def _moved(fit: _LevelFit) -> np.ndarray:
    """One Gauss-Newton step: the homography that, with new cell levels, best explains the samples.

    Moving the tag moves where each sample is taken; to first order a sample's grey
    level changes by the image gradient along that move, so the homography's step and
    the cell levels come out of one linear least-squares problem. The step is capped
    (MAX_CORNER_STEP_PX at any corner): the problem is only linear near the fit.
    """
    to_image, (x, y) = fit.samples.to_image, fit.samples.points.T
    u, v = GRID.T
    depth = to_image[2, 0] * u + to_image[2, 1] * v + to_image[2, 2]
    gradient_x, gradient_y = fit.samples.values[:, 1] / depth, fit.samples.values[:, 2] / depth
    radial = gradient_x * x + gradient_y * y
    # d(grey)/d(h00, h01, h02, h10, h11, h12, h20, h21) with h22 = 1
    jacobian = np.column_stack([gradient_x * u, gradient_x * v, gradient_x, gradient_y * u, gradient_y * v,
                                gradient_y, -radial * u, -radial * v])[fit.used]
    scale = np.sqrt((jacobian ** 2).sum(axis=0)) + 1e-12  # the entries differ in scale by 10^3
    solution = _least_squares(np.column_stack([fit.design[fit.used], -jacobian / scale]),
                              fit.samples.values[fit.used, 0])
    if solution is None:
        return to_image
    moved = to_image / to_image[2, 2]
    moved.flat[:8] += solution[-8:] / scale
    start = fit.quad
    corners = cv2.perspectiveTransform(_SQUARE[None].astype(np.float64), moved)[0]
    step = np.clip(corners - start, -MAX_CORNER_STEP_PX, MAX_CORNER_STEP_PX)
    return _to_image(start + step)


def _code_distance(fit: _LevelFit) -> int:
    """How many bits the fitted cells are from the nearest code of the dictionary."""
    ink, paper = fit.levels[BORDER], fit.levels[QUIET]
    if paper - ink <= 0.0:
        return 16
    bits = (fit.levels[:16] > (ink + paper) / 2.0).reshape(1, 1, 4, 4)
    return int((dictionary_codes() != bits).sum(axis=(2, 3)).min())


def _read(fit: _LevelFit, limits: SmearLimits) -> SmearedRead | None:
    """The id the fitted cells spell, if they spell one clearly."""
    ink, paper = fit.levels[BORDER], fit.levels[QUIET]
    contrast = paper - ink
    if contrast < limits.min_contrast or fit.rms > limits.max_fit_error * contrast:
        return None
    whiteness = np.clip((fit.levels[:16] - ink) / contrast, 0.0, 1.0).reshape(4, 4)
    bits = (whiteness > 0.5).astype(np.uint8)
    matches = np.argwhere((dictionary_codes() == bits).all(axis=(2, 3)))
    if len(matches) != 1:
        return None  # no code (or, impossibly for this dictionary, two)
    tag_id, turns = (int(value) for value in matches[0])
    if np.abs(whiteness - bits).mean() > limits.max_bit_error:
        return None
    # The marker's top-left corner is where its rotation took it among the quad's corners.
    return SmearedRead(tag_id, np.roll(fit.quad, turns, axis=0), fit.streak_px)


def _in_cells(to_image: np.ndarray, across_px: float, down_px: float) -> np.ndarray:
    """An image displacement (``across_px`` along the rows, ``down_px`` down the
    columns) as a vector in cell units at the tag's centre."""
    centre = cv2.perspectiveTransform(np.array([[[3.0, 3.0]]]), to_image)[0, 0]
    half = np.array([across_px, down_px]) / 2.0
    in_cells = cv2.perspectiveTransform(np.array([[centre - half, centre + half]]), np.linalg.inv(to_image))[0]
    return in_cells[1] - in_cells[0]


def _class_shares(streaks: np.ndarray, pixel_height: np.ndarray) -> np.ndarray:
    """For each streak (K x 2, in cell units) and every sample, the share of what the
    sample's pixel sees (its height, swept along the streak) in each class (inner cells,
    border, quiet zone, beyond): the weights with which the cells' levels make its grey
    level. Shaped (K, N, CLASSES)."""
    along = np.clip(streaks, -4.0, 4.0)[:, None, :] * _ALONG[None, :, None]          # (K, T, 2)
    taps = (along[:, :, None, :] + _ACROSS[None, None, :, None] * pixel_height).reshape(len(streaks), -1, 2)
    # Truncation is floor here: the map's offset keeps every index positive.
    cells = (GRID[None, :, None, :] + taps[:, None, :, :] + _MAP_OFFSET).astype(np.int64)
    classes = _CELL_CLASS[cells[..., 1] * 16 + cells[..., 0]]
    bins = (np.arange(len(streaks))[:, None, None] * len(GRID) * CLASSES + _SAMPLE_ROWS[None] + classes).ravel()
    counts = np.bincount(bins, minlength=len(streaks) * len(GRID) * CLASSES)
    return counts.reshape(len(streaks), len(GRID), CLASSES) * (1.0 / taps.shape[1])


def _least_squares(design: np.ndarray, values: np.ndarray) -> np.ndarray | None:
    """Solves ``design @ x ~ values`` by the normal equations, in OpenCV (numpy's BLAS
    may spread a 600 x 30 product over threads that other work on the robot is using)."""
    normal = cv2.gemm(design, design, 1.0, None, 0.0, flags=cv2.GEMM_1_T)
    normal.flat[::normal.shape[0] + 1] += 1e-9  # a cell no sample sees must not make it singular
    right = cv2.gemm(design, values.reshape(-1, 1), 1.0, None, 0.0, flags=cv2.GEMM_1_T)
    solved, solution = cv2.solve(normal, right, flags=cv2.DECOMP_CHOLESKY)
    return solution.ravel() if solved else None


def _clockwise(quad: np.ndarray) -> np.ndarray:
    """The quad's corners clockwise in the image (y down), from its top-most corner."""
    edge, diagonal = quad[1] - quad[0], quad[2] - quad[0]
    if edge[0] * diagonal[1] - edge[1] * diagonal[0] < 0.0:
        quad = quad[::-1]
    return np.roll(quad, -int(np.argmin(quad[:, 1] + 1e-3 * quad[:, 0])), axis=0)

