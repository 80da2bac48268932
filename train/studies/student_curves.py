"""Learning curves of DAgger students: success on fixed ``hard`` episodes against labels.

    python -m train.studies.student_curves runs/student/s1 runs/student/s2 runs/student/s3 \\
        --out assets/figures/student_curves.png

Reads each run's ``summary.json`` (written by ``python -m train.distill --select-episodes N``):
after every DAgger iteration the student trained on the aggregate was scored on the same
``N`` seeds of the selection condition (``hard`` seeds 1000 .. 1000 + N - 1), and the
controller once on those seeds. Plots each run's success rate (Wilson 95% band) against the
aggregate's teacher labels, the controller as a horizontal line, marks each run's selected
iteration, and prints the rows. Runs must share the selection condition and seeds.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog
from train.stats import wilson


def read_curve(run: Path) -> dict:
    """One run's curve: labels, success and episodes per iteration, the selected iteration,
    the controller's success and the selection seeds (ValueError naming the file if the run
    was trained without ``--select-episodes``)."""
    path = run / "summary.json"
    summary = json.loads(path.read_text())
    args = summary["args"]
    episodes = args.get("select_episodes") or 0
    if episodes < 1 or any("select_success" not in it for it in summary["iterations"]):
        raise ValueError(f"{path}: no selection scores (trained without --select-episodes)")
    its = summary["iterations"]
    return {"run": run.name, "labels": np.array([it["aggregate_steps"] for it in its]),
            "success": np.array([it["select_success"] for it in its]),
            "episodes": int(episodes), "condition": args["select_condition"],
            "selected": summary["selected_iteration"],
            "controller": float(summary["controller_select_success"]),
            "seed": args["seed"]}


def plot(curves: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n, condition = curves[0]["episodes"], curves[0]["condition"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for c in curves:
        band = np.array([wilson(np.r_[np.ones(round(s * n)), np.zeros(n - round(s * n))])
                         for s in c["success"]])
        line, = ax.plot(c["labels"], c["success"], marker="o", label=f"student, seed {c['seed']}")
        ax.fill_between(c["labels"], band[:, 1], band[:, 2], color=line.get_color(), alpha=0.15)
        i = c["selected"]
        ax.plot(c["labels"][i], c["success"][i], marker="*", markersize=14,
                color=line.get_color())
    ax.axhline(curves[0]["controller"], color="k", linestyle="--", label="closed_loop controller")
    ax.set_xlabel("teacher labels in the DAgger aggregate")
    ax.set_ylabel(f"success on {condition} seeds 1000-{1000 + n - 1}")
    ax.set_title("DAgger students (star: selected iteration; bands: Wilson 95%)")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.student_curves"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path, nargs="+", help="train.distill output folders")
    parser.add_argument("--out", type=Path, required=True, help="the figure (.png)")
    args = parser.parse_args(argv)
    try:
        curves = [read_curve(r) for r in args.runs]
    except (OSError, ValueError, KeyError) as exc:
        parser.error(f"argument runs: {exc}")
    keys = {(c["condition"], c["episodes"], c["controller"]) for c in curves}
    if len(keys) > 1:
        parser.error(f"argument runs: selection condition, seeds or controller differ: {keys}")
    print("| run | iteration | labels | success |")
    print("|---|---|---|---|")
    for c in curves:
        for i, (labels, s) in enumerate(zip(c["labels"], c["success"])):
            mark = " (selected)" if i == c["selected"] else ""
            print(f"| {c['run']} | {i}{mark} | {labels} | {s:.2f} |")
    plot(curves, args.out)
    print(f"controller: {curves[0]['controller']:.2f}; figure: {args.out}")
    return curves


if __name__ == "__main__":
    main()
