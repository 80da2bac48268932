"""Evaluation statistics against hand-checked values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from train import stats


def test_wilson_interval():
    rate, lo, hi = stats.wilson([1] * 7 + [0] * 13)
    assert rate == 0.35
    assert (lo, hi) == pytest.approx((0.1812, 0.5671), abs=1e-4)  # Wilson, 95%
    rate, lo, hi = stats.wilson([0] * 20)
    assert rate == 0.0 and lo == 0.0 and hi == pytest.approx(0.1611, abs=1e-4)  # not empty
    rate, lo, hi = stats.wilson([1] * 20)
    assert hi == 1.0 and lo == pytest.approx(0.8389, abs=1e-4)
    assert all(math.isnan(v) for v in stats.wilson([]))


def test_exact_mcnemar_is_the_binomial_test_on_discordant_pairs():
    # the audit's held-out case: 7 episodes won by one policy, none by the other
    a = np.array([1] * 7 + [1] * 50 + [0] * 43)
    b = np.array([0] * 7 + [1] * 50 + [0] * 43)
    a_only, b_only, p = stats.mcnemar_exact(a, b)
    assert (a_only, b_only) == (7, 0)
    assert p == pytest.approx(2 * 0.5**7)  # 0.0156
    assert stats.mcnemar_exact(a, a) == (0, 0, 1.0)
    with pytest.raises(ValueError, match="same shape"):
        stats.mcnemar_exact(a, b[:5])


def test_paired_differences():
    a = np.array([1, 1, 1, 0, 1, 0, 1, 1, 0, 1])
    b = np.array([1, 0, 1, 0, 0, 0, 1, 0, 0, 1])
    d, lo, hi = stats.paired_rate_difference(a, b)
    assert d == pytest.approx(0.3) and lo < d < hi and lo >= 0.0
    assert stats.paired_rate_difference(a, a) == (0.0, 0.0, 0.0)
    rng = np.random.default_rng(0)
    x = rng.normal(size=50)
    d, lo, hi = stats.paired_mean_difference(x + 1.0, x)
    assert (d, lo, hi) == pytest.approx((1.0, 1.0, 1.0))
    y = x + rng.normal(0.5, 0.1, 50)
    d, lo, hi = stats.paired_mean_difference(y, x)
    assert lo < 0.5 < hi and hi - lo < 0.1
    assert math.isnan(stats.paired_mean_difference([1.0], [0.0])[1])


def test_report_pairs_each_policy_with_the_best_baseline():
    from train import evaluate

    def row(policy, seed, success, margin):
        return {"policy": policy, "condition": "hard", "seed": seed, "success": success,
                "termination_reason": "goal_reached" if success else "slid_downhill",
                "traction_margin": margin, "slope_deg": 10.0, "time_s": 20.0 + seed,
                "cross_track_error_m": 0.1, "energy_j": 500.0, "mean_slip_ratio": 0.2,
                "max_sinkage_m": 0.03}

    # the learned policy wins 7 episodes the controller loses and loses none
    rows = ([row("closed_loop", s, int(s < 10), 2.2) for s in range(20)]
            + [row("best_fixed_12rpm", s, int(s < 4), 2.2) for s in range(20)]
            + [row("learned", s, int(s < 17), 2.2) for s in range(20)])
    summary = evaluate.summarize(rows)
    assert evaluate.best_baseline(summary, "hard", ["learned", "closed_loop",
                                                    "best_fixed_12rpm"]) == "closed_loop"
    c = evaluate.paired_comparison(summary, "learned", "closed_loop", "hard")
    assert (c["won"], c["lost"], c["both_finished"]) == (7, 0, 10)
    assert c["mcnemar_p"] == pytest.approx(2 * 0.5**7)
    assert c["success_difference"][0] == pytest.approx(0.35)
    lines = "\n".join(evaluate.report_lines(summary, ["learned", "closed_loop",
                                                      "best_fixed_12rpm"], "hard"))
    assert "| learned | +0.35 [" in lines and "| 7 / 0 | 0.0156 |" in lines
    assert "2-2.5" in lines


def test_learning_curve_plot(tmp_path):
    from train import plot_learning_curves

    run = tmp_path / "run"
    run.mkdir()
    successes = np.array([[0] * 10, [1] * 3 + [0] * 7, [1] * 10])
    np.savez(run / "evaluations.npz", timesteps=np.array([10, 20, 30]),
             results=np.zeros((3, 10)), ep_lengths=np.ones((3, 10)), successes=successes)
    rows = plot_learning_curves.main([str(run), "--out", str(tmp_path / "lc.png")])
    assert rows == [("run", 10, 0.0), ("run", 20, 0.3), ("run", 30, 1.0)]
    assert (tmp_path / "lc.png").stat().st_size > 5000
    np.savez(run / "evaluations.npz", timesteps=np.array([10]), results=np.zeros((1, 2)))
    with pytest.raises(ValueError, match="no success log"):
        plot_learning_curves.main([str(run), "--out", str(tmp_path / "lc.png")])


def test_paired_success_pairs_on_common_seeds_and_checks_them():
    a = {0: 1, 1: 1, 2: 0, 3: 1, 9: 1}
    b = {0: 0, 1: 1, 2: 1, 3: 0}
    c = stats.paired_success(a, b)
    assert c["seeds"] == [0, 1, 2, 3]
    assert (c["won"], c["lost"]) == (2, 1)
    assert c["difference"][0] == pytest.approx(0.25)
    assert c["a_success"][0] == pytest.approx(0.75) and c["b_success"][0] == pytest.approx(0.5)
    assert c["p"] == pytest.approx(stats.mcnemar_exact([1, 1, 0, 1], [0, 1, 1, 0])[2])
    with pytest.raises(ValueError, match="1 differ"):
        stats.paired_success(a, b, same_seeds=True)
    with pytest.raises(ValueError, match="no seed in common"):
        stats.paired_success({0: 1}, {1: 1})
