"""The residual policy's observation and action: the training wrapper and the evaluation agent
build the same network observation and the same env action."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from policy_stubs import RecordingNetwork

import rover_env  # noqa: F401
from agents.residual import (
    HISTORY_BLOCKS,
    ResidualActionWrapper,
    ResidualAgent,
    combine,
)

KWARGS = dict(randomize=True, sensing="realistic")
OPTIONS = dict(scale=[0.5, 1.0], observe_base=True, history_steps=4)


def _drive(agent, env, seed: int, steps: int) -> list[tuple[float, float]]:
    """(x, y) after each of ``steps`` control steps of ``agent`` from ``env.reset(seed)``."""
    obs, _ = env.reset(seed=seed)
    start, xy = np.array([True]), []
    for _ in range(steps):
        action, _ = agent.predict(obs, episode_start=start)
        start = np.array([False])
        obs, _, _, _, info = env.step(action)
        xy.append((info["x_m"], info["y_m"]))
    return xy


def test_wrapper_and_agent_see_and_do_the_same():
    wrapped = ResidualActionWrapper(gym.make("rover_env:RoverSlopeTraverse-v1", **KWARGS),
                                    **OPTIONS)
    plain = gym.make("rover_env:RoverSlopeTraverse-v1", **KWARGS)
    try:
        assert wrapped.observation_space.shape == (28 + 10 + 4 * 14,)
        assert sum(rover_env.envs.slope_traverse.OBSERVATION_LAYOUT[b][1]
                   - rover_env.envs.slope_traverse.OBSERVATION_LAYOUT[b][0]
                   for b in HISTORY_BLOCKS) == 14
        rng = np.random.default_rng(0)
        obs, _ = wrapped.reset(seed=3)
        train_obs, infos_w = [obs], []
        for _ in range(30):
            obs, _, _, _, info = wrapped.step(rng.uniform(-1, 1, 8))
            train_obs.append(obs)
            infos_w.append(info["x_m"])
        agent = ResidualAgent(RecordingNetwork(0), **OPTIONS)
        infos_p = [x for x, _ in _drive(agent, plain, seed=3, steps=30)]
        for a, b in zip(train_obs, agent.residual_policy.seen):
            np.testing.assert_array_equal(a, b)
        assert infos_w == infos_p  # same residuals -> same env actions -> same trajectory
    finally:
        wrapped.close()
        plain.close()


def test_history_restarts_with_the_episode():
    env = ResidualActionWrapper(gym.make("rover_env:RoverSlopeTraverse-v1"), history_steps=2)
    try:
        obs, _ = env.reset(seed=0)
        history = obs[28:].reshape(2, 14)
        np.testing.assert_array_equal(history[0], history[1])  # filled with the first frame
        for _ in range(5):
            obs, *_ = env.step(np.zeros(8))
        assert not np.array_equal(obs[28:42], obs[42:56])
        obs, _ = env.reset(seed=1)
        history = obs[28:].reshape(2, 14)
        np.testing.assert_array_equal(history[0], history[1])
    finally:
        env.close()


def test_scale_per_dimension_and_bad_options():
    base = np.zeros(8)
    residual = np.ones(8)
    np.testing.assert_allclose(combine(base, residual, [0.5, 1.0]), [0.5] * 4 + [1.0] * 4)
    np.testing.assert_allclose(combine(base, residual, 0.3), [0.3] * 8, rtol=1e-6)
    env = gym.make("rover_env:RoverSlopeTraverse-v1")
    try:
        with pytest.raises(ValueError, match="scale=.*is invalid"):
            ResidualActionWrapper(env, scale=[0.5, 3.0])
        with pytest.raises(ValueError, match="scale=.*is invalid"):
            ResidualActionWrapper(env, scale=[0.1, 0.2, 0.3])
        with pytest.raises(ValueError, match="history_steps=.*is invalid"):
            ResidualActionWrapper(env, history_steps=-1)
        with pytest.raises(ValueError, match="observe_base=.*is invalid"):
            ResidualActionWrapper(env, observe_base="yes")
    finally:
        env.close()


class ZeroNetwork:
    """A stand-in network that never corrects its base."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros((np.asarray(obs).reshape(-1, np.asarray(obs).shape[-1]).shape[0], 8)), state


def test_path_planner_base_on_the_traverse():
    """A residual on the path follower: the wrapper and the agent (which plans in the env it is
    given) drive the same trajectory, and a zero residual drives the path follower's own."""
    from agents.registry import make_agent

    kwargs = dict(condition="traverse-hard")
    options = dict(base="path_planner", **OPTIONS)
    wrapped = ResidualActionWrapper(gym.make("rover_env:RoverTraverse-v1", **kwargs), **options)
    plain = gym.make("rover_env:RoverTraverse-v1", **kwargs)
    try:
        n_obs = plain.observation_space.shape[0]
        assert n_obs == 28 + 81  # the traverse observes its height scan
        assert wrapped.observation_space.shape == (n_obs + 10 + 4 * 14,)
        rng = np.random.default_rng(0)
        obs, _ = wrapped.reset(seed=5)
        train_obs, x_wrapped = [obs], []
        for _ in range(25):
            obs, _, _, _, info = wrapped.step(rng.uniform(-1, 1, 8))
            train_obs.append(obs)
            x_wrapped.append(info["x_m"])
        agent = ResidualAgent(RecordingNetwork(0), env=plain, **options)
        x_plain = [x for x, _ in _drive(agent, plain, seed=5, steps=25)]
        for a, b in zip(train_obs, agent.residual_policy.seen):
            np.testing.assert_array_equal(a, b)
        assert x_wrapped == x_plain

        zero = ResidualAgent(ZeroNetwork(), env=plain, **options)
        follower = make_agent("path_planner", plain)
        assert _drive(zero, plain, seed=6, steps=25) == _drive(follower, plain, seed=6, steps=25)
        with pytest.raises(ValueError, match="path_planner.*needs the env"):
            ResidualAgent(ZeroNetwork(), **options)
        with pytest.raises(ValueError, match="drives one env"):
            follower.predict(np.zeros((2, n_obs)))
    finally:
        wrapped.close()
        plain.close()
