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


@pytest.mark.parametrize("condition", ["randomized", "hard"])
def test_the_vector_backend_plans_as_the_sequential_one(condition):
    """The 16 candidates in clones of the env (one batched physics step for all) score as in
    the env's own simulator: the same actions, the same rollout cost."""
    env = RoverSlopeTraverseEnv(condition=condition)
    try:
        runs = {}
        for backend in ("sequential", "vector"):
            planner = PrivilegedPlanner(env, horizon_steps=6, replan_steps=3, backend=backend)
            obs, _ = env.reset(seed=11)
            actions = []
            for k in range(7):
                action, _ = planner.predict(obs, episode_start=np.array([k == 0]))
                actions.append(action)
                obs, *_ = env.step(action)
            runs[backend] = (np.array(actions), planner.rollout_steps)
            if backend == "vector":
                assert planner._clones.clones.num_envs == 16
                planner.close()
                assert planner._clones.clones is None
        np.testing.assert_array_equal(runs["sequential"][0], runs["vector"][0])
        assert runs["sequential"][1] == runs["vector"][1] > 0
    finally:
        env.close()


def test_an_episode_the_clones_cannot_replay_is_planned_sequentially():
    """After a reset without a seed the episode is not the one of the env's seed: no clones,
    the candidates run in the env's own simulator, with the sequential backend's action."""
    env = RoverSlopeTraverseEnv(randomize=True)
    try:
        actions = []
        for backend in ("sequential", "vector"):
            env.reset(seed=3)
            obs, _ = env.reset()  # the second episode of seed 3's generator
            planner = PrivilegedPlanner(env, horizon_steps=3, replan_steps=3, backend=backend)
            action, _ = planner.predict(obs, episode_start=np.array([True]))
            assert planner._clones.clones is None
            actions.append(action)
        np.testing.assert_array_equal(*actions)
    finally:
        env.close()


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
    with pytest.raises(ValueError, match="backend='ray' is invalid"):
        PrivilegedPlanner(RoverSlopeTraverseEnv(), backend="ray")
