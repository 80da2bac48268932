"""How often a traverse starts or ends on drift sand, before and after its pads are made firm.

    python -m train.studies.traverse_pads --first-seed 350000 --episodes 100 \
        [--outcomes results/traverse_350000/episodes.csv --policy path_planner]

For each seed of ``traverse-drifts``: whether the rover's footprint at the start (+-0.25 m by
+-0.2 m) or the goal lies on a drift (soil index > 0) of the episode's drawn soil map as the
slope task draws it (the pads not yet firm: ``SlopeTraverseTask.draw_episode`` on the env's
generator for that seed, which draws the soil map before the traverse places its start and
goal), and of the episode the env plays (firm pads). With ``--outcomes``
(an ``episodes.csv`` of ``train.evaluate``), each (start on drift, goal on drift) pair is
counted by the policy's end reason there. Prints JSON.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from collections import Counter

import numpy as np

from rover_env.cli import command_prog, int_at_least

#: The rover's footprint around the start [m]: half-length along x, half-width along y.
FOOTPRINT_HALF_M = (0.25, 0.2)


def _on_drift(episode, soil_map) -> tuple[bool, bool]:
    """(start on drift, goal on drift) of an episode's start and goal on ``soil_map``."""
    cos_a = math.cos(math.radians(episode.slope_deg))
    hx, hy = FOOTPRINT_HALF_M
    xs = episode.start_x_m + hx * np.array([-1.0, 1.0, -1.0, 1.0, 0.0])
    ys = episode.start_y_m * cos_a + hy * np.array([-1.0, -1.0, 1.0, 1.0, 0.0])
    start = bool(soil_map.index_at(xs, ys).any())
    goal = bool(soil_map.index_at(np.array([episode.goal_x_m]),
                                          np.array([episode.goal_y_m * cos_a]))[0])
    return start, goal


def run(first_seed: int, episodes: int, outcomes: str | None = None,
        policy: str = "path_planner") -> dict:
    """The counts of the module docstring over seeds ``first_seed`` .. + ``episodes`` - 1."""
    import gymnasium as gym
    from gymnasium.utils import seeding

    from rover_env import TRAVERSE_ENV_ID
    from rover_env.envs.task import SlopeTraverseTask

    reasons = {}
    if outcomes is not None:
        with open(outcomes) as fh:
            reasons = {int(r["seed"]): r["termination_reason"] for r in csv.DictReader(fh)
                       if r["condition"] == "traverse-drifts" and r["policy"] == policy}
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-drifts")
    drawn, played, by_outcome = Counter(), Counter(), Counter()
    try:
        for seed in range(first_seed, first_seed + episodes):
            env.reset(seed=seed)
            task = env.unwrapped.task
            rng, _ = seeding.np_random(seed)  # the generator reset(seed) draws the episode from
            drawn_map = SlopeTraverseTask.draw_episode(task, rng).soil_map
            before = _on_drift(task.episode, drawn_map)
            after = _on_drift(task.episode, task.episode.soil_map)
            drawn[before] += 1
            played[after] += 1
            if seed in reasons:
                by_outcome[f"start_on_drift={before[0]} goal_on_drift={before[1]} "
                           f"{reasons[seed]}"] += 1
    finally:
        env.close()

    def named(counts: Counter) -> dict:
        return {"start_on_drift": sum(v for (s, _), v in counts.items() if s),
                "goal_on_drift": sum(v for (_, g), v in counts.items() if g)}

    return {"seeds": [first_seed, first_seed + episodes - 1],
            "pads_not_firm": named(drawn), "as_played": named(played),
            "by_outcome": dict(sorted(by_outcome.items()))}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.traverse_pads"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--first-seed", type=int_at_least(0), default=350000)
    parser.add_argument("--episodes", type=int_at_least(1), default=100)
    parser.add_argument("--outcomes", default=None,
                        help="an episodes.csv of train.evaluate on traverse-drifts")
    parser.add_argument("--policy", default="path_planner",
                        help="the policy of --outcomes whose end reasons are counted")
    args = parser.parse_args(argv)
    result = run(args.first_seed, args.episodes, args.outcomes, args.policy)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
