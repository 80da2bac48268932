"""Rendering for the env: the chase camera and the course drawn on the ground (the env itself
calls no PyBullet).

* :func:`chase_camera`: eye, target and up vector behind and above the rover, looking along its
  heading projected on the slope, the world's vertical up (so the slope tilts the picture);
* :func:`render_rgb`: an (H, W, 3) uint8 frame from PyBullet's TinyRenderer (works headless),
  lit from a fixed direction in the world (a steeper slope is shaded differently);
* :func:`point_gui_camera`: the same view in the PyBullet GUI;
* :class:`CourseMarkings`: what the task is, drawn on the slope: a 0.5 m grid in the slope
  frame (its lines run along the contour and straight uphill), the corridor's edges, the goal
  line and the goal disc (the tolerance); :meth:`CourseMarkings.show_ruts` the ruts of a
  deformable terrain;
* :class:`GoalMarker`: the goal disc alone.

Every body here is visual only (no collision shape, no mass) and is created only when
rendering, after the rover: the physics world, and so every seeded trajectory, is the same in
every render mode.
"""

from __future__ import annotations

import functools
import math
import os
import struct
import tempfile
import zlib

import numpy as np
import pybullet as p

__all__ = ["chase_camera", "render_rgb", "point_gui_camera", "CourseMarkings", "GoalMarker",
           "load_texture", "png_bytes", "GOAL_MARKER_RGBA",
           "CAMERA_BACK_M", "CAMERA_UP_M", "CAMERA_AHEAD_M", "CAMERA_FOV_DEG",
           "LIGHT_DIRECTION", "GRID_SPACING_M", "CORRIDOR_RGBA", "GOAL_LINE_RGBA", "RUT_RGBA",
           "RUT_SHOWN_M"]

#: Chase camera: distance behind the rover along its heading, height along the surface normal
#: and look-ahead of the target point [m]; vertical field of view [deg].
CAMERA_BACK_M = 2.0
CAMERA_UP_M = 1.2
CAMERA_AHEAD_M = 0.6
CAMERA_FOV_DEG = 60.0
#: Direction towards the light (world frame; TinyRenderer's diffuse light): from above, behind
#: the start and uphill, so that planes of different inclination differ in brightness.
LIGHT_DIRECTION = (-0.3, 0.5, 1.0)
GOAL_MARKER_RGBA = (0.1, 0.8, 0.2, 1.0)
#: Grid on the slope: line spacing [m] in the slope frame, the ground's and the lines' colours.
GRID_SPACING_M = 0.5
GROUND_RGB = (196, 172, 124)
GRID_LINE_RGB = (150, 128, 88)
#: Texels per metre of the grid texture and its lines' width in texels.
_GRID_TEXELS_PER_M = 64
_GRID_LINE_TEXELS = 2
#: Extent of the gridded patch around the course [m] (beyond it: the plain ground).
GRID_MARGIN_M = 4.0
#: Corridor edges and goal line: colours, widths [m].
CORRIDOR_RGBA = (0.95, 0.45, 0.05, 1.0)
GOAL_LINE_RGBA = (1.0, 1.0, 1.0, 1.0)
LINE_WIDTH_M = 0.05
GOAL_LINE_WIDTH_M = 0.08
#: Ruts: plastic sinkage [m] from which a cell is drawn, the depth of the darker shade, the two
#: colours, and the drawing's cell (the grid's 1 cm cells pooled 2 x 2).
RUT_SHOWN_M = 0.002
RUT_DEEP_M = 0.010
RUT_RGBA = ((0.50, 0.38, 0.24, 1.0), (0.36, 0.26, 0.15, 1.0))
RUT_POOL = 2
#: Heights above the slope [m] of the grid, the ruts and the lines (drawn in that order).
_GRID_LIFT_M, _RUT_LIFT_M, _LINE_LIFT_M = 0.001, 0.002, 0.003


def chase_camera(position_m, heading, surface_normal):
    """(eye, target, up) lists in the world frame for a rover at ``position_m`` heading along
    ``heading`` (any vector; projected on the surface) on a surface of normal
    ``surface_normal``: the eye behind the rover and above the surface (along its normal), the
    up vector the world's vertical, so that the horizon and the ground show the slope."""
    normal = np.asarray(surface_normal, dtype=float)
    h = np.asarray(heading, dtype=float)
    h = h - h.dot(normal) * normal
    h /= max(float(np.linalg.norm(h)), 1e-9)
    base = np.asarray(position_m, dtype=float)
    eye = base - CAMERA_BACK_M * h + CAMERA_UP_M * normal
    target = base + CAMERA_AHEAD_M * h
    return eye.tolist(), target.tolist(), [0.0, 0.0, 1.0]


def render_rgb(client_id: int, eye, target, up, width: int, height: int) -> np.ndarray:
    """An (height, width, 3) uint8 frame of the view (TinyRenderer)."""
    view = p.computeViewMatrix(list(eye), list(target), list(up), physicsClientId=client_id)
    proj = p.computeProjectionMatrixFOV(CAMERA_FOV_DEG, width / height, 0.05, 50.0,
                                        physicsClientId=client_id)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        lightDirection=list(LIGHT_DIRECTION),
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client_id)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()


def point_gui_camera(client_id: int, eye, target) -> None:
    """Move the PyBullet GUI's camera to look from ``eye`` at ``target``."""
    back = np.asarray(eye) - np.asarray(target)
    dist = float(np.linalg.norm(back))
    yaw_deg = math.degrees(math.atan2(-back[1], -back[0])) - 90.0
    pitch_deg = -math.degrees(math.asin(back[2] / dist))
    p.resetDebugVisualizerCamera(dist, yaw_deg, pitch_deg, list(target),
                                 physicsClientId=client_id)


class GoalMarker:
    """A visual-only disc of radius ``radius_m`` (the goal tolerance) lying on the slope."""

    def __init__(self, client_id: int, radius_m: float) -> None:
        self.client_id = client_id
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=radius_m, length=0.01,
                                  rgbaColor=list(GOAL_MARKER_RGBA), physicsClientId=client_id)
        self.body_id = p.createMultiBody(baseMass=0.0, baseVisualShapeIndex=vis,
                                         baseCollisionShapeIndex=-1, physicsClientId=client_id)

    def place(self, goal_x_m: float, goal_y_m: float, terrain) -> None:
        """At slope-frame (goal_x_m, goal_y_m) of a slope terrain (``uphill``, ``slope_rad``)."""
        pos = np.array([goal_x_m, 0.0, 0.0]) + goal_y_m * terrain.uphill
        orn = p.getQuaternionFromEuler([terrain.slope_rad, 0.0, 0.0])
        p.resetBasePositionAndOrientation(self.body_id, pos.tolist(), orn,
                                          physicsClientId=self.client_id)


class CourseMarkings:
    """The task drawn on a slope terrain (``uphill``, ``surface_normal``, ``slope_rad``), all of
    it visual only: a patch of ground ``GRID_MARGIN_M`` around the course with a grid of
    ``GRID_SPACING_M`` in the slope frame (a texture), the corridor's two edges from behind the
    start to the goal line (orange), the goal line across the corridor (white) and the goal disc
    of the goal tolerance (green). :meth:`show_ruts` adds the ruts of a deformable terrain.

    Created after every rebuild of the world (``resetSimulation`` removes the bodies and the
    texture), once the rover exists, so the rover's and the ground's body ids do not change."""

    def __init__(self, client_id: int, terrain, terrain_body_id: int, *, start_x_m: float,
                 goal_x_m: float,
                 goal_y_m: float, goal_tolerance_m: float, corridor_half_width_m: float) -> None:
        self.client_id = client_id
        self._uphill = np.asarray(terrain.uphill, dtype=float)
        self._normal = np.asarray(terrain.surface_normal, dtype=float)
        self._tan = math.tan(terrain.slope_rad)
        self._orientation = p.getQuaternionFromEuler([terrain.slope_rad, 0.0, 0.0])
        self.body_ids: list[int] = []
        self._rut_ids: list[int] = []
        self._rut_levels: np.ndarray | None = None

        lo, hi = goal_y_m - corridor_half_width_m, goal_y_m + corridor_half_width_m
        patch = self._grid_patch(min(start_x_m, 0.0) - GRID_MARGIN_M, goal_x_m + GRID_MARGIN_M,
                                 lo - GRID_MARGIN_M, hi + GRID_MARGIN_M)
        self._surround(patch, terrain.half_extent_m)
        # the ground body stays (its collision shape) but is no longer drawn: the patch and
        # its surround cover it, and TinyRenderer would rasterize it beneath them
        p.changeVisualShape(terrain_body_id, -1, rgbaColor=[1, 1, 1, 0],
                            physicsClientId=client_id)
        x_back = min(start_x_m, 0.0) - 1.0
        for y_m in (lo, hi):
            self._line((x_back, y_m), (goal_x_m, y_m), CORRIDOR_RGBA, LINE_WIDTH_M)
        self._line((goal_x_m, lo), (goal_x_m, hi), GOAL_LINE_RGBA, GOAL_LINE_WIDTH_M)
        self.goal = GoalMarker(client_id, goal_tolerance_m)
        self.goal.place(goal_x_m, goal_y_m, terrain)
        self.body_ids.append(self.goal.body_id)

    def _world(self, x_m, y_m, lift_m: float) -> np.ndarray:
        """World points of slope-frame (x, y) (y along the surface), ``lift_m`` above it."""
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        return (x[..., None] * np.array([1.0, 0.0, 0.0]) + y[..., None] * self._uphill
                + lift_m * self._normal)

    def _body(self, visual: int, position=(0.0, 0.0, 0.0), orientation=(0, 0, 0, 1)) -> int:
        body = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1,
                                 baseVisualShapeIndex=visual, basePosition=list(position),
                                 baseOrientation=list(orientation),
                                 physicsClientId=self.client_id)
        self.body_ids.append(body)
        return body

    def _grid_patch(self, x0: float, x1: float, y0: float, y1: float
                    ) -> tuple[float, float, float, float]:
        """A textured mesh over slope-frame [x0, x1] x [y0, y1] snapped outwards to the grid
        (returned), in cells of one grid spacing: the texture repeats once per cell."""
        s = GRID_SPACING_M
        i0, i1 = math.floor(x0 / s), math.ceil(x1 / s)
        j0, j1 = math.floor(y0 / s), math.ceil(y1 / s)
        # mesh nodes every 2 m (the texture wraps every cell; its coordinates start at 0)
        step = 4
        xs = np.arange(i0, i1 + step, step)
        ys = np.arange(j0, j1 + step, step)
        gx, gy = np.meshgrid(xs, ys)  # (ny, nx) grid-cell indices
        vertices = self._world(gx * s, gy * s, _GRID_LIFT_M).reshape(-1, 3)
        uvs = np.stack([gx - i0, gy - j0], axis=-1).reshape(-1, 2).astype(float)
        nx = xs.size
        quads = np.array([[j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i]
                          for j in range(ys.size - 1) for i in range(nx - 1)])
        visual = p.createVisualShape(
            p.GEOM_MESH, vertices=vertices.tolist(),
            indices=quads[:, [0, 1, 2, 0, 2, 3]].ravel().tolist(), uvs=uvs.tolist(),
            normals=np.tile(self._normal, (len(vertices), 1)).tolist(),
            physicsClientId=self.client_id)
        body = self._body(visual)
        texture = load_texture(self.client_id, _grid_texture_png())
        p.changeVisualShape(body, -1, textureUniqueId=texture, rgbaColor=[1, 1, 1, 1],
                            physicsClientId=self.client_id)
        return xs[0] * s, xs[-1] * s, ys[0] * s, ys[-1] * s

    def _surround(self, patch: tuple[float, float, float, float], half_extent_m: float) -> None:
        """Plain ground from the patch's edges to the ground body's (+-``half_extent_m`` in the
        slope frame): four rectangles of one mesh."""
        x0, x1, y0, y1 = patch
        h = max(half_extent_m, x1, y1, -x0, -y0)
        rects = [(-h, h, -h, y0), (-h, h, y1, h), (-h, x0, y0, y1), (x1, h, y0, y1)]
        corners = [((xa, ya), (xb, ya), (xb, yb), (xa, yb)) for xa, xb, ya, yb in rects]
        xy = np.array(corners, dtype=float).reshape(-1, 2)
        vertices = self._world(xy[:, 0], xy[:, 1], _GRID_LIFT_M)
        indices = (4 * np.arange(len(rects))[:, None] + np.array([0, 1, 2, 0, 2, 3])).ravel()
        visual = p.createVisualShape(
            p.GEOM_MESH, vertices=vertices.tolist(), indices=indices.tolist(),
            normals=np.tile(self._normal, (len(vertices), 1)).tolist(),
            rgbaColor=[c / 255 for c in GROUND_RGB] + [1.0], physicsClientId=self.client_id)
        self._body(visual)

    def _line(self, start_xy, end_xy, rgba, width_m: float) -> None:
        """A thin visual box on the slope from slope-frame ``start_xy`` to ``end_xy`` (a line
        along x or along y), ``width_m`` wide."""
        (xa, ya), (xb, yb) = start_xy, end_xy
        half = [abs(xb - xa) / 2 + width_m / 2, abs(yb - ya) / 2 + width_m / 2,
                _LINE_LIFT_M / 2]
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba),
                                     physicsClientId=self.client_id)
        centre = self._world((xa + xb) / 2, (ya + yb) / 2, _LINE_LIFT_M / 2)
        self._body(visual, centre.tolist(), self._orientation)

    def show_ruts(self, plastic_m: np.ndarray, extent_m: tuple[float, float, float, float]
                  ) -> None:
        """Draw the ruts of a rut map (``RoverSlopeTraverseEnv.rut_map``: plastic sinkage, rows
        along world y, columns along x, ``extent_m`` its outer edges in the world's horizontal
        plane): the cells (pooled ``RUT_POOL`` x ``RUT_POOL``) from ``RUT_SHOWN_M`` deep, darker
        from ``RUT_DEEP_M``, on the slope. Replaces the previous drawing when the map changed."""
        k = RUT_POOL
        ny, nx = plastic_m.shape
        padded = np.zeros((-(-ny // k) * k, -(-nx // k) * k))
        padded[:ny, :nx] = plastic_m
        pooled = padded.reshape(padded.shape[0] // k, k, padded.shape[1] // k, k).max(axis=(1, 3))
        levels = (pooled >= RUT_SHOWN_M).astype(np.int8) + (pooled >= RUT_DEEP_M)
        if self._rut_levels is not None and np.array_equal(levels, self._rut_levels):
            return
        self._rut_levels = levels
        for body in self._rut_ids:
            p.removeBody(body, physicsClientId=self.client_id)
            self.body_ids.remove(body)
        self._rut_ids = []
        x_min, x_max, y_min, y_max = extent_m
        dx, dy = (x_max - x_min) / nx * k, (y_max - y_min) / ny * k
        for level, rgba in enumerate(RUT_RGBA, start=1):
            rows, starts, ends = _runs(levels == level)
            for chunk in range(0, rows.size, _MAX_QUADS_PER_MESH):
                part = slice(chunk, chunk + _MAX_QUADS_PER_MESH)
                self._rut_ids.append(self._rut_mesh(
                    x_min + starts[part] * dx, x_min + ends[part] * dx,
                    y_min + rows[part] * dy, y_min + (rows[part] + 1) * dy, rgba))

    def _rut_mesh(self, xa, xb, ya, yb, rgba) -> int:
        """One mesh of quads [xa, xb] x [ya, yb] (world horizontal) on the slope."""
        corners_x = np.stack([xa, xb, xb, xa], axis=-1)
        corners_y = np.stack([ya, ya, yb, yb], axis=-1)
        vertices = (np.stack([corners_x, corners_y, corners_y * self._tan], axis=-1)
                    + _RUT_LIFT_M * self._normal).reshape(-1, 3)
        base = 4 * np.arange(xa.size)[:, None]
        indices = (base + np.array([0, 1, 2, 0, 2, 3])).ravel()
        visual = p.createVisualShape(
            p.GEOM_MESH, vertices=vertices.tolist(), indices=indices.tolist(),
            normals=np.tile(self._normal, (len(vertices), 1)).tolist(), rgbaColor=list(rgba),
            physicsClientId=self.client_id)
        return self._body(visual)


#: Quads per rut mesh (PyBullet bounds the vertices of a mesh given as data).
_MAX_QUADS_PER_MESH = 2000


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The runs of True along each row of a 2-D mask: (row, first column, column after)."""
    padded = np.zeros((mask.shape[0], mask.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    step = np.diff(padded, axis=1)
    rows, starts = np.nonzero(step == 1)
    _, ends = np.nonzero(step == -1)
    return rows, starts, ends


def png_bytes(rgb: np.ndarray) -> bytes:
    """An (H, W, 3) uint8 image as PNG bytes (8-bit RGB, no filtering)."""
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + row.tobytes() for row in np.ascontiguousarray(rgb, np.uint8))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


@functools.lru_cache(maxsize=1)
def _grid_texture_png() -> bytes:
    """One grid cell of ground: half a line along each edge, so that repeated cells join into
    lines ``_GRID_LINE_TEXELS`` wide."""
    n = round(GRID_SPACING_M * _GRID_TEXELS_PER_M)
    half = _GRID_LINE_TEXELS // 2
    cell = np.empty((n, n, 3), dtype=np.uint8)
    cell[:] = GROUND_RGB
    for edge in (slice(0, half), slice(n - half, n)):
        cell[edge, :] = GRID_LINE_RGB
        cell[:, edge] = GRID_LINE_RGB
    return png_bytes(cell)


def load_texture(client_id: int, png: bytes) -> int:
    """PyBullet's ``loadTexture`` reads a file: the image through a temporary one."""
    fd, path = tempfile.mkstemp(prefix="rover_env_", suffix=".png")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(png)
        return p.loadTexture(path, physicsClientId=client_id)
    finally:
        os.unlink(path)
