"""rover_env.progress's bars (on only with the flag and a terminal), and train.evaluate's jobs
coming back in any order but written in the order of the jobs."""

from __future__ import annotations

import io
import sys

import pytest

from rover_env import progress as common
from train import evaluate


class _Stream(io.StringIO):
    def __init__(self, tty: bool) -> None:
        super().__init__()
        self._tty = tty

    def isatty(self) -> bool:
        return self._tty


def test_a_bar_needs_the_flag_and_a_terminal():
    assert common.progress_enabled(True, _Stream(tty=True))
    assert not common.progress_enabled(False, _Stream(tty=True))
    assert not common.progress_enabled(True, _Stream(tty=False))
    closed = io.StringIO()
    closed.close()  # isatty() raises ValueError
    assert not common.progress_enabled(True, closed)
    assert not common.progress_enabled(True, object())  # no isatty at all


def test_the_flag_defaults_to_on_and_turns_off():
    import argparse

    parser = argparse.ArgumentParser()
    common.add_progress_bar_flag(parser)
    assert parser.parse_args([]).progress_bar is True
    assert parser.parse_args(["--no-progress-bar"]).progress_bar is False


def test_a_disabled_bar_draws_nothing_and_still_iterates_and_counts():
    bar = common.progress_bar([1, 2, 3], enabled=False)
    assert list(bar) == [1, 2, 3]
    with common.progress_bar(total=5, enabled=False) as bar:
        bar.update(2)
        bar.set_description("x")
        assert bar.n == 2


def test_an_enabled_bar_counts_to_its_total():
    out = io.StringIO()
    with common.progress_bar(total=4, desc="stage", unit="episode", file=out) as bar:
        bar.update(3)
        bar.update(1)
        assert bar.n == 4
    assert "stage" in out.getvalue() and "4/4" in out.getvalue()


def _screen(written: str) -> list[str]:
    """The lines a terminal shows for ``written``: a carriage return moves to the line's start,
    text overwrites what is there (tqdm's single-bar output: text, ``\\r``, ``\\n``)."""
    lines, col = [[]], 0
    for char in written:
        if char == "\r":
            col = 0
        elif char == "\n":
            lines.append([])
            col = 0
        else:
            line = lines[-1]
            line[col:col + 1] = [char]
            col += 1
    return ["".join(line).rstrip() for line in lines]


def test_lines_printed_and_logged_beside_a_bar_land_above_it(monkeypatch):
    """A terminal where stdout, the log and the bar share one screen: a print() and a log line
    while the bar is drawn each get a line of their own above the bar, not the bar's line."""
    import logging

    terminal = _Stream(tty=True)
    monkeypatch.setattr("sys.stdout", terminal)
    handler = logging.StreamHandler(terminal)
    handler.setFormatter(logging.Formatter("%(message)s"))
    root = logging.getLogger()
    monkeypatch.setattr(root, "handlers", [handler])
    monkeypatch.setattr(root, "level", logging.INFO)
    with common.progress_bar(total=3, desc="demo", unit="stage", file=terminal, ncols=60,
                             dynamic_ncols=False, mininterval=0) as bar:
        print("results/curves/curves.csv")
        bar.update(1)
        logging.getLogger("rover_env.test").info("a log line")
        bar.update(2)
        assert sys.stdout is not terminal and handler.stream is not terminal
    assert sys.stdout is terminal and handler.stream is terminal  # restored at the close
    screen = [line for line in _screen(terminal.getvalue()) if line]
    assert screen[:2] == ["results/curves/curves.csv", "a log line"]
    assert len(screen) == 3 and screen[2].startswith("demo: 100%") and "3/3" in screen[2]


def test_one_bar_per_key():
    out = io.StringIO()
    with common.ProgressBars({"nominal": 4, "hard": 2}, unit="episode", file=out) as bars:
        bars.update("hard", 2)
        bars.update("nominal", 1)
        assert (bars.done("nominal"), bars.done("hard")) == (1, 2)
    text = out.getvalue()
    assert "hard" in text and "2/2" in text and "1/4" in text
    with common.ProgressBars({"a": 1}, enabled=False) as bars:
        bars.update("a")
        assert bars.done("a") == 1


@pytest.mark.parametrize("workers", [1, 2])
def test_evaluate_jobs_come_back_in_job_order_and_each_is_reported(workers):
    """The long job first: with 2 workers the short ones finish before it (imap_unordered), and
    the rows are still those of the jobs in order; on_done sees every job once."""
    jobs = evaluate.make_jobs(["paper_A_12rpm"], ["nominal", "hard"], [3, 4, 5], 3)
    jobs = [jobs[0], *evaluate.make_jobs(["closed_loop"], ["hard"], [0], 1, {"max_episode_steps": 5})]
    seen = []
    results = evaluate.run_jobs(jobs, "local", workers,
                                on_done=lambda job, rows: seen.append((job[1], len(rows))))
    assert [[(r["policy"], r["condition"], r["seed"]) for r in rs] for rs in results] == [
        [("paper_A_12rpm", "nominal", s) for s in (3, 4, 5)], [("closed_loop", "hard", 0)]]
    assert sorted(seen) == [("hard", 1), ("nominal", 3)]
    assert results == evaluate.run_jobs(jobs, "local", 1)


def test_demo_runs_its_stages_in_order_and_passes_the_flag_on(monkeypatch, tmp_path, capsys):
    """train.demo's stages (stubbed: the real ones take minutes) get their folders in order, and
    the evaluation gets --no-progress-bar when the demo draws none (stdout is not a terminal)."""
    from train import demo

    calls = []
    monkeypatch.setattr(demo.curves, "main", lambda argv: calls.append(("curves", argv)))
    monkeypatch.setattr(demo.reproduce_paper, "main", lambda argv: calls.append(("paper", argv)))
    monkeypatch.setattr(demo.evaluate, "main", lambda argv: calls.append(("evaluation", argv)))
    demo.main(["--out", str(tmp_path), "--episodes", "3"])
    assert [name for name, _ in calls] == ["curves", "paper", "evaluation"]
    for (name, argv), (_, folder) in zip(calls, demo.STAGES, strict=True):
        assert argv[argv.index("--out") + 1] == str(tmp_path.resolve() / folder), name
    evaluation = calls[-1][1]
    assert "--no-progress-bar" in evaluation and evaluation[evaluation.index("--episodes") + 1] == "3"
    assert f"results written to {tmp_path.resolve()}" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        demo.main(["--episodes", "0"])


def test_evaluate_draws_one_bar_per_condition_when_enabled(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(evaluate, "progress_enabled", lambda flag: flag)  # as on a terminal
    evaluate.main(["--policy", "paper_A_12rpm", "closed_loop", "--conditions", "nominal", "hard",
                   "--episodes", "1", "--workers", "1", "--out", str(tmp_path / "on")])
    err = capsys.readouterr().err
    assert "nominal" in err and "hard" in err and "2/2" in err  # 2 policies x 1 episode each
    evaluate.main(["--policy", "paper_A_12rpm", "--conditions", "nominal", "--episodes", "1",
                   "--workers", "1", "--out", str(tmp_path / "off"), "--no-progress-bar"])
    out = capsys.readouterr()
    assert "episode" not in out.err
    # counts in the singular for one (not "1 policies x 1 conditions x 1 episodes")
    assert "evaluated 1 policy x 1 condition x 1 episode in " in out.out
    assert (tmp_path / "off" / "report.md").read_text().count("1 episode per policy") == 1


def test_no_tqdm_means_no_bar(monkeypatch):
    """A plain env install has no tqdm: the bar is a no-op with tqdm's methods."""
    import sys

    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    with common.progress_bar(total=3, enabled=True) as bar:
        bar.update(2)
        assert bar.n == 2 and type(bar).__name__ == "_NoBar"
