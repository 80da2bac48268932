"""The analysis tools of issue 10 and 11: seed-mean learning curves, the behaviour figure,
training throughput."""

from __future__ import annotations

import numpy as np
import pytest


def _fake_run(path, steps, successes):
    path.mkdir()
    np.savez(path / "evaluations.npz", timesteps=np.array(steps),
             successes=np.array(successes, dtype=float))
    return path


def test_learning_curve_mean_over_seeds(tmp_path):
    from train import plot_learning_curves

    a = _fake_run(tmp_path / "s1", [10, 20, 30], [[0, 0], [1, 0], [1, 1]])
    b = _fake_run(tmp_path / "s2", [10, 20], [[1, 0], [1, 1]])
    rows = plot_learning_curves.main([str(a), str(b), "--mean", "cfg",
                                      "--out", str(tmp_path / "lc.png")])
    # only the steps both runs reached; mean of the per-run rates
    assert rows == [("cfg", 10, 0.25), ("cfg", 20, 0.75)]
    assert (tmp_path / "lc.png").stat().st_size > 5_000
    c = _fake_run(tmp_path / "s3", [40], [[1, 1]])
    with pytest.raises(ValueError, match="no evaluation step common"):
        plot_learning_curves.main([str(a), str(c), "--mean", "cfg",
                                   "--out", str(tmp_path / "x.png")])


def test_behaviour_traces_and_figure(tmp_path):
    from train import behaviour

    traces = behaviour.main(["--policy", "closed_loop", "paper_A_12rpm", "--condition",
                             "nominal", "--seed", "0", "--out", str(tmp_path / "b.png")])
    ctrl, fixed = traces["closed_loop"], traces["paper_A_12rpm"]
    assert ctrl["success"] and ctrl["termination_reason"] == "goal_reached"
    # the closed loop steers, a fixed angle does not
    assert np.ptp(ctrl["front_steer_deg"]) > 1.0
    assert np.ptp(fixed["front_steer_deg"]) < 1e-9
    assert np.all(np.diff(ctrl["t_s"]) > 0)
    assert (tmp_path / "b.png").stat().st_size > 20_000
    # the same episode twice: the same trace
    again = behaviour.trace("closed_loop", "nominal", 0)
    np.testing.assert_array_equal(again["y_rel_m"], ctrl["y_rel_m"])


def test_behaviour_rejects_bad_arguments(tmp_path):
    from train import behaviour

    with pytest.raises(SystemExit):
        behaviour.main(["--policy", "closed_loop", "--condition", "mars",
                        "--out", str(tmp_path / "b.png")])
    with pytest.raises(SystemExit):
        behaviour.main(["--policy", "closed_loop", "--find", "0", "3",
                        "--out", str(tmp_path / "b.png")])


def test_throughput_counts_steps():
    from train import throughput

    rate = throughput.steps_per_s(1, 256)
    assert np.isfinite(rate) and rate > 0
