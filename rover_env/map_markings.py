"""The traverse drawn on a height map, for rendering: a mesh of the map's collision grid (the
physics heightfield itself is not drawn) with a texture (its relief hill-shaded, drift soil
lighter, a 0.5 m grid in world x and y, the start and goal discs) and a green pole on the goal;
:class:`Trail` leaves dots where the rover drove (on any terrain).

Everything here is visual only (a texture, meshes and bodies without collision shape or mass)
and created only when rendering, after the rover: the physics, and so every seeded
trajectory, is the same in every render mode.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from .camera import (
    GOAL_MARKER_RGBA,
    GRID_LINE_RGB,
    GRID_SPACING_M,
    GROUND_RGB,
    LIGHT_DIRECTION,
    load_texture,
    png_bytes,
)

__all__ = ["MapMarkings", "Trail", "map_texture", "map_mesh_bodies", "TEXELS_PER_M",
           "MAX_TEXELS", "DRIFT_RGB", "GOAL_RGB", "START_RGB", "START_DISC_RADIUS_M",
           "TILE_NODES", "TRAIL_RGBA", "TRAIL_SPACING_M", "MAX_TRAIL_DOTS"]

#: Texels per metre of the map texture, and the most texels along its longer side (a large
#: map gets a coarser texture).
TEXELS_PER_M = 32
MAX_TEXELS = 2048
#: Colours: soils after the first (drifts), the goal and the start discs.
DRIFT_RGB = (228, 214, 178)
GOAL_RGB = (40, 200, 60)
START_RGB = (245, 245, 245)
#: How strongly the relief is shaded: brightness = 1 + HILLSHADE_GAIN x (n . l - flat . l).
HILLSHADE_GAIN = 1.6
#: The goal pole: height and radius [m] (coloured as the slope task's goal disc).
GOAL_POLE_HEIGHT_M = 0.6
GOAL_POLE_RADIUS_M = 0.02
#: Radius of the start disc [m].
START_DISC_RADIUS_M = 0.25
#: Nodes along each side of one tile of the map's mesh (PyBullet bounds the vertices of a mesh
#: given as data, so the map is drawn in tiles of at most TILE_NODES ** 2 vertices).
TILE_NODES = 64
#: The trail of the driven path: a dot every TRAIL_SPACING_M of travel, at most MAX_TRAIL_DOTS.
TRAIL_RGBA = (0.95, 0.45, 0.05, 1.0)
TRAIL_RADIUS_M = 0.025
TRAIL_SPACING_M = 0.15
MAX_TRAIL_DOTS = 1000


def map_texture(terrain, soil_map=None, discs=()) -> np.ndarray:
    """The (H, W, 3) uint8 texture of a height map ``terrain`` (``extent_m``, ``height_and_normal``):
    row 0 at the map's lowest y, column 0 at its lowest x. Ground colour per soil of
    ``soil_map`` (index 0 :data:`~rover_env.camera.GROUND_RGB`, others :data:`DRIFT_RGB`),
    hill-shaded by the normal against :data:`~rover_env.camera.LIGHT_DIRECTION` relative to the
    map's mean plane, grid lines every :data:`~rover_env.camera.GRID_SPACING_M` in world x and y,
    and ``discs``: ``(x_m, y_m, radius_m, rgb)`` in world coordinates, painted last."""
    x_min, x_max, y_min, y_max = terrain.extent_m
    size_x, size_y = x_max - x_min, y_max - y_min
    per_m = min(TEXELS_PER_M, MAX_TEXELS / max(size_x, size_y))
    nx, ny = max(2, round(size_x * per_m)), max(2, round(size_y * per_m))
    xs = x_min + (np.arange(nx) + 0.5) * size_x / nx
    ys = y_min + (np.arange(ny) + 0.5) * size_y / ny
    gx, gy = np.meshgrid(xs, ys)
    _, normals = terrain.height_and_normal(gx.ravel(), gy.ravel())
    light = np.asarray(LIGHT_DIRECTION, dtype=float)
    light /= np.linalg.norm(light)
    lit = normals.reshape(ny, nx, 3) @ light
    flat = np.asarray(terrain.surface_normal, dtype=float) @ light
    shade = np.clip(1.0 + HILLSHADE_GAIN * (lit - flat), 0.45, 1.25)[..., None]
    colour = np.empty((ny, nx, 3))
    colour[:] = GROUND_RGB
    if soil_map is not None:
        drift = soil_map.index_at(gx.ravel(), gy.ravel()).reshape(ny, nx) > 0
        colour[drift] = DRIFT_RGB
    image = colour * shade
    line_half_m = 0.6 / per_m
    on_x = np.abs((xs + 0.5 * GRID_SPACING_M) % GRID_SPACING_M - 0.5 * GRID_SPACING_M) < line_half_m
    on_y = np.abs((ys + 0.5 * GRID_SPACING_M) % GRID_SPACING_M - 0.5 * GRID_SPACING_M) < line_half_m
    image[:, on_x] = np.asarray(GRID_LINE_RGB) * shade[:, on_x]
    image[on_y, :] = np.asarray(GRID_LINE_RGB) * shade[on_y, :]
    for x_m, y_m, radius_m, rgb in discs:
        image[(gx - x_m) ** 2 + (gy - y_m) ** 2 <= radius_m ** 2] = rgb
    return np.clip(image, 0, 255).astype(np.uint8)


def map_mesh_bodies(client_id: int, terrain, texture_id: int) -> list[int]:
    """Visual-only bodies drawing ``terrain`` (a height map: ``collision_grid``, ``extent_m``,
    ``normal``) as a textured mesh of its collision grid, in tiles of at most
    :data:`TILE_NODES` nodes a side (neighbouring tiles share their edge nodes); the texture
    coordinates span the map, u along x and v along y."""
    heights, cx, cy = terrain.collision_grid()
    nyc, nxc = heights.shape
    x_min, x_max, y_min, y_max = terrain.extent_m
    bodies = []
    step = TILE_NODES - 1
    for j0 in range(0, nyc - 1, step):
        for i0 in range(0, nxc - 1, step):
            i1, j1 = min(i0 + step, nxc - 1), min(j0 + step, nyc - 1)
            gi, gj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1))
            x, y = x_min + gi * cx, y_min + gj * cy
            vertices = np.stack([x, y, heights[gj, gi]], axis=-1).reshape(-1, 3)
            normals = np.asarray(terrain.normal(x.ravel(), y.ravel())).reshape(-1, 3)
            uvs = np.stack([(x - x_min) / (x_max - x_min), (y - y_min) / (y_max - y_min)],
                           axis=-1).reshape(-1, 2)
            n = i1 - i0 + 1
            rows, cols = np.meshgrid(np.arange(j1 - j0), np.arange(i1 - i0), indexing="ij")
            a = (rows * n + cols).ravel()
            quads = np.stack([a, a + 1, a + n + 1, a + n], axis=-1)
            visual = p.createVisualShape(
                p.GEOM_MESH, vertices=vertices.tolist(),
                indices=quads[:, [0, 1, 2, 0, 2, 3]].ravel().tolist(), uvs=uvs.tolist(),
                normals=normals.tolist(), physicsClientId=client_id)
            body = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1,
                                     baseVisualShapeIndex=visual, physicsClientId=client_id)
            p.changeVisualShape(body, -1, textureUniqueId=texture_id, rgbaColor=[1, 1, 1, 1],
                                physicsClientId=client_id)
            bodies.append(body)
    return bodies


class MapMarkings:
    """The traverse on a height map (module docstring): created after every rebuild of the world,
    once the rover exists. ``start_xy_m`` and ``goal_xy_m`` are world (x, y)."""

    def __init__(self, client_id: int, terrain, *, start_xy_m, goal_xy_m,
                 goal_tolerance_m: float, soil_map=None) -> None:
        self.client_id = client_id
        self.terrain = terrain
        texture = map_texture(terrain, soil_map, discs=(
            (*start_xy_m, START_DISC_RADIUS_M, START_RGB),
            (*goal_xy_m, goal_tolerance_m, GOAL_RGB)))
        # the texture's first row at v = 0 (the map's lowest y): TinyRenderer reads images
        # from their last row up (checked by a top-down render in the tests)
        self.texture_id = load_texture(client_id, png_bytes(texture[::-1]))
        self.mesh_ids = map_mesh_bodies(client_id, terrain, self.texture_id)
        gx, gy = goal_xy_m
        ground_m = float(terrain.height_m(np.array([gx]), np.array([gy]))[0])
        pole = p.createVisualShape(p.GEOM_CYLINDER, radius=GOAL_POLE_RADIUS_M,
                                   length=GOAL_POLE_HEIGHT_M, rgbaColor=list(GOAL_MARKER_RGBA),
                                   physicsClientId=client_id)
        self.goal_pole_id = p.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=pole,
            basePosition=[gx, gy, ground_m + 0.5 * GOAL_POLE_HEIGHT_M],
            physicsClientId=client_id)


class Trail:
    """The path driven: a visual-only dot on the ground (``terrain.height_m``) every
    :data:`TRAIL_SPACING_M` of travel between the positions :meth:`record` is given, at most
    :data:`MAX_TRAIL_DOTS`."""

    def __init__(self, client_id: int, terrain) -> None:
        self.client_id = client_id
        self.terrain = terrain
        self._dot_visual = p.createVisualShape(p.GEOM_SPHERE, radius=TRAIL_RADIUS_M,
                                               rgbaColor=list(TRAIL_RGBA),
                                               physicsClientId=client_id)
        self.dot_ids: list[int] = []
        self._last_dot_xy: tuple[float, float] | None = None

    def record(self, position_m) -> None:
        """Extend the trail to the rover's world ``position_m`` (a dot on the ground once it has
        moved :data:`TRAIL_SPACING_M` from the last one)."""
        x, y = float(position_m[0]), float(position_m[1])
        last = self._last_dot_xy
        if last is not None and math.hypot(x - last[0], y - last[1]) < TRAIL_SPACING_M:
            return
        if len(self.dot_ids) >= MAX_TRAIL_DOTS:
            return
        z = float(np.asarray(self.terrain.height_m(np.array([x]), np.array([y]))).reshape(-1)[0])
        self.dot_ids.append(p.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=self._dot_visual,
            basePosition=[x, y, z + 0.5 * TRAIL_RADIUS_M], physicsClientId=self.client_id))
        self._last_dot_xy = (x, y)
