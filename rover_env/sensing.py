"""What the rover's sensors report: noise and delay on the observation, from the env's RNG.

A real rover does not measure its slip. It estimates the body velocity by visual odometry (VO:
camera frames matched every few tenths of a second, so the estimate is noisy and late), compares
it with the wheel odometry to get each wheel's slip ratio and slip angle, and reads gravity and
the angular rate from an IMU (small white noise, no delay). :class:`Sensors` turns the exact
simulator values into such estimates:

* VO quantities (body linear velocity, slip ratios, slip angles) are delayed by
  ``odometry_delay_s`` (a whole number of control periods) and get white Gaussian noise;
* the gravity direction and the angular rate get white Gaussian noise (the gravity vector is
  renormalized);
* the steering angles, the wheel speeds (encoders) and the goal (the rover's own map) are exact.

All noise is drawn from the generator the env passes (its ``np_random``), so a seed gives the
same noisy episode. The exact values stay in the env's ``info``.
"""

from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from .validation import bounded, non_negative

__all__ = ["SensorNoise", "Sensors", "SENSOR_PRESETS", "MAX_ODOMETRY_DELAY_S"]

#: Longest visual-odometry delay [s].
MAX_ODOMETRY_DELAY_S = 5.0


@dataclasses.dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the sensor noise and the visual-odometry delay (all >= 0).

    Attributes:
        velocity_std_m_s: VO body velocity, each axis [m/s].
        slip_ratio_std: slip ratio estimate, each wheel [-].
        slip_angle_std_rad: slip angle estimate, each wheel [rad].
        odometry_delay_s: age of the VO quantities [s], at most ``MAX_ODOMETRY_DELAY_S``.
        gravity_std: IMU gravity direction, each component of the unit vector [-].
        angular_rate_std_rad_s: gyro, each axis [rad/s].
        height_scan_std_m: each point of the height scan, when the env has one
            (:mod:`rover_env.height_scan`) [m].
    """

    velocity_std_m_s: float = 0.0
    slip_ratio_std: float = 0.0
    slip_angle_std_rad: float = 0.0
    odometry_delay_s: float = 0.0
    gravity_std: float = 0.0
    angular_rate_std_rad_s: float = 0.0
    height_scan_std_m: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "odometry_delay_s":
                value = bounded(f.name, value, 0.0, MAX_ODOMETRY_DELAY_S, " s")
            else:
                value = non_negative(f.name, value)
            object.__setattr__(self, f.name, value)

    def scaled(self, factor: float) -> SensorNoise:
        """Every standard deviation and the delay times ``factor`` (>= 0): ``0`` is ideal
        sensing, ``2`` applied to ``realistic`` is the ``strong`` preset. For sweeps of the
        noise a policy meets (``train.evaluate --sensing-noise-scale``)."""
        factor = non_negative("factor", factor)
        return SensorNoise(**{f.name: factor * getattr(self, f.name)
                              for f in dataclasses.fields(self)})

    @property
    def ideal(self) -> bool:
        return all(getattr(self, f.name) == 0.0 for f in dataclasses.fields(self))


#: ``ideal``: the simulator's exact values. ``realistic``: a VO rover of this size at 0.1 m/s
#: (VO velocity good to about 5% of the travel speed, updated at about 3 Hz, i.e. 0.3 s old; slip
#: ratio to +-0.05 and slip angle to +-2 deg; a MEMS IMU). ``strong``: twice the noise and the
#: delay (poor texture, fewer features), for the held-out condition. The height scan's noise:
#: 1 cm (strong: 2 cm) per point, a stereo elevation map's error at 1-2 m range.
SENSOR_PRESETS: dict[str, SensorNoise] = {
    "ideal": SensorNoise(),
    "realistic": SensorNoise(velocity_std_m_s=0.005, slip_ratio_std=0.05,
                             slip_angle_std_rad=math.radians(2.0), odometry_delay_s=0.3,
                             gravity_std=0.005, angular_rate_std_rad_s=0.002,
                             height_scan_std_m=0.01),
    "strong": SensorNoise(velocity_std_m_s=0.01, slip_ratio_std=0.1,
                          slip_angle_std_rad=math.radians(4.0), odometry_delay_s=0.6,
                          gravity_std=0.01, angular_rate_std_rad_s=0.004,
                          height_scan_std_m=0.02),
}


class Sensors:
    """Noisy, delayed estimates of the exact observation quantities (module docstring)."""

    def __init__(self, noise: SensorNoise, control_period_s: float) -> None:
        self.noise = noise
        self.delay_steps = int(round(noise.odometry_delay_s / control_period_s))
        self._odometry: collections.deque = collections.deque(maxlen=self.delay_steps + 1)

    def reset(self, velocity_body_m_s, slip_ratio, slip_angle_rad) -> None:
        """Start of an episode: the delay line holds the first reading (the rover at rest)."""
        self._odometry.clear()
        first = (np.array(velocity_body_m_s, dtype=float), np.array(slip_ratio, dtype=float),
                 np.array(slip_angle_rad, dtype=float))
        for _ in range(self.delay_steps + 1):
            self._odometry.append(first)

    def read(self, rng: np.random.Generator, gravity_body, velocity_body_m_s,
             angular_velocity_body_rad_s, slip_ratio, slip_angle_rad):
        """``(gravity, velocity, angular_velocity, slip_ratio, slip_angle)`` as estimated.

        The exact values of this control step enter the VO delay line; what comes out is the
        reading ``delay_steps`` steps old, plus noise. Draws nothing when the noise is ideal.
        """
        n = self.noise
        self._odometry.append((np.array(velocity_body_m_s, dtype=float),
                               np.array(slip_ratio, dtype=float),
                               np.array(slip_angle_rad, dtype=float)))
        v, s, b = self._odometry[0]
        g = np.asarray(gravity_body, dtype=float)
        w = np.asarray(angular_velocity_body_rad_s, dtype=float)
        if n.ideal:
            return g.copy(), v.copy(), w.copy(), s.copy(), b.copy()
        g = g + rng.normal(0.0, n.gravity_std, 3)
        g = g / max(float(np.linalg.norm(g)), 1e-9)
        w = w + rng.normal(0.0, n.angular_rate_std_rad_s, 3)
        v = v + rng.normal(0.0, n.velocity_std_m_s, 3)
        s = np.clip(s + rng.normal(0.0, n.slip_ratio_std, s.shape), -1.0, 1.0)
        b = np.clip(b + rng.normal(0.0, n.slip_angle_std_rad, b.shape), -math.pi / 2,
                    math.pi / 2)
        return g, v, w, s, b
