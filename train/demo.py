"""The main job behind ``make demo``: writes every result into one folder and prints where.

    python -m train.demo --out results [--episodes 20]

1. single-wheel curves on the paper's soil (``rover_env.terramechanics.curves``) -> ``curves/``;
2. the paper's five steering experiments (``train.reproduce_paper``) -> ``paper/``;
3. the shipped policy against every baseline on the nominal, randomized and held-out
   conditions (``train.evaluate``, ``--episodes`` per condition) -> ``evaluation/``.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

from rover_env.terramechanics import curves
from train import evaluate, reproduce_paper


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="run the main job and write results")
    parser.add_argument("--out", type=Path, default=Path("results"))
    parser.add_argument("--episodes", type=int, default=20, help="evaluation episodes per condition")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    out = args.out.resolve()
    t0 = time.perf_counter()
    curves.main(["--soil", "ishigami_lunar_simulant", "--load-n", "85.8", "--out",
                 str(out / "curves")])
    reproduce_paper.main(["--out", str(out / "paper")])
    evaluate.main(["--episodes", str(args.episodes), "--workers", str(args.workers), "--out",
                   str(out / "evaluation")])
    print(f"\nresults written to {out} in {time.perf_counter() - t0:.0f} s:")
    print(f"  {out / 'evaluation' / 'report.md'}  (shipped policy vs baselines)")
    print(f"  {out / 'paper'}  (the paper's experiments)")
    print(f"  {out / 'curves'}  (single-wheel curves)")


if __name__ == "__main__":
    main()
