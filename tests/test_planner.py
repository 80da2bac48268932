"""The privileged planner: its rollouts leave no trace in the env, and it plans sensibly."""

from __future__ import annotations

import numpy as np
import pytest

from agents.candidates import CloneRollouts, rollout_sequential
from agents.planner import PrivilegedPlanner
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv


@pytest.mark.parametrize("backend", ["sequential", "vector"])
def test_rollouts_restore_the_simulator_exactly(backend):
    """Stepping with the planner's action after its rollouts gives the same trajectory as
    stepping with that action in a twin env that never planned (sequential: the rollouts ran
    in the env's own simulator and were undone; vector: they ran in clones)."""
    planned, twin = RoverSlopeTraverseEnv(), RoverSlopeTraverseEnv()
    try:
        obs, _ = planned.reset(seed=4)
        twin.reset(seed=4)
        planner = PrivilegedPlanner(planned, crab_deg=(0.0, 20.0), horizon_steps=3,
                                    replan_steps=2, backend=backend)
        for k in range(6):
            action, _ = planner.predict(obs, episode_start=np.array([k == 0]))
            obs, reward, *_ , info = planned.step(action)
            obs_twin, reward_twin, *_ , info_twin = twin.step(action)
            np.testing.assert_array_equal(obs, obs_twin)
            assert reward == reward_twin and info["energy_j"] == info_twin["energy_j"]
            assert info["time_s"] == info_twin["time_s"]
        assert planner.rollout_steps > 0
        planner.close()
    finally:
        planned.close()
        twin.close()


@pytest.mark.parametrize("condition, kwargs", [("randomized", {}), ("hard", {}),
                                               ("nominal", {"deformable_terrain": True})])
def test_the_vector_backend_plans_as_the_sequential_one(condition, kwargs):
    """The 16 candidates in clones of the env (one batched physics step for all) score as in
    the env's own simulator: the same actions, the same rollout cost (with ruts too: the clones
    get the env's ruts, or fresh soil, before every batch)."""
    env = RoverSlopeTraverseEnv(condition=condition, **kwargs)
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


def test_clone_rollouts_start_every_batch_from_the_env_state_ruts_included():
    """On deformable terrain a batch in clones that earlier batches rutted rolls out from the
    env's soil (fresh here), as the sequential rollouts in the env's own simulator do."""
    env = RoverSlopeTraverseEnv(deformable_terrain=True)
    clones = CloneRollouts(env, 4)
    try:
        env.reset(seed=2)
        planner = PrivilegedPlanner(env, backend="sequential")
        candidates = planner.candidates[::4]
        assert clones.ready(1)
        first = clones.rollout(candidates, 8, planner._commands, planner._ended_at)
        again = clones.rollout(candidates, 8, planner._commands, planner._ended_at)
        snapshot = env.sim.save_state()
        in_env = rollout_sequential(env, candidates, 8, planner._commands, planner._ended_at,
                                    snapshot)
        env.sim.remove_state(snapshot)
        assert first == again == in_env
        assert len(first) == 4 and all(len(r.slips) == 8 for r in first)
    finally:
        clones.close()
        env.close()
