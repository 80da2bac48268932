"""What makes a traverse condition infeasible: the classical baseline on variants of the
traverse with drifts, on seeds no report uses.

    python -m train.studies.traverse_calibration --first-seed 340000 --episodes 30

Each variant is the drift condition (``traverse-drifts``) with some env keywords replaced, or
the path planner's drift cost and climb limit changed (:class:`agents.path_planner.
CostMapSettings`); ``path_planner`` plays the same seeds of each; prints the end reasons per
variant (two processes). docs/experiments/terrain_maps.md reads them.
"""

from __future__ import annotations

import argparse
import collections
import multiprocessing as mp

from rover_env.cli import command_prog, int_at_least

#: (label, env keywords replacing the drift condition's, drift cost, climb limit [deg]).
VARIANTS: tuple[tuple[str, dict, float, float], ...] = (
    ("as is", {}, 4.0, 12.0),
    ("drifts priced 8", {}, 8.0, 12.0),
    ("drifts priced 8, climbs <= 7 deg", {}, 8.0, 7.0),
    ("ideal sensing", {"sensing": "ideal"}, 4.0, 12.0),
    ("slopes 5-10 deg", {"slope_deg_range": (5.0, 10.0)}, 4.0, 12.0),
    ("rocks only (no craters)", {"height_map": "traverse_rocky"}, 4.0, 12.0),
    ("no drifts", {"soil_map": None}, 4.0, 12.0),
)


def _run(job: tuple) -> dict:
    import gymnasium as gym

    from agents.path_planner import CostMapSettings, PathFollowingController
    from agents.rollout import run_episode
    from rover_env import TRAVERSE_ENV_ID
    from rover_env.conditions import get_condition

    (label, overrides, drift_cost, climb_deg), seeds = job
    kwargs = {**get_condition("traverse-drifts").family_kwargs(0), **overrides}
    env = gym.make(TRAVERSE_ENV_ID, **kwargs)
    try:
        agent = PathFollowingController(env, settings=CostMapSettings(
            soil_costs=(0.0, drift_cost), max_climb_deg=climb_deg))
        ends = collections.Counter(run_episode(agent, env, seed=s)["termination_reason"]
                                   for s in seeds)
    finally:
        env.close()
    return {"variant": label, **dict(sorted(ends.items()))}


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.traverse_calibration"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--first-seed", type=int_at_least(0), default=340000)
    parser.add_argument("--episodes", type=int_at_least(1), default=30)
    args = parser.parse_args(argv)
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    with mp.get_context("forkserver").Pool(2) as pool:
        rows = pool.map(_run, [(v, seeds) for v in VARIANTS], chunksize=1)
    for row in rows:
        print(row)
    return rows


if __name__ == "__main__":
    main()
