"""train.report: one report from several evaluation runs' episodes.csv files."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from train import evaluate, report


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two evaluation runs sharing the controller on the same seeds (2, 3) of one condition."""
    root = tmp_path_factory.mktemp("runs")
    for name, policy in (("a", "paper_A_12rpm"), ("b", "paper_C_12rpm")):
        evaluate.main(["--policy", "closed_loop", policy, "--episodes", "2", "--first-seed", "2",
                       "--workers", "1", "--conditions", "nominal", "--out", str(root / name)])
    return root


def test_merge_keeps_one_row_per_episode_and_pairs_as_one_run(two_runs, tmp_path):
    out = tmp_path / "merged"
    summary = report.main(["--episodes-csv", str(two_runs / "a" / "episodes.csv"),
                           str(two_runs / "b" / "episodes.csv"), "--out", str(out)])
    with (out / "episodes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["policy"], r["seed"]) for r in rows] == [
        ("closed_loop", "2"), ("closed_loop", "3"), ("paper_A_12rpm", "2"),
        ("paper_A_12rpm", "3"), ("paper_C_12rpm", "2"), ("paper_C_12rpm", "3")]
    assert set(summary) == {(p, "nominal") for p in
                            ("closed_loop", "paper_A_12rpm", "paper_C_12rpm")}
    text = (out / "report.md").read_text()
    assert "Merged from" in text and "Paired with the best baseline, **closed_loop**" in text
    assert "paper_C_12rpm" in text and (out / "success_and_error.png").stat().st_size > 10_000
    a, b = (report.read_rows(two_runs / n / "episodes.csv") for n in ("a", "b"))
    assert a[:2] == b[:2]  # the controller's rows: the same in both runs
    assert report.read_rows(out / "episodes.csv") == a + b[2:]


def test_a_policy_missing_a_condition_is_left_out_of_that_section(two_runs, tmp_path):
    evaluate.main(["--policy", "closed_loop", "--episodes", "2", "--first-seed", "2",
                   "--workers", "1", "--conditions", "hard", "--out", str(tmp_path / "h")])
    summary = report.main(["--episodes-csv", str(two_runs / "a" / "episodes.csv"),
                           str(tmp_path / "h" / "episodes.csv"), "--out", str(tmp_path / "m")])
    assert ("closed_loop", "hard") in summary and ("paper_A_12rpm", "hard") not in summary
    text = (tmp_path / "m" / "report.md").read_text()
    hard = text[text.index("## hard"):]
    assert "closed_loop" in hard and "paper_A_12rpm" not in hard


def test_rename_relabels_one_file_only(two_runs, tmp_path, monkeypatch):
    a = str(two_runs / "a" / "episodes.csv")
    summary = report.main(["--episodes-csv", a, str(two_runs / "b" / "episodes.csv"),
                           "--rename", f"{a}:paper_A_12rpm=case_A", "--out", str(tmp_path)])
    assert ("case_A", "nominal") in summary and ("paper_A_12rpm", "nominal") not in summary
    assert ("paper_C_12rpm", "nominal") in summary
    (tmp_path / "rel").mkdir()
    (tmp_path / "rel" / "episodes.csv").write_text(Path(a).read_text())
    monkeypatch.chdir(tmp_path)  # FILE is matched as a path: ./rel/x is rel/x
    summary = report.main(["--episodes-csv", "rel/episodes.csv", "--rename",
                           "./rel/episodes.csv:paper_A_12rpm=case_A", "--out", "o"])
    assert ("case_A", "nominal") in summary


def test_disagreeing_rows_and_unequal_seeds_are_errors(two_runs, tmp_path):
    rows = report.read_rows(two_runs / "a" / "episodes.csv")
    changed = [dict(r) for r in rows]
    changed[0]["success"] = 1 - changed[0]["success"]
    bad = tmp_path / "bad.csv"
    evaluate.write_csv(changed, bad)
    with pytest.raises(ValueError, match="policy='closed_loop', condition='nominal', seed=2: "
                                         ".* disagree"):
        report.main(["--episodes-csv", str(two_runs / "a" / "episodes.csv"), str(bad),
                     "--out", str(tmp_path / "x")])
    short = tmp_path / "short.csv"
    evaluate.write_csv([r for r in rows if not (r["policy"] == "paper_A_12rpm"
                                                and r["seed"] == 3)], short)
    with pytest.raises(ValueError, match="paired comparisons need the same seeds"):
        report.main(["--episodes-csv", str(short), "--out", str(tmp_path / "y")])


def test_bad_inputs_name_the_flag(two_runs, tmp_path, capsys):
    with pytest.raises(SystemExit):
        report.main(["--episodes-csv", str(tmp_path / "missing.csv"), "--out", str(tmp_path)])
    assert "--episodes-csv" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        report.main(["--episodes-csv", str(two_runs / "a" / "episodes.csv"), "--policy", "nope",
                     "--out", str(tmp_path)])
    assert "--policy: 'nope' has no rows on conditions" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        report.main(["--episodes-csv", str(two_runs / "a" / "episodes.csv"), "--rename",
                     "closed_loop=x", "--out", str(tmp_path)])
    assert "is not FILE:OLD=NEW" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        report.main(["--episodes-csv", str(two_runs / "a" / "episodes.csv"), "--rename",
                     f"{two_runs / 'a' / 'episodes.csv'}:typo=x", "--out", str(tmp_path)])
    assert "policy 'typo' is not in" in capsys.readouterr().err
    bad_number = tmp_path / "bad_number.csv"
    text = (two_runs / "a" / "episodes.csv").read_text().splitlines()
    cells = text[1].split(",")
    cells[evaluate.COLUMNS.index("energy_j")] = "lots"
    bad_number.write_text("\n".join([text[0], ",".join(cells)]) + "\n")
    with pytest.raises(ValueError, match="line 2: energy_j='lots' is not a number"):
        report.main(["--episodes-csv", str(bad_number), "--out", str(tmp_path / "w")])
    not_csv = tmp_path / "other.csv"
    not_csv.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="is not a train.evaluate episodes.csv"):
        report.main(["--episodes-csv", str(not_csv), "--out", str(tmp_path / "z")])


def test_report_draws_the_trajectories_of_the_runs_it_merges(two_runs, tmp_path):
    """Each run saved its recorded nominal episodes; the merged report draws them (relabelled
    like their rows), so the figure shows the same episodes as the table."""
    a = str(two_runs / "a" / "episodes.csv")
    saved = evaluate.read_trajectories(two_runs / "a" / evaluate.TRAJECTORIES_JSON)
    assert {(r["policy"], r["seed"]) for r in saved} == {
        (p, s) for p in ("closed_loop", "paper_A_12rpm") for s in (2, 3)}
    rows = {(r["policy"], r["seed"]): r for r in report.read_rows(Path(a))}
    for r in saved:
        assert r["success"] == rows[(r["policy"], r["seed"])]["success"]
        assert len(r["trajectory"][0]) == len(r["trajectory"][1]) > 10
    report.main(["--episodes-csv", a, str(two_runs / "b" / "episodes.csv"),
                 "--rename", f"{a}:paper_A_12rpm=case_A", "--out", str(tmp_path)])
    assert "](trajectories_nominal.png)" in (tmp_path / "report.md").read_text()
    assert (tmp_path / "trajectories_nominal.png").stat().st_size > 10_000
    recorded = report._recorded_trajectories(
        [Path(a), two_runs / "b" / "episodes.csv"], [{"paper_A_12rpm": "case_A"}, {}],
        ["closed_loop", "case_A", "paper_C_12rpm"])
    assert {(r["policy"], r["seed"]) for r in recorded} == {
        (p, s) for p in ("closed_loop", "case_A", "paper_C_12rpm") for s in (2, 3)}
