"""Copy a trained run's model into ``assets/policies/`` as the shipped policy.

    python -m train.export_policy runs/<run> [--which best|final] [--dest assets/policies]
    python -m train.export_policy runs/<run> --model runs/<run>/checkpoints/model_<N>_steps.zip

Copies ``best_model.zip`` + ``best_vecnormalize.pkl`` (or ``model.zip`` + ``vecnormalize.pkl``)
to ``<dest>/ppo_rover_slope_traverse.zip`` + ``ppo_rover_slope_traverse_vecnormalize.pkl``, and
the run's ``config.yml`` (flags, hyperparameters, the command, versions) and
``train_summary.json`` (steps, wall time) beside them, so that ``agents.sb3_policy.load_policy``
finds everything and the run can be reproduced from the config. ``--model`` ships another model
of the run (a checkpoint, with the VecNormalize statistics saved with it).
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

STEM = "ppo_rover_slope_traverse"


def export(run_dir: Path, which: str = "best", dest: Path = Path("assets/policies"),
           model: Path | None = None) -> Path:
    names = {"best": ("best_model.zip", "best_vecnormalize.pkl"),
             "final": ("model.zip", "vecnormalize.pkl")}
    if which not in names:
        raise ValueError(f"which={which!r} is invalid: must be 'best' or 'final'")
    if model is not None:
        from agents.sb3_policy import run_config_path, vecnormalize_path_for

        if run_config_path(model).parent.resolve() != run_dir.resolve():
            raise ValueError(f"model={str(model)!r} is not a model of run {str(run_dir)!r}")
        stats = vecnormalize_path_for(model)
        if stats is None:
            raise FileNotFoundError(f"model={str(model)!r} has no VecNormalize statistics")
    else:
        model, stats = (run_dir / n for n in names[which])
    for path in (model, stats, run_dir / "config.yml"):
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing")
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(model, dest / f"{STEM}.zip")
    shutil.copy(stats, dest / f"{STEM}_vecnormalize.pkl")
    shutil.copy(run_dir / "config.yml", dest / "config.yml")
    if (run_dir / "train_summary.json").is_file():
        shutil.copy(run_dir / "train_summary.json", dest / "train_summary.json")
    return dest / f"{STEM}.zip"


def main(argv=None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--which", default="best", choices=("best", "final"))
    parser.add_argument("--model", type=Path, default=None,
                        help="another model of the run, e.g. a checkpoint (overrides --which)")
    parser.add_argument("--dest", type=Path, default=Path("assets/policies"))
    args = parser.parse_args(argv)
    path = export(args.run_dir, args.which, args.dest, args.model)
    print(f"shipped policy written to {path}")
    return path


if __name__ == "__main__":
    main()
