"""Physical constants and unit conversions shared by the package (each defined once here).

Gravity. Two Earth values are in use, on purpose, and neither may replace the other without
changing results:

* :data:`EARTH_GRAVITY_M_S2` = 9.81 m/s^2 is the simulation's default
  (:class:`rover_env.sim.SimConfig` ``gravity_m_s2``, the paper's Earth test bed): PyBullet's
  gravity, the wheel loads and the soil weight rho*g of the coupled simulation. Every env uses
  its ``sim.gravity_m_s2`` (9.81 unless configured, e.g. 3.71 for Mars), and so does the config's
  check that the soil carries the rover (:class:`rover_env.config.EnvConfig`).
* :data:`STANDARD_GRAVITY_M_S2` = 9.80665 m/s^2 (standard gravity, g_n) is the default of the
  stand-alone terramechanics functions (:func:`~rover_env.terramechanics.contact_forces`,
  ``static_sinkage``, ``free_rolling_slip``, the quadrature reference and the force curves):
  there it only enters the soil weight rho*g of the bulldozing resistance (eq. 12), i.e. the
  side force and the moments at a nonzero slip angle, when a caller gives no gravity. The
  simulation always passes its own.

:data:`MAX_GRAVITY_M_S2` bounds every gravity argument (Jupiter's 24.8 m/s^2 at the cloud tops is
the largest in the solar system; Earth 9.81, Mars 3.71, Moon 1.62): above it is a unit mistake.

Wheel speed: the paper drives its wheels at :data:`PAPER_WHEEL_RPM` = 12 rpm
(:data:`PAPER_WHEEL_SPEED_RAD_S` = 1.2566 rad/s); :func:`rpm_to_rad_s` and :func:`rad_s_to_rpm`
convert.
"""

from __future__ import annotations

import math

__all__ = ["STANDARD_GRAVITY_M_S2", "EARTH_GRAVITY_M_S2", "MAX_GRAVITY_M_S2", "PAPER_WHEEL_RPM",
           "PAPER_WHEEL_SPEED_RAD_S", "rpm_to_rad_s", "rad_s_to_rpm"]

#: Standard gravity g_n [m/s^2]: the stand-alone terramechanics functions' default (docstring).
STANDARD_GRAVITY_M_S2 = 9.80665
#: Earth's gravity as the simulation's default [m/s^2] (``SimConfig.gravity_m_s2``).
EARTH_GRAVITY_M_S2 = 9.81
#: Largest accepted gravity [m/s^2] (docstring).
MAX_GRAVITY_M_S2 = 30.0

#: The paper's wheel speed [rpm].
PAPER_WHEEL_RPM = 12.0


def rpm_to_rad_s(rpm):
    """Revolutions per minute -> rad/s (scalars or arrays)."""
    return rpm * 2.0 * math.pi / 60.0


def rad_s_to_rpm(rad_s):
    """rad/s -> revolutions per minute (scalars or arrays)."""
    return rad_s * 60.0 / (2.0 * math.pi)


#: The paper's wheel speed [rad/s] (12 rpm).
PAPER_WHEEL_SPEED_RAD_S = rpm_to_rad_s(PAPER_WHEEL_RPM)
