"""The rough (undulating) slope: geometry and its use by the env."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv
from rover_env.terrain import SlopeTerrain
from rover_env.undulating_terrain import UndulatingSlopeTerrain


def test_normal_is_the_gradient_and_the_local_slope_swings():
    t = UndulatingSlopeTerrain(math.radians(10), math.radians(5), wavelength_m=1.5, phase_rad=0.3)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-2, 5, 50), rng.uniform(-1, 1, 50)
    eps = 1e-6
    dz_dx = (t.height_m(x + eps, y) - t.height_m(x - eps, y)) / (2 * eps)
    dz_dy = (t.height_m(x, y + eps) - t.height_m(x, y - eps)) / (2 * eps)
    n = np.stack([-dz_dx, -dz_dy, np.ones_like(x)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    np.testing.assert_allclose(t.normal(x, y), n, atol=1e-8)
    h, n2 = t.height_and_normal(x, y)
    np.testing.assert_allclose(n2, n, atol=1e-8)
    local = np.degrees(t.local_slope_rad(np.linspace(0, 3, 301)))
    assert 4.9 < local.min() < 5.2 and 14.7 < local.max() < 15.2  # atan(tan 10 +- tan 5)
    # on the contour line it passes through the mean slope; the slope frame is the mean plane's
    assert np.all(t.height_m(np.linspace(0, 3, 7), 0.0) == 0.0)
    np.testing.assert_allclose(t.uphill, SlopeTerrain(math.radians(10)).uphill)


@pytest.mark.parametrize("kwargs", [{"undulation_rad": -0.1}, {"undulation_rad": math.radians(31)},
                                    {"wavelength_m": 0.0}, {"phase_rad": math.nan}])
def test_bad_arguments(kwargs):
    args = {"slope_rad": math.radians(10), "undulation_rad": math.radians(5), **kwargs}
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        UndulatingSlopeTerrain(**args)


def test_env_rough_slope_is_drawn_per_episode_and_deterministic():
    env = RoverSlopeTraverseEnv(randomize=True, slope_undulation_deg=5.0)
    try:
        phases = []
        for seed in (0, 1, 0):
            env.reset(seed=seed)
            assert isinstance(env.sim.terrain, UndulatingSlopeTerrain)
            phases.append(env.sim.terrain.phase_rad)
        assert phases[0] == phases[2] != phases[1]
        n_bodies = __import__("pybullet").getNumBodies(physicsClientId=env.sim.client_id)
        for seed in range(5):
            env.reset(seed=seed)
        assert __import__("pybullet").getNumBodies(physicsClientId=env.sim.client_id) == n_bodies
    finally:
        env.close()
    with pytest.raises(ValueError, match="slope_undulation_deg"):
        RoverSlopeTraverseEnv(slope_undulation_deg=40.0)
