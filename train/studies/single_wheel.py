"""The wheel-soil model against the measured single-wheel trials: scores, ablation, figures.

    python -m train.studies.single_wheel [--out results/single_wheel] [--figures assets/figures]
                                         [--workers 2]

Every score is the data set's authors' (``generate_paper_plots.m``, ``model_errors``) with
absolute errors: the mean over trials of |predicted - measured| / load for the drawbar pull and
the side force, / r for the sinkage (:func:`rover_env.terramechanics.single_wheel.score`).

What it measures (``docs/experiments/single_wheel_data.md`` reads its output):

* ``as_is``: the paper's model with the authors' soil values, untouched, on both wheels; also
  with the slip ratio a new user computes at 90 deg from v_x = V cos 90 deg = 0 (s = 1).
* ``loao``: leave one slip angle out, for each contact model of the ablation. For each slip
  angle of 0-75 deg the model is calibrated on the other five (90 deg never enters a fit) and
  scores the one it did not see: every trial of 0-75 deg is predicted by a calibration that did
  not see its slip angle.
* ``repeats``: calibrated on the first two repeats of every set point of 0-75 deg, scored on
  the third.
* ``grouser``: the grouser wheel predicted by the smooth wheel's calibration (all of 0-75 deg),
  changing only the wheel's geometry.
* ``ninety``: the 90 deg trials predicted by that calibration.
* ``wide_bounds``: the ``all`` calibration with the friction angle free in 25-45 deg and n in
  0.5-2: where the bounds hold the fit and what they cost.
* ``per_angle_in_sample``: the calibrated model fitted to each slip angle alone and scored on
  it, in sample, which is how the data set's authors tune their stress angles (per slip angle
  and slip ratio, in sample).

The calibrated presets (``SOIL_PRESETS["cmu_sand_calibrated"]``,
``CONTACT_MODELS["calibrated_cmu"]``) are the ``all`` model fitted to every smooth trial of 0-75
deg; ``--preset`` prints that calibration (4 digits, as the presets are written) and exits.
"""

from __future__ import annotations

import argparse
import json
import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog
from rover_env.terramechanics import ContactModel, SoilParameters, contact_forces, static_sinkage
from rover_env.terramechanics.single_wheel import (
    CMU_SAND,
    DATASETS,
    Prediction,
    calibrate,
    errors,
    load_tests,
    predict,
    score,
)

ANGLES_DEG = (0, 15, 30, 45, 60, 75)
#: Every option on, at the starting values of its fitted coefficient.
ALL_OPTIONS = ContactModel(
    lateral_displacement="slip_velocity", shear_direction="resultant", skid_bulldozing=1.0,
    skid_sinkage=0.3, slip_angle_sinkage=0.3, side_face="full", side_face_scaling="sin_beta",
)
#: The value that switches each option off.
OFF = {f.name: f.default for f in fields(ContactModel)}


def ablation_models() -> dict[str, ContactModel]:
    """The paper's model, every option, and every option but one."""
    models = {"paper": ContactModel(), "all": ALL_OPTIONS}
    for name in OFF:
        models[f"all - {name}"] = ALL_OPTIONS.with_changes(**{name: OFF[name]})
    return models


def _table(tests, prediction) -> dict:
    e = errors(tests, prediction)
    deg = tests.slip_angle_deg
    out = {"all": score(tests, prediction).as_percent()}
    for d in sorted(set(deg.tolist())):
        m = deg == d
        out[str(d)] = {f"{k}_pct": 100 * float(np.mean(np.abs(e[k][m]))) for k in e}
    return out


def _fit_predict(args) -> dict:
    """Calibrate ``model`` on the trials ``train`` of ``name`` and predict ``test``."""
    name, model, train, test = args
    tests = load_tests(name)
    cal = calibrate(tests[train], model)
    p = predict(tests[test], cal.soil, cal.model)
    return {"test": np.asarray(test).tolist(), "soil": asdict(cal.soil),
            "model": asdict(cal.model), "dp": p.drawbar_pull_n.tolist(),
            "fy": p.side_force_n.tolist(), "z": p.sinkage_m.tolist()}


def _collect(tests, results) -> dict:
    """The predictions of several folds put together over the trials they predicted."""
    dp, fy, z = (np.full(len(tests), np.nan) for _ in range(3))
    for r in results:
        idx = np.asarray(r["test"])
        dp[idx], fy[idx], z[idx] = r["dp"], r["fy"], r["z"]
    covered = np.isfinite(dp)
    sub = tests[covered]
    pred = Prediction(drawbar_pull_n=dp[covered], side_force_n=fy[covered], sinkage_m=z[covered],
                      vertical_force_n=sub.load_n, carried=np.ones(len(sub), bool))
    return {"scores": _table(sub, pred), "friction_angle_deg": [
        round(math.degrees(r["soil"]["friction_angle_rad"]), 2) for r in results]}


def run(workers: int) -> dict:
    smooth = load_tests("cmu_k10_smooth")
    deg = smooth.slip_angle_deg
    index = np.arange(len(smooth))
    out: dict = {"as_is": {}}
    for name in DATASETS:
        tests = load_tests(name)
        out["as_is"][name] = _table(tests, predict(tests, CMU_SAND))
    # a new user's slip ratio at 90 deg: eq. 1 on v_x = V cos(90 deg) = 0, i.e. s = 1
    v_x = smooth.travel_speed_m_s * np.cos(smooth.slip_angle_rad)
    naive_s = np.clip((smooth.rim_speed_m_s - v_x) / np.maximum(
        np.maximum(smooth.rim_speed_m_s, v_x), 1e-12), -1, 1)
    z = static_sinkage(CMU_SAND, smooth.wheel, smooth.load_n, naive_s, smooth.slip_angle_rad)
    f = contact_forces(CMU_SAND, smooth.wheel, z, naive_s, smooth.slip_angle_rad)
    m90 = deg == 90
    out["as_is_naive_90deg_side_force_pct"] = 100 * float(np.mean(np.abs(
        (f.side_force_n[m90] - smooth.side_force_n[m90]) / smooth.load_n[m90])))

    models = ablation_models()
    jobs = []
    for label, model in models.items():
        for d in ANGLES_DEG:
            train = index[(deg != d) & (deg <= 75)]
            jobs.append(("loao", label, ("cmu_k10_smooth", model, train, index[deg == d])))
    repeat = smooth.repeat
    for label in ("paper", "all"):
        jobs.append(("repeats", label, ("cmu_k10_smooth", models[label],
                                        index[(repeat < 2) & (deg <= 75)],
                                        index[(repeat == 2) & (deg <= 75)])))
        for d in ANGLES_DEG + (90,):
            jobs.append(("per_angle", label, ("cmu_k10_smooth", models[label], index[deg == d],
                                              index[deg == d])))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(_fit_predict, [j[2] for j in jobs]))
    for kind in ("loao", "repeats", "per_angle"):
        out[kind] = {}
        for label in models:
            rs = [r for j, r in zip(jobs, results) if j[0] == kind and j[1] == label]
            if rs:
                out[kind][label] = _collect(smooth, rs)

    # the preset: every smooth trial of 0-75 deg; the grouser wheel and 90 deg from it
    for label in ("paper", "all"):
        cal = calibrate(smooth[deg <= 75], models[label])
        out.setdefault("calibration", {})[label] = {
            "soil": asdict(cal.soil), "model": asdict(cal.model),
            "friction_angle_deg": math.degrees(cal.soil.friction_angle_rad),
            "train": cal.train_score.as_percent()}
        grouser = load_tests("cmu_k10_grouser")
        g = grouser[grouser.slip_angle_deg <= 75]
        out.setdefault("grouser", {})[label] = _table(g, predict(g, cal.soil, cal.model))
        n = smooth[deg == 90]
        out.setdefault("ninety", {})[label] = _table(n, predict(n, cal.soil, cal.model))
        # trials whose load the calibrated wheel cannot carry above its axle (scored at z = r)
        out.setdefault("not_carried", {})[label] = {
            name: {str(d): int(np.sum(~p.carried[t.slip_angle_deg == d]))
                   for d in sorted(set(t.slip_angle_deg.tolist()))}
            for name, t in (("cmu_k10_smooth", smooth), ("cmu_k10_grouser", grouser))
            for p in [predict(t, cal.soil, cal.model)]}
    # where the bounds hold the fit: the friction angle's window opened to 25-45 deg, n to 2
    wide = calibrate(smooth[deg <= 75], ALL_OPTIONS, friction_angle_window_deg=20.0,
                     bounds={"n": (0.5, 2.0)})
    out["wide_bounds"] = {"soil": asdict(wide.soil), "model": asdict(wide.model),
                          "friction_angle_deg": math.degrees(wide.soil.friction_angle_rad),
                          "train": wide.train_score.as_percent()}
    return out


def figures(out: dict, folder: Path) -> list[Path]:
    """Measured against predicted (force and sinkage against slip, per slip angle) for the
    paper's model with the authors' soil, the paper's model calibrated and the calibrated model
    with every option; one figure per quantity."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    smooth = load_tests("cmu_k10_smooth")
    deg = smooth.slip_angle_deg
    cals = {k: v for k, v in out["calibration"].items()}
    variants = [("paper model, authors' soil", CMU_SAND, ContactModel(), "tab:red"),
                ("paper model, calibrated", SoilParameters(**cals["paper"]["soil"]),
                 ContactModel(**cals["paper"]["model"]), "tab:orange"),
                ("calibrated model", SoilParameters(**cals["all"]["soil"]),
                 ContactModel(**cals["all"]["model"]), "tab:blue")]
    predictions = [(label, predict(smooth, soil, model), colour)
                   for label, soil, model, colour in variants]
    paths = []
    for key, ylabel, scale in (("drawbar_pull_n", "drawbar pull [N]", 1.0),
                               ("side_force_n", "side force [N]", 1.0),
                               ("sinkage_m", "sinkage [mm]", 1000.0)):
        fig, axes = plt.subplots(1, 7, figsize=(21, 3.6), sharey=True)
        for ax, d in zip(axes, ANGLES_DEG + (90,)):
            m = deg == d
            s = smooth.slip_ratio[m]
            ax.plot(s, scale * getattr(smooth, key)[m], "ko", ms=4, label="measured")
            for label, p, colour in predictions:  # each trial at its own load: markers
                ax.plot(s, scale * getattr(p, key)[m], "x", color=colour, label=label, ms=5)
            ax.set_title(f"slip angle {d} deg" + (" (not fitted)" if d == 90 else ""))
            ax.set_xlabel("slip ratio")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel(ylabel)
        axes[0].legend(fontsize=7, loc="best")
        fig.suptitle(f"CMU K10 smooth wheel: {ylabel.split(' [')[0]}, measured and predicted "
                     "(calibrations on 0-75 deg)")
        fig.tight_layout()
        path = folder / f"single_wheel_{key.rsplit('_', 1)[0]}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths


def preset_text() -> str:
    """The calibration the presets are written from, as Python (4 significant digits)."""
    smooth = load_tests("cmu_k10_smooth")
    cal = calibrate(smooth[smooth.slip_angle_deg <= 75], ALL_OPTIONS)

    def fields_text(obj) -> str:
        return ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v!r}"
                         for k, v in asdict(obj).items())

    return (f"SoilParameters({fields_text(cal.soil)})\nContactModel({fields_text(cal.model)})\n"
            f"# in sample: {cal.train_score.as_percent()}")


def markdown(out: dict) -> str:
    """The tables of the experiment page."""
    def row(label, t):
        a = t["all"]
        per = " | ".join(f"{t[str(d)]['drawbar_pull_pct']:.0f} / {t[str(d)]['side_force_pct']:.0f}"
                         for d in ANGLES_DEG if str(d) in t)
        return (f"| {label} | {a['drawbar_pull_pct']:.1f} | {a['side_force_pct']:.1f} | "
                f"{a['sinkage_pct']:.1f} | {per} |")

    head = ("| model | long. | lat. | sinkage | " + " | ".join(f"{d} deg" for d in ANGLES_DEG)
            + " |\n|---|---|---|---|" + "---|" * len(ANGLES_DEG))
    lines = ["The paper's model with the authors' soil, untouched (every slip angle), % of "
             "load (sinkage % of r); per angle: long. / lat.", "", head]
    for name, t in out["as_is"].items():
        lines.append(row(name, t))
    lines += ["", f"(At 90 deg with the slip ratio of eq. 1 on v_x = 0, s = 1: lateral "
              f"{out['as_is_naive_90deg_side_force_pct']:.0f}%.)", ""]
    lines += ["Leave one slip angle out (0-75 deg), % of load (sinkage % of r); per angle: "
              "long. / lat.", "", head]
    for label, r in out["loao"].items():
        lines.append(row(label, r["scores"]))
    lines += ["", "Held-out repeats (0-75 deg)", "", head]
    for label, r in out["repeats"].items():
        lines.append(row(label, r["scores"]))
    lines += ["", "Grouser wheel from the smooth calibration (0-75 deg)", "", head]
    for label, t in out["grouser"].items():
        lines.append(row(label, t))
    lines += ["", "Per slip angle, in sample (the authors' way of tuning)", "", head]
    for label, r in out["per_angle"].items():
        lines.append(row(label, r["scores"]))
    lines += ["", "90 deg (never fitted), from the calibration on 0-75 deg", "",
              "| model | long. | lat. | sinkage |", "|---|---|---|---|"]
    for label, t in out["ninety"].items():
        a = t["all"]
        lines.append(f"| {label} | {a['drawbar_pull_pct']:.1f} | {a['side_force_pct']:.1f} | "
                     f"{a['sinkage_pct']:.1f} |")
    lines += ["", "Calibrations on every smooth trial of 0-75 deg", "",
              "| model | friction angle [deg] | cohesion [Pa] | n | plate pressure at 1 cm [kPa] "
              "| k_x, k_y [mm] | in sample long. / lat. / sinkage |", "|---|---|---|---|---|---|---|"]
    for label, c in [*out["calibration"].items(), ("all, 25-45 deg and n to 2",
                                                   out["wide_bounds"])]:
        soil, t = c["soil"], c["train"]
        lines.append(
            f"| {label} | {c['friction_angle_deg']:.1f} | {soil['cohesion_pa']:.0f} | "
            f"{soil['n']:.2f} | {soil['k_phi'] * 0.01 ** soil['n'] / 1e3:.1f} | "
            f"{1e3 * soil['k_x_m']:.1f}, {1e3 * soil['k_y_m']:.1f} | "
            f"{t['drawbar_pull_pct']:.1f} / {t['side_force_pct']:.1f} / {t['sinkage_pct']:.1f} |")
    lines += ["", "Trials whose load the calibrated wheel cannot carry (scored at sinkage r), "
              "by slip angle", ""]
    for label, wheels in out["not_carried"].items():
        for name, counts in wheels.items():
            lines.append(f"- {label}, {name}: {counts}")
    lines += ["", "Friction angles of the leave-one-angle-out fits [deg]", ""]
    for label, r in out["loao"].items():
        lines.append(f"- {label}: {r['friction_angle_deg']}")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.single_wheel"),
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/single_wheel"))
    parser.add_argument("--figures", type=Path, default=None,
                        help="folder for the PNG figures (e.g. assets/figures)")
    parser.add_argument("--workers", type=int, default=2, help="processes for the fits")
    parser.add_argument("--preset", action="store_true",
                        help="print the calibration the presets are written from and exit")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    if args.preset:
        print(preset_text())
        return
    out = run(args.workers)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "single_wheel.json").write_text(json.dumps(out, indent=1))
    (args.out / "single_wheel.md").write_text(markdown(out))
    print(markdown(out))
    if args.figures is not None:
        args.figures.mkdir(parents=True, exist_ok=True)
        for path in figures(out, args.figures):
            print(path)


if __name__ == "__main__":
    main()
