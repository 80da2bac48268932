"""Can any behaviour of the teachers' family climb back to the goal line? A check of missed goals.

    python -m train.studies.climb_check --condition hard --seed 1009 --at 100 --hold 50

Drives the grid planner (:class:`agents.planner.PrivilegedPlanner`) ``--at`` control steps into
the episode of ``--seed``, then, from that state, holds each behaviour of a grid of crab angle
x heading offset x wheel speed (the :class:`agents.cem_planner.CEMPlanner` commands: front
``c - k_psi (psi - psi_ref)``, rear ``c + k_psi (psi - psi_ref)``) for ``--hold`` control steps
in the env's simulator, restoring it after each. Prints JSON: the state's distance below the
goal line and to the goal x, each behaviour's progress ``dx`` and uphill ``dy`` [m], and the
best ``dy / dx`` among those that made at least 0.05 m of progress: if it is negative, no
behaviour of the family gains height on the goal line from there, and a miss that the remaining
distance times it cannot close is out of every such planner's reach.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np

import rover_env  # noqa: F401
from agents.cem_planner import CEMPlanner
from agents.planner import PrivilegedPlanner
from rover_env import ENV_ID
from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import CONDITION_NAMES


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(prog=command_prog("train.studies.climb_check"),
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--condition", choices=CONDITION_NAMES, default="hard")
    ap.add_argument("--seed", type=int, default=1009)
    ap.add_argument("--at", type=int_at_least(0), default=100)
    ap.add_argument("--hold", type=int_at_least(1), default=50)
    ap.add_argument("--crab-deg", type=float, nargs="+", default=[0.0, 5.0, 10.0, 20.0, 30.0,
                                                                     45.0])
    ap.add_argument("--heading-offset-deg", type=float, nargs="+", default=[0.0, 5.0, 10.0,
                                                                             20.0])
    ap.add_argument("--wheel-rad-s", type=float, nargs="+", default=[0.63, 1.26, 2.5])
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    env = gym.make(ENV_ID, condition=args.condition)
    try:
        planner = PrivilegedPlanner(env)
        obs, _ = env.reset(seed=args.seed)
        u = env.unwrapped
        for k in range(args.at):
            action, _ = planner.predict(obs, episode_start=np.array([k == 0]))
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                raise SystemExit(f"the episode ended before step {args.at}")
        cem = CEMPlanner(env, backend="sequential")
        sim = u.sim
        snap = sim.save_state()
        f0 = sim.slope_frame()
        rows = []
        try:
            for crab in args.crab_deg:
                for psi in args.heading_offset_deg:
                    for wheel in args.wheel_rad_s:
                        step = (math.radians(crab), math.radians(psi), wheel)
                        for _ in range(args.hold):
                            sim.set_commands(*cem.step_commands(sim, *step))
                            sim.step(u.config.physics_steps_per_control)
                        f = sim.slope_frame()
                        rows.append({"crab_deg": crab, "heading_offset_deg": psi,
                                     "wheel_rad_s": wheel, "dx_m": f["x_m"] - f0["x_m"],
                                     "dy_m": f["y_m"] - f0["y_m"]})
                        sim.restore_state(snap)
        finally:
            sim.remove_state(snap)
    finally:
        env.close()
    moving = [r for r in rows if r["dx_m"] >= 0.05]
    best = max(moving, key=lambda r: r["dy_m"] / r["dx_m"]) if moving else None
    out = {"condition": args.condition, "seed": args.seed, "at_step": args.at,
           "hold_steps": args.hold, "below_goal_line_m": u.task.episode.goal_y_m - f0["y_m"],
           "to_goal_x_m": u.task.episode.goal_x_m - f0["x_m"],
           "best_dy_per_dx": None if best is None else best["dy_m"] / best["dx_m"],
           "best": best, "behaviours": rows}
    text = json.dumps(out, indent=2)
    print(json.dumps({k: v for k, v in out.items() if k != "behaviours"}, indent=2))
    if args.out:
        args.out.write_text(text + "\n")
    return out


if __name__ == "__main__":
    main()
