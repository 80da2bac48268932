"""The shipped policy loads with its statistics and drives the nominal condition."""

from __future__ import annotations

import gymnasium as gym

from agents import make_agent
from agents.rollout import run_episode
from rover_env import ENV_ID


def test_shipped_policy_reaches_the_goal_on_the_nominal_condition():
    env = gym.make(ENV_ID, condition="nominal")
    try:
        agent = make_agent("shipped", env)
        out = run_episode(agent, env, seed=0)
        again = run_episode(agent, env, seed=0)
    finally:
        env.close()
    assert out["success"] and out["termination_reason"] == "goal_reached"
    assert out["return"] == again["return"]  # deterministic actions, seeded condition


def test_shipped_policy_actions_are_reproducible_across_loads():
    """Two independent loads give bit-identical actions on the same (hard, realistic-sensing)
    episode, and so does the same agent replaying it after another episode: the model, its
    statistics and the history/base state restart with the episode."""
    import numpy as np

    from agents.registry import shipped_model_path
    from agents.sb3_policy import load_policy

    SHIPPED_MODEL = shipped_model_path()
    env = gym.make(ENV_ID, condition="hard")
    runs = []
    reused = load_policy(SHIPPED_MODEL)
    try:
        for agent, seed in ((load_policy(SHIPPED_MODEL), 11), (reused, 12), (reused, 11)):
            obs, _ = env.reset(seed=seed)
            start, actions = np.array([True]), []
            for _ in range(40):
                action, _ = agent.predict(obs, episode_start=start, deterministic=True)
                start = np.array([False])
                assert np.all(np.isfinite(action)) and np.all(np.abs(action) <= 1.0)
                actions.append(action)
                obs, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    break
            runs.append(np.array(actions))
    finally:
        env.close()
    assert runs[0].shape == runs[2].shape and len(runs[0]) > 10
    np.testing.assert_array_equal(runs[0], runs[2])
    assert not np.array_equal(runs[0][:10], runs[1][:10])  # another episode, other actions
    assert np.ptp(runs[0], axis=0).max() > 0.01  # it acts, not a constant output
