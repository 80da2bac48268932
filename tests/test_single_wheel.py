"""The measured single-wheel trials (rover_env/terramechanics/single_wheel.py): the loader against
the source .mat values, the 90 deg limit, selections, predictions and a calibration on a subset."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.terramechanics import CONTACT_MODELS, SOIL_PRESETS, ContactModel
from rover_env.terramechanics.forces import MAX_SLIP_ANGLE_RAD, contact_forces
from rover_env.terramechanics.single_wheel import (
    CMU_SAND,
    DATASETS,
    SOIL_FIT_BOUNDS,
    SingleWheelTests,
    calibrate,
    load_tests,
    predict,
    score,
    slip_state,
)

#: Trials as the source files hold them (robomechanics/3d-terramechanics@55a6e92,
#: raw-data-processing/all_*_data.mat, read with scipy.io.loadmat): wheel, index in the file,
#: beta [deg], avg_Fx, avg_Fy, avg_Fz [N], avg_Z [mm], avg_Vry, avg_Vx [mm/s].
MAT_TRIALS = [
    ("cmu_k10_smooth", 0, 30.0, 17.248297978862333, 25.57829244652989, -20.32370179853434,
     -38.65085983276367, 3.002235294117647, 9.99229411764706),
    ("cmu_k10_smooth", 188, 90.0, 43.27163163992876, -9.964718518242588, -16.637169369671344,
     -66.88516235351562, 12.987449856733521, 9.986160458452721),
    ("cmu_k10_grouser", 0, 0.0, -0.019140643367683077, 41.03595839681066, -20.557306973730434,
     -49.98387145996094, 0.0, 9.990812807881774),
    ("cmu_k10_grouser", 100, 60.0, 33.752218184698975, 21.56601674230782, -20.288153769678146,
     -44.030025482177734, 2.9780397727272727, 9.993522727272726),
]


@pytest.fixture(scope="module")
def smooth():
    return load_tests("cmu_k10_smooth")


@pytest.mark.parametrize("trial", MAT_TRIALS, ids=lambda t: f"{t[0]}-{t[1]}")
def test_the_loader_maps_the_source_values_into_rover_envs_frame(trial):
    name, _, beta_deg, fx, fy, fz, z_mm, vry, vx = trial
    tests = load_tests(name)
    row = int(np.argmin(np.abs(tests.load_n - (-fz))))  # the loads are distinct to 1e-9
    assert tests.load_n[row] == pytest.approx(-fz, rel=1e-8)
    assert tests.slip_angle_rad[row] == pytest.approx(math.radians(beta_deg))
    assert tests.drawbar_pull_n[row] == pytest.approx(-fy, rel=1e-8)
    assert tests.side_force_n[row] == pytest.approx(-fx, rel=1e-8)  # mirrored: against +y
    assert tests.sinkage_m[row] == pytest.approx(-z_mm / 1000.0, rel=1e-8)
    assert tests.rim_speed_m_s[row] == pytest.approx(vry / 1000.0, rel=1e-8, abs=1e-12)
    assert tests.travel_speed_m_s[row] == pytest.approx(vx / 1000.0, rel=1e-8)


@pytest.mark.parametrize("name", sorted(DATASETS))
def test_each_wheel_has_its_189_trials_in_rover_envs_signs(name):
    tests = load_tests(name)
    deg = tests.slip_angle_deg
    assert len(tests) == 189 and tests.wheel == DATASETS[name][1]
    assert sorted(set(deg.tolist())) == [0, 15, 30, 45, 60, 75, 90]
    assert all(np.sum(deg == d) == 27 for d in set(deg.tolist()))
    assert sorted(set(tests.repeat.tolist())) == [0, 1, 2]
    assert np.all(tests.load_n > 0) and np.all(tests.sinkage_m > 0)
    # sliding towards +y at beta >= 30 deg, the soil pushes the wheel back towards -y
    assert np.all(tests.side_force_n[deg >= 30] < 0)
    # a locked wheel (rim speed 0) is held back; the fastest wheel at 0 deg is pushed ahead
    zero = deg == 0
    assert np.all(tests.drawbar_pull_n[zero & (tests.rim_speed_m_s < 1e-4)] < 0)
    assert np.all(tests.drawbar_pull_n[zero & (tests.slip_ratio > 0.8)] > 0)
    assert np.all((tests.slip_ratio >= -1) & (tests.slip_ratio <= 1))


def test_slip_state_keeps_the_lateral_slip_limit_at_90_deg():
    rim, travel = 0.05, 0.01
    s, beta, lateral = slip_state(rim, travel, math.pi / 2)
    assert beta == MAX_SLIP_ANGLE_RAD and lateral == pytest.approx(travel / rim, rel=1e-5)
    # (1 - s) tan(beta) of the capped state is v_y / (r omega), not 0 x infinity
    assert (1 - s) * math.tan(beta) == pytest.approx(travel / rim, rel=1e-5)
    # continuous towards 90 deg: the slip state and the model's side force
    angles = np.radians([89.0, 89.5, 89.9, 90.0])
    s_a, b_a, lat_a = slip_state(rim, travel, angles)
    assert np.all(np.diff(lat_a) >= -1e-12) and lat_a[-1] - lat_a[-2] < 1e-4
    f = contact_forces(CMU_SAND, DATASETS["cmu_k10_smooth"][1], 0.02, s_a, b_a,
                       model=CONTACT_MODELS["calibrated_cmu"])
    assert np.all(np.isfinite(f.side_force_n))
    assert abs(f.side_force_n[-1] - f.side_force_n[-2]) < 0.01 * abs(f.side_force_n[-1])
    # the limit carries the lateral shear that eq. 1 on v_x = 0 (s = 1) loses
    naive = contact_forces(CMU_SAND, DATASETS["cmu_k10_smooth"][1], 0.02, 1.0, b_a[-1],
                           model=CONTACT_MODELS["calibrated_cmu"])
    assert abs(f.side_force_n[-1]) > 1.05 * abs(naive.side_force_n)  # + the lateral shear
    # a locked wheel sliding sideways: all of it is slip, lateral slip v_y / v_x is large
    s0, _, lat0 = slip_state(0.0, travel, np.radians(60.0))
    assert s0 == -1.0 and lat0 == pytest.approx(math.tan(math.radians(60.0)))


def test_selection_by_mask_and_index(smooth):
    deg = smooth.slip_angle_deg
    by_mask = smooth[deg == 45]
    by_index = smooth[np.flatnonzero(deg == 45)]
    assert isinstance(by_mask, SingleWheelTests) and len(by_mask) == 27
    for field in ("slip_ratio", "slip_angle_rad", "load_n", "drawbar_pull_n", "side_force_n",
                  "sinkage_m"):
        assert np.array_equal(getattr(by_mask, field), getattr(by_index, field))
    assert np.array_equal(by_mask.repeat, smooth.repeat[deg == 45])
    assert by_mask.wheel == smooth.wheel and by_mask.name == smooth.name
    with pytest.raises(ValueError, match=r"boolean mask must have shape \(189,\)"):
        smooth[np.ones(5, bool)]
    with pytest.raises(ValueError, match="index out of range for 189 trials"):
        smooth[np.array([0, 189])]
    with pytest.raises(ValueError, match="boolean mask or an index array"):
        smooth[np.array([0.5])]
    assert len(smooth[[]]) == 0 and len(smooth[:3]) == 3


def test_bad_input_is_a_clear_value_error(smooth):
    with pytest.raises(ValueError, match="name='cmu_k10_tracked' is invalid: must be one of"):
        load_tests("cmu_k10_tracked")
    empty = smooth[np.zeros(len(smooth), bool)]
    with pytest.raises(ValueError, match="no trials"):
        predict(empty, CMU_SAND)
    with pytest.raises(ValueError, match="no trials"):
        calibrate(empty)
    arrays = {f: np.asarray(getattr(smooth[:3], f)) for f in (
        "slip_ratio", "slip_angle_rad", "load_n", "drawbar_pull_n", "side_force_n", "sinkage_m",
        "rim_speed_m_s", "travel_speed_m_s", "load_std_n", "drawbar_pull_std_n",
        "side_force_std_n", "sinkage_std_m")}
    arrays["side_force_n"] = np.array([1.0, np.nan, 2.0])
    with pytest.raises(ValueError, match="side_force_n must be finite, got nan"):
        SingleWheelTests(wheel=smooth.wheel, **arrays)
    with pytest.raises(ValueError, match="sinkage_weight=nan is invalid"):
        calibrate(smooth[:3], sinkage_weight=float("nan"))
    with pytest.raises(ValueError, match=r"bounds\['n'\]=1.0 is invalid: must be a pair"):
        calibrate(smooth[:3], bounds={"n": 1.0})
    with pytest.raises(ValueError, match=r"bounds\['plate_pressure_pa'\]=\(0, 100000.0\) is "
                                         "invalid: must be finite, low < high, low > 0"):
        calibrate(smooth[:3], bounds={"plate_pressure_pa": (0, 1e5)})
    with pytest.raises(ValueError, match=r"unknown field\(s\) \['k_c'\]"):
        calibrate(smooth[:3], bounds={"k_c": (0, 1)})


def test_a_load_the_wheel_cannot_carry_is_an_outcome_not_an_exception(smooth):
    soft = SOIL_PRESETS["snow_us"]
    p = predict(smooth[smooth.slip_angle_deg == 0], soft)
    assert not np.all(p.carried)
    heavy = ~p.carried
    assert np.all(p.sinkage_m[heavy] == smooth.wheel.radius_m)
    assert np.all(np.isfinite(p.drawbar_pull_n) & np.isfinite(p.side_force_n))
    assert np.all(p.vertical_force_n[heavy] < smooth[smooth.slip_angle_deg == 0].load_n[heavy])


def test_the_paper_model_as_a_new_user_runs_it(smooth):
    """The paper's model with the authors' soil, scored as the authors score theirs: the
    longitudinal error is about a third of the load, the lateral error grows with the slip
    angle (the measured figures of docs/experiments/single_wheel_data.md)."""
    deg = smooth.slip_angle_deg
    p = predict(smooth, CMU_SAND)
    assert np.all(p.carried)
    sc = score(smooth, p)
    assert 0.25 < sc.drawbar_pull < 0.40
    lateral = [score(smooth[deg == d], predict(smooth[deg == d], CMU_SAND)).side_force
               for d in (0, 30, 60, 90)]
    assert lateral == sorted(lateral) and lateral[0] < 0.1 and lateral[-1] > 1.0


def test_calibration_on_a_small_subset_fits_it_inside_the_bounds(smooth):
    deg = smooth.slip_angle_deg
    subset = smooth[((deg == 0) | (deg == 45)) & (smooth.repeat == 0)]  # 18 trials
    model = ContactModel(lateral_displacement="slip_velocity", skid_bulldozing=1.0)
    before = score(subset, predict(subset, CMU_SAND, model))
    cal = calibrate(subset, model, max_evaluations=300)
    assert cal.trials == 18
    after = cal.train_score
    assert after.drawbar_pull + after.side_force < 0.6 * (before.drawbar_pull + before.side_force)
    assert cal.soil.density_kg_m3 == CMU_SAND.density_kg_m3 and cal.soil.k_c == 0.0
    for name, (low, high) in SOIL_FIT_BOUNDS.items():
        if name != "plate_pressure_pa":
            assert low - 1e-9 <= getattr(cal.soil, name) <= high + 1e-9, name
    assert abs(math.degrees(cal.soil.friction_angle_rad) - 29.0) <= 5.0 + 1e-9
    assert cal.model.lateral_displacement == "slip_velocity"  # structure kept, weight fitted
    assert 0.0 <= cal.model.skid_bulldozing <= 5.0
    again = calibrate(subset, model, max_evaluations=300)
    assert again.soil == cal.soil and again.model == cal.model  # deterministic


def test_the_calibrated_presets_are_the_calibration_of_the_trials(smooth):
    """``cmu_sand_calibrated`` and ``calibrated_cmu`` are what calibrate gives on the smooth
    wheel's trials of 0-75 deg (to the 4 digits they are written with) and score as it does."""
    from train.studies.single_wheel import ALL_OPTIONS

    fitted = smooth[smooth.slip_angle_deg <= 75]
    cal = calibrate(fitted, ALL_OPTIONS)
    soil, model = SOIL_PRESETS["cmu_sand_calibrated"], CONTACT_MODELS["calibrated_cmu"]
    for name in ("cohesion_pa", "friction_angle_rad", "k_phi", "n", "a0", "a1", "k_x_m", "k_y_m",
                 "n1"):  # written to 4 digits: 5e-4 relative, and a margin for other CPUs
        assert getattr(soil, name) == pytest.approx(getattr(cal.soil, name), rel=2e-3), name
    assert soil.sinkage_ratio == pytest.approx(cal.soil.sinkage_ratio, abs=1e-3)
    for name in ("skid_bulldozing", "skid_sinkage", "slip_angle_sinkage"):
        assert getattr(model, name) == pytest.approx(getattr(cal.model, name), rel=2e-3), name
    preset = score(fitted, predict(fitted, soil, model))
    assert preset.drawbar_pull == pytest.approx(cal.train_score.drawbar_pull, abs=2e-3)
    assert preset.side_force == pytest.approx(cal.train_score.side_force, abs=2e-3)
    assert preset.sinkage == pytest.approx(cal.train_score.sinkage, abs=2e-3)
