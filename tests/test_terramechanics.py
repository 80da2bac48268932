"""Wheel-soil contact model: validation, kinematics, quadrature accuracy, physics, operating point."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rover_env.terramechanics import (
    SOIL_PRESETS,
    SoilParameters,
    WheelGeometry,
    contact_forces,
    contact_forces_numpy,
    free_rolling_slip,
    reference,
    relax_slip,
    rolling_direction,
    slip_angle,
    slip_ratio,
    static_sinkage,
)
from rover_env.units import PAPER_WHEEL_SPEED_RAD_S

TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]
WHEEL = WheelGeometry(radius_m=0.09, width_m=0.11)
LOAD_N = 85.8  # 35 kg on four wheels


# ---------------------------------------------------------------- parameters
@pytest.mark.parametrize(
    "field, value",
    [
        ("cohesion_pa", -1.0),
        ("friction_angle_rad", math.radians(95)),
        ("friction_angle_rad", 0.0),
        ("n", 0.0),
        ("k_x_m", 0.0),
        ("k_y_m", -0.01),
        ("density_kg_m3", 0.0),
        ("sinkage_ratio", 1.5),
        ("a0", float("nan")),
        ("n1", -0.1),
        ("n1", 2.5),
        ("n1", 2.5 - 1e-9),  # n + n1 > 3
    ],
)
def test_soil_validation_names_field_and_value(field, value):
    with pytest.raises(ValueError, match=field) as err:
        dataclasses.replace(TABLE1, **{field: value})
    assert repr(value) in str(err.value)


@pytest.mark.parametrize("field, value", [
    ("radius_m", -0.1), ("width_m", 0.0), ("grouser_height_m", -0.01),
    ("grouser_height_m", 0.05), ("grouser_count", -1), ("grouser_count", 2.5),
    ("grouser_count", 0),  # with a grouser height: no grousers to carry it
])
def test_wheel_validation(field, value):
    kwargs = {"radius_m": 0.09, "width_m": 0.11, "grouser_height_m": 0.01,
              "grouser_count": 12, field: value}
    with pytest.raises(ValueError, match=field) as err:
        WheelGeometry(**kwargs)
    assert repr(value) in str(err.value)


def test_numpy_scalars_are_accepted_as_parameters():
    soil = dataclasses.replace(TABLE1, cohesion_pa=np.float32(800.0), n1=np.float64(0.2))
    assert type(soil.cohesion_pa) is float and soil.cohesion_pa == 800.0
    wheel = WheelGeometry(np.float32(0.09), 0.11, grouser_height_m=np.float64(0.01),
                          grouser_count=np.int64(8))
    assert type(wheel.grouser_count) is int and wheel.grouser_count == 8
    with pytest.raises(ValueError, match="n1"):
        dataclasses.replace(TABLE1, n1=True)


def test_presets():
    assert len(SOIL_PRESETS) >= 6
    t = TABLE1
    assert (t.cohesion_pa, t.k_c, t.k_phi, t.n, t.a0, t.a1) == (800.0, 1.37e3, 8.14e5, 1.0, 0.4, 0.15)
    assert math.isclose(math.degrees(t.friction_angle_rad), 37.2)
    assert 0.014 <= t.k_x_m <= 0.023 and 0.016 <= t.k_y_m <= 0.022
    assert t.sinkage_ratio == 0.0
    for soil in SOIL_PRESETS.values():
        assert isinstance(soil, SoilParameters)


# ---------------------------------------------------------------- kinematics
def test_slip_ratio_matches_eq1_in_both_branches():
    r = 0.1
    # driving: (r w - v) / (r w)
    assert slip_ratio(10.0, 0.8, r) == pytest.approx(0.2)
    # braking: (r w - v) / v
    assert slip_ratio(5.0, 1.0, r) == pytest.approx(-0.5)
    # reversing is the mirror image
    assert slip_ratio(-10.0, -0.8, r) == pytest.approx(0.2)
    assert slip_ratio(-5.0, -1.0, r) == pytest.approx(-0.5)
    # skidding against the spin saturates
    assert slip_ratio(10.0, -1.0, r) == 1.0
    assert slip_ratio(-10.0, 1.0, r) == 1.0
    assert slip_ratio(0.0, 1.0, r) == -1.0
    assert rolling_direction(-10.0, -0.8, r) == -1.0
    assert rolling_direction(0.0, 0.0, r) == 1.0


def test_slip_ratio_regularized_at_rest():
    assert slip_ratio(0.0, 0.0, 0.09) == 0.0
    # below v_eps the slip goes linearly to zero instead of jumping to +-1
    assert abs(slip_ratio(0.0, 1e-5, 0.09)) == pytest.approx(1e-2)
    rng = np.random.default_rng(0)
    w = rng.normal(scale=10.0, size=10000) * rng.choice([0.0, 1e-6, 1.0], size=10000)
    v = rng.normal(scale=1.0, size=10000) * rng.choice([0.0, 1e-6, 1.0], size=10000)
    s = slip_ratio(w, v, 0.09)
    assert s.shape == (10000,) and np.all(np.isfinite(s)) and np.all(np.abs(s) <= 1.0)


def test_slip_angle():
    assert slip_angle(1.0, 1.0) == pytest.approx(math.pi / 4)
    assert slip_angle(1.0, -0.2) == pytest.approx(math.atan(-0.2))
    assert slip_angle(0.0, 0.0) == 0.0
    assert slip_angle(-1.0, 0.5) == pytest.approx(math.atan(0.5))  # sign of v_y when reversing
    assert slip_angle(0.0, 0.3) == pytest.approx(math.atan2(0.3, 1e-3))
    b = slip_angle(np.zeros((3, 4)), np.ones(4))
    assert b.shape == (3, 4) and np.all(np.isfinite(b))


def test_relaxed_slip_converges_to_eq1_eq2_and_holds_at_rest():
    s, tb = 0.0, 0.0
    for _ in range(2000):
        s, tb = relax_slip(s, tb, 1.0, 0.072, 0.02, 0.09, 1 / 240, 0.01)
    assert s == pytest.approx(float(slip_ratio(1.0, 0.072, 0.09)), abs=1e-9)
    assert tb == pytest.approx(0.02 / 0.072, abs=1e-9)
    # a stopped wheel displaced sideways by 1 mm: tan(beta) = displacement / relaxation length
    s, tb = 0.0, 0.0
    for _ in range(10):
        s, tb = relax_slip(s, tb, 0.0, 0.0, 0.001 / (10 / 240), 0.09, 1 / 240, 0.01)
    assert tb == pytest.approx(0.001 / 0.01)


# ---------------------------------------------------------------- forces: shapes, limits, bad input
def test_zero_sinkage_gives_zero_force():
    f = contact_forces(TABLE1, WHEEL, 0.0, 0.5, 0.3)
    assert all(float(x) == 0.0 for x in f[:4])
    f = contact_forces(TABLE1, WHEEL, -0.01, 0.5, 0.3)
    assert all(float(x) == 0.0 for x in f[:4])


def test_broadcasting_shapes():
    f = contact_forces(TABLE1, WHEEL, 0.02, 0.2, 0.1)
    assert all(np.shape(x) == () for x in f)
    f4 = contact_forces(TABLE1, WHEEL, np.full(4, 0.02), 0.2, np.array([0.1, -0.1, 0.0, 0.2]))
    assert all(np.shape(x) == (4,) for x in f4)
    assert f4.drawbar_pull_n[0] == pytest.approx(float(f.drawbar_pull_n))
    fb = contact_forces(TABLE1, WHEEL, np.linspace(0.001, 0.04, 4096), 0.3, 0.1)
    assert all(np.shape(x) == (4096,) for x in fb)
    grid = contact_forces(TABLE1, WHEEL, 0.02, np.linspace(0, 1, 5)[:, None], np.zeros(3))
    assert grid.side_force_n.shape == (5, 3)


@pytest.mark.parametrize("field", ["sinkage_m", "slip_ratio", "slip_angle_rad"])
def test_non_finite_input_is_a_clear_error(field):
    args = {"sinkage_m": 0.02, "slip_ratio": 0.1, "slip_angle_rad": 0.1, field: np.array([0.1, np.nan])}
    with pytest.raises(ValueError, match=f"{field} must be finite, got nan"):
        contact_forces(TABLE1, WHEEL, **args)


def test_extreme_finite_inputs_stay_finite():
    rng = np.random.default_rng(1)
    big = 10.0 ** rng.uniform(-8, 8, size=(3, 2000)) * rng.choice([-1, 1], size=(3, 2000))
    for soil in SOIL_PRESETS.values():
        f = contact_forces(soil, WHEEL, big[0], big[1], big[2])
        for x in f:
            assert np.all(np.isfinite(x))
    f = contact_forces(TABLE1, WHEEL, 0.02, 1e300, -1e300)
    assert all(np.isfinite(x) for x in f)


@pytest.mark.parametrize("wheel", [WHEEL, reference.PADDLES], ids=["rim", "paddles"])
def test_numba_and_numpy_paths_agree(wheel):
    rng = np.random.default_rng(2)
    z = rng.uniform(0, 0.05, 500)
    s = rng.uniform(-1, 1, 500)
    b = rng.uniform(-1, 1, 500)
    for soil in SOIL_PRESETS.values():
        fast = contact_forces(soil, wheel, z, s, b)
        ref = contact_forces_numpy(soil, wheel, z, s, b)
        assert len(fast) == 8
        for a, c in zip(fast, ref):
            np.testing.assert_allclose(a, c, rtol=1e-10, atol=1e-9)


# ---------------------------------------------------------------- quadrature against adaptive quad
@pytest.mark.parametrize("name", sorted(reference.QUADRATURE_SOILS))
def test_quadrature_error_against_adaptive_quad(name):
    """Forces and the two moments within 0.5% of scipy's adaptive quad (see reference.py)."""
    worst = reference.worst_quadrature_error(reference.QUADRATURE_SOILS[name], WHEEL)
    assert worst <= 0.005, f"{name}: worst relative quadrature error {worst:.2e}"


@pytest.mark.parametrize("name", ["ishigami_lunar_simulant", "ishigami_lunar_simulant_slip_sinkage"])
def test_quadrature_error_with_paddles(name):
    worst = reference.worst_quadrature_error(reference.QUADRATURE_SOILS[name], reference.PADDLES)
    assert worst <= 0.005, f"{name}: worst relative quadrature error {worst:.2e}"


# ---------------------------------------------------------------- physics on Table-1 soil
@pytest.fixture(scope="module")
def z_static():
    return static_sinkage(TABLE1, WHEEL, LOAD_N)


def test_drawbar_pull_rises_with_slip(z_static):
    s = np.linspace(0, 0.9, 91)
    f = contact_forces(TABLE1, WHEEL, z_static, s, 0.0)
    assert np.all(np.diff(f.drawbar_pull_n) > 0)
    assert f.drawbar_pull_n[0] < 0  # compaction resistance at zero slip
    assert f.drawbar_pull_n[0] == pytest.approx(-12.0, abs=0.2)
    assert np.all(f.resisting_torque_nm > 0)


def test_braking_gives_negative_pull_and_torque(z_static):
    f = contact_forces(TABLE1, WHEEL, z_static, np.linspace(-0.9, -0.1, 9), 0.0)
    assert np.all(f.drawbar_pull_n < 0)
    # the torque changes sign at a small braking slip (about -0.13 here), not at s = 0
    assert np.all(f.resisting_torque_nm[:-2] < 0) and f.resisting_torque_nm[-1] > 0


def test_vertical_force_rises_with_sinkage():
    z = np.linspace(0.0005, 0.09, 200)
    for s in (-0.5, 0.0, 0.5):
        f = contact_forces(TABLE1, WHEEL, z, s, 0.0)
        assert np.all(np.diff(f.vertical_force_n) > 0)


def test_side_force_grows_with_slip_angle_and_is_odd(z_static):
    b = np.radians(np.linspace(0.0, 40.0, 81))
    for s in (0.0, 0.2, 0.6):
        pos = contact_forces(TABLE1, WHEEL, z_static, s, b).side_force_n
        neg = contact_forces(TABLE1, WHEEL, z_static, s, -b).side_force_n
        assert pos[0] == 0.0
        assert np.all(pos[1:] < 0) and np.all(np.diff(np.abs(pos)) > 0)
        np.testing.assert_allclose(neg, -pos, atol=1e-9)


def test_lateral_moments_vanish_at_zero_slip_angle_are_odd_and_follow_the_side_force(z_static):
    b = np.radians(np.linspace(0.0, 40.0, 81))
    for s in (-0.3, 0.0, 0.2, 0.6):
        pos = contact_forces(TABLE1, WHEEL, z_static, s, b)
        neg = contact_forces(TABLE1, WHEEL, z_static, s, -b)
        for field in ("aligning_moment_nm", "overturning_moment_nm"):
            m_pos, m_neg = getattr(pos, field), getattr(neg, field)
            assert m_pos[0] == 0.0
            np.testing.assert_allclose(m_neg, -m_pos, atol=1e-12)
            # centre of pressure ahead of and below the axle: the sign of the side force
            assert np.all(np.sign(m_pos[1:]) == np.sign(pos.side_force_n[1:]))
    # the lateral stresses act on the patch: ahead of the axle by less than r sin(theta_f),
    # below it by between r cos(theta_f) and r
    f = contact_forces(TABLE1, WHEEL, z_static, 0.2, np.radians(np.linspace(1, 40, 40)))
    ahead = f.aligning_moment_nm / f.side_force_n
    below = f.overturning_moment_nm / f.side_force_n
    r = WHEEL.radius_m
    assert np.all((ahead > 0) & (ahead < r * np.sin(f.entry_angle_rad)))
    assert np.all((below > r * np.cos(f.entry_angle_rad)) & (below < r))


def test_side_force_is_continuous_at_zero_slip_angle(z_static):
    b = np.radians(np.linspace(-1, 1, 2001))
    f_y = contact_forces(TABLE1, WHEEL, z_static, 0.2, b).side_force_n
    assert np.max(np.abs(np.diff(f_y))) < 0.05  # N per 0.001 deg: no jump


def test_static_sinkage_and_errors(z_static):
    f = contact_forces(TABLE1, WHEEL, z_static, 0.0, 0.0)
    assert float(f.vertical_force_n) == pytest.approx(LOAD_N, rel=1e-6)
    assert z_static == pytest.approx(0.0278, abs=0.0001)
    zs = static_sinkage(TABLE1, WHEEL, np.array([20.0, 50.0, 85.8, 150.0]))
    assert np.all(np.diff(zs) > 0)
    with pytest.raises(ValueError, match="cannot be carried with sinkage < radius_m"):
        static_sinkage(SOIL_PRESETS["snow_us"], WHEEL, LOAD_N)
    with pytest.raises(ValueError, match="load_n must be >= 0"):
        static_sinkage(TABLE1, WHEEL, -1.0)


def test_free_rolling_operating_point():
    """35 kg rover on four wheels: the figures reported in the README."""
    s0, z0 = free_rolling_slip(TABLE1, WHEEL, LOAD_N)
    speed = WHEEL.radius_m * PAPER_WHEEL_SPEED_RAD_S * (1 - s0)
    assert s0 == pytest.approx(0.189, abs=0.001)
    assert z0 == pytest.approx(0.0276, abs=0.0001)
    assert speed == pytest.approx(0.0917, abs=0.0005)
    assert 0.08 <= speed <= 0.10
    # across the Table-1 range of k_x the free-rolling speed spans the paper's ~0.08 m/s
    speeds = []
    for k_x in (0.014, 0.023):
        s, _ = free_rolling_slip(dataclasses.replace(TABLE1, k_x_m=k_x), WHEEL, LOAD_N)
        speeds.append(WHEEL.radius_m * PAPER_WHEEL_SPEED_RAD_S * (1 - s))
    assert speeds[0] == pytest.approx(0.102, abs=0.001) and speeds[1] == pytest.approx(0.078, abs=0.001)


# ---------------------------------------------------------------- slip-sinkage and paddles
def test_slip_sinkage_preset_digs_in():
    """n1 > 0: the equilibrium sinkage under 85.8 N rises with slip, >= 2x from s = 0 to 0.6
    (Ding et al. 2011 measured 3.5x on their smaller-sinkage wheel, see soil.py)."""
    soil = SOIL_PRESETS["ishigami_lunar_simulant_slip_sinkage"]
    assert soil.n1 > 0
    s = np.array([0.0, 0.2, 0.4, 0.6])
    z = static_sinkage(soil, WHEEL, np.full(4, LOAD_N), s)
    assert np.all(np.diff(z) > 0)
    assert z[3] / z[0] >= 2.0
    assert z[3] / z[0] == pytest.approx(2.47, abs=0.02)
    # at s = 0 the exponent is n: the same soil as Table 1
    assert z[0] == pytest.approx(static_sinkage(TABLE1, WHEEL, LOAD_N), rel=1e-9)
    # without n1 the sinkage barely depends on slip (the audit's ~1%)
    z_table1 = static_sinkage(TABLE1, WHEEL, np.full(2, LOAD_N), np.array([0.0, 0.6]))
    assert z_table1[1] / z_table1[0] < 1.02


def test_paddles_raise_drawbar_pull():
    """The paper's 0.01 m paddles on Table-1 soil: more pull at s = 0.3 (equilibrium sinkage)."""
    paddles = reference.PADDLES
    pull = {}
    for name, wheel in (("rim", WHEEL), ("paddles", paddles)):
        z = static_sinkage(TABLE1, wheel, LOAD_N, 0.3)
        pull[name] = float(contact_forces(TABLE1, wheel, z, 0.3, 0.0).drawbar_pull_n)
    assert pull["paddles"] > pull["rim"] + 5.0  # measured 13.5 N vs 4.6 N
    # the effect grows with the grouser height and saturates with the count
    z = 0.0278
    heights = [contact_forces(TABLE1, dataclasses.replace(paddles, grouser_height_m=h), z, 0.3,
                              0.0).drawbar_pull_n for h in (0.0025, 0.005, 0.01)]
    assert np.all(np.diff(heights) > 0)
    counts = [contact_forces(TABLE1, dataclasses.replace(paddles, grouser_count=n), z, 0.3,
                             0.0).drawbar_pull_n for n in (1, 4, 16, 32)]
    assert np.all(np.diff(counts[:3]) > 0) and counts[2] == counts[3]
    # a wheel without grousers is the paper's model
    plain = contact_forces(TABLE1, dataclasses.replace(paddles, grouser_height_m=0.0), z, 0.3, 0.1)
    for a, b in zip(plain, contact_forces(TABLE1, WHEEL, z, 0.3, 0.1)):
        assert float(a) == float(b)


def test_terramechanics_imports_neither_pybullet_nor_gymnasium():
    import subprocess
    import sys
    from pathlib import Path

    package = Path(__file__).resolve().parent.parent / "rover_env" / "terramechanics"
    for source in package.glob("*.py"):
        text = source.read_text()
        assert "import pybullet" not in text and "import gymnasium" not in text, source.name
    # importing it (which runs rover_env/__init__.py, a gymnasium registration) loads no pybullet
    code = ("import sys, rover_env.terramechanics as t; t.contact_forces; "
            "assert 'pybullet' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_curves_cli_writes_data_and_figures(tmp_path):
    import csv

    from rover_env.terramechanics import curves

    paths = curves.main(["--soil", "ishigami_lunar_simulant_slip_sinkage", "--out", str(tmp_path)])
    assert {p.name for p in paths} >= {"sinkage_vs_slip.png",
                                      "ishigami_lunar_simulant_slip_sinkage_curves.csv"}
    for p in paths:
        assert p.stat().st_size > 1000
    with (tmp_path / "ishigami_lunar_simulant_slip_sinkage_curves.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == curves.COLUMNS
    sweep = [r for r in rows if r["sweep"] == "slip_ratio" and float(r["slip_angle_deg"]) == 0.0]
    z = {round(float(r["slip_ratio"]), 2): float(r["sinkage_m"]) for r in sweep}
    assert z[0.9] == WHEEL.radius_m  # buried: this soil cannot carry 85.8 N at s = 0.9
    buried = [r for r in sweep if float(r["slip_ratio"]) == 0.9][0]
    assert buried["drawbar_pull_n"] == "nan"
