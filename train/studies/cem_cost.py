"""What the privileged planners' candidates cost: sequential save/restore in the env's own
simulator against the same candidates as sub-envs of the native vector env, whole episodes, same
run, for the CEM teacher and the grid planner.

    python -m train.studies.cem_cost --condition hard --first-seed 1000 --episodes 2

For each seed, one episode of :class:`agents.cem_planner.CEMPlanner` (its defaults, or
``--population`` ...) with ``backend="sequential"`` and one with ``backend="vector"``
(alternated, so that a load change on the machine hits both), then the same pair of the grid
planner (:class:`agents.planner.PrivilegedPlanner`, its 16 candidates). Prints (and writes with
``--out``) JSON: per backend the wall time, env steps, control steps simulated in rollouts per
env step (the planner's cost in env steps of simulation per step), wall time per env step; the
vector / sequential wall-time ratio of each planner (``vector_to_sequential``,
``grid_vector_to_sequential``); and whether both backends gave the same trajectory (same
actions, same end), which they must: the candidates' scores do not depend on where they ran.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import rover_env  # noqa: F401
from agents.cem_planner import CEMPlanner
from agents.planner import PrivilegedPlanner
from rover_env import ENV_ID
from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import CONDITION_NAMES


def _episode(agent, env, seed: int) -> dict:
    obs, _ = env.reset(seed=seed)
    actions, done, start = [], False, True
    t = time.perf_counter()
    while not done:
        action, _ = agent.predict(obs, episode_start=np.array([start]))
        start = False
        actions.append(np.asarray(action))
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    wall = time.perf_counter() - t
    steps = len(actions)
    out = {"wall_s": wall, "env_steps": steps, "wall_ms_per_env_step": 1e3 * wall / steps,
           "success": bool(info["is_success"]),
           "end": info["termination_reason"] or ("time_limit" if truncated else None),
           "actions": np.array(actions)}
    if hasattr(agent, "rollout_steps"):
        out["rollout_steps_per_env_step"] = agent.rollout_steps / steps
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(prog=command_prog("train.studies.cem_cost"),
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--condition", choices=CONDITION_NAMES, default="hard")
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--episodes", type=int_at_least(1), default=2)
    ap.add_argument("--population", type=int_at_least(1), default=8)
    ap.add_argument("--iterations", type=int_at_least(0), default=2)
    ap.add_argument("--horizon", type=int_at_least(1), default=20)
    ap.add_argument("--replan", type=int_at_least(1), default=10)
    ap.add_argument("--no-grid", action="store_true", help="the grid only at the first replan")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)

    env = gym.make(ENV_ID, condition=args.condition)
    kwargs = dict(population=args.population, iterations=args.iterations,
                  horizon_steps=args.horizon, replan_steps=args.replan, grid=not args.no_grid)
    per_seed = []
    try:
        for seed in range(args.first_seed, args.first_seed + args.episodes):
            row = {"seed": seed}
            for backend in ("sequential", "vector"):
                planner = CEMPlanner(env, backend=backend, **kwargs)
                row[backend] = _episode(planner, env, seed)
                planner.close()
            for backend in ("sequential", "vector"):
                planner = PrivilegedPlanner(env, backend=backend)
                row[f"grid_{backend}"] = _episode(planner, env, seed)
                planner.close()
            for name, (x, y) in (("same_trajectory", ("sequential", "vector")),
                                 ("grid_same_trajectory", ("grid_sequential", "grid_vector"))):
                a, b = row[x]["actions"], row[y]["actions"]
                row[name] = bool(a.shape == b.shape and np.array_equal(a, b))
            for k in ("sequential", "vector", "grid_sequential", "grid_vector"):
                row[k].pop("actions")
            per_seed.append(row)
    finally:
        env.close()

    def total(key, field):
        return float(sum(r[key][field] for r in per_seed))

    steps = total("sequential", "env_steps")
    out = {"condition": args.condition, "seeds": [r["seed"] for r in per_seed],
           "config": kwargs, "physics_dt_s": env.unwrapped.config.sim.physics_dt_s,
           "sequential_wall_s": total("sequential", "wall_s"),
           "vector_wall_s": total("vector", "wall_s"),
           "vector_to_sequential": total("vector", "wall_s") / total("sequential", "wall_s"),
           "cem_rollout_steps_per_env_step": float(np.average(
               [r["sequential"]["rollout_steps_per_env_step"] for r in per_seed],
               weights=[r["sequential"]["env_steps"] for r in per_seed])),
           "cem_wall_ms_per_env_step": {
               k: 1e3 * total(k, "wall_s") / total(k, "env_steps")
               for k in ("sequential", "vector")},
           "grid_planner_wall_ms_per_env_step": {
               k: 1e3 * total(f"grid_{k}", "wall_s") / total(f"grid_{k}", "env_steps")
               for k in ("sequential", "vector")},
           "grid_vector_to_sequential":
               total("grid_vector", "wall_s") / total("grid_sequential", "wall_s"),
           "same_trajectory": all(r["same_trajectory"] for r in per_seed),
           "grid_same_trajectory": all(r["grid_same_trajectory"] for r in per_seed),
           "env_steps": steps, "per_seed": per_seed}
    text = json.dumps(out, indent=2)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return out


if __name__ == "__main__":
    main()
