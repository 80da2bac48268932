"""The ruts after an episode, drawn; and what showing them in the rgb_array frame would cost.

    python -m train.studies.ruts [--out assets/figures/ruts_case_c.png] [--json PATH]

Plays one episode of ``RoverSlopeTraverse-v1`` with ``deformable_terrain=True`` on the paper's
10 deg slope with the paper's case C steering (all four wheels at 15 deg, 12 rpm) until it ends,
then draws ``env.unwrapped.rut_map()`` from above (rut depth colour map, cropped to the
tracks) with each wheel centre's path overlaid (``--out``).

It then measures, in a separate headless PyBullet client, the cost of updating a
``GEOM_HEIGHTFIELD`` ground of the grid's shape in place (``createCollisionShape(...,
replaceHeightfieldIndex=...)``, the only way PyBullet changes a heightfield), for the whole grid
and for a 1 m x 1 m window of 1 cm cells, against the env step and the rgb_array frame of the
same run (medians, ms). Prints JSON.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pybullet as p

import rover_env
from rover_env.cli import command_prog
from rover_env.rover import WHEEL_NAMES

#: Case C: 15 deg on every wheel (the action's steering is a fraction of max_steering_deg).
CASE_C_STEERING_DEG = 15.0


def episode(max_steps: int = 600) -> dict:
    """One case-C episode on deformable terrain: the rut map, its extent, the wheel paths, the
    median env step [ms]."""
    env = gym.make(rover_env.ENV_ID, deformable_terrain=True, slope_deg=10.0)
    try:
        env.reset(seed=0)
        unwrapped = env.unwrapped
        action = np.zeros(8, np.float32)
        action[:4] = CASE_C_STEERING_DEG / unwrapped.config.rover.max_steering_deg
        paths, times, info = [], [], {}
        for _ in range(max_steps):
            t0 = time.perf_counter()
            _, _, terminated, truncated, info = env.step(action)
            times.append(time.perf_counter() - t0)
            paths.append(unwrapped.sim.wheel_contact_inputs()[0][:, 0:2])
            if terminated or truncated:
                break
        return {"ruts_m": unwrapped.rut_map(), "extent_m": unwrapped.rut_map_extent(),
                "wheel_xy_m": np.array(paths), "env_step_ms": float(np.median(times) * 1e3),
                "steps": len(times), "end": info.get("termination_reason"),
                "max_rut_mm": float(unwrapped.rut_map().max() * 1e3)}
    finally:
        env.close()


def draw(result: dict, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ruts, (x0, x1, y0, y1) = result["ruts_m"] * 1e3, result["extent_m"]
    cell_x = (x1 - x0) / ruts.shape[1]
    cell_y = (y1 - y0) / ruts.shape[0]
    rows, cols = np.nonzero(ruts > 0.0)
    r0, r1 = max(rows.min() - 20, 0), min(rows.max() + 21, ruts.shape[0])
    c0, c1 = max(cols.min() - 20, 0), min(cols.max() + 21, ruts.shape[1])
    crop = ruts[r0:r1, c0:c1]
    extent = (x0 + c0 * cell_x, x0 + c1 * cell_x, y0 + r0 * cell_y, y0 + r1 * cell_y)
    fig, ax = plt.subplots(figsize=(10, 4))
    im = ax.imshow(np.ma.masked_equal(crop, 0.0), origin="lower", extent=extent,
                   cmap="viridis", interpolation="nearest")
    for w in range(len(WHEEL_NAMES)):
        xy = result["wheel_xy_m"][:, w]
        ax.plot(xy[:, 0], xy[:, 1], lw=0.8, color="red" if w < 2 else "white",
                label=("front" if w < 2 else "rear") + " wheel centres" if w in (0, 2) else None)
    ax.set(xlabel="world x (along the contour) [m]", ylabel="world y (horizontal, uphill) [m]",
           title="Ruts after a case-C episode (10 deg slope, 15 deg crab on all wheels): "
                 "rut depth below the undisturbed soil")
    ax.set_aspect("equal")
    ax.legend(loc="upper left", fontsize=8, facecolor="0.8")
    fig.colorbar(im, ax=ax, label="rut depth [mm]", shrink=0.8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def heightfield_update_ms(shape: tuple[int, int], repeats: int) -> float:
    """Median wall time [ms] of replacing a heightfield of ``shape`` (rows, cols) in place."""
    cid = p.connect(p.DIRECT)
    try:
        ny, nx = shape
        data = np.zeros(ny * nx)
        kwargs = {"meshScale": [0.01, 0.01, 1.0], "numHeightfieldRows": nx,
                  "numHeightfieldColumns": ny, "physicsClientId": cid}
        shape_id = p.createCollisionShape(p.GEOM_HEIGHTFIELD, heightfieldData=data.tolist(),
                                          **kwargs)
        p.createMultiBody(0, shape_id, physicsClientId=cid)
        times = []
        rng = np.random.default_rng(0)
        for _ in range(repeats):
            data = rng.uniform(-0.03, 0.0, ny * nx)
            t0 = time.perf_counter()
            p.createCollisionShape(p.GEOM_HEIGHTFIELD, heightfieldData=data.tolist(),
                                   replaceHeightfieldIndex=shape_id, **kwargs)
            times.append(time.perf_counter() - t0)
        return float(np.median(times) * 1e3)
    finally:
        p.disconnect(cid)


def render_ms(repeats: int = 20) -> float:
    """Median wall time [ms] of one rgb_array frame (320 x 240) of the env."""
    env = gym.make(rover_env.ENV_ID, render_mode="rgb_array")
    try:
        env.reset(seed=0)
        env.render()
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            env.render()
            times.append(time.perf_counter() - t0)
        return float(np.median(times) * 1e3)
    finally:
        env.close()


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.ruts"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("assets/figures/ruts_case_c.png"))
    parser.add_argument("--json", type=Path, help="also write the result here")
    args = parser.parse_args(argv)
    result = episode()
    figure = draw(result, args.out)
    grid_shape = result["ruts_m"].shape
    report = {
        "figure": str(figure), "steps": result["steps"], "end": result["end"],
        "max_rut_mm": result["max_rut_mm"], "grid_shape": list(grid_shape),
        "env_step_ms": result["env_step_ms"],
        "rgb_array_frame_ms": render_ms(),
        "heightfield_update_full_grid_ms": heightfield_update_ms(grid_shape, 3),
        "heightfield_update_1m_window_ms": heightfield_update_ms((100, 100), 20),
    }
    report["full_grid_update_to_frame_ratio"] = (report["heightfield_update_full_grid_ms"]
                                                 / report["rgb_array_frame_ms"])
    text = json.dumps(report, indent=1)
    print(text)
    if args.json:
        args.json.write_text(text)
    return report


if __name__ == "__main__":
    main()
