"""rover_env.cli: the usage line's name and the counts of the commands' messages."""

from __future__ import annotations

import pytest

from rover_env.cli import command_prog, counted


@pytest.mark.parametrize(("argv0", "prog"), [
    ("/venv/bin/rover-evaluate", "rover-evaluate"),
    ("/repo/train/evaluate.py", "python -m train.evaluate"),
    ("-c", "python -m train.evaluate"),
    ("", "python -m train.evaluate"),
])
def test_the_usage_line_names_the_console_script_only_when_run_as_one(monkeypatch, argv0, prog):
    monkeypatch.setattr("sys.argv", [argv0])
    assert command_prog("train.evaluate") == prog


def test_counts_are_singular_for_one():
    assert counted(1, "episode") == "1 episode"
    assert counted(0, "episode") == "0 episodes"
    assert counted(20, "episode") == "20 episodes"
    assert counted(1, "policy", "policies") == "1 policy"
    assert counted(2, "policy", "policies") == "2 policies"


def test_every_command_line_names_itself_through_command_prog():
    """One rule for every usage line: each ``ArgumentParser`` of the packages is given
    ``prog=command_prog(...)`` (argparse's own default is the file name, ``curves.py``)."""
    import ast
    from pathlib import Path

    repo = Path(__file__).resolve().parent.parent
    bare = []
    for package in ("rover_env", "agents", "train"):
        for path in sorted((repo / package).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                        and node.func.attr == "ArgumentParser"):
                    prog = next((ast.unparse(k.value) for k in node.keywords
                                 if k.arg == "prog"), "")
                    if "command_prog(" not in prog:
                        bare.append(f"{path.relative_to(repo)}:{node.lineno}")
    assert bare == []
