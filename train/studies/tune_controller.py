"""Re-tune the closed-loop controller's gains on the training distribution (a small grid).

    python -m train.studies.tune_controller --episodes 40 --first-seed 1000 --out DIR

Every candidate runs the same episodes of the ``randomized`` condition of ``train.evaluate``
(realistic sensing, traction margin above the feasibility threshold), on seeds disjoint from
the report's (``--first-seed``, default 1000); candidates are ranked by success rate, then mean
cross-track error. Prints the table and writes ``DIR/tune_controller.csv``. The defaults of
:class:`agents.closed_loop.SlipCompensatingController` come from this search.

``--rover``, ``--condition`` and ``--heading-share`` sweep the share of the crab angle a rover
with fixed wheels takes by its heading instead of the gain grid (docs/experiments/
rocker_bogie.md)::

    python -m train.studies.tune_controller --rover rocker_bogie_6wheel --condition hard \
        --first-seed 2000 --episodes 80 --heading-share 0 0.15 0.25 0.35 0.5 0.75 1 --out DIR
"""

from __future__ import annotations

import argparse
import csv
import itertools
import multiprocessing as mp
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog, int_at_least
from rover_env.rovers import ROVERS

#: The grid: yaw-hold gain and its integral, course gain, wheel speed [rad/s].
GRID = {
    "k_psi": (1.5, 3.0, 5.0),
    "k_psi_i_per_s": (0.5, 1.0),
    "k_p": (1.0, 2.0),
    "wheel_speed_rad_s": (1.2566, 2.5),
}


def _run(job: tuple[dict, list[int]]) -> dict:
    import gymnasium as gym

    import rover_env  # noqa: F401
    from agents import SlipCompensatingController
    from agents.rollout import run_episode
    from rover_env import ENV_ID
    from rover_env.action_scaling import ActionScaling

    gains, seeds, condition, rover = job
    env = gym.make(ENV_ID, condition=condition, **({} if rover is None else {"rover": rover}))
    try:
        agent = SlipCompensatingController(scaling=ActionScaling.from_env(env),
                                           rover=env.unwrapped.config.rover.spec, **gains)
        outs = [run_episode(agent, env, seed=s) for s in seeds]
    finally:
        env.close()
    return {**gains, "episodes": len(seeds),
            "success": float(np.mean([o["success"] for o in outs])),
            "cross_track_error_m": float(np.mean([o["mean_cross_track_error_m"] for o in outs]))}


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.tune_controller"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int_at_least(1), default=40)
    parser.add_argument("--first-seed", type=int_at_least(0), default=1000)
    parser.add_argument("--workers", type=int_at_least(1), default=2)
    parser.add_argument("--condition", default="randomized",
                        help="the benchmark condition the candidates play (default %(default)s)")
    parser.add_argument("--rover", choices=sorted(ROVERS), default=None,
                        help="the rover (default: the env's)")
    parser.add_argument("--heading-share", type=float, nargs="+", default=None,
                        help="sweep heading_share over these values (the gains at their "
                             "defaults) instead of the gain grid")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    if args.heading_share is not None:
        grid = [{"heading_share": v} for v in args.heading_share]
    else:
        grid = [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]
    jobs = [(g, seeds, args.condition, args.rover) for g in grid]
    with mp.get_context("forkserver").Pool(args.workers) as pool:
        rows = pool.map(_run, jobs, chunksize=1)
    rows.sort(key=lambda r: (-r["success"], r["cross_track_error_m"]))
    with (args.out / "tune_controller.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                        for k, v in r.items()))
    return rows


if __name__ == "__main__":
    main()
