"""Evaluate policies and baselines on the same seeded conditions; write a CSV, a report, plots.

    python -m train.evaluate --episodes 100 --out DIR                # shipped policy + baselines
    python -m train.evaluate --policy runs/ppo_s1/best_model.zip closed_loop --episodes 20 --out DIR

A policy is a trained model (a ``.zip`` path; its VecNormalize pickle is found beside it) or a
baseline name: ``shipped`` (the policy in ``assets/policies/``), ``closed_loop``,
``best_fixed_12rpm``, ``best_fixed_max``, ``paper_A_12rpm`` ... ``paper_C_max`` (the paper's
cases at 12 rpm and at the env's maximum wheel speed, 2.5 rad/s = 23.9 rpm). The best fixed
angles come from ``assets/policies/best_fixed_ishigami_lunar_simulant_10deg.json`` (written by
``python -m agents.best_fixed --out assets/policies``), the best at each wheel speed.

Conditions (every policy sees the same seeds 0..N-1 of each):

* ``nominal``: 10 deg slope, Table-1 soil; goal offset (+-0.3 m) and start pose (+-0.05 m,
  +-5 deg) drawn per seed;
* ``randomized``: the training distribution (slopes 5-20 deg, soil parameters scaled as in
  ``DEFAULT_SOIL_RANGES``, goal offset, start pose);
* ``held-out``: outside the training distribution, alternating by seed: even seeds a soil not
  trained on, the ``lunar_nominal`` preset (cohesion 170 Pa, a fifth of Table 1's and below the
  trained range; friction angle 35 deg), unscaled, on slopes 5-20 deg; odd seeds steeper slopes
  than trained, 20-25 deg, on the training soils; goal and start as above.

Writes ``DIR/episodes.csv`` (``policy,condition,seed,success,time_s,cross_track_error_m,
energy_j,mean_slip_ratio,max_sinkage_m``; the error is the mean |y - y_goal| over the
episode), ``DIR/report.md`` (per policy and condition: success rate and means with bootstrap
95% intervals, end reasons), ``DIR/trajectories_nominal.png`` and ``DIR/success_and_error.png``.
"""

from __future__ import annotations

import argparse
import csv
import json
import logging
import math
import multiprocessing as mp
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from agents.best_fixed import ENV_MAX_WHEEL_RPM

from .cli import int_at_least

log = logging.getLogger(__name__)

REPO = Path(__file__).resolve().parent.parent
POLICY_DIR = REPO / "assets" / "policies"
SHIPPED_MODEL = POLICY_DIR / "ppo_rover_slope_traverse.zip"
BEST_FIXED_JSON = POLICY_DIR / "best_fixed_ishigami_lunar_simulant_10deg.json"
ENV_ID = "rover_env:RoverSlopeTraverse-v0"

#: Env kwargs of each condition; a list alternates between its entries by seed (even seeds
#: the first, odd seeds the second).
CONDITIONS: dict[str, list[dict]] = {
    "nominal": [{"slope_deg": 10.0, "soil": "ishigami_lunar_simulant", "randomize": True,
                 "slope_deg_range": None, "soil_ranges": {}}],
    "randomized": [{"randomize": True}],
    "held-out": [
        {"soil": "lunar_nominal", "randomize": True, "slope_deg_range": (5.0, 20.0),
         "soil_ranges": {}},
        {"randomize": True, "slope_deg_range": (20.0, 25.0)},
    ],
}
COLUMNS = ("policy", "condition", "seed", "success", "time_s", "cross_track_error_m", "energy_j",
           "mean_slip_ratio", "max_sinkage_m")
BASELINES = ("closed_loop", "best_fixed_12rpm", "best_fixed_max",
             *(f"paper_{c}_{s}" for s in ("12rpm", "max") for c in "ABC"))
#: Episodes per policy whose nominal-condition trajectories are drawn.
TRAJECTORIES_PER_POLICY = 10


def make_agent(spec: str):
    """An agent with predict() from a policy spec (baseline name or model path)."""
    from agents import FixedSteeringAgent, SlipCompensatingController, paper_cases
    from agents.sb3_policy import load_policy

    if spec == "shipped":
        return load_policy(SHIPPED_MODEL, name="shipped")
    if spec == "closed_loop":
        return SlipCompensatingController()
    if spec.startswith("best_fixed_"):
        speed = spec.removeprefix("best_fixed_")
        table = json.loads(BEST_FIXED_JSON.read_text())["best_by_wheel_rpm"]
        key = "12" if speed == "12rpm" else next(k for k in table if k != "12")
        best = table[key]
        return FixedSteeringAgent(best["front_deg"], best["rear_deg"], best["wheel_rpm"], name=spec)
    if spec.startswith("paper_"):
        _, case, speed = spec.split("_")
        rpm = 12.0 if speed == "12rpm" else ENV_MAX_WHEEL_RPM
        return paper_cases(rpm)[case]
    path = Path(spec)
    if path.suffix == ".zip":
        return load_policy(path, name=policy_label(spec))
    raise ValueError(f"policy={spec!r} is neither a model .zip nor one of "
                     f"{['shipped', *BASELINES]}")


def policy_label(spec: str) -> str:
    path = Path(spec)
    return f"{path.parent.name}/{path.stem}" if path.suffix == ".zip" else spec


def _evaluate_one(job: tuple[str, str, list[int]]) -> list[dict]:
    """Worker: one policy on one condition for the given seeds."""
    import gymnasium as gym
    import torch

    import rover_env  # noqa: F401
    from agents.rollout import run_episode

    torch.set_num_threads(1)
    spec, condition, seeds = job
    agent = make_agent(spec)
    envs = [gym.make(ENV_ID, **kwargs) for kwargs in CONDITIONS[condition]]
    rows = []
    try:
        for k, seed in enumerate(seeds):
            record = condition == "nominal" and k < TRAJECTORIES_PER_POLICY
            env = envs[seed % len(envs)]
            out = run_episode(agent, env, seed=seed, record_trajectory=record)
            row = {"policy": policy_label(spec), "condition": condition, "seed": seed,
                   "success": int(out["success"]), "time_s": out["time_s"],
                   "cross_track_error_m": out["mean_cross_track_error_m"],
                   "energy_j": out["energy_j"], "mean_slip_ratio": out["mean_slip_ratio"],
                   "max_sinkage_m": out["max_sinkage_m"],
                   "termination_reason": out["termination_reason"]}
            if record:
                row["trajectory"] = (out["x_m"].tolist(), out["y_m"].tolist())
                row["goal_m"] = (env.unwrapped.goal_x_m, env.unwrapped.goal_y_m)
            rows.append(row)
    finally:
        for env in envs:
            env.close()
    return rows


def bootstrap_ci(values, n_resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """Mean and percentile-bootstrap 95% interval of ``values``."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(n_resamples, x.size))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(x.mean()), float(lo), float(hi)


def write_csv(rows: list[dict], path: Path) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        for r in rows:
            writer.writerow([r[c] if not isinstance(r[c], float) else f"{r[c]:.6g}"
                             for c in COLUMNS])


def summarize(rows: list[dict]) -> dict[tuple[str, str], dict]:
    """Per (policy, condition): success rate and means with 95% intervals, end reasons."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        groups[(r["policy"], r["condition"])].append(r)
    out = {}
    for key, rs in groups.items():
        out[key] = {
            "episodes": len(rs),
            "success": bootstrap_ci([r["success"] for r in rs]),
            "cross_track_error_m": bootstrap_ci([r["cross_track_error_m"] for r in rs]),
            "time_s": bootstrap_ci([r["time_s"] for r in rs]),
            "energy_j": bootstrap_ci([r["energy_j"] for r in rs]),
            "mean_slip_ratio": bootstrap_ci([r["mean_slip_ratio"] for r in rs]),
            "max_sinkage_m": bootstrap_ci([r["max_sinkage_m"] for r in rs]),
            "reasons": Counter(r["termination_reason"] for r in rs),
        }
    return out


def _fmt(ci, scale: float = 1.0, digits: int = 2) -> str:
    m, lo, hi = (v * scale for v in ci)
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def write_report(summary, policies: list[str], conditions: list[str], seeds: list[int],
                 path: Path, wall_s: float, command: str) -> None:
    episodes = len(seeds)
    lines = [
        "# Evaluation report", "",
        f"{episodes} episodes per policy and condition, the same seeds ({seeds[0]}..{seeds[-1]}) "
        "for "
        "every policy; means with percentile-bootstrap 95% intervals (2000 resamples). "
        "Cross-track error: mean |y - y_goal| over an episode. Conditions: see "
        f"`train/evaluate.py`. Command: `{command}`; wall time {wall_s:.0f} s.", "",
    ]
    for condition in conditions:
        lines += [f"## {condition}", "",
                  "| policy | success rate | cross-track error [m] | time [s] | energy [J] | "
                  "mean slip | max sinkage [mm] | end reasons |",
                  "|---|---|---|---|---|---|---|---|"]
        ranked = sorted((p for p in policies if (p, condition) in summary),
                        key=lambda p: (-summary[(p, condition)]["success"][0],
                                       summary[(p, condition)]["cross_track_error_m"][0]))
        for p in ranked:
            s = summary[(p, condition)]
            reasons = ", ".join(f"{k} {v}" for k, v in s["reasons"].most_common())
            lines.append(
                f"| {p} | {_fmt(s['success'])} | {_fmt(s['cross_track_error_m'], digits=3)} | "
                f"{_fmt(s['time_s'], digits=1)} | {_fmt(s['energy_j'], digits=0)} | "
                f"{_fmt(s['mean_slip_ratio'])} | {_fmt(s['max_sinkage_m'], 1000, 1)} | {reasons} |")
        lines.append("")
    lines += ["![trajectories](trajectories_nominal.png)", "",
              "![success and error](success_and_error.png)", ""]
    path.write_text("\n".join(lines))


def plot(rows, summary, policies: list[str], conditions: list[str], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = 4
    n_rows = math.ceil(len(policies) / cols)
    fig, axes = plt.subplots(n_rows, cols, figsize=(4 * cols, 2.6 * n_rows), sharex=True,
                             sharey=True, squeeze=False)
    for ax, p in zip(axes.ravel(), policies):
        for r in rows:
            if r["policy"] == p and "trajectory" in r:
                x, y = r["trajectory"]
                color = "tab:green" if r["success"] else "tab:red"
                ax.plot(x, y, color=color, lw=1)
                ax.plot(*r["goal_m"], marker="x", color=color, ms=5)
                ax.axvline(r["goal_m"][0], color="k", lw=0.5, ls="--")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(p, fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[len(policies):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("x along contour [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y uphill [m]")
    fig.suptitle(f"Nominal condition (10 deg, Table-1 soil): first {TRAJECTORIES_PER_POLICY} "
                 "seeds; green = success, red = failure; x: each episode's goal", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "trajectories_nominal.png", dpi=100)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 0.45 * len(policies) + 2.0))
    width = 0.8 / len(conditions)
    ypos = np.arange(len(policies))
    for k, condition in enumerate(conditions):
        for ax, key in ((ax1, "success"), (ax2, "cross_track_error_m")):
            m = np.array([summary[(p, condition)][key][0] for p in policies])
            lo = np.array([summary[(p, condition)][key][1] for p in policies])
            hi = np.array([summary[(p, condition)][key][2] for p in policies])
            ax.barh(ypos + (k - (len(conditions) - 1) / 2) * width, m, height=width, xerr=[m - lo, hi - m],
                    label=condition, capsize=2)
    for ax, label in ((ax1, "success rate (95% CI)"), (ax2, "mean cross-track error [m] (95% CI)")):
        ax.set_yticks(ypos)
        ax.set_yticklabels(policies, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel(label)
        ax.grid(True, axis="x", alpha=0.3)
    ax1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "success_and_error.png", dpi=100)
    plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    """The command line; every value is checked here, before any episode runs."""
    parser = argparse.ArgumentParser(prog="python -m train.evaluate",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", nargs="+", default=None,
                        help="model .zip paths and/or baseline names (default: shipped + all "
                             "baselines)")
    parser.add_argument("--episodes", type=int_at_least(1), default=100,
                        help="episodes per condition")
    parser.add_argument("--conditions", nargs="+", default=list(CONDITIONS),
                        choices=list(CONDITIONS))
    parser.add_argument("--workers", type=int_at_least(1), default=2, help="parallel processes")
    parser.add_argument("--first-seed", type=int_at_least(0), default=0,
                        help="seeds are first_seed .. first_seed + episodes - 1 (use another range "
                             "than the report's to select among trained models)")
    parser.add_argument("--out", type=Path, required=True)
    return parser


def main(argv=None) -> dict:
    parser = build_parser()
    args = parser.parse_args(argv)
    specs = args.policy if args.policy is not None else ["shipped", *BASELINES]
    for flag, values in (("--policy", [policy_label(s) for s in specs]),
                         ("--conditions", args.conditions)):
        repeated = sorted({v for v in values if values.count(v) > 1})
        if repeated:
            parser.error(f"argument {flag}: {', '.join(repeated)} given more than once")
    for spec in specs:  # fail early on a bad name or path
        if spec not in ("shipped", *BASELINES) and not (Path(spec).suffix == ".zip"
                                                         and Path(spec).is_file()):
            raise ValueError(f"policy={spec!r} is neither an existing model .zip nor one of "
                             f"{['shipped', *BASELINES]}")
        if spec == "shipped" and not SHIPPED_MODEL.is_file():
            raise FileNotFoundError(f"policy='shipped': {SHIPPED_MODEL} is missing")
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    jobs = [(spec, c, seeds) for spec in specs for c in args.conditions]
    t0 = time.perf_counter()
    if args.workers > 1:
        with mp.get_context("forkserver").Pool(args.workers) as pool:
            results = pool.map(_evaluate_one, jobs, chunksize=1)
    else:
        results = [_evaluate_one(j) for j in jobs]
    rows = [r for rs in results for r in rs]
    wall_s = time.perf_counter() - t0
    policies = [policy_label(s) for s in specs]
    summary = summarize(rows)
    write_csv(rows, args.out / "episodes.csv")
    command = "python -m train.evaluate " + " ".join(
        str(a) for a in (argv if argv is not None else sys.argv[1:]))
    write_report(summary, policies, args.conditions, seeds, args.out / "report.md", wall_s,
                 command)
    plot(rows, summary, policies, args.conditions, args.out)
    print(f"evaluated {len(policies)} policies x {len(args.conditions)} conditions x "
          f"{args.episodes} episodes in {wall_s:.0f} s; report: {args.out / 'report.md'}")
    return summary


if __name__ == "__main__":
    main()
