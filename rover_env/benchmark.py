"""Cost of one coupled physics step against a bare ``stepSimulation`` of the same rover.

    python -m rover_env.benchmark [--steps 4000]

Both are measured side by side in one run, on the same state: the rover driving at 12 rpm on
the 10 deg Table-1 slope. A snapshot (``saveState``) is restored every 20 steps so that the bare
steps (no soil forces: the rover starts to fall) never reach a different contact situation.
Prints JSON with the median cost per step [us] of the coupled step (read wheel states, contact
frames, terramechanics, apply forces, step, read motor torques), of the bare step, their ratio
``coupled_to_bare_ratio``, of the wheel-contact part alone, and the real-time factor of the
coupled simulation (wall-clock seconds per simulated second, < 1 = faster than real time); and
the median cost of one env step of ``RoverSlopeTraverse-v0`` (``env_step_ms``).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
import pybullet as p

from .sim import RoverSim
from .terrain import SlopeTerrain
from .terramechanics import SOIL_PRESETS

BLOCK = 20


def _median_us(fn, sim: RoverSim, snapshot: tuple, steps: int) -> float:
    times = np.empty(steps)
    for i in range(steps):
        if i % BLOCK == 0:
            sim.restore_state(snapshot)
        t0 = time.perf_counter()
        fn()
        times[i] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


def run(steps: int = 4000) -> dict:
    sim = RoverSim(SlopeTerrain(math.radians(10.0)), SOIL_PRESETS["ishigami_lunar_simulant"])
    try:
        sim.reset()
        sim.set_commands(np.zeros(4), np.full(4, 12 * 2 * math.pi / 60))
        sim.step(240)
        cid = sim.client_id
        snapshot = sim.save_state()
        coupled, bare, contact = [], [], []
        n = steps // 5
        for _ in range(5):  # interleave so that machine noise hits all alike
            coupled.append(_median_us(lambda: sim.step(1), sim, snapshot, n))
            bare.append(_median_us(lambda: p.stepSimulation(physicsClientId=cid), sim, snapshot,
                                   n))
            contact.append(_median_us(sim.wheel_forces, sim, snapshot, n))
        sim.remove_state(snapshot)
        coupled_us = float(np.median(coupled))
        bare_us = float(np.median(bare))
        return {
            "physics_dt_s": sim.config.physics_dt_s,
            "coupled_step_us": coupled_us,
            "bare_step_us": bare_us,
            "coupled_to_bare_ratio": coupled_us / bare_us,
            "wheel_contact_us": float(np.median(contact)),
            # wall-clock seconds per simulated second (Chrono's convention: < 1 = faster than
            # real time), and its inverse
            "real_time_factor": coupled_us * 1e-6 / sim.config.physics_dt_s,
            "simulated_s_per_wall_s": sim.config.physics_dt_s / (coupled_us * 1e-6),
        }
    finally:
        sim.close()


def env_step_ms(steps: int = 1000) -> float:
    """Median wall time of one ``RoverSlopeTraverse-v0`` step (default 24 physics steps) [ms],
    driving the paper's case C on the nominal condition, resetting at episode ends."""
    from .envs.slope_traverse import RoverSlopeTraverseEnv

    env = RoverSlopeTraverseEnv()
    try:
        env.reset(seed=0)
        action = np.array([1 / 3, 1 / 3, 1 / 3, 1 / 3, 0.503, 0.503, 0.503, 0.503], np.float32)
        times = np.empty(steps)
        for i in range(steps):
            t0 = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(action)
            times[i] = time.perf_counter() - t0
            if terminated or truncated:
                env.reset()
        return float(np.median(times) * 1e3)
    finally:
        env.close()


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description="coupled vs bare physics step cost")
    parser.add_argument("--steps", type=int, default=4000)
    args = parser.parse_args(argv)
    result = run(args.steps)
    result["env_step_ms"] = env_step_ms()
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
