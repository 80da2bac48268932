"""Residual policies: a learned correction on top of the classical controller.

``action = clip(base(obs) + scale * residual, -1, 1)``, with the base the
:class:`~agents.closed_loop.SlipCompensatingController`. Training sees the env through
:class:`ResidualActionWrapper` (its action is the residual); the trained model is turned back
into an agent of the plain env by :class:`ResidualAgent`, which adds the same base action.
Starting from the controller, the policy explores around a behaviour that already crosses most
slopes, instead of first having to learn to drive at all (residual policy learning, Silver et
al. 2018; Johannink et al. 2019).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rover_env.action_scaling import ActionScaling

from .closed_loop import SlipCompensatingController

__all__ = ["ResidualActionWrapper", "ResidualAgent", "combine", "make_base"]

BASES = {"closed_loop": SlipCompensatingController}


def make_base(name: str, scaling: ActionScaling | None = None):
    """The base controller ``name`` for an env of the given action scaling (default: the env's
    default scaling)."""
    if name not in BASES:
        raise ValueError(f"base={name!r} is invalid: must be one of {sorted(BASES)}")
    return BASES[name](scaling=scaling)


def combine(base_action, residual, scale: float) -> np.ndarray:
    """The env action: ``clip(base + scale * clip(residual, -1, 1), -1, 1)``."""
    residual = np.clip(np.asarray(residual, dtype=np.float64), -1.0, 1.0)
    return np.clip(base_action + scale * residual, -1.0, 1.0).astype(np.float32)


def _check_scale(scale: float) -> float:
    if not (np.isfinite(scale) and 0.0 < scale <= 2.0):
        raise ValueError(f"scale={scale!r} is invalid: must be in (0, 2]")
    return float(scale)


class ResidualActionWrapper(gym.Wrapper):
    """The env with its action replaced by a residual on the base controller's action."""

    def __init__(self, env: gym.Env, base: str = "closed_loop", scale: float = 0.3) -> None:
        super().__init__(env)
        self.base_name = base
        self.base = make_base(base, ActionScaling.from_env(env))
        self.scale = _check_scale(scale)
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.base.reset(1)
        self._obs = obs
        return obs, info

    def step(self, action):
        base_action, _ = self.base.predict(self._obs)
        combined = combine(base_action, action, self.scale)
        obs, reward, terminated, truncated, info = self.env.step(combined)
        self._obs = obs
        return obs, reward, terminated, truncated, info


class ResidualAgent:
    """A trained residual model as an agent of the plain env (SB3 ``predict()``)."""

    def __init__(self, residual_policy, base: str = "closed_loop", scale: float = 0.3,
                 name: str = "residual", scaling: ActionScaling | None = None) -> None:
        self.residual_policy = residual_policy
        self.base = make_base(base, scaling)
        self.scale = _check_scale(scale)
        self.name = name

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        base_action, _ = self.base.predict(observation, episode_start=episode_start)
        residual, _ = self.residual_policy.predict(observation, state=state,
                                                   episode_start=episode_start,
                                                   deterministic=deterministic)
        return combine(base_action, residual, self.scale), state
