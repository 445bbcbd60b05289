"""Hard tag frames (issue 13): small tags in perspective behind motion blur, JPEG and
uneven light, drawn apart from both the simulator's renderer (sim/camera.py) and the
suites' scene renderer (frame_factory.py), so that the detector's settings are not
judged only on the pictures they were tuned on.

How a frame is made, unlike either of those:
- the marker (with its white quiet zone) is a texture mapped into the frame by one
  homography from a full 3-D pose: yaw, pitch and roll, so the quad is a general
  perspective quadrilateral, not a yawed board at the camera's height;
- the marker's side in the frame is drawn first (20 to 40 px), and the distance follows;
- ink is not black nor paper white: a printed tag's contrast under room light;
- the light is a gradient across the whole frame, plus a soft shadow edge that may cross
  the tag;
- the optics: a slight defocus, then a horizontal motion streak of up to 7 px (a base
  turning during the exposure), sensor noise, and JPEG at quality 40;
- a frame may hold a decoy: a tag of an id the executor does not accept, or a square
  pattern that is in no dictionary.

Every quantity is drawn from the frame's own ``rng``; ``HardTagTruth`` and the frame's
``draws`` say what was drawn.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from bt_executor.perception.camera_model import camera_matrix_from_fov
from frame_factory import marker_bits, non_dictionary_bits

WIDTH = HEIGHT = 250                 # the OAK-D preview
FOV_RAD = math.radians(42.0)         # the real preview's view across (perception.yaml)
SIDE_PX = (20.0, 40.0)               # the marker's mean side in the frame
BLUR_PX = (0.0, 7.0)                 # horizontal streak length
JPEG_QUALITY = 40
YAW_RAD, PITCH_RAD, ROLL_RAD = math.radians(55.0), math.radians(25.0), math.radians(20.0)
QUIET_CELLS = 1.0                    # white paper around the marker's 6x6 cells, in cells
ACCEPTED_IDS = (1, 2, 3)
_SUPER = 4                           # supersampling of the warp, then area-averaged
_TEXELS = 24                         # texture pixels per cell


@dataclass(frozen=True)
class HardTagTruth:
    """The tag drawn: its id, corners (TL, TR, BR, BL of the black square) and centre in
    the frame, its mean side in pixels and the camera-to-centre distance (metres, for a
    ``side_m`` tag)."""

    tag_id: int
    corners: np.ndarray
    centre: np.ndarray
    side_px: float
    distance_m: float

    @property
    def width_px(self) -> float:
        """Horizontal extent of the tag in the frame (the scoring's tolerance uses it)."""
        return float(self.corners[:, 0].max() - self.corners[:, 0].min())


@dataclass(frozen=True)
class HardTagFrame:
    """A JPEG frame, its intrinsics, the accepted tag in it, and every draw."""

    jpeg: bytes
    camera_matrix: np.ndarray
    tags: tuple[HardTagTruth, ...]
    draws: dict
    decoys: tuple[str, ...] = ()

    @property
    def image(self) -> np.ndarray:
        """The decoded JPEG (BGR)."""
        return cv2.imdecode(np.frombuffer(self.jpeg, np.uint8), cv2.IMREAD_COLOR)


def _rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Camera-frame rotation of a tag facing the camera: yaw about y, pitch about x, roll about z."""
    cy, sy, cp, sp, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch), math.cos(roll), \
        math.sin(roll)
    about_y = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    about_x = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    about_z = np.array([[cr, -sr, 0.0], [sr, cr, 0.0], [0.0, 0.0, 1.0]])
    return about_z @ about_y @ about_x


def _project(k: np.ndarray, points: np.ndarray) -> np.ndarray:
    return np.stack([k[0, 0] * points[:, 0] / points[:, 2] + k[0, 2],
                     k[1, 1] * points[:, 1] / points[:, 2] + k[1, 2]], axis=1)


def _texture(cells: np.ndarray, ink: float, paper: float) -> np.ndarray:
    """The marker's cells inside a quiet zone of paper, as a float grey texture."""
    quiet = int(round(QUIET_CELLS * _TEXELS))
    marker = np.kron(cells.astype(np.float32), np.ones((_TEXELS, _TEXELS), np.float32))
    marker = ink + (paper - ink) * marker
    return cv2.copyMakeBorder(marker, quiet, quiet, quiet, quiet, cv2.BORDER_CONSTANT, value=float(paper))


def _background(rng: np.random.Generator) -> np.ndarray:
    """A wall: a grey level with low-frequency blotches and a few straight edges (clutter, a door frame)."""
    grey = rng.uniform(70.0, 200.0)
    coarse = rng.normal(0.0, rng.uniform(5.0, 25.0), size=(6, 6)).astype(np.float32)
    canvas = grey + cv2.resize(coarse, (WIDTH, HEIGHT), interpolation=cv2.INTER_CUBIC)
    for _ in range(int(rng.integers(0, 4))):
        x0, y0 = (int(v) for v in rng.integers(0, WIDTH, size=2))
        x1, y1 = x0 + int(rng.integers(20, 120)), y0 + int(rng.integers(20, 120))
        canvas[y0:y1, x0:x1] = rng.uniform(30.0, 230.0)
    return np.clip(canvas, 0.0, 255.0)


def _light(rng: np.random.Generator) -> tuple[np.ndarray, dict]:
    """The gain over the frame: a linear gradient, and maybe a soft shadow's edge."""
    gradient, azimuth = rng.uniform(0.0, 0.5), rng.uniform(-math.pi, math.pi)
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    along = ((xs - WIDTH / 2) * math.cos(azimuth) + (ys - HEIGHT / 2) * math.sin(azimuth)) / WIDTH
    gain = rng.uniform(0.6, 1.25) * (1.0 + gradient * along)
    shadow = 0.0
    if rng.random() < 0.4:
        shadow = rng.uniform(0.2, 0.45)
        angle, offset, softness = rng.uniform(-math.pi, math.pi), rng.uniform(-60.0, 60.0), rng.uniform(2.0, 10.0)
        signed = (xs - WIDTH / 2) * math.cos(angle) + (ys - HEIGHT / 2) * math.sin(angle) - offset
        gain = gain * (1.0 - shadow / (1.0 + np.exp(np.clip(-signed / softness, -50.0, 50.0))))
    return gain.astype(np.float32), {"light_gradient": gradient, "shadow": shadow}


def _motion_kernel(length_px: float, angle_rad: float) -> np.ndarray:
    """A streak of ``length_px`` (fractional lengths too), drawn anti-aliased at 8x and area-averaged."""
    size = int(math.ceil(length_px)) + 3
    size += 1 - size % 2
    scale = 8
    big = np.zeros((size * scale, size * scale), np.float32)
    centre = (size * scale - 1) / 2.0
    dx, dy = math.cos(angle_rad) * length_px * scale / 2.0, math.sin(angle_rad) * length_px * scale / 2.0
    shift = 4  # cv2.line's fractional bits
    cv2.line(big, (int((centre - dx) * 2 ** shift), int((centre - dy) * 2 ** shift)),
             (int((centre + dx) * 2 ** shift), int((centre + dy) * 2 ** shift)), 1.0, thickness=scale,
             lineType=cv2.LINE_AA, shift=shift)
    kernel = cv2.resize(big, (size, size), interpolation=cv2.INTER_AREA)
    return kernel / kernel.sum()


def _place(canvas: np.ndarray, texture: np.ndarray, k: np.ndarray, rotation: np.ndarray, centre: np.ndarray,
           side_m: float) -> np.ndarray:
    """Warps ``texture`` (a marker of ``side_m`` with its quiet zone) onto ``canvas`` at the
    pose, supersampled; returns the black square's corners in the frame."""
    board_half = side_m / 2.0 * (6.0 + 2.0 * QUIET_CELLS) / 6.0
    def corners(half: float) -> np.ndarray:
        local = np.array([[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0], [-half, half, 0.0]])
        return _project(k, local @ rotation.T + centre)
    board = corners(board_half)
    size = texture.shape[0]
    source = np.array([[0, 0], [size, 0], [size, size], [0, size]], np.float32) - 0.5
    # At _SUPER times the resolution, a frame pixel's centre u sits at (u + 0.5) * _SUPER - 0.5.
    target = ((board + 0.5) * _SUPER - 0.5).astype(np.float32)
    homography = cv2.getPerspectiveTransform(source, target)
    big = (WIDTH * _SUPER, HEIGHT * _SUPER)
    warped = cv2.warpPerspective(texture, homography, big, flags=cv2.INTER_LINEAR, borderValue=0.0)
    alpha = cv2.warpPerspective(np.ones_like(texture), homography, big, flags=cv2.INTER_LINEAR, borderValue=0.0)
    warped = cv2.resize(warped, (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)
    alpha = cv2.resize(alpha, (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)
    canvas[:] = canvas * (1.0 - alpha) + warped
    return corners(side_m / 2.0)


def _pose(rng: np.random.Generator, k: np.ndarray, side_m: float, side_px: float) -> tuple[np.ndarray, np.ndarray]:
    rotation = _rotation(rng.uniform(-YAW_RAD, YAW_RAD), rng.uniform(-PITCH_RAD, PITCH_RAD),
                         rng.uniform(-ROLL_RAD, ROLL_RAD))
    distance = k[0, 0] * side_m / side_px
    u, v = rng.uniform(30.0, WIDTH - 30.0), rng.uniform(30.0, HEIGHT - 30.0)
    ray = np.array([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], 1.0])
    return rotation, ray / np.linalg.norm(ray) * distance


def _mean_side(quad: np.ndarray) -> float:
    return float(np.mean(np.hypot(*(np.roll(quad, -1, axis=0) - quad).T)))


def _fits(quad: np.ndarray, taken: list[np.ndarray], margin: float) -> bool:
    x0, y0 = quad.min(axis=0) - margin
    x1, y1 = quad.max(axis=0) + margin
    if x0 < 0 or y0 < 0 or x1 > WIDTH - 1 or y1 > HEIGHT - 1:
        return False
    return all(x1 < o[:, 0].min() - margin or o[:, 0].max() + margin < x0 or y1 < o[:, 1].min() - margin
               or o[:, 1].max() + margin < y0 for o in taken)


def hard_tag_frame(rng: np.random.Generator, side_m: float = 0.2) -> HardTagFrame:
    """One 250x250 JPEG frame with one accepted tag of 20 to 40 px side and maybe a decoy."""
    k = camera_matrix_from_fov(WIDTH, HEIGHT, FOV_RAD)
    while True:
        canvas = _background(rng)
        ink, paper = rng.uniform(10.0, 70.0), rng.uniform(170.0, 245.0)
        tag_id = int(rng.choice(ACCEPTED_IDS))
        wanted_px = rng.uniform(*SIDE_PX)
        rotation, centre = _pose(rng, k, side_m, wanted_px)
        board_half = side_m / 2.0 * (6.0 + 2.0 * QUIET_CELLS) / 6.0
        local = np.array([[-1, -1, 0.0], [1, -1, 0.0], [1, 1, 0.0], [-1, 1, 0.0]]) * board_half
        board = _project(k, local @ rotation.T + centre)
        if not _fits(board, [], 2.0):
            continue
        corners = _place(canvas, _texture(marker_bits(tag_id), ink, paper), k, rotation, centre, side_m)
        side_px = _mean_side(corners)
        if not SIDE_PX[0] <= side_px <= SIDE_PX[1]:
            continue
        decoys: list[str] = []
        if rng.random() < 0.5:
            other_rotation, other_centre = _pose(rng, k, side_m, rng.uniform(*SIDE_PX))
            other = _project(k, local @ other_rotation.T + other_centre)
            if _fits(other, [board], 4.0):
                if rng.random() < 0.5:
                    cells, what = marker_bits(int(rng.integers(4, 50))), "tag of another id"
                else:
                    cells, what = non_dictionary_bits(rng), "non-dictionary pattern"
                _place(canvas, _texture(cells, ink, paper), k, other_rotation, other_centre, side_m)
                decoys.append(what)
        gain, light = _light(rng)
        canvas = canvas * gain
        defocus = rng.uniform(0.0, 0.6)
        if defocus > 0.05:
            canvas = cv2.GaussianBlur(canvas, (0, 0), defocus)
        blur_px, blur_angle = rng.uniform(*BLUR_PX), rng.normal(0.0, 0.05)
        if blur_px >= 0.5:
            canvas = cv2.filter2D(canvas, -1, _motion_kernel(blur_px, blur_angle), borderType=cv2.BORDER_REFLECT)
        tint = rng.uniform(0.92, 1.08, size=3)
        noise_sigma = rng.uniform(1.5, 6.0)
        colour = canvas[:, :, None] * tint[None, None, :] + rng.normal(0.0, noise_sigma, size=(HEIGHT, WIDTH, 3))
        image = np.clip(np.round(colour), 0, 255).astype(np.uint8)
        ok, jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        assert ok
        truth = HardTagTruth(tag_id, corners, _diagonal_crossing(corners), side_px, float(np.linalg.norm(centre)))
        draws = {"side_px": side_px, "blur_px": float(blur_px), "blur_angle_rad": float(blur_angle),
                 "defocus_sigma": float(defocus), "noise_sigma": float(noise_sigma), "ink": float(ink),
                 "paper": float(paper), **light}
        return HardTagFrame(jpeg.tobytes(), k, (truth,), draws, tuple(decoys))


def _diagonal_crossing(quad: np.ndarray) -> np.ndarray:
    p0, p1, p2, p3 = quad
    d02, d13 = p2 - p0, p3 - p1
    t = ((p1[0] - p0[0]) * d13[1] - (p1[1] - p0[1]) * d13[0]) / (d02[0] * d13[1] - d02[1] * d13[0])
    return p0 + t * d02
