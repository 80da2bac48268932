"""Learning curves of training runs: evaluation success rate against env steps.

    python -m train.plot_learning_curves runs/<run> [runs/<run2> ...] --out FILE.png

Reads each run's ``evaluations.npz`` (SB3's EvalCallback log: ``timesteps`` and, per
evaluation, the episodes' ``successes``) and plots the success rate with its Wilson 95%
interval against the steps; prints the rows. The evaluation condition is the run's
``eval_env_kwargs`` (``config.yml``), e.g. the nominal condition for ``ppo.yml``.

``--episodes-csv FILE --condition C`` reads the curves from a ``train.evaluate`` CSV instead:
the checkpoints ``<run>/model_<N>_steps`` (and the final ``<run>/model``, at the
``num_timesteps`` of the run's ``train_summary.json`` under ``--runs-dir``) evaluated on the
same seeds, e.g. a fixed set of ``hard`` episodes; ``--baseline NAME`` draws that policy's rate
on the same episodes as a horizontal line. Each run is one curve (Wilson band), or with
``--mean`` one configuration.

``--mean LABEL`` instead draws the seeds of one configuration as one curve: the mean success
rate over the runs at each evaluation step they all reached, with the band from the lowest to
the highest run (the seed-to-seed spread) and each run as a thin line.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from collections import defaultdict
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog

from .stats import wilson

_CHECKPOINT_LABEL = re.compile(r"^(?P<run>[^/]+)/model(_(?P<steps>\d+)_steps)?$")


def curves_from_csv(path: Path, condition: str, runs_dir: Path
                    ) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], dict[str, np.ndarray]]:
    """(run -> (steps, successes (n_checkpoints, n_seeds))), (other policy -> successes) of a
    ``train.evaluate`` CSV, on ``condition``; every policy must have run the same seeds."""
    by_policy: dict[str, dict[int, int]] = defaultdict(dict)
    with path.open() as fh:
        for row in csv.DictReader(fh):
            if row["condition"] == condition:
                by_policy[row["policy"]][int(row["seed"])] = int(row["success"])
    if not by_policy:
        raise ValueError(f"{path}: no episode of condition={condition!r}")
    seeds = sorted(next(iter(by_policy.values())))
    points: dict[str, list[tuple[int, np.ndarray]]] = defaultdict(list)
    others = {}
    for policy, results in by_policy.items():
        if sorted(results) != seeds:
            raise ValueError(f"{path}: policy {policy!r} ran other seeds than the rest")
        successes = np.array([results[s] for s in seeds], dtype=float)
        match = _CHECKPOINT_LABEL.match(policy)
        if match is None:
            others[policy] = successes
            continue
        steps = match["steps"]
        if steps is None:
            summary = runs_dir / match["run"] / "train_summary.json"
            if not summary.is_file():
                continue  # a final model whose steps are unknown: not a point of the curve
            steps = json.loads(summary.read_text())["num_timesteps"]
        points[match["run"]].append((int(steps), successes))
    curves = {}
    for run, pts in sorted(points.items()):
        pts.sort(key=lambda p: p[0])
        curves[run] = (np.array([p[0] for p in pts]), np.stack([p[1] for p in pts]))
    return curves, others


def curve(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """(timesteps, per-evaluation 0/1 successes (n_evals, n_episodes)) of one run."""
    path = run / "evaluations.npz"
    if not path.is_file():
        raise FileNotFoundError(f"run={run}: no evaluations.npz")
    data = np.load(path)
    if "successes" not in data:
        raise ValueError(f"run={run}: evaluations.npz has no success log")
    return data["timesteps"], np.asarray(data["successes"], dtype=float)


def _plot_mean(ax, curves: dict, label: str) -> list[tuple[str, int, float]]:
    """Mean and min-max band over the runs' curves, evaluation by evaluation (the k-th
    evaluation of every run, at the mean of their steps; runs resumed or with several envs
    evaluate at slightly different steps), up to the shortest run."""
    n = min(len(steps) for steps, _ in curves.values())
    if n == 0:
        raise ValueError(f"runs={list(curves)}: a run has no evaluation")
    by_run, at = [], []
    for name, (steps, successes) in curves.items():
        by_run.append(successes[:n].mean(axis=1))
        at.append(steps[:n])
        ax.plot(steps[:n], by_run[-1], lw=0.8, alpha=0.5, label=name)
    table, steps = np.array(by_run), np.mean(at, axis=0).round().astype(int)
    ax.plot(steps, table.mean(0), marker="o", color="k", label=f"{label}: mean of {len(curves)}")
    ax.fill_between(steps, table.min(0), table.max(0), color="k", alpha=0.15)
    rows = []
    for k, t in enumerate(steps):
        rows.append((label, int(t), float(table[:, k].mean())))
        print(f"{label}  {t:8d} steps  mean success {table[:, k].mean():.2f}  "
              f"seeds {' '.join(f'{v:.2f}' for v in table[:, k])}")
    return rows


def main(argv=None) -> list[tuple[str, int, float]]:
    parser = argparse.ArgumentParser(prog=command_prog("train.plot_learning_curves"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="*", type=Path, help="run folders (evaluations.npz)")
    parser.add_argument("--episodes-csv", type=Path, default=None,
                        help="a train.evaluate episodes.csv of checkpoints instead of runs")
    parser.add_argument("--condition", default="hard", help="with --episodes-csv")
    parser.add_argument("--runs-dir", type=Path, default=Path("runs"),
                        help="with --episodes-csv: where the runs' train_summary.json are")
    parser.add_argument("--baseline", nargs="*", default=[],
                        help="with --episodes-csv: policies drawn as horizontal lines")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--mean", metavar="LABEL", default=None,
                        help="draw the runs as seeds of one configuration called LABEL")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if (args.episodes_csv is None) == (not args.runs):
        parser.error("give run folders or --episodes-csv (one of them)")
    others = {}
    if args.episodes_csv is not None:
        curves, others = curves_from_csv(args.episodes_csv, args.condition, args.runs_dir)
        missing = sorted(set(args.baseline) - set(others))
        if missing:
            parser.error(f"argument --baseline: {missing} not in {args.episodes_csv}")
    else:
        curves = {run.name: curve(run) for run in args.runs}
    rows = []
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    if args.mean is not None:
        rows = _plot_mean(ax, curves, args.mean)
    for name in args.baseline:
        rate, lo, hi = wilson(others[name])
        ax.axhline(rate, color="C3", ls="--", label=f"{name} (same episodes)")
        ax.axhspan(lo, hi, color="C3", alpha=0.08)
        print(f"{name}  success {rate:.2f} [{lo:.2f}, {hi:.2f}] ({others[name].size} episodes)")
    for name, (steps, successes) in ([] if args.mean is not None else curves.items()):
        run = Path(name)
        rates = np.array([wilson(s) for s in successes])
        ax.plot(steps, rates[:, 0], marker="o", label=run.name)
        ax.fill_between(steps, rates[:, 1], rates[:, 2], alpha=0.2)
        for t, (rate, _, _) in zip(steps, rates):
            rows.append((run.name, int(t), float(rate)))
            print(f"{run.name}  {int(t):8d} steps  success {rate:.2f} "
                  f"({successes.shape[1]} episodes)")
    ax.set_xlabel("env steps")
    ax.set_ylabel("evaluation success rate\n" + ("(band: lowest to highest seed)"
                                                 if args.mean is not None else
                                                 "(Wilson 95% band)"))
    ax.set_ylim(-0.02, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    plt.close(fig)
    return rows


if __name__ == "__main__":
    main()
