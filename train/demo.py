"""The main job behind ``make demo``: writes every result into one folder and prints where.

    python -m train.demo --out results

Steps: single-wheel curves on the paper's soil (rover_env.terramechanics.curves); the paper's
five steering experiments (train.reproduce_paper).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from rover_env.terramechanics import curves
from train import reproduce_paper


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="run the main job and write results")
    parser.add_argument("--out", type=Path, default=Path("results"))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    out = args.out.resolve()
    curves.main(["--soil", "ishigami_lunar_simulant", "--load-n", "85.8", "--out", str(out / "curves")])
    reproduce_paper.main(["--out", str(out / "paper")])
    print(f"results written to {out}")


if __name__ == "__main__":
    main()
