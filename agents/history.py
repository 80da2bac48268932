"""A policy without a base controller that sees the last steps' slip and velocity estimates.

The from-scratch counterpart of :mod:`agents.residual`'s ``history_steps``: the network's
action is the env action, and its observation is the env observation followed by the previous
``history_steps`` control steps' :data:`~agents.residual.HISTORY_BLOCKS` (14 values each, oldest
first), so that a memoryless MLP can estimate how slip and velocity evolve (soil, slope)
without a recurrent policy. :class:`HistoryObservationWrapper` is the training env's wrapper,
:class:`HistoryAgent` the trained model as an agent of the plain env; both build the
observation with the same :class:`~agents.residual.PolicyObservation`.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .residual import PolicyObservation

__all__ = ["HistoryAgent", "HistoryObservationWrapper"]


class HistoryObservationWrapper(gym.Wrapper):
    """The env with its observation extended by the previous ``history_steps`` steps' slip and
    velocity estimates (the action is unchanged)."""

    def __init__(self, env: gym.Env, history_steps: int = 4) -> None:
        super().__init__(env)
        self.observation_builder = PolicyObservation(None, env.observation_space.shape[0],
                                                     history_steps=history_steps)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self.observation_builder.size,),
                                            np.float32)

    def _observe(self, obs, start: bool) -> np.ndarray:
        net_obs, _ = self.observation_builder(obs, np.array([start]))
        return net_obs[0].astype(np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._observe(obs, True), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._observe(obs, False), reward, terminated, truncated, info


class HistoryAgent:
    """A model trained through :class:`HistoryObservationWrapper` as an agent of the plain env
    (SB3 ``predict()``), with the same observation."""

    def __init__(self, policy, history_steps: int = 4, name: str = "history",
                 obs_size: int = 28) -> None:
        self.policy = policy
        self.observation_builder = PolicyObservation(None, obs_size, history_steps=history_steps)
        self.name = name

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float64)
        net_obs, _ = self.observation_builder(obs, episode_start)
        action, state = self.policy.predict(net_obs, state=state, episode_start=episode_start,
                                            deterministic=deterministic)
        action = np.asarray(action, dtype=np.float32).reshape(net_obs.shape[0], -1)
        return (action if obs.ndim == 2 else action[0]), state
