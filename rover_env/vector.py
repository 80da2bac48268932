"""N slope-traverse rovers stepped in one process: a native ``gymnasium.vector.VectorEnv``.

    envs = gym.make_vec("rover_env:RoverSlopeTraverse-v1", num_envs=16,
                        vectorization_mode="vector_entry_point", condition="randomized")
    envs = gym.make_vec("rover_env:RoverTraverse-v1", num_envs=8,
                        vectorization_mode="vector_entry_point", condition="traverse-hard")

:class:`RoverSlopeTraverseVectorEnv` holds N :class:`~rover_env.envs.slope_traverse.
RoverSlopeTraverseEnv` sub-envs, each with its own headless (DIRECT) PyBullet client, terrain,
soil, task, sensors and ``np_random``, and steps them together:

* the physics: one :class:`~rover_env.sim.SimBatch` step per control step, i.e. one call
  of the compiled wheel-soil kernel for all ``4 N`` wheels per physics step (soil and numerical
  parameters per wheel row, so sub-envs on different soils, conditions or settings batch
  together), then each client's forces, ``stepSimulation`` and joint readings;
* the episode draw, placement, observation (sensing), reward, termination and ``info`` of each
  sub-env: the single env's own code (task, observation and sensor modules) per sub-env, so
  that sub-env i is the single env exactly (below).

Why one client per sub-env rather than N rovers in one world: separate clients keep each
sub-env's physics exactly the single env's (same gravity, solver and contact set, no bodies to
keep apart, positions not offset), so sub-env i reset with seed s follows ``gym.make(ENV_ID,
**its kwargs)`` reset with seed s step for step (the tests check it, autoresets included). A
shared world would not be cheaper: one ``stepSimulation`` of 16 rovers in one world costs 1.14x
per rover what a rover alone in its world costs (``train.benchmarks.env_step``'s
``shared_world_to_bare_step_ratio``), and PyBullet's per-body calls (``getLinkStates``,
``applyExternalForce``) are per body in both.

Gymnasium conventions (as :class:`gymnasium.vector.SyncVectorEnv` with ``autoreset_mode=
SAME_STEP``): spaces are ``batch_space`` of the single env's; ``reset(seed=s)`` seeds sub-env i
with ``s + i``, ``reset(seed=[s_0, ..., s_{N-1}])`` each one; the time limit
(``max_episode_steps``, the registered 600 steps by default) truncates each sub-env as
``gym.make``'s ``TimeLimit`` does; a sub-env whose episode ends is reset in the same step
(without a seed: its ``np_random`` continues as a single env's would), the returned observation
is the new episode's first, and ``info["final_obs"]`` / ``info["final_info"]`` (with their
``_final_obs`` / ``_final_info`` masks) hold the ended episode's last observation and info;
every other info key is an array over the sub-envs with its ``_key`` mask
(``VectorEnv._add_info``). Actions are clipped to [-1, 1] as in the single env; an action batch
of the wrong shape or dtype, a non-finite action in any sub-env, or a seed list of the wrong
length is a ``ValueError`` naming it, raised before any sub-env steps or resets.

Per sub-env arguments: ``env_kwargs_per_env`` is a list whose entry ``i % len`` updates sub-env
i's keyword arguments (a mapping, or a condition name standing for ``{"condition": name}``), so
that mixtures (``[{}, {"traction_margin_range": (2.0, 2.5)}]``) and every ``condition=`` work.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import SLOPE_TRAVERSE_MAX_EPISODE_STEPS, TRAVERSE_MAX_EPISODE_STEPS
from .envs.slope_traverse import RoverSlopeTraverseEnv
from .envs.traverse import RoverTraverseEnv
from .sim import SimBatch
from .validation import is_int

__all__ = ["BOOKKEEPING_WRAPPERS", "LockStep", "RoverSlopeTraverseVectorEnv",
           "RoverTraverseVectorEnv", "check_lockstep_envs",
           "per_env_entries", "sub_env_kwargs", "unbatch_info"]


def sub_env_kwargs(num_envs: int, env_kwargs: Mapping[str, Any],
                   env_kwargs_per_env: Sequence[Mapping[str, Any] | str] | None
                   ) -> list[dict[str, Any]]:
    """The keyword arguments of each sub-env: ``env_kwargs`` updated with entry ``i % len`` of
    ``env_kwargs_per_env`` (a mapping, or a condition name for ``{"condition": name}``)."""
    if env_kwargs_per_env is None:
        return [dict(env_kwargs) for _ in range(num_envs)]
    entries = per_env_entries(env_kwargs_per_env)
    return [{**env_kwargs, **entries[i % len(entries)]} for i in range(num_envs)]


def per_env_entries(env_kwargs_per_env: Sequence[Mapping[str, Any] | str]
                    ) -> list[dict[str, Any]]:
    """The validated entries of ``env_kwargs_per_env``, each as a dict of keyword arguments
    (ValueError for anything but a non-empty list of mappings or condition names)."""
    if isinstance(env_kwargs_per_env, (str, Mapping)) or not isinstance(
            env_kwargs_per_env, Sequence) or len(env_kwargs_per_env) == 0:
        raise ValueError(f"env_kwargs_per_env={env_kwargs_per_env!r} is invalid: must be a "
                         "non-empty list of mappings or condition names (sub-env i gets entry "
                         "i % len)")
    entries = []
    for k, entry in enumerate(env_kwargs_per_env):
        if isinstance(entry, str):
            entries.append({"condition": entry})
        elif isinstance(entry, Mapping):
            entries.append(dict(entry))
        else:
            raise ValueError(f"env_kwargs_per_env[{k}]={entry!r} is invalid: must be a mapping "
                             "of keyword arguments or a condition name")
    return entries


def unbatch_info(infos: dict[str, Any], num_envs: int) -> list[dict[str, Any]]:
    """A Gymnasium vector info (arrays over the sub-envs with ``_key`` masks, nested dicts
    likewise) as one dict per sub-env holding the keys its mask marks."""
    out: list[dict[str, Any]] = [{} for _ in range(num_envs)]
    for key, value in infos.items():
        mask = infos.get(f"_{key}")
        if mask is None:
            if key.startswith("_") and key[1:] in infos:
                continue  # a mask
            raise ValueError(f"info key {key!r} has no mask '_{key}'")
        if isinstance(value, dict):
            nested = unbatch_info(value, num_envs)
            for i in np.flatnonzero(mask):
                out[i][key] = nested[i]
            continue
        for i in np.flatnonzero(mask):
            item = value[i]
            out[i][key] = item.copy() if isinstance(item, np.ndarray) else item
    return out


#: What ``gym.make`` wraps an env in without changing its observations, actions or rewards.
BOOKKEEPING_WRAPPERS = ("TimeLimit", "OrderEnforcing", "PassiveEnvChecker")


def check_lockstep_envs(envs: Sequence, caller: str) -> None:
    """ValueError naming ``caller`` unless every env is a :class:`RoverSlopeTraverseEnv`, bare
    or wrapped only in ``gym.make``'s bookkeeping wrappers (:data:`BOOKKEEPING_WRAPPERS`): a
    lock-step loop steps the envs' physics past their wrappers, so any other wrapper would be
    skipped."""
    for env in envs:
        if not isinstance(env.unwrapped, RoverSlopeTraverseEnv):
            raise ValueError(f"{caller} takes RoverSlopeTraverseEnv envs, got "
                             f"{type(env.unwrapped).__name__} ({env})")
        inner = env
        while inner is not inner.unwrapped:
            if type(inner).__name__ not in BOOKKEEPING_WRAPPERS:
                raise ValueError(f"{caller} steps the envs' physics itself and so takes envs "
                                 f"with no wrappers but gym.make's bookkeeping ones ({env})")
            inner = inner.env


class LockStep:
    """Envs whose control steps run together, the loop of :class:`RoverSlopeTraverseVectorEnv`
    and of :func:`agents.rollout.run_episodes`: per :meth:`step`, every env given an action sets
    it (``begin_step``), the physics steps of all of them run as one :class:`~rover_env.sim.
    SimBatch` step (one call of the compiled wheel-soil kernel for all wheels per physics step),
    then each finishes its control step (``finish_step``: reward, end, observation) and its time
    limit truncates the episode as ``gym.make``'s ``TimeLimit`` does. Choosing the actions and
    resetting an env whose episode ended (:meth:`reset`) are the caller's.

    Args:
        envs: envs of :class:`RoverSlopeTraverseEnv`, bare or made by ``gym.make`` (their
            ``reset`` is called, their ``step`` bypassed; :func:`check_lockstep_envs`).
        max_episode_steps: the time limit in control steps since the env's last :meth:`reset`,
            one for all envs or a sequence of one per env; None: no limit (the loop bypasses
            ``gym.make``'s ``TimeLimit``: pass ``env.spec.max_episode_steps`` to keep it).
    """

    def __init__(self, envs: Sequence,
                 max_episode_steps: int | None | Sequence[int | None] = None) -> None:
        check_lockstep_envs(envs, "LockStep")
        #: The envs as given (wrappers included).
        self.envs: tuple = tuple(envs)
        self._bases: tuple[RoverSlopeTraverseEnv, ...] = tuple(env.unwrapped for env in envs)
        n = len(self.envs)
        limits = (list(max_episode_steps) if isinstance(max_episode_steps, Sequence)
                  else [max_episode_steps] * n)
        if len(limits) != n:
            raise ValueError(f"max_episode_steps must have one entry per env ({n}), got "
                             f"{len(limits)}")
        #: Each env's time limit in control steps (None: none).
        self.max_episode_steps: list[int | None] = [None if m is None else int(m)
                                                    for m in limits]
        #: Control steps of each env since its last :meth:`reset`.
        self.elapsed_steps = np.zeros(n, dtype=np.int64)
        self._batch: SimBatch | None = None

    def reset(self, i: int, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start a new episode of env ``i`` (through its wrappers) and its time limit's count:
        the env's ``reset(seed=seed, options=options)``."""
        obs, info = self.envs[i].reset(seed=seed, options=options)
        self.elapsed_steps[i] = 0
        return obs, info

    def step(self, actions: Sequence[np.ndarray | None]) -> list[tuple | None]:
        """One control step of each env whose action is not None (the others sit it out).
        Returns, per env, its ``(obs, reward, terminated, truncated, info)`` (``truncated`` by
        the time limit), or None for an env that sat out."""
        bases = self._bases
        if len(actions) != len(bases):
            raise ValueError(f"actions must have one entry per env ({len(bases)}), got "
                             f"{len(actions)}")
        for base, action in zip(bases, actions, strict=True):
            if action is not None:
                base.begin_step(action)
        self.sim_batch().step([0 if action is None else base.config.physics_steps_per_control
                               for base, action in zip(bases, actions, strict=True)])
        results: list[tuple | None] = []
        for i, (base, action) in enumerate(zip(bases, actions, strict=True)):
            if action is None:
                results.append(None)
                continue
            obs, reward, terminated, truncated, info = base.finish_step()
            self.elapsed_steps[i] += 1
            limit = self.max_episode_steps[i]
            truncated = bool(truncated or (limit is not None
                                           and self.elapsed_steps[i] >= limit))
            results.append((obs, reward, terminated, truncated, info))
        return results

    def sim_batch(self) -> SimBatch:
        """The batch of the envs' simulations that :meth:`step` runs (rebuilt if an env rebuilt
        its sim)."""
        self._batch = SimBatch.of([base.sim for base in self._bases], self._batch)
        return self._batch

    def drop_batch(self) -> None:
        """Forget the batch (its simulations were closed); :meth:`sim_batch` builds a new one."""
        self._batch = None


class RoverSlopeTraverseVectorEnv(VectorEnv):
    """``num_envs`` :class:`RoverSlopeTraverseEnv` sub-envs stepped together (module docstring).

    Args:
        num_envs: number of sub-envs, >= 1.
        max_episode_steps: time limit of each sub-env's episodes in control steps (the
            registered 600 by default, which ``gym.make_vec`` passes); None: no limit.
        env_kwargs_per_env: per sub-env updates of the keyword arguments (module docstring).
        **env_kwargs: the single env's keyword arguments (``condition=`` included), common to
            all sub-envs. ``render_mode`` may be None or "rgb_array" (one GUI per process).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"],
                "render_fps": 10}
    #: The sub-envs' class.
    env_class: type[RoverSlopeTraverseEnv] = RoverSlopeTraverseEnv

    def __init__(self, num_envs: int = 1, *,
                 max_episode_steps: int | None = SLOPE_TRAVERSE_MAX_EPISODE_STEPS,
                 env_kwargs_per_env: Sequence[Mapping[str, Any] | str] | None = None,
                 **env_kwargs: Any) -> None:
        if not is_int(num_envs) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} is invalid: must be an integer >= 1")
        if max_episode_steps is not None and (not is_int(max_episode_steps)
                                              or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps={max_episode_steps!r} is invalid: must be an "
                             "integer >= 1 or None")
        kwargs_list = sub_env_kwargs(int(num_envs), env_kwargs, env_kwargs_per_env)
        for k, kw in enumerate(kwargs_list):
            if kw.get("render_mode") not in (None, "rgb_array"):
                raise ValueError(f"render_mode={kw['render_mode']!r} (sub-env {k}) is invalid: "
                                 "the vector env renders None or 'rgb_array' (one PyBullet GUI "
                                 "per process)")
        envs: list[RoverSlopeTraverseEnv] = []
        try:
            for k, kw in enumerate(kwargs_list):
                try:
                    envs.append(self.env_class(**kw))
                except ValueError as e:
                    raise ValueError(f"sub-env {k}: {e}") from e
        except Exception:
            for env in envs:
                env.close()
            raise
        self.envs: tuple[RoverSlopeTraverseEnv, ...] = tuple(envs)
        #: The loop :meth:`step` runs: the sub-envs' batched physics, their time limits.
        self._lockstep = LockStep(self.envs, max_episode_steps)
        #: Each sub-env's keyword arguments.
        self.env_kwargs: tuple[dict[str, Any], ...] = tuple(kwargs_list)
        self.num_envs = int(num_envs)
        first = self.envs[0]
        for k, env in enumerate(self.envs):
            if env.action_space != first.action_space or (
                    env.observation_space != first.observation_space):
                raise ValueError(f"sub-env {k} has other spaces than sub-env 0")
        self.single_action_space = first.action_space
        self.single_observation_space = first.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.render_mode = first.render_mode
        self.metadata = dict(self.metadata, render_fps=first.metadata["render_fps"])
        self._action_shape = (self.num_envs, *self.single_action_space.shape)
        self._observations = np.zeros(self.observation_space.shape,
                                      dtype=self.observation_space.dtype)
        self._needs_reset = True

    @property
    def max_episode_steps(self) -> int | None:
        """The time limit of each sub-env's episodes in control steps (None: no limit)."""
        return self._lockstep.max_episode_steps[0]

    @max_episode_steps.setter
    def max_episode_steps(self, value: int | None) -> None:
        self._lockstep.max_episode_steps = [None if value is None else int(value)] * self.num_envs

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the sub-envs (``options["reset_mask"]``: only those where the mask is True)."""
        seeds = self._seeds(seed)
        options = dict(options) if options is not None else None
        mask = np.ones(self.num_envs, dtype=bool)
        if options is not None and "reset_mask" in options:
            mask = options.pop("reset_mask")
            if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_
                    and mask.shape == (self.num_envs,) and mask.any()):
                raise ValueError(f"options['reset_mask']={mask!r} is invalid: must be a bool "
                                 f"array of shape ({self.num_envs},) with a True")
        if self._needs_reset and not mask.all():
            raise ValueError("options['reset_mask'] needs a full reset() first")
        infos: dict[str, Any] = {}
        for i in np.flatnonzero(mask):
            obs, info = self._lockstep.reset(int(i), seed=seeds[i], options=options)
            self._observations[i] = obs
            infos = self._add_info(infos, info, int(i))
        self._needs_reset = False
        return self._observations.copy(), infos

    def step(self, actions) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                     dict[str, Any]]:
        """One control step of every sub-env (module docstring: autoreset, info, checks)."""
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = self._checked_actions(actions)
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terminations = np.zeros(self.num_envs, dtype=np.bool_)
        truncations = np.zeros(self.num_envs, dtype=np.bool_)
        infos: dict[str, Any] = {}
        for i, result in enumerate(self._lockstep.step(actions)):
            obs, rewards[i], terminations[i], truncations[i], info = result
            if terminations[i] or truncations[i]:
                infos = self._add_info(infos, {"final_obs": obs, "final_info": info}, i)
                obs, info = self._lockstep.reset(i)
            self._observations[i] = obs
            infos = self._add_info(infos, info, i)
        return self._observations.copy(), rewards, terminations, truncations, infos

    def render(self) -> tuple[np.ndarray | None, ...]:
        """Each sub-env's frame ("rgb_array"), as SyncVectorEnv renders."""
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs: Any) -> None:
        """Close every sub-env (disconnect its PyBullet client)."""
        for env in getattr(self, "envs", ()):  # (also from __del__ of a failed constructor)
            env.close()
        if hasattr(self, "_lockstep"):
            self._lockstep.drop_batch()
        self._needs_reset = True

    # ------------------------------------------------------------------ sub-env access
    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Call (or read, if not callable) attribute ``name`` of each sub-env."""
        results = []
        for env in self.envs:
            attr = getattr(env, name)
            results.append(attr(*args, **kwargs) if callable(attr) else attr)
        return tuple(results)

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """Attribute ``name`` of each sub-env."""
        return tuple(getattr(env, name) for env in self.envs)

    def set_attr(self, name: str, values: list[Any] | tuple[Any, ...] | Any) -> None:
        """Set attribute ``name`` of each sub-env (one value for all, or one per sub-env)."""
        if not isinstance(values, (list, tuple)):
            values = [values] * self.num_envs
        if len(values) != self.num_envs:
            raise ValueError(f"values must have one entry per sub-env ({self.num_envs}), got "
                             f"{len(values)}")
        for env, value in zip(self.envs, values, strict=True):
            setattr(env, name, value)

    @property
    def np_random_seed(self) -> tuple[int, ...]:
        """Each sub-env's ``np_random_seed``."""
        return self.get_attr("np_random_seed")

    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """Each sub-env's ``np_random``."""
        return self.get_attr("np_random")

    # ------------------------------------------------------------------ internals
    def _seeds(self, seed) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if is_int(seed):
            return [int(seed) + i for i in range(n)]
        if isinstance(seed, (str, bytes, Mapping)) or not isinstance(seed, (Sequence,
                                                                          np.ndarray)):
            raise ValueError(f"seed={seed!r} is invalid: must be None, an int or a list of "
                             f"{n} ints or None")
        seeds = list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed list has length {len(seeds)}, but num_envs={n}: pass one "
                             "seed (int or None) per sub-env, or one int")
        for k, s in enumerate(seeds):
            if s is not None and (not is_int(s) or s < 0):
                raise ValueError(f"seed[{k}]={s!r} is invalid: must be a non-negative int or "
                                 "None")
        return [None if s is None else int(s) for s in seeds]

    def _checked_actions(self, actions) -> np.ndarray:
        """The actions as float64 (num_envs, action size), clipped to [-1, 1]; ValueError
        (before any sub-env is touched) unless real, of that shape and finite."""
        a = np.asarray(actions)
        if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
            raise ValueError(f"actions must be real numbers, got dtype {a.dtype}")
        if a.shape != self._action_shape:
            raise ValueError(f"actions must have shape {self._action_shape} (num_envs, action "
                             f"size), got {a.shape}")
        a = a.astype(np.float64)
        finite = np.isfinite(a).all(axis=1)
        if not finite.all():
            bad = np.flatnonzero(~finite).tolist()
            raise ValueError(f"actions must be finite: sub-env(s) {bad} got "
                             f"{a[bad[0]].tolist()!r}")
        return np.clip(a, -1.0, 1.0)

    def sim_batch(self) -> SimBatch:
        """The batch of the sub-envs' simulations (rebuilt if a sub-env rebuilt its sim): the
        physics loop :meth:`step` runs, for a caller that steps the sub-envs' simulations
        itself (a planner's clones, :mod:`agents.candidates`)."""
        return self._lockstep.sim_batch()


class RoverTraverseVectorEnv(RoverSlopeTraverseVectorEnv):
    """``num_envs`` :class:`~rover_env.envs.traverse.RoverTraverseEnv` sub-envs stepped together,
    as :class:`RoverSlopeTraverseVectorEnv` (the same arguments; the time limit by default the
    traverse's registered 1500 control steps)."""

    env_class = RoverTraverseEnv

    def __init__(self, num_envs: int = 1, *,
                 max_episode_steps: int | None = TRAVERSE_MAX_EPISODE_STEPS,
                 env_kwargs_per_env: Sequence[Mapping[str, Any] | str] | None = None,
                 **env_kwargs: Any) -> None:
        super().__init__(num_envs, max_episode_steps=max_episode_steps,
                         env_kwargs_per_env=env_kwargs_per_env, **env_kwargs)
