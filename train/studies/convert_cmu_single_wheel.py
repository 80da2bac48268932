"""Convert the CMU K10 mini-wheel single-wheel trials (.mat) to rover_env's CSV, once.

The source is ``raw-data-processing/all_{smooth,grouser}_data.mat`` of the public repository
``robomechanics/3d-terramechanics`` (MIT licence, C. Pavlov, Carnegie Mellon University). Each
file holds 189 averaged trials: slip angle 0-90 deg in 15 deg steps x 9 rim-speed set points
(0-100 mm/s) x 3 repeats, the carriage driven at 10 mm/s.

Frames. The authors' scripts (``terramechanics/average_data_to_model.m``, ``run_model.m``) map
the force-torque sensor to their wheel frame as: longitudinal force = -avg_Fy, lateral force =
avg_Fx, load = -avg_Fz, sinkage = -avg_Z [mm], and drive their model with v_x = V cos(beta),
v_y = -V sin(beta), omega = Vry / r. Their wheel slides towards -y and the measured lateral
force is positive: it opposes the slide. rover_env's wheel frame (x heading, y left, z up,
forces on the wheel) takes the mirror image about the x-z plane, so that the slip angle is
positive: ``slip_angle_rad = +beta`` (sliding towards +y) and ``side_force_n = -avg_Fx``
(negative: against the slide). Longitudinal force, load and sinkage do not change under the
mirror: ``drawbar_pull_n = -avg_Fy``, ``load_n = -avg_Fz``, ``sinkage_m = -avg_Z / 1000``.

Speeds: ``rim_speed_m_s`` is the measured mean rim speed r omega (avg_Vry), ``travel_speed_m_s``
the measured carriage speed V (avg_Vx); the slip ratio in rover_env's definition (eq. 1 on the
wheel's heading velocity v_x = V cos beta) is computed from them by
:mod:`rover_env.terramechanics.single_wheel`, not stored.

Usage (the ``.mat`` files from a checkout, or read out of a git mirror with ``git show``)::

    python -m train.studies.convert_cmu_single_wheel --mat-dir DIR --commit SHA
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog

OUT = Path(__file__).resolve().parents[2] / "rover_env" / "terramechanics" / "data"
CSV_NAME = "cmu_k10_single_wheel.csv"
WHEELS = {"smooth": "all_smooth_data.mat", "grouser": "all_grouser_data.mat"}
COLUMNS = [
    "wheel", "slip_angle_deg", "rim_speed_setpoint_mm_s", "repeat", "source_trial_num",
    "slip_angle_rad", "rim_speed_m_s", "travel_speed_m_s",
    "load_n", "drawbar_pull_n", "side_force_n", "sinkage_m",
    "load_std_n", "drawbar_pull_std_n", "side_force_std_n", "sinkage_std_m",
    "source_slip",
]


def convert_trial(wheel: str, t) -> dict:
    """One trial (a MATLAB struct read by scipy) as a CSV row in rover_env's frame and SI units."""
    return {
        "wheel": wheel,
        "slip_angle_deg": int(t.beta),
        "rim_speed_setpoint_mm_s": int(t.Vry),
        "repeat": 0,
        "source_trial_num": int(t.trial_num),
        "slip_angle_rad": math.radians(float(t.beta)),
        "rim_speed_m_s": float(t.avg_Vry) / 1000.0,
        "travel_speed_m_s": float(t.avg_Vx) / 1000.0,
        "load_n": -float(t.avg_Fz),
        "drawbar_pull_n": -float(t.avg_Fy),
        "side_force_n": -float(t.avg_Fx),
        "sinkage_m": -float(t.avg_Z) / 1000.0,
        "load_std_n": float(t.std_Fz),
        "drawbar_pull_std_n": float(t.std_Fy),
        "side_force_std_n": float(t.std_Fx),
        "sinkage_std_m": float(t.std_Z) / 1000.0,
        "source_slip": float(t.slip),
    }


def read_mat(path: Path, wheel: str) -> list[dict]:
    from scipy.io import loadmat

    trials = loadmat(path, squeeze_me=True, struct_as_record=False)["all_results"]
    rows = [convert_trial(wheel, t) for t in np.atleast_1d(trials)]
    # stable sort: the repeats of one set point keep the file's order, numbered 0, 1, 2
    rows.sort(key=lambda r: (r["slip_angle_deg"], r["rim_speed_setpoint_mm_s"]))
    for i, row in enumerate(rows):
        same = i > 0 and all(rows[i - 1][k] == row[k]
                             for k in ("slip_angle_deg", "rim_speed_setpoint_mm_s"))
        row["repeat"] = rows[i - 1]["repeat"] + 1 if same else 0
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.convert_cmu_single_wheel"),
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--mat-dir", type=Path, required=True,
                        help="folder holding all_smooth_data.mat and all_grouser_data.mat")
    parser.add_argument("--commit", required=True,
                        help="commit of robomechanics/3d-terramechanics the files come from")
    parser.add_argument("--out", type=Path, default=OUT, help="output folder")
    args = parser.parse_args(argv)
    rows = [row for wheel, name in WHEELS.items() for row in read_mat(args.mat_dir / name, wheel)]
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / CSV_NAME, "w", newline="") as f:
        f.write(f"# robomechanics/3d-terramechanics@{args.commit} raw-data-processing/"
                "all_{smooth,grouser}_data.mat (MIT licence, see LICENSE-3d-terramechanics.txt); "
                "converted by train/studies/convert_cmu_single_wheel.py\n")
        writer = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v)
                             for k, v in row.items()})
    print(f"{len(rows)} trials -> {args.out / CSV_NAME}")


if __name__ == "__main__":
    main()
