"""The path follower's heading share, selected on traverse seeds no report uses.

    python -m train.studies.tune_path_follower --shares 0.5 1 --first-seed 320000 --episodes 50

For each share (of the crab angle the follower's controller takes by its heading,
:data:`agents.path_planner.HEADING_SHARE`), ``path_planner`` plays the same seeds of each
traverse condition; prints the end reasons per share and condition (one process per share).
docs/experiments/terrain_maps.md has the selection.
"""

from __future__ import annotations

import argparse
import collections
import multiprocessing as mp

from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import TRAVERSE_CONDITIONS


def _run(job: tuple[float, list[int]]) -> dict:
    import gymnasium as gym

    from agents.registry import make_agent
    from agents.rollout import run_episode
    from rover_env import TRAVERSE_ENV_ID

    share, seeds = job
    out = {}
    for condition in TRAVERSE_CONDITIONS:
        env = gym.make(TRAVERSE_ENV_ID, condition=condition)
        try:
            agent = make_agent("path_planner", env)
            agent.controller.heading_share = share
            ends = collections.Counter(run_episode(agent, env, seed=s)["termination_reason"]
                                       for s in seeds)
        finally:
            env.close()
        out[condition] = dict(sorted(ends.items()))
    return {"heading_share": share, **out}


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.tune_path_follower"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--shares", type=float, nargs="+", default=[0.5, 1.0])
    parser.add_argument("--first-seed", type=int_at_least(0), default=320000)
    parser.add_argument("--episodes", type=int_at_least(1), default=50)
    args = parser.parse_args(argv)
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    with mp.get_context("forkserver").Pool(min(len(args.shares), 2)) as pool:
        rows = pool.map(_run, [(s, seeds) for s in args.shares], chunksize=1)
    for row in rows:
        print(row)
    return rows


if __name__ == "__main__":
    main()
