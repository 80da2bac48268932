"""The regular grid shared by height maps, soil maps and the terrain generators.

Node ``[j, i]`` (row j along y, column i along x) sits at world
``(x0 + i * cell_size_m, y0 + j * cell_size_m)``, with ``origin_m = (x0, y0)`` the world
position of node ``[0, 0]``. By default the grid is centred on the world origin, so that a map
and the rover's start pose (at the origin) need no offset. Arrays on the grid have shape
``(ny, nx)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .validation import finite, invalid, is_int, positive

__all__ = ["TerrainGrid", "as_point", "COURSE_GRID", "TRAVERSE_GRID"]


def as_point(name: str, value) -> tuple[float, float]:
    """``value`` as a pair of finite Python floats (x, y), or ValueError naming ``name``."""
    try:
        x, y = value
    except (TypeError, ValueError):
        raise invalid(name, value, "must be a pair (x, y)") from None
    return finite(name, x), finite(name, y)


@dataclass(frozen=True)
class TerrainGrid:
    """Shape, spacing and placement of a node grid (hashable, so it can sit in a frozen config).

    Attributes:
        nx, ny: nodes along x and y, ints >= 2.
        cell_size_m: node spacing in x and y [m] (> 0).
        origin_m: world (x, y) of node [0, 0] [m]; ``None`` (the default) centres the grid on
            the world origin and is replaced by that position.
    """

    nx: int
    ny: int
    cell_size_m: float
    origin_m: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        for name in ("nx", "ny"):
            value = getattr(self, name)
            if not is_int(value) or value < 2:
                raise invalid(name, value, "must be an int >= 2")
            object.__setattr__(self, name, int(value))
        object.__setattr__(self, "cell_size_m", positive("cell_size_m", self.cell_size_m))
        if self.origin_m is None:
            origin = (-(self.nx - 1) / 2 * self.cell_size_m, -(self.ny - 1) / 2 * self.cell_size_m)
        else:
            origin = as_point("origin_m", self.origin_m)
        object.__setattr__(self, "origin_m", origin)

    @classmethod
    def from_size(cls, size_m, cell_size_m: float, origin_m=None) -> TerrainGrid:
        """The grid spanning ``size_m`` (a number for a square, or ``(size_x, size_y)``) at
        ``cell_size_m``: ``round(size / cell) + 1`` nodes per axis. Each size must be a whole
        number of cells (to 1e-6 of a cell), so that the map is exactly as large as asked."""
        cell_size_m = positive("cell_size_m", cell_size_m)
        sizes = (size_m, size_m) if not isinstance(size_m, (tuple, list)) else tuple(size_m)
        if len(sizes) != 2:
            raise invalid("size_m", size_m, "must be a number or a pair (size_x, size_y)")
        counts = []
        for size in sizes:
            size = positive("size_m", size)
            cells = size / cell_size_m
            if abs(cells - round(cells)) > 1e-6 or round(cells) < 1:
                raise invalid("size_m", size_m, f"must be a whole number (>= 1) of cells of "
                              f"cell_size_m={cell_size_m!r}; it is {cells:.6g} cells")
            counts.append(round(cells) + 1)
        return cls(counts[0], counts[1], cell_size_m, origin_m)

    @property
    def shape(self) -> tuple[int, int]:
        """Shape ``(ny, nx)`` of an array on the grid."""
        return self.ny, self.nx

    @property
    def size_m(self) -> tuple[float, float]:
        """Span ``(size_x, size_y)`` from the first to the last node [m]."""
        return (self.nx - 1) * self.cell_size_m, (self.ny - 1) * self.cell_size_m

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the nodes [m]."""
        x0, y0 = self.origin_m
        sx, sy = self.size_m
        return x0, x0 + sx, y0, y0 + sy

    @property
    def area_m2(self) -> float:
        """Area covered by the grid [m^2]."""
        sx, sy = self.size_m
        return sx * sy

    def node_x_m(self) -> np.ndarray:
        """World x of the columns, shape (nx,)."""
        return self.origin_m[0] + self.cell_size_m * np.arange(self.nx)

    def node_y_m(self) -> np.ndarray:
        """World y of the rows, shape (ny,)."""
        return self.origin_m[1] + self.cell_size_m * np.arange(self.ny)

    def contains(self, x_m, y_m) -> np.ndarray:
        """Whether world (x, y) lies on the grid (edges included); bool array of the broadcast
        shape."""
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        x_min, x_max, y_min, y_max = self.extent_m
        return (x >= x_min) & (x <= x_max) & (y >= y_min) & (y <= y_max)

    def check_array(self, name: str, array: np.ndarray) -> None:
        """ValueError naming ``name`` unless ``array`` has the grid's shape."""
        if array.shape != self.shape:
            raise invalid(name, f"<array of shape {array.shape}>",
                          f"must have the grid's shape (ny, nx) = {self.shape}")

    def cells_within(self, centre_x_m: float, centre_y_m: float, radius_m: float):
        """Index slices ``(rows, cols)`` of the nodes within ``radius_m`` of a point along each
        axis (a square window, clipped to the grid; empty slices if it misses the grid)."""
        x0, y0 = self.origin_m
        c = self.cell_size_m
        i0 = max(0, math.floor((centre_x_m - radius_m - x0) / c))
        i1 = min(self.nx, math.ceil((centre_x_m + radius_m - x0) / c) + 1)
        j0 = max(0, math.floor((centre_y_m - radius_m - y0) / c))
        j1 = min(self.ny, math.ceil((centre_y_m + radius_m - y0) / c) + 1)
        return slice(j0, max(j0, j1)), slice(i0, max(i0, i1))


#: The grid of the built-in height-map and soil-map recipes: 10 m x 6 m at 5 cm, x in
#: [-2.5, 7.5], y in [-3, 3] m, which holds the slope task's default course (3 m traverse,
#: goal offset +- 0.5 m, corridor +- 1 m) with a margin on every side. At 5 cm a wheel of
#: 0.065-0.09 m radius spans 3-4 cells.
COURSE_GRID = TerrainGrid.from_size((10.0, 6.0), 0.05, origin_m=(-2.5, -3.0))

#: The grid of the built-in traverse recipes: 12 m x 10 m at 5 cm, x in [-2, 10], y in
#: [-5, 5] m: goals 5 m from the start at bearings up to +-30 deg, with room for detours.
TRAVERSE_GRID = TerrainGrid.from_size((12.0, 10.0), 0.05, origin_m=(-2.0, -5.0))
