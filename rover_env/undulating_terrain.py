"""A slope whose local inclination varies along the traverse (a rough slope for held-out tests).

    z = y (tan(alpha) + e sin(2 pi x / wavelength + phase)),   e = tan(undulation)

Along the contour line (y = 0) the surface passes through the mean slope's, but its
cross-slope inclination swings between about alpha - undulation and alpha + undulation every
``wavelength_m``: the rover meets steeper and gentler stretches, the soil contact sees the local
normal. The PyBullet body (chassis contacts, rendering) stays the mean plane, a
:class:`~rover_env.terrain.SlopeTerrain` box: within the +-1 m corridor the two differ by at most
``|y| e`` (8.7 cm at the corridor edge for 5 deg, 4 cm where the rover drives), far below the
chassis clearance, so only the wheels feel the undulation.
"""

from __future__ import annotations

import math

import numpy as np

from .terrain import MAX_SLOPE_RAD, SlopeTerrain
from .validation import finite, invalid

__all__ = ["UndulatingSlopeTerrain", "MAX_UNDULATION_DEG", "MAX_UNDULATION_RAD",
           "undulation_ok", "combined_slope_ok"]

#: Undulations must lie in [0, MAX_UNDULATION_DEG) (the env's ``slope_undulation_deg`` too).
MAX_UNDULATION_DEG = 30.0
MAX_UNDULATION_RAD = math.radians(MAX_UNDULATION_DEG)


def undulation_ok(undulation_rad: float) -> bool:
    """Whether an undulation [rad] is in [0, MAX_UNDULATION_RAD)."""
    return 0.0 <= undulation_rad < MAX_UNDULATION_RAD


def combined_slope_ok(slope_rad: float, undulation_rad: float) -> bool:
    """Whether the steepest local inclination, slope + undulation [rad], stays below the
    terrain's ``MAX_SLOPE_RAD`` (60 deg)."""
    return slope_rad + undulation_rad < MAX_SLOPE_RAD


class UndulatingSlopeTerrain(SlopeTerrain):
    """Mean slope ``slope_rad`` with a cross-slope inclination that varies by +-``undulation_rad``
    along x (module docstring). The slope frame (``uphill``, ``surface_normal``) is the mean
    plane's."""

    def __init__(self, slope_rad: float, undulation_rad: float, wavelength_m: float = 1.5,
                 phase_rad: float = 0.0, **kwargs) -> None:
        super().__init__(slope_rad, **kwargs)
        for name, value in (("undulation_rad", undulation_rad), ("wavelength_m", wavelength_m),
                            ("phase_rad", phase_rad)):
            finite(name, value)
        if not undulation_ok(undulation_rad):
            raise invalid("undulation_rad", undulation_rad,
                          f"must be in [0, {MAX_UNDULATION_DEG:g} deg)")
        if not combined_slope_ok(slope_rad, undulation_rad):
            raise invalid("undulation_rad", undulation_rad,
                          f"slope + undulation must be < {math.degrees(MAX_SLOPE_RAD):g} deg")
        if wavelength_m <= 0.0:
            raise invalid("wavelength_m", wavelength_m, "must be > 0")
        self.undulation_rad = float(undulation_rad)
        self.wavelength_m = float(wavelength_m)
        self.phase_rad = float(phase_rad)
        self._e = math.tan(self.undulation_rad)
        self._k = 2.0 * math.pi / self.wavelength_m

    def local_slope_rad(self, x_m) -> np.ndarray:
        """Cross-slope inclination along the contour line (y = 0) at ``x_m``."""
        x = np.asarray(x_m, dtype=float)
        return np.arctan(math.tan(self.slope_rad) + self._e * np.sin(self._k * x + self.phase_rad))

    def height_m(self, x_m, y_m) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        return y * (math.tan(self.slope_rad) + self._e * np.sin(self._k * x + self.phase_rad))

    def normal(self, x_m, y_m) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        arg = self._k * x + self.phase_rad
        dz_dx = y * self._e * self._k * np.cos(arg)
        dz_dy = math.tan(self.slope_rad) + self._e * np.sin(arg)
        n = np.stack([-dz_dx, -dz_dy, np.ones_like(x)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def height_and_normal(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        return self.height_m(x_m, y_m), self.normal(x_m, y_m)
