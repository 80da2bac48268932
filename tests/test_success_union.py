"""train.studies.success_union: the union of several policies' successes against a reference."""

from __future__ import annotations

import pytest

from train.studies.success_union import success_union


def _rows(policy, successes, condition="hard"):
    return [{"policy": policy, "condition": condition, "seed": s, "success": ok}
            for s, ok in enumerate(successes)]


def test_union_and_seeds_won_outside_the_reference():
    rows = (_rows("a_s1", [1, 0, 0, 0]) + _rows("a_s2", [0, 1, 0, 0]) + _rows("b", [0, 0, 1, 0])
            + _rows("planner", [1, 0, 0, 1]) + _rows("a_s1", [1, 1, 1, 1], "held-out"))
    out = success_union(rows, "hard", ["a_*"], "planner")
    assert out == {"policies": ["a_s1", "a_s2"], "seeds": 4, "union": 0.5, "reference": 0.5,
                   "outside_reference": 1}
    assert success_union(rows, "hard", ["a_*", "b"], "planner")["union"] == 0.75
    with pytest.raises(ValueError, match="no policy on condition 'hard' matches"):
        success_union(rows, "hard", ["c*"], "planner")
    with pytest.raises(ValueError, match="--reference: 'nope'"):
        success_union(rows, "hard", ["a_*"], "nope")
