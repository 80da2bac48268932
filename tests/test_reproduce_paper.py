"""The paper's five experiments (12 rpm, 15 s, Table-1 soil): outcomes and time-step convergence.

The paper reports no yaw rotation for slope-A and slope-C; with the wheels' full wrench (the
moments of the lateral stresses) the simulation keeps both within 5 deg over the 15 s.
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


def test_slope_a_slides_downhill_without_yaw(summary):
    a = summary["slope-A"]
    assert a["y_end_m"] < -0.1  # slid downhill (measured -0.155 m)
    assert abs(a["yaw_change_deg"]) <= 5.0  # paper: no yaw rotation (measured -2.7 deg)


def test_slope_b_yaws_uphill_and_climbs_above_a(summary):
    b, a = summary["slope-B"], summary["slope-A"]
    assert b["yaw_change_deg"] > 10.0
    assert b["y_end_m"] > a["y_end_m"] and b["y_end_m"] > 0.1


def test_slope_c_crabs_uphill_without_yaw(summary):
    c = summary["slope-C"]
    assert c["y_end_m"] > 0.05  # ends uphill of its start (measured +0.154 m)
    assert abs(c["yaw_change_deg"]) <= 5.0  # paper: no yaw rotation (measured -4.3 deg)


def test_lateral_moments_are_what_removes_the_slope_yaw(monkeypatch):
    """Without the aligning and overturning moments (the wrench of round 1) slope-C yaws by
    about -10 deg: the moments, not a retuned parameter, bring it within 5 deg."""
    from rover_env import sim, wheel_contact

    def forces_without_lateral_moments(*args):
        out = wheel_contact._forces_kernel(*args)
        return (*out[:6], 0.0 * out[6], 0.0 * out[7])

    # the contact step the physics loop (rover_env.sim.SimBatch) calls
    monkeypatch.setattr(sim, "wheel_contact",
                        _interpreted_step_with(wheel_contact, forces_without_lateral_moments))
    c = rp.summarize(rp.run_case(rp.PAPER_CASES["slope-C"], duration_s=15.0))
    assert c["yaw_change_deg"] < -7.0


def _interpreted_step_with(module, kernel):
    import types

    step = module._contact_step
    return types.FunctionType(step.__code__, {**step.__globals__, "_forces_kernel": kernel})


def test_shear_moduli_sensitivity_is_monotone():
    """Stiffer shear (larger k_x: less traction at a given slip) gives more downhill yaw; the
    README table comes from the same function."""
    rows = rp.shear_modulus_sensitivity(cases=("slope-C",))
    by_k = {(r["k_x_m"], r["k_y_m"]): r["slope-C_yaw_change_deg"] for r in rows}
    for k_y in rp.K_Y_RANGE_M:
        yaws = [by_k[(k_x, k_y)] for k_x in rp.K_X_RANGE_M]
        assert yaws[0] > yaws[1] > yaws[2]
    assert all(v < 0 for v in by_k.values())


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


def test_centre_of_pressure_at_the_paper_operating_points(runs):
    """|M_align / F_y| (how far ahead of the axle the lateral stresses act) and |M_over / F_y|
    (how far below it) at every wheel state of the five runs after the start (t >= 1 s) whose
    slip angle is above 1 deg."""
    import numpy as np

    from rover_env.rover import WHEEL_NAMES
    from rover_env.terramechanics import WheelGeometry, contact_forces

    wheel = WheelGeometry(0.09, 0.11)
    for name, data in runs.items():
        late = data["t_s"] >= 1.0
        for w in WHEEL_NAMES:
            z, s, b = (data[f"{q}_{w}"][late] for q in ("sinkage_m", "slip_ratio",
                                                          "slip_angle_rad"))
            keep = np.abs(b) > np.radians(1.0)
            if not keep.any():
                continue
            f = contact_forces(rp.TABLE1, wheel, z[keep], s[keep], b[keep], 9.81)
            ahead = np.abs(f.aligning_moment_nm / f.side_force_n)
            below = np.abs(f.overturning_moment_nm / f.side_force_n)
            assert np.all((ahead >= 0.01) & (ahead <= 0.05)), (name, w, ahead.min(), ahead.max())
            assert np.all((below >= 0.06) & (below <= 0.09)), (name, w, below.min(), below.max())
            assert np.all(np.sign(f.aligning_moment_nm) == np.sign(f.side_force_n))


def test_help_states_the_envs_default_physics_step(capsys):
    from rover_env.config import EnvConfig

    with pytest.raises(SystemExit):
        rp.main(["--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    env_dt_s = EnvConfig().sim.physics_dt_s
    assert f"(default: the rover's, 1/{round(1 / env_dt_s)} s for the paper's)" in help_text
    assert rp.run_case.__defaults__[0] == env_dt_s
