"""Synthetic camera frames with known ground truth, for the perception tests and bench.

A scene is a wall and a floor seen by a level pinhole camera, with ArUco tag
boards (``DICT_4X4_50``) placed in 3-D at a distance and yaw and warped in
perspective, decoys a detector must ignore (tags with other ids, square patterns
that are in no dictionary, shoe-like dark shapes with white laces), tubes drawn as
shaded cylinders, and distractor objects in red, orange, brown, white and black.
The frame then goes through what a real camera does to it: a brightness factor
and a white-balance tint, motion blur, sensor noise, and JPEG compression.

Shapes are drawn supersampled and area-averaged, so edges are anti-aliased as a
lens and sensor make them. Coordinates follow OpenCV: the centre of pixel (0, 0)
is at (0, 0); the camera's optical frame has x right, y down, z forward.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from bt_executor.perception.camera_model import camera_matrix_from_fov

DICTIONARY = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
DICTIONARY_SIZE = 50
TUBE_DIAMETER_M = 0.045
TUBE_HEIGHT_M = 0.25
CAMERA_HEIGHT_M = 0.20
CAMERA_FOV_RAD = math.radians(69.0)  # the simulator's view across (the real cropped preview: about 42 degrees)
SUPERSAMPLING = 4
TEXELS_PER_CELL = 32
BOARD_LIGHT_SLOPE = 0.3  # brightness change from a board's centre to its edge (uneven room light)
MAX_TURN_RATE_RAD_S = 0.6
EXPOSURE_S = 0.02

# Hue (OpenCV scale), saturation and value ranges of the objects drawn.
TUBE_HSV = {
    "pink": ((148, 166), (150, 215), (195, 240)),
    "green": ((45, 72), (150, 225), (150, 215)),
    "blue": ((100, 117), (170, 235), (170, 230)),
}
DISTRACTOR_HSV = {
    "red": ((-4, 4), (170, 240), (150, 230)),
    "orange": ((9, 18), (190, 250), (200, 250)),
    "brown": ((8, 20), (110, 200), (60, 130)),
    "white": ((0, 179), (0, 25), (205, 250)),
    "black": ((0, 179), (0, 60), (15, 45)),
}


@dataclass(frozen=True)
class TagTruth:
    """A tag drawn in a frame: its id, projected corners (TL, TR, BR, BL) and centre, and pose."""

    tag_id: int
    corners: np.ndarray
    centre: np.ndarray
    distance_m: float
    yaw_rad: float

    @property
    def width_px(self) -> float:
        """Horizontal extent of the tag in the frame."""
        return float(self.corners[:, 0].max() - self.corners[:, 0].min())


@dataclass(frozen=True)
class TubeTruth:
    """A tube drawn in a frame: colour, visible bounding box (x0, y0, x1, y1) and distance."""

    colour: str
    box: tuple[float, float, float, float]
    distance_m: float

    def contains(self, x: float, y: float, slack: float) -> bool:
        """True if (x, y) lies in the box grown by ``slack`` pixels."""
        x0, y0, x1, y1 = self.box
        return x0 - slack <= x <= x1 + slack and y0 - slack <= y <= y1 + slack


@dataclass(frozen=True)
class Nuisance:
    """What the camera does to a frame.

    Args:
        brightness: factor on all channels (0.6 to 1.4 in the suites).
        tint: per-channel (B, G, R) white-balance gains.
        blur_px: motion-blur streak length in pixels (0 for none).
        blur_angle_rad: streak direction, 0 horizontal.
        noise_sigma: standard deviation of the Gaussian sensor noise, grey levels.
        jpeg_quality: 0..100.
    """

    brightness: float = 1.0
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)
    blur_px: float = 0.0
    blur_angle_rad: float = 0.0
    noise_sigma: float = 0.0
    jpeg_quality: int = 95


@dataclass(frozen=True)
class Frame:
    """A rendered frame: JPEG bytes as a camera would publish them, and the truth."""

    jpeg: bytes
    camera_matrix: np.ndarray
    tags: tuple[TagTruth, ...]
    tubes: tuple[TubeTruth, ...]
    decoys: tuple[str, ...] = field(default=())
    nuisance: Nuisance | None = None

    @property
    def image(self) -> np.ndarray:
        """The decoded JPEG (BGR)."""
        return cv2.imdecode(np.frombuffer(self.jpeg, np.uint8), cv2.IMREAD_COLOR)


def marker_bits(tag_id: int) -> np.ndarray:
    """The 6x6 cells (border included) of a ``DICT_4X4_50`` marker, 1 for white."""
    if hasattr(cv2.aruco, "generateImageMarker"):
        image = cv2.aruco.generateImageMarker(DICTIONARY, tag_id, 6)
    else:
        image = cv2.aruco.drawMarker(DICTIONARY, tag_id, 6)
    return (image > 127).astype(np.uint8)


def non_dictionary_bits(rng: np.random.Generator) -> np.ndarray:
    """6x6 cells with a black border around a 4x4 pattern at least 3 bits away from
    every ``DICT_4X4_50`` code in every rotation, so no detector may decode it."""
    codes = [marker_bits(i)[1:5, 1:5] for i in range(DICTIONARY_SIZE)]
    rotations = [np.rot90(code, k) for code in codes for k in range(4)]
    while True:
        inner = rng.integers(0, 2, size=(4, 4), dtype=np.uint8)
        if min(int(np.sum(inner != code)) for code in rotations) >= 3:
            cells = np.zeros((6, 6), np.uint8)
            cells[1:5, 1:5] = inner
            return cells


def hsv_to_bgr(hue: float, saturation: float, value: float) -> np.ndarray:
    """One colour from OpenCV HSV to float BGR."""
    pixel = np.array([[[int(round(hue)) % 180, int(saturation), int(value)]]], dtype=np.uint8)
    return cv2.cvtColor(pixel, cv2.COLOR_HSV2BGR)[0, 0].astype(np.float32)


def _rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rotation_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rotation_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class SceneRenderer:
    """Draws scenes for one camera.

    Args:
        width: frame width, pixels.
        height: frame height, pixels.
        horizontal_fov_rad: the camera's field of view.
        rng: the random generator every choice is drawn from.
    """

    def __init__(self, width: int, height: int, horizontal_fov_rad: float, rng: np.random.Generator) -> None:
        self.width = width
        self.height = height
        self.camera_matrix = camera_matrix_from_fov(width, height, horizontal_fov_rad)
        self.rng = rng
        self.canvas = np.zeros((height, width, 3), np.float32)
        self.occupied: list[tuple[float, float, float, float]] = []

    # --- geometry -------------------------------------------------------------

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates of camera-frame points (N x 3)."""
        k = self.camera_matrix
        return np.stack(
            [k[0, 0] * points[:, 0] / points[:, 2] + k[0, 2], k[1, 1] * points[:, 1] / points[:, 2] + k[1, 2]],
            axis=1,
        )

    def ray(self, u: float, v: float) -> np.ndarray:
        """Unit camera-frame direction through pixel (u, v)."""
        k = self.camera_matrix
        direction = np.array([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], 1.0])
        return direction / np.linalg.norm(direction)

    def _free(self, box: tuple[float, float, float, float], gap: float) -> bool:
        x0, y0, x1, y1 = box
        return all(
            x1 + gap < ox0 or ox1 + gap < x0 or y1 + gap < oy0 or oy1 + gap < y0 for ox0, oy0, ox1, oy1 in self.occupied
        )

    # --- drawing --------------------------------------------------------------

    def _clip(self, box: tuple[int, int, int, int]) -> tuple[int, int, int, int] | None:
        x0, y0, x1, y1 = box
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, self.width - 1), min(y1, self.height - 1)
        return None if x1 < x0 or y1 < y0 else (x0, y0, x1, y1)

    def _composite(self, box: tuple[int, int, int, int], colour: np.ndarray, alpha: np.ndarray) -> None:
        """Area-averages a supersampled drawing and its coverage into the pixel box."""
        x0, y0, x1, y1 = box
        size = (x1 - x0 + 1, y1 - y0 + 1)
        premultiplied = cv2.resize(colour * alpha[..., None], size, interpolation=cv2.INTER_AREA)
        coverage = cv2.resize(alpha, size, interpolation=cv2.INTER_AREA)[..., None]
        region = self.canvas[y0 : y1 + 1, x0 : x1 + 1]
        region[:] = region * (1.0 - coverage) + premultiplied

    def paint_patch(self, box: tuple[int, int, int, int], colour_at, alpha_at) -> None:
        """Composites a supersampled drawing over the integer pixel box (x0, y0, x1, y1).

        ``colour_at(xs, ys)`` and ``alpha_at(xs, ys)`` take frame coordinates of the
        supersamples (2-D arrays) and return BGR (h x w x 3) and coverage (h x w).
        """
        box = self._clip(box)
        if box is None:
            return
        x0, y0, x1, y1 = box
        s = SUPERSAMPLING
        xs = (x0 - 0.5 + (np.arange((x1 - x0 + 1) * s) + 0.5) / s).astype(np.float32)
        ys = (y0 - 0.5 + (np.arange((y1 - y0 + 1) * s) + 0.5) / s).astype(np.float32)
        grid_x, grid_y = np.meshgrid(xs, ys)
        self._composite(box, colour_at(grid_x, grid_y).astype(np.float32), alpha_at(grid_x, grid_y).astype(np.float32))

    def paint_background(self) -> None:
        """A wall down to a floor line, each with a slow brightness texture."""
        rng = self.rng
        k = self.camera_matrix
        wall_distance = rng.uniform(2.5, 6.0)
        horizon = int(round(k[1, 2] + k[1, 1] * CAMERA_HEIGHT_M / wall_distance))
        wall = hsv_to_bgr(rng.uniform(0, 180), rng.uniform(0, 35), rng.uniform(150, 225))
        if rng.random() < 0.5:
            floor = hsv_to_bgr(rng.uniform(8, 22), rng.uniform(50, 120), rng.uniform(90, 160))
        else:
            floor = hsv_to_bgr(rng.uniform(0, 180), rng.uniform(0, 25), rng.uniform(70, 150))
        self.canvas[:horizon] = wall
        self.canvas[horizon:] = floor
        texture = rng.normal(1.0, 0.06, size=(6, 6)).astype(np.float32)
        texture = cv2.resize(texture, (self.width, self.height), interpolation=cv2.INTER_CUBIC)
        self.canvas *= texture[..., None]

    def place_board(self, cells: np.ndarray, distance_m: float, yaw_rad: float, side_m: float,
                    margin_cells: float, tries: int = 60) -> tuple[np.ndarray, np.ndarray] | None:
        """Draws a white board carrying a 6x6-cell pattern; returns the pattern's
        projected corners (TL, TR, BR, BL) and centre, or None when it does not fit the frame."""
        rng = self.rng
        half = side_m / 2.0
        board_half = half + margin_cells * side_m / 6.0
        pitch = rng.uniform(-0.15, 0.15)
        roll = rng.uniform(-0.1, 0.1)
        reach = self.camera_matrix[0, 0] * board_half / distance_m
        if 2 * reach >= min(self.width, self.height) - 1:
            return None
        for _ in range(tries):
            u = rng.uniform(reach, self.width - 1 - reach)
            v = rng.uniform(reach, self.height - 1 - reach)
            centre = distance_m * self.ray(u, v)
            bearing = math.atan2(centre[0], centre[2])
            rotation = _rotation_y(bearing + yaw_rad) @ _rotation_x(pitch) @ _rotation_z(roll)

            def world(local: np.ndarray) -> np.ndarray:
                return (rotation @ local.T).T + centre

            square = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
            tag_world = world(square * half)
            board_world = world(square * board_half)
            if np.any(board_world[:, 2] < 0.05):
                continue
            board_px = self.project(board_world)
            box = (board_px[:, 0].min(), board_px[:, 1].min(), board_px[:, 0].max(), board_px[:, 1].max())
            if box[0] < 2 or box[1] < 2 or box[2] > self.width - 3 or box[3] > self.height - 3:
                continue
            if not self._free(box, gap=3.0):
                continue
            self.occupied.append(box)
            self._draw_board(cells, rotation, centre, half, board_half)
            return self.project(tag_world), self.project(centre[None, :])[0]
        return None

    def _draw_board(self, cells: np.ndarray, rotation: np.ndarray, centre: np.ndarray,
                    half: float, board_half: float) -> None:
        """Warps a board texture (TEXELS_PER_CELL per cell, shaded by a light gradient)
        into a supersampled patch: the board is a plane, so one homography maps it."""
        rng = self.rng
        paper = rng.uniform(200, 235)
        ink = rng.uniform(18, 45)
        slope = rng.uniform(-BOARD_LIGHT_SLOPE, BOARD_LIGHT_SLOPE, size=2)
        k = TEXELS_PER_CELL
        margin = int(round((board_half - half) / (2 * half) * 6 * k))
        pattern = np.kron(cells, np.ones((k, k), np.uint8))
        pattern = np.pad(pattern, margin, constant_values=1)
        ramp = np.linspace(-1.0, 1.0, pattern.shape[0], dtype=np.float32)
        shade = 1.0 + slope[0] * ramp[None, :] + slope[1] * ramp[:, None]
        texture = np.repeat((np.where(pattern == 1, paper, ink) * shade)[..., None], 3, axis=2).astype(np.float32)
        board_half = half * (6 * k + 2 * margin) / (6 * k)
        square = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
        corners = self.project((rotation @ (square * board_half).T).T + centre)
        low, high = np.floor(corners.min(0)).astype(int) - 1, np.ceil(corners.max(0)).astype(int) + 1
        box = self._clip((int(low[0]), int(low[1]), int(high[0]), int(high[1])))
        if box is None:
            return
        x0, y0, x1, y1 = box
        s = SUPERSAMPLING
        size = texture.shape[0]
        source = np.float32([[-0.5, -0.5], [size - 0.5, -0.5], [size - 0.5, size - 0.5], [-0.5, size - 0.5]])
        target = ((corners - [x0, y0] + 0.5) * s - 0.5).astype(np.float32)
        homography = cv2.getPerspectiveTransform(source, target)
        patch_size = ((x1 - x0 + 1) * s, (y1 - y0 + 1) * s)
        colour = cv2.warpPerspective(texture, homography, patch_size, flags=cv2.INTER_LINEAR)
        alpha = cv2.warpPerspective(np.ones(texture.shape[:2], np.float32), homography, patch_size,
                                    flags=cv2.INTER_LINEAR)
        self._composite(box, colour, alpha)

    def place_cylinder(self, bgr: np.ndarray, diameter_m: float, height_m: float, distance_m: float,
                       shiny: bool, tries: int = 60) -> tuple[float, float, float, float] | None:
        """Draws a shaded upright cylinder standing on the floor; returns its visible
        box (x0, y0, x1, y1), or None when it does not fit beside what is drawn."""
        rng = self.rng
        k = self.camera_matrix
        for _ in range(tries):
            u = rng.uniform(0, self.width - 1)
            half_width = k[0, 0] * diameter_m / 2.0 / distance_m
            top = k[1, 2] + k[1, 1] * (CAMERA_HEIGHT_M - height_m) / distance_m
            bottom = k[1, 2] + k[1, 1] * CAMERA_HEIGHT_M / distance_m
            box = (u - half_width, top, u + half_width, bottom)
            if box[0] < 1 or box[2] > self.width - 2 or box[1] < 1 or box[1] > self.height - 4:
                continue
            if not self._free(box, gap=4.0):
                continue
            self.occupied.append(box)
            light = rng.uniform(-0.9, 0.9)
            ambient = rng.uniform(0.35, 0.5)
            highlight = rng.uniform(0.25, 0.5) if shiny else 0.0

            def colour_at(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
                t = np.clip((xs - u) / half_width, -1.0, 1.0)
                facing = np.cos(np.arcsin(t) - light)
                shade = ambient + (1.0 - ambient) * np.clip(facing, 0.0, None)
                glint = highlight * np.clip(facing, 0.0, None) ** 40
                return np.clip(bgr * shade[..., None] + 255.0 * glint[..., None], 0, 255)

            def alpha_at(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
                return ((np.abs(xs - u) <= half_width) & (ys >= top) & (ys <= bottom)).astype(np.float32)

            pixel_box = (int(math.floor(box[0])) - 1, int(math.floor(top)) - 1,
                         int(math.ceil(box[2])) + 1, int(math.ceil(bottom)) + 1)
            self.paint_patch(pixel_box, colour_at, alpha_at)
            return box[0], box[1], box[2], min(box[3], self.height - 0.5)
        return None

    def place_box(self, bgr: np.ndarray, width_m: float, height_m: float, distance_m: float,
                  tries: int = 60) -> bool:
        """Draws a flat-lit box (a crate, a bag, a shoe box) standing on the floor."""
        rng = self.rng
        k = self.camera_matrix
        for _ in range(tries):
            u = rng.uniform(0, self.width - 1)
            half_width = k[0, 0] * width_m / 2.0 / distance_m
            top = k[1, 2] + k[1, 1] * (CAMERA_HEIGHT_M - height_m) / distance_m
            bottom = k[1, 2] + k[1, 1] * CAMERA_HEIGHT_M / distance_m
            box = (u - half_width, top, u + half_width, bottom)
            if box[0] < 0 or box[2] > self.width - 1 or box[1] > self.height - 4 or not self._free(box, gap=4.0):
                continue
            self.occupied.append(box)
            side_shade = rng.uniform(0.6, 0.9)
            split = u + rng.uniform(-0.5, 0.5) * half_width

            def colour_at(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
                shade = np.where(xs < split, 1.0, side_shade)
                return bgr * shade[..., None]

            def alpha_at(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
                return ((np.abs(xs - u) <= half_width) & (ys >= top) & (ys <= bottom)).astype(np.float32)

            self.paint_patch((int(box[0]) - 1, int(top) - 1, int(box[2]) + 2, int(bottom) + 2), colour_at, alpha_at)
            return True
        return False

    def place_shoe(self, distance_m: float, tries: int = 60) -> bool:
        """Draws a dark shoe with white laces and a white sole, the kind once read as a tag."""
        rng = self.rng
        k = self.camera_matrix
        length = k[0, 0] * 0.28 / distance_m
        height = k[1, 1] * 0.10 / distance_m
        bottom = k[1, 2] + k[1, 1] * CAMERA_HEIGHT_M / distance_m
        for _ in range(tries):
            u = rng.uniform(0, self.width - 1)
            box = (u - length / 2, bottom - height, u + length / 2, bottom)
            if box[0] < 0 or box[2] > self.width - 1 or box[1] < 0 or box[3] > self.height - 1:
                continue
            if not self._free(box, gap=4.0):
                continue
            self.occupied.append(box)
            upper = np.float32(rng.uniform(15, 60))
            lace_count = int(rng.integers(3, 6))

            def colour_at(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
                fx = (xs - box[0]) / length
                fy = (ys - box[1]) / height
                level = np.full_like(xs, upper)
                sole = fy > 0.8
                laces = (fx > 0.45) & (fx < 0.8) & (fy < 0.55) & (np.floor(fy * lace_count * 2) % 2 == 0)
                level[sole | laces] = 230.0
                return np.repeat(level[..., None], 3, axis=2)

            def alpha_at(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
                # A full-height heel and ankle behind a lower toe with a rounded front.
                fx = (xs - box[0]) / length
                fy = (ys - box[1]) / height
                heel = (fx >= 0.55) & (fx <= 1.0) & (fy >= 0.0) & (fy <= 1.0)
                toe = (fx >= 0.0) & (fx < 0.55) & (((fx - 0.55) / 0.55) ** 2 + ((fy - 1.0) / 0.6) ** 2 <= 1.0)
                return (heel | toe).astype(np.float32)

            self.paint_patch((int(box[0]) - 1, int(box[1]) - 1, int(box[2]) + 2, int(box[3]) + 2), colour_at, alpha_at)
            return True
        return False

    # --- the camera -----------------------------------------------------------

    def photograph(self, nuisance: Nuisance) -> bytes:
        """Applies lighting, blur and noise to the canvas and returns it as JPEG bytes."""
        image = self.canvas * np.float32(nuisance.brightness) * np.array(nuisance.tint, np.float32)
        if nuisance.blur_px >= 1.0:
            size = int(math.ceil(nuisance.blur_px)) | 1
            kernel = np.zeros((size * 4 + 1, size * 4 + 1), np.float32)
            centre = size * 2
            dx = math.cos(nuisance.blur_angle_rad) * nuisance.blur_px * 2
            dy = math.sin(nuisance.blur_angle_rad) * nuisance.blur_px * 2
            cv2.line(kernel, (int(round(centre - dx)), int(round(centre - dy))),
                     (int(round(centre + dx)), int(round(centre + dy))), 1.0, 1, cv2.LINE_AA)
            kernel = cv2.resize(kernel, (size, size), interpolation=cv2.INTER_AREA)
            image = cv2.filter2D(image, -1, kernel / kernel.sum())
        if nuisance.noise_sigma > 0.0:
            image = image + self.rng.normal(0.0, nuisance.noise_sigma, size=image.shape).astype(np.float32)
        frame = np.clip(np.rint(image), 0, 255).astype(np.uint8)
        ok, encoded = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, nuisance.jpeg_quality])
        assert ok
        return encoded.tobytes()

    def picture(self, nuisance: Nuisance) -> np.ndarray:
        """The photograph (``photograph``) decoded back to BGR, as a test looks at it."""
        return cv2.imdecode(np.frombuffer(self.photograph(nuisance), np.uint8), cv2.IMREAD_COLOR)


def random_nuisance(rng: np.random.Generator, camera_matrix: np.ndarray, jpeg_quality: int = 40) -> Nuisance:
    """The camera effects the issue lists: brightness 0.6x to 1.4x, a slight tint,
    noise, JPEG quality 40, and in most frames motion blur from turning at up to
    0.6 rad/s during a 20 ms exposure (2.2 px at 250 px wide, 5.6 px at 640)."""
    blurred = rng.random() < 0.7
    turned_rad = rng.uniform(0.0, MAX_TURN_RATE_RAD_S * EXPOSURE_S) if blurred else 0.0
    return Nuisance(
        brightness=float(rng.uniform(0.6, 1.4)),
        tint=tuple(float(g) for g in rng.uniform(0.93, 1.07, size=3)),
        blur_px=float(turned_rad * camera_matrix[0, 0]),
        blur_angle_rad=float(rng.normal(0.0, 0.15)),
        noise_sigma=float(rng.uniform(1.0, 6.0)),
        jpeg_quality=jpeg_quality,
    )


def random_scene(
    rng: np.random.Generator,
    width: int,
    height: int,
    horizontal_fov_rad: float,
    tag_distance_m: tuple[float, float] = (0.3, 3.0),
    max_yaw_rad: float = math.radians(60),
    tube_distance_m: tuple[float, float] = (0.25, 2.0),
    tag_side_m: float = 0.20,
    nuisance: Nuisance | None = None,
) -> Frame:
    """One frame of the suites: 0-2 accepted tags (ids 1..3), 0-2 decoy patterns, 0-3
    tubes of different colours, 1-4 distractors and sometimes a shoe, under random
    camera effects.

    Args:
        rng: random generator (seed it for a reproducible suite).
        width: frame width, pixels.
        height: frame height, pixels.
        horizontal_fov_rad: camera field of view.
        tag_distance_m: range of camera-to-tag distances.
        max_yaw_rad: largest tag yaw away from facing the camera.
        tube_distance_m: range of camera-to-tube distances.
        tag_side_m: tag black-square side.
        nuisance: camera effects; random ones (``random_nuisance``) when None.

    Returns:
        The frame with its ground truth.
    """
    scene = SceneRenderer(width, height, horizontal_fov_rad, rng)
    scene.paint_background()
    tags = []
    tag_count = int(rng.choice([0, 1, 1, 1, 2, 2]))
    for tag_id in rng.permutation([1, 2, 3])[:tag_count]:
        distance = float(rng.uniform(*tag_distance_m))
        yaw = float(rng.uniform(-max_yaw_rad, max_yaw_rad))
        cells = marker_bits(int(tag_id))
        placed = scene.place_board(cells, distance, yaw, tag_side_m, rng.uniform(1.0, 2.0))
        if placed is None:  # a near board fits the frame only with a narrow margin
            placed = scene.place_board(cells, distance, yaw, tag_side_m, 1.0)
        if placed is not None:
            tags.append(TagTruth(int(tag_id), placed[0], placed[1], distance, yaw))
    decoys = []
    for _ in range(int(rng.integers(0, 3))):
        distance = float(rng.uniform(*tag_distance_m))
        yaw = float(rng.uniform(-max_yaw_rad, max_yaw_rad))
        if rng.random() < 0.5:
            other_id = int(rng.choice([i for i in range(DICTIONARY_SIZE) if i not in (1, 2, 3)]))
            cells, name = marker_bits(other_id), f"tag {other_id}"
        else:
            cells, name = non_dictionary_bits(rng), "non-dictionary pattern"
        if scene.place_board(cells, distance, yaw, tag_side_m, rng.uniform(1.0, 2.0)) is not None:
            decoys.append(name)
    if rng.random() < 0.4 and scene.place_shoe(float(rng.uniform(0.4, 1.5))):
        decoys.append("shoe")
    tubes = []
    # The course has one tube of each colour; the objects of other groups are distractors.
    for colour in rng.permutation(list(TUBE_HSV))[: int(rng.integers(0, 4))]:
        colour = str(colour)
        distance = float(rng.uniform(*tube_distance_m))
        hue, saturation, value = (rng.uniform(*bounds) for bounds in TUBE_HSV[colour])
        box = scene.place_cylinder(hsv_to_bgr(hue, saturation, value), TUBE_DIAMETER_M, TUBE_HEIGHT_M,
                                   distance, shiny=bool(rng.random() < 0.7))
        if box is not None:
            tubes.append(TubeTruth(colour, box, distance))
    for _ in range(int(rng.integers(1, 5))):
        name = str(rng.choice(list(DISTRACTOR_HSV)))
        hue, saturation, value = (rng.uniform(*bounds) for bounds in DISTRACTOR_HSV[name])
        colour = hsv_to_bgr(hue, saturation, value)
        distance = float(rng.uniform(0.4, 2.5))
        if rng.random() < 0.5:
            placed = scene.place_cylinder(colour, rng.uniform(0.04, 0.08), rng.uniform(0.1, 0.3), distance,
                                          shiny=bool(rng.random() < 0.5)) is not None
        else:
            placed = scene.place_box(colour, rng.uniform(0.06, 0.3), rng.uniform(0.05, 0.25), distance)
        if placed:
            decoys.append(name)
    nuisance = nuisance if nuisance is not None else random_nuisance(rng, scene.camera_matrix)
    return Frame(scene.photograph(nuisance), scene.camera_matrix, tuple(tags), tuple(tubes), tuple(decoys), nuisance)


def single_tag_frame(
    tag_id: int,
    distance_m: float,
    yaw_rad: float,
    width: int,
    height: int,
    horizontal_fov_rad: float,
    rng: np.random.Generator,
    tag_side_m: float = 0.20,
    nuisance: Nuisance = Nuisance(),
) -> Frame:
    """A frame with one tag at a chosen distance and yaw on a plain background."""
    scene = SceneRenderer(width, height, horizontal_fov_rad, rng)
    scene.paint_background()
    placed = scene.place_board(marker_bits(tag_id), distance_m, yaw_rad, tag_side_m, 1.0, tries=200)
    if placed is None:
        raise ValueError(f"a tag at {distance_m} m does not fit a {width}x{height} frame")
    truth = TagTruth(tag_id, placed[0], placed[1], distance_m, yaw_rad)
    return Frame(scene.photograph(nuisance), scene.camera_matrix, (truth,), (), (), nuisance)


def small_blurred_tag_frame(rng: np.random.Generator, width: int, height: int,
                            horizontal_fov_rad: float) -> Frame:
    """One tag of 24 to 41 px side, yawed up to 45 degrees, behind a near-horizontal
    motion streak of up to 9 px, with noise and JPEG quality 30 to 85: the kind of
    frame on which an outside set found the detector missing 7 % of tags."""
    fx = (width / 2) / math.tan(horizontal_fov_rad / 2)
    while True:
        nuisance = Nuisance(brightness=float(rng.uniform(0.6, 1.3)),
                            tint=tuple(float(g) for g in rng.uniform(0.93, 1.07, size=3)),
                            blur_px=float(rng.uniform(0.0, 9.0)), blur_angle_rad=float(rng.normal(0.0, 0.1)),
                            noise_sigma=float(rng.uniform(1.0, 6.0)), jpeg_quality=int(rng.integers(30, 85)))
        distance_m = 0.2 * fx / rng.uniform(24.0, 41.0)
        try:
            return single_tag_frame(int(rng.integers(1, 4)), distance_m, float(rng.uniform(-0.8, 0.8)), width, height,
                                    horizontal_fov_rad, rng, nuisance=nuisance)
        except ValueError:  # the yawed board did not fit the frame: draw again
            continue


def single_tube_frame(
    colour: str,
    distance_m: float,
    width: int,
    height: int,
    horizontal_fov_rad: float,
    rng: np.random.Generator,
    nuisance: Nuisance = Nuisance(),
) -> Frame:
    """A frame with one tube of a mid-range shade of ``colour`` on a plain background."""
    scene = SceneRenderer(width, height, horizontal_fov_rad, rng)
    scene.paint_background()
    hue, saturation, value = (sum(bounds) / 2.0 for bounds in TUBE_HSV[colour])
    box = scene.place_cylinder(hsv_to_bgr(hue, saturation, value), TUBE_DIAMETER_M, TUBE_HEIGHT_M, distance_m,
                               shiny=False)
    if box is None:
        raise ValueError(f"a tube at {distance_m} m does not fit a {width}x{height} frame")
    truth = TubeTruth(colour, box, distance_m)
    return Frame(scene.photograph(nuisance), scene.camera_matrix, (), (truth,), (), nuisance)
