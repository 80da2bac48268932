"""The privileged planner: its rollouts leave no trace in the env, and it plans sensibly."""

from __future__ import annotations

import numpy as np
import pytest

from agents.planner import PrivilegedPlanner
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv


def test_rollouts_restore_the_simulator_exactly():
    """Stepping with the planner's action after its rollouts gives the same trajectory as
    stepping with that action in a twin env that never planned."""
    planned, twin = RoverSlopeTraverseEnv(), RoverSlopeTraverseEnv()
    try:
        obs, _ = planned.reset(seed=4)
        twin.reset(seed=4)
        planner = PrivilegedPlanner(planned, crab_deg=(0.0, 20.0), horizon_steps=3,
                                    replan_steps=2)
        for k in range(6):
            action, _ = planner.predict(obs, episode_start=np.array([k == 0]))
            obs, reward, *_ , info = planned.step(action)
            obs_twin, reward_twin, *_ , info_twin = twin.step(action)
            np.testing.assert_array_equal(obs, obs_twin)
            assert reward == reward_twin and info["energy_j"] == info_twin["energy_j"]
            assert info["time_s"] == info_twin["time_s"]
    finally:
        planned.close()
        twin.close()


def test_planner_crabs_uphill_on_the_nominal_slope():
    env = RoverSlopeTraverseEnv()
    try:
        obs, _ = env.reset(seed=0)
        planner = PrivilegedPlanner(env, horizon_steps=10, replan_steps=10)
        action, _ = planner.predict(obs, episode_start=np.array([True]))
        crab, speed = planner._plan
        assert crab > 0.0  # steering uphill against the slide
        assert action.shape == (8,) and np.all(np.abs(action) <= 1.0)
    finally:
        env.close()
    with pytest.raises(ValueError, match="horizon_steps"):
        PrivilegedPlanner(RoverSlopeTraverseEnv(), horizon_steps=0)
