"""Single-wheel characteristic curves at the equilibrium sinkage of a given load.

    python -m rover_env.terramechanics.curves --soil ishigami_lunar_simulant --load-n 85.8 --out DIR

At every (slip ratio, slip angle) point the sinkage is the one at which F_z carries the load
(:func:`static_sinkage`), i.e. the wheel is in vertical equilibrium, as on a vehicle; where the
soil cannot carry the load even with the rim buried (a slip-sinkage soil at high slip) the row
has sinkage = radius and NaN forces. Writes ``DIR/<soil>_vs_slip_ratio.png``,
``DIR/<soil>_vs_slip_angle.png``, the data in ``DIR/<soil>_curves.csv`` (columns
``sweep,slip_ratio,slip_angle_deg,sinkage_m,drawbar_pull_n,side_force_n,vertical_force_n,
resisting_torque_nm,aligning_moment_nm,overturning_moment_nm``) and
``DIR/sinkage_vs_slip.png``: the equilibrium sinkage against the slip ratio of the chosen soil,
the Table-1 soil and its slip-sinkage variant, with and without the paper's 0.01 m paddles.

    python -m rover_env.terramechanics.curves --grouser-height-m 0.01 --grouser-count 16 ...
"""

from __future__ import annotations

import argparse
import csv
import logging
from pathlib import Path

import numpy as np

from ..cli import command_prog
from .forces import contact_forces, static_sinkage
from .soil import SOIL_PRESETS, WheelGeometry

log = logging.getLogger(__name__)

SLIP_ANGLES_DEG = (0.0, 5.0, 10.0, 20.0, 30.0)
SLIP_RATIOS = (0.0, 0.2, 0.4, 0.6)
COLUMNS = (
    "sweep", "slip_ratio", "slip_angle_deg", "sinkage_m", "drawbar_pull_n", "side_force_n",
    "vertical_force_n", "resisting_torque_nm", "aligning_moment_nm", "overturning_moment_nm",
)
FORCE_FIELDS = COLUMNS[4:]
#: Soils of the sinkage-against-slip figure (besides the chosen one).
SINKAGE_SOILS = ("ishigami_lunar_simulant", "ishigami_lunar_simulant_slip_sinkage")


def equilibrium(soil, wheel: WheelGeometry, load_n: float, s: np.ndarray, beta: np.ndarray):
    """(sinkage_m, ContactForces) at the equilibrium sinkage of each (s, beta) point; points the
    soil cannot carry with the rim buried get sinkage = radius and NaN forces."""
    r = wheel.radius_m
    carried = contact_forces(soil, wheel, np.full_like(s, r), s, beta).vertical_force_n >= load_n
    z = np.full_like(s, r)
    if carried.any():
        z[carried] = static_sinkage(soil, wheel, np.full(int(carried.sum()), load_n),
                                    s[carried], beta[carried])
    f = contact_forces(soil, wheel, z, s, beta)
    f = f._replace(**{k: np.where(carried, getattr(f, k), np.nan) for k in FORCE_FIELDS})
    return z, f


def compute_curves(soil_name: str, load_n: float, wheel: WheelGeometry, points: int = 46):
    """Rows (dicts keyed by COLUMNS) of both sweeps: against slip ratio and against slip angle."""
    if soil_name not in SOIL_PRESETS:
        raise ValueError(f"soil={soil_name!r} is not a preset; choose from {sorted(SOIL_PRESETS)}")
    soil = SOIL_PRESETS[soil_name]
    rows = []
    sweeps = [
        ("slip_ratio", np.linspace(-0.9, 0.9, points), np.radians(SLIP_ANGLES_DEG)),
        ("slip_angle", np.radians(np.linspace(-40.0, 40.0, points)), np.array(SLIP_RATIOS)),
    ]
    for sweep, x, params in sweeps:
        for p in params:
            if sweep == "slip_ratio":
                s, beta = x, np.full_like(x, p)
            else:
                s, beta = np.full_like(x, p), x
            z, f = equilibrium(soil, wheel, load_n, s, beta)
            for i in range(x.size):
                rows.append({
                    "sweep": sweep, "slip_ratio": s[i], "slip_angle_deg": np.degrees(beta[i]),
                    "sinkage_m": z[i], **{k: getattr(f, k)[i] for k in FORCE_FIELDS},
                })
    return rows


def plot_sinkage_vs_slip(soil_name: str, load_n: float, wheel: WheelGeometry,
                         out_dir: Path) -> Path:
    """Equilibrium sinkage [mm] against slip ratio (slip angle 0) of the chosen soil and the
    SINKAGE_SOILS, on the given wheel and with the paper's 0.01 m paddles."""
    import dataclasses

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = np.linspace(0.0, 0.9, 46)
    paddles = dataclasses.replace(wheel, grouser_height_m=0.01,
                                  grouser_count=max(wheel.grouser_count, 16))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for name in dict.fromkeys((soil_name, *SINKAGE_SOILS)):
        for w, style, tag in ((wheel, "-", ""), (paddles, "--", ", 0.01 m paddles")):
            z, f = equilibrium(SOIL_PRESETS[name], w, load_n, s, np.zeros_like(s))
            z_mm = np.where(np.isnan(f.vertical_force_n), np.nan, 1000.0 * z)
            ax.plot(s, z_mm, style, label=f"{name}{tag}")
    ax.axhline(1000.0 * wheel.radius_m, color="k", lw=0.8, ls=":")
    ax.text(0.9, 1000.0 * wheel.radius_m, "rim buried", ha="right", va="bottom", fontsize=8)
    ax.set_xlabel("slip ratio s [-]")
    ax.set_ylabel("equilibrium sinkage z [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="center left")
    ax.set_title(f"Sinkage against slip, load {load_n:g} N, slip angle 0\n"
                 "(curves end where the soil cannot carry the load)", fontsize=10)
    fig.tight_layout()
    path = out_dir / "sinkage_vs_slip.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_curves(rows, soil_name: str, load_n: float, out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    quantities = [
        ("drawbar_pull_n", "drawbar pull F_x [N]"),
        ("side_force_n", "side force F_y [N]"),
        ("resisting_torque_nm", "resisting torque T [N m]"),
        ("sinkage_m", "sinkage z [mm]"),
    ]
    paths = []
    for sweep, xkey, xlabel, pkey, plabel in [
        ("slip_ratio", "slip_ratio", "slip ratio s [-]", "slip_angle_deg", "beta = {:.0f} deg"),
        ("slip_angle", "slip_angle_deg", "slip angle beta [deg]", "slip_ratio", "s = {:.1f}"),
    ]:
        fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), sharex=True)
        sel = [r for r in rows if r["sweep"] == sweep]
        for p in sorted({round(r[pkey], 9) for r in sel}):
            curve = [r for r in sel if round(r[pkey], 9) == p]
            x = [r[xkey] for r in curve]
            for ax, (key, label) in zip(axes.ravel(), quantities):
                y = [r[key] * (1000.0 if key == "sinkage_m" else 1.0) for r in curve]
                ax.plot(x, y, label=plabel.format(p))
                ax.set_ylabel(label)
        for ax in axes.ravel():
            ax.grid(True, alpha=0.3)
            ax.axhline(0.0, color="k", lw=0.5)
        for ax in axes[1]:
            ax.set_xlabel(xlabel)
        axes[0, 0].legend(fontsize=8)
        fig.suptitle(f"{soil_name}, load {load_n:g} N, wheel at equilibrium sinkage")
        fig.tight_layout()
        path = out_dir / f"{soil_name}_vs_{sweep}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def write_csv(rows, path: Path) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def main(argv=None) -> list[Path]:
    parser = argparse.ArgumentParser(prog=command_prog("rover_env.terramechanics.curves"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--soil", default="ishigami_lunar_simulant", choices=sorted(SOIL_PRESETS))
    parser.add_argument("--load-n", type=float, default=85.8, help="wheel load [N]")
    parser.add_argument("--radius-m", type=float, default=0.09)
    parser.add_argument("--width-m", type=float, default=0.11)
    parser.add_argument("--grouser-height-m", type=float, default=0.0)
    parser.add_argument("--grouser-count", type=int, default=0)
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        wheel = WheelGeometry(args.radius_m, args.width_m, args.grouser_height_m,
                              args.grouser_count)
    except ValueError as e:
        parser.error(str(e))
    try:
        static_sinkage(SOIL_PRESETS[args.soil], wheel, args.load_n)
    except ValueError as e:  # e.g. a soil that cannot carry the load at all
        parser.error(f"--soil {args.soil} --load-n {args.load_n:g}: {e}")
    rows = compute_curves(args.soil, args.load_n, wheel)
    csv_path = args.out / f"{args.soil}_curves.csv"
    write_csv(rows, csv_path)
    paths = [csv_path, *plot_curves(rows, args.soil, args.load_n, args.out),
             plot_sinkage_vs_slip(args.soil, args.load_n, wheel, args.out)]
    for p in paths:
        print(p)
    return paths


if __name__ == "__main__":
    main()
