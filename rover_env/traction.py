"""The traction margin of a slope-traverse condition: can the soil hold the rover sideways?

A rover crossing a slope along the contour must be held against the downhill pull of gravity by
the wheels' side forces. The *traction margin* compares, for one wheel carrying its share (one
in ``n_wheels``) of the rover, the largest side force the soil gives at the wheel's free-rolling operating point with
the downhill pull that wheel has to hold:

    margin = max_beta |F_y(z_0, s_0, beta)| / (m g sin(alpha) / n)

with alpha the slope, n the number of wheels, z_0 and s_0 the sinkage and slip of a wheel
carrying ``m g cos(alpha) / n``
that neither pulls nor brakes (F_x = 0, vertical equilibrium), and beta over 0-45 deg. Below 1
no steering can hold the line for long (every wheel would have to produce more than its
free-rolling maximum); well above 1 most steering does. The margin depends on the soil, the
slope and the wheel, not on the policy, so it sorts conditions by difficulty.

Computed with vectorized terramechanics calls (a bisection for the sinkage on a slip grid, one
call for F_x on it, one for F_y over the slip angles): about 1 ms.
"""

from __future__ import annotations

import math

import numpy as np

from .terramechanics import (
    ContactModel,
    SoilParameters,
    WheelGeometry,
    contact_forces,
    static_sinkage,
)
from .validation import finite, invalid, is_int

__all__ = ["traction_margin", "SLIP_GRID", "SLIP_ANGLE_GRID_RAD"]

#: Slip ratios searched for the free-rolling point, and slip angles for the largest side force.
SLIP_GRID = np.linspace(-0.3, 0.9, 49)
SLIP_ANGLE_GRID_RAD = np.radians(np.linspace(0.0, 45.0, 46))


def traction_margin(soil: SoilParameters, wheel: WheelGeometry, slope_rad: float,
                    mass_kg: float, gravity_m_s2: float,
                    model: ContactModel | None = None, *, n_wheels: int) -> float:
    """The traction margin (see the module docstring); ``inf`` on flat ground, 0 for a soil on
    which the wheel cannot roll free (F_x < 0 at every slip) or cannot be carried. ``model``:
    the contact model's options (None: the paper's); ``n_wheels``: the wheels sharing the
    rover's weight equally (a spec's ``n_wheels``)."""
    if not 0.0 <= finite("slope_rad", slope_rad) < math.pi / 2:
        raise invalid("slope_rad", slope_rad, "must be in [0, pi/2)")
    if not is_int(n_wheels) or n_wheels < 1:
        raise invalid("n_wheels", n_wheels, "must be an int >= 1")
    pull_n = mass_kg * gravity_m_s2 * math.sin(slope_rad) / n_wheels
    if pull_n == 0.0:
        return math.inf
    load_n = mass_kg * gravity_m_s2 * math.cos(slope_rad) / n_wheels
    r = wheel.radius_m
    capacity = contact_forces(soil, wheel, np.full(SLIP_GRID.shape, r), SLIP_GRID, 0.0,
                              gravity_m_s2, model).vertical_force_n
    carried = capacity >= load_n
    if not carried.any():
        return 0.0
    s = SLIP_GRID[carried]
    z = np.atleast_1d(static_sinkage(soil, wheel, np.full(s.shape, load_n), s, 0.0,
                                     gravity_m_s2, model=model))
    f_x = contact_forces(soil, wheel, z, s, 0.0, gravity_m_s2, model).drawbar_pull_n
    crossing = np.flatnonzero((f_x[:-1] < 0.0) & (f_x[1:] >= 0.0))
    if crossing.size == 0:
        return 0.0
    i = crossing[0]
    w = -f_x[i] / (f_x[i + 1] - f_x[i])  # linear interpolation to F_x = 0
    s0, z0 = s[i] + w * (s[i + 1] - s[i]), z[i] + w * (z[i + 1] - z[i])
    f_y = contact_forces(soil, wheel, z0, s0, SLIP_ANGLE_GRID_RAD, gravity_m_s2,
                         model).side_force_n
    return float(np.max(np.abs(f_y)) / pull_n)
