"""Terrain geometry: ground height and unit normal at world (x, y), and the matching PyBullet
body.

The wheel-soil model needs the local surface height (for sinkage) and normal (for the contact
frame) under each wheel; ``height_m`` and ``normal`` give them, vectorized over any array
shape. The PyBullet body made by ``add_to_pybullet`` is only for rigid contacts of the chassis
and rockers (belly strikes, tip-over) and for rendering: the wheels have no collision shapes.

All terrains use the world frame: x, y horizontal, z up, heights in metres.
"""

from __future__ import annotations

import abc
import logging
import math

import numpy as np
import pybullet as p

from .validation import finite, invalid, positive

logger = logging.getLogger(__name__)

#: Sandy colour of the terrain body (RGBA, lunar-regolith-simulant beige).
SAND_RGBA: tuple[float, float, float, float] = (0.76, 0.66, 0.47, 1.0)
#: Friction coefficient of the terrain body. Bullet multiplies the two bodies' coefficients,
#: so with 1.0 a rigid (belly/tip-over) contact has the rover link's own coefficient
#: (PyBullet's default 0.5, roughly metal on dry sand).
TERRAIN_LATERAL_FRICTION = 1.0
#: Default half size of the flat and slope terrain boxes in x and y. A 15 s run at 0.1 m/s
#: covers 1.5 m; 50 m leaves room for long episodes.
DEFAULT_HALF_EXTENT_M = 50.0
#: Thickness of the flat and slope terrain boxes (thick so nothing tunnels through them).
BOX_THICKNESS_M = 1.0
#: Slopes must lie in [0, MAX_SLOPE_RAD).
MAX_SLOPE_RAD = math.radians(60.0)


def _xy(x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
    """Broadcast x and y to float arrays of one shape."""
    return np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))


def _normal_from_gradient(dz_dx: np.ndarray, dz_dy: np.ndarray) -> np.ndarray:
    """Unit upward normal (..., 3) of the surface z = h(x, y) from its gradient."""
    n = np.stack([-dz_dx, -dz_dy, np.ones_like(dz_dx)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


class Terrain(abc.ABC):
    """Ground surface z = height_m(x, y) with upward unit normal ``normal(x, y)``."""

    @abc.abstractmethod
    def height_m(self, x_m, y_m) -> np.ndarray:
        """Ground height at world (x, y); broadcasts over arrays, returns their shape."""

    @abc.abstractmethod
    def normal(self, x_m, y_m) -> np.ndarray:
        """Upward unit surface normal at world (x, y), shape broadcast(x, y).shape + (3,),
        z component > 0."""

    @abc.abstractmethod
    def add_to_pybullet(self, client_id: int) -> int:
        """Create the static collision + visual body of this surface; return its body id."""

    def height_and_normal(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """``(height_m(x, y), normal(x, y))`` in one call (the simulation's per-step query;
        subclasses may override it with a faster path)."""
        return self.height_m(x_m, y_m), self.normal(x_m, y_m)

    def write_height_and_normal(self, x_m: np.ndarray, y_m: np.ndarray, height_out: np.ndarray,
                                normal_out: np.ndarray) -> None:
        """:meth:`height_and_normal` at the points of the 1-D arrays ``x_m``, ``y_m``, written
        into ``height_out`` (N,) and ``normal_out`` (N, 3): the simulation's per-physics-step
        query, which keeps its arrays (subclasses may skip the temporaries)."""
        height_out[:], normal_out[:] = self.height_and_normal(x_m, y_m)

    @property
    def slope_rad(self) -> float:
        """Nominal inclination of the terrain (0 for flat)."""
        return 0.0

    @property
    def uphill(self) -> np.ndarray:
        """Unit vector of the slope frame's y (uphill along the mean surface, its contours
        along +x); here the world's y, for a terrain without a mean slope."""
        return np.array([0.0, 1.0, 0.0])

    @property
    def surface_normal(self) -> np.ndarray:
        """Unit normal of the mean surface, the slope frame's z; here the world's z."""
        return np.array([0.0, 0.0, 1.0])

    @staticmethod
    def _finish_body(body_id: int, client_id: int, drawn: bool = True) -> int:
        """Give a new terrain body its friction and, if it is ``drawn``, its sandy colour."""
        p.changeDynamics(
            body_id, -1, lateralFriction=TERRAIN_LATERAL_FRICTION, physicsClientId=client_id
        )
        if drawn:
            p.changeVisualShape(body_id, -1, rgbaColor=list(SAND_RGBA),
                                physicsClientId=client_id)
        return body_id


class SlopeTerrain(Terrain):
    """A uniform slope z = y tan(slope) through the origin.

    Its contour lines run along +x and it descends towards -y, so a rover heading +x has
    downhill on its right: the paper's slope-traverse set-up. The normal is
    (0, -sin(slope), cos(slope)).

    Args:
        slope_rad: inclination in [0, 60 deg).
        half_extent_m: half size of the PyBullet box along its own x and y (> 0).
    """

    def __init__(self, slope_rad: float, half_extent_m: float = DEFAULT_HALF_EXTENT_M) -> None:
        slope_rad = finite("slope_rad", slope_rad)
        if not (0.0 <= slope_rad < MAX_SLOPE_RAD):
            raise invalid("slope_rad", slope_rad,
                          f"must be in [0, {MAX_SLOPE_RAD:.6f}) rad ([0, "
                          f"{math.degrees(MAX_SLOPE_RAD):g}) deg); it is "
                          f"{math.degrees(slope_rad):.3f} deg")
        positive("half_extent_m", half_extent_m)
        self._slope_rad = slope_rad
        self.half_extent_m = float(half_extent_m)
        self._tan = math.tan(slope_rad)
        self._n = np.array([0.0, -math.sin(slope_rad), math.cos(slope_rad)])
        self._n_rows = np.tile(self._n, (4, 1))  # read-only normals for 4 wheels
        self._n_rows.flags.writeable = False

    @property
    def slope_rad(self) -> float:
        """Inclination of the slope."""
        return self._slope_rad

    @property
    def uphill(self) -> np.ndarray:
        """Unit vector up the slope along the surface, (0, cos a, sin a): the slope frame's y."""
        return np.array([0.0, math.cos(self._slope_rad), math.sin(self._slope_rad)])

    @property
    def surface_normal(self) -> np.ndarray:
        """The slope's unit normal (0, -sin a, cos a): the slope frame's z."""
        return self._n.copy()

    def height_m(self, x_m, y_m) -> np.ndarray:
        _, y = _xy(x_m, y_m)
        return y * self._tan

    def normal(self, x_m, y_m) -> np.ndarray:
        x, _ = _xy(x_m, y_m)
        return np.broadcast_to(self._n, x.shape + (3,)).copy()

    def height_and_normal(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Fast path for the simulation's per-step query: the normal is constant."""
        y = np.asarray(y_m, dtype=float)
        if y.shape != self._n_rows.shape[:1]:
            self._n_rows = np.tile(self._n, (y.size, 1)).reshape(y.shape + (3,))
            self._n_rows.flags.writeable = False
        return y * self._tan, self._n_rows

    def _box_half_extents(self) -> list[float]:
        return [self.half_extent_m, self.half_extent_m, BOX_THICKNESS_M / 2]

    def _box_pose(self) -> tuple[list[float], tuple[float, float, float, float]]:
        """Centre and orientation of the box: rotating +slope about x maps the box's +z
        (top-face normal) onto the slope normal; the top face passes through the origin."""
        centre = (-self._n * BOX_THICKNESS_M / 2).tolist()
        return centre, p.getQuaternionFromEuler([self._slope_rad, 0.0, 0.0])

    def add_to_pybullet(self, client_id: int) -> int:
        """A thick box rotated about x by the slope angle, its top face through the origin."""
        half = self._box_half_extents()
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
        vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=list(SAND_RGBA), physicsClientId=client_id
        )
        centre, orn = self._box_pose()
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=centre,
            baseOrientation=orn,
            physicsClientId=client_id,
        )
        return self._finish_body(body, client_id)


class FlatTerrain(SlopeTerrain):
    """Horizontal ground at z = 0.

    Args:
        half_extent_m: half size of the PyBullet box in x and y (> 0).
    """

    def __init__(self, half_extent_m: float = DEFAULT_HALF_EXTENT_M) -> None:
        super().__init__(0.0, half_extent_m=half_extent_m)


class HeightfieldTerrain(Terrain):
    """A gridded height map with bilinear interpolation.

    ``heights_m[j, i]`` is the height at x = (i - (nx - 1) / 2) * cell_size_m,
    y = (j - (ny - 1) / 2) * cell_size_m: the grid is centred on the world origin, rows run
    along y, columns along x. Between nodes the height is bilinear and the normal comes from
    the bilinear gradient (discontinuous across cell edges). Outside the grid the edge values
    are extended (the height is constant along the outward direction).

    PyBullet's ``GEOM_HEIGHTFIELD`` is placed to match: equal at every node and along every
    cell edge. Inside a cell PyBullet splits the quad into two triangles, which differs from
    the bilinear surface by at most |h00 - h10 - h01 + h11| / 4 (at the cell centre); the
    PyBullet body only serves chassis contacts and rendering, so this is accepted.

    Args:
        heights_m: array (ny, nx), ny, nx >= 2, finite.
        cell_size_m: node spacing in x and y (> 0).
    """

    def __init__(self, heights_m: np.ndarray, cell_size_m: float) -> None:
        h = np.array(heights_m, dtype=float)
        if h.ndim != 2 or h.shape[0] < 2 or h.shape[1] < 2:
            raise ValueError(
                f"heights_m must be a 2-D array (ny, nx) with ny, nx >= 2, got shape {h.shape}"
            )
        if not np.all(np.isfinite(h)):
            raise ValueError("heights_m must be finite, got NaN or inf values")
        cell_size_m = positive("cell_size_m", cell_size_m)
        h.setflags(write=False)
        self.heights_m = h
        self.cell_size_m = cell_size_m
        self.ny, self.nx = h.shape
        #: World x of column 0 and y of row 0.
        self.x0_m = -(self.nx - 1) / 2 * cell_size_m
        self.y0_m = -(self.ny - 1) / 2 * cell_size_m

    @property
    def slope_rad(self) -> float:
        """Mean inclination: angle of the least-squares plane through the nodes."""
        ys, xs = np.mgrid[0 : self.ny, 0 : self.nx] * self.cell_size_m
        a = np.column_stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
        gx, gy, _ = np.linalg.lstsq(a, self.heights_m.ravel(), rcond=None)[0]
        return float(math.atan(math.hypot(gx, gy)))

    def _cell(self, x_m, y_m):
        """Cell indices, in-cell fractions, and masks of being inside the grid in x / y."""
        x, y = _xy(x_m, y_m)
        u = (x - self.x0_m) / self.cell_size_m
        v = (y - self.y0_m) / self.cell_size_m
        inside_x = (u >= 0.0) & (u <= self.nx - 1)
        inside_y = (v >= 0.0) & (v <= self.ny - 1)
        u = np.clip(u, 0.0, self.nx - 1)
        v = np.clip(v, 0.0, self.ny - 1)
        i = np.minimum(np.floor(u).astype(int), self.nx - 2)
        j = np.minimum(np.floor(v).astype(int), self.ny - 2)
        return i, j, u - i, v - j, inside_x, inside_y

    def _corners(self, i, j):
        h = self.heights_m
        return h[j, i], h[j, i + 1], h[j + 1, i], h[j + 1, i + 1]

    def height_m(self, x_m, y_m) -> np.ndarray:
        i, j, fx, fy, _, _ = self._cell(x_m, y_m)
        h00, h10, h01, h11 = self._corners(i, j)
        return (1 - fx) * (1 - fy) * h00 + fx * (1 - fy) * h10 + (1 - fx) * fy * h01 + fx * fy * h11

    def normal(self, x_m, y_m) -> np.ndarray:
        i, j, fx, fy, inside_x, inside_y = self._cell(x_m, y_m)
        h00, h10, h01, h11 = self._corners(i, j)
        dz_dx = ((1 - fy) * (h10 - h00) + fy * (h11 - h01)) / self.cell_size_m
        dz_dy = ((1 - fx) * (h01 - h00) + fx * (h11 - h10)) / self.cell_size_m
        dz_dx = np.where(inside_x, dz_dx, 0.0)
        dz_dy = np.where(inside_y, dz_dy, 0.0)
        return _normal_from_gradient(dz_dx, dz_dy)

    def add_to_pybullet(self, client_id: int) -> int:
        """A ``GEOM_HEIGHTFIELD`` body. Bullet centres a heightfield between its minimum and
        maximum height and on the grid centre, so the body goes at (0, 0, (min + max) / 2).
        Bodies placed touching a heightfield can fall through it: start them slightly above.
        """
        h = self.heights_m
        col = p.createCollisionShape(
            p.GEOM_HEIGHTFIELD,
            meshScale=[self.cell_size_m, self.cell_size_m, 1.0],
            heightfieldData=h.ravel(order="C").tolist(),  # index i + j * nx
            numHeightfieldRows=self.nx,  # Bullet's "width": along x
            numHeightfieldColumns=self.ny,  # Bullet's "length": along y
            physicsClientId=client_id,
        )
        z_mid_m = 0.5 * (float(h.min()) + float(h.max()))
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=col,
            basePosition=[0.0, 0.0, z_mid_m],
            physicsClientId=client_id,
        )
        return self._finish_body(body, client_id)
