"""Training throughput of PPO on RoverSlopeTraverse-v1 against the number of environments.

    python -m train.studies.throughput [--n-envs 1 2 4] [--native-n-envs 4 8 16 32] [--steps 8192]
        [--repeats 3] [--out FILE.json]

For each ``n_envs`` (SubprocVecEnv when > 1, DummyVecEnv for 1, exactly as ``train.train``
builds them) it trains PPO with ``train/hyperparams/ppo.yml``'s settings for ``--steps`` env
steps after one warm-up rollout, with ``torch.set_num_threads(1)`` in the learner (the env
workers do not use torch), and prints the env steps per second of the whole loop (rollouts and
updates), the median over ``--repeats`` runs. The runs of the different ``n_envs`` are
interleaved so that machine noise hits them alike. ``n_steps`` per env is kept, so the rollout
(and update) size grows with ``n_envs`` as it does in training. ``--native-n-envs`` adds runs
with the native vector env in this process (``train.train --vec-env native``,
:mod:`train.native_vec_env`), labelled ``native_<N>``, interleaved with the others.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from rover_env import ENV_NAME
from rover_env.cli import int_at_least
from train.common import (
    algo_kwargs,
    close_vec_env,
    default_hyperparams_path,
    load_hyperparams,
    make_vec_env,
)


def steps_per_s(n_envs: int, steps: int, seed: int = 0, native: bool = False) -> float:
    """Env steps/s of PPO training with ``n_envs`` environments (see the module docstring);
    ``native``: the native vector env instead of SB3's VecEnvs."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    hp = load_hyperparams("ppo", ENV_NAME, default_hyperparams_path("ppo"))
    env_kwargs = dict(hp.get("env_kwargs") or {})
    if native:
        from train.native_vec_env import make_native_vec_env

        inner = make_native_vec_env(ENV_NAME, n_envs, seed, env_kwargs)
    else:
        inner = make_vec_env(ENV_NAME, n_envs, seed, env_kwargs)
    venv = VecNormalize(inner, gamma=hp["gamma"])
    try:
        model = PPO(hp["policy"], venv, seed=seed, device="cpu", verbose=0, **algo_kwargs(hp))
        rollout = model.n_steps * n_envs
        model.learn(rollout)  # warm-up: worker start, numba, first update
        t0 = time.perf_counter()
        model.learn(max(steps, rollout), reset_num_timesteps=False)
        done = model.num_timesteps - rollout
        return done / (time.perf_counter() - t0)
    finally:
        close_vec_env(venv)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog="python -m train.studies.throughput",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--n-envs", type=int_at_least(1), nargs="+", default=[1, 2, 4])
    parser.add_argument("--native-n-envs", type=int_at_least(1), nargs="*", default=[],
                        help="also the native vector env with these numbers of sub-envs")
    parser.add_argument("--steps", type=int_at_least(1), default=8192,
                        help="env steps timed per run (at least one rollout)")
    parser.add_argument("--repeats", type=int_at_least(1), default=3)
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    settings = ([(str(n), n, False) for n in args.n_envs]
                + [(f"native_{n}", n, True) for n in args.native_n_envs])
    runs: dict[str, list[float]] = {label: [] for label, _, _ in settings}
    for _ in range(args.repeats):
        for label, n, native in settings:
            runs[label].append(steps_per_s(n, args.steps, native=native))
    result = {"steps_timed": args.steps, "repeats": args.repeats,
              "steps_per_s_median": {k: float(np.median(v)) for k, v in runs.items()},
              "steps_per_s_runs": runs}
    print(json.dumps(result, indent=2))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
