"""Stable-Baselines3 over the native vector env: :class:`NativeVecEnv`, an SB3 ``VecEnv`` over a
Gymnasium ``VectorEnv`` with same-step autoreset (:mod:`rover_env.vector`), and
:func:`make_native_vec_env`, what ``python -m train.train --vec-env native`` trains on.

SB3's conventions, as its DummyVecEnv keeps them: ``reset()`` returns the observations only
(the infos are in ``reset_infos``) and uses the seeds of :meth:`seed` / the options of
``set_options`` once; ``step_wait`` returns ``(obs, rewards, dones, infos)`` with ``dones =
terminated | truncated``, ``infos`` a list of one dict per sub-env, and for a sub-env whose
episode ended: its last step's info with ``terminal_observation`` (the ended episode's last
observation), the returned observation being the next episode's first (its reset info in
``reset_infos``); every info has ``TimeLimit.truncated`` (truncated and not terminated).
``get_attr`` / ``set_attr`` / ``env_method`` reach the sub-envs (``vector_env.envs``). At an
episode end the info has ``episode`` (``r``, ``l``, ``t`` and the ``info_keywords``) as SB3's
Monitor gives it, and the row goes to the monitor file if one is given.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from rover_env.vector import unbatch_info

from .common import gym_id

__all__ = ["NativeVecEnv", "make_native_vec_env"]


class NativeVecEnv(VecEnv):
    """An SB3 ``VecEnv`` over a Gymnasium ``VectorEnv`` whose ``autoreset_mode`` is SAME_STEP
    (module docstring)."""

    def __init__(self, vector_env: gym.vector.VectorEnv, monitor_file: str | None = None,
                 info_keywords: tuple[str, ...] = ()) -> None:
        mode = vector_env.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(f"vector_env's autoreset_mode is {mode!r}: NativeVecEnv needs "
                             "AutoresetMode.SAME_STEP (SB3's convention)")
        self.vector_env = vector_env
        super().__init__(vector_env.num_envs, vector_env.single_observation_space,
                         vector_env.single_action_space)
        self._actions: np.ndarray | None = None
        # episode statistics as SB3's Monitor / VecMonitor keep them (not a VecMonitor
        # wrapper: VecNormalize's statistics sync needs the training and evaluation VecEnvs
        # wrapped alike, and the evaluation env is a DummyVecEnv of Monitor envs)
        self.info_keywords = tuple(info_keywords)
        self.t_start = time.time()
        self.episode_returns = np.zeros(self.num_envs, dtype=np.float64)
        self.episode_lengths = np.zeros(self.num_envs, dtype=np.int64)
        self.episode_count = 0
        self.results_writer = None
        if monitor_file is not None:
            from stable_baselines3.common.monitor import ResultsWriter

            spec = getattr(vector_env.unwrapped, "spec", None)
            self.results_writer = ResultsWriter(
                monitor_file, header={"t_start": self.t_start,
                                      "env_id": str(spec.id if spec else None)},
                extra_keys=self.info_keywords)

    @property
    def envs(self) -> Sequence[gym.Env]:
        """The sub-envs."""
        return self.vector_env.unwrapped.envs

    # ------------------------------------------------------------------ reset and step
    def reset(self) -> np.ndarray:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options = self._options[0] if self._options[0] else None
        if any(o != self._options[0] for o in self._options[1:]):
            raise ValueError("NativeVecEnv passes one options dict to all sub-envs; "
                             f"got different ones: {self._options!r}")
        obs, infos = self.vector_env.reset(seed=seeds, options=options)
        self.episode_returns[:] = 0.0
        self.episode_lengths[:] = 0
        self.reset_infos = unbatch_info(infos, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        obs, rewards, terminated, truncated, infos = self.vector_env.step(actions)
        final_obs = infos.pop("final_obs", None)
        final_info = infos.pop("final_info", None)
        infos.pop("_final_obs", None)
        infos.pop("_final_info", None)
        step_infos = unbatch_info(infos, self.num_envs)
        dones = np.logical_or(terminated, truncated)
        finals = unbatch_info(final_info, self.num_envs) if final_info is not None else None
        for i in np.flatnonzero(dones):
            # the step's info is the ended episode's last; the returned one is the reset's
            self.reset_infos[i] = step_infos[i]
            step_infos[i] = finals[i]
            step_infos[i]["terminal_observation"] = final_obs[i]
        for i, info in enumerate(step_infos):
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        self.episode_returns += rewards
        self.episode_lengths += 1
        for i in np.flatnonzero(dones):
            episode = {"r": float(self.episode_returns[i]), "l": int(self.episode_lengths[i]),
                       "t": round(time.time() - self.t_start, 6)}
            for key in self.info_keywords:
                episode[key] = step_infos[i][key]
            step_infos[i]["episode"] = episode
            self.episode_count += 1
            self.episode_returns[i] = 0.0
            self.episode_lengths[i] = 0
            if self.results_writer is not None:
                self.results_writer.write_row(episode)
        return obs, rewards.astype(np.float32), dones, step_infos

    def close(self) -> None:
        self.vector_env.close()
        if self.results_writer is not None:
            self.results_writer.close()

    # ------------------------------------------------------------------ sub-env access
    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.envs[i], attr_name) for i in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        for i in self._indices(indices):
            setattr(self.envs[i], attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        return [getattr(self.envs[i], method_name)(*method_args, **method_kwargs)
                for i in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        from stable_baselines3.common import env_util

        return [env_util.is_wrapped(self.envs[i], wrapper_class)
                for i in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        return list(self.vector_env.render())


def make_native_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any],
                        monitor_dir: Path | None = None,
                        env_kwargs_per_env: list[dict[str, Any]] | None = None):
    """``n_envs`` sub-envs of ``rover_env:<env_id>`` in one native vector env
    (``gym.make_vec(..., vectorization_mode="vector_entry_point")``: the registered time limit
    per sub-env; ``env_kwargs_per_env`` entry ``i % len`` updates sub-env i's kwargs), as an SB3
    VecEnv under a ``VecMonitor`` (episode returns, lengths and ``is_success`` logged to
    ``monitor_dir/native.monitor.csv``), seeded as :func:`train.common.make_vec_env` seeds
    (sub-env i's first reset with ``seed + i``); render mode "rgb_array" unless given."""
    vector_env = gym.make_vec(gym_id(env_id), num_envs=n_envs,
                              vectorization_mode="vector_entry_point",
                              env_kwargs_per_env=env_kwargs_per_env,
                              **{"render_mode": "rgb_array", **env_kwargs})
    filename = None
    if monitor_dir is not None:
        Path(monitor_dir).mkdir(parents=True, exist_ok=True)
        filename = str(Path(monitor_dir) / "native")
    venv = NativeVecEnv(vector_env, monitor_file=filename, info_keywords=("is_success",))
    venv.seed(seed)
    return venv
