"""Copy a trained run's model into ``assets/policies/`` as the shipped policy.

    python -m train.export_policy runs/<run> [--which best|final] [--dest assets/policies]
    python -m train.export_policy runs/<run> --model runs/<run>/checkpoints/model_<N>_steps.zip
    python -m train.export_policy --student runs/<distill run>/student.zip
    python -m train.export_policy runs/<run> --model ... --dest assets/policies/traverse \
        --stem ppo_rover_traverse   # the traverse's policy, in a folder of its own

Copies ``best_model.zip`` + ``best_vecnormalize.pkl`` (or ``model.zip`` + ``vecnormalize.pkl``)
to ``<dest>/ppo_rover_slope_traverse.zip`` + ``ppo_rover_slope_traverse_vecnormalize.pkl``, and
the run's ``config.yml`` (flags, hyperparameters, the command, versions) and
``train_summary.json`` (steps, wall time) beside them, so that ``agents.sb3_policy.load_policy``
finds everything and the run can be reproduced from the config. ``--model`` ships another model
of the run (a checkpoint, with the VecNormalize statistics saved with it); ``--stem`` names the
files otherwise (a folder holds one policy: its ``config.yml`` is the run's).

``--student`` ships a distilled student (``train.distill``; :mod:`agents.student`): its one file
(weights, input normalisation, config) becomes ``<dest>/ppo_rover_slope_traverse.zip``, its
training summary ``train_summary.json``, and the SB3 policy's VecNormalize pickle and
``config.yml``, which no longer describe the shipped file, are removed.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from rover_env.cli import command_prog

STEM = "ppo_rover_slope_traverse"


def export(run_dir: Path, which: str = "best", dest: Path = Path("assets/policies"),
           model: Path | None = None, stem: str = STEM) -> Path:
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
    if not stem or Path(stem).name != stem:
        raise ValueError(f"stem={stem!r} is invalid: must be a file name without folders")
    for path in (model, stats, run_dir / "config.yml"):
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing")
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(model, dest / f"{stem}.zip")
    shutil.copy(stats, dest / f"{stem}_vecnormalize.pkl")
    shutil.copy(run_dir / "config.yml", dest / "config.yml")
    if (run_dir / "train_summary.json").is_file():
        shutil.copy(run_dir / "train_summary.json", dest / "train_summary.json")
    return dest / f"{stem}.zip"


def export_student(student: Path, dest: Path = Path("assets/policies")) -> Path:
    """Ship a student file (module docstring); ValueError unless it is one."""
    import json

    from agents.student import is_student_file, load_student

    if not is_student_file(student):
        raise ValueError(f"student={str(student)!r} is not a student file (train.distill)")
    agent = load_student(student)  # loads, or raises
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(student, dest / f"{STEM}.zip")
    for stale in (dest / f"{STEM}_vecnormalize.pkl", dest / "config.yml"):
        stale.unlink(missing_ok=True)
    (dest / "train_summary.json").write_text(json.dumps(
        {"kind": "student", "source": str(student), "config": agent.config.to_json(),
         "summary": agent.summary}, indent=2, default=float))
    return dest / f"{STEM}.zip"


def main(argv=None) -> Path:
    parser = argparse.ArgumentParser(prog=command_prog("train.export_policy"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=Path, nargs="?", default=None)
    parser.add_argument("--which", default="best", choices=("best", "final"))
    parser.add_argument("--model", type=Path, default=None,
                        help="another model of the run, e.g. a checkpoint (overrides --which)")
    parser.add_argument("--dest", type=Path, default=Path("assets/policies"))
    parser.add_argument("--student", type=Path, default=None,
                        help="ship a distilled student file instead of a run's model")
    parser.add_argument("--stem", default=STEM,
                        help=f"name of the shipped files (default {STEM})")
    args = parser.parse_args(argv)
    if (args.run_dir is None) == (args.student is None):
        parser.error("give exactly one of run_dir and --student")
    if args.student is not None:
        path = export_student(args.student, args.dest)
    else:
        path = export(args.run_dir, args.which, args.dest, args.model, args.stem)
    print(f"shipped policy written to {path}")
    return path


if __name__ == "__main__":
    main()
