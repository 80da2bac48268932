"""How steady a rover is parked and driving, per physics step: the numbers behind a rover
spec's ``physics_dt_s`` and ``soil_damping_n_s_m``.

    python -m train.studies.rocker_bogie --rover rocker_bogie_6wheel

For each physics step (and the soil damping: the rover's and any ``--soil-damping``), the rover
is placed on the Table-1 soil and held for ``--seconds`` on flat ground and on a 10 deg slope
parked (wheel speed 0), and on the slope driving at the paper's 12 rpm. Prints JSON rows: the
largest standard deviation of a wheel's vertical load over the second half [N], its mean load
per wheel [N], and how far the rover moved [m] (parked: the creep downhill).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from rover_env.cli import command_prog
from rover_env.rovers import ROVERS
from rover_env.sim import RoverSim, SimConfig
from rover_env.terrain import FlatTerrain, SlopeTerrain
from rover_env.terramechanics import SOIL_PRESETS
from rover_env.units import PAPER_WHEEL_SPEED_RAD_S


def hold(rover: str, slope_deg: float, wheel_speed_rad_s: float, seconds: float,
         physics_dt_s: float, soil_damping_n_s_m: float) -> dict:
    """One run: the load swing, mean loads and displacement of the rover held at a command."""
    spec = ROVERS[rover]
    terrain = SlopeTerrain(math.radians(slope_deg)) if slope_deg else FlatTerrain()
    config = SimConfig.for_rover(spec, physics_dt_s=physics_dt_s,
                                 soil_damping_n_s_m=soil_damping_n_s_m)
    sim = RoverSim(terrain, SOIL_PRESETS["ishigami_lunar_simulant"], config, rover=spec)
    try:
        sim.reset()
        start = sim.slope_frame()
        n = round(seconds / physics_dt_s)
        loads = []
        sim.set_commands(np.zeros(spec.n_steered), np.full(spec.n_wheels, wheel_speed_rad_s))
        for k in range(n):
            sim.step()
            if k >= n // 2:
                loads.append(sim.telemetry.vertical_force_n.copy())
        end = sim.slope_frame()
    finally:
        sim.close()
    loads = np.array(loads)
    return {"rover": rover, "slope_deg": slope_deg, "wheel_speed_rad_s": wheel_speed_rad_s,
            "physics_dt_s": physics_dt_s, "soil_damping_n_s_m": soil_damping_n_s_m,
            "load_swing_n": float(loads.std(axis=0).max()),
            "mean_load_n": [round(float(v), 2) for v in loads.mean(axis=0)],
            "moved_m": float(math.hypot(end["x_m"] - start["x_m"], end["y_m"] - start["y_m"]))}


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.rocker_bogie"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--rover", choices=sorted(ROVERS), default="rocker_bogie_6wheel")
    parser.add_argument("--physics-dt", type=float, nargs="+",
                        default=[1 / 120, 1 / 240, 1 / 480])
    parser.add_argument("--soil-damping", type=float, nargs="*", default=[300.0],
                        help="soil dampings [N s/m] besides the rover's (default: 300)")
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args(argv)
    spec = ROVERS[args.rover]
    dampings = sorted({spec.soil_damping_n_s_m, *args.soil_damping})
    rows = []
    for c in dampings:
        for dt in args.physics_dt:
            for slope_deg, speed in ((0.0, 0.0), (10.0, 0.0), (10.0, PAPER_WHEEL_SPEED_RAD_S)):
                row = hold(args.rover, slope_deg, speed, args.seconds, dt, c)
                rows.append(row)
                print(json.dumps(row), flush=True)
    return rows


if __name__ == "__main__":
    main()
