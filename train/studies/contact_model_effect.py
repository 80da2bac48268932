"""The benchmark under two contact models, paired: does a policy's lead survive the model error?

    python -m train.evaluate --policy closed_loop best_fixed_12rpm best_fixed_max shipped \\
        --conditions hard held-out --episodes 200 --first-seed 280000 \\
        --contact-model paper --out results/cm_bench/paper          # and calibrated_cmu
    python -m train.studies.contact_model_effect results/cm_bench/paper \\
        results/cm_bench/calibrated_cmu [--reference closed_loop] [--block 100] [--out FILE.md]

Reads the two runs' ``episodes.csv`` (the same policies, conditions and seeds: a seed draws the
same episode under every contact model) and prints, per condition: each policy's success under
each model with Wilson intervals; the paired change from one model to the other (bootstrap
interval, episodes won / lost, exact McNemar p); each policy's gain over the reference under
each model (paired on the seeds) and the change of that gain, a paired difference of paired
differences with its percentile-bootstrap interval.
"""

from __future__ import annotations

import argparse
import csv
from collections import defaultdict
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog
from train import stats

__all__ = ["load_outcomes", "compare", "markdown"]


def load_outcomes(folder: Path) -> dict[tuple[str, str], dict[int, int]]:
    """``{(condition, policy): {seed: success}}`` of a ``train.evaluate`` run."""
    path = Path(folder) / "episodes.csv"
    if not path.is_file():
        raise ValueError(f"{folder}: no episodes.csv (a train.evaluate --out folder)")
    out: dict[tuple[str, str], dict[int, int]] = defaultdict(dict)
    with path.open() as f:
        for row in csv.DictReader(f):
            out[(row["condition"], row["policy"])][int(row["seed"])] = int(row["success"])
    return dict(out)


def compare(first: dict, second: dict, reference: str, block: int = 0) -> dict:
    """The per-condition tables of the module docstring, as nested dicts; with ``block`` > 0
    also each policy's gain over the reference per block of that many consecutive seeds."""
    if set(first) != set(second):
        raise ValueError(f"the runs cover different (condition, policy) pairs: "
                         f"{sorted(set(first) ^ set(second))}")
    result: dict = {}
    for condition in sorted({c for c, _ in first}):
        policies = sorted(p for c, p in first if c == condition)
        if reference not in policies:
            raise ValueError(f"reference={reference!r} is not among {condition}'s policies "
                             f"{policies}")
        rows = {}
        for policy in policies:
            a, b = first[(condition, policy)], second[(condition, policy)]
            change = stats.paired_success(b, a, same_seeds=True)
            row = {"first": stats.wilson([a[s] for s in change["seeds"]]),
                   "second": stats.wilson([b[s] for s in change["seeds"]]),
                   "change": change["difference"], "won": change["won"],
                   "lost": change["lost"], "p": change["p"]}
            if policy != reference:
                ref_a, ref_b = first[(condition, reference)], second[(condition, reference)]
                seeds = change["seeds"]
                gain_a = np.array([a[s] - ref_a[s] for s in seeds], float)
                gain_b = np.array([b[s] - ref_b[s] for s in seeds], float)
                row["gain_first"] = stats.paired_success(a, ref_a, same_seeds=True)
                row["gain_second"] = stats.paired_success(b, ref_b, same_seeds=True)
                row["gain_change"] = stats.paired_rate_difference(gain_b, gain_a)
                row["gain_blocks"] = [
                    (float(np.mean(gain_a[i:i + block])), float(np.mean(gain_b[i:i + block])))
                    for i in range(0, len(seeds), block)] if block else []
            rows[policy] = row
        result[condition] = {"episodes": len(first[(condition, reference)]), "policies": rows}
    return result


def _ci(t) -> str:
    return f"{t[0]:+.3f} [{t[1]:+.3f}, {t[2]:+.3f}]"


def markdown(result: dict, names: tuple[str, str], reference: str) -> str:
    first, second = names
    lines = []
    for condition, block in result.items():
        lines += [f"### {condition} ({block['episodes']} seeds)", "",
                  f"| policy | success, {first} | success, {second} | change [95%] | won / lost "
                  f"| McNemar p | gain over {reference}, {first} | gain, {second} | change of "
                  "the gain [95%] |", "|---|---|---|---|---|---|---|---|---|"]
        for policy, row in block["policies"].items():
            f1, f2 = row["first"], row["second"]
            cells = [policy, f"{f1[0]:.3f} [{f1[1]:.2f}, {f1[2]:.2f}]",
                     f"{f2[0]:.3f} [{f2[1]:.2f}, {f2[2]:.2f}]", _ci(row["change"]),
                     f"{row['won']} / {row['lost']}", f"{row['p']:.3g}"]
            if "gain_change" in row:
                g1, g2 = row["gain_first"], row["gain_second"]
                cells += [f"{g1['difference'][0]:+.3f} ({g1['won']}/{g1['lost']}, p "
                          f"{g1['p']:.2g})",
                          f"{g2['difference'][0]:+.3f} ({g2['won']}/{g2['lost']}, p "
                          f"{g2['p']:.2g})", _ci(row["gain_change"])]
            else:
                cells += ["(reference)", "", ""]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        blocks = {p: r["gain_blocks"] for p, r in block["policies"].items() if r.get("gain_blocks")}
        if blocks:
            lines += [f"Gain over {reference} per block of seeds ({first} / {second}): "
                      + "; ".join(f"{p} " + ", ".join(f"{a:+.2f} / {b:+.2f}" for a, b in g)
                                  for p, g in blocks.items()), ""]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.contact_model_effect"),
                                     description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path, help="train.evaluate --out folder (e.g. paper)")
    parser.add_argument("second", type=Path, help="the same run under the other contact model")
    parser.add_argument("--reference", default="closed_loop",
                        help="the policy gains are measured against (default %(default)s)")
    parser.add_argument("--block", type=int, default=100,
                        help="also the gains per block of this many consecutive seeds (0: not)")
    parser.add_argument("--out", type=Path, default=None, help="also write the tables here")
    args = parser.parse_args(argv)
    try:
        if args.block < 0:
            raise ValueError(f"argument --block: must be >= 0, got {args.block}")
        result = compare(load_outcomes(args.first), load_outcomes(args.second), args.reference,
                         args.block)
    except ValueError as exc:
        parser.error(str(exc))
    text = markdown(result, (args.first.name, args.second.name), args.reference)
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
