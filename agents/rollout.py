"""One episode of any agent with SB3's ``predict()`` in a Gymnasium env, with its outcome."""

from __future__ import annotations

import numpy as np

__all__ = ["run_episode"]


def run_episode(agent, env, seed: int | None = None, record_trajectory: bool = False) -> dict:
    """Drive one episode deterministically; ``episode_start`` is True on the first step so that
    stateful agents reset.

    Returns ``success, termination_reason, time_s, mean_cross_track_error_m, energy_j,
    mean_slip_ratio, max_sinkage_m, return`` and, with ``record_trajectory``, ``x_m, y_m,
    yaw_rad`` arrays (one entry per control step, the start included).
    """
    obs, info = env.reset(seed=seed)
    errors, slips, sinkages = [info["cross_track_error_m"]], [], [float(np.max(info["sinkage_m"]))]
    xs, ys, yaws = [info["x_m"]], [info["y_m"]], [info["yaw_rad"]]
    episode_start = np.array([True])
    total, done = 0.0, False
    while not done:
        action, _ = agent.predict(obs, state=None, episode_start=episode_start, deterministic=True)
        episode_start = np.array([False])
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        done = terminated or truncated
        errors.append(info["cross_track_error_m"])
        slips.append(float(np.mean(info["slip_ratio"])))
        sinkages.append(float(np.max(info["sinkage_m"])))
        if record_trajectory:
            xs.append(info["x_m"])
            ys.append(info["y_m"])
            yaws.append(info["yaw_rad"])
    out = {
        "success": bool(info["is_success"]),
        "termination_reason": info["termination_reason"] or ("time_limit" if truncated else None),
        "time_s": float(info["time_s"]),
        "mean_cross_track_error_m": float(np.mean(errors)),
        "energy_j": float(info["energy_j"]),
        "mean_slip_ratio": float(np.mean(slips)),
        "max_sinkage_m": float(np.max(sinkages)),
        "return": total,
    }
    if record_trajectory:
        out.update(x_m=np.array(xs), y_m=np.array(ys), yaw_rad=np.array(yaws))
    return out
