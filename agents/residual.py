"""Residual policies: a learned correction on top of the classical controller.

``action = clip(base(obs) + scale * residual, -1, 1)``, with the base the
:class:`~agents.closed_loop.SlipCompensatingController` (``closed_loop``) or, on a traverse,
the path follower on the privileged map's A* path (``path_planner``,
:class:`~agents.path_planner.PathFollowingController`; the network itself sees only the env's
observation, e.g. the height scan and proprioception). Training sees the env through
:class:`ResidualActionWrapper` (its action is the residual); the trained model is turned back
into an agent of the plain env by :class:`ResidualAgent`, which adds the same base action.
Starting from the controller, the policy explores around a behaviour that already crosses most
slopes, instead of first having to learn to drive at all (residual policy learning, Silver et
al. 2018; Johannink et al. 2019).

Two options give the network authority and the information the controller acts on:

* ``scale`` is one number or a pair ``(steering_scale, wheel_scale)``: a wheel scale of 2 lets
  the residual set any wheel speed from full reverse to full speed, whatever the base commands
  (the base drives at the top of the range, so a small wheel scale could only slow it a little);
* ``observe_base`` appends the base action (8) and the controller's two integrator states [rad]
  to the observation, and ``history_steps`` the previous ``history_steps`` control steps' slip
  and velocity estimates (:data:`HISTORY_BLOCKS`, 14 values each, oldest first): the network
  then sees what it corrects and how slip evolves, instead of a partially observed controller.

:class:`PolicyObservation` builds that observation for both the wrapper (training) and the agent
(evaluation), so the two cannot drift apart.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rover_env.action_scaling import ActionScaling
from rover_env.envs.slope_traverse import OBSERVATION_LAYOUT
from rover_env.rovers import DEFAULT_ROVER

from .closed_loop import SlipCompensatingController

__all__ = ["HISTORY_BLOCKS", "PolicyObservation", "ResidualActionWrapper", "ResidualAgent",
           "combine", "make_base"]

#: The bases a residual can correct: the slip-compensating controller, or the path follower on
#: the privileged map's A* path (:mod:`agents.path_planner`; it needs the env it drives).
BASES = ("closed_loop", "path_planner")
#: Observation blocks kept in the history: the slip and velocity estimates.
HISTORY_BLOCKS = ("linear_velocity_body_m_s", "angular_velocity_body_rad_s", "slip_ratio",
                  "slip_angle_rad")
_HISTORY_INDEX = np.concatenate([np.arange(*OBSERVATION_LAYOUT[b]) for b in HISTORY_BLOCKS])
#: Longest history (control steps).
MAX_HISTORY_STEPS = 50


def make_base(name: str, scaling: ActionScaling | None = None, env=None):
    """The base controller ``name`` for an env of the given action scaling (default: the env's
    default scaling); ``path_planner`` plans in ``env`` and needs it."""
    if name not in BASES:
        raise ValueError(f"base={name!r} is invalid: must be one of {sorted(BASES)}")
    if name == "path_planner":
        if env is None:
            raise ValueError("base='path_planner' needs the env it plans in")
        from .path_planner import PathFollowingController

        return PathFollowingController(env)
    return SlipCompensatingController(scaling=scaling)


def _scale_vector(scale: float | Sequence[float]) -> np.ndarray:
    """The (8,) per-dimension scale of ``scale`` (a number, or (steering_scale, wheel_scale)),
    each in (0, 2]."""
    values = np.atleast_1d(np.asarray(scale, dtype=float))
    if values.shape not in ((1,), (2,)):
        raise ValueError(f"scale={scale!r} is invalid: must be a number or "
                         "(steering_scale, wheel_scale)")
    if not np.all(np.isfinite(values) & (values > 0.0) & (values <= 2.0)):
        raise ValueError(f"scale={scale!r} is invalid: must be in (0, 2]")
    return np.repeat(values, 8 // values.size)


def combine(base_action, residual, scale) -> np.ndarray:
    """The env action: ``clip(base + scale * clip(residual, -1, 1), -1, 1)``; ``scale`` a number,
    a (steering, wheel) pair or an (8,) vector."""
    scale = np.asarray(scale, dtype=float)
    if scale.shape == (2,):
        scale = np.repeat(scale, 4)
    residual = np.clip(np.asarray(residual, dtype=np.float64), -1.0, 1.0)
    return np.clip(base_action + scale * residual, -1.0, 1.0).astype(np.float32)


class PolicyObservation:
    """The residual network's observation of a batch of ``n`` envs: the env observation, then
    (``observe_base``) the base action and the controller's integrator states, then
    (``history_steps``) the previous steps' :data:`HISTORY_BLOCKS`, oldest first.

    :meth:`__call__` also returns the base action of the same observations (the base is called
    exactly once per observation, as the env's own controller would be). ``base=None`` (a policy
    without a base, :mod:`agents.history`) builds the env observation and its history only.
    """

    def __init__(self, base, obs_size: int, observe_base: bool = False,
                 history_steps: int = 0) -> None:
        if not isinstance(observe_base, (bool, np.bool_)):
            raise ValueError(f"observe_base={observe_base!r} is invalid: must be a bool")
        if (isinstance(history_steps, bool) or not isinstance(history_steps, (int, np.integer))
                or not 0 <= history_steps <= MAX_HISTORY_STEPS):
            raise ValueError(f"history_steps={history_steps!r} is invalid: must be an int in "
                             f"[0, {MAX_HISTORY_STEPS}]")
        if base is None and observe_base:
            raise ValueError("observe_base=True is invalid without a base")
        self.base = base
        self.obs_size = int(obs_size)
        self.observe_base = bool(observe_base)
        self.history_steps = int(history_steps)
        self._history: np.ndarray | None = None  # (n, history_steps, len(_HISTORY_INDEX))

    @property
    def size(self) -> int:
        return (self.obs_size + (10 if self.observe_base else 0)
                + self.history_steps * _HISTORY_INDEX.size)

    @property
    def augmented(self) -> bool:
        return self.observe_base or self.history_steps > 0

    def __call__(self, obs: np.ndarray, episode_start) -> tuple[np.ndarray, np.ndarray | None]:
        """(network observation (n, size), base action (n, 8), None without a base) of raw env
        observations (n, obs_size); ``episode_start`` (n,) bool resets the base and the history of
        those envs."""
        obs = np.asarray(obs, dtype=np.float64).reshape(-1, self.obs_size)
        n = obs.shape[0]
        # no episode_start: a continuing episode (the base and the history start on first use)
        starts = np.zeros(n, bool) if episode_start is None else (
            np.asarray(episode_start, dtype=bool).reshape(-1))
        base_action = None
        if self.base is not None:
            base_action, _ = self.base.predict(obs, episode_start=starts)
            base_action = np.asarray(base_action, dtype=np.float64).reshape(n, 8)
        parts = [obs]
        if self.observe_base:
            parts += [base_action, self.base.integrator_state_rad()]
        if self.history_steps:
            frame = obs[:, _HISTORY_INDEX]
            if self._history is None or self._history.shape[0] != n:
                self._history = np.repeat(frame[:, None, :], self.history_steps, axis=1)
            self._history[starts] = frame[starts, None, :]
            parts.append(self._history.reshape(n, -1).copy())
            self._history = np.concatenate([self._history[:, 1:], frame[:, None, :]], axis=1)
        return np.concatenate(parts, axis=1), base_action


class ResidualActionWrapper(gym.Wrapper):
    """The env with its action replaced by a residual on the base controller's action (and, with
    ``observe_base`` / ``history_steps``, its observation extended: :class:`PolicyObservation`)."""

    def __init__(self, env: gym.Env, base: str = "closed_loop", scale=0.3,
                 observe_base: bool = False, history_steps: int = 0) -> None:
        super().__init__(env)
        rover = env.unwrapped.config.rover.spec
        if rover.name != DEFAULT_ROVER.name:
            raise ValueError(f"rover={rover.name!r} is invalid: the residual policy's action "
                             f"and history layout are the {DEFAULT_ROVER.name!r} rover's")
        self.base_name = base
        self.base = make_base(base, ActionScaling.from_env(env), env)
        self.scale = _scale_vector(scale)
        self.observation_builder = PolicyObservation(
            self.base, env.observation_space.shape[0], observe_base, history_steps)
        if self.observation_builder.augmented:
            self.observation_space = spaces.Box(-np.inf, np.inf,
                                                (self.observation_builder.size,), np.float32)
        self._base_action = None

    def _observe(self, obs, start: bool):
        net_obs, base_action = self.observation_builder(obs, np.array([start]))
        self._base_action = base_action[0]
        return net_obs[0].astype(np.float32)  # without options: the env observation itself

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._observe(obs, True), info

    def step(self, action):
        combined = combine(self._base_action, action, self.scale)
        obs, reward, terminated, truncated, info = self.env.step(combined)
        return self._observe(obs, False), reward, terminated, truncated, info


class ResidualAgent:
    """A trained residual model as an agent of the plain env (SB3 ``predict()``): the same
    :class:`PolicyObservation` and base as :class:`ResidualActionWrapper` with the same
    arguments."""

    def __init__(self, residual_policy, base: str = "closed_loop", scale=0.3,
                 name: str = "residual", scaling: ActionScaling | None = None,
                 observe_base: bool = False, history_steps: int = 0,
                 obs_size: int | None = None, env=None) -> None:
        """``env``: the env the agent drives (needed by the ``path_planner`` base; it also
        gives ``obs_size``, else the slope task's 28)."""
        self.residual_policy = residual_policy
        self.base = make_base(base, scaling, env)
        self.scale = _scale_vector(scale)
        if obs_size is None:
            obs_size = env.observation_space.shape[0] if env is not None else 28
        self.observation_builder = PolicyObservation(self.base, obs_size, observe_base,
                                                     history_steps)
        self.name = name
        model = getattr(residual_policy, "model", None)  # an SB3Policy: its network's input
        trained = getattr(getattr(model, "observation_space", None), "shape", None)
        if trained is not None and tuple(trained) != (self.observation_builder.size,):
            raise ValueError(
                f"policy {name!r} was trained on observations of size {trained[0]}, but this "
                f"env's observation ({obs_size}) with the residual's additions makes "
                f"{self.observation_builder.size}: it was trained on another task or sensing "
                "(e.g. the traverse, whose observation holds the height scan)")

    def act(self, observation, state=None, episode_start=None, deterministic=True):
        """(env action, base action, state) of ``observation``: what :meth:`predict` returns,
        with the base's own action beside it (what the correction changed)."""
        obs = np.asarray(observation, dtype=np.float64)
        net_obs, base_action = self.observation_builder(obs, episode_start)
        residual, _ = self.residual_policy.predict(net_obs, state=state,
                                                   episode_start=episode_start,
                                                   deterministic=deterministic)
        action = combine(base_action, np.asarray(residual).reshape(base_action.shape),
                         self.scale)
        if obs.ndim != 2:
            return action[0], base_action[0], state
        return action, base_action, state

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, _, state = self.act(observation, state, episode_start, deterministic)
        return action, state
