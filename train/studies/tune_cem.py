"""Model selection of the CEM teacher: configurations of :class:`agents.cem_planner.CEMPlanner`
and the grid planner on the same seeds (use the selection seeds, 1000-1099, not the report's).

    python -m train.studies.tune_cem --condition hard --first-seed 1000 --episodes 20 \\
        --config grid:grid=1 nogrid:grid=0 nogrid_h30:grid=0,horizon_steps=30 --out DIR

A configuration is ``label:field=value,...`` of the planner's constructor arguments (ints,
floats, ``grid=0/1``). Writes ``DIR/episodes.csv`` in ``train.evaluate``'s format (policy
``privileged_cem_<label>``, and ``privileged_planner``), so ``python -m train.report`` pairs
them, and ``DIR/cost.json``: each policy's control steps simulated in rollouts per env step
(the cost in env steps of simulation per step) and wall time per env step. Episodes run one
after the other in this process, configurations interleaved per seed.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym

import rover_env  # noqa: F401
from agents.cem_planner import CEMPlanner
from agents.planner import PrivilegedPlanner
from agents.rollout import run_episode
from rover_env import ENV_ID
from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import CONDITION_NAMES
from train.evaluate import write_csv


def parse_config(text: str) -> tuple[str, dict]:
    """``label:field=value,...`` as (label, kwargs)."""
    label, _, rest = text.partition(":")
    kwargs = {}
    for item in filter(None, rest.split(",")):
        field, _, value = item.partition("=")
        if field == "grid":
            kwargs[field] = bool(int(value))
        else:
            kwargs[field] = int(value) if value.lstrip("-").isdigit() else float(value)
    return label, kwargs


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog=command_prog("train.studies.tune_cem"),
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--condition", choices=CONDITION_NAMES, default="hard")
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--episodes", type=int_at_least(1), default=20)
    ap.add_argument("--config", nargs="+", required=True)
    ap.add_argument("--no-planner", action="store_true", help="skip the grid planner")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    configs = [parse_config(c) for c in args.config]
    args.out.mkdir(parents=True, exist_ok=True)
    env = gym.make(ENV_ID, condition=args.condition)
    agents = {f"privileged_cem_{label}": CEMPlanner(env, name=f"privileged_cem_{label}", **kw)
              for label, kw in configs}
    if not args.no_planner:
        agents["privileged_planner"] = PrivilegedPlanner(env)
    rows, cost = [], {name: {"rollout_steps": 0, "env_steps": 0, "wall_s": 0.0}
                      for name in agents}
    try:
        for seed in range(args.first_seed, args.first_seed + args.episodes):
            for name, agent in agents.items():
                before = getattr(agent, "rollout_steps", 0)
                t = time.perf_counter()
                out = run_episode(agent, env, seed=seed)
                steps = round(out["time_s"] / env.unwrapped.config.task.control_period_s)
                cost[name]["wall_s"] += time.perf_counter() - t
                cost[name]["env_steps"] += steps
                cost[name]["rollout_steps"] += getattr(agent, "rollout_steps", 0) - before
                rows.append({"policy": name, "condition": args.condition, "seed": seed,
                             "success": int(out["success"]),
                             "termination_reason": out["termination_reason"],
                             "traction_margin": env.unwrapped.task.episode.traction_margin,
                             "slope_deg": env.unwrapped.task.episode.slope_deg,
                             "time_s": out["time_s"],
                             "cross_track_error_m": out["mean_cross_track_error_m"],
                             "energy_j": out["energy_j"],
                             "mean_slip_ratio": out["mean_slip_ratio"],
                             "max_sinkage_m": out["max_sinkage_m"]})
                print(name, seed, out["success"], out["termination_reason"], flush=True)
            write_csv(rows, args.out / "episodes.csv")
    finally:
        for agent in agents.values():
            if hasattr(agent, "close"):
                agent.close()
        env.close()
    for c in cost.values():
        c["rollout_steps_per_env_step"] = c["rollout_steps"] / max(c["env_steps"], 1)
        c["wall_ms_per_env_step"] = 1e3 * c["wall_s"] / max(c["env_steps"], 1)
    (args.out / "cost.json").write_text(json.dumps(
        {"condition": args.condition, "configs": dict(configs), "physics_dt_s":
         env.unwrapped.config.sim.physics_dt_s, "cost": cost}, indent=2) + "\n")
    print(json.dumps(cost, indent=2))


if __name__ == "__main__":
    main()
