"""Sensor noise and visual-odometry delay on the observation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.envs.slope_traverse import OBSERVATION_LAYOUT, RoverSlopeTraverseEnv
from rover_env.sensing import SENSOR_PRESETS, SensorNoise, Sensors

DRIVE = np.array([0.1, 0.1, 0.1, 0.1, 0.5, 0.5, 0.5, 0.5], np.float32)


def _episode(sensing, seed=3, steps=40):
    env = RoverSlopeTraverseEnv(sensing=sensing)
    try:
        obs, info = env.reset(seed=seed)
        rows = [(obs, info)]
        for _ in range(steps):
            obs, _, _, _, info = env.step(DRIVE)
            rows.append((obs, info))
        return rows
    finally:
        env.close()


def _block(obs, name):
    lo, hi = OBSERVATION_LAYOUT[name]
    return obs[lo:hi]


def test_ideal_sensing_observes_the_exact_values():
    for obs, info in _episode("ideal"):
        np.testing.assert_allclose(_block(obs, "slip_angle_rad"), info["slip_angle_rad"],
                                   atol=1e-6)
        np.testing.assert_allclose(_block(obs, "linear_velocity_body_m_s"),
                                   info["velocity_body_m_s"], atol=1e-6)


def test_realistic_sensing_is_noisy_delayed_and_deterministic():
    rows = _episode("realistic")
    again = _episode("realistic")
    for (a, _), (b, _) in zip(rows, again):
        np.testing.assert_array_equal(a, b)  # same seed, same noise
    delay = round(SENSOR_PRESETS["realistic"].odometry_delay_s / 0.1)
    assert delay == 3
    # the observed velocity follows the exact one `delay` steps later, within the noise
    obs_v = np.array([_block(o, "linear_velocity_body_m_s")[0] for o, _ in rows])
    true_v = np.array([i["velocity_body_m_s"][0] for _, i in rows])
    err_delayed = obs_v[delay + 5:] - true_v[5:-delay]
    assert abs(err_delayed.mean()) < 0.003 and 0.003 < err_delayed.std() < 0.008
    # the slip angle estimate is noisy (2 deg) around the exact one
    obs_b = np.array([_block(o, "slip_angle_rad") for o, _ in rows])[delay + 5:]
    true_b = np.array([i["slip_angle_rad"] for _, i in rows])[5:-delay]
    assert np.degrees((obs_b - true_b).std()) == pytest.approx(2.0, rel=0.3)
    # gravity stays a unit vector
    for o, _ in rows:
        assert np.linalg.norm(_block(o, "gravity_body")) == pytest.approx(1.0, abs=1e-5)


def test_sensors_delay_line():
    s = Sensors(SensorNoise(odometry_delay_s=0.2), control_period_s=0.1)
    rng = np.random.default_rng(0)
    s.reset(np.zeros(3), np.zeros(4), np.zeros(4))
    seen = []
    for k in range(1, 6):
        _, v, _, _, _ = s.read(rng, np.array([0, 0, -1.0]), np.full(3, float(k)), np.zeros(3),
                               np.zeros(4), np.zeros(4))
        seen.append(v[0])
    assert seen == [0.0, 0.0, 1.0, 2.0, 3.0]


@pytest.mark.parametrize("kwargs, field", [
    ({"velocity_std_m_s": -0.1}, "velocity_std_m_s"),
    ({"odometry_delay_s": math.inf}, "odometry_delay_s"),
    ({"odometry_delay_s": 10.0}, "odometry_delay_s"),
    ({"gravity_std": "x"}, "gravity_std"),
])
def test_bad_noise_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SensorNoise(**kwargs)


def test_bad_sensing_argument():
    with pytest.raises(ValueError, match="sensing"):
        RoverSlopeTraverseEnv(sensing="perfect")


def test_scaled_noise_spans_ideal_to_strong():
    realistic = SENSOR_PRESETS["realistic"]
    assert realistic.scaled(0.0).ideal
    assert realistic.scaled(1.0) == realistic
    assert realistic.scaled(2.0) == SENSOR_PRESETS["strong"]
    with pytest.raises(ValueError, match="factor=-0.5 is invalid"):
        realistic.scaled(-0.5)
    with pytest.raises(ValueError, match="odometry_delay_s=6.0 is invalid"):
        realistic.scaled(20.0)
