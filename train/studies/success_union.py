"""On how many seeds does any of several policies succeed, and does any of them succeed where a
reference policy (the privileged planner) fails?

    python -m train.studies.success_union --episodes-csv DIR/episodes.csv --condition hard \\
        --policy 'ppo_residual_v5_s*' --reference privileged_planner

Reads a ``train.evaluate`` / ``train.report`` ``episodes.csv`` (every policy on the same seeds)
and prints the fraction of the condition's seeds on which at least one of the policies matching
the ``--policy`` patterns (shell-style, ``fnmatch``) succeeds, and how many of those seeds the
reference fails.
"""

from __future__ import annotations

import argparse
import fnmatch
from pathlib import Path

from rover_env.cli import command_prog
from train.report import read_rows


def success_union(rows: list[dict], condition: str, patterns: list[str],
                  reference: str) -> dict:
    """``{"policies", "seeds", "union", "reference", "outside_reference"}`` for one condition:
    the matched policy labels, the number of seeds, the union success rate, the reference's
    success rate and the number of seeds some matched policy wins while the reference fails."""
    rows = [r for r in rows if r["condition"] == condition]
    labels = sorted({r["policy"] for r in rows})
    matched = [p for p in labels if any(fnmatch.fnmatchcase(p, pat) for pat in patterns)]
    if not matched:
        raise ValueError(f"--policy {patterns}: no policy on condition {condition!r} matches "
                         f"(it has {labels})")
    if reference not in labels:
        raise ValueError(f"--reference: {reference!r} has no rows on condition {condition!r}")
    seeds = sorted({r["seed"] for r in rows})
    won = {r["seed"] for r in rows if r["policy"] in matched and r["success"]}
    ref = {r["seed"] for r in rows if r["policy"] == reference and r["success"]}
    return {"policies": matched, "seeds": len(seeds), "union": len(won) / len(seeds),
            "reference": len(ref) / len(seeds), "outside_reference": len(won - ref)}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.success_union"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes-csv", type=Path, required=True)
    parser.add_argument("--condition", required=True)
    parser.add_argument("--policy", nargs="+", required=True, help="fnmatch patterns")
    parser.add_argument("--reference", default="privileged_planner")
    args = parser.parse_args(argv)
    out = success_union(read_rows(args.episodes_csv), args.condition, args.policy,
                        args.reference)
    print(f"{args.condition}: {len(out['policies'])} policies, {out['seeds']} seeds; any "
          f"succeeds on {out['union']:.3f}, {args.reference} on {out['reference']:.3f}; "
          f"{out['outside_reference']} seeds won outside {args.reference}")
    return out


if __name__ == "__main__":
    main()
