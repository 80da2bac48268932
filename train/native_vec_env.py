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

:class:`SubprocNativeVecEnv` is the same VecEnv with its sub-envs split over a few worker
processes, one native vector env each (``make_native_vec_env(..., processes=P)``): sub-env i
gets the kwargs, seed and episodes it would get in one process (tested), so the training
results do not depend on ``processes``; the two cores of this machine step in parallel.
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

__all__ = ["NativeVecEnv", "SubprocNativeVecEnv", "make_native_vec_env"]


def _index_list(indices, num_envs: int) -> list[int]:
    """SB3's ``indices`` argument (None: all, an int, or a sequence) as a list of ints."""
    if indices is None:
        return list(range(num_envs))
    if isinstance(indices, (int, np.integer)):
        return [int(indices)]
    return [int(i) for i in indices]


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

    def reset_with(self, seeds: Sequence[int | None], options: Sequence[dict]) -> np.ndarray:
        """:meth:`reset` with one seed and one options dict per sub-env, as :meth:`seed` and
        ``set_options`` leave them for the next reset: how a :class:`SubprocNativeVecEnv`
        worker passes on the seeds and options of its share of the sub-envs."""
        self._seeds, self._options = list(seeds), list(options)
        return self.reset()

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
        return _index_list(indices, self.num_envs)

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


class _RemoteError:
    """An exception raised in a worker, sent back to be raised in the main process."""

    def __init__(self, exc: Exception) -> None:
        self.exc = exc


def _recv(remote):
    msg = remote.recv()
    if isinstance(msg, _RemoteError):
        raise msg.exc
    return msg


def _worker(remote, parent_remote, spec: dict) -> None:
    """A :class:`SubprocNativeVecEnv` worker: one :class:`NativeVecEnv`, commands over a pipe.
    SIGINT and SIGTERM are ignored (the main process stops training, saves, then closes)."""
    import signal

    from .common import STOP_SIGNALS

    parent_remote.close()
    for signum in STOP_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    venv = make_native_vec_env(processes=1, **spec)
    try:
        while True:
            cmd, data = remote.recv()
            if cmd == "close":
                break
            try:  # a bad input is the caller's ValueError, and the worker lives on
                if cmd == "step":
                    venv.step_async(data)
                    remote.send(venv.step_wait())
                elif cmd == "reset":
                    obs = venv.reset_with(*data)
                    remote.send((obs, venv.reset_infos))
                elif cmd == "spaces":
                    remote.send((venv.observation_space, venv.action_space))
                elif cmd == "call":
                    method, args, kwargs = data
                    remote.send(getattr(venv, method)(*args, **kwargs))
                else:
                    raise ValueError(f"unknown command {cmd!r}")
            except Exception as exc:  # noqa: BLE001 - sent back and raised there
                remote.send(_RemoteError(exc))
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        venv.close()
        remote.close()


class SubprocNativeVecEnv(VecEnv):
    """An SB3 VecEnv of ``n_envs`` sub-envs split over ``processes`` worker processes, each a
    :class:`NativeVecEnv` over its share (module docstring). Sub-env i is the i-th of the
    concatenation: its kwargs are entry ``i % len`` of ``env_kwargs_per_env``, its seed at a
    reset ``seed + i`` after :meth:`seed`, as in one process."""

    def __init__(self, env_id: str, n_envs: int, processes: int, env_kwargs: dict[str, Any],
                 monitor_dir: Path | None = None,
                 env_kwargs_per_env: list[dict[str, Any]] | None = None) -> None:
        import multiprocessing as mp

        from rover_env.vector import per_env_entries

        if not (isinstance(processes, int) and 2 <= processes <= n_envs):
            raise ValueError(f"processes={processes!r} is invalid: must be an int in "
                             f"[2, n_envs={n_envs}]")
        entries = None
        if env_kwargs_per_env is not None:
            given = per_env_entries(env_kwargs_per_env)
            entries = [given[i % len(given)] for i in range(n_envs)]
        bounds = np.linspace(0, n_envs, processes + 1).round().astype(int)
        self.slices = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
        ctx = mp.get_context("forkserver")
        self.remotes, self.processes = [], []
        for k, sl in enumerate(self.slices):
            spec = {"env_id": env_id, "n_envs": sl.stop - sl.start, "seed": sl.start,
                    "env_kwargs": env_kwargs,
                    "env_kwargs_per_env": None if entries is None else entries[sl],
                    "monitor_dir": None if monitor_dir is None else Path(monitor_dir) / f"part{k}"}
            remote, work_remote = ctx.Pipe()
            process = ctx.Process(target=_worker, args=(work_remote, remote, spec), daemon=True)
            process.start()
            work_remote.close()
            self.remotes.append(remote)
            self.processes.append(process)
        self.remotes[0].send(("spaces", None))
        obs_space, act_space = _recv(self.remotes[0])
        super().__init__(n_envs, obs_space, act_space)
        self._actions: np.ndarray | None = None
        self.closed = False

    def reset(self) -> np.ndarray:
        if any(o != self._options[0] for o in self._options[1:]):
            raise ValueError("SubprocNativeVecEnv passes one options dict to all sub-envs; "
                             f"got different ones: {self._options!r}")
        for remote, sl in zip(self.remotes, self.slices):
            remote.send(("reset", (list(self._seeds[sl]), list(self._options[sl]))))
        parts = [_recv(remote) for remote in self.remotes]
        self.reset_infos = [info for _, infos in parts for info in infos]
        self._reset_seeds()
        self._reset_options()
        return np.concatenate([obs for obs, _ in parts])

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions)
        if actions.shape[:1] != (self.num_envs,):
            raise ValueError(f"actions must have {self.num_envs} rows (one per sub-env), got "
                             f"shape {actions.shape}")
        if np.issubdtype(actions.dtype, np.number) and not np.all(np.isfinite(actions)):
            rows = sorted({int(i) for i in np.argwhere(~np.isfinite(actions))[:, 0]})
            raise ValueError(f"actions of sub-envs {rows} are not finite (NaN or inf): no "
                             "sub-env was stepped")
        for remote, sl in zip(self.remotes, self.slices):
            remote.send(("step", actions[sl]))
        self._actions = actions

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        self._actions = None
        parts = [remote.recv() for remote in self.remotes]  # every worker's answer first
        for part in parts:
            if isinstance(part, _RemoteError):
                raise part.exc
        obs, rewards, dones, infos = zip(*parts)
        return (np.concatenate(obs), np.concatenate(rewards), np.concatenate(dones),
                [info for part in infos for info in part])

    def close(self) -> None:
        if self.closed:
            return
        for remote in self.remotes:
            try:
                remote.send(("close", None))
            except (OSError, EOFError):
                pass
        for process in self.processes:
            process.join(10.0)
            if process.is_alive():
                process.terminate()
        self.closed = True

    # ------------------------------------------------------------------ sub-env access
    def _call(self, method: str, indices, *args, **kwargs) -> list[Any]:
        """``method`` of the workers' NativeVecEnvs on the sub-envs ``indices`` (global, in
        that order), each worker called with its local indices."""
        wanted, results = _index_list(indices, self.num_envs), {}
        for k, sl in enumerate(self.slices):
            mine = [i for i in wanted if sl.start <= i < sl.stop]
            if mine:
                local = [i - sl.start for i in mine]
                self.remotes[k].send(("call", (method, args, {**kwargs, "indices": local})))
                out = _recv(self.remotes[k])
                results.update(zip(mine, [None] * len(mine) if out is None else out))
        return [results[i] for i in wanted]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return self._call("get_attr", indices, attr_name)

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        self._call("set_attr", indices, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        return self._call("env_method", indices, method_name, *method_args, **method_kwargs)

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return self._call("env_is_wrapped", indices, wrapper_class)

    def get_images(self) -> Sequence[np.ndarray | None]:
        images = []
        for remote in self.remotes:
            remote.send(("call", ("get_images", (), {})))
            images += list(remote.recv())
        return images


def make_native_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any],
                        monitor_dir: Path | None = None,
                        env_kwargs_per_env: list[dict[str, Any]] | None = None,
                        processes: int = 1):
    """``n_envs`` sub-envs of ``rover_env:<env_id>`` in one native vector env
    (``gym.make_vec(..., vectorization_mode="vector_entry_point")``: the registered time limit
    per sub-env; ``env_kwargs_per_env`` entry ``i % len`` updates sub-env i's kwargs), as an SB3
    VecEnv under a ``VecMonitor`` (episode returns, lengths and ``is_success`` logged to
    ``monitor_dir/native.monitor.csv``), seeded as :func:`train.common.make_vec_env` seeds
    (sub-env i's first reset with ``seed + i``); render mode "rgb_array" unless given.
    ``processes`` >= 2: the sub-envs split over that many worker processes
    (:class:`SubprocNativeVecEnv`; monitor files ``monitor_dir/part<k>/native.monitor.csv``)."""
    if processes != 1:
        venv = SubprocNativeVecEnv(env_id, n_envs, processes, env_kwargs, monitor_dir,
                                   env_kwargs_per_env)
        venv.seed(seed)
        return venv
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
