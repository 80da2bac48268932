"""A gridded height map whose height and normal are both continuous, for wheels on rough
terrain.

The wheel-soil model takes the ground height (sinkage) and the normal (contact frame) under
every wheel at every physics step. A normal taken from the bilinear height's own gradient jumps
at every cell edge, which the contact forces turn into force spikes as a wheel crosses the
grid; here the normal is instead interpolated bilinearly from node gradients, so that it is
continuous everywhere (and close to the bilinear gradient: both approximate the same smooth
surface to second order in the cell size).

* Height: bilinear between the four nodes of a cell (continuous, equal to the nodes at nodes).
* Normal: node gradients by central differences (one-sided at the map edges), interpolated
  bilinearly, then normalized. They are computed on the fly from the 4 x 4 nodes around the
  cell, not stored: two more float arrays of the map would triple its memory.
* Outside the map the edge values are extended: the height is constant along the outward
  direction, and so the normal has no outward tilt there. :meth:`HeightMapTerrain.contains`
  tells a task whether the rover has left the map.

Heights are stored as float32 (a 100 m x 100 m map at 5 cm cells is 16 MB; float32 resolves
1 um at 10 m, far below any sinkage). The per-step query :meth:`height_and_normal` runs one
compiled loop over the wheels when numba is installed (the "fast" extra), else numpy.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pybullet as p

from .compiled import HAVE_NUMBA
from .compiled import jit as _jit
from .terrain import Terrain
from .terrain_grid import TerrainGrid
from .validation import invalid, pair, positive

__all__ = ["HeightMapTerrain", "MAX_COLLISION_NODES", "PNG_LEVELS", "HAVE_NUMBA"]

#: Most nodes of the PyBullet collision grid made by default: a finer map is sampled onto a
#: coarser collision grid (a whole multiple of its cell). The body only serves chassis and
#: rocker contacts; its shape holds about 0.6 kB of heap a node in a DIRECT client, and adds
#: about twice that to the RSS while it is built (``python -m train.benchmarks.terrain_lookup``);
#: the mesh PyBullet's renderer makes of a drawn heightfield holds 0.6 kB a node more, so the
#: physics body is not drawn (rendering draws a visual-only mesh of the map). At 30,000 nodes a 100 m x 100 m map collides on a 0.6 m grid, the
#: built-in 10 m x 6 m recipes (24,321 nodes) on their own 5 cm one.
MAX_COLLISION_NODES = 30_000
#: Levels of a 16-bit PNG height map: z = z_min + value / PNG_LEVELS * (z_max - z_min).
PNG_LEVELS = 65535


def _height_and_normal_loops(x, y, h, x0, y0, inv_c, out_h, out_n):
    """Height and unit normal at the points (x[k], y[k]) of 1-D float arrays, written to
    ``out_h`` (M,) and ``out_n`` (M, 3): the scalar loop compiled by numba (reference:
    :func:`_height_and_normal_numpy`)."""
    ny, nx = h.shape
    for k in range(x.shape[0]):
        u = (x[k] - x0) * inv_c
        v = (y[k] - y0) * inv_c
        inside_x = 0.0 <= u <= nx - 1
        inside_y = 0.0 <= v <= ny - 1
        u = min(max(u, 0.0), nx - 1.0)
        v = min(max(v, 0.0), ny - 1.0)
        i = min(int(math.floor(u)), nx - 2)
        j = min(int(math.floor(v)), ny - 2)
        fx = u - i
        fy = v - j
        im, ip = max(i - 1, 0), min(i + 2, nx - 1)
        jm, jp = max(j - 1, 0), min(j + 2, ny - 1)
        h00 = np.float64(h[j, i])
        h10 = np.float64(h[j, i + 1])
        h01 = np.float64(h[j + 1, i])
        h11 = np.float64(h[j + 1, i + 1])
        out_h[k] = ((1.0 - fx) * ((1.0 - fy) * h00 + fy * h01)
                    + fx * ((1.0 - fy) * h10 + fy * h11))
        gx = 0.0
        if inside_x:
            # d/dx at the columns i and i + 1, rows j and j + 1, in units of a cell
            sx0 = 1.0 / (i + 1 - im)
            sx1 = 1.0 / (ip - i)
            gx00 = (h10 - np.float64(h[j, im])) * sx0
            gx01 = (h11 - np.float64(h[j + 1, im])) * sx0
            gx10 = (np.float64(h[j, ip]) - h00) * sx1
            gx11 = (np.float64(h[j + 1, ip]) - h01) * sx1
            gx = ((1.0 - fx) * ((1.0 - fy) * gx00 + fy * gx01)
                  + fx * ((1.0 - fy) * gx10 + fy * gx11)) * inv_c
        gy = 0.0
        if inside_y:
            sy0 = 1.0 / (j + 1 - jm)
            sy1 = 1.0 / (jp - j)
            gy00 = (h01 - np.float64(h[jm, i])) * sy0
            gy10 = (h11 - np.float64(h[jm, i + 1])) * sy0
            gy01 = (np.float64(h[jp, i]) - h00) * sy1
            gy11 = (np.float64(h[jp, i + 1]) - h10) * sy1
            gy = ((1.0 - fx) * ((1.0 - fy) * gy00 + fy * gy01)
                  + fx * ((1.0 - fy) * gy10 + fy * gy11)) * inv_c
        inv_norm = 1.0 / math.sqrt(gx * gx + gy * gy + 1.0)
        out_n[k, 0] = -gx * inv_norm
        out_n[k, 1] = -gy * inv_norm
        out_n[k, 2] = inv_norm


_height_and_normal_fast = _jit(_height_and_normal_loops)


def _height_and_normal_numpy(x, y, h, x0, y0, inv_c):
    """Vectorized twin of :func:`_height_and_normal_loops` for 1-D arrays: ``(height, normal)``."""
    ny, nx = h.shape
    u = (x - x0) * inv_c
    v = (y - y0) * inv_c
    inside_x = (u >= 0.0) & (u <= nx - 1)
    inside_y = (v >= 0.0) & (v <= ny - 1)
    u = np.clip(u, 0.0, nx - 1.0)
    v = np.clip(v, 0.0, ny - 1.0)
    i = np.minimum(np.floor(u).astype(np.intp), nx - 2)
    j = np.minimum(np.floor(v).astype(np.intp), ny - 2)
    fx, fy = u - i, v - j
    im, ip = np.maximum(i - 1, 0), np.minimum(i + 2, nx - 1)
    jm, jp = np.maximum(j - 1, 0), np.minimum(j + 2, ny - 1)

    def at(rows, cols):
        return h[rows, cols].astype(float)

    h00, h10, h01, h11 = at(j, i), at(j, i + 1), at(j + 1, i), at(j + 1, i + 1)

    def lerp2(a00, a10, a01, a11):
        return (1.0 - fx) * ((1.0 - fy) * a00 + fy * a01) + fx * ((1.0 - fy) * a10 + fy * a11)

    height = lerp2(h00, h10, h01, h11)
    sx0, sx1 = 1.0 / (i + 1 - im), 1.0 / (ip - i)
    sy0, sy1 = 1.0 / (j + 1 - jm), 1.0 / (jp - j)
    gx = lerp2((h10 - at(j, im)) * sx0, (at(j, ip) - h00) * sx1,
               (h11 - at(j + 1, im)) * sx0, (at(j + 1, ip) - h01) * sx1) * inv_c
    gy = lerp2((h01 - at(jm, i)) * sy0, (h11 - at(jm, i + 1)) * sy0,
               (at(jp, i) - h00) * sy1, (at(jp, i + 1) - h10) * sy1) * inv_c
    gx = np.where(inside_x, gx, 0.0)
    gy = np.where(inside_y, gy, 0.0)
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
    return height, n / np.sqrt(gx * gx + gy * gy + 1.0)[..., None]


def _read_png16(path: Path) -> np.ndarray:
    """The values (0..65535) of a 16-bit grayscale PNG as float64, image rows top to bottom."""
    from PIL import Image

    with Image.open(path) as image:
        mode = image.mode
        if mode not in ("I;16", "I;16B", "I;16L", "I"):
            raise invalid("path", str(path), f"must be a 16-bit grayscale PNG; its mode is "
                          f"{mode!r} (8-bit 'L', colour and palette images are rejected)")
        values = np.asarray(image, dtype=np.float64)
    if mode == "I" and (values.min() < 0 or values.max() > PNG_LEVELS):
        raise invalid("path", str(path), "must be a 16-bit grayscale PNG; its values exceed "
                      f"[0, {PNG_LEVELS}]")
    return values


class HeightMapTerrain(Terrain):
    """Terrain from a height array on a regular grid (module docstring: interpolation).

    ``heights_m[j, i]`` is the height of node ``[j, i]`` at world
    ``(x0 + i * cell_size_m, y0 + j * cell_size_m)``: rows along y, columns along x
    (:class:`~rover_env.terrain_grid.TerrainGrid`).

    Args:
        heights_m: array (ny, nx), ny, nx >= 2, finite [m]; copied and stored as float32,
            read-only.
        cell_size_m: node spacing in x and y [m] (> 0).
        origin_m: world (x, y) of node [0, 0] [m]; default: the grid centred on the origin.
        collision_cell_size_m: node spacing of the PyBullet collision grid [m], at least
            ``cell_size_m``; rounded so that a whole number of collision cells spans the map
            along each axis. Default: ``cell_size_m`` for maps of at most
            :data:`MAX_COLLISION_NODES` nodes, else the smallest whole multiple of it that
            keeps the collision grid within that many nodes.
    """

    def __init__(self, heights_m, cell_size_m: float, origin_m=None,
                 collision_cell_size_m: float | None = None) -> None:
        h = np.asarray(heights_m)
        if h.ndim != 2 or h.shape[0] < 2 or h.shape[1] < 2:
            raise invalid("heights_m", f"<array of shape {h.shape}>",
                          "must be a 2-D array (ny, nx) with ny, nx >= 2")
        if not np.issubdtype(h.dtype, np.number) or np.issubdtype(h.dtype, np.complexfloating):
            raise invalid("heights_m", f"<array of dtype {h.dtype}>", "must be real numbers")
        with np.errstate(over="ignore", invalid="ignore"):  # out of float32 range: inf, below
            h = np.array(h, dtype=np.float32, order="C")
        if not np.isfinite(h).all():
            raise invalid("heights_m", "<array with NaN or inf>",
                          "must be finite (within float32 range)")
        h.setflags(write=False)
        self.grid = TerrainGrid(h.shape[1], h.shape[0], cell_size_m, origin_m)
        self.heights_m = h
        self.cell_size_m = self.grid.cell_size_m
        self.origin_m = self.grid.origin_m
        self._x0, self._y0 = self.origin_m
        self._inv_c = 1.0 / self.cell_size_m
        self.collision_cell_size_m = self._collision_cell(collision_cell_size_m)
        self._gradient: tuple[float, float] | None = None

    def _collision_cell(self, requested) -> float:
        c = self.cell_size_m
        if requested is None:
            stride = math.ceil(math.sqrt(self.grid.nx * self.grid.ny / MAX_COLLISION_NODES))
            return c * max(1, stride)
        requested = positive("collision_cell_size_m", requested)
        if requested < c * (1 - 1e-9):
            raise invalid("collision_cell_size_m", requested,
                          f"must be >= cell_size_m={c!r} (the collision grid cannot be finer "
                          "than the map)")
        return requested

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_array(cls, heights_m, cell_size_m: float, origin_m=None,
                   collision_cell_size_m: float | None = None) -> HeightMapTerrain:
        """The terrain of a height array (the constructor's arguments)."""
        return cls(heights_m, cell_size_m, origin_m, collision_cell_size_m)

    @classmethod
    def from_file(cls, path, cell_size_m: float, origin_m=None, height_range_m=None,
                  collision_cell_size_m: float | None = None) -> HeightMapTerrain:
        """Read a height map from ``.npy`` (a 2-D float array of heights [m], rows along y) or
        from a 16-bit grayscale ``.png``.

        A PNG holds z = z_min + value / 65535 * (z_max - z_min) with
        ``height_range_m=(z_min, z_max)`` (required for PNG, rejected for ``.npy``); it is read
        as an image is viewed from above with +y up: its top row is the map's last row
        (y = y_max). 8-bit and colour PNGs are rejected.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix == ".npy":
            if height_range_m is not None:
                raise invalid("height_range_m", height_range_m,
                              "is only for PNG files (a .npy holds heights in metres)")
            heights = np.load(path, allow_pickle=False)
            if heights.ndim != 2:
                raise invalid("heights_m", f"<array of shape {heights.shape} in {path}>",
                              "must be a 2-D array (ny, nx)")
            if not np.issubdtype(heights.dtype, np.floating):
                raise invalid("heights_m", f"<array of dtype {heights.dtype} in {path}>",
                              "must be floating-point heights in metres")
        elif suffix == ".png":
            if height_range_m is None:
                raise invalid("height_range_m", None,
                              "is required for a PNG: (z_min, z_max) of values 0 and 65535 [m]")
            z_min, z_max = pair("height_range_m", height_range_m)
            values = _read_png16(path)[::-1]
            heights = z_min + values / PNG_LEVELS * (z_max - z_min)
        else:
            raise invalid("path", str(path), "must end in .npy or .png")
        return cls(heights, cell_size_m, origin_m, collision_cell_size_m)

    def save_npy(self, path) -> None:
        """Write the heights (float32, metres) to ``path`` (.npy), readable by
        :meth:`from_file`."""
        np.save(Path(path), self.heights_m, allow_pickle=False)

    def save_png16(self, path, height_range_m=None) -> tuple[float, float]:
        """Write the heights as a 16-bit grayscale PNG (top row = y_max, as
        :meth:`from_file` reads it), quantized to 65535 levels of ``height_range_m``
        (default: the map's min and max; it must contain them). Returns the range used,
        which :meth:`from_file` needs; the error is at most (z_max - z_min) / 65535 / 2."""
        from PIL import Image

        lo, hi = float(self.heights_m.min()), float(self.heights_m.max())
        z_min, z_max = (lo, hi) if height_range_m is None else pair("height_range_m",
                                                                    height_range_m)
        if lo < z_min or hi > z_max:
            raise invalid("height_range_m", height_range_m,
                          f"must contain the map's heights [{lo:g}, {hi:g}] m")
        span = z_max - z_min
        scaled = (self.heights_m.astype(np.float64) - z_min) * (PNG_LEVELS / span if span > 0
                                                                 else 0.0)
        values = np.clip(np.rint(scaled), 0, PNG_LEVELS).astype(np.uint16)[::-1]
        Image.fromarray(np.ascontiguousarray(values)).save(Path(path), format="PNG")
        return z_min, z_max

    # ------------------------------------------------------------------ geometry
    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the map [m]."""
        return self.grid.extent_m

    def contains(self, x_m, y_m) -> np.ndarray:
        """Whether world (x, y) lies on the map (edges included): bool array of the broadcast
        shape (a task can end an episode when the rover leaves the map)."""
        return self.grid.contains(x_m, y_m)

    def _plane_gradient(self) -> tuple[float, float]:
        """(dz/dx, dz/dy) of the least-squares plane through the nodes. On a full grid x and y
        are uncorrelated, so the plane's gradient is the regression of the column means on x
        and of the row means on y (no (ny nx, 3) design matrix)."""
        if self._gradient is None:
            h = self.heights_m
            xs = np.arange(self.grid.nx) - (self.grid.nx - 1) / 2
            ys = np.arange(self.grid.ny) - (self.grid.ny - 1) / 2
            gx = float(xs @ h.mean(axis=0, dtype=np.float64)) / float(xs @ xs)
            gy = float(ys @ h.mean(axis=1, dtype=np.float64)) / float(ys @ ys)
            self._gradient = (gx / self.cell_size_m, gy / self.cell_size_m)
        return self._gradient

    @property
    def slope_rad(self) -> float:
        """Inclination of the least-squares plane through the nodes [rad], in whatever
        direction it tilts."""
        return math.atan(math.hypot(*self._plane_gradient()))

    @property
    def slope_along_y_rad(self) -> float:
        """The least-squares plane's inclination along +y [rad] (negative where it descends
        towards +y): the slope task's slope, its contours along x as on a
        :class:`~rover_env.terrain.SlopeTerrain`."""
        return math.atan(self._plane_gradient()[1])

    @functools.cached_property
    def _frame_axes(self) -> tuple[np.ndarray, np.ndarray]:
        a = self.slope_along_y_rad
        return (np.array([0.0, math.cos(a), math.sin(a)]),
                np.array([0.0, -math.sin(a), math.cos(a)]))

    @property
    def uphill(self) -> np.ndarray:
        """The slope frame's y: (0, cos a, sin a) with a = :attr:`slope_along_y_rad`."""
        return self._frame_axes[0].copy()

    @property
    def surface_normal(self) -> np.ndarray:
        """The slope frame's z: (0, -sin a, cos a) with a = :attr:`slope_along_y_rad`."""
        return self._frame_axes[1].copy()

    def _query(self, x_m, y_m):
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        if x.shape != y.shape:
            x, y = np.broadcast_arrays(x, y)
        shape = x.shape
        return np.ascontiguousarray(x.reshape(-1)), np.ascontiguousarray(y.reshape(-1)), shape

    def height_and_normal(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Height [m] and upward unit normal at world (x, y), shapes ``broadcast(x, y).shape``
        and that ``+ (3,)``: the simulation's per-step query (compiled loop when numba is
        installed)."""
        x, y, shape = self._query(x_m, y_m)
        if HAVE_NUMBA:
            height = np.empty(x.shape[0])
            normal = np.empty((x.shape[0], 3))
            _height_and_normal_fast(x, y, self.heights_m, self._x0, self._y0, self._inv_c,
                                    height, normal)
        else:  # pragma: no cover - only without the "fast" extra
            height, normal = _height_and_normal_numpy(x, y, self.heights_m, self._x0,
                                                      self._y0, self._inv_c)
        return height.reshape(shape), normal.reshape(shape + (3,))

    def write_height_and_normal(self, x_m: np.ndarray, y_m: np.ndarray, height_out: np.ndarray,
                                normal_out: np.ndarray) -> None:
        """The compiled loop straight into the simulation's arrays (no temporaries)."""
        if HAVE_NUMBA:
            _height_and_normal_fast(x_m, y_m, self.heights_m, self._x0, self._y0, self._inv_c,
                                    height_out, normal_out)
        else:  # pragma: no cover - only without the "fast" extra
            super().write_height_and_normal(x_m, y_m, height_out, normal_out)

    def height_m(self, x_m, y_m) -> np.ndarray:
        return self.height_and_normal(x_m, y_m)[0]

    def normal(self, x_m, y_m) -> np.ndarray:
        return self.height_and_normal(x_m, y_m)[1]

    # ------------------------------------------------------------------ PyBullet
    def collision_grid(self) -> tuple[np.ndarray, float, float]:
        """The heights of the PyBullet collision grid, (nyc, nxc) float32, and its cell sizes
        along x and y [m]: the map's own nodes when ``collision_cell_size_m`` is the map's cell,
        else the bilinear height sampled at the coarser nodes, which span the same extent."""
        c = self.cell_size_m
        if abs(self.collision_cell_size_m - c) <= 1e-9 * c:
            return self.heights_m, c, c
        sx, sy = self.grid.size_m
        nxc = max(2, round(sx / self.collision_cell_size_m) + 1)
        nyc = max(2, round(sy / self.collision_cell_size_m) + 1)
        cx, cy = sx / (nxc - 1), sy / (nyc - 1)
        x_min, _, y_min, _ = self.extent_m
        xs = x_min + cx * np.arange(nxc)
        rows = np.empty((nyc, nxc), dtype=np.float32)
        for r in range(nyc):  # row by row: no (nyc, nxc) float64 temporaries
            rows[r] = self.height_m(xs, np.full(nxc, y_min + cy * r))
        return rows, cx, cy

    def heightfield_shape(self, client_id: int) -> tuple[int, list[float]]:
        """The ``GEOM_HEIGHTFIELD`` collision shape of the collision grid (a new one per call),
        and where a body of it goes: Bullet centres a heightfield on the centre of its grid and midway between its
        lowest and highest height, so at the map's centre
        ``(x0 + size_x / 2, y0 + size_y / 2, (min + max) / 2)``."""
        heights, cx, cy = self.collision_grid()
        nyc, nxc = heights.shape
        col = p.createCollisionShape(
            p.GEOM_HEIGHTFIELD,
            meshScale=[cx, cy, 1.0],
            heightfieldData=heights.ravel(order="C").tolist(),  # index i + j * nx
            numHeightfieldRows=nxc,  # Bullet's "width": along x
            numHeightfieldColumns=nyc,  # Bullet's "length": along y
            physicsClientId=client_id,
        )
        x_min, x_max, y_min, y_max = self.extent_m
        z_mid_m = 0.5 * (float(heights.min()) + float(heights.max()))
        return col, [0.5 * (x_min + x_max), 0.5 * (y_min + y_max), z_mid_m]

    def add_to_pybullet(self, client_id: int) -> int:
        """A ``GEOM_HEIGHTFIELD`` body matching the map at the collision grid's nodes (and along
        its cell edges), for contacts only: its visual is an invisible speck, because the
        renderer's mesh of a heightfield costs about as much memory again as the shape
        (rendering draws a visual-only mesh of the map instead, :mod:`rover_env.map_markings`).
        Inside a cell Bullet's two triangles differ from the bilinear surface by at most a
        quarter of the cell's twist |h00 - h10 - h01 + h11|. Bodies placed touching a
        heightfield can fall through it: start them slightly above."""
        col, position = self.heightfield_shape(client_id)
        speck = p.createVisualShape(p.GEOM_SPHERE, radius=1e-3, rgbaColor=[1, 1, 1, 0],
                                    physicsClientId=client_id)
        body = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                                 baseVisualShapeIndex=speck, basePosition=position,
                                 physicsClientId=client_id)
        return self._finish_body(body, client_id, drawn=False)
