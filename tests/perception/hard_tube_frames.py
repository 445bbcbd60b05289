"""Hard tube frames (issue 13): small, shaded, occluded and streaked tubes of real paint
under an off white balance, drawn apart from both the simulator's renderer (sim/camera.py)
and the suites' scene renderer (frame_factory.py), so that the tube detector's settings
are not judged only on the pictures they were tuned on.

How a frame is made, unlike either of those:
- every pixel is a ray (3x3 rays per pixel, averaged) cast from a level camera at the
  robot's camera height into a room: a floor of planks in perspective, a wall at 2.8-5 m
  yawed up to 0.5 rad with a skirting board, 0-3 upright cylinders (one tube of each
  colour at most, as in the course) and at most one flat box; one depth buffer decides
  what is seen, so tubes hide each other, and the frame's edges cut them, as they fall;
- the scene is lit in linear light by one room light (azimuth and elevation drawn, a
  backlit tube shows its dark side) plus an ambient share: Lambert shading across the
  cylinder and a Blinn-Phong specular stripe whose gloss is drawn (matte print to glossy
  paint); the light's spatial falloff is a gradient over the frame;
- a tube's colour is a named real paint or print colour (hot pink, royal blue, emerald
  ...), jittered per channel, not a point in the detector's HSV boxes;
- the camera: auto-exposure to a drawn mean level, a white-balance error along the
  amber-blue axis (up to 12 %) and the green-magenta axis (up to 5 %), slight defocus and a
  horizontal motion streak of up to 7 px, all in linear light; shot and read noise; the
  sRGB tone curve; JPEG at quality 40 (4:2:0 chroma, as image_transport's encoder);
- decoys: a flat box (a folder, a book) of nearly a tube's paint lying on the floor, and
  a poster of a low-saturation pink (dusty rose, skin) on the wall; walls and floors are
  greys warmed, cooled or tinted as painted rooms are (saturation well below a tube's).

A tube is *detectable* when at least ``MIN_VISIBLE_PX`` of its pixels are seen, its widest
seen row spans at least ``MIN_VISIBLE_WIDTH_PX`` (JPEG keeps colour at half resolution: a
narrower sliver takes its neighbours' chroma), and nearer objects hide at most
``MAX_OCCLUDED_SHARE`` of its pixels inside the frame. The frame's edge may cut any share.

Every quantity is drawn from the frame's own ``rng``; ``HardTubeTruth``, ``HardDecoy`` and
the frame's ``draws`` say what was drawn.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from bt_executor.perception.camera_model import camera_matrix_from_fov

WIDTH = HEIGHT = 250                 # the OAK-D preview
FOV_RAD = math.radians(42.0)         # the real preview's view across (perception.yaml)
CAMERA_HEIGHT_M = 0.2435             # robot_geometry.yaml camera.height; the camera is level
DISTANCE_M = (0.3, 2.5)              # camera to a tube's axis, along the floor
DIAMETER_M = (0.040, 0.050)          # sim.yaml randomized tube_diameter
TUBE_HEIGHT_M = (0.23, 0.27)         # sim.yaml randomized tube_height
WALL_DISTANCE_M = (2.8, 5.0)
BLUR_PX = (0.0, 7.0)                 # horizontal streak length
JPEG_QUALITY = 40
TUBE_COLOURS = ("pink", "green", "blue")
MIN_VISIBLE_PX = 60
MIN_VISIBLE_WIDTH_PX = 4
MAX_OCCLUDED_SHARE = 0.5
_SUPER = 3                           # rays per pixel along each axis
_BACKGROUND, _BOX, _POSTER = -1, 3, 4  # ids in the id buffer besides the tubes' 0..2

# Named paint and print colours (sRGB), the shades a real tube of each colour comes in.
PAINTS: dict[str, dict[str, tuple[int, int, int]]] = {
    "pink": {"hot pink": (255, 105, 180), "deep pink": (255, 20, 147), "brilliant rose": (246, 83, 166),
             "persian pink": (247, 127, 190), "fuchsia": (214, 60, 200), "magenta pink": (204, 51, 139)},
    "green": {"kelly green": (76, 187, 23), "lime green": (50, 205, 50), "forest green": (34, 139, 34),
              "emerald": (80, 200, 120), "shamrock": (0, 158, 96), "signal green": (0, 165, 80)},
    "blue": {"royal blue": (65, 105, 225), "cobalt": (0, 71, 171), "sapphire": (15, 82, 186),
             "azure": (0, 127, 255), "signal blue": (0, 102, 204), "ultramarine": (40, 30, 160)},
}
PAINT_JITTER = 0.12                  # each linear channel of a paint varies by this share
POSTER_SATURATION = (0.12, 0.25)     # the dusty pink poster, sRGB HSV saturation (a tube's is above 0.45)


@dataclass(frozen=True)
class HardTubeTruth:
    """A tube drawn in the frame.

    Args:
        colour: 'pink', 'green' or 'blue'.
        paint: the named paint it wears.
        box: the seen pixels' box (x0, y0, x1, y1), pixel centres, inclusive.
        centre_x: the seen pixels' mean column.
        axis_u: the column of its axis (at its depth), seen or not.
        distance_m: camera to axis along the floor.
        width_px: its full width in the frame.
        visible_px: pixels (area) where it is what the camera sees.
        visible_width_px: the widest seen row.
        occluded_share: share of its pixels inside the frame that nearer objects hide.
        cut_share: share of its silhouette outside the frame.
    """

    colour: str
    paint: str
    box: tuple[float, float, float, float]
    centre_x: float
    axis_u: float
    distance_m: float
    width_px: float
    visible_px: float
    visible_width_px: int
    occluded_share: float
    cut_share: float

    @property
    def detectable(self) -> bool:
        """Fairly findable (the module docstring's definition)."""
        return (self.visible_px >= MIN_VISIBLE_PX and self.visible_width_px >= MIN_VISIBLE_WIDTH_PX
                and self.occluded_share <= MAX_OCCLUDED_SHARE)

    def contains(self, x: float, y: float, slack: float) -> bool:
        """True if (x, y) lies in the seen box grown by ``slack`` pixels."""
        x0, y0, x1, y1 = self.box
        return x0 - slack <= x <= x1 + slack and y0 - slack <= y <= y1 + slack


@dataclass(frozen=True)
class HardDecoy:
    """A thing of nearly a tube's colour that is no tube: 'flat box' or 'pink poster', the
    tube colour it is near, and the seen pixels' box (x0, y0, x1, y1)."""

    kind: str
    near_colour: str
    box: tuple[float, float, float, float]

    def contains(self, x: float, y: float, slack: float) -> bool:
        """True if (x, y) lies in the seen box grown by ``slack`` pixels."""
        x0, y0, x1, y1 = self.box
        return x0 - slack <= x <= x1 + slack and y0 - slack <= y <= y1 + slack


@dataclass(frozen=True)
class HardTubeFrame:
    """A JPEG frame, its intrinsics, the tubes and decoys in it, and every draw."""

    jpeg: bytes
    camera_matrix: np.ndarray
    all_tubes: tuple[HardTubeTruth, ...]
    decoys: tuple[HardDecoy, ...]
    draws: dict

    @property
    def tubes(self) -> tuple[HardTubeTruth, ...]:
        """The detectable tubes: those recall counts."""
        return tuple(t for t in self.all_tubes if t.detectable)

    @property
    def image(self) -> np.ndarray:
        """The decoded JPEG (BGR)."""
        return cv2.imdecode(np.frombuffer(self.jpeg, np.uint8), cv2.IMREAD_COLOR)


def to_linear(srgb: np.ndarray) -> np.ndarray:
    """sRGB in 0..1 to linear light."""
    srgb = np.asarray(srgb, np.float64)
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


def to_srgb(linear: np.ndarray) -> np.ndarray:
    """Linear light (clipped to 0..1) to sRGB in 0..1."""
    linear = np.clip(linear, 0.0, 1.0)
    return np.where(linear <= 0.0031308, linear * 12.92, 1.055 * linear ** (1.0 / 2.4) - 0.055)


@dataclass(frozen=True)
class _Light:
    """Unit vector towards the room light (camera frame, y down), and the ambient share."""

    direction: np.ndarray
    ambient: float

    def diffuse(self, normals: np.ndarray) -> np.ndarray:
        return self.ambient + np.clip(normals @ self.direction, 0.0, None)


@dataclass(frozen=True)
class _Cylinder:
    x: float
    z: float
    radius: float
    height: float

    def hit(self, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Depth multiplier t (inf where missed) and outward normals of ``rays`` (N x 3, z = 1)."""
        dx, dy, dz = rays[:, 0], rays[:, 1], rays[:, 2]
        a = dx * dx + dz * dz
        b = dx * self.x + dz * self.z
        c = self.x ** 2 + self.z ** 2 - self.radius ** 2
        disc = b * b - a * c
        t_side = np.where(disc >= 0.0, (b - np.sqrt(np.clip(disc, 0.0, None))) / a, np.inf)
        y_side = t_side * dy
        t_side = np.where((y_side >= CAMERA_HEIGHT_M - self.height) & (y_side <= CAMERA_HEIGHT_M), t_side, np.inf)
        normals = np.stack([(t_side * dx - self.x) / self.radius, np.zeros_like(dx),
                            (t_side * dz - self.z) / self.radius], axis=1)
        top = CAMERA_HEIGHT_M - self.height
        if top > 0.0:  # the camera looks down on the top: a disc is seen
            with np.errstate(divide="ignore"):
                t_cap = np.where(dy > 0.0, top / dy, np.inf)
            inside = (t_cap * dx - self.x) ** 2 + (t_cap * dz - self.z) ** 2 <= self.radius ** 2
            cap = inside & (t_cap < t_side)
            t_side = np.where(cap, t_cap, t_side)
            normals[cap] = (0.0, -1.0, 0.0)
        return t_side, np.where(np.isfinite(t_side)[:, None], normals, 0.0)

    def corners(self) -> np.ndarray:
        r = self.radius
        return np.array([[self.x + sx * r, CAMERA_HEIGHT_M - sy * self.height, self.z + sz * r]
                         for sx in (-1, 1) for sy in (0, 1) for sz in (-1, 1)])


@dataclass(frozen=True)
class _FlatBox:
    x: float
    z: float
    yaw: float
    half: tuple[float, float, float]  # half length (its x), half height, half depth (its z)

    def _to_local(self, vectors: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return vectors @ np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])

    def hit(self, rays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Slab intersection: depth multiplier t (inf where missed) and outward normals."""
        centre = np.array([self.x, CAMERA_HEIGHT_M - self.half[1], self.z])
        origin = self._to_local(-centre[None, :])[0]
        local = self._to_local(rays)
        half = np.array(self.half)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-half - origin) / local, (half - origin) / local
        near, far = np.minimum(t1, t2), np.maximum(t1, t2)
        t_near, t_far = np.nanmax(near, axis=1), np.nanmin(far, axis=1)
        hit = (t_near <= t_far) & (t_near > 0.0)
        axis = np.argmax(near, axis=1)
        local_normals = np.zeros_like(local)
        local_normals[np.arange(len(rays)), axis] = -np.sign(local[np.arange(len(rays)), axis])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        normals = local_normals @ np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]]).T
        return np.where(hit, t_near, np.inf), np.where(hit[:, None], normals, 0.0)

    def corners(self) -> np.ndarray:
        lx, hy, lz = self.half
        local = np.array([[sx * lx, sy * hy, sz * lz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        world = local @ np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]]).T
        return world + np.array([self.x, CAMERA_HEIGHT_M - hy, self.z])


def _rays(k: np.ndarray, x0: int, y0: int, x1: int, y1: int) -> tuple[np.ndarray, tuple[int, int]]:
    """The rays (z = 1) of the sub-pixels of frame pixels x0..x1-1, y0..y1-1, row-major."""
    offsets = (np.arange(_SUPER) + 0.5) / _SUPER - 0.5
    us = (np.arange(x0, x1)[:, None] + offsets[None, :]).ravel()
    vs = (np.arange(y0, y1)[:, None] + offsets[None, :]).ravel()
    grid_u, grid_v = np.meshgrid((us - k[0, 2]) / k[0, 0], (vs - k[1, 2]) / k[1, 1])
    rays = np.stack([grid_u.ravel(), grid_v.ravel(), np.ones(grid_u.size)], axis=1)
    return rays, grid_u.shape


def _pixel_box(k: np.ndarray, corners: np.ndarray) -> tuple[int, int, int, int]:
    """Frame pixels (x0, y0, x1, y1, ends exclusive) covering projected ``corners``, unclipped."""
    u = k[0, 0] * corners[:, 0] / corners[:, 2] + k[0, 2]
    v = k[1, 1] * corners[:, 1] / corners[:, 2] + k[1, 2]
    return (int(math.floor(u.min())) - 1, int(math.floor(v.min())) - 1,
            int(math.ceil(u.max())) + 2, int(math.ceil(v.max())) + 2)


def _paint(rng: np.random.Generator, colour: str) -> tuple[str, np.ndarray]:
    name = str(rng.choice(list(PAINTS[colour])))
    linear = to_linear(np.array(PAINTS[colour][name]) / 255.0)
    return name, np.clip(linear * rng.uniform(1.0 - PAINT_JITTER, 1.0 + PAINT_JITTER, size=3), 0.005, 0.9)


def _tinted_grey(rng: np.random.Generator, grey_srgb: tuple[float, float], chroma: float,
                 hue_rad: float | None = None) -> np.ndarray:
    """A linear albedo: a grey level with a tint of up to ``chroma`` in a drawn (or given) direction."""
    grey = float(to_linear(rng.uniform(*grey_srgb) / 255.0))
    hue = rng.uniform(-math.pi, math.pi) if hue_rad is None else hue_rad
    # Two axes orthogonal to grey: amber-blue and green-magenta (RGB order).
    direction = math.cos(hue) * np.array([1.0, 0.0, -1.0]) / math.sqrt(2) + \
        math.sin(hue) * np.array([-1.0, 2.0, -1.0]) / math.sqrt(6)
    return grey * (1.0 + rng.uniform(0.0, chroma) * direction)


@dataclass(frozen=True)
class _Room:
    wall_distance: float
    wall_yaw: float
    wall: np.ndarray
    skirting: np.ndarray
    skirting_m: float
    floor: np.ndarray
    plank_m: float
    plank_yaw: float
    plank_shades: np.ndarray
    poster: tuple[float, float, float, float] | None  # along the wall s0, s1; height h0, h1
    poster_albedo: np.ndarray

    def render(self, ray_x: np.ndarray, ray_y: np.ndarray, light: _Light) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Linear colour, depth multiplier and id (background or poster) of the ray grid whose
        columns have x ``ray_x`` and rows y ``ray_y`` (z = 1): the wall's depth varies by
        column only and the floor's by row only, so the grid is an outer product."""
        cos_yaw, sin_yaw = math.cos(self.wall_yaw), math.sin(self.wall_yaw)
        t_wall = (self.wall_distance / (ray_x * sin_yaw + cos_yaw)).astype(np.float32)[None, :]
        with np.errstate(divide="ignore"):
            t_floor = np.where(ray_y > 0.0, CAMERA_HEIGHT_M / ray_y, np.inf).astype(np.float32)[:, None]
        on_floor = t_floor < t_wall
        t = np.where(on_floor, t_floor, t_wall)
        # Planks: each a shade of the floor, in world coordinates, so they recede in perspective.
        across = t_floor * (ray_x * math.cos(self.plank_yaw) + math.sin(self.plank_yaw)).astype(np.float32)[None, :]
        plank = (np.floor(np.where(on_floor, across, 0.0) / self.plank_m).astype(np.int32)
                 % len(self.plank_shades)).astype(np.uint8)
        height = CAMERA_HEIGHT_M - t_wall * ray_y.astype(np.float32)[:, None]
        material = np.where(on_floor, 0, np.where(height < self.skirting_m, 1, 2)).astype(np.uint8)
        ids = np.full(t.shape, _BACKGROUND, np.int8)
        if self.poster is not None:
            s0, s1, h0, h1 = self.poster
            along = t_wall * (ray_x * cos_yaw - sin_yaw).astype(np.float32)[None, :]
            on_poster = ~on_floor & (along >= s0) & (along <= s1) & (height >= h0) & (height <= h1)
            material[on_poster] = 3
            ids[on_poster] = _POSTER
        normal = np.array([sin_yaw, 0.0, cos_yaw])  # away from the camera
        floor_light = float(light.diffuse(np.array([[0.0, -1.0, 0.0]]))[0])
        wall_light = float(light.diffuse(-normal[None, :])[0])
        shades = np.zeros(256, np.float32)
        shades[:len(self.plank_shades)] = self.plank_shades * floor_light
        shade = np.where(on_floor, cv2.LUT(plank, shades), np.float32(wall_light))
        albedos = np.zeros((256, 3), np.float32)
        albedos[:4] = (self.floor, self.skirting, self.wall, self.poster_albedo)
        # Lookups and a merge, one channel at a time: far cheaper than numpy's 3-channel broadcasts.
        colour = cv2.merge([cv2.LUT(material, np.ascontiguousarray(albedos[:, c])) * shade for c in range(3)])
        return colour, t, ids


def _room(rng: np.random.Generator, k: np.ndarray, poster: bool) -> _Room:
    wall_distance, wall_yaw = rng.uniform(*WALL_DISTANCE_M), rng.uniform(-0.5, 0.5)
    wall = _tinted_grey(rng, (150.0, 235.0), 0.25)
    skirting = _tinted_grey(rng, (40.0, 240.0), 0.1)
    # A floor warm as wood or cork, or a cool grey (vinyl, concrete).
    floor = _tinted_grey(rng, (70.0, 180.0), 0.35, hue_rad=rng.uniform(-0.6, 0.4) if rng.random() < 0.6 else None)
    bounds = None
    poster_albedo = np.zeros(3)
    if poster:
        # A dusty pink: hue 320-345 degrees, low saturation, mid to light.
        hue, saturation, value = rng.uniform(320.0, 345.0), rng.uniform(*POSTER_SATURATION), rng.uniform(0.55, 0.9)
        hsv = np.uint8([[[hue / 2.0, saturation * 255.0, value * 255.0]]])
        poster_albedo = to_linear(cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0] / 255.0)
        width, tall = rng.uniform(0.2, 0.6), rng.uniform(0.2, 0.6)
        u = rng.uniform(20.0, WIDTH - 20.0)
        ray = np.array([(u - k[0, 2]) / k[0, 0], 0.0, 1.0])
        normal = np.array([math.sin(wall_yaw), 0.0, math.cos(wall_yaw)])
        point = ray * wall_distance / (ray @ normal)
        s = point[0] * math.cos(wall_yaw) - point[2] * math.sin(wall_yaw)
        bottom = rng.uniform(0.1, 0.5)
        bounds = (s - width / 2.0, s + width / 2.0, bottom, bottom + tall)
    return _Room(wall_distance, wall_yaw, wall, skirting, rng.uniform(0.05, 0.1), floor, rng.uniform(0.08, 0.2),
                 rng.uniform(-math.pi, math.pi), rng.uniform(0.85, 1.15, size=16), bounds, poster_albedo)


def _streak_kernel(length_px: float) -> np.ndarray:
    """A horizontal box of ``length_px``: each tap weighs its pixel's overlap with the streak."""
    reach = int(math.ceil(length_px / 2.0 + 0.5))
    taps = np.arange(-reach, reach + 1, dtype=np.float64)
    overlap = np.clip(np.minimum(taps + 0.5, length_px / 2.0) - np.maximum(taps - 0.5, -length_px / 2.0), 0.0, None)
    return (overlap / overlap.sum()).astype(np.float32)[None, :]


def _place_tubes(rng: np.random.Generator, count: int, radius: float) -> list[tuple[float, float]]:
    """Axis positions (x, z) on the floor: bearings a little past the view's edges (a tube may
    be cut), and sometimes right behind a tube already placed (so that it is partly hidden)."""
    half_view = FOV_RAD / 2.0 + 0.03
    placed: list[tuple[float, float]] = []
    while len(placed) < count:
        if placed and rng.random() < 0.4:
            front_x, front_z = placed[int(rng.integers(len(placed)))]
            front_distance = math.hypot(front_x, front_z)
            if front_distance + 0.15 >= DISTANCE_M[1]:
                continue
            distance = rng.uniform(front_distance + 0.15, DISTANCE_M[1])
            bearing = math.atan2(front_x, front_z) + rng.uniform(-2.0, 2.0) * radius / front_distance
        else:
            distance, bearing = rng.uniform(*DISTANCE_M), rng.uniform(-half_view, half_view)
        x, z = distance * math.sin(bearing), distance * math.cos(bearing)
        if all(math.hypot(x - px, z - pz) >= 2.0 * radius + 0.01 for px, pz in placed):
            placed.append((x, z))
    return placed


def _flat_box(rng: np.random.Generator, tubes: list[_Cylinder]) -> _FlatBox | None:
    """A folder or book lying on the floor in view, clear of the tubes' feet, or None."""
    for _ in range(20):
        distance, bearing = rng.uniform(0.5, 2.5), rng.uniform(-FOV_RAD / 2.0, FOV_RAD / 2.0)
        half = (rng.uniform(0.1, 0.15), rng.uniform(0.015, 0.04), rng.uniform(0.075, 0.125))
        box = _FlatBox(distance * math.sin(bearing), distance * math.cos(bearing), rng.uniform(-math.pi, math.pi), half)
        reach = math.hypot(half[0], half[2])
        if all(math.hypot(box.x - t.x, box.z - t.z) >= reach + t.radius + 0.1 for t in tubes):
            return box
    return None


def _apart(a: tuple[int, int, int, int], b: tuple[int, int, int, int], gap: float) -> bool:
    return a[2] + gap <= b[0] or b[2] + gap <= a[0] or a[3] + gap <= b[1] or b[3] + gap <= a[1]


def hard_tube_frame(rng: np.random.Generator) -> HardTubeFrame:
    """One 250x250 JPEG frame with 0-3 tubes (each colour at most once) and maybe decoys."""
    k = camera_matrix_from_fov(WIDTH, HEIGHT, FOV_RAD)
    while True:
        frame = _try_frame(rng, k)
        if frame is not None:
            return frame


def _try_frame(rng: np.random.Generator, k: np.ndarray) -> HardTubeFrame | None:
    """A frame, or None when a draw left a tube unseen or a decoy touching a tube of its colour."""
    radius, height = rng.uniform(*DIAMETER_M) / 2.0, rng.uniform(*TUBE_HEIGHT_M)
    colours = [str(c) for c in rng.permutation(TUBE_COLOURS)[: int(rng.integers(0, 4))]]
    tubes = [_Cylinder(x, z, radius, height) for x, z in _place_tubes(rng, len(colours), radius)]
    paints = [_paint(rng, colour) for colour in colours]
    gloss = [(rng.uniform(0.02, 0.6), rng.uniform(8.0, 80.0)) for _ in tubes]
    box = _flat_box(rng, tubes) if rng.random() < 0.4 else None
    box_colour = str(rng.choice(TUBE_COLOURS))
    box_paint = _paint(rng, box_colour)[1]
    box_paint = box_paint + rng.uniform(0.0, 0.3) * (float(box_paint.mean()) - box_paint)  # greyed a little
    room = _room(rng, k, poster=rng.random() < 0.3)
    elevation, azimuth = rng.uniform(0.5, 1.3), rng.uniform(-math.pi, math.pi)
    light = _Light(np.array([math.cos(elevation) * math.sin(azimuth), -math.sin(elevation),
                             math.cos(elevation) * math.cos(azimuth)]), rng.uniform(0.3, 0.6))

    offsets = (np.arange(_SUPER) + 0.5) / _SUPER - 0.5
    sub = (np.arange(WIDTH)[:, None] + offsets[None, :]).ravel()
    colour, depth, ids = room.render((sub - k[0, 2]) / k[0, 0], (sub - k[1, 2]) / k[1, 1], light)
    own_in_frame, own_total = [], []
    objects = [(i, tube) for i, tube in enumerate(tubes)] + ([(_BOX, box)] if box is not None else [])
    boxes = {}
    for index, thing in objects:
        x0, y0, x1, y1 = _pixel_box(k, thing.corners())
        boxes[index] = (x0, y0, x1, y1)
        local_rays, local_shape = _rays(k, x0, y0, x1, y1)
        t, normals = thing.hit(local_rays)
        if index == _BOX:
            albedo, shine = box_paint, (0.0, 1.0)
        else:
            albedo, shine = paints[index][1], gloss[index]
        view = -local_rays / np.linalg.norm(local_rays, axis=1, keepdims=True)
        halfway = light.direction[None, :] + view
        halfway /= np.linalg.norm(halfway, axis=1, keepdims=True)
        lit = (normals @ light.direction) > 0.0
        specular = shine[0] * np.clip(np.sum(normals * halfway, axis=1), 0.0, None) ** shine[1] * lit
        shaded = albedo[None, :] * light.diffuse(normals)[:, None] + specular[:, None]
        t, shaded = t.reshape(local_shape), shaded.reshape(*local_shape, 3)
        hit = np.isfinite(t)
        # The part inside the frame, in sub-pixels.
        fx0, fy0 = max(x0, 0) * _SUPER, max(y0, 0) * _SUPER
        fx1, fy1 = min(x1, WIDTH) * _SUPER, min(y1, HEIGHT) * _SUPER
        if index != _BOX:
            own_total.append(float(hit.sum()) / _SUPER ** 2)
            own_in_frame.append(0.0)
        if fx1 <= fx0 or fy1 <= fy0:
            continue
        lx0, ly0 = fx0 - x0 * _SUPER, fy0 - y0 * _SUPER
        part = (slice(ly0, ly0 + fy1 - fy0), slice(lx0, lx0 + fx1 - fx0))
        frame_part = (slice(fy0, fy1), slice(fx0, fx1))
        if index != _BOX:
            own_in_frame[-1] = float(hit[part].sum()) / _SUPER ** 2
        nearer = hit[part] & (t[part] < depth[frame_part])
        np.copyto(depth[frame_part], t[part], where=nearer)
        ids[frame_part][nearer] = index
        np.copyto(colour[frame_part], shaded[part].astype(np.float32), where=nearer[..., None])

    def coverage(index: int) -> np.ndarray:
        return cv2.resize((ids == index).astype(np.float32), (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)

    truths = []
    for index, tube in enumerate(tubes):
        seen = coverage(index)
        visible = float(seen.sum())
        if visible == 0.0:
            return None
        rows, cols = np.nonzero(seen >= 0.5)
        if rows.size == 0:
            return None
        box_seen = (float(cols.min()), float(rows.min()), float(cols.max()), float(rows.max()))
        truths.append(HardTubeTruth(
            colour=colours[index], paint=paints[index][0], box=box_seen,
            centre_x=float((seen.sum(axis=0) * np.arange(WIDTH)).sum() / visible),
            axis_u=float(k[0, 2] + k[0, 0] * tube.x / tube.z), distance_m=math.hypot(tube.x, tube.z),
            width_px=float(k[0, 0] * 2.0 * radius / math.hypot(tube.x, tube.z)), visible_px=visible,
            visible_width_px=int((seen >= 0.5).sum(axis=1).max()),
            # Clipped: the seen share is summed from the id buffer, the own one from the hits.
            occluded_share=min(max(1.0 - visible / own_in_frame[index], 0.0), 1.0),
            cut_share=min(max(1.0 - own_in_frame[index] / own_total[index], 0.0), 1.0)))
    decoys = []
    for index, kind, near in ((_BOX, "flat box", box_colour), (_POSTER, "pink poster", "pink")):
        seen = coverage(index)
        rows, cols = np.nonzero(seen >= 0.5)
        if rows.size:
            decoy_box = (float(cols.min()), float(rows.min()), float(cols.max()), float(rows.max()))
            # A decoy touching a tube of its colour would make one blob of both: a segmentation
            # question these frames do not ask.
            if any(t.colour == near and not _apart(decoy_box, t.box, 10.0) for t in truths):
                return None
            decoys.append(HardDecoy(kind, near, decoy_box))

    image_linear = cv2.resize(colour.astype(np.float32), (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)
    return _photograph(rng, image_linear, k, tuple(truths), tuple(decoys),
                       {"tubes": len(tubes), "diameter_m": 2.0 * radius, "height_m": height,
                        "paints": [p[0] for p in paints], "gloss": gloss, "light_elevation_rad": elevation,
                        "light_azimuth_rad": azimuth, "ambient": light.ambient,
                        "wall_distance_m": room.wall_distance, "wall_yaw_rad": room.wall_yaw})


def _photograph(rng: np.random.Generator, radiance: np.ndarray, k: np.ndarray, truths: tuple[HardTubeTruth, ...],
                decoys: tuple[HardDecoy, ...], draws: dict) -> HardTubeFrame:
    """The camera: light falloff, optics, exposure, white balance, noise, tone curve, JPEG."""
    gradient, azimuth = rng.uniform(0.0, 0.5), rng.uniform(-math.pi, math.pi)
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    along = ((xs - WIDTH / 2) * math.cos(azimuth) + (ys - HEIGHT / 2) * math.sin(azimuth)) / WIDTH
    image = radiance * cv2.merge([(1.0 + gradient * along).astype(np.float32)] * 3)
    defocus = rng.uniform(0.0, 0.7)
    if defocus > 0.05:
        image = cv2.GaussianBlur(image, (0, 0), defocus)
    blur_px = rng.uniform(*BLUR_PX)
    if blur_px >= 0.5:
        image = cv2.filter2D(image, -1, _streak_kernel(blur_px), borderType=cv2.BORDER_REFLECT)
    luminance = float((image @ np.array([0.2126, 0.7152, 0.0722], np.float32)).mean())
    exposure_mean = rng.uniform(0.09, 0.3)
    amber, magenta = rng.uniform(-0.12, 0.12), rng.uniform(-0.05, 0.05)
    gains = np.array([1.0 + amber + magenta / 2.0, 1.0 - magenta, 1.0 - amber + magenta / 2.0], np.float32)
    image = image * (gains * np.float32(exposure_mean / luminance))
    shot, read = rng.uniform(0.0002, 0.0015), rng.uniform(0.001, 0.004)
    image = image + rng.standard_normal(size=image.shape, dtype=np.float32) * np.sqrt(
        np.float32(shot) * np.clip(image, 0.0, None) + np.float32(read ** 2))
    rgb = np.round(to_srgb(image) * 255.0).astype(np.uint8)
    ok, jpeg = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
    assert ok
    draws = {**draws, "blur_px": float(blur_px), "defocus_sigma": float(defocus), "light_gradient": float(gradient),
             "exposure_mean": float(exposure_mean), "white_balance_amber": float(amber),
             "white_balance_magenta": float(magenta), "shot_noise": float(shot), "read_noise": float(read)}
    return HardTubeFrame(jpeg.tobytes(), k, truths, decoys, draws)
