"""The from-scratch history policy (agents.history): the training wrapper and the evaluation
agent build the same observation, and a trained run loads as a HistoryAgent."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from policy_stubs import RecordingNetwork

import rover_env  # noqa: F401
from agents.history import HistoryAgent, HistoryObservationWrapper
from agents.residual import _HISTORY_INDEX, PolicyObservation

KWARGS = dict(randomize=True, sensing="realistic")


def test_wrapper_and_agent_see_and_do_the_same():
    wrapped = HistoryObservationWrapper(gym.make("rover_env:RoverSlopeTraverse-v1", **KWARGS),
                                        history_steps=3)
    plain = gym.make("rover_env:RoverSlopeTraverse-v1", **KWARGS)
    try:
        assert wrapped.observation_space.shape == (28 + 3 * 14,)
        assert wrapped.action_space == plain.action_space  # no base: the action is the env's
        net = RecordingNetwork(0)
        obs, _ = wrapped.reset(seed=5)
        train_obs, x_w = [obs], []
        for _ in range(25):
            action, _ = net.predict(obs)
            obs, _, _, _, info = wrapped.step(action[0].astype(np.float32))  # as SB3 gives
            train_obs.append(obs)
            x_w.append(info["x_m"])
        agent = HistoryAgent(RecordingNetwork(0), history_steps=3)
        obs, _ = plain.reset(seed=5)
        start, x_p = np.array([True]), []
        for _ in range(25):
            action, _ = agent.predict(obs, episode_start=start)
            start = np.array([False])
            assert action.shape == (8,)
            obs, _, _, _, info = plain.step(action)
            x_p.append(info["x_m"])
        for a, b in zip(train_obs, agent.policy.seen):
            np.testing.assert_array_equal(a, b)
        assert x_w == x_p
        # the history is the previous steps' frames: the newest history frame of step k is
        # the slip/velocity block of step k - 1's env observation, the oldest that of k - 3
        np.testing.assert_array_equal(train_obs[10][-14:], train_obs[9][_HISTORY_INDEX])
        np.testing.assert_array_equal(train_obs[10][28:42], train_obs[7][_HISTORY_INDEX])
        assert not np.array_equal(train_obs[10][-14:], train_obs[10][_HISTORY_INDEX])
    finally:
        wrapped.close()
        plain.close()


def test_observe_base_needs_a_base():
    with pytest.raises(ValueError, match="observe_base=True is invalid without a base"):
        PolicyObservation(None, 28, observe_base=True)
    with pytest.raises(ValueError, match="history_steps=-1 is invalid"):
        PolicyObservation(None, 28, history_steps=-1)


def test_trained_history_run_loads_as_history_agent(tmp_path):
    from agents.sb3_policy import load_policy
    from train import train

    train.main(["--algo", "ppo", "--hyperparams", "train/hyperparams/archive/ppo_scratch_v2.yml",
                "--seed", "2", "--total-timesteps", "64", "--n-envs", "1", "--eval-freq",
                "10000", "--out", str(tmp_path), "--run-name", "hist", "--no-progress-bar"])
    agent = load_policy(tmp_path / "hist" / "model.zip")
    assert isinstance(agent, HistoryAgent) and agent.observation_builder.history_steps == 4
    env = gym.make("rover_env:RoverSlopeTraverse-v1", **KWARGS)
    try:
        actions = []
        for _ in range(2):  # the same episode twice: the same actions (history restarts)
            obs, _ = env.reset(seed=7)
            start, run = np.array([True]), []
            for _ in range(5):
                action, _ = agent.predict(obs, episode_start=start)
                start = np.array([False])
                run.append(action)
                obs, *_ = env.step(action)
            actions.append(np.array(run))
        np.testing.assert_array_equal(actions[0], actions[1])
    finally:
        env.close()
