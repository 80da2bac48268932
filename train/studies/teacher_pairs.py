"""Pair policies with a reference policy on the seeds both ran: the teacher comparison.

    python -m train.studies.teacher_pairs --episodes-csv A/episodes.csv B/episodes.csv \\
        --reference privileged_planner [--policy privileged_cem ...]

``train.evaluate``'s report pairs every policy with the best *baseline*; this pairs each
``--policy`` (default: every policy but the reference) with ``--reference`` per condition, from
the merged rows of the ``episodes.csv`` files (a row present twice must agree, as in
``train.report``; conditions may cover different seeds): success rates with Wilson 95%
intervals, the success difference with its paired bootstrap 95% interval, episodes won / lost,
the exact McNemar p-value, and the end reasons. Prints a markdown table (and writes it with
``--out``).
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

from rover_env.cli import command_prog
from train import stats
from train.report import read_rows


def pair_lines(rows: list[dict], reference: str, policies: list[str] | None) -> list[str]:
    by = {}
    for r in rows:
        by.setdefault((r["policy"], r["condition"]), {})[int(r["seed"])] = r
    conditions = sorted({c for _, c in by})
    names = policies or sorted({p for p, _ in by if p != reference})
    lines = ["| condition | seeds | policy | success [Wilson 95%] | reference success | "
             "difference [95%] | won / lost | exact McNemar p | policy's end reasons |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in conditions:
        ref = by.get((reference, c))
        if ref is None:
            continue
        for name in names:
            mine = by.get((name, c))
            if mine is None:
                continue
            pair = stats.paired_success({s: int(r["success"]) for s, r in mine.items()},
                                        {s: int(r["success"]) for s, r in ref.items()})
            seeds = pair["seeds"]
            rate, lo, hi = pair["a_success"]
            rrate, rlo, rhi = pair["b_success"]
            d, dlo, dhi = pair["difference"]
            won, lost, p = pair["won"], pair["lost"], pair["p"]
            reasons = Counter(mine[s]["termination_reason"] for s in seeds)
            lines.append(
                f"| {c} | {seeds[0]}-{seeds[-1]} ({len(seeds)}) | {name} | {rate:.2f} "
                f"[{lo:.2f}, {hi:.2f}] | {rrate:.2f} [{rlo:.2f}, {rhi:.2f}] | {d:+.2f} "
                f"[{dlo:+.2f}, {dhi:+.2f}] | {won} / {lost} | {p:.3g} | "
                + ", ".join(f"{k} {v}" for k, v in reasons.most_common()) + " |")
    return lines


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog=command_prog("train.studies.teacher_pairs"),
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--episodes-csv", nargs="+", type=Path, required=True)
    ap.add_argument("--reference", default="privileged_planner")
    ap.add_argument("--policy", nargs="+")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    merged: dict[tuple, dict] = {}
    for path in args.episodes_csv:
        for r in read_rows(path):
            key = (r["policy"], r["condition"], r["seed"])
            if merged.setdefault(key, r) != r:
                raise ValueError(f"policy={key[0]!r}, condition={key[1]!r}, seed={key[2]}: "
                                 f"{path} disagrees with an earlier file")
    rows = list(merged.values())
    text = "\n".join(pair_lines(rows, args.reference, args.policy)) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
