"""What a policy does differently from another on one episode: a time-series figure.

    python -m train.studies.behaviour --policy shipped closed_loop --condition hard --seed 7 --out FIG.png
    python -m train.studies.behaviour --policy shipped closed_loop --condition hard --find 0 200 --out FIG.png

Runs each policy (what :mod:`train.evaluate` takes: a baseline name, ``shipped`` or a model
``.zip``) on the same episode (condition and seed as in ``train.evaluate``) and draws, against
time: the cross-track position y relative to the goal line (with the goal tolerance and the
corridor edge), the commanded steering angles (front and rear mean), the wheel speeds (mean of
the four), the wheels' mean slip ratio and mean slip angle (the simulator's exact values from
``info``). ``--find LOW HIGH`` picks the first seed in [LOW, HIGH) on which the first policy
succeeds and the second fails (the episodes where the difference shows) and prints it.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from agents.registry import make_agent
from rover_env import ENV_ID
from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import CONDITION_NAMES


def trace(policy: str, condition: str, seed: int) -> dict[str, np.ndarray | str | bool]:
    """One deterministic episode of ``policy``: per control step t [s], y - y_goal [m], front and
    rear steering [deg], mean wheel speed [rad/s], mean slip ratio, mean slip angle [deg]; and
    the outcome (``success``, ``termination_reason``)."""
    import gymnasium as gym

    import rover_env  # noqa: F401

    env = gym.make(ENV_ID, condition=condition)
    try:
        agent = make_agent(policy, env)
        obs, info = env.reset(seed=seed)
        scaling = env.unwrapped.action_scaling
        rows, start, done = [], np.array([True]), False
        while not done:
            action, _ = agent.predict(obs, episode_start=start, deterministic=True)
            start = np.array([False])
            steer, wheels = scaling.commands(np.clip(action, -1, 1))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            rows.append([info["time_s"], info["y_m"] - info["goal_y_m"],
                         math.degrees(np.mean(steer[:2])), math.degrees(np.mean(steer[2:])),
                         float(np.mean(wheels)), float(np.mean(info["slip_ratio"])),
                         math.degrees(float(np.mean(info["slip_angle_rad"])))])
        data = np.array(rows)
        names = ("t_s", "y_rel_m", "front_steer_deg", "rear_steer_deg", "wheel_speed_rad_s",
                 "slip_ratio", "slip_angle_deg")
        out = {n: data[:, i] for i, n in enumerate(names)}
        out.update(success=bool(info["is_success"]),
                   termination_reason=info["termination_reason"] or "time_limit",
                   goal_tolerance_m=float(info["goal_tolerance_m"]),
                   corridor_half_width_m=env.unwrapped.config.task.corridor_half_width_m,
                   slope_deg=float(info["slope_deg"]),
                   traction_margin=float(info["traction_margin"]))
        return out
    finally:
        env.close()


def plot(traces: dict[str, dict], condition: str, seed: int, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(traces.values()))
    fig, axes = plt.subplots(5, 1, figsize=(7.5, 10), sharex=True)
    for (name, tr), color in zip(traces.items(), ("C0", "C3", "C2", "C1")):
        label = f"{name} ({tr['termination_reason']})"
        t = tr["t_s"]
        axes[0].plot(t, tr["y_rel_m"], color=color, label=label)
        axes[1].plot(t, tr["front_steer_deg"], color=color, label=f"{name} front")
        axes[1].plot(t, tr["rear_steer_deg"], color=color, ls="--", label=f"{name} rear")
        axes[2].plot(t, tr["wheel_speed_rad_s"], color=color)
        axes[3].plot(t, tr["slip_ratio"], color=color)
        axes[4].plot(t, tr["slip_angle_deg"], color=color)
    tol, corridor = first["goal_tolerance_m"], first["corridor_half_width_m"]
    axes[0].axhspan(-tol, tol, color="g", alpha=0.12, label="goal tolerance")
    axes[0].axhline(-corridor, color="k", lw=0.8, ls=":", label="corridor edge (slid downhill)")
    for ax, ylabel in zip(axes, ("y - y_goal [m]", "steering [deg]", "mean wheel speed [rad/s]",
                                 "mean slip ratio", "mean slip angle [deg]")):
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{condition} seed {seed}: slope {first['slope_deg']:.1f} deg, traction margin "
                 f"{first['traction_margin']:.2f}", fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict[str, dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.behaviour"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", nargs="+", required=True)
    parser.add_argument("--condition", default="hard")
    parser.add_argument("--seed", type=int_at_least(0), default=0)
    parser.add_argument("--find", type=int_at_least(0), nargs=2, metavar=("LOW", "HIGH"),
                        default=None)
    parser.add_argument("--out", type=Path, required=True, help="output .png")
    args = parser.parse_args(argv)
    if args.condition not in CONDITION_NAMES:
        parser.error(f"argument --condition: must be one of {list(CONDITION_NAMES)}, got "
                     f"{args.condition!r}")
    if args.find is not None and len(args.policy) < 2:
        parser.error("argument --find: needs two policies (the first succeeds, the second fails)")
    seed = args.seed
    if args.find is not None:
        low, high = args.find
        for seed in range(low, high):
            if (trace(args.policy[0], args.condition, seed)["success"]
                    and not trace(args.policy[1], args.condition, seed)["success"]):
                break
        else:
            raise SystemExit(f"no seed in [{low}, {high}) where {args.policy[0]} succeeds and "
                             f"{args.policy[1]} fails")
        print(f"seed {seed}")
    traces = {p: trace(p, args.condition, seed) for p in args.policy}
    plot(traces, args.condition, seed, args.out)
    for name, tr in traces.items():
        print(f"{name}: {tr['termination_reason']}, {len(tr['t_s'])} steps")
    return traces


if __name__ == "__main__":
    main()
