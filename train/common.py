"""The library of the train commands: hyperparameter files, the algorithm classes and the VecEnvs
train.train builds. Nothing here is a command (the progress bars are :mod:`rover_env.progress`).

Hyperparameters (RL-Zoo style, one entry per env id): :func:`load_hyperparams` reads an entry
(``train/hyperparams/<algo>.yml`` by default, or any file, e.g. one of
``train/hyperparams/archive/``); :data:`SPECIAL_KEYS` are the keys train.train consumes itself,
:func:`algo_kwargs` the rest (the algorithm's keyword arguments); :func:`algo_class` the SB3
class of ``"ppo"`` / ``"sac"``. An entry's ``env_kwargs`` go to ``gym.make`` as they are: a
benchmark condition is the kwarg ``condition: randomized`` (:mod:`rover_env.conditions`), with
any overriding kwargs beside it.

VecEnvs: :func:`make_vec_env` (as SB3's make_vec_env builds them, plus ``env_kwargs_per_env``),
:func:`close_vec_env` (never hangs on a stuck worker), :class:`EpisodeSeeds`.
"""

from __future__ import annotations

import importlib
import logging
import signal
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from rover_env import ENV_ID, ENV_NAME
from rover_env.vector import per_env_entries, sub_env_kwargs

__all__ = [
    "ALGOS",
    "ARCHIVE_DIR",
    "HYPERPARAMS_DIR",
    "SPECIAL_KEYS",
    "STOP_SIGNALS",
    "WORKER_CLOSE_TIMEOUT_S",
    "EpisodeSeeds",
    "algo_class",
    "algo_kwargs",
    "close_vec_env",
    "default_hyperparams_path",
    "gym_id",
    "hyperparams_files",
    "load_hyperparams",
    "make_env",
    "make_vec_env",
    "per_env_kwargs",
    "resolve_wrapper",
]

log = logging.getLogger(__name__)

#: The shipped and baseline configs; superseded experiments are in :data:`ARCHIVE_DIR`.
HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
ARCHIVE_DIR = HYPERPARAMS_DIR / "archive"
ALGOS = ("ppo", "sac")
#: The keys of a hyperparameters entry that train.train consumes itself (not the algorithm's).
SPECIAL_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "env_kwargs", "eval_env_kwargs",
                "env_kwargs_per_env", "env_wrapper")
#: Seconds a SubprocVecEnv worker gets to exit after "close" before it is terminated.
WORKER_CLOSE_TIMEOUT_S = 5.0
#: The signals that stop training (ignored by SubprocVecEnv workers).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


# ------------------------------------------------------------------ hyperparameters


def default_hyperparams_path(algo: str) -> Path:
    """``train/hyperparams/<algo>.yml``."""
    return HYPERPARAMS_DIR / f"{algo}.yml"


def hyperparams_files(include_archive: bool = True) -> list[Path]:
    """Every hyperparameters YAML (the shipped and baseline configs, then the archive)."""
    files = sorted(HYPERPARAMS_DIR.glob("*.yml"))
    return files + (sorted(ARCHIVE_DIR.glob("*.yml")) if include_archive else [])


def load_hyperparams(algo: str, env_id: str = ENV_NAME,
                     path: str | Path | None = None) -> dict[str, Any]:
    """The YAML entry of ``env_id`` for ``algo`` (default file
    :func:`default_hyperparams_path`); ValueError if missing or if its ``n_timesteps`` /
    ``n_envs`` are not positive integers."""
    if algo not in ALGOS:
        raise ValueError(f"algo={algo!r} is invalid: must be 'ppo' or 'sac'")
    path = Path(path) if path is not None else default_hyperparams_path(algo)
    table = yaml.safe_load(path.read_text())
    if env_id not in table:
        raise ValueError(f"env_id={env_id!r} has no entry in {path} (has {sorted(table)})")
    hp = dict(table[env_id])
    for key, value in (("n_timesteps", hp.get("n_timesteps")), ("n_envs", hp.get("n_envs", 1))):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{path}: {key}={value!r} is invalid: must be an integer >= 1")
    return hp


def algo_kwargs(hp: Mapping[str, Any]) -> dict[str, Any]:
    """The algorithm's keyword arguments of a hyperparameters entry (all but
    :data:`SPECIAL_KEYS`)."""
    return {k: v for k, v in hp.items() if k not in SPECIAL_KEYS}


def algo_class(algo: str):
    """The Stable-Baselines3 class of ``"ppo"`` or ``"sac"``."""
    from stable_baselines3 import PPO, SAC

    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"algo={algo!r} is invalid: must be 'ppo' or 'sac'")
    return classes[algo]


def resolve_wrapper(spec: dict[str, dict] | None):
    """``{"module.Class": {kwargs}}`` (RL-Zoo's env_wrapper) -> (class, kwargs), or (None, None)."""
    if not spec:
        return None, None
    if len(spec) != 1:
        raise ValueError(f"env_wrapper={spec!r} is invalid: must name exactly one wrapper class")
    (path, kwargs), = spec.items()
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name), dict(kwargs or {})


def per_env_kwargs(spec) -> list[dict[str, Any]] | None:
    """The YAML's ``env_kwargs_per_env``: None, or a non-empty list of mappings (validated by
    the rule both VecEnv paths share, :func:`rover_env.vector.per_env_entries`)."""
    return None if spec is None else per_env_entries(spec)


# ------------------------------------------------------------------ envs


def gym_id(env_name: str = ENV_NAME) -> str:
    """The id ``gym.make`` takes from any process for a registered name (``rover_env.ENV_ID``
    for ``rover_env.ENV_NAME``): the module prefix imports the package, which registers it."""
    if env_name == ENV_NAME:
        return ENV_ID
    return f"{ENV_ID.partition(':')[0]}:{env_name}"


class EpisodeSeeds(gym.Wrapper):
    """Seeds every episode: a reset with a seed ``s`` starts the sequence, each following reset
    without one (a VecEnv's automatic reset) uses ``s + 1, s + 2, ...``. Episode ``i`` after
    ``VecEnv.seed(s)`` is then the episode ``reset(seed=s + i)`` of ``train.evaluate``,
    whatever the policy did before it (otherwise the draws of a later episode depend on how
    long the earlier ones ran)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._next_seed: int | None = None

    def reset(self, *, seed: int | None = None, options=None):
        if seed is None and self._next_seed is not None:
            seed = self._next_seed
        if seed is not None:
            self._next_seed = int(seed) + 1
        return self.env.reset(seed=seed, options=options)


def make_env(env_id: str, in_worker: bool, seed_each_episode: bool = False,
             **env_kwargs) -> gym.Env:
    """``gym.make(gym_id(env_id), **env_kwargs)`` as SB3's make_vec_env does it for an id
    (render mode "rgb_array" unless given; ``condition=...`` is an env kwarg like any other).
    In a SubprocVecEnv worker SIGINT and SIGTERM are ignored first: the main process stops
    training, saves, then closes the workers."""
    if in_worker:
        for signum in STOP_SIGNALS:
            signal.signal(signum, signal.SIG_IGN)
    env = gym.make(gym_id(env_id), **{"render_mode": "rgb_array", **env_kwargs})
    return EpisodeSeeds(env) if seed_each_episode else env


def make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any],
                 monitor_dir: Path | None = None, env_wrapper: dict | None = None,
                 seed_each_episode: bool = False,
                 env_kwargs_per_env: list[dict[str, Any]] | None = None):
    """n_envs Monitor-wrapped copies of ``rover_env:<env_id>`` (then the optional
    ``env_wrapper``), SubprocVecEnv if n_envs > 1; ``seed_each_episode``: each env under an
    :class:`EpisodeSeeds` (the evaluation env: a fixed episode set).

    Built as SB3's ``make_vec_env`` builds them (env i: action space seeded with ``seed + i``,
    ``Monitor`` logging to ``monitor_dir/i``, first reset with ``seed + i``), with one addition:
    ``env_kwargs_per_env`` (a list) updates env i's kwargs with its entry ``i % len(list)``, so
    that e.g. every other env draws its conditions from a narrower band."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    wrapper_class, wrapper_kwargs = resolve_wrapper(env_wrapper)
    subprocess = n_envs > 1
    if monitor_dir is not None:
        Path(monitor_dir).mkdir(parents=True, exist_ok=True)

    kwargs_of_rank = sub_env_kwargs(n_envs, env_kwargs, env_kwargs_per_env)

    def env_fn(rank: int):
        kwargs = kwargs_of_rank[rank]

        def init() -> gym.Env:
            env = make_env(env_id, subprocess, seed_each_episode, **kwargs)
            env.action_space.seed(seed + rank)
            env = Monitor(env, filename=str(Path(monitor_dir) / str(rank)) if monitor_dir else None,
                          info_keywords=("is_success",))
            return wrapper_class(env, **wrapper_kwargs) if wrapper_class is not None else env
        return init

    fns = [env_fn(rank) for rank in range(n_envs)]
    venv = (SubprocVecEnv(fns, start_method="forkserver") if subprocess else DummyVecEnv(fns))
    venv.seed(seed)
    return venv


def close_vec_env(venv, timeout_s: float = WORKER_CLOSE_TIMEOUT_S) -> None:
    """Close a VecEnv without ever hanging: SubprocVecEnv workers get "close" and
    ``timeout_s`` in all to exit, then are terminated (and killed if that fails).

    SB3's own ``SubprocVecEnv.close`` waits for a pending step result and joins the workers
    without a timeout, which hangs on a worker that is stuck or gone."""
    from stable_baselines3.common.vec_env import SubprocVecEnv

    base = venv.unwrapped
    if not isinstance(base, SubprocVecEnv):
        venv.close()
        return
    if base.closed:
        return
    deadline = time.monotonic() + timeout_s
    for remote in base.remotes:
        try:
            if base.waiting and remote.poll(max(deadline - time.monotonic(), 0.0)):
                remote.recv()
            remote.send(("close", None))
        except (OSError, EOFError):  # the worker is gone already
            pass
    for process in base.processes:
        process.join(max(deadline - time.monotonic(), 0.0))
        if process.is_alive():
            log.warning("worker %d did not exit within %.0f s: terminating it", process.pid,
                        timeout_s)
            process.terminate()
            process.join(1.0)
        if process.is_alive():
            process.kill()
            process.join()
    for remote in base.remotes:
        remote.close()
    base.waiting = False
    base.closed = True
