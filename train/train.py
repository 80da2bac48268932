"""Train a Stable-Baselines3 PPO or SAC policy on RoverSlopeTraverse-v1.

    python -m train.train --algo ppo --seed 1 [--total-timesteps N] [--n-envs 4] [--out runs]
    python -m train.train --resume runs/<run> [--total-timesteps N]   # continue up to N steps

Hyperparameters come from ``train/hyperparams/<algo>.yml`` (RL-Zoo style: one entry per env
id, with ``n_timesteps``, ``policy``, ``n_envs``, ``normalize``, ``env_kwargs``, optional
``env_kwargs_per_env`` (a list: env i's kwargs are updated with entry ``i % len``),
``eval_env_kwargs`` and ``env_wrapper``, and the algorithm's keyword arguments; read by
:func:`train.common.load_hyperparams`). The env kwargs go to ``gym.make`` as they are: a
benchmark condition is ``condition: randomized`` (:mod:`rover_env.conditions`), with any
overriding kwargs beside it (``{condition: randomized, slope_deg_range: [5.0, 30.0]}``).
``--hyperparams FILE`` picks another file: ``train/hyperparams/ppo_residual_v5.yml`` (the
shipped policy's), ``ppo_residual.yml`` (a residual policy on the classical controller,
:mod:`agents.residual`), or a superseded experiment of ``train/hyperparams/archive/``;
command-line flags override them. Each run gets its own folder
``<out>/<algo>_<env>_s<seed>_<time>/`` holding:

* ``config.yml``   the resolved configuration (flags, hyperparameters, versions);
* ``model.zip`` + ``vecnormalize.pkl``   the final model and its VecNormalize statistics;
* ``best_model.zip`` + ``best_vecnormalize.pkl``   the model with the best mean evaluation
  reward (SB3's EvalCallback on the training distribution, deterministic actions; its log also
  records the success rate);
* ``checkpoints/``   periodic ``model_<N>_steps.zip`` + ``model_vecnormalize_<N>_steps.pkl``
  (each checkpoint is evaluable: ``train.evaluate --policy <run>/checkpoints/model_<N>_steps.zip``);
* ``evaluations.npz``   EvalCallback's log, with the success rate (a resumed run appends to it);
* ``tb/``   tensorboard logs (``tensorboard --logdir runs``; with the ``train`` extra, which
  installs tensorboard).

Interrupting: SIGINT (Ctrl-C) or SIGTERM stops training at the next env step, saves
``model.zip`` + ``vecnormalize.pkl`` of that state, closes the workers (terminating any that
do not exit within ``WORKER_CLOSE_TIMEOUT_S``) and exits with status 128 + the signal number
after one line saying what was saved. The SubprocVecEnv workers ignore both signals (a Ctrl-C
reaches the whole process group): the main process alone decides when to stop. A second
signal aborts at once, without saving.

The budget: SB3 collects whole rollouts (PPO: ``n_steps`` x ``n_envs`` env steps; SAC:
``train_freq`` steps x ``n_envs``), so a run trains to ``--total-timesteps`` rounded up to whole
rollouts, counted from the run's first step (``--total-timesteps 12000`` with rollouts of 2048
steps trains 12288), and the log says so when it rounds. Checkpoints and evaluations fall every
``--checkpoint-freq`` / ``--eval-freq`` steps counted from the same start.

Resuming: ``--resume RUN`` continues from the run's newest saved state by ``num_timesteps``
(``model.zip`` or the latest checkpoint, whichever has more steps; the final model on a tie),
up to ``--total-timesteps`` as above: a resumed run ends where the run would have ended had it
not been interrupted, and keeps its checkpoint and evaluation cadence. A state saved in the
middle of a rollout (an interrupt, or a checkpoint between rollout ends) holds the weights of
the last whole rollout; the unfinished rollout was never learned from, so the resumed run
counts from that rollout's start and collects it again. If the run already has the budget's
steps nothing is trained and no file is touched. Only ``--total-timesteps``, ``--device``,
``--torch-threads`` and ``--[no-]progress-bar`` may be given with ``--resume``: the other flags
are the run's own.

``train_summary.json`` (strict JSON): ``num_timesteps``, ``wall_time_s`` (from the command's
start: start-up, learning and saving), ``learn_time_s`` (``model.learn`` alone),
``steps_per_s`` (the steps of this invocation over ``learn_time_s``), ``best_mean_reward``
(``null`` before any evaluation) and ``interrupted_by`` (the signal's name, or ``null``).

``--vec-env native`` runs the training envs in this process as one
:class:`rover_env.vector.RoverSlopeTraverseVectorEnv` (one batched wheel-soil step for all of
them, :mod:`train.native_vec_env`; the default ``sb3`` is SB3's SubprocVecEnv / DummyVecEnv);
the evaluation env, VecNormalize and the checkpoints are the same either way.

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
import math
import platform
import re
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from rover_env import ENV_NAME
from rover_env.cli import command_prog, int_at_least
from rover_env.progress import progress_enabled

from .common import (
    ARCHIVE_DIR,
    STOP_SIGNALS,
    algo_class,
    algo_kwargs,
    close_vec_env,
    load_hyperparams,
    make_vec_env,
    per_env_kwargs,
)

log = logging.getLogger(__name__)

DEFAULT_ENV_ID = ENV_NAME
#: The flags that may be given with --resume (the others are the run's own).
RESUME_FLAGS = ("resume", "total_timesteps", "device", "progress_bar", "torch_threads")


def _existing_file(text: str) -> str:
    if not Path(text).is_file():
        archived = ARCHIVE_DIR / Path(text).name
        hint = f" (superseded configs moved to the archive: {archived})" if archived.is_file() \
            else ""
        raise argparse.ArgumentTypeError(f"{text!r} is not a file{hint}")
    return text


def _run_folder(text: str) -> str:
    if not (Path(text) / "config.yml").is_file():
        raise argparse.ArgumentTypeError(f"{text!r} is not a run folder (no config.yml in it)")
    return text


def _folder_name(text: str) -> str:
    if not text or Path(text).name != text or text in (".", ".."):
        raise argparse.ArgumentTypeError(f"{text!r} is not a folder name")
    return text


def _flag(default: Any, help: str, **argparse_kwargs: Any) -> Any:
    """A TrainConfig field that is also a command-line flag (``argparse_kwargs``: type, choices)."""
    return dataclasses.field(default=default, metadata={"help": help, **argparse_kwargs})


@dataclasses.dataclass
class TrainConfig:
    """Command-line configuration of one training run (each field is a flag; None means the
    YAML's value)."""

    algo: str = _flag("ppo", "algorithm", choices=("ppo", "sac"))
    env_id: str = _flag(DEFAULT_ENV_ID, 'registered env id (without the "rover_env:" prefix)')
    seed: int = _flag(0, "seed of every RNG (SB3, envs, evaluation)",
                      type=int_at_least(0, below=2**32))
    total_timesteps: int | None = _flag(
        None, "training budget in env steps (default: the YAML's n_timesteps)",
        type=int_at_least(1))
    n_envs: int | None = _flag(
        None, "parallel environments, SubprocVecEnv if > 1 (default: the YAML's n_envs)",
        type=int_at_least(1))
    vec_env: str = _flag(
        "sb3", "how the training envs run: sb3 (SB3's SubprocVecEnv if n_envs > 1, else "
        "DummyVecEnv) or native (rover_env.vector: all n_envs in this process, one batched "
        "wheel-soil step; train.native_vec_env)", choices=("sb3", "native"))
    native_processes: int = _flag(
        1, "with --vec-env native: processes the n_envs sub-envs are split over (the same "
        "sub-envs, seeds and episodes as in one process)", type=int_at_least(1))
    out: str = _flag("runs", "folder in which the run folder is created")
    run_name: str | None = _flag(
        None, "name of the run folder (default: <algo>_<env>_s<seed>_<time>)", type=_folder_name)
    hyperparams: str | None = _flag(
        None, "YAML file of hyperparameters (default: train/hyperparams/<algo>.yml)",
        type=_existing_file)
    eval_freq: int = _flag(20000, "evaluate every this many env steps (summed over the envs)",
                           type=int_at_least(1))
    eval_episodes: int = _flag(10, "episodes per evaluation", type=int_at_least(1))
    eval_seed: int = _flag(
        10_000, "seed of the evaluation episodes; every evaluation replays the same ones (a "
        "fixed evaluation set, apart from the reported seeds 0..999 of train.evaluate)",
        type=int_at_least(0, below=2**32))
    checkpoint_freq: int = _flag(100000, "save a checkpoint every this many env steps",
                                 type=int_at_least(1))
    resume: str | None = _flag(None, "run folder to continue from (its config and newest state)",
                               type=_run_folder)
    progress_bar: bool = _flag(True, "show a progress bar (tqdm/rich)")
    device: str = _flag("cpu", "torch device")
    torch_threads: int = _flag(
        1, "torch intra-op threads of the learner (2 x 128 MLPs gain nothing from more; extra "
        "OpenMP threads spin and took a third of a core each beside 3 parallel runs)",
        type=int_at_least(1))


def build_parser() -> argparse.ArgumentParser:
    """The command line: one flag per TrainConfig field. Defaults are left out of the parsed
    namespace (``argparse.SUPPRESS``) so that it holds exactly the flags given."""
    parser = argparse.ArgumentParser(prog=command_prog("train.train"),
                                     description=__doc__.split("\n\n")[0],
                                     argument_default=argparse.SUPPRESS)
    for f in dataclasses.fields(TrainConfig):
        meta = dict(f.metadata)
        help_text = meta.pop("help")
        if "(default:" not in help_text:
            help_text += f" (default: {f.default})"
        flag = f"--{f.name.replace('_', '-')}"
        if f.type in ("bool", bool):
            parser.add_argument(flag, dest=f.name, action=argparse.BooleanOptionalAction,
                                help=help_text)
        else:
            parser.add_argument(flag, dest=f.name, help=help_text, **meta)
    return parser


def _flag_name(field: str) -> str:
    """The command-line spelling of a TrainConfig field (``--[no-]progress-bar`` for a bool)."""
    flag = field.replace("_", "-")
    kind = next(f.type for f in dataclasses.fields(TrainConfig) if f.name == field)
    return f"--[no-]{flag}" if kind in ("bool", bool) else f"--{flag}"


def parse_args(argv=None) -> TrainConfig:
    """Parse and validate the flags; an invalid value or combination exits with argparse's
    usage error naming the flag and the value."""
    parser = build_parser()
    given = vars(parser.parse_args(argv))
    if "resume" in given:
        extra = sorted(set(given) - set(RESUME_FLAGS))
        if extra:
            flags = ", ".join(f"--{name.replace('_', '-')}" for name in extra)
            allowed = ", ".join(_flag_name(name) for name in RESUME_FLAGS if name != "resume")
            parser.error(f"{flags} cannot be given with --resume (a resumed run keeps its own "
                         f"flags; only {allowed})")
    return TrainConfig(**given)


class StopRequest:
    """SIGINT and SIGTERM turned into a request to stop training (while in the ``with``).

    The first signal only records itself (``signum``); training polls it at every env step
    and evaluation step, so that it ends between steps with a consistent model and
    VecNormalize to save. A second signal raises KeyboardInterrupt at once. Outside the main
    thread signals cannot be handled and the handlers are not installed."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopRequest:
        if threading.current_thread() is threading.main_thread():
            self._previous = {s: signal.signal(s, self._handle) for s in STOP_SIGNALS}
        return self

    def __exit__(self, *exc) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}

    def _handle(self, signum: int, frame) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt(f"second signal {signal.Signals(signum).name}")
        self.signum = signum

    @property
    def requested(self) -> bool:
        return self.signum is not None

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum is not None else ""


def _versions() -> dict[str, str]:
    import pybullet  # noqa: F401
    import stable_baselines3
    import torch

    versions = {"python": platform.python_version(), "stable_baselines3": stable_baselines3.__version__,
                "torch": torch.__version__, "gymnasium": gym.__version__, "numpy": np.__version__}
    return {k: str(v) for k, v in versions.items()}


@dataclasses.dataclass(frozen=True)
class SavedState:
    """One saved training state of a run: the model, its VecNormalize pickle, its steps."""

    num_timesteps: int
    model_path: Path
    vecnormalize_path: Path


def saved_states(run_dir: Path) -> list[SavedState]:
    """Every saved state of a run (the final ``model.zip`` and each checkpoint), oldest first by
    ``num_timesteps``; on a tie the final model comes last."""
    from stable_baselines3.common.save_util import load_from_zip_file

    ranked = []
    for path in (run_dir / "checkpoints").glob("model_*_steps.zip"):
        match = re.fullmatch(r"model_(\d+)_steps", path.stem)
        if match is None:
            continue
        steps = int(match[1])
        vn = path.with_name(f"model_vecnormalize_{steps}_steps.pkl")
        ranked.append(((steps, 0), SavedState(steps, path, vn)))
    final = run_dir / "model.zip"
    if final.is_file():
        data, _, _ = load_from_zip_file(final, device="cpu")
        steps = int(data["num_timesteps"])
        ranked.append(((steps, 1), SavedState(steps, final, run_dir / "vecnormalize.pkl")))
    return [state for _, state in sorted(ranked, key=lambda item: item[0])]


def _load_evaluation_history(eval_cb, path: Path, upto_steps: int) -> None:
    """Start ``eval_cb``'s log from the run's ``evaluations.npz`` so that it is appended to,
    not rewritten: the evaluations up to the resumed state's ``upto_steps`` (later ones belong
    to a discarded continuation). ``best_mean_reward`` is the best of all of them, as
    ``best_model.zip`` is."""
    with np.load(path) as previous:
        if previous["timesteps"].size == 0:
            return
        keep = previous["timesteps"] <= upto_steps
        eval_cb.evaluations_timesteps = previous["timesteps"][keep].tolist()
        eval_cb.evaluations_results = previous["results"][keep].tolist()
        eval_cb.evaluations_length = previous["ep_lengths"][keep].tolist()
        if "successes" in previous.files:
            eval_cb.evaluations_successes = previous["successes"][keep].tolist()
        eval_cb.best_mean_reward = float(previous["results"].mean(axis=1).max())


def _callbacks(cfg: TrainConfig, run_dir: Path, eval_venv, n_envs: int, normalize: bool,
               stop: StopRequest):
    """Evaluation (best model + its VecNormalize), checkpoints (model + VecNormalize) and the
    stop request, as one CallbackList."""
    from stable_baselines3.common.callbacks import (
        BaseCallback,
        CallbackList,
        CheckpointCallback,
        EvalCallback,
    )

    class _EvaluationAborted(Exception):
        pass

    class OnRunSteps:
        """Counts calls from the run's first step, so that a resumed part keeps the run's
        cadence (every N steps of the run, not N steps after the resume point)."""

        def _on_training_start(self) -> None:
            super()._on_training_start()
            self.n_calls = self.model.num_timesteps // self.model.n_envs

    class RunCheckpoints(OnRunSteps, CheckpointCallback):
        """CheckpointCallback every ``save_freq`` calls of the run."""

    class StoppableEval(OnRunSteps, EvalCallback):
        """EvalCallback that abandons an evaluation in progress when a stop is requested
        (a full evaluation takes up to eval_episodes x 600 env steps)."""

        def _log_success_callback(self, locals_, globals_) -> None:
            if stop.requested:
                raise _EvaluationAborted
            super()._log_success_callback(locals_, globals_)

        def _on_step(self) -> bool:
            if stop.requested:
                return False
            if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
                # every evaluation replays the same episodes: a fixed evaluation set
                self.eval_env.seed(cfg.eval_seed)
            try:
                return super()._on_step()
            except _EvaluationAborted:
                return False

    class SaveBestNormalization(BaseCallback):
        """Called by EvalCallback on a new best model: save its VecNormalize beside it."""

        def _on_step(self) -> bool:
            if normalize:
                self.model.get_vec_normalize_env().save(str(run_dir / "best_vecnormalize.pkl"))
            return True

    class StopOnRequest(BaseCallback):
        """Ends model.learn() at the env step after a stop request."""

        def _on_step(self) -> bool:
            return not stop.requested

    eval_cb = StoppableEval(
        eval_venv, n_eval_episodes=cfg.eval_episodes, eval_freq=max(cfg.eval_freq // n_envs, 1),
        best_model_save_path=str(run_dir), log_path=str(run_dir), deterministic=True,
        callback_on_new_best=SaveBestNormalization(), verbose=0,
    )
    ckpt_cb = RunCheckpoints(
        save_freq=max(cfg.checkpoint_freq // n_envs, 1), save_path=str(run_dir / "checkpoints"),
        name_prefix="model", save_vecnormalize=normalize,
    )
    return eval_cb, CallbackList([StopOnRequest(), eval_cb, ckpt_cb])


def _tensorboard_dir(run_dir: Path) -> str | None:
    """``<run>/tb`` when tensorboard is installed (the train extra), else None: no logs."""
    try:
        from torch.utils.tensorboard import SummaryWriter  # noqa: F401  (what SB3 writes with)
    except ImportError:
        log.info("tensorboard is not installed: no tb/ logs (pip install 'rover_env[train]')")
        return None
    return str(run_dir / "tb")


def wrapper_spec_of(hp: dict[str, Any]) -> dict | None:
    """The hyperparameters' ``env_wrapper`` (None or empty: none)."""
    return hp.get("env_wrapper") or None


def rollout_steps(model) -> int | None:
    """Env steps per rollout of an SB3 model (all envs together): the unit its ``learn`` counts
    in; None when it collects whole episodes (an off-policy ``train_freq`` in episodes)."""
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
    from stable_baselines3.common.type_aliases import TrainFrequencyUnit

    if isinstance(model, OnPolicyAlgorithm):
        return model.n_steps * model.n_envs
    train_freq = getattr(model, "train_freq", None)
    if train_freq is not None and train_freq.unit == TrainFrequencyUnit.STEP:
        return train_freq.frequency * model.n_envs
    return None


def train(cfg: TrainConfig, started_s: float | None = None) -> Path:
    """Run one training (or continue one, ``cfg.resume``); returns the run folder.
    ``started_s``: the command's start (``time.perf_counter()``) for ``wall_time_s``; default
    now.

    On SIGINT/SIGTERM it saves the state reached and raises SystemExit(128 + signal number)
    (see the module docstring)."""
    started_s = time.perf_counter() if started_s is None else started_s
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    state = None
    if cfg.resume is not None:
        run_dir = Path(cfg.resume)
        saved = yaml.safe_load((run_dir / "config.yml").read_text())
        flags = dict(saved["flags"], resume=cfg.resume, progress_bar=cfg.progress_bar,
                     device=cfg.device, torch_threads=cfg.torch_threads)
        if cfg.total_timesteps is not None:
            flags["total_timesteps"] = cfg.total_timesteps
        cfg = TrainConfig(**flags)
        hp = saved["hyperparams"]
        states = saved_states(run_dir)
        if not states:
            raise FileNotFoundError(f"no checkpoint or model.zip to resume in {run_dir}")
        state = states[-1]
    else:
        hp = load_hyperparams(cfg.algo, cfg.env_id, cfg.hyperparams)
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        name = cfg.run_name if cfg.run_name is not None else f"{cfg.algo}_{cfg.env_id}_s{cfg.seed}_{stamp}"
        run_dir = Path(cfg.out) / name
    total = cfg.total_timesteps if cfg.total_timesteps is not None else hp["n_timesteps"]
    n_envs = cfg.n_envs if cfg.n_envs is not None else hp.get("n_envs", 1)
    done_steps = state.num_timesteps if state is not None else 0
    remaining = total - done_steps
    if remaining <= 0:
        # never overwrite a run's newest weights, not even with themselves
        print(f"nothing to train: {run_dir} is at {done_steps} steps >= the budget of {total} "
              "(give a larger --total-timesteps to continue)")
        return run_dir
    env_kwargs = dict(hp.get("env_kwargs") or {})
    kwargs_per_env = per_env_kwargs(hp.get("env_kwargs_per_env"))
    eval_kwargs = dict(hp["eval_env_kwargs"] or {}) if "eval_env_kwargs" in hp else env_kwargs
    normalize = hp.get("normalize", False)
    norm_kwargs = normalize if isinstance(normalize, dict) else {}
    normalize = bool(normalize)
    if cfg.vec_env == "native" and wrapper_spec_of(hp):
        raise ValueError(f"--vec-env native cannot apply the YAML's env_wrapper "
                         f"{hp['env_wrapper']!r} (a wrapper of single envs); use --vec-env sb3")
    if state is None:
        run_dir.mkdir(parents=True, exist_ok=False)
        resolved = {"flags": dataclasses.asdict(cfg), "hyperparams": hp,
                    "resolved": {"total_timesteps": total, "n_envs": n_envs},
                    "command": "python -m train.train " + " ".join(sys.argv[1:]),
                    "versions": _versions()}
        (run_dir / "config.yml").write_text(yaml.safe_dump(resolved, sort_keys=False))
    elif normalize and not state.vecnormalize_path.is_file():
        raise FileNotFoundError(f"{state.model_path} has no VecNormalize statistics "
                                f"({state.vecnormalize_path} is missing)")

    import torch

    torch.set_num_threads(cfg.torch_threads)
    set_random_seed(cfg.seed)
    wrapper = hp.get("env_wrapper")
    # a resumed run logs its episodes beside the first part's, never over them
    monitor_dir = run_dir / "monitor"
    if state is not None:
        parts = sorted(run_dir.glob("monitor_resume*"))
        monitor_dir = run_dir / f"monitor_resume{len(parts) + 1}"
    venv = eval_venv = None
    with StopRequest() as stop:
        try:
            if cfg.vec_env == "native":
                from .native_vec_env import make_native_vec_env

                venv = make_native_vec_env(cfg.env_id, n_envs, cfg.seed, env_kwargs, monitor_dir,
                                           processes=cfg.native_processes,
                                           env_kwargs_per_env=kwargs_per_env)
            else:
                venv = make_vec_env(cfg.env_id, n_envs, cfg.seed, env_kwargs, monitor_dir,
                                    wrapper, env_kwargs_per_env=kwargs_per_env)
            eval_venv = make_vec_env(cfg.env_id, 1, cfg.eval_seed, eval_kwargs,
                                     env_wrapper=wrapper, seed_each_episode=True)
            algo_cls = algo_class(cfg.algo)
            if state is not None:
                if normalize:
                    venv = VecNormalize.load(str(state.vecnormalize_path), venv)
                model = algo_cls.load(str(state.model_path), env=venv, device=cfg.device)
                log.info("resuming %s from %s (%d steps done)", run_dir, state.model_path,
                         model.num_timesteps)
            else:
                if normalize:
                    venv = VecNormalize(venv, **norm_kwargs)
                model = algo_cls(hp["policy"], venv, seed=cfg.seed, device=cfg.device,
                                 tensorboard_log=_tensorboard_dir(run_dir), verbose=0,
                                 **algo_kwargs(hp))
            if normalize:
                eval_venv = VecNormalize(eval_venv, training=False, norm_reward=False,
                                         **{k: v for k, v in norm_kwargs.items() if k != "norm_reward"})
            rollout = rollout_steps(model)
            start = 0 if state is None else int(model.num_timesteps)
            budget = total
            if rollout is not None:
                start -= start % rollout  # an unfinished rollout is collected again
                budget = -(-total // rollout) * rollout
            model.num_timesteps = start
            eval_cb, callbacks = _callbacks(cfg, run_dir, eval_venv, n_envs, normalize, stop)
            if state is not None and (run_dir / "evaluations.npz").is_file():
                _load_evaluation_history(eval_cb, run_dir / "evaluations.npz", start)
            rounded = (f" (the budget of {total} rounded up to whole rollouts of {rollout} "
                       "steps)" if budget != total else "")
            log.info("training %s: steps %d to %d%s", run_dir, start, budget, rounded)
            t0 = time.perf_counter()
            model.learn(total_timesteps=budget - start, callback=callbacks,
                        progress_bar=progress_enabled(cfg.progress_bar),
                        reset_num_timesteps=state is None, tb_log_name=cfg.algo)
            learn_s = time.perf_counter() - t0
            model.save(str(run_dir / "model.zip"))
            if normalize:
                model.get_vec_normalize_env().save(str(run_dir / "vecnormalize.pkl"))
        finally:
            for v in (venv, eval_venv):
                if v is not None:
                    close_vec_env(v)
    steps = int(model.num_timesteps)
    best = float(eval_cb.best_mean_reward)
    wall_s = time.perf_counter() - started_s
    summary = {"num_timesteps": steps, "wall_time_s": wall_s, "learn_time_s": learn_s,
               "steps_per_s": (steps - start) / learn_s if learn_s > 0 else None,
               "best_mean_reward": best if math.isfinite(best) else None,
               "interrupted_by": stop.name or None}
    (run_dir / "train_summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False))
    if stop.requested:
        saved_files = "model.zip + vecnormalize.pkl" if normalize else "model.zip"
        redo = (f"; a resumed run collects the unfinished rollout again from step "
                f"{steps - steps % rollout}" if rollout is not None and steps % rollout else "")
        print(f"interrupted by {stop.name} at {steps} steps: saved {saved_files} in {run_dir} "
              f"(continue with: {command_prog('train.train')} --resume {run_dir}{redo})")
        raise SystemExit(128 + stop.signum)
    print(f"run written to {run_dir} ({steps} steps in {wall_s:.0f} s)")
    return run_dir


def main(argv=None) -> Path:
    started_s = time.perf_counter()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    return train(parse_args(argv), started_s)


if __name__ == "__main__":
    main()
