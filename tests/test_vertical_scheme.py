"""The opt-in vertical schemes of the soil force (SimConfig.vertical_scheme; the study is
docs/experiments/vertical_scheme.md): validated, off by default, bit-identical when explicit,
and close to the explicit scheme at the default step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.sim import MAX_VERTICAL_SUBSTEPS, RoverSim, SimConfig
from rover_env.terrain import FlatTerrain
from rover_env.terramechanics import SOIL_PRESETS, WheelGeometry
from rover_env.terramechanics.forces import QUADRATURE_TABLE, kernel_parameters
from rover_env.units import rpm_to_rad_s
from rover_env.wheel_contact import (
    SLIP_DAMPING_SCHEMES,
    VERTICAL_SCHEMES,
    WheelSoilContact,
    wheel_contact,
    wheel_contact_numpy,
)

TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]
WHEEL = WheelGeometry(0.09, 0.11)
SIM = [1 / 240, 0.01, 0.02, 300.0, 0.01]


@pytest.mark.parametrize("field, value", [
    ("vertical_scheme", "implicit"), ("vertical_scheme", 1), ("vertical_substeps", 0),
    ("vertical_substeps", 2.5), ("vertical_substeps", MAX_VERTICAL_SUBSTEPS + 1),
    ("vertical_mass_kg", 0.0), ("vertical_mass_kg", math.nan)])
def test_bad_options_name_the_field_and_value(field, value):
    with pytest.raises(ValueError, match=rf"^{field}={value!r} is invalid"):
        SimConfig(**{field: value})
    with pytest.raises(ValueError, match="vertical_scheme='x'"):
        WheelSoilContact(TABLE1, WHEEL, dt_s=SIM[0], relaxation_length_m=SIM[1],
                         slip_damping_time_s=SIM[2], soil_damping_n_s_m=SIM[3],
                         rest_speed_m_s=SIM[4], gravity_m_s2=9.81, vertical_scheme="x")


def test_default_is_explicit_with_the_five_column_rows():
    """The vertical force is explicit by default; the explicit slip damping (the default before
    1/120 s, now implicit) keeps the five-column kernel rows."""
    assert SimConfig().vertical_scheme == "explicit"
    assert SimConfig().slip_damping_scheme == "implicit"
    sim = RoverSim(FlatTerrain(), TABLE1, SimConfig(slip_damping_scheme="explicit"))
    try:
        assert sim.contact.sim_rows.shape == (4, 5)
    finally:
        sim.close()
    wide = RoverSim(FlatTerrain(), TABLE1, SimConfig(vertical_scheme="substep",
                                                    vertical_substeps=3,
                                                    slip_damping_scheme="explicit"))
    try:
        np.testing.assert_array_equal(wide.contact.sim_rows[0, 5:], [2.0, 9.0, 3.0])
    finally:
        wide.close()


def _inputs(rng, n=8):
    state = np.zeros((n, 13))
    state[:, 0:2] = rng.normal(scale=0.3, size=(n, 2))
    q = np.concatenate([rng.normal(scale=0.05, size=(n, 3)), np.ones((n, 1))], axis=1)
    state[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    state[:, 7:10] = rng.normal(scale=0.1, size=(n, 3))
    state[:, 10:13] = rng.normal(scale=1.5, size=(n, 3))
    state[:, 2] = np.linspace(0.06, 0.095, n)  # sinkage 30 mm to -5 mm: the last out of the soil
    normal = np.tile([0.0, 0.0, 1.0], (n, 1))
    return state, normal, np.zeros(n), rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)


def _rows(n, code, mass=9.0, substeps=4, dt=SIM[0]):
    row = [dt, *SIM[1:]] + ([] if code is None else [code, mass, substeps])
    return np.tile(row, (n, 1)), np.tile(kernel_parameters(TABLE1, WHEEL, 9.81), (n, 1))


def test_explicit_code_in_wide_rows_is_bit_identical_to_the_default_rows():
    args = _inputs(np.random.default_rng(0))
    narrow = wheel_contact(*args, *_rows(8, None), QUADRATURE_TABLE)
    wide = wheel_contact(*args, *_rows(8, VERTICAL_SCHEMES["explicit"]), QUADRATURE_TABLE)
    for a, b in zip(narrow, wide):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("scheme", ["semi_implicit", "substep"])
def test_schemes_compiled_match_interpreted_and_approach_explicit_as_dt_shrinks(scheme):
    args = _inputs(np.random.default_rng(1))
    rows = _rows(8, VERTICAL_SCHEMES[scheme])
    for a, b in zip(wheel_contact(*args, *rows, QUADRATURE_TABLE),
                    wheel_contact_numpy(*args, *rows, QUADRATURE_TABLE)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    # the force tends to the explicit F_z - c v_n as the step (and so the stiff update) -> 0
    explicit = wheel_contact(*args, *_rows(8, None, dt=1e-6), QUADRATURE_TABLE)[2][5]
    fine = wheel_contact(*args, *_rows(8, VERTICAL_SCHEMES[scheme], dt=1e-6),
                         QUADRATURE_TABLE)[2][5]
    assert np.any(explicit > 0) and np.any(explicit == 0)
    np.testing.assert_allclose(fine, explicit, rtol=1e-4, atol=1e-3)
    # at rest vertically the scheme's force is the explicit one exactly (semi-implicit)
    if scheme == "semi_implicit":
        still = list(args)
        still[0] = args[0].copy()
        still[0][:, 9] = 0.0
        a = wheel_contact(*still, *_rows(8, None), QUADRATURE_TABLE)[2][5]
        b = wheel_contact(*still, *rows, QUADRATURE_TABLE)[2][5]
        np.testing.assert_allclose(b, a, rtol=1e-12)


def _flat_a(config: SimConfig, duration_s: float = 2.0) -> np.ndarray:
    sim = RoverSim(FlatTerrain(), TABLE1, config)
    try:
        steer = np.radians([15.0, 15.0, 0.0, 0.0])
        sim.reset(steering_rad=steer)
        sim.set_commands(steer, np.full(4, rpm_to_rad_s(12.0)))
        sim.step(round(duration_s / config.physics_dt_s))
        sf = sim.slope_frame()
        return np.array([sf["x_m"], sf["y_m"], sf["yaw_rad"]])
    finally:
        sim.close()


@pytest.mark.parametrize("fields", [{"vertical_scheme": "semi_implicit"},
                                    {"vertical_scheme": "semi_implicit", "vertical_mass_kg": 3.0},
                                    {"vertical_scheme": "substep"}])
def test_schemes_agree_with_explicit_at_the_default_step(fields):
    """2 s of flat-a from rest at 1/240 s (explicit slip damping, the study's setting):
    measured within 0.03 mm and 0.002 deg (the study's 15 s gaps are in
    docs/experiments/vertical_scheme.md)."""
    base = {"physics_dt_s": 1 / 240, "slip_damping_scheme": "explicit"}
    explicit = _flat_a(SimConfig(**base))
    scheme = _flat_a(SimConfig(**base, **fields))
    assert 1000 * np.hypot(*(scheme[:2] - explicit[:2])) < 0.1
    assert math.degrees(abs(scheme[2] - explicit[2])) < 0.01


# ---------------------------------------------------------------- slip damping schemes
@pytest.mark.parametrize("field, value", [
    ("slip_damping_scheme", "semi_implicit"), ("slip_damping_scheme", None),
    ("slip_damping_mass_kg", 0.0), ("slip_damping_mass_kg", math.inf)])
def test_bad_slip_damping_options_name_the_field_and_value(field, value):
    with pytest.raises(ValueError, match=rf"^{field}={value!r} is invalid"):
        SimConfig(**{field: value})


def _damping_rows(n, code, mass=1.0, dt=SIM[0]):
    row = [dt, *SIM[1:], 0.0, 9.0, 4.0, code, mass]
    return np.tile(row, (n, 1)), np.tile(kernel_parameters(TABLE1, WHEEL, 9.81), (n, 1))


def test_explicit_slip_damping_code_in_wide_rows_is_bit_identical():
    args = _inputs(np.random.default_rng(2))
    narrow = wheel_contact(*args, *_rows(8, None), QUADRATURE_TABLE)
    wide = wheel_contact(*args, *_damping_rows(8, SLIP_DAMPING_SCHEMES["explicit"]),
                         QUADRATURE_TABLE)
    for a, b in zip(narrow, wide):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("scheme", ["implicit", "rest_only"])
def test_slip_damping_schemes_compiled_match_interpreted(scheme):
    args = _inputs(np.random.default_rng(3))
    rows = _damping_rows(8, SLIP_DAMPING_SCHEMES[scheme])
    for a, b in zip(wheel_contact(*args, *rows, QUADRATURE_TABLE),
                    wheel_contact_numpy(*args, *rows, QUADRATURE_TABLE)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_implicit_slip_damping_tends_to_explicit_as_the_step_shrinks():
    """The gain damp / (1 + h c / m) -> damp as h -> 0: the slips the forces see agree."""
    args = _inputs(np.random.default_rng(4))
    explicit = wheel_contact(*args, *_rows(8, None, dt=1e-6), QUADRATURE_TABLE)[2]
    implicit = wheel_contact(*args, *_damping_rows(8, SLIP_DAMPING_SCHEMES["implicit"],
                                                   dt=1e-6), QUADRATURE_TABLE)[2]
    np.testing.assert_allclose(implicit[0:2], explicit[0:2], rtol=1e-3, atol=1e-6)
    # at a coarse step the damping is weaker, never stronger: the seen slip lies between the
    # relaxed state and the explicit one
    coarse = dict(dt=1 / 60)
    exp_c = wheel_contact(*args, *_rows(8, None, **coarse), QUADRATURE_TABLE)[2]
    imp_c = wheel_contact(*args, *_damping_rows(8, SLIP_DAMPING_SCHEMES["implicit"], **coarse),
                          QUADRATURE_TABLE)[2]
    state = exp_c[11]  # relaxed slip ratio state (same for both)
    lo, hi = np.minimum(state, exp_c[0]) - 1e-12, np.maximum(state, exp_c[0]) + 1e-12
    in_soil = exp_c[2] > 0
    assert np.all((imp_c[0] >= lo) & (imp_c[0] <= hi) | ~in_soil)


def test_implicit_slip_damping_removes_the_chatter_at_coarse_steps():
    """6 s of flat-a from rest against the explicit 1/240 s run: explicit at 1/80 s is measured
    8 mm / 1.8 deg off (1/60 s: 350 mm / 13 deg); implicit, 0.15 mm / 0.006 deg at 1/80 s
    (m = 3 kg) and 0.25 mm / 0.009 deg at 1/60 s (m = 1 kg)."""
    ref = _flat_a(SimConfig(physics_dt_s=1 / 240, slip_damping_scheme="explicit"), 6.0)
    for config, bound_mm, bound_deg in (
            (SimConfig(physics_dt_s=1 / 80, slip_damping_scheme="explicit"), None, None),
            (SimConfig(physics_dt_s=1 / 80, slip_damping_scheme="implicit",
                       slip_damping_mass_kg=3.0), 0.5, 0.02),
            (SimConfig(physics_dt_s=1 / 60, slip_damping_scheme="implicit"), 0.5, 0.02)):
        run = _flat_a(config, 6.0)
        gap_mm = 1000 * np.hypot(*(run[:2] - ref[:2]))
        gap_deg = math.degrees(abs(run[2] - ref[2]))
        if bound_mm is None:  # the explicit scheme's chatter: what the option is for
            assert gap_mm > 3.0 and gap_deg > 0.5
        else:
            assert gap_mm < bound_mm and gap_deg < bound_deg
