"""The traverse's classical baseline at work: the privileged cost map, the planned path and the
path driven, for a few seeds of a traverse condition.

    python -m train.studies.traverse_paths --condition traverse-easy --seeds 0 1 5 --out DIR

Writes ``DIR/traverse_paths_<condition>.png`` (one panel per seed: the cost map, impassable
cells in red, the planned path in white, the driven path in red, the goal a star) and prints
each episode's end. docs/experiments/terrain_maps.md shows the figure.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog
from rover_env.conditions import TRAVERSE_CONDITIONS


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.traverse_paths"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--condition", choices=sorted(TRAVERSE_CONDITIONS),
                        default="traverse-easy")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 5])
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    import gymnasium as gym
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from agents.path_planner import cost_map
    from agents.registry import make_agent
    from rover_env import TRAVERSE_ENV_ID

    env = gym.make(TRAVERSE_ENV_ID, condition=args.condition)
    agent = make_agent("path_planner", env)
    fig, axes = plt.subplots(1, len(args.seeds), figsize=(4.5 * len(args.seeds), 4.2),
                             squeeze=False)
    rows = []
    try:
        for ax, seed in zip(axes[0], args.seeds):
            obs, info = env.reset(seed=seed)
            start = np.array([True])
            xs, ys = [info["x_m"]], [info["y_m"]]
            while True:
                action, _ = agent.predict(obs, episode_start=start)
                start = np.array([False])
                obs, _, terminated, truncated, info = env.step(action)
                xs.append(info["x_m"])
                ys.append(info["y_m"])
                if terminated or truncated:
                    break
            episode = env.unwrapped.task.episode
            cos_a = math.cos(math.radians(episode.slope_deg))
            cost, _, (x0, y0) = cost_map(episode.terrain, episode.slope_deg, episode.soil_map,
                                         agent.settings)
            c = agent.settings.cell_m
            ny, nx = cost.shape
            extent = [x0 - c / 2, x0 + (nx - 0.5) * c, y0 - c / 2, y0 + (ny - 0.5) * c]
            ax.imshow(np.where(np.isfinite(cost), cost, np.nan), origin="lower", extent=extent,
                      cmap="viridis", vmin=0.0, vmax=8.0)
            ax.imshow(np.where(np.isfinite(cost), np.nan, 1.0), origin="lower", extent=extent,
                      cmap="Reds", vmin=0.0, vmax=1.0, alpha=0.8)
            path = agent.path_m
            ax.plot(path[:, 0], path[:, 1] * cos_a, color="white", lw=1.5, label="planned")
            ax.plot(xs, np.array(ys) * cos_a, color="tab:red", lw=1.5, label="driven")
            ax.plot(episode.goal_x_m, episode.goal_y_m * cos_a, "*", color="white", ms=12)
            reason = info["termination_reason"] or "time_limit"
            ax.set_title(f"seed {seed}: {reason}, {info['time_s']:.0f} s, "
                         f"{episode.slope_deg:.0f} deg", fontsize=9)
            ax.set_xlim(-1.0, 7.0)
            ax.set_ylim(-4.0, 4.0)
            ax.set_xlabel("x [m]")
            ax.set_ylabel("world y [m]")
            rows.append({"seed": seed, "end": reason, "time_s": round(info["time_s"], 1)})
            print(rows[-1])
    finally:
        env.close()
    axes[0][0].legend(loc="lower left", fontsize=8)
    fig.suptitle(f"{args.condition}: cost map (red: impassable), A* path and the rover's",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out / f"traverse_paths_{args.condition}.png", dpi=90)
    plt.close(fig)
    return rows


if __name__ == "__main__":
    main()
