"""How the traction margin sorts slope-traverse conditions by difficulty (docs/experiments/margin_study.md).

    python -m train.studies.margin_study --episodes 300 --out DIR [--sensing realistic]

Runs the closed-loop controller and the best fixed angle on conditions drawn over a wide range
(slopes 5-30 deg, the default soil factor ranges on Table 1, goal offsets and start poses as in
training), records each episode's ``info["traction_margin"]`` and outcome, and prints the
success rate of each policy per margin band. Writes ``DIR/margin_study.csv`` (``policy,seed,
traction_margin,slope_deg,success,termination_reason``) and ``DIR/margin_study.png``. The
thresholds of the benchmark's conditions (:mod:`rover_env.conditions`) come from this table.
A progress bar counts the episodes (``--no-progress-bar``, or stdout not a terminal: none).
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import FEASIBLE_MARGIN, HARD_MARGIN_BAND, MARGIN_STUDY_BANDS
from rover_env.progress import add_progress_bar_flag, progress_bar, progress_enabled

POLICIES = ("closed_loop", "best_fixed_12rpm")
ENV_KWARGS = {"randomize": True, "slope_deg_range": (5.0, 30.0)}
#: Episodes per worker job (the rows do not depend on it).
CHUNK_EPISODES = 10


def _run(job: tuple[str, list[int], str]) -> list[dict]:
    import gymnasium as gym

    import rover_env  # noqa: F401
    from agents.registry import make_agent
    from agents.rollout import run_episode
    from rover_env import ENV_ID

    spec, seeds, sensing = job
    env = gym.make(ENV_ID, sensing=sensing, **ENV_KWARGS)
    rows = []
    try:
        for seed in seeds:
            agent = make_agent(spec, env)
            out = run_episode(agent, env, seed=seed)
            episode = env.unwrapped.task.episode
            rows.append({"policy": spec, "seed": seed,
                         "traction_margin": episode.traction_margin,
                         "slope_deg": episode.slope_deg, "success": int(out["success"]),
                         "termination_reason": out["termination_reason"]})
    finally:
        env.close()
    return rows


def band_table(rows: list[dict]) -> list[tuple[str, str, int, float]]:
    """(policy, band, episodes, success rate) per policy and margin band."""
    out = []
    for policy in dict.fromkeys(r["policy"] for r in rows):
        for lo, hi in MARGIN_STUDY_BANDS:
            sel = [r["success"] for r in rows
                   if r["policy"] == policy and lo <= r["traction_margin"] < hi]
            if sel:
                out.append((policy, f"{lo:g}-{hi:g}", len(sel), float(np.mean(sel))))
    return out


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.margin_study"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int_at_least(1), default=300)
    parser.add_argument("--sensing", default="realistic")
    parser.add_argument("--workers", type=int_at_least(1), default=2)
    parser.add_argument("--out", type=Path, required=True)
    add_progress_bar_flag(parser)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = list(range(args.episodes))
    # small jobs, so that the bar moves; a row does not depend on its job (sorted below)
    chunks = [seeds[i:i + CHUNK_EPISODES] for i in range(0, len(seeds), CHUNK_EPISODES)]
    jobs = [(p, c, args.sensing) for p in POLICIES for c in chunks]
    rows = []
    with progress_bar(total=len(POLICIES) * len(seeds), desc="margin study", unit="episode",
                      enabled=progress_enabled(args.progress_bar)) as bar, \
            mp.get_context("forkserver").Pool(args.workers) as pool:
        for rs in pool.imap_unordered(_run, jobs, chunksize=1):
            rows += rs
            bar.update(len(rs))
    rows.sort(key=lambda r: (r["policy"], r["seed"]))
    with (args.out / "margin_study.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print("policy            margin band  episodes  success")
    for policy, band, n, rate in band_table(rows):
        print(f"{policy:17s} {band:11s}  {n:8d}  {rate:.2f}")
    _plot(rows, args.out / "margin_study.png")
    return rows


def _plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for k, policy in enumerate(dict.fromkeys(r["policy"] for r in rows)):
        m = np.array([r["traction_margin"] for r in rows if r["policy"] == policy])
        s = np.array([r["success"] for r in rows if r["policy"] == policy])
        ax.scatter(m, s + 0.06 * (k - 0.5), s=8, alpha=0.5, label=policy)
    ax.axvspan(*HARD_MARGIN_BAND, color="tab:orange", alpha=0.12, label="hard band")
    ax.axvline(FEASIBLE_MARGIN, color="k", lw=0.8, ls="--", label="feasible threshold")
    ax.set_xlabel("traction margin")
    ax.set_yticks([0, 1])
    ax.set_yticklabels(["failure", "success"])
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
