"""The effect of deformable terrain on the benchmark: the same policies on the same seeds of a
condition without and with ruts, paired (docs/experiments/deformable_terrain.md).

    python -m train.evaluate --policy closed_loop best_fixed_12rpm shipped --conditions hard \\
        --episodes 200 --out runs/ruts_off
    python -m train.evaluate --policy closed_loop best_fixed_12rpm shipped --conditions hard \\
        --episodes 200 --deformable-terrain --out runs/ruts_on
    python -m train.studies.ruts_effect runs/ruts_off/episodes.csv runs/ruts_on/episodes.csv

Prints, per policy and condition: the success rate without and with ruts (Wilson 95%), the
paired change (episodes won / lost by the ruts, exact McNemar p, bootstrap interval), and each
policy's paired gain over the controller (``closed_loop``) in both settings; the two files must
cover the same seeds. Any two settings pair the same way; ``--names`` labels them, e.g. the
physics before and after the speed round:

    python -m train.evaluate ... --physics-dt 0.004166666666666667 --slip-damping-scheme \
        explicit --out runs/physics_old
    python -m train.studies.ruts_effect runs/physics_old/episodes.csv runs/default/episodes.csv \
        --names "1/240 s explicit" "1/120 s implicit"
"""

from __future__ import annotations

import argparse
from collections import defaultdict

from rover_env.cli import command_prog
from train.report import read_rows
from train.stats import paired_success, wilson

CONTROLLER = "closed_loop"


def read_success(path: str) -> dict[tuple[str, str], dict[int, int]]:
    """{(policy, condition): {seed: success}} of one episodes.csv (``train.report.read_rows``)."""
    out: dict[tuple[str, str], dict[int, int]] = defaultdict(dict)
    for row in read_rows(path):
        out[(row["policy"], row["condition"])][row["seed"]] = row["success"]
    return out


def _diff(a: dict[int, int], b: dict[int, int], what: str) -> str:
    """a - b paired on the same seeds: difference [95%] (won / lost, exact McNemar p)."""
    try:
        c = paired_success(a, b, same_seeds=True)
    except ValueError as exc:
        raise ValueError(f"{what}: {exc}") from None
    d, lo, hi = c["difference"]
    return f"{d:+.3f} [{lo:+.2f}, {hi:+.2f}] ({c['won']} / {c['lost']}, p = {c['p']:.2g})"


def _rate(a: dict[int, int]) -> str:
    r, lo, hi = wilson([a[s] for s in sorted(a)])
    return f"{r:.3f} [{lo:.2f}, {hi:.2f}]"


def rows(off_path: str, on_path: str) -> list[dict[str, str]]:
    """One row per (policy, condition) in both files."""
    off, on = read_success(off_path), read_success(on_path)
    table = []
    for key in sorted(set(off) & set(on)):
        policy, condition = key
        what = f"{policy}/{condition}"
        row = {"policy": policy, "condition": condition, "episodes": str(len(off[key])),
               "without": _rate(off[key]), "with": _rate(on[key]),
               "change": _diff(on[key], off[key], what)}
        ctrl = (CONTROLLER, condition)
        if policy != CONTROLLER and ctrl in off and ctrl in on:
            row["gain_without"] = _diff(off[key], off[ctrl], f"{CONTROLLER}/{condition}")
            row["gain_with"] = _diff(on[key], on[ctrl], f"{CONTROLLER}/{condition}")
        table.append(row)
    return table


def main(argv=None) -> list[dict[str, str]]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.ruts_effect"),
                                     description=__doc__.splitlines()[0])
    parser.add_argument("without", help="episodes.csv of the run without ruts (setting A)")
    parser.add_argument("with_ruts", metavar="with",
                        help="episodes.csv of the run with ruts (setting B)")
    parser.add_argument("--names", nargs=2, metavar=("A", "B"),
                        default=("without ruts", "with ruts"),
                        help="the two settings' names in the table (default: 'without "
                             "ruts' 'with ruts')")
    args = parser.parse_args(argv)
    table = rows(args.without, args.with_ruts)
    a, b = args.names
    print(f"| policy | condition | episodes | success {a} | {b} | "
          f"change {b} - {a} (won / lost) | gain over controller {a} | {b} |")
    print("|---|---|---|---|---|---|---|---|")
    for r in table:
        print(f"| {r['policy']} | {r['condition']} | {r['episodes']} | {r['without']} | "
              f"{r['with']} | {r['change']} | {r.get('gain_without', '')} | "
              f"{r.get('gain_with', '')} |")
    return table


if __name__ == "__main__":
    main()
