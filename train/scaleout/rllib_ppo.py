"""PPO on RoverSlopeTraverse-v1 with RLlib's new API stack (RLModule, Learner, EnvRunner).

    python -m train.scaleout.rllib_ppo --iterations 20 --num-env-runners 2 --out runs/rllib_ppo
    python -m train.scaleout.rllib_ppo --address HEAD_IP:6379 --num-env-runners 16 --train-batch-size 16000

An example of running the env past one machine: the env runners (Ray actors, one CPU each)
collect episodes in parallel, on a cluster with ``--address``; the env is the one registered
by :func:`rover_env.rllib.register`, with ``--env-config`` as its ``gym.make`` kwargs (default:
the training distribution of ``train/hyperparams/ppo.yml``, train.evaluate's "randomized"
condition). Each iteration's sampled steps and mean episode return are printed; the algorithm
is saved to ``--out`` at the end (``Algorithm.from_checkpoint(path)`` restores it).

The SB3 pipeline (``train.train``, ``train.evaluate``) remains the project's reference: this
script does not write VecNormalize statistics or an SB3 model, and its policy is not evaluated
by ``train.evaluate``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from rover_env import ENV_NAME
from rover_env.cli import command_prog, int_at_least, positive_float
from train.common import default_hyperparams_path, load_hyperparams

from . import ray_backend

HYPERPARAMS = default_hyperparams_path("ppo")


def default_env_config() -> dict[str, Any]:
    """The SB3 training distribution: ``env_kwargs`` of ``train/hyperparams/ppo.yml`` (the
    benchmark's ``{"condition": "randomized"}``)."""
    return dict(load_hyperparams("ppo", ENV_NAME, HYPERPARAMS).get("env_kwargs") or {})


def _env_config(text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not JSON: {exc}") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"{text!r} is not a JSON object of env kwargs")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=command_prog("train.scaleout.rllib_ppo"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--iterations", type=int_at_least(1), default=10,
                        help="algo.train() calls (default: 10)")
    parser.add_argument("--num-env-runners", type=int_at_least(0), default=2,
                        help="remote env runners, one CPU each; 0 samples in the driver "
                             "(default: 2)")
    parser.add_argument("--train-batch-size", type=int_at_least(1), default=4000,
                        help="env steps per iteration, over all env runners (default: 4000)")
    parser.add_argument("--minibatch-size", type=int_at_least(1), default=128,
                        help="SGD minibatch size, <= --train-batch-size (default: 128)")
    parser.add_argument("--num-epochs", type=int_at_least(1), default=10,
                        help="passes over each train batch (default: 10)")
    parser.add_argument("--lr", type=positive_float, default=3e-4,
                        help="learning rate (default: 3e-4)")
    parser.add_argument("--seed", type=int_at_least(0, below=2**32), default=0,
                        help="seed of RLlib's RNGs and of the env runners' envs (default: 0)")
    parser.add_argument("--env-config", type=_env_config, default=None,
                        help="gym.make kwargs of the env as a JSON object, e.g. "
                             "'{\"slope_deg\": 15, \"max_episode_steps\": 200}' (default: the "
                             "env_kwargs of train/hyperparams/ppo.yml)")
    parser.add_argument("--max-episode-steps", type=int_at_least(1), default=None,
                        help="shorter episodes than the registered 600 steps (added to the "
                             "env config)")
    parser.add_argument("--address", default=None,
                        help="Ray cluster to join (e.g. HEAD_IP:6379); default: start a local "
                             "Ray with this machine's cores")
    parser.add_argument("--out", type=Path, required=True,
                        help="folder the final checkpoint is saved to")
    return parser


def parse_args(argv=None) -> argparse.Namespace:
    """Parse and cross-check the flags (argparse's usage error naming the flag and value)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.minibatch_size > args.train_batch_size:
        parser.error(f"argument --minibatch-size: {args.minibatch_size} is larger than "
                     f"--train-batch-size {args.train_batch_size}")
    if args.address is not None and not args.address.strip():
        parser.error("argument --address: must not be empty")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"argument --out: {str(args.out)!r} exists and is not a folder")
    if not ray_backend.ray_available():
        parser.error("Ray is not installed: python -m train.scaleout.rllib_ppo needs the ray extra "
                     f"({ray_backend.INSTALL_HINT})")
    env_config = dict(args.env_config) if args.env_config is not None else default_env_config()
    if args.max_episode_steps is not None:
        env_config["max_episode_steps"] = args.max_episode_steps
    args.env_config = env_config
    return args


def build_config(args: argparse.Namespace):
    """The PPOConfig of the flags (RLlib's new API stack, torch)."""
    from ray.rllib.algorithms.ppo import PPOConfig

    from rover_env.rllib import register

    return (
        PPOConfig()
        .environment(register(), env_config=args.env_config)
        .framework("torch")
        .env_runners(num_env_runners=args.num_env_runners)
        .training(train_batch_size=args.train_batch_size, minibatch_size=args.minibatch_size,
                  num_epochs=args.num_epochs, lr=args.lr)
        .debugging(seed=args.seed)
    )


def main(argv=None) -> dict[str, Any]:
    """Train; returns {"checkpoint": path, "history": per-iteration metrics}."""
    args = parse_args(argv)
    from ray.rllib.utils.metrics import (
        ENV_RUNNER_RESULTS,
        EPISODE_RETURN_MEAN,
        NUM_ENV_STEPS_SAMPLED_LIFETIME,
    )

    started = ray_backend.init(args.address)
    algo = None
    try:
        algo = build_config(args).build_algo()
        history = []
        for i in range(1, args.iterations + 1):
            result = algo.train()
            runners = result.get(ENV_RUNNER_RESULTS, {})
            row = {"iteration": i,
                   "env_steps": int(result.get(NUM_ENV_STEPS_SAMPLED_LIFETIME,
                                               runners.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, 0))),
                   "episode_return_mean": float(runners.get(EPISODE_RETURN_MEAN, math.nan))}
            history.append(row)
            print(f"iteration {i}: {row['env_steps']} env steps, mean episode return "
                  f"{row['episode_return_mean']:.2f}")
        checkpoint = Path(algo.save_to_path(str(args.out.resolve())))
        print(f"checkpoint saved to {checkpoint}")
    finally:
        if algo is not None:
            algo.stop()
        if started:
            import ray

            ray.shutdown()
    return {"checkpoint": checkpoint, "history": history}


if __name__ == "__main__":
    main()
