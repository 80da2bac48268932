"""Fine-tune a distilled student with PPO on the benchmark's reward (docs/experiments/student.md).

    python -m train.finetune_student --student runs/student/s1/student.zip \
        --out runs/student/s1_ppo --seed 1 --steps 200000 --select-episodes 100

**What is trained.** The student (:mod:`agents.student`) is ``action = clip(base + scale *
tanh(mlp(z)), -1, 1)`` with ``z`` its normalised history input. PPO fine-tunes the same
network: :class:`StudentFeatureVecEnv` (an SB3 ``VecEnvWrapper``) turns the env's raw
observations into ``z`` (the student's history window, its controller and its normalisation,
all frozen) and takes as action the pre-``tanh`` residual ``u`` (``Box(-U_LIMIT, U_LIMIT)``),
executing ``clip(base + scale * tanh(u), -1, 1)``. The PPO actor (``MlpPolicy``, tanh, the
student's hidden widths) is initialised with the student's weights, so its mean action is the
student's action exactly (tested); its Gaussian exploration noise has the standard deviation
``exp(--log-std)`` on ``u``. The critic is new: ``--critic-warmup-steps`` of PPO with the actor
frozen first, then both are trained. Rewards are normalised (``VecNormalize``, observations
not: ``z`` is already normalised); the env is the native vector env
(:mod:`train.native_vec_env`) with the DAgger runs' conditions cycled over the sub-envs
(``randomized`` and ``hard``, realistic sensing) and training seeds from ``--first-seed``
(200000 by default, disjoint from every report and selection range).

**Selection** (``--select-episodes N``): the student before fine-tuning and the one at each
checkpoint (every ``--checkpoint-steps``) are scored on ``hard`` seeds 1000 .. 1000 + N - 1
(as ``train.distill`` scores its iterations); ``OUT/student.zip`` is the best (ties: the one
before fine-tuning, then the earlier checkpoint), so a fine-tune that does not help returns the
student unchanged, and ``summary.json`` says which.

Writes ``OUT/student_ft<steps>.zip`` at each checkpoint (student files: ``train.evaluate
--policy``, ``export_policy --student``), ``OUT/student.zip``, ``OUT/summary.json`` (command,
arguments, scores, wall times).
"""

from __future__ import annotations

import argparse
import copy
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from rover_env import ENV_NAME
from rover_env.cli import command_prog, int_at_least

__all__ = ["U_LIMIT", "StudentFeatureVecEnv", "main", "ppo_from_student", "student_from_ppo"]

#: Bound of the PPO action (the pre-tanh residual): tanh(20) is 1 in float32, so the bound
#: never changes an executed action.
U_LIMIT = 20.0
#: Training seeds of the fine-tune (disjoint from the report, selection and fresh ranges and
#: from the DAgger runs' 100000 and up).
DEFAULT_FIRST_SEED = 200000


class StudentFeatureVecEnv(VecEnvWrapper):
    """A VecEnv of the plain env seen through a student's input: observations are the
    student's normalised inputs ``z`` (``Box(-CLIP_SIGMA, CLIP_SIGMA, (input_size,))``),
    actions the pre-tanh residual ``u`` (``Box(-U_LIMIT, U_LIMIT, (8,))``), executed as
    ``clip(base + scale * tanh(u), -1, 1)`` with ``base`` the student's controller.

    The history (observation and action windows, the controller's integrators) is the
    student's :class:`~agents.student.StudentFeatures`, reset where an episode starts; a
    ``terminal_observation`` in an info is replaced by its input ``z`` (the ended episode's
    history, for PPO's bootstrap on a time limit)."""

    def __init__(self, venv, net) -> None:
        import gymnasium as gym

        from agents.student import CLIP_SIGMA, StudentFeatures

        self.config = net.config
        self.mean = net.input_mean.detach().numpy().astype(np.float64)
        self.std = net.input_std.detach().numpy().astype(np.float64)
        self.clip_sigma = CLIP_SIGMA
        self.features = StudentFeatures(net.config)
        obs_space = gym.spaces.Box(-CLIP_SIGMA, CLIP_SIGMA, (net.config.input_size,), np.float32)
        act_space = gym.spaces.Box(-U_LIMIT, U_LIMIT, (net.config.action_size,), np.float32)
        super().__init__(venv, observation_space=obs_space, action_space=act_space)
        self._base: np.ndarray | None = None

    def _normalise(self, x: np.ndarray) -> np.ndarray:
        z = np.clip((x - self.mean) / self.std, -self.clip_sigma, self.clip_sigma)
        return z.astype(np.float32)

    def env_action(self, u: np.ndarray) -> np.ndarray:
        """The env action of residuals ``u`` (n, 8) at the current step."""
        u = np.clip(np.asarray(u, dtype=np.float64), -U_LIMIT, U_LIMIT)
        return np.clip(self._base + self.config.scale * np.tanh(u), -1.0, 1.0)

    def reset(self):
        obs = self.venv.reset()
        self.features.reset(self.num_envs)
        x, self._base = self.features(obs, np.ones(self.num_envs, bool))
        return self._normalise(x)

    def step_async(self, actions) -> None:
        action = self.env_action(actions)
        self.features.push_action(action)
        self.venv.step_async(action.astype(np.float32))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i in np.flatnonzero(dones):
            terminal = infos[i].get("terminal_observation")
            if terminal is not None:  # the ended episode's input, without touching the history
                peek = copy.deepcopy(self.features)
                batch = np.array(obs, dtype=np.float64, copy=True)
                batch[i] = terminal
                x_end, _ = peek(batch, np.zeros(self.num_envs, bool))
                infos[i] = {**infos[i], "terminal_observation": self._normalise(x_end[i])}
        x, self._base = self.features(obs, np.asarray(dones, dtype=bool))
        return self._normalise(x), rewards, dones, infos


def _policy_layers(model):
    """(actor's hidden Linear layers, action layer) of an SB3 MlpPolicy."""
    from torch import nn

    hidden = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    return hidden, model.policy.action_net


def _student_layers(net):
    from torch import nn

    linear = [m for m in net.mlp if isinstance(m, nn.Linear)]
    return linear[:-1], linear[-1]


def _copy_weights(src_layers, dst_layers) -> None:
    """Copy (hidden Linear layers, last Linear layer) pairs, as :func:`_policy_layers` and
    :func:`_student_layers` give them, from ``src_layers`` into ``dst_layers``."""
    import torch

    (src_hidden, src_last), (dst_hidden, dst_last) = src_layers, dst_layers
    with torch.no_grad():
        for src, dst in zip([*src_hidden, src_last], [*dst_hidden, dst_last], strict=True):
            dst.weight.copy_(src.weight)
            dst.bias.copy_(src.bias)


def ppo_from_student(net, venv, seed: int, log_std: float = -2.0, **ppo_kwargs):
    """An SB3 PPO on ``venv`` (a :class:`StudentFeatureVecEnv`, possibly under VecNormalize)
    whose actor is ``net``'s MLP (weights copied: the deterministic action is the student's)."""
    from stable_baselines3 import PPO
    from torch import nn

    policy_kwargs = {"net_arch": {"pi": list(net.config.hidden), "vf": list(net.config.hidden)},
                     "activation_fn": nn.Tanh, "log_std_init": log_std}
    model = PPO("MlpPolicy", venv, seed=seed, policy_kwargs=policy_kwargs, verbose=0,
                device="cpu", **ppo_kwargs)
    _copy_weights(_student_layers(net), _policy_layers(model))
    return model


def student_from_ppo(model, net):
    """A copy of the student ``net`` with the PPO actor's weights (its normalisation kept)."""
    out = copy.deepcopy(net)
    _copy_weights(_policy_layers(model), _student_layers(out))
    return out


def _set_actor_trainable(model, trainable: bool) -> None:
    hidden, last = _policy_layers(model)
    for module in [*hidden, last]:
        for p in module.parameters():
            p.requires_grad_(trainable)
    model.policy.log_std.requires_grad_(trainable)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=command_prog("train.finetune_student"),
                                     description="PPO fine-tuning of a distilled student")
    parser.add_argument("--student", type=Path, required=True, help="a student .zip")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seed", type=int_at_least(0), default=1)
    parser.add_argument("--steps", type=int_at_least(1), default=200_000,
                        help="PPO env steps after the critic warm-up")
    parser.add_argument("--critic-warmup-steps", type=int_at_least(0), default=32_768)
    parser.add_argument("--checkpoint-steps", type=int_at_least(1), default=50_000)
    parser.add_argument("--num-envs", type=int_at_least(1), default=16,
                        help="sub-envs of the native vector env")
    parser.add_argument("--conditions", nargs="+", default=["randomized", "hard"],
                        help="cycled over the sub-envs")
    parser.add_argument("--first-seed", type=int_at_least(0), default=DEFAULT_FIRST_SEED)
    parser.add_argument("--log-std", type=float, default=-2.0,
                        help="initial log standard deviation of the pre-tanh residual")
    parser.add_argument("--learning-rate", type=float, default=5e-5)
    parser.add_argument("--n-steps", type=int_at_least(1), default=256,
                        help="rollout steps per sub-env")
    parser.add_argument("--batch-size", type=int_at_least(1), default=512)
    parser.add_argument("--n-epochs", type=int_at_least(1), default=5)
    parser.add_argument("--clip-range", type=float, default=0.1)
    parser.add_argument("--target-kl", type=float, default=0.02)
    parser.add_argument("--select-episodes", type=int_at_least(0), default=0,
                        help="score each checkpoint on hard seeds 1000..1000+N-1 (N <= 100)")
    parser.add_argument("--select-condition", default="hard")
    parser.add_argument("--workers", type=int_at_least(0), default=1,
                        help="processes of the selection episodes (0: this process)")
    parser.add_argument("--torch-threads", type=int_at_least(1), default=1)
    return parser


def _check_args(args) -> None:
    from rover_env.conditions import CONDITIONS

    if not args.student.is_file():
        raise ValueError(f"--student {args.student} is not a file")
    for name in args.conditions:
        if name not in CONDITIONS:
            raise ValueError(f"--conditions {name!r} is invalid: one of {sorted(CONDITIONS)}")
    if args.select_episodes > 100:
        raise ValueError(f"--select-episodes {args.select_episodes} is invalid: must be <= 100 "
                         "(seeds 1000-1099)")
    if not np.isfinite(args.log_std):
        raise ValueError(f"--log-std {args.log_std} is invalid: must be finite")
    for name in ("learning_rate", "clip_range", "target_kl"):
        value = getattr(args, name)
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"--{name.replace('_', '-')} {value} is invalid: must be > 0")


def run(args, argv: list[str] | None = None) -> dict:
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.student import is_student_file, load_student_net, save_student

    from .distill import select_success, worker_pool
    from .native_vec_env import make_native_vec_env

    _check_args(args)
    if not is_student_file(args.student):
        raise ValueError(f"--student {args.student} is not a student file (no student.json)")
    torch.set_num_threads(args.torch_threads)
    net, base_summary = load_student_net(args.student)
    args.out.mkdir(parents=True, exist_ok=True)
    summary = {"command": None if argv is None else " ".join(
                   ["python -m train.finetune_student", *argv]),
               "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
               "base_student": str(args.student), "checkpoints": []}
    t_start = time.perf_counter()
    per_env = [{"condition": c} for c in args.conditions]
    inner = make_native_vec_env(ENV_NAME, args.num_envs, args.first_seed, {},
                                monitor_dir=args.out / "monitor", env_kwargs_per_env=per_env)
    venv = VecNormalize(StudentFeatureVecEnv(inner, net), norm_obs=False, norm_reward=True,
                        gamma=0.99)
    model = ppo_from_student(net, venv, seed=args.seed, log_std=args.log_std,
                             learning_rate=args.learning_rate, n_steps=args.n_steps,
                             batch_size=args.batch_size, n_epochs=args.n_epochs,
                             clip_range=args.clip_range, target_kl=args.target_kl,
                             gamma=0.99, gae_lambda=0.95, ent_coef=0.0, max_grad_norm=0.5)
    paths = {0: args.student}
    try:
        if args.critic_warmup_steps:
            _set_actor_trainable(model, False)
            model.learn(args.critic_warmup_steps)
            _set_actor_trainable(model, True)
        done = 0
        while done < args.steps:
            chunk = min(args.checkpoint_steps, args.steps - done)
            model.learn(chunk, reset_num_timesteps=False)
            done += chunk
            path = args.out / f"student_ft{done}.zip"
            save_student(student_from_ppo(model, net), path,
                         summary={**base_summary, "finetune_steps": done,
                                  "finetune_from": str(args.student)})
            paths[done] = path
            row = {"steps": done, "path": str(path),
                   "wall_s": time.perf_counter() - t_start}
            summary["checkpoints"].append(row)
            print(f"{done} PPO steps: {path} ({row['wall_s']:.0f} s)", flush=True)
    finally:
        venv.close()
    scores: dict[int, float] = {}
    if args.select_episodes:
        with worker_pool(args.workers) as pool:
            for steps, path in paths.items():
                scores[steps] = select_success(pool, str(path), args.select_condition,
                                               args.select_episodes)
                print(f"select {args.select_condition} 1000-{999 + args.select_episodes}: "
                      f"{steps} PPO steps {scores[steps]:.3f}", flush=True)
        summary["select_success"] = {str(k): v for k, v in scores.items()}
    best = (max(scores, key=lambda k: (scores[k], -k)) if scores else max(paths))
    summary["selected_steps"] = best
    shutil.copy(paths[best], args.out / "student.zip")
    summary["wall_s"] = time.perf_counter() - t_start
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    print(f"selected: {best} PPO steps -> {args.out / 'student.zip'}; "
          f"{summary['wall_s']:.0f} s", flush=True)
    return summary


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    return run(build_parser().parse_args(argv), argv)


if __name__ == "__main__":
    main()
