"""The best fixed-angle agent for a condition: a grid search over front/rear steering angles and
wheel speed ("better steering angles can be obtained using the proposed model", the paper).

    python -m agents.best_fixed --slope-deg 10 --soil ishigami_lunar_simulant [--out DIR]

Every candidate drives one episode of ``RoverSlopeTraverse-v1`` on the fixed condition (no
randomization: the episode is deterministic). Candidates are ranked by success first, then by
the mean cross-track error |y - y_goal| over the episode, then by time. The result is printed
and written to ``DIR/best_fixed_<soil>_<slope>deg.json`` (the best overall and the best at each
wheel speed, ``best_by_wheel_rpm``) with the whole table in a CSV beside it.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
import json
import logging
import time
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym

from rover_env import ENV_ID
from rover_env.action_scaling import DEFAULT_MAX_WHEEL_SPEED_RAD_S, ActionScaling
from rover_env.cli import command_prog
from rover_env.progress import add_progress_bar_flag, progress_bar, progress_enabled
from rover_env.rovers import DEFAULT_ROVER, ROVERS
from rover_env.units import PAPER_WHEEL_RPM, rad_s_to_rpm

from .fixed import FixedSteeringAgent
from .rollout import run_episode

log = logging.getLogger(__name__)

__all__ = ["SearchResult", "search_best_fixed", "DEFAULT_ANGLES_DEG"]

#: Default grid: -10..40 deg in 5 deg steps for the front and for the rear wheels.
DEFAULT_ANGLES_DEG: tuple[float, ...] = tuple(float(a) for a in range(-10, 41, 5))
#: The env's max wheel speed in rpm (2.5 rad/s).
ENV_MAX_WHEEL_RPM = rad_s_to_rpm(DEFAULT_MAX_WHEEL_SPEED_RAD_S)
DEFAULT_WHEEL_RPMS: tuple[float, ...] = (PAPER_WHEEL_RPM, ENV_MAX_WHEEL_RPM)


@dataclasses.dataclass(frozen=True)
class SearchResult:
    """One candidate's episode."""

    front_deg: float
    rear_deg: float
    wheel_rpm: float
    success: bool
    termination_reason: str | None
    mean_cross_track_error_m: float
    time_s: float
    energy_j: float

    def rank_key(self) -> tuple:
        return (not self.success, self.mean_cross_track_error_m, self.time_s)

    def agent(self) -> FixedSteeringAgent:
        return FixedSteeringAgent(self.front_deg, self.rear_deg, self.wheel_rpm,
                                  name=f"best_fixed_{self.wheel_rpm:.3g}rpm")


def best_fixed_stem(soil: str, slope_deg: float, rover: str = DEFAULT_ROVER.name) -> str:
    """The file stem of a search's results: ``best_fixed_<soil>_<slope>deg``, with
    ``_<rover>`` before the soil for a rover other than the default."""
    prefix = "best_fixed" if rover == DEFAULT_ROVER.name else f"best_fixed_{rover}"
    return f"{prefix}_{soil}_{slope_deg:g}deg"


def search_best_fixed(slope_deg: float = 10.0, soil: str = "ishigami_lunar_simulant",
                      angles_deg: Sequence[float] = DEFAULT_ANGLES_DEG,
                      wheel_rpms: Sequence[float] = DEFAULT_WHEEL_RPMS,
                      env_kwargs: dict | None = None,
                      progress: bool = False) -> list[SearchResult]:
    """Evaluate every (front, rear, rpm) of the grid on the fixed condition; best first.
    ``progress``: a progress bar of the candidates (:mod:`rover_env.progress`)."""
    env = gym.make(ENV_ID, slope_deg=slope_deg, soil=soil, randomize=False, **(env_kwargs or {}))
    results = []
    grid = list(itertools.product(angles_deg, angles_deg, wheel_rpms))
    try:
        for front, rear, rpm in progress_bar(grid, desc="best fixed", unit="candidate",
                                             enabled=progress):
            agent = FixedSteeringAgent(front, rear, rpm, ActionScaling.from_env(env))
            out = run_episode(agent, env, seed=0)
            results.append(SearchResult(
                float(front), float(rear), float(rpm), out["success"], out["termination_reason"],
                out["mean_cross_track_error_m"], out["time_s"], out["energy_j"]))
            log.info("front %5.1f rear %5.1f %5.2f rpm: %s", front, rear, rpm, out)
    finally:
        env.close()
    return sorted(results, key=SearchResult.rank_key)


def main(argv=None) -> SearchResult:
    parser = argparse.ArgumentParser(prog=command_prog("agents.best_fixed"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--slope-deg", type=float, default=10.0)
    parser.add_argument("--soil", default="ishigami_lunar_simulant")
    parser.add_argument("--rover", choices=sorted(ROVERS), default=DEFAULT_ROVER.name,
                        help="the rover (rover_env.rovers.ROVERS); default %(default)s")
    parser.add_argument("--angles-deg", type=float, nargs="+", default=list(DEFAULT_ANGLES_DEG))
    parser.add_argument("--wheel-rpms", type=float, nargs="+", default=list(DEFAULT_WHEEL_RPMS))
    parser.add_argument("--out", type=Path, default=Path("results"))
    add_progress_bar_flag(parser)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    results = search_best_fixed(args.slope_deg, args.soil, args.angles_deg, args.wheel_rpms,
                                env_kwargs={"rover": args.rover},
                                progress=progress_enabled(args.progress_bar))
    wall_s = time.perf_counter() - t0
    args.out.mkdir(parents=True, exist_ok=True)
    stem = best_fixed_stem(args.soil, args.slope_deg, args.rover)
    with (args.out / f"{stem}.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=[f.name for f in dataclasses.fields(SearchResult)])
        writer.writeheader()
        for r in results:
            writer.writerow(dataclasses.asdict(r))
    best = results[0]
    by_rpm = {f"{rpm:g}": dataclasses.asdict(next(r for r in results if r.wheel_rpm == rpm))
              for rpm in args.wheel_rpms}
    (args.out / f"{stem}.json").write_text(json.dumps(
        {"slope_deg": args.slope_deg, "soil": args.soil, "rover": args.rover,
         **dataclasses.asdict(best),
         "best_by_wheel_rpm": by_rpm}, indent=2))
    print(f"best fixed angles on {args.soil}, {args.slope_deg:g} deg: front {best.front_deg:g} deg, "
          f"rear {best.rear_deg:g} deg, {best.wheel_rpm:.3g} rpm -> "
          f"{'success' if best.success else best.termination_reason}, mean cross-track error "
          f"{best.mean_cross_track_error_m:.3f} m, {best.time_s:.1f} s "
          f"({sum(r.success for r in results)}/{len(results)} candidates succeed; search took "
          f"{wall_s:.0f} s)")
    print(f"written to {args.out / stem}.json and .csv")
    return best


if __name__ == "__main__":
    main()
