"""The physics options of round 2 reach the env: paddles (grousers) and slip-sinkage."""

from __future__ import annotations

import numpy as np
import pytest

from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

ACTION_STRAIGHT = np.array([0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5], np.float32)


def test_paddles_reach_the_soil_model_and_raise_the_speed():
    speeds = {}
    for height, count in ((0.0, 0), (0.01, 16)):
        env = RoverSlopeTraverseEnv(slope_deg=0.0, grouser_height_m=height, grouser_count=count)
        try:
            env.reset(seed=0)
            assert env.sim.wheel.grouser_height_m == height
            assert env.sim.wheel.grouser_count == count
            for _ in range(60):
                _, _, terminated, truncated, info = env.step(ACTION_STRAIGHT)
                assert not (terminated or truncated)
            speeds[height] = env.sim.slope_frame()["x_m"] / env.sim.time_s
        finally:
            env.close()
    # the paddles shear the soil at their tips: less slip, faster travel at the same wheel speed
    assert speeds[0.01] > 1.05 * speeds[0.0]


@pytest.mark.parametrize("kwargs, field", [
    ({"grouser_height_m": -0.01}, "grouser_height_m"),
    ({"grouser_height_m": 0.01}, "grouser_count"),
    ({"grouser_height_m": 0.01, "grouser_count": 1.5}, "grouser_count"),
    ({"n1_range": (0.2, 0.1)}, "n1_range"),
    ({"n1_range": (0.0, 2.5)}, "n1_range"),
    ({"n1_range": 0.3}, "n1_range"),
])
def test_bad_physics_options_name_the_argument(kwargs, field):
    with pytest.raises(ValueError, match=field):
        RoverSlopeTraverseEnv(**kwargs)


def test_n1_range_is_drawn_per_episode_and_deterministic():
    env = RoverSlopeTraverseEnv(randomize=True, n1_range=(0.0, 0.7))
    other = RoverSlopeTraverseEnv(randomize=True, n1_range=(0.0, 0.7))
    try:
        n1 = []
        for seed in range(5):
            env.reset(seed=seed)
            other.reset(seed=seed)
            assert env.task.episode.soil == other.task.episode.soil
            n1.append(env.task.episode.soil.n1)
        assert all(0.0 <= v <= 0.7 for v in n1) and len(set(n1)) == 5
        # the nominal condition keeps the soil's own n1
        assert RoverSlopeTraverseEnv(n1_range=(0.0, 0.7)).task.episode.soil.n1 == 0.0
    finally:
        env.close()
        other.close()


def test_slip_sinkage_soil_digs_in_when_the_wheels_spin():
    """Full wheel speed up a steep slope on the slip-sinkage preset: the wheels slip and sink
    far deeper than on the Table-1 soil."""
    sinkage = {}
    for soil in ("ishigami_lunar_simulant", "ishigami_lunar_simulant_slip_sinkage"):
        env = RoverSlopeTraverseEnv(slope_deg=20.0, soil=soil)
        try:
            env.reset(seed=0)
            action = np.array([1, 1, 1, 1, 1, 1, 1, 1], np.float32)  # steer 45 deg uphill
            z = []
            for _ in range(40):
                _, _, terminated, truncated, info = env.step(action)
                z.append(env.sim.telemetry.sinkage_m.mean())
                if terminated or truncated:
                    break
            sinkage[soil] = max(z)
        finally:
            env.close()
    assert sinkage["ishigami_lunar_simulant_slip_sinkage"] > 1.5 * sinkage["ishigami_lunar_simulant"]


def test_sim_config_reaches_the_simulation():
    from rover_env.sim import SimConfig

    env = RoverSlopeTraverseEnv(sim_config={"soil_damping_n_s_m": 450.0})
    try:
        env.reset(seed=0)
        assert env.sim.config.soil_damping_n_s_m == 450.0
        assert env.sim.config.physics_dt_s == env.config.sim.physics_dt_s
    finally:
        env.close()
    mars = RoverSlopeTraverseEnv(sim_config=SimConfig(gravity_m_s2=3.71))
    assert mars.config.sim.gravity_m_s2 == 3.71
    for bad, match in (({"nope": 1.0}, "unknown fields"), ({"soil_damping_n_s_m": -1.0}, "sim_config"),
                       ({"physics_dt_s": 0.001}, "differs"), ("fast", "sim_config")):
        with pytest.raises(ValueError, match=match):
            RoverSlopeTraverseEnv(sim_config=bad)
