"""Learning curves of training runs: evaluation success rate against env steps.

    python -m train.plot_learning_curves runs/<run> [runs/<run2> ...] --out FILE.png

Reads each run's ``evaluations.npz`` (SB3's EvalCallback log: ``timesteps`` and, per
evaluation, the episodes' ``successes``) and plots the success rate with its Wilson 95%
interval against the steps; prints the rows. The evaluation condition is the run's
``eval_env_kwargs`` (``config.yml``), e.g. the nominal condition for ``ppo.yml``.

``--mean LABEL`` instead draws the seeds of one configuration as one curve: the mean success
rate over the runs at each evaluation step they all reached, with the band from the lowest to
the highest run (the seed-to-seed spread) and each run as a thin line.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .stats import wilson


def curve(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """(timesteps, per-evaluation 0/1 successes (n_evals, n_episodes)) of one run."""
    path = run / "evaluations.npz"
    if not path.is_file():
        raise FileNotFoundError(f"run={run}: no evaluations.npz")
    data = np.load(path)
    if "successes" not in data:
        raise ValueError(f"run={run}: evaluations.npz has no success log")
    return data["timesteps"], np.asarray(data["successes"], dtype=float)


def _plot_mean(ax, runs: list[Path], label: str) -> list[tuple[str, int, float]]:
    """Mean and min-max band over ``runs`` at the evaluation steps all of them reached."""
    curves = [curve(run) for run in runs]
    common = sorted(set.intersection(*(set(int(t) for t in steps) for steps, _ in curves)))
    if not common:
        raise ValueError(f"runs={[str(r) for r in runs]}: no evaluation step common to all")
    by_run = []
    for run, (steps, successes) in zip(runs, curves):
        rate = {int(t): float(s.mean()) for t, s in zip(steps, successes)}
        by_run.append([rate[t] for t in common])
        ax.plot(common, by_run[-1], lw=0.8, alpha=0.5, label=run.name)
    table = np.array(by_run)
    ax.plot(common, table.mean(0), marker="o", color="k", label=f"{label}: mean of {len(runs)}")
    ax.fill_between(common, table.min(0), table.max(0), color="k", alpha=0.15)
    rows = []
    for k, t in enumerate(common):
        rows.append((label, t, float(table[:, k].mean())))
        print(f"{label}  {t:8d} steps  mean success {table[:, k].mean():.2f}  "
              f"seeds {' '.join(f'{v:.2f}' for v in table[:, k])}")
    return rows


def main(argv=None) -> list[tuple[str, int, float]]:
    parser = argparse.ArgumentParser(prog="python -m train.plot_learning_curves",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--mean", metavar="LABEL", default=None,
                        help="draw the runs as seeds of one configuration called LABEL")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = []
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    if args.mean is not None:
        rows = _plot_mean(ax, args.runs, args.mean)
    for run in ([] if args.mean is not None else args.runs):
        steps, successes = curve(run)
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
