"""The traverse soak's fastest slides, replayed: one seeded traverse episode under full reverse
and under the zero action, on a soil that cannot hold the rover on its slope.

    python -m train.studies.reverse_slide [--seed 2] [--soil sandy_loam] [--slope 20 25]

Prints JSON per action: the episode's slope and traction margin, the steps it lasted, how it
ended, the top chassis speed and where (the step, its downhill distance from the start), and
the mean acceleration over the last 5 steps before the top speed, beside g sin(slope).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from rover_env.cli import command_prog, int_at_least

#: Gravity [m/s^2] for the g sin(slope) comparison.
GRAVITY_M_S2 = 9.81


def run(seed: int, soil: str, slope_range_deg: tuple[float, float],
        condition: str = "traverse-hard", max_steps: int = 300) -> dict:
    """Both actions' episodes (module docstring)."""
    import gymnasium as gym

    from rover_env import TRAVERSE_ENV_ID

    env = gym.make(TRAVERSE_ENV_ID, condition=condition, soil=soil,
                   slope_deg_range=tuple(slope_range_deg), contact_model="paper")
    reverse = np.zeros(8, np.float32)
    reverse[4:] = -1.0
    out = {}
    try:
        for name, action in (("full_reverse", reverse), ("zero", np.zeros(8, np.float32))):
            _, info = env.reset(seed=seed)
            dt_s = env.unwrapped.config.task.control_period_s
            speeds, ys, reason = [], [], None
            for _ in range(max_steps):
                _, _, terminated, truncated, info = env.step(action)
                speeds.append(info["speed_m_s"])
                ys.append(info["y_m"])
                if terminated or truncated:
                    reason = info["termination_reason"] or "time_limit"
                    break
            top = int(np.argmax(speeds))
            lo = max(top - 5, 0)
            out[name] = {
                "slope_deg": info["slope_deg"], "traction_margin": info["traction_margin"],
                "steps": len(speeds), "end": reason, "top_speed_m_s": speeds[top],
                "top_at_step": top + 1, "downhill_at_top_m": -ys[top],
                "accel_before_top_m_s2": (speeds[top] - speeds[lo]) / (dt_s * (top - lo))
                if top > lo else None,
                "g_sin_slope_m_s2": GRAVITY_M_S2 * math.sin(math.radians(info["slope_deg"])),
            }
    finally:
        env.close()
    return out


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.reverse_slide"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int_at_least(0), default=2)
    parser.add_argument("--soil", default="sandy_loam")
    parser.add_argument("--slope", type=float, nargs=2, default=(20.0, 25.0),
                        metavar=("LOW_DEG", "HIGH_DEG"))
    args = parser.parse_args(argv)
    result = run(args.seed, args.soil, tuple(args.slope))
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
