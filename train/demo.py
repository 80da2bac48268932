"""The main job behind ``make demo``: writes every result into one folder and prints where.

    python -m train.demo --out results [--episodes 20]

1. single-wheel curves on the paper's soil (``rover_env.terramechanics.curves``) -> ``curves/``;
2. the paper's five steering experiments (``train.reproduce_paper``) -> ``paper/``;
3. the shipped policy against every baseline on the four benchmark conditions
   (``train.evaluate``, ``--episodes`` per condition) -> ``evaluation/``.

A progress bar counts the stages (and the evaluation its episodes per condition);
``--no-progress-bar``, or stdout not a terminal: none.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

from rover_env.cli import command_prog, int_at_least
from rover_env.progress import add_progress_bar_flag, progress_bar, progress_enabled
from rover_env.terramechanics import curves
from train import evaluate, reproduce_paper

#: The stages, in order: (name, output folder).
STAGES = (("single-wheel curves", "curves"), ("the paper's experiments", "paper"),
          ("evaluation", "evaluation"))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog=command_prog("train.demo"),
                                     description="run the main job and write results")
    parser.add_argument("--out", type=Path, default=Path("results"))
    parser.add_argument("--episodes", type=int_at_least(1), default=20,
                        help="evaluation episodes per condition")
    parser.add_argument("--workers", type=int_at_least(1), default=2)
    add_progress_bar_flag(parser)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    out = args.out.resolve()
    show = progress_enabled(args.progress_bar)
    runs = {
        "curves": lambda d: curves.main(["--soil", "ishigami_lunar_simulant", "--load-n", "85.8",
                                         "--out", str(d)]),
        "paper": lambda d: reproduce_paper.main(["--out", str(d)]),
        "evaluation": lambda d: evaluate.main(
            ["--episodes", str(args.episodes), "--workers", str(args.workers), "--out", str(d),
             "--progress-bar" if show else "--no-progress-bar"]),
    }
    t0 = time.perf_counter()
    with progress_bar(total=len(STAGES), unit="stage", enabled=show) as bar:
        for name, folder in STAGES:
            bar.set_description(f"demo: {name}")
            runs[folder](out / folder)
            bar.update(1)
    print(f"\nresults written to {out} in {time.perf_counter() - t0:.0f} s:")
    print(f"  {out / 'evaluation' / 'report.md'}  (shipped policy vs baselines)")
    print(f"  {out / 'paper'}  (the paper's experiments)")
    print(f"  {out / 'curves'}  (single-wheel curves)")


if __name__ == "__main__":
    main()
