"""Reproduce the paper's five steering experiments with the all-wheel dynamics simulation.

    python -m train.reproduce_paper --out DIR [--physics-dt-s 0.0041667]

All wheels at 12 rpm for 15 s on Table-1 soil (Ishigami et al., Tables 2 and 3):

==========  ===========  ==================  ================
case        terrain      front / rear steer  paper's outcome
==========  ===========  ==================  ================
flat-a      flat         15 / 0 deg          left turn
flat-b      flat         -30 / 0 deg         right turn
slope-A     10 deg slope 0 / 0 deg           slides downhill, no yaw
slope-B     10 deg slope 15 / 0 deg          curves uphill, traverses
slope-C     10 deg slope 15 / 15 deg         crabs uphill, no yaw
==========  ===========  ==================  ================

Writes ``DIR/<case>.csv`` (columns ``t_s,x_m,y_m,z_m,yaw_rad,roll_rad,pitch_rad,speed_m_s`` then
``slip_ratio_<wheel>``, ``slip_angle_rad_<wheel>``, ``sinkage_m_<wheel>`` for the wheels
front_left, front_right, rear_left, rear_right; x, y, yaw, roll, pitch in the slope frame: x along
the contour, y uphill), ``DIR/trajectories_flat.png``, ``DIR/trajectories_slope.png`` and
``DIR/yaw_slope.png`` (like the paper's Figs. 12-15), and ``DIR/summary.json``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog
from rover_env.rovers import DEFAULT_ROVER, ROVERS, RoverSpec
from rover_env.sim import DEFAULT_PHYSICS_DT_S, RoverSim, SimConfig
from rover_env.terrain import FlatTerrain, SlopeTerrain
from rover_env.terramechanics import SOIL_PRESETS, SoilParameters
from rover_env.units import PAPER_WHEEL_RPM, rpm_to_rad_s

#: The paper's soil: Table 1 with k_x = 0.018 m, k_y = 0.019 m (mid-range, see soil.py).
TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]
#: Table 1's ranges of the shear deformation moduli [m]: ends and the preset's mid-range value.
K_X_RANGE_M = (0.014, 0.018, 0.023)
K_Y_RANGE_M = (0.016, 0.019, 0.022)
WHEEL_RPM = PAPER_WHEEL_RPM
DURATION_S = 15.0
SAMPLE_PERIOD_S = 0.05


@dataclasses.dataclass(frozen=True)
class PaperCase:
    """One of the paper's experiments: terrain slope and fixed steering angles."""

    name: str
    slope_deg: float
    front_deg: float
    rear_deg: float


PAPER_CASES: dict[str, PaperCase] = {
    c.name: c
    for c in (
        PaperCase("flat-a", 0.0, 15.0, 0.0),
        PaperCase("flat-b", 0.0, -30.0, 0.0),
        PaperCase("slope-A", 10.0, 0.0, 0.0),
        PaperCase("slope-B", 10.0, 15.0, 0.0),
        PaperCase("slope-C", 10.0, 15.0, 15.0),
    )
}

BASE_COLUMNS = ("t_s", "x_m", "y_m", "z_m", "yaw_rad", "roll_rad", "pitch_rad", "speed_m_s")


def columns(rover: RoverSpec = DEFAULT_ROVER) -> tuple[str, ...]:
    """The CSV columns of a run of ``rover``: the pose, then per wheel (in spec order) its slip
    ratio, slip angle and sinkage."""
    return BASE_COLUMNS + tuple(f"{q}_{w}" for q in ("slip_ratio", "slip_angle_rad", "sinkage_m")
                                for w in rover.wheel_names)


#: The columns of the paper's rover.
COLUMNS = columns()


def run_case(case: PaperCase, physics_dt_s: float | None = DEFAULT_PHYSICS_DT_S,
             duration_s: float = DURATION_S, sample_period_s: float = SAMPLE_PERIOD_S,
             soil: SoilParameters = TABLE1, sim_config: SimConfig | None = None,
             rover: RoverSpec = DEFAULT_ROVER) -> dict[str, np.ndarray]:
    """Simulate one case with ``rover`` (default: the paper's) from rest on ``soil`` (default:
    the Table-1 preset); returns the CSV columns (:func:`columns`) as arrays, sampled every
    ``sample_period_s`` (a multiple of the physics step). The case's front and rear angles go
    to the rover's front and rear steering wheels. ``sim_config`` (default: the rover's,
    ``SimConfig.for_rover``) gives the other numerical settings; its physics step is replaced
    by ``physics_dt_s`` (None: the rover's)."""
    if physics_dt_s is None:
        physics_dt_s = rover.physics_dt_s
    steps_per_sample = round(sample_period_s / physics_dt_s)
    if steps_per_sample < 1 or not math.isclose(steps_per_sample * physics_dt_s, sample_period_s,
                                                rel_tol=1e-9):
        raise ValueError(f"sample_period_s={sample_period_s!r} is not a multiple of "
                         f"physics_dt_s={physics_dt_s!r}")
    terrain = SlopeTerrain(math.radians(case.slope_deg)) if case.slope_deg else FlatTerrain()
    config = dataclasses.replace(sim_config or SimConfig.for_rover(rover),
                                 physics_dt_s=physics_dt_s)
    sim = RoverSim(terrain, soil, config, rover=rover)
    try:
        front = np.array(rover.steer_axle_signs) > 0
        steer = np.radians(np.where(front, case.front_deg, case.rear_deg))
        sim.reset(steering_rad=steer)
        sim.set_commands(steer, np.full(rover.n_wheels, rpm_to_rad_s(WHEEL_RPM)))
        rows = []
        n_samples = round(duration_s / sample_period_s)
        for k in range(n_samples + 1):
            if k:
                sim.step(steps_per_sample)
            pose = sim.pose()
            sf = sim.slope_frame(pose)
            tel = sim.telemetry
            rows.append([sim.time_s, sf["x_m"], sf["y_m"], float(pose.position_m[2]),
                         sf["yaw_rad"], sf["roll_rad"], sf["pitch_rad"], sf["speed_m_s"],
                         *tel.slip_ratio, *tel.slip_angle_rad, *tel.sinkage_m])
    finally:
        sim.close()
    data = np.array(rows)
    return {c: data[:, i] for i, c in enumerate(columns(rover))}


def summarize(data: dict[str, np.ndarray]) -> dict[str, float]:
    """Outcome figures of one run: end position, yaw change, mean speed, path radius."""
    dx = np.diff(data["x_m"])
    dy = np.diff(data["y_m"])
    path_m = float(np.hypot(dx, dy).sum())
    duration = float(data["t_s"][-1] - data["t_s"][0])
    yaw_change = float(np.unwrap(data["yaw_rad"])[-1] - data["yaw_rad"][0])
    return {
        "x_end_m": float(data["x_m"][-1]),
        "y_end_m": float(data["y_m"][-1]),
        "yaw_change_deg": math.degrees(yaw_change),
        "mean_speed_m_s": path_m / duration,
        "turn_radius_m": path_m / abs(yaw_change) if abs(yaw_change) > 1e-6 else math.inf,
    }


def shear_modulus_sensitivity(cases=("slope-A", "slope-C")) -> list[dict[str, float]]:
    """Yaw change and end point of the slope cases over Table 1's k_x x k_y ranges (3 x 3):
    how much of the slope yaw the soil's two free parameters decide."""
    rows = []
    for k_x in K_X_RANGE_M:
        for k_y in K_Y_RANGE_M:
            soil = dataclasses.replace(TABLE1, k_x_m=k_x, k_y_m=k_y)
            row = {"k_x_m": k_x, "k_y_m": k_y}
            for name in cases:
                s = summarize(run_case(PAPER_CASES[name], soil=soil))
                row[f"{name}_yaw_change_deg"] = s["yaw_change_deg"]
                row[f"{name}_y_end_m"] = s["y_end_m"]
            rows.append(row)
    return rows


def convergence_gaps(fine_dt_s: float = DEFAULT_PHYSICS_DT_S / 2,
                     coarse_dt_s: float = DEFAULT_PHYSICS_DT_S,
                     fine_config: SimConfig | None = None,
                     coarse_config: SimConfig | None = None) -> dict[str, dict[str, float]]:
    """Per case, the largest gap between the trajectories at two time steps: position [mm]
    and yaw [deg] over the 15 s (sampled every 0.05 s). ``fine_config`` and ``coarse_config``
    (default: SimConfig's defaults) are the other numerical settings of each run (e.g. its
    ``vertical_scheme``)."""
    gaps = {}
    for name, case in PAPER_CASES.items():
        fine = run_case(case, fine_dt_s, sim_config=fine_config)
        coarse = run_case(case, coarse_dt_s, sim_config=coarse_config)
        gaps[name] = {
            "position_gap_mm": 1000 * float(np.hypot(fine["x_m"] - coarse["x_m"],
                                                     fine["y_m"] - coarse["y_m"]).max()),
            "yaw_gap_deg": math.degrees(float(np.abs(fine["yaw_rad"] - coarse["yaw_rad"]).max())),
        }
    return gaps


def write_csv(data: dict[str, np.ndarray], path: Path) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(data))
        for row in zip(*data.values()):
            w.writerow([f"{v:.6g}" for v in row])


def plot(results: dict[str, dict[str, np.ndarray]], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for group, title in (("flat", "Horizontal ground (paper Figs. 12-13)"),
                         ("slope", "10 deg slope traverse, downhill = -y (paper Fig. 14)")):
        fig, ax = plt.subplots(figsize=(6.5, 5.5))
        for name, data in results.items():
            if name.startswith(group):
                c = PAPER_CASES[name]
                ax.plot(data["x_m"], data["y_m"],
                        label=f"{name}: front {c.front_deg:g}, rear {c.rear_deg:g} deg")
                ax.plot(data["x_m"][::20], data["y_m"][::20], "k.", ms=3)
        ax.plot(0, 0, "ko")
        ax.set_xlabel("x [m] (along the contour)" if group == "slope" else "x [m]")
        ax.set_ylabel("y [m] (uphill)" if group == "slope" else "y [m]")
        ax.set_aspect("equal")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        ax.set_title(f"{title}\n12 rpm, 15 s, dots every 1 s", fontsize=10)
        fig.tight_layout()
        path = out / f"trajectories_{group}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name, data in results.items():
        if name.startswith("slope"):
            ax.plot(data["t_s"], np.degrees(np.unwrap(data["yaw_rad"])), label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("yaw [deg] (+ = uphill)")
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    ax.set_title("Yaw on the 10 deg slope (paper Fig. 15)", fontsize=10)
    fig.tight_layout()
    path = out / "yaw_slope.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)
    return paths


def main(argv=None) -> dict[str, dict[str, float]]:
    parser = argparse.ArgumentParser(prog=command_prog("train.reproduce_paper"),
                                     description="reproduce the paper's five experiments")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--physics-dt-s", type=float, default=None,
                        help="physics step [s] (default: the rover's, "
                             f"1/{round(1 / DEFAULT_PHYSICS_DT_S)} s for the paper's)")
    parser.add_argument("--rover", choices=sorted(ROVERS), default=DEFAULT_ROVER.name,
                        help="the rover the cases run on (rover_env.rovers.ROVERS; default "
                             "%(default)s)")
    parser.add_argument("--cases", nargs="+", default=list(PAPER_CASES), choices=list(PAPER_CASES))
    parser.add_argument("--sensitivity", action="store_true",
                        help="also run slope-A and slope-C over Table 1's k_x x k_y ranges "
                             "(writes sensitivity.json)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rover = ROVERS[args.rover]
    results = {name: run_case(PAPER_CASES[name], args.physics_dt_s, rover=rover)
               for name in args.cases}
    summary = {}
    for name, data in results.items():
        write_csv(data, args.out / f"{name}.csv")
        summary[name] = summarize(data)
    plot(results, args.out)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    for name, s in summary.items():
        print(f"{name:8s} end x {s['x_end_m']:+.3f} m  y {s['y_end_m']:+.3f} m  "
              f"yaw change {s['yaw_change_deg']:+6.1f} deg  mean speed {s['mean_speed_m_s']:.4f} m/s")
    if args.sensitivity:
        rows = shear_modulus_sensitivity()
        (args.out / "sensitivity.json").write_text(json.dumps(rows, indent=2))
        print("k_x [m]  k_y [m]  slope-A yaw [deg]  slope-C yaw [deg]")
        for r in rows:
            print(f"{r['k_x_m']:.3f}    {r['k_y_m']:.3f}    {r['slope-A_yaw_change_deg']:+6.1f}"
                  f"             {r['slope-C_yaw_change_deg']:+6.1f}")
    print(f"written to {args.out}")
    return summary


if __name__ == "__main__":
    main()
