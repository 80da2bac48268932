"""The paper's five experiments (12 rpm, 15 s, Table-1 soil): outcomes and time-step convergence.

Where the simulation departs from the paper (the yaw of slope-A and slope-C) the test asserts
the figure we measure and the README explains the difference.
"""

from __future__ import annotations

import csv

import pytest

from train import reproduce_paper as rp


@pytest.fixture(scope="module")
def runs():
    return {name: rp.run_case(case) for name, case in rp.PAPER_CASES.items()}


@pytest.fixture(scope="module")
def summary(runs):
    return {name: rp.summarize(data) for name, data in runs.items()}


def test_flat_turns(summary):
    a, b = summary["flat-a"], summary["flat-b"]
    assert a["yaw_change_deg"] > 20  # front +15 deg: left turn
    assert b["yaw_change_deg"] < -20  # front -30 deg: right turn...
    assert b["turn_radius_m"] < a["turn_radius_m"]  # ...with the tighter radius
    # measured radii (README); wider than the no-slip geometry (1.66 m and 0.79 m for the body
    # centre of a rover with a 0.44 m wheelbase): the wheels slip sideways, the rover understeers
    assert a["turn_radius_m"] == pytest.approx(1.91, abs=0.1)
    assert b["turn_radius_m"] == pytest.approx(1.00, abs=0.1)
    assert a["turn_radius_m"] > 1.66 and b["turn_radius_m"] > 0.79


def test_flat_speed_matches_paper(summary):
    for name in ("flat-a", "flat-b"):
        assert 0.06 <= summary[name]["mean_speed_m_s"] <= 0.10  # paper: about 0.08 m/s


def test_slope_a_slides_downhill(summary):
    a = summary["slope-A"]
    assert a["y_end_m"] < -0.15  # slid downhill
    # paper: no yaw rotation. Measured: a slow downhill yaw (README, "Where we differ")
    assert -9.0 < a["yaw_change_deg"] < 0.0


def test_slope_b_yaws_uphill_and_climbs_above_a(summary):
    b, a = summary["slope-B"], summary["slope-A"]
    assert b["yaw_change_deg"] > 10.0
    assert b["y_end_m"] > a["y_end_m"] and b["y_end_m"] > 0.1


def test_slope_c_crabs_uphill(summary):
    c = summary["slope-C"]
    assert c["y_end_m"] > 0.05  # ends uphill of its start
    # paper: no yaw rotation. Measured: about -10 deg (README, "Where we differ")
    assert -12.0 < c["yaw_change_deg"] < 0.0


def test_time_step_convergence():
    """1/480 s reproduces the 1/240 s trajectories to within 1 mm and 0.05 deg."""
    for name, gap in rp.convergence_gaps().items():
        assert gap["position_gap_mm"] < 1.0, name
        assert gap["yaw_gap_deg"] < 0.05, name


def test_cli_writes_csv_and_figures(tmp_path):
    rp.main(["--out", str(tmp_path), "--cases", "flat-a"])
    with (tmp_path / "flat-a.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0][:8]) == ("t_s", "x_m", "y_m", "z_m", "yaw_rad", "roll_rad", "pitch_rad",
                                  "speed_m_s")
    assert len(rows[0]) == 8 + 12 and len(rows) == 1 + 301
    for png in ("trajectories_flat.png", "trajectories_slope.png", "yaw_slope.png"):
        assert (tmp_path / png).stat().st_size > 10_000
