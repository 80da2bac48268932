"""What the rover sees of the ground: an egocentric height scan.

A grid of ``rows`` x ``cols`` points at ``spacing_m`` in the rover's heading frame (x ahead
along the body's heading projected on the horizontal, y to its left), centred ``ahead_m``
ahead of the base; each value is the ground height at the point minus the ground height under
the base [m], what a rover's stereo cameras or lidar give once they are turned into a local
elevation map. Rows run from the farthest points ahead to the nearest, each from left to
right, so the flattened vector reads like the image of the map seen from above, heading up.

The scan reads the terrain object the wheels read (plane, undulating slope or height map), not
the ruts. Its noise is white Gaussian per point, ``height_scan_std_m`` of the sensing preset
(:class:`~rover_env.sensing.SensorNoise`), drawn from the env's generator after the other
sensors' draws.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .terrain import Terrain
from .validation import invalid, is_int, non_negative, positive

__all__ = ["HeightScan", "MAX_SCAN_POINTS"]

#: Most points of a scan (a 32 x 32 grid).
MAX_SCAN_POINTS = 1024


@dataclasses.dataclass(frozen=True)
class HeightScan:
    """The scan's grid (module docstring). Defaults: 9 x 9 points 0.15 m apart, centred
    0.4 m ahead: 1.2 m x 1.2 m of ground from 0.2 m behind the base to 1.0 m ahead, twice the
    paper's rover's length.

    Attributes:
        rows: points along the heading (>= 1).
        cols: points across it (>= 1).
        spacing_m: distance between neighbouring points [m] (> 0).
        ahead_m: how far ahead of the base the grid's centre lies [m] (>= 0).
    """

    rows: int = 9
    cols: int = 9
    spacing_m: float = 0.15
    ahead_m: float = 0.4

    def __post_init__(self) -> None:
        for name in ("rows", "cols"):
            value = getattr(self, name)
            if not is_int(value) or value < 1:
                raise invalid(name, value, "must be an int >= 1")
            object.__setattr__(self, name, int(value))
        if self.rows * self.cols > MAX_SCAN_POINTS:
            raise invalid("rows", self.rows, f"rows x cols = {self.rows * self.cols} must be "
                          f"<= {MAX_SCAN_POINTS}")
        object.__setattr__(self, "spacing_m", positive("spacing_m", self.spacing_m))
        object.__setattr__(self, "ahead_m", non_negative("ahead_m", self.ahead_m))

    @property
    def size(self) -> int:
        """Values in the scan: rows x cols."""
        return self.rows * self.cols

    def points_heading_frame_m(self) -> tuple[np.ndarray, np.ndarray]:
        """(x ahead, y left) of every point in the heading frame [m], each (size,), in the
        scan's order (farthest row first, each row left to right)."""
        ahead = self.ahead_m + self.spacing_m * ((self.rows - 1) / 2 - np.arange(self.rows))
        left = self.spacing_m * ((self.cols - 1) / 2 - np.arange(self.cols))
        x, y = np.meshgrid(ahead, left, indexing="ij")
        return x.ravel(), y.ravel()

    def read(self, terrain: Terrain, base_xy_m, heading_rad: float,
             rng: np.random.Generator | None = None, noise_std_m: float = 0.0) -> np.ndarray:
        """The scan (size,) [m] of ``terrain`` around a base at world ``base_xy_m`` heading
        ``heading_rad`` (counter-clockwise from world +x, about the vertical), plus white noise
        of ``noise_std_m`` from ``rng`` when it is > 0."""
        bx, by = (float(v) for v in base_xy_m)
        if not (math.isfinite(bx) and math.isfinite(by) and math.isfinite(heading_rad)):
            raise ValueError(f"base_xy_m={base_xy_m!r}, heading_rad={heading_rad!r}: the "
                             "scan's pose must be finite")
        u, v = self.points_heading_frame_m()
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        x = bx + c * u - s * v
        y = by + s * u + c * v
        scan = terrain.height_m(x, y) - float(terrain.height_m(bx, by))
        if noise_std_m > 0.0:
            scan = scan + rng.normal(0.0, noise_std_m, scan.shape)
        return np.asarray(scan, dtype=float)
