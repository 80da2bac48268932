"""train.studies.ruts_effect: the paired with/without-ruts table from two episodes.csv files."""

from __future__ import annotations

import csv

import pytest

from train import evaluate
from train.studies import ruts_effect


def _write(path, outcomes):
    """outcomes: {policy: [success per seed 0..n-1]}."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(evaluate.COLUMNS)
        rest = ["goal_reached", 2.5, 10, 20, 0.1, 500, 0.2, 0.03]  # the other columns
        for policy, xs in outcomes.items():
            for seed, x in enumerate(xs):
                w.writerow([policy, "hard", seed, x, *rest])


def test_change_and_gain_over_the_controller_are_paired(tmp_path):
    off, on = tmp_path / "off.csv", tmp_path / "on.csv"
    _write(off, {"closed_loop": [1, 0, 0, 0], "shipped": [1, 1, 1, 0]})
    _write(on, {"closed_loop": [0, 0, 0, 0], "shipped": [1, 1, 0, 0]})
    table = {r["policy"]: r for r in ruts_effect.rows(str(off), str(on))}
    assert table["closed_loop"]["change"].startswith("-0.250") and "(0 / 1," in \
        table["closed_loop"]["change"]
    assert table["shipped"]["gain_without"].startswith("+0.500") and "(2 / 0," in \
        table["shipped"]["gain_without"]
    assert table["shipped"]["gain_with"].startswith("+0.500")
    assert "gain_without" not in table["closed_loop"]


def test_the_table_names_the_two_settings(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    _write(a, {"closed_loop": [1, 0, 1, 0]})
    _write(b, {"closed_loop": [1, 1, 1, 0]})
    ruts_effect.main([str(a), str(b), "--names", "1/240 s", "1/120 s"])
    header = capsys.readouterr().out.splitlines()[0]
    assert "success 1/240 s | 1/120 s | change 1/120 s - 1/240 s" in header


def test_runs_over_different_seeds_are_refused(tmp_path):
    off, on = tmp_path / "off.csv", tmp_path / "on.csv"
    _write(off, {"closed_loop": [1, 0, 0]})
    _write(on, {"closed_loop": [1, 0]})
    with pytest.raises(ValueError, match="different seeds"):
        ruts_effect.rows(str(off), str(on))


def test_teacher_pairs_rows_name_their_condition_and_pair_with_the_reference(tmp_path):
    """train.studies.teacher_pairs (the same paired statistics, against a reference policy)."""
    from train.studies import teacher_pairs

    path = tmp_path / "e.csv"
    _write(path, {"privileged_planner": [1, 1, 0, 0], "privileged_cem": [1, 0, 1, 1]})
    rows = [{**r, "seed": int(r["seed"])} for r in csv.DictReader(open(path))]
    lines = teacher_pairs.pair_lines(rows, "privileged_planner", None)
    assert len(lines) == 3
    cells = [c.strip() for c in lines[2].split("|")[1:-1]]
    assert cells[:3] == ["hard", "0-3 (4)", "privileged_cem"]
    assert cells[3].startswith("0.75") and cells[4].startswith("0.50")
    assert cells[5].startswith("+0.25") and cells[6] == "2 / 1"
