"""The OAK-D preview camera: a level pinhole camera rendering floor, walls, tag boards
and tubes by casting one ray per image column, then blur, lighting, sensor noise and
JPEG compression.

Everything in the world is vertical and the camera has no pitch, so each column of the
image is a stack of vertical spans (floor, wall, board, tube) whose rows follow from the
depth the column's ray hits them at. Rays are ``position + t * (forward + a_u * right)``
with ``a_u = (u - cx) / fx``, so ``t`` is the depth along the optical axis.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Iterable

import cv2
import numpy as np

from bt_executor.sim.board_texture import board_texture
from bt_executor.sim.config import SimConfig
from bt_executor.sim.geometry import ray_box_exit, ray_circle, ray_segments
from bt_executor.sim.layout import WorldLayout
from bt_executor.sim.tubes import Tube

_NEAR = 0.03
_NOISE_FRAMES = 8


@dataclass(frozen=True)
class Lighting:
    """Room light as the camera sees it: overall gain and per-channel (BGR) tint."""

    gain: float = 1.0
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class CameraErrors:
    """How a camera as built differs from what ``camera_info`` and the robot's geometry
    say (a randomized world's; none by default).

    Args:
        focal: fx and fy off by these fractions.
        centre: the optical centre off by these pixels (u, v).
        forward, height: the mount off by these metres.
        tilt: pitch, rad, positive looking down; roll: rad, about the optical axis.
    """

    focal: tuple[float, float] = (0.0, 0.0)
    centre: tuple[float, float] = (0.0, 0.0)
    forward: float = 0.0
    height: float = 0.0
    tilt: float = 0.0
    roll: float = 0.0


@dataclass(frozen=True)
class Shadows:
    """Soft shadows on the floor, cast away from the room light by the standing tubes and
    the clutter.

    Args:
        strength: how much of the floor's light a shadow's core takes away (0..1).
        elevation: the light's angle above the floor, rad; a shadow is as long as its
            caster's height over tan(elevation).
    """

    strength: float
    elevation: float


class CameraRenderer:
    """Renders camera images of one world layout.

    Args:
        config: simulator configuration (camera, arena, tags, tubes, lighting).
        layout: the world's static layout.
        rng: random stream for sensor noise.
        light_gradient: the room light's gain change per metre along the world's x and y
            (a randomized world's; none by default).
        errors: how the camera as built differs from its calibration and mount.
        lens: the lens's distortion coefficients in OpenCV's order (camera_info reports
            them); empty for a distortion-free lens.
        shadows: the floor's shadows (a randomized world's; none by default).
    """

    def __init__(self, config: SimConfig, layout: WorldLayout, rng: np.random.Generator,
                 light_gradient: tuple[float, float] = (0.0, 0.0), errors: CameraErrors = CameraErrors(),
                 lens: tuple[float, ...] = (), shadows: Shadows | None = None):
        cam = config.camera
        # What camera_info says is the calibration; the picture is made by the camera as built.
        self.camera_matrix = np.array([[cam.fx, 0.0, cam.cx], [0.0, cam.fy, cam.cy], [0.0, 0.0, 1.0]])
        cam = dataclasses.replace(cam, mount_forward=cam.mount_forward + errors.forward,
                                  mount_height=cam.mount_height + errors.height)
        self._config = dataclasses.replace(config, camera=cam)
        self._layout = layout
        self._width, self._height = cam.width, cam.height
        self._fx, self._fy = cam.fx * (1.0 + errors.focal[0]), cam.fy * (1.0 + errors.focal[1])
        self._cx, self._cy = cam.cx + errors.centre[0], cam.cy + errors.centre[1]
        self._column_slope = (np.arange(cam.width) - self._cx) / self._fx
        self._row_offset = (np.arange(cam.height, dtype=np.float64) - self._cy)[:, None]
        self._turn = self._turn_homography(errors.tilt, errors.roll)
        self.distortion = tuple(float(value) for value in lens)
        self._lens_maps = self._lens_maps_of(self.distortion)
        self._shadows = shadows if shadows is not None and shadows.strength > 0.0 else None
        # The per-pixel maps of the walls and boards are computed in float32: float64
        # temporaries of a whole frame cost several times more here.
        self._row_offset32 = self._row_offset.astype(np.float32)
        self._light = (math.cos(config.lighting.azimuth), math.sin(config.lighting.azimuth))
        self._rng = rng
        self._gradient = light_gradient
        self._base = self._background()
        self._wall_palette = np.array([[self._shaded(config.arena.wall_bgr, normal)
                                        for normal in ((-1, 0), (1, 0), (0, -1), (0, 1))]], dtype=np.uint8)
        self._build_boards()
        self._build_obstacles()
        self._noise = self._noise_bank(cam.noise_sigma)
        self._blur = cam.blur_sigma
        self._blur_kernel = cv2.getGaussianKernel(3, cam.blur_sigma) if cam.blur_sigma > 0.0 else None
        self._jpeg_params = [int(cv2.IMWRITE_JPEG_QUALITY), cam.jpeg_quality]
        self._lut_key: Lighting | None = None
        self._lut = np.zeros((1, 256, 3), dtype=np.uint8)

    # --- static set-up -------------------------------------------------------------
    def _shade(self, normal: tuple[float, float]) -> float:
        lighting = self._config.lighting
        lam = max(0.0, normal[0] * self._light[0] + normal[1] * self._light[1])
        return lighting.ambient + lighting.diffuse * lam

    def _shaded(self, bgr: tuple[int, int, int], normal: tuple[float, float]) -> np.ndarray:
        return np.clip(np.array(bgr, dtype=np.float64) * self._shade(normal), 0, 255)

    def _background(self) -> np.ndarray:
        """Room above the horizon, floor below, a little darker with distance."""
        cam, arena = self._config.camera, self._config.arena
        image = np.empty((cam.height, cam.width, 3), dtype=np.uint8)
        below = self._row_offset[:, 0] > 0
        with np.errstate(divide="ignore"):
            depth = np.where(below, cam.mount_height * self._fy / np.maximum(self._row_offset[:, 0], 1e-9), np.inf)
        floor_shade = 0.8 + 0.2 * np.clip(1.0 - depth / 4.0, 0.0, 1.0)
        floor = np.array(arena.floor_bgr, dtype=np.float64)[None, :] * floor_shade[:, None]
        room = np.array(arena.room_bgr, dtype=np.float64)[None, :].repeat(cam.height, axis=0)
        rows = np.where(below[:, None], floor, room)
        image[:] = np.clip(rows, 0, 255).astype(np.uint8)[:, None, :]
        return image

    def _turn_homography(self, tilt: float, roll: float) -> np.ndarray | None:
        """The homography from a level camera's picture to one pitched by ``tilt`` (down)
        and rolled by ``roll``, about its optical centre: a pure turn moves no pixel's ray
        relative to another, so the level render warped by it is the turned camera's."""
        if tilt == 0.0 and roll == 0.0:
            return None
        c, s = math.cos(tilt), math.sin(tilt)
        # The turned camera's axes (rows) in the level camera's optical frame (x right, y down, z ahead).
        pitch = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
        c, s = math.cos(roll), math.sin(roll)
        turn = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) @ pitch
        k = np.array([[self._fx, 0.0, self._cx], [0.0, self._fy, self._cy], [0.0, 0.0, 1.0]])
        return k @ turn @ np.linalg.inv(k)

    def _lens_maps_of(self, distortion: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray] | None:
        """For each pixel of the picture through the lens, where the pinhole picture of the
        camera as built shows its ray (``None`` without distortion): the render is drawn
        pinhole and warped by these maps once per frame."""
        if not any(distortion):
            return None
        k = np.array([[self._fx, 0.0, self._cx], [0.0, self._fy, self._cy], [0.0, 0.0, 1.0]])
        columns, rows = np.meshgrid(np.arange(self._width, dtype=np.float64), np.arange(self._height, dtype=np.float64))
        pixels = np.stack((columns.ravel(), rows.ravel()), axis=1).reshape(-1, 1, 2)
        pinhole = cv2.undistortPoints(pixels, k, np.asarray(distortion, dtype=np.float64), P=k).reshape(
            self._height, self._width, 2).astype(np.float32)
        return cv2.convertMaps(pinhole[..., 0], pinhole[..., 1], cv2.CV_16SC2)

    def _build_boards(self) -> None:
        """Board faces as segments and a pre-shaded texture atlas: each board's front (plain
        and covered), and one solid column per back and side face."""
        tags = self._config.tags
        faults = self._config.faults
        segments, tiles, offsets, widths, boards = [], [], [], [], []
        self._front_segment: dict[int, int] = {}
        self._covered_offset: dict[int, int] = {}
        atlas_width = 0
        textures = []
        for board in self._layout.boards:
            plain = board_texture(board.tag_id, tags)
            covered = board_texture(board.tag_id, tags, cover_fraction=faults.tag_occlusion_cover_fraction,
                                    cover_bgr=faults.tag_occlusion_cover_bgr)
            textures.append((board, plain, covered))
        height = textures[0][1].image.shape[0]
        self._texture_ppm = textures[0][1].pixels_per_metre
        for board, plain, covered in textures:
            shade = self._shade(board.normal)
            front = np.clip(plain.image.astype(np.float64) * shade, 0, 255).astype(np.uint8)
            front_covered = np.clip(covered.image.astype(np.float64) * shade, 0, 255).astype(np.uint8)
            self._front_segment[board.tag_id] = len(segments)
            segments.append(board.face_segment())
            offsets.append(atlas_width)
            widths.append(front.shape[1])
            boards.append(board.tag_id)
            tiles.append(front)
            atlas_width += front.shape[1]
            self._covered_offset[board.tag_id] = atlas_width
            tiles.append(front_covered)
            atlas_width += front_covered.shape[1]
            (flx, fly), (frx, fry), (brx, bry), (blx, bly) = board.corners()
            nx, ny = board.normal
            ax, ay = board.along
            for segment, normal in (((brx, bry, blx, bly), (-nx, -ny)), ((flx, fly, blx, bly), (-ax, -ay)),
                                    ((frx, fry, brx, bry), (ax, ay))):
                segments.append(segment)
                offsets.append(atlas_width)
                widths.append(1)
                boards.append(board.tag_id)
                column = np.empty((height, 1, 3), dtype=np.uint8)
                column[:] = self._shaded(tags.board_back_bgr, normal).astype(np.uint8)
                tiles.append(column)
                atlas_width += 1
        atlas = np.concatenate(tiles, axis=1)
        self._atlas = atlas
        self._segments = np.array(segments, dtype=np.float64)
        self._segment_offset = np.array(offsets, dtype=np.int64)
        self._segment_width = np.array(widths, dtype=np.int64)
        self._segment_board = np.array(boards, dtype=np.int64)

    def _build_obstacles(self) -> None:
        """Clutter's sides as segments, each with its height and its shaded colour; pieces
        lower than the camera, whose tops it sees, apart."""
        height = self._config.camera.mount_height
        tall = [obstacle for obstacle in self._layout.obstacles if obstacle.height >= height]
        self._low_obstacles = [obstacle for obstacle in self._layout.obstacles if obstacle.height < height]
        faces = [(segment, obstacle.height, self._shaded(obstacle.bgr, normal))
                 for obstacle in tall for segment, normal in obstacle.faces()]
        self._obstacle_segments = np.array([face[0] for face in faces], dtype=np.float64).reshape(-1, 4)
        self._obstacle_heights = np.array([face[1] for face in faces], dtype=np.float64)
        self._obstacle_colours = np.array([face[2] for face in faces], dtype=np.uint8).reshape(-1, 3)

    def _noise_bank(self, sigma: float) -> list[tuple[np.ndarray, np.ndarray]]:
        """Pre-drawn sensor noise, split into the parts that brighten and that darken, so a
        frame adds it with two saturating OpenCV calls."""
        if sigma <= 0.0:
            return []
        shape = (self._height, self._width, 3)
        bank = []
        for _ in range(_NOISE_FRAMES):
            noise = np.rint(self._rng.normal(0.0, sigma, size=shape))
            bank.append((np.clip(noise, 0, 255).astype(np.uint8), np.clip(-noise, 0, 255).astype(np.uint8)))
        return bank

    # --- per frame -----------------------------------------------------------------
    def render(self, pose: tuple[float, float, float], tubes: Iterable[Tube], lighting: Lighting = Lighting(),
               covered_tags: frozenset[int] = frozenset()) -> np.ndarray:
        """Renders one BGR frame.

        Args:
            pose: robot pose ``(x, y, yaw)`` in the world frame.
            tubes: the tubes (standing, held or fallen).
            lighting: the room light at this moment.
            covered_tags: tags whose marker is under a sheet (``tag_occlusion`` fault).

        Returns:
            The image, HxWx3 uint8.
        """
        cam = self._config.camera
        x, y, yaw = pose
        fwd = (math.cos(yaw), math.sin(yaw))
        right = (math.sin(yaw), -math.cos(yaw))
        px, py = x + fwd[0] * cam.mount_forward, y + fwd[1] * cam.mount_forward
        dx = fwd[0] + right[0] * self._column_slope
        dy = fwd[1] + right[1] * self._column_slope
        image = self._base.copy()

        wall_depth, wall = ray_box_exit(px, py, dx, dy, self._layout.half_x, self._layout.half_y)
        self._draw_walls(image, wall_depth, wall)
        depth_limit = self._draw_boards(image, px, py, dx, dy, wall_depth, covered_tags)
        depth_limit = self._draw_obstacles(image, px, py, dx, dy, depth_limit)
        camera = (px, py, fwd, right)
        if self._shadows is not None:
            self._shade_floor(image, camera, depth_limit, tubes)
        for obstacle in self._low_obstacles:
            self._draw_low_obstacle(image, camera, obstacle, depth_limit)
        column_gain = None
        if self._gradient != (0.0, 0.0):
            # The light where each column's ray meets the room, the nearest wall, board or piece.
            seen_x, seen_y = px + depth_limit * dx, py + depth_limit * dy
            column_gain = np.clip(1.0 + self._gradient[0] * seen_x + self._gradient[1] * seen_y, 0.3, 2.0)
        ordered = sorted(tubes, key=lambda tube: -((tube.x - px) * fwd[0] + (tube.y - py) * fwd[1]))
        for tube in ordered:
            if tube.standing:
                self._draw_upright_tube(image, camera, dx, dy, tube, depth_limit)
            else:
                self._draw_fallen_tube(image, camera, tube, depth_limit)
        if self._turn is not None:
            image = cv2.warpPerspective(image, self._turn, (self._width, self._height), flags=cv2.INTER_LINEAR,
                                        borderMode=cv2.BORDER_REPLICATE)
        if self._lens_maps is not None:
            image = cv2.remap(image, *self._lens_maps, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        return self._finish(image, lighting, column_gain)

    def _shade_floor(self, image: np.ndarray, camera: tuple, depth_limit: np.ndarray,
                     tubes: Iterable[Tube]) -> None:
        """Darkens the visible floor in the shadows of the standing tubes and the clutter:
        each a soft strip from its foot away from the light, as wide as its caster and
        fading out at the length its height and the light's elevation give. Only the
        pixels of each shadow's box in the image are computed."""
        px, py, fwd, right = camera
        shadows, (lx, ly) = self._shadows, self._light
        casters = [(tube.x, tube.y, self._config.tubes.radius, self._config.tubes.height)
                   for tube in tubes if tube.standing and tube.z == 0.0]
        casters += [(piece.x, piece.y, max(piece.length, piece.width) / 2.0, piece.height)
                    for piece in self._layout.obstacles]
        first_row = int(math.floor(self._cy)) + 1
        reach_per_height = 1.0 / math.tan(shadows.elevation)
        for x, y, radius, height in casters:
            length = height * reach_per_height + radius
            half = radius + 0.03
            corners = [(x + lx * radius + ly * side, y + ly * radius - lx * side) for side in (-half, half)]
            corners += [(x - lx * length + ly * side, y - ly * length - lx * side) for side in (-half, half)]
            ahead = [(cx - px) * fwd[0] + (cy - py) * fwd[1] for cx, cy in corners]
            if max(ahead) < _NEAR:
                continue
            if min(ahead) < _NEAR:
                # Part of it lies beside or behind the camera: look over the whole floor.
                cols, rows = (0, self._width), (first_row, self._height)
            else:
                lateral = [(cx - px) * right[0] + (cy - py) * right[1] for cx, cy in corners]
                columns = [self._cx + self._fx * side / depth for side, depth in zip(lateral, ahead)]
                cols = (max(0, int(min(columns))), min(self._width, int(max(columns)) + 2))
                rows = (max(first_row, int(self._cy + self._fy * self._config.camera.mount_height / max(ahead))),
                        min(self._height, int(self._cy + self._fy * self._config.camera.mount_height / min(ahead)) + 2))
            if cols[0] >= cols[1] or rows[0] >= rows[1]:
                continue
            window = image[rows[0]:rows[1], cols[0]:cols[1]]
            depth = (self._config.camera.mount_height * self._fy / self._row_offset[rows[0]:rows[1]])
            slope = self._column_slope[None, cols[0]:cols[1]]
            floor_x = px + depth * (fwd[0] + right[0] * slope) - x
            floor_y = py + depth * (fwd[1] + right[1] * slope) - y
            along = -(floor_x * lx + floor_y * ly)
            across = floor_x * ly - floor_y * lx
            darkness = (np.clip(1.0 - along / length, 0.0, 1.0) * (along > -radius)
                        * np.exp(-(across / (radius + 0.01)) ** 2))
            darkness *= depth < depth_limit[None, cols[0]:cols[1]]
            window[:] = (window * (1.0 - shadows.strength * darkness)[..., None]).astype(np.uint8)

    def _draw_walls(self, image: np.ndarray, depth: np.ndarray, wall: np.ndarray) -> None:
        """Each column's wall span, drawn by one nearest-neighbour remap of the four wall
        colours: a pixel's source row is its place in its column's span, scaled so the
        span maps onto row 0 and every other row falls outside and is left as it was."""
        cam, arena = self._config.camera, self._config.arena
        inv = self._fy / depth
        top = -(arena.wall_height - cam.mount_height) * inv
        bottom = cam.mount_height * inv
        row0 = max(0, int(math.floor(self._cy + float(np.min(top)))))
        row1 = min(self._height, int(math.ceil(self._cy + float(np.max(bottom)))) + 1)
        if row0 >= row1:
            return
        rows = self._row_offset32[row0:row1]
        middle = (0.5 * (top + bottom)).astype(np.float32)
        scale = (1.0 / (bottom - top)).astype(np.float32)
        source_row = rows - middle
        source_row *= scale
        source_col = np.empty_like(source_row)
        source_col[:] = wall
        cv2.remap(self._wall_palette, source_col, source_row, cv2.INTER_NEAREST, dst=image[row0:row1],
                  borderMode=cv2.BORDER_TRANSPARENT)

    def _draw_boards(self, image: np.ndarray, px: float, py: float, dx: np.ndarray, dy: np.ndarray,
                     wall_depth: np.ndarray, covered_tags: frozenset[int]) -> np.ndarray:
        """Draws board faces hit before the wall; returns each column's nearest depth."""
        depth, along = ray_segments(px, py, dx, dy, self._segments)
        nearest = np.argmin(depth, axis=0)
        columns = np.arange(depth.shape[1])
        board_depth = depth[nearest, columns]
        hit = board_depth < wall_depth
        if not hit.any():
            return wall_depth
        cols = np.nonzero(hit)[0]
        seg = nearest[cols]
        t = board_depth[cols]
        s = along[seg, cols]
        cam, tags = self._config.camera, self._config.tags
        height = tags.board_height
        row_top = max(0, int(math.floor(self._cy + np.min((cam.mount_height - height) * self._fy / t))))
        row_end = min(self._height, int(math.ceil(self._cy + np.max(cam.mount_height * self._fy / t))) + 1)
        if row_top >= row_end:
            return np.minimum(wall_depth, board_depth)
        widths = self._segment_width[seg]
        offsets = self._segment_offset[seg].copy()
        if covered_tags:
            for tag_id in covered_tags:
                front = self._front_segment.get(tag_id)
                if front is not None:
                    offsets[seg == front] = self._covered_offset[tag_id]
        # One nearest-neighbour remap from the atlas draws every face: a pixel's texture row
        # is floor((height - z) * ppm) with z = mount_height - row * t / fy, given as whole
        # numbers because remap rounds halves to even (the horizon row would take the texel
        # above). Rows off the board and columns of no face fall outside the atlas and keep
        # what is drawn there.
        texture_col = np.full(self._width, -1.0, dtype=np.float32)
        texture_col[cols] = offsets + np.clip((s * widths).astype(np.int64), 0, widths - 1)
        row_slope = np.zeros(self._width, dtype=np.float32)
        row_slope[cols] = t * (self._texture_ppm / self._fy)
        source_row = self._row_offset32[row_top:row_end] * row_slope
        source_row += np.float32((height - cam.mount_height) * self._texture_ppm)
        np.floor(source_row, out=source_row)
        source_col = np.empty_like(source_row)
        source_col[:] = texture_col
        cv2.remap(self._atlas, source_col, source_row, cv2.INTER_NEAREST, dst=image[row_top:row_end],
                  borderMode=cv2.BORDER_TRANSPARENT)
        return np.minimum(wall_depth, board_depth)

    def _draw_obstacles(self, image: np.ndarray, px: float, py: float, dx: np.ndarray, dy: np.ndarray,
                        depth_limit: np.ndarray) -> np.ndarray:
        """Draws the clutter's sides seen before the walls and boards; returns each column's
        nearest depth. A piece is drawn over a board only where it stands nearer."""
        if not len(self._obstacle_segments):
            return depth_limit
        depth, _ = ray_segments(px, py, dx, dy, self._obstacle_segments)
        nearest = np.argmin(depth, axis=0)
        columns = np.arange(depth.shape[1])
        t = depth[nearest, columns]
        hit = t < depth_limit
        if not hit.any():
            return depth_limit
        cam = self._config.camera
        safe_t = np.where(hit, t, 1.0)
        top = self._cy - (self._obstacle_heights[nearest] - cam.mount_height) * self._fy / safe_t
        bottom = self._cy + cam.mount_height * self._fy / safe_t
        rows = np.arange(self._height, dtype=np.float64)[:, None]
        mask = (rows >= top[None, :]) & (rows < bottom[None, :]) & hit[None, :]
        colours = self._obstacle_colours[nearest]
        np.copyto(image, np.broadcast_to(colours[None, :, :], image.shape), where=mask[:, :, None])
        return np.where(hit, t, depth_limit)

    def _draw_low_obstacle(self, image: np.ndarray, camera: tuple, obstacle, depth_limit: np.ndarray) -> None:
        """A piece lower than the camera (a decoy's flat box), its top in view: the hull of
        its corners, hidden where a wall, board or taller piece stands nearer."""
        px, py, fwd, right = camera
        cam = self._config.camera
        points, depths = [], []
        for cx, cy in obstacle.corners():
            wx, wy = cx - px, cy - py
            depth = wx * fwd[0] + wy * fwd[1]
            depths.append(depth)
            lateral = wx * right[0] + wy * right[1]
            depth = max(depth, _NEAR)
            for z in (0.0, obstacle.height):
                points.append((self._cx + self._fx * lateral / depth,
                               self._cy + self._fy * (cam.mount_height - z) / depth))
        if max(depths) <= _NEAR:
            return
        polygon = np.clip(np.array(points, dtype=np.float64), -4 * self._width, 4 * self._width)
        mask = np.zeros((self._height, self._width), dtype=np.uint8)
        cv2.fillConvexPoly(mask, cv2.convexHull(np.rint(polygon).astype(np.int32)), 1)
        centre_depth = (obstacle.x - px) * fwd[0] + (obstacle.y - py) * fwd[1]
        mask &= (depth_limit > centre_depth).astype(np.uint8)[None, :]
        image[mask.astype(bool)] = np.clip(np.array(obstacle.bgr, dtype=np.float64) * self._shade((0.0, 0.0)),
                                           0, 255).astype(np.uint8)

    def _tube_colour(self, tube: Tube) -> np.ndarray:
        return np.array(self._config.tubes.colours_bgr[tube.name], dtype=np.float64)

    def _draw_upright_tube(self, image: np.ndarray, camera: tuple, dx: np.ndarray, dy: np.ndarray,
                           tube: Tube, depth_limit: np.ndarray) -> None:
        px, py, fwd, right = camera
        radius = self._config.tubes.radius
        rx, ry = tube.x - px, tube.y - py
        depth = rx * fwd[0] + ry * fwd[1]
        if depth <= radius + _NEAR:
            return
        lateral = rx * right[0] + ry * right[1]
        centre = self._cx + self._fx * lateral / depth
        half = self._fx * radius / (depth - radius) + 2.0
        col0, col1 = max(0, int(centre - half)), min(self._width, int(centre + half) + 2)
        if col0 >= col1:
            return
        t = ray_circle(px, py, dx[col0:col1], dy[col0:col1], tube.x, tube.y, radius)
        visible = t < depth_limit[col0:col1]
        if not visible.any():
            return
        t = np.where(visible, t, 1.0)
        nx = (px + t * dx[col0:col1] - tube.x) / radius
        ny = (py + t * dy[col0:col1] - tube.y) / radius
        lighting = self._config.lighting
        shade = lighting.ambient + lighting.diffuse * np.maximum(0.0, nx * self._light[0] + ny * self._light[1])
        colours = np.clip(self._tube_colour(tube)[None, :] * shade[:, None], 0, 255).astype(np.uint8)
        cam = self._config.camera
        top = -(tube.z + self._config.tubes.height - cam.mount_height) * self._fy / t
        bottom = (cam.mount_height - tube.z) * self._fy / t
        row0 = max(0, int(math.floor(self._cy + np.min(top[visible]))))
        row1 = min(self._height, int(math.ceil(self._cy + np.max(bottom[visible]))) + 1)
        if row0 >= row1:
            return
        rows = self._row_offset[row0:row1]
        mask = (rows >= top[None, :]) & (rows < bottom[None, :]) & visible[None, :]
        np.copyto(image[row0:row1, col0:col1], colours[None, :, :], where=mask[:, :, None])

    def _draw_fallen_tube(self, image: np.ndarray, camera: tuple, tube: Tube, depth_limit: np.ndarray) -> None:
        """A tube lying on the floor, drawn as the outline of its bounding box."""
        px, py, fwd, right = camera
        cam, tubes = self._config.camera, self._config.tubes
        radius, half_length = tubes.radius, tubes.height / 2.0
        ax, ay = math.cos(tube.fallen_heading), math.sin(tube.fallen_heading)
        points = []
        depths = []
        for end in (-half_length, half_length):
            for side in (-radius, radius):
                wx = tube.x + ax * end - ay * side - px
                wy = tube.y + ay * end + ax * side - py
                depth = wx * fwd[0] + wy * fwd[1]
                depths.append(depth)
                lateral = wx * right[0] + wy * right[1]
                depth = max(depth, _NEAR)
                for z in (0.0, 2.0 * radius):
                    points.append((self._cx + self._fx * lateral / depth,
                                   self._cy + self._fy * (cam.mount_height - z) / depth))
        if max(depths) <= _NEAR:
            return
        polygon = np.array(points, dtype=np.float64)
        if np.all(polygon[:, 0] < 0) or np.all(polygon[:, 0] >= self._width) or np.all(polygon[:, 1] >= self._height):
            return
        polygon = np.clip(polygon, -4 * self._width, 4 * self._width)
        hull = cv2.convexHull(np.rint(polygon).astype(np.int32))
        mask = np.zeros((self._height, self._width), dtype=np.uint8)
        cv2.fillConvexPoly(mask, hull, 1)
        centre_depth = (tube.x - px) * fwd[0] + (tube.y - py) * fwd[1]
        mask &= (depth_limit > centre_depth).astype(np.uint8)[None, :]
        side_normal = (-ay, ax)
        shade = self._shade(side_normal) if (side_normal[0] * fwd[0] + side_normal[1] * fwd[1]) < 0 \
            else self._shade((ay, -ax))
        colour = np.clip(self._tube_colour(tube) * shade, 0, 255).astype(np.uint8)
        image[mask.astype(bool)] = colour

    def _finish(self, image: np.ndarray, lighting: Lighting, column_gain: np.ndarray | None = None) -> np.ndarray:
        # A light without tint scales every channel alike, so its gain rides in the blur's
        # kernel instead of costing a lookup-table pass over the frame.
        gain_in_blur = self._blur > 0.0 and lighting.tint == (1.0, 1.0, 1.0)
        if self._blur > 0.0:
            gain = lighting.gain if gain_in_blur else 1.0
            image = cv2.sepFilter2D(image, -1, self._blur_kernel * gain, self._blur_kernel)
        if not gain_in_blur and lighting != Lighting():
            if lighting != self._lut_key:
                levels = np.arange(256, dtype=np.float64)
                for channel in range(3):
                    self._lut[0, :, channel] = np.clip(levels * lighting.gain * lighting.tint[channel], 0, 255)
                self._lut_key = lighting
            image = cv2.LUT(image, self._lut)
        if column_gain is not None:
            image = np.clip(image * column_gain[None, :, None].astype(np.float32), 0, 255).astype(np.uint8)
        if self._noise:
            brighten, darken = self._noise[int(self._rng.integers(len(self._noise)))]
            cv2.add(image, brighten, dst=image)
            cv2.subtract(image, darken, dst=image)
        return image

    def encode_jpeg(self, image: np.ndarray) -> bytes:
        """Compresses a frame as the camera driver does."""
        ok, buffer = cv2.imencode(".jpg", image, self._jpeg_params)
        if not ok:
            raise RuntimeError("JPEG encoding of a camera frame failed")
        return buffer.tobytes()
