"""One evaluation report from the ``episodes.csv`` files of several ``train.evaluate`` runs.

    python -m train.report --episodes-csv runs/eval_a/episodes.csv runs/eval_b/episodes.csv \\
        [--policy P ...] [--conditions C ...] --out DIR

Every episode of ``train.evaluate`` is ``reset(seed=s)`` on its condition with a deterministic
policy, so runs made at different times (or on different machines) hold the same row for the
same (policy, condition, seed). This merges them: a row present in several files must be the
same in each (else an error naming it), and every (policy, condition) present must cover the
same seeds (a policy evaluated on fewer conditions is left out of the others' sections), so
that the paired comparisons (exact McNemar, paired differences) and the gap to the privileged
planner are computed exactly as in one run: e.g. an expensive planner run reused for
policies trained later (``--rename`` relabels a file's policy, e.g. an old ``shipped``).
Writes ``DIR/report.md``, ``DIR/episodes.csv`` (the merged rows), ``DIR/success_and_error.png``
and, when the runs saved their recorded nominal episodes (``trajectories.json`` beside an
``episodes.csv``), ``DIR/trajectories_nominal.png`` from them: the trajectories of the same
episodes as the table's.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from rover_env.cli import command_prog, counted
from rover_env.conditions import CONDITION_NAMES, EXTRA_CONDITIONS

from . import evaluate

_INTS = ("seed", "success")
_STRINGS = ("policy", "condition", "termination_reason")


def read_rows(path: Path) -> list[dict]:
    """The rows of one ``episodes.csv``, typed as ``train.evaluate`` wrote them."""
    with Path(path).open(newline="") as fh:
        reader = csv.DictReader(fh)
        if tuple(reader.fieldnames or ()) != evaluate.COLUMNS:
            raise ValueError(f"episodes_csv={str(path)!r} is not a train.evaluate episodes.csv "
                             f"(columns {reader.fieldnames}, expected {list(evaluate.COLUMNS)})")
        rows = []
        for line, r in enumerate(reader, start=2):
            row = {}
            for c in evaluate.COLUMNS:
                try:
                    row[c] = r[c] if c in _STRINGS else int(r[c]) if c in _INTS else float(r[c])
                except (TypeError, ValueError):
                    raise ValueError(f"episodes_csv={str(path)!r}, line {line}: {c}={r[c]!r} "
                                     "is not a number") from None
            rows.append(row)
    return rows


def _recorded_trajectories(csv_paths: list[Path], renames: list[dict[str, str]],
                           policies: list[str]) -> list[dict]:
    """The recorded episodes saved beside the given CSVs (relabelled as their rows are), of
    the kept policies; first file first for a (policy, seed) recorded twice."""
    out: dict[tuple[str, int], dict] = {}
    for path, rename in zip(csv_paths, renames):
        saved = Path(path).parent / evaluate.TRAJECTORIES_JSON
        if not saved.is_file():
            continue
        for r in evaluate.read_trajectories(saved):
            r["policy"] = rename.get(r["policy"], r["policy"])
            if r["policy"] in policies:
                out.setdefault((r["policy"], r["seed"]), r)
    return list(out.values())


def merge(tables: list[list[dict]], names: list[str]) -> list[dict]:
    """The union of the rows, in first-seen (policy, condition) order and seed order; a
    (policy, condition, seed) in several tables must have the same row in each."""
    merged: dict[tuple[str, str, int], dict] = {}
    origin: dict[tuple[str, str, int], str] = {}
    for rows, name in zip(tables, names):
        for r in rows:
            key = (r["policy"], r["condition"], r["seed"])
            if key in merged and merged[key] != r:
                raise ValueError(f"policy={key[0]!r}, condition={key[1]!r}, seed={key[2]}: "
                                 f"{origin[key]} and {name} disagree ({merged[key]} vs {r})")
            merged.setdefault(key, r)
            origin.setdefault(key, name)
    groups: dict[tuple[str, str], list[dict]] = {}
    for (policy, condition, _), r in merged.items():
        groups.setdefault((policy, condition), []).append(r)
    seed_sets = {k: sorted(r["seed"] for r in rs) for k, rs in groups.items()}
    reference_key, reference = next(iter(seed_sets.items()))
    for key, seeds in seed_sets.items():
        if seeds != reference:
            raise ValueError(f"policy={key[0]!r}, condition={key[1]!r} has seeds "
                             f"{seeds[0]}..{seeds[-1]} ({len(seeds)}), but "
                             f"{reference_key[0]!r} on {reference_key[1]!r} has "
                             f"{reference[0]}..{reference[-1]} ({len(reference)}): paired "
                             "comparisons need the same seeds (select with --policy / "
                             "--conditions)")
    return [r for rs in groups.values() for r in sorted(rs, key=lambda r: r["seed"])]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=command_prog("train.report"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes-csv", nargs="+", type=Path, required=True,
                        help="episodes.csv files of train.evaluate runs")
    parser.add_argument("--policy", nargs="+", default=None,
                        help="policy labels to keep (default: all), in report order")
    parser.add_argument("--conditions", nargs="+", default=None,
                        choices=[*CONDITION_NAMES, *EXTRA_CONDITIONS], help="conditions to keep")
    parser.add_argument("--rename", nargs="+", default=[], metavar="FILE:OLD=NEW",
                        help="relabel policy OLD of the given file as NEW (e.g. a 'shipped' row "
                             "evaluated before the shipped policy changed); FILE as given to "
                             "--episodes-csv")
    parser.add_argument("--out", type=Path, required=True)
    return parser


def _renames(parser, specs: list[str], files: list[Path]) -> list[dict[str, str]]:
    """Per ``--episodes-csv`` file, ``{old: new}`` of the ``--rename FILE:OLD=NEW`` values (FILE
    the same path as given there, ``./`` and the like aside)."""
    out: list[dict[str, str]] = [{} for _ in files]
    for spec in specs:
        file, sep, pair = spec.rpartition(":")
        old, eq, new = pair.partition("=")
        matches = [i for i, f in enumerate(files) if sep and Path(file) == f]
        if not eq or not old or not new or not matches:
            parser.error(f"argument --rename: {spec!r} is not FILE:OLD=NEW with FILE one of "
                         f"--episodes-csv {[str(f) for f in files]}")
        for i in matches:
            out[i][old] = new
    return out


def main(argv=None) -> dict:
    parser = build_parser()
    args = parser.parse_args(argv)
    for path in args.episodes_csv:
        if not path.is_file():
            parser.error(f"argument --episodes-csv: {str(path)!r} is not a file")
    renames = _renames(parser, args.rename, args.episodes_csv)
    tables = []
    for path, rename in zip(args.episodes_csv, renames):
        table = read_rows(path)
        labels = {r["policy"] for r in table}
        for old in rename:
            if old not in labels:
                parser.error(f"argument --rename: policy {old!r} is not in {str(path)!r} "
                             f"(it has {sorted(labels)})")
        for r in table:
            r["policy"] = rename.get(r["policy"], r["policy"])
        tables.append(table)
    rows = [r for t in tables for r in t]
    conditions = args.conditions or [c for c in (*CONDITION_NAMES, *EXTRA_CONDITIONS)
                                     if any(r["condition"] == c for r in rows)]
    rows = [r for r in rows if r["condition"] in conditions]
    policies = args.policy or list(dict.fromkeys(r["policy"] for r in rows))
    for policy in policies:  # a policy may miss a condition (absent from its section)
        if not any(r["policy"] == policy for r in rows):
            parser.error(f"argument --policy: {policy!r} has no rows on conditions "
                         f"{conditions} in the given files")
    tables = [[r for r in t if r["policy"] in policies and r["condition"] in conditions]
              for t in tables]
    rows = merge(tables, [str(p) for p in args.episodes_csv])
    seeds = sorted({r["seed"] for r in rows})
    summary = evaluate.summarize(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    evaluate.write_csv(rows, args.out / "episodes.csv")
    command = "python -m train.report " + " ".join(
        str(a) for a in (argv if argv is not None else sys.argv[1:]))
    sources = ", ".join(f"`{p}`" for p in args.episodes_csv)
    recorded = _recorded_trajectories(args.episodes_csv, renames, policies)
    figures = ("trajectories_nominal.png",) * bool(recorded) + ("success_and_error.png",)
    evaluate.write_report(summary, policies, conditions, seeds, args.out / "report.md",
                          f"Merged from {sources} by `{command}`.", figures=figures)
    if recorded:
        evaluate.plot_trajectories(recorded, policies, args.out)
    evaluate.plot_success_and_error(summary, policies, conditions, args.out)
    print(f"{counted(len(policies), 'policy', 'policies')} x "
          f"{counted(len(conditions), 'condition')} x {counted(len(seeds), 'episode')}; "
          f"report: {args.out / 'report.md'}")
    return summary


if __name__ == "__main__":
    main()
