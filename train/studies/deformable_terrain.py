"""Deformable terrain, measured (issue 20; docs/experiments/deformable_terrain.md has the tables
this prints).

    python -m train.studies.deformable_terrain [--json PATH] [--figures DIR]

Three measurements:

1. ``passes``: one wheel of the rover (a quarter of its weight, 85.8 N, on the Table-1 soil) rolls
   four times along the same line, quasi-statically: each pass's sinkage below the surface it
   meets (the vertical force equal to the load, by bisection), the rut it leaves (the grid's
   rule, :mod:`rover_env.deformable_terrain`), its compaction resistance ``R_c = r b int sigma
   sin theta`` (the motion resistance of the normal stress), its drawbar pull and its drive
   torque at the slip of the rover's steady straight run (0.2); and the ratios of each pass to
   the first. The same kernel rows the simulation uses, without the rigid-body dynamics.
2. ``sensitivity``: the second pass's ratios for Wong's A_u x 0.25 .. x 4 (no A_u is published
   for the lunar simulants; the default is Wong's sandy terrain).
3. ``paper``: the straight run on flat ground (0/0 deg) and the paper's slope cases A (0/0) and
   C (15/15) for 15 s at 12 rpm, with and without deformable terrain (same code as
   ``train.reproduce_paper.run_case``, with a deformation grid on the simulation): per wheel
   the mean sinkage below the surface met, the rut depth and the slip over the last 10 s, and
   the end point and yaw change; rear-wheel figures against the front's.

``--figures DIR`` draws ``deformable_passes.png`` (the pass table) and ``deformable_paper.png``
(the paper runs' paths with and without ruts).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog
from rover_env.deformable_terrain import WONG_SANDY_TERRAIN, DeformationGrid, ReloadParameters
from rover_env.rover import ROVER_MASS_KG, WHEEL_NAMES, WHEEL_RADIUS_M, WHEEL_WIDTH_M
from rover_env.sim import DEFAULT_PHYSICS_DT_S, RoverSim
from rover_env.terrain import FlatTerrain, SlopeTerrain
from rover_env.terramechanics import WheelGeometry
from rover_env.terramechanics.forces import QUADRATURE_TABLE, kernel_parameters, kernel_rows
from rover_env.units import EARTH_GRAVITY_M_S2, PAPER_WHEEL_RPM, rpm_to_rad_s
from train.reproduce_paper import TABLE1, PaperCase, summarize

#: The rover's wheel load: a quarter of its weight [N].
WHEEL_LOAD_N = ROVER_MASS_KG * EARTH_GRAVITY_M_S2 / 4.0
#: Slip of the passes: about the rover's steady slip driving straight at 12 rpm.
PASS_SLIP = 0.2
N_PASSES = 4
A_U_FACTORS = (0.25, 0.5, 1.0, 2.0, 4.0)
#: The paper runs: the straight run on flat ground and the slope cases A and C.
RUNS = (PaperCase("flat-straight", 0.0, 0.0, 0.0), PaperCase("slope-A", 10.0, 0.0, 0.0),
        PaperCase("slope-C", 10.0, 15.0, 15.0))
DURATION_S = 15.0
#: The runs' averages are over t > this [s] (the rear wheels are in the ruts after ~5 s).
STEADY_FROM_S = 5.0


def _rows(params: np.ndarray, rut: tuple[float, float, float, float] | None) -> np.ndarray:
    if rut is None:
        return params.reshape(1, -1).copy()
    return np.concatenate([params, rut]).reshape(1, -1)


def _forces(z_m: float, slip: float, rows: np.ndarray) -> np.ndarray:
    return np.array(kernel_rows(np.array([z_m]), np.array([slip]), np.array([0.0]), rows,
                                QUADRATURE_TABLE))[:, 0]


def _equilibrium_sinkage_m(load_n: float, slip: float, rows: np.ndarray) -> float:
    """Sinkage below the surface met at which F_z = load (bisection; F_z grows with it)."""
    lo, hi = 0.0, float(rows[0, 0])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _forces(mid, slip, rows)[2] < load_n:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def passes(reload: ReloadParameters = WONG_SANDY_TERRAIN, n_passes: int = N_PASSES,
           slip: float = PASS_SLIP, load_n: float = WHEEL_LOAD_N) -> list[dict[str, float]]:
    """Each pass of one wheel along one line (module docstring, 1)."""
    wheel = WheelGeometry(WHEEL_RADIUS_M, WHEEL_WIDTH_M)
    params = kernel_parameters(TABLE1, wheel, EARTH_GRAVITY_M_S2)
    no_shear = params.copy()
    no_shear[2] = no_shear[3] = 0.0  # c = tan(phi) = 0: the normal stress's part of F_x alone
    k_mod, n, n1 = params[4], params[5], params[15]
    z_u = p_u = floor = 0.0
    out = []
    for k in range(n_passes):
        # the wheel in its own earlier track: rut walls at the undisturbed level on both sides
        rut = None if z_u == 0.0 else (floor, p_u / max(z_u - floor, 1e-9), floor, floor)
        rows = _rows(params, rut)
        z = _equilibrium_sinkage_m(load_n, slip, rows)
        f_x, _, f_z, torque = _forces(z, slip, rows)[:4]
        r_c = -_forces(z, slip, _rows(no_shear, rut))[0]
        total = floor + z
        out.append({"pass": k + 1, "rut_depth_before_mm": float(floor * 1e3),
                    "sinkage_below_surface_mm": z * 1e3, "total_sinkage_mm": float(total * 1e3),
                    "compaction_resistance_n": float(r_c), "drawbar_pull_n": float(f_x),
                    "drive_torque_nm": float(torque), "vertical_force_n": float(f_z)})
        if total > z_u:  # the grid's write rule
            z_u = total
            p_u = max(p_u, k_mod * z_u ** (n + n1 * abs(slip)))
            floor = max(floor, z_u - p_u / reload.slope_pa_m(z_u), 0.0)
    first = out[0]
    for row in out:
        for key in ("sinkage_below_surface_mm", "compaction_resistance_n", "drive_torque_nm"):
            row[f"{key}_ratio"] = row[key] / first[key]
    return out


def sensitivity(factors=A_U_FACTORS) -> list[dict[str, float]]:
    """The second pass against the first for A_u x each factor (module docstring, 2)."""
    rows = []
    for f in factors:
        reload = dataclasses.replace(WONG_SANDY_TERRAIN,
                                     a_u_pa_m2=WONG_SANDY_TERRAIN.a_u_pa_m2 * f)
        second = passes(reload, n_passes=2)[1]
        rows.append({"a_u_factor": f, "a_u_kn_m4": reload.a_u_pa_m2 / 1e3,
                     "rut_depth_mm": float(second["rut_depth_before_mm"]),
                     "sinkage_ratio": second["sinkage_below_surface_mm_ratio"],
                     "compaction_resistance_ratio": second["compaction_resistance_n_ratio"],
                     "drive_torque_ratio": second["drive_torque_nm_ratio"],
                     "drawbar_pull_n": second["drawbar_pull_n"]})
    return rows


def run(case: PaperCase, deformable: bool, physics_dt_s: float = DEFAULT_PHYSICS_DT_S,
        duration_s: float = DURATION_S) -> dict:
    """One paper run (module docstring, 3): its summary and per-wheel steady means."""
    terrain = SlopeTerrain(math.radians(case.slope_deg)) if case.slope_deg else FlatTerrain()
    sim = RoverSim(terrain, TABLE1)
    if deformable:
        sim.deformation = DeformationGrid(-1.0, 3.0, -2.0, 2.0)
    sample = round(0.05 / sim.config.physics_dt_s)
    try:
        steer = np.radians([case.front_deg, case.front_deg, case.rear_deg, case.rear_deg])
        sim.reset(steering_rad=steer)
        sim.set_commands(steer, np.full(4, rpm_to_rad_s(PAPER_WHEEL_RPM)))
        t, x, y, yaw, sink, rut, slip, path = [], [], [], [], [], [], [], []
        for k in range(round(duration_s / 0.05) + 1):
            if k:
                sim.step(sample)
            frame = sim.slope_frame()
            tel = sim.telemetry
            t.append(sim.time_s)
            x.append(frame["x_m"])
            y.append(frame["y_m"])
            yaw.append(frame["yaw_rad"])
            sink.append(tel.sinkage_m)
            rut.append(sim.rut_depth_m)
            slip.append(tel.slip_ratio)
            path.append(sim.wheel_contact_inputs()[0][:, 0:2])
        ruts = None if sim.deformation is None else sim.deformation.rut_map()
    finally:
        sim.close()
    t = np.array(t)
    late = t > STEADY_FROM_S
    data = {"t_s": t, "x_m": np.array(x), "y_m": np.array(y), "yaw_rad": np.array(yaw)}
    sink, rut, slip = np.array(sink), np.array(rut), np.array(slip)
    out = {"case": case.name, "deformable": deformable, **summarize(data)}
    for w, name in enumerate(WHEEL_NAMES):
        out[f"sinkage_mm_{name}"] = float(sink[late, w].mean() * 1e3)
        out[f"rut_depth_mm_{name}"] = float(rut[late, w].mean() * 1e3)
        out[f"slip_{name}"] = float(slip[late, w].mean())
    out["rear_to_front_sinkage"] = float(sink[late, 2:].mean() / sink[late, :2].mean())
    out["rear_minus_front_slip"] = float(slip[late, 2:].mean() - slip[late, :2].mean())
    return {"summary": out, "path": data, "wheels_xy": np.array(path), "ruts": ruts}


def paper_runs(cases=RUNS) -> list[dict]:
    """Each run with and without deformable terrain, and the deltas of the deformable one."""
    rows = []
    for case in cases:
        off, on = run(case, False), run(case, True)
        delta = {k: on["summary"][k] - off["summary"][k]
                 for k in ("x_end_m", "y_end_m", "yaw_change_deg")}
        rows.append({"case": case.name, "single_pass": off["summary"],
                     "deformable": on["summary"], "delta": delta,
                     "_paths": (off["path"], on["path"])})
    return rows


def _figures(pass_rows, runs, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    k = [r["pass"] for r in pass_rows]
    axes[0].bar(np.array(k) - 0.2, [r["sinkage_below_surface_mm"] for r in pass_rows], 0.4,
                label="sinkage below the surface met")
    axes[0].bar(np.array(k) + 0.2, [r["total_sinkage_mm"] for r in pass_rows], 0.4,
                label="below the undisturbed soil")
    axes[0].set(xlabel="pass", ylabel="sinkage [mm]", xticks=k)
    axes[0].legend(fontsize=8)
    axes[1].plot(k, [r["compaction_resistance_n"] for r in pass_rows], "o-",
                 label="compaction resistance R_c [N]")
    axes[1].plot(k, [r["drive_torque_nm"] * 10 for r in pass_rows], "s-",
                 label="drive torque x 10 [N m]")
    axes[1].set(xlabel="pass", xticks=k, ylim=(0, None))
    axes[1].legend(fontsize=8)
    fig.suptitle(f"One wheel, {WHEEL_LOAD_N:.1f} N, slip {PASS_SLIP}, Table-1 soil, "
                 "passes along one line")
    fig.tight_layout()
    paths.append(out / "deformable_passes.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(2, len(runs), figsize=(4 * len(runs), 5.6))
    for k, row in enumerate(runs):
        off, on = row["_paths"]
        ax = axes[0, k]
        ax.plot(off["x_m"], off["y_m"], label="single pass")
        ax.plot(on["x_m"], on["y_m"], "--", label="deformable terrain")
        ax.set(title=row["case"], xlabel="x (contour) [m]", ylabel="y (uphill) [m]")
        ax.legend(fontsize=8)
        ax = axes[1, k]
        ax.plot(off["t_s"], np.degrees(off["yaw_rad"]), label="single pass")
        ax.plot(on["t_s"], np.degrees(on["yaw_rad"]), "--", label="deformable terrain")
        ax.set(xlabel="t [s]", ylabel="yaw [deg]")
        ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "deformable_paper.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.deformable_terrain"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, help="also write the result here")
    parser.add_argument("--figures", type=Path, help="draw the two figures into this folder")
    args = parser.parse_args(argv)
    pass_rows = passes()
    runs = paper_runs()
    result = {"physics_dt_s": DEFAULT_PHYSICS_DT_S, "passes": pass_rows,
              "sensitivity": sensitivity(),
              "paper": [{k: v for k, v in r.items() if not k.startswith("_")} for r in runs]}
    text = json.dumps(result, indent=1)
    print(text)
    if args.json:
        args.json.write_text(text)
    if args.figures:
        for path in _figures(pass_rows, runs, args.figures):
            print(f"wrote {path}")
    return result


if __name__ == "__main__":
    main()
