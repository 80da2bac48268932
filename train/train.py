"""Train a Stable-Baselines3 PPO or SAC policy on RoverSlopeTraverse-v0.

    python -m train.train --algo ppo --seed 1 [--total-timesteps N] [--n-envs 4] [--out runs]
    python -m train.train --resume runs/<run> [--total-timesteps N]   # continue up to N steps

Hyperparameters come from ``train/hyperparams/<algo>.yml`` (RL-Zoo style: one entry per env
id, with ``n_timesteps``, ``policy``, ``n_envs``, ``normalize``, ``env_kwargs``, an optional
``env_wrapper`` and the algorithm's keyword arguments); ``--hyperparams FILE`` picks another
file (``train/hyperparams/ppo_residual.yml``: a residual policy on the classical controller,
:mod:`agents.residual`); command-line flags override them. Each run gets its own folder
``<out>/<algo>_<env>_s<seed>_<time>/`` holding:

* ``config.yml``   the resolved configuration (flags, hyperparameters, versions);
* ``model.zip`` + ``vecnormalize.pkl``   the final model and its VecNormalize statistics;
* ``best_model.zip`` + ``best_vecnormalize.pkl``   the model with the best mean evaluation
  reward (SB3's EvalCallback on the training distribution, deterministic actions; its log also
  records the success rate);
* ``checkpoints/``   periodic model + VecNormalize checkpoints (``--resume`` takes the latest);
* ``evaluations.npz``   EvalCallback's log, with the success rate;
* ``tb/``   tensorboard logs (``tensorboard --logdir runs``).

All randomness is seeded from ``--seed`` (SB3's ``set_random_seed``, the env seeds and the
evaluation seeds). SubprocVecEnv children re-create the env with ``gym.make("rover_env:...")``,
which imports and registers the package.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import json
import logging
import platform
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

log = logging.getLogger(__name__)

HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
DEFAULT_ENV_ID = "RoverSlopeTraverse-v0"
_SPECIAL_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "env_kwargs", "eval_env_kwargs",
                 "env_wrapper")


@dataclasses.dataclass
class TrainConfig:
    """Command-line configuration of one training run (each field is a flag)."""

    algo: str = "ppo"
    """ppo or sac"""
    env_id: str = DEFAULT_ENV_ID
    """registered env id (without the "rover_env:" prefix)"""
    seed: int = 0
    """seed of every RNG (SB3, envs, evaluation)"""
    total_timesteps: int | None = None
    """training budget in env steps (default: the YAML's n_timesteps)"""
    n_envs: int | None = None
    """parallel environments, SubprocVecEnv if > 1 (default: the YAML's n_envs)"""
    out: str = "runs"
    """folder in which the run folder is created"""
    run_name: str | None = None
    """name of the run folder (default: <algo>_<env>_s<seed>_<time>)"""
    hyperparams: str | None = None
    """YAML file of hyperparameters (default: train/hyperparams/<algo>.yml)"""
    eval_freq: int = 20000
    """evaluate every this many env steps (summed over the envs)"""
    eval_episodes: int = 10
    """episodes per evaluation"""
    checkpoint_freq: int = 100000
    """save a checkpoint every this many env steps"""
    resume: str | None = None
    """run folder to continue from (its config and latest checkpoint or model)"""
    progress_bar: bool = True
    """show a progress bar (tqdm/rich)"""
    device: str = "cpu"
    """torch device"""


def parse_args(argv=None) -> TrainConfig:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for f in dataclasses.fields(TrainConfig):
        help_text = _field_docs().get(f.name, "")
        if f.type in ("bool", bool):
            parser.add_argument(f"--{f.name.replace('_', '-')}", dest=f.name,
                                action=argparse.BooleanOptionalAction, default=f.default,
                                help=help_text)
        else:
            kind = int if "int" in str(f.type) else str
            parser.add_argument(f"--{f.name.replace('_', '-')}", dest=f.name, type=kind,
                                default=f.default, help=help_text)
    return TrainConfig(**vars(parser.parse_args(argv)))


def _field_docs() -> dict[str, str]:
    """Field docstrings of TrainConfig (the string literal after each field)."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(TrainConfig))
    docs, body = {}, tree.body[0].body
    for node, nxt in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(nxt, ast.Expr) and isinstance(
                getattr(nxt, "value", None), ast.Constant):
            docs[node.target.id] = str(nxt.value.value)
    return docs


def load_hyperparams(algo: str, env_id: str, path: str | None = None) -> dict[str, Any]:
    """The YAML entry of ``env_id`` for ``algo``; ValueError if missing."""
    if algo not in ("ppo", "sac"):
        raise ValueError(f"algo={algo!r} is invalid: must be 'ppo' or 'sac'")
    path = Path(path) if path else HYPERPARAMS_DIR / f"{algo}.yml"
    table = yaml.safe_load(path.read_text())
    if env_id not in table:
        raise ValueError(f"env_id={env_id!r} has no entry in {path} (has {sorted(table)})")
    return dict(table[env_id])


def resolve_wrapper(spec: dict[str, dict] | None):
    """``{"module.Class": {kwargs}}`` (RL-Zoo's env_wrapper) -> (class, kwargs), or (None, None)."""
    if not spec:
        return None, None
    if len(spec) != 1:
        raise ValueError(f"env_wrapper={spec!r} is invalid: must name exactly one wrapper class")
    import importlib

    (path, kwargs), = spec.items()
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name), dict(kwargs or {})


def make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any],
                 monitor_dir: Path | None = None, env_wrapper: dict | None = None):
    """n_envs Monitor-wrapped copies of ``rover_env:<env_id>`` (then the optional
    ``env_wrapper``), SubprocVecEnv if n_envs > 1."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    wrapper_class, wrapper_kwargs = resolve_wrapper(env_wrapper)
    return sb3_make_vec_env(
        f"rover_env:{env_id}", n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
        monitor_dir=str(monitor_dir) if monitor_dir else None,
        monitor_kwargs={"info_keywords": ("is_success",)},
        wrapper_class=wrapper_class, wrapper_kwargs=wrapper_kwargs,
        vec_env_cls=SubprocVecEnv if n_envs > 1 else DummyVecEnv,
        vec_env_kwargs={"start_method": "forkserver"} if n_envs > 1 else None,
    )


def _algo_class(algo: str):
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


def _versions() -> dict[str, str]:
    import pybullet  # noqa: F401
    import stable_baselines3
    import torch

    versions = {"python": platform.python_version(), "stable_baselines3": stable_baselines3.__version__,
                "torch": torch.__version__, "gymnasium": gym.__version__, "numpy": np.__version__}
    return {k: str(v) for k, v in versions.items()}


def _latest_checkpoint(run_dir: Path) -> tuple[Path, Path]:
    """The newest (model, vecnormalize) pair of a run: last checkpoint or the final model."""
    ckpts = sorted((run_dir / "checkpoints").glob("model_*_steps.zip"),
                   key=lambda p: int(p.stem.split("_")[-2]))
    if ckpts:
        steps = ckpts[-1].stem.split("_")[-2]
        return ckpts[-1], run_dir / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"
    if (run_dir / "model.zip").is_file():
        return run_dir / "model.zip", run_dir / "vecnormalize.pkl"
    raise FileNotFoundError(f"no checkpoint or model.zip to resume in {run_dir}")


def train(cfg: TrainConfig) -> Path:
    """Run one training; returns the run folder."""
    from stable_baselines3.common.callbacks import (
        BaseCallback,
        CallbackList,
        CheckpointCallback,
        EvalCallback,
    )
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    if cfg.resume:
        run_dir = Path(cfg.resume)
        saved = yaml.safe_load((run_dir / "config.yml").read_text())
        flags = saved["flags"]
        flags.update(resume=cfg.resume, progress_bar=cfg.progress_bar, device=cfg.device)
        if cfg.total_timesteps:
            flags["total_timesteps"] = cfg.total_timesteps
        cfg = TrainConfig(**flags)
        hp = saved["hyperparams"]
    else:
        hp = load_hyperparams(cfg.algo, cfg.env_id, cfg.hyperparams)
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        run_dir = Path(cfg.out) / (cfg.run_name or f"{cfg.algo}_{cfg.env_id}_s{cfg.seed}_{stamp}")
        run_dir.mkdir(parents=True, exist_ok=False)
    total = int(cfg.total_timesteps or hp["n_timesteps"])
    n_envs = int(cfg.n_envs or hp.get("n_envs", 1))
    env_kwargs = dict(hp.get("env_kwargs") or {})
    eval_kwargs = dict(hp.get("eval_env_kwargs") or env_kwargs)
    normalize = hp.get("normalize", False)
    norm_kwargs = normalize if isinstance(normalize, dict) else {}
    algo_kwargs = {k: v for k, v in hp.items() if k not in _SPECIAL_KEYS}
    if not cfg.resume:
        resolved = {"flags": dataclasses.asdict(cfg), "hyperparams": hp,
                    "resolved": {"total_timesteps": total, "n_envs": n_envs},
                    "command": "python -m train.train " + " ".join(sys.argv[1:]),
                    "versions": _versions()}
        (run_dir / "config.yml").write_text(yaml.safe_dump(resolved, sort_keys=False))

    set_random_seed(cfg.seed)
    wrapper = hp.get("env_wrapper")
    # a resumed run logs its episodes beside the first part's, never over them
    monitor_dir = run_dir / "monitor"
    if cfg.resume:
        parts = sorted(run_dir.glob("monitor_resume*"))
        monitor_dir = run_dir / f"monitor_resume{len(parts) + 1}"
    venv = make_vec_env(cfg.env_id, n_envs, cfg.seed, env_kwargs, monitor_dir, wrapper)
    eval_venv = make_vec_env(cfg.env_id, 1, cfg.seed + 10_000, eval_kwargs, env_wrapper=wrapper)
    algo_cls = _algo_class(cfg.algo)
    if cfg.resume:
        model_path, vn_path = _latest_checkpoint(run_dir)
        venv = VecNormalize.load(str(vn_path), venv) if normalize else venv
        model = algo_cls.load(str(model_path), env=venv, device=cfg.device)
        log.info("resuming %s from %s (%d steps done)", run_dir, model_path, model.num_timesteps)
    else:
        if normalize:
            venv = VecNormalize(venv, **norm_kwargs)
        model = algo_cls(hp["policy"], venv, seed=cfg.seed, device=cfg.device,
                         tensorboard_log=str(run_dir / "tb"), verbose=0, **algo_kwargs)
    if normalize:
        eval_venv = VecNormalize(eval_venv, training=False, norm_reward=False,
                                 **{k: v for k, v in norm_kwargs.items() if k != "norm_reward"})

    class _SaveBestNormalization(BaseCallback):
        """Called by EvalCallback on a new best model: save its VecNormalize beside it."""

        def _on_step(self) -> bool:
            if normalize:
                self.model.get_vec_normalize_env().save(str(run_dir / "best_vecnormalize.pkl"))
            return True

    eval_cb = EvalCallback(
        eval_venv, n_eval_episodes=cfg.eval_episodes, eval_freq=max(cfg.eval_freq // n_envs, 1),
        best_model_save_path=str(run_dir), log_path=str(run_dir), deterministic=True,
        callback_on_new_best=_SaveBestNormalization(), verbose=0,
    )
    ckpt_cb = CheckpointCallback(
        save_freq=max(cfg.checkpoint_freq // n_envs, 1), save_path=str(run_dir / "checkpoints"),
        name_prefix="model", save_vecnormalize=bool(normalize),
    )
    if cfg.resume and (run_dir / "evaluations.npz").is_file():
        # keep best_model.zip the best of the whole run, not of the resumed part
        previous = np.load(run_dir / "evaluations.npz")["results"]
        eval_cb.best_mean_reward = float(previous.mean(axis=1).max())
    # a resumed run trains up to the budget, not the budget again
    remaining = total - int(model.num_timesteps) if cfg.resume else total
    t0 = time.perf_counter()
    try:
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=CallbackList([eval_cb, ckpt_cb]),
                        progress_bar=cfg.progress_bar, reset_num_timesteps=not cfg.resume,
                        tb_log_name=cfg.algo)
        wall_s = time.perf_counter() - t0
        model.save(str(run_dir / "model.zip"))
        if normalize:
            model.get_vec_normalize_env().save(str(run_dir / "vecnormalize.pkl"))
    finally:
        venv.close()
        eval_venv.close()
    summary = {"num_timesteps": int(model.num_timesteps), "wall_time_s": wall_s,
               "steps_per_s": (remaining / wall_s) if wall_s > 0 else None,
               "best_mean_reward": float(eval_cb.best_mean_reward)}
    (run_dir / "train_summary.json").write_text(json.dumps(summary, indent=2))
    print(f"run written to {run_dir} ({summary['num_timesteps']} steps in {wall_s:.0f} s)")
    return run_dir


def main(argv=None) -> Path:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    return train(parse_args(argv))


if __name__ == "__main__":
    main()
