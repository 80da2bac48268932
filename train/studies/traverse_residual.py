"""What a residual policy on the path follower changes: its corrections to the follower's action
over traverse episodes, against the follower's own action.

    python -m train.studies.traverse_residual --policy shipped_traverse --episodes 20 \
        --first-seed 360000 [--condition traverse-hard]

For each control step of each episode (the learned policy driving): the follower's action (the
base) and the env action (base + scaled residual, clipped). Prints JSON with, over all steps,
the mean wheel-speed command of each ([-1, 1]: -1 full reverse, 0 the paper's 12 rpm, +1 full
speed), the mean absolute steering correction [deg], the share of steps whose wheel command
the policy lowers by more than 0.1, and the episodes' outcomes.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter

import numpy as np

from rover_env.cli import command_prog, int_at_least


def run(policy: str, episodes: int, first_seed: int, condition: str) -> dict:
    """Drive ``episodes`` episodes from ``first_seed`` with ``policy`` (a residual on the path
    follower) and summarize its corrections (module docstring). The default seeds are the
    checkpoint selection's (docs/experiments/traverse_residual.md), not the reported ones."""
    import gymnasium as gym

    from agents.registry import make_agent
    from agents.residual import ResidualAgent
    from rover_env import TRAVERSE_ENV_ID

    env = gym.make(TRAVERSE_ENV_ID, condition=condition)
    agent = make_agent(policy, env)
    from agents.path_planner import PathFollowingController

    if not (isinstance(agent, ResidualAgent)
            and isinstance(agent.base, PathFollowingController)):
        raise ValueError(f"policy={policy!r} is not a residual policy on path_planner")
    max_steer_rad = env.unwrapped.action_scaling.max_steering_rad
    base_wheels, wheels, steer_deg, ends = [], [], [], Counter()
    try:
        for seed in range(first_seed, first_seed + episodes):
            obs, _ = env.reset(seed=seed)
            start, done, info = np.array([True]), False, {}
            while not done:
                action, base, _ = agent.act(obs, episode_start=start, deterministic=True)
                start = np.array([False])
                base_wheels.append(base[4:].mean())
                wheels.append(action[4:].mean())
                steer_deg.append(math.degrees(max_steer_rad)
                                 * np.abs(action[:4] - base[:4]).mean())
                obs, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
            ends[info["termination_reason"] or "time_limit"] += 1
    finally:
        env.close()
    base_wheels, wheels = np.array(base_wheels), np.array(wheels)
    return {"policy": policy, "condition": condition, "seeds": [first_seed, first_seed + episodes - 1],
            "steps": int(wheels.size),
            "mean_base_wheel_command": float(base_wheels.mean()),
            "mean_wheel_command": float(wheels.mean()),
            "share_of_steps_slowed_by_more_than_0_1": float(np.mean(wheels < base_wheels - 0.1)),
            "mean_abs_steering_correction_deg": float(np.mean(steer_deg)),
            "end_reasons": dict(ends)}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.traverse_residual"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", default="shipped_traverse",
                        help="a residual policy on path_planner: shipped_traverse or a .zip")
    parser.add_argument("--episodes", type=int_at_least(1), default=20)
    parser.add_argument("--first-seed", type=int_at_least(0), default=360000)
    parser.add_argument("--condition", default="traverse-hard")
    args = parser.parse_args(argv)
    result = run(args.policy, args.episodes, args.first_seed, args.condition)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
