"""Cost of one coupled physics step against a bare ``stepSimulation`` of the same rover.

    python -m rover_env.benchmark [--steps 4000]

Both are measured side by side in one run, on the same state: the rover driving at 12 rpm on
the 10 deg Table-1 slope. A snapshot (``saveState``) is restored every 20 steps so that the bare
steps (no soil forces: the rover starts to fall) never reach a different contact situation.
Prints JSON with the median cost per step [us] of the coupled step (read wheel states, contact
frames, terramechanics, apply forces, step, read motor torques), of the bare step, their ratio
``coupled_to_bare_ratio``, of the wheel-contact part alone, and the real-time factor of the
coupled simulation (wall-clock seconds per simulated second, < 1 = faster than real time).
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


def _median_us(fn, client_id: int, state_id: int, steps: int) -> float:
    times = np.empty(steps)
    for i in range(steps):
        if i % BLOCK == 0:
            p.restoreState(state_id, physicsClientId=client_id)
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
        state_id = p.saveState(physicsClientId=cid)
        coupled, bare, contact = [], [], []
        for _ in range(5):  # interleave so that machine noise hits all alike
            coupled.append(_median_us(lambda: sim.step(1), cid, state_id, steps // 5))
            bare.append(_median_us(lambda: p.stepSimulation(physicsClientId=cid), cid, state_id,
                                   steps // 5))
            contact.append(_median_us(sim.wheel_forces, cid, state_id, steps // 5))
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


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description="coupled vs bare physics step cost")
    parser.add_argument("--steps", type=int, default=4000)
    args = parser.parse_args(argv)
    result = run(args.steps)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
