"""Training throughput of PPO on RoverSlopeTraverse-v1 against the number of environments.

    python -m train.studies.throughput [--n-envs 1 2 4] [--native-n-envs 4 8 16 32]
        [--native-processes 1 2] [--steps 8192] [--repeats 3] [--out FILE.json]

For each ``n_envs`` (SubprocVecEnv when > 1, DummyVecEnv for 1, exactly as ``train.train``
builds them) it trains PPO with ``train/hyperparams/ppo.yml``'s settings for ``--steps`` env
steps after one warm-up rollout, with ``torch.set_num_threads(1)`` in the learner (the env
workers do not use torch), and prints the env steps per second of the whole loop (rollouts and
updates), the median over ``--repeats`` runs. The runs of the different ``n_envs`` are
interleaved so that machine noise hits them alike. ``n_steps`` per env is kept, so the rollout
(and update) size grows with ``n_envs`` as it does in training. ``--native-n-envs`` adds runs
with the native vector env (``train.train --vec-env native``, :mod:`train.native_vec_env`),
in this process and, with ``--native-processes 1 2``, split over 2 worker processes
(``SubprocNativeVecEnv``), labelled ``native_<N>`` / ``native_<N>_p<P>``, interleaved with
the others.

**Where the time goes** (``time_share`` in the JSON, the medians' runs): the timed loop split
into env stepping (the VecEnv's ``step`` under VecNormalize, waiting for the workers included),
the PPO update (``PPO.train``) and the rest of the rollout collection (policy forward passes,
the rollout buffer, callbacks).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from rover_env import ENV_NAME
from rover_env.cli import command_prog, int_at_least
from train.common import (
    algo_kwargs,
    close_vec_env,
    default_hyperparams_path,
    load_hyperparams,
    make_vec_env,
)


class _Timer:
    """Accumulated wall time of calls to a wrapped function."""

    def __init__(self, fn) -> None:
        self.fn, self.seconds = fn, 0.0

    def __call__(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return self.fn(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t


def timed_run(n_envs: int, steps: int, seed: int = 0, native: bool = False,
              processes: int = 1) -> dict:
    """One timed PPO run with ``n_envs`` environments (module docstring): ``steps_per_s`` and
    the ``time_share`` of env stepping, update and the rest. ``native``: the native vector env
    instead of SB3's VecEnvs, over ``processes`` processes."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    hp = load_hyperparams("ppo", ENV_NAME, default_hyperparams_path("ppo"))
    env_kwargs = dict(hp.get("env_kwargs") or {})
    if native:
        from train.native_vec_env import make_native_vec_env

        inner = make_native_vec_env(ENV_NAME, n_envs, seed, env_kwargs, processes=processes)
    else:
        inner = make_vec_env(ENV_NAME, n_envs, seed, env_kwargs)
    venv = VecNormalize(inner, gamma=hp["gamma"])
    try:
        model = PPO(hp["policy"], venv, seed=seed, device="cpu", verbose=0, **algo_kwargs(hp))
        rollout = model.n_steps * n_envs
        model.learn(rollout)  # warm-up: worker start, numba, first update
        env_timer, update_timer = _Timer(venv.step), _Timer(model.train)
        venv.step, model.train = env_timer, update_timer
        t0 = time.perf_counter()
        model.learn(max(steps, rollout), reset_num_timesteps=False)
        wall = time.perf_counter() - t0
        done = model.num_timesteps - rollout
        rest = wall - env_timer.seconds - update_timer.seconds
        return {"steps_per_s": done / wall,
                "time_share": {"env_step": env_timer.seconds / wall,
                               "update": update_timer.seconds / wall,
                               "policy_and_rest": rest / wall}}
    finally:
        close_vec_env(venv)


def steps_per_s(n_envs: int, steps: int, seed: int = 0, native: bool = False,
                processes: int = 1) -> float:
    """Env steps/s of PPO training (:func:`timed_run`)."""
    return timed_run(n_envs, steps, seed, native, processes)["steps_per_s"]


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.throughput"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--n-envs", type=int_at_least(1), nargs="+", default=[1, 2, 4])
    parser.add_argument("--native-n-envs", type=int_at_least(1), nargs="*", default=[],
                        help="also the native vector env with these numbers of sub-envs")
    parser.add_argument("--native-processes", type=int_at_least(1), nargs="+", default=[1],
                        help="processes the native sub-envs are split over")
    parser.add_argument("--steps", type=int_at_least(1), default=8192,
                        help="env steps timed per run (at least one rollout)")
    parser.add_argument("--repeats", type=int_at_least(1), default=3)
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    settings = ([(str(n), n, False, 1) for n in args.n_envs]
                + [(f"native_{n}" + (f"_p{p}" if p > 1 else ""), n, True, p)
                   for n in args.native_n_envs for p in args.native_processes if p <= n])
    runs: dict[str, list[dict]] = {label: [] for label, *_ in settings}
    for _ in range(args.repeats):
        for label, n, native, processes in settings:
            runs[label].append(timed_run(n, args.steps, native=native, processes=processes))

    def median_run(label: str) -> dict:
        rows = sorted(runs[label], key=lambda r: r["steps_per_s"])
        return rows[(len(rows) - 1) // 2]

    medians = {k: float(np.median([r["steps_per_s"] for r in v])) for k, v in runs.items()}
    best_sb3 = max((medians[str(n)] for n in args.n_envs), default=None)
    result = {"steps_timed": args.steps, "repeats": args.repeats,
              "steps_per_s_median": medians,
              "steps_per_s_runs": {k: [r["steps_per_s"] for r in v] for k, v in runs.items()},
              "time_share": {k: median_run(k)["time_share"] for k in runs},
              "over_best_sb3": ({k: v / best_sb3 for k, v in medians.items()}
                                if best_sb3 else None)}
    print(json.dumps(result, indent=2))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
