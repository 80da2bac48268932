"""The compiled wheel-contact step against the interpreted one and the public terramechanics API."""

from __future__ import annotations

import numpy as np
import pytest

from rover_env.terramechanics import SOIL_PRESETS, WheelGeometry, contact_forces, relax_slip
from rover_env.terramechanics.forces import QUADRATURE_TABLE, kernel_parameters
from rover_env.wheel_contact import (
    ContactTelemetry,
    WheelSoilContact,
    wheel_contact,
    wheel_contact_numpy,
)

WHEEL = WheelGeometry(0.09, 0.11)
PADDLES = WheelGeometry(0.09, 0.11, grouser_height_m=0.01, grouser_count=16)
SIM = np.array([1 / 240, 0.01, 0.02, 300.0, 0.01])
SIM_KW = dict(dt_s=SIM[0], relaxation_length_m=SIM[1], slip_damping_time_s=SIM[2],
              soil_damping_n_s_m=SIM[3], rest_speed_m_s=SIM[4], gravity_m_s2=9.81)


def _random_inputs(rng):
    state = np.zeros((4, 13))
    state[:, 0:2] = rng.normal(scale=0.3, size=(4, 2))
    q = np.concatenate([rng.normal(scale=0.1, size=(4, 3)), np.ones((4, 1))], axis=1)
    state[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    state[:, 7:10] = rng.normal(scale=0.1, size=(4, 3))
    state[:, 10:13] = rng.normal(scale=1.5, size=(4, 3))
    slope = rng.uniform(0, 0.4)
    normal = np.tile([0.0, -np.sin(slope), np.cos(slope)], (4, 1))
    ground = state[:, 1] * np.tan(slope)
    state[:, 2] = ground + rng.uniform(0.04, 0.1, 4) / np.cos(slope)
    return state, normal, ground, rng.uniform(-0.5, 0.5, 4), rng.uniform(-0.5, 0.5, 4)


@pytest.mark.parametrize("wheel", [WHEEL, PADDLES], ids=["rim", "paddles"])
def test_compiled_and_interpreted_wheel_contact_agree(wheel):
    rng = np.random.default_rng(3)
    for name, soil in SOIL_PRESETS.items():
        params = kernel_parameters(soil, wheel, 9.81)
        for _ in range(20):
            args = _random_inputs(rng)
            rows = (np.tile(SIM, (4, 1)), np.tile(params, (4, 1)))
            fast = wheel_contact(*args, *rows, QUADRATURE_TABLE)
            ref = wheel_contact_numpy(*args, *rows, QUADRATURE_TABLE)
            for a, b in zip(fast, ref):
                np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, err_msg=name)


def _frame(state, normal):
    x, y, z, w = state[:, 3:7].T
    axle = np.stack([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)], 1)
    e_x = np.cross(axle, normal)
    e_x /= np.linalg.norm(e_x, axis=1, keepdims=True)
    return axle, e_x, np.cross(normal, e_x)


def test_wheel_contact_matches_public_api():
    """Same slip states, forces and moments as composing relax_slip and contact_forces by hand;
    the applied torque is -T e_y + M_align n + M_over e_x."""
    rng = np.random.default_rng(4)
    soil = SOIL_PRESETS["ishigami_lunar_simulant"]
    contact = WheelSoilContact(soil, WHEEL, **SIM_KW)
    r = WHEEL.radius_m
    for _ in range(20):
        state, normal, ground, s0, tb0 = _random_inputs(rng)
        contact.set_state((s0, tb0))
        force, torque = contact.step(state, normal, ground)
        t = contact.telemetry
        s_new, tb_new = contact.get_state()
        axle, e_x, e_y = _frame(state, normal)
        omega = np.einsum("ij,ij->i", state[:, 10:13], axle)
        v_x = np.einsum("ij,ij->i", state[:, 7:10], e_x)
        v_y = np.einsum("ij,ij->i", state[:, 7:10], e_y)
        s_ref, tb_ref = relax_slip(s0, tb0, omega, v_x, v_y, r, SIM[0], SIM[1])
        np.testing.assert_allclose(s_new, s_ref, atol=1e-12)
        np.testing.assert_allclose(tb_new, tb_ref, atol=1e-12)
        # side force and overturning moment: a plain contact_forces call at the reported state
        f = contact_forces(soil, WHEEL, t.sinkage_m, t.slip_ratio, t.slip_angle_rad, 9.81)
        np.testing.assert_allclose(t.side_force_n, f.side_force_n, atol=1e-9)
        np.testing.assert_allclose(t.overturning_moment_nm, f.overturning_moment_nm, atol=1e-9)
        direction = np.where(np.where(np.abs(omega * r) >= np.abs(v_x), omega * r, v_x) < 0,
                             -1.0, 1.0)
        # the aligning moment fades out at rest like the rolling resistance (SimConfig)
        speed = np.maximum(np.abs(omega * r), np.abs(v_x))
        moving = np.tanh(speed / SIM[4])
        np.testing.assert_allclose(t.aligning_moment_nm,
                                   direction * moving * f.aligning_moment_nm, atol=1e-9)
        rebuilt = (t.drawbar_pull_n[:, None] * e_x + t.side_force_n[:, None] * e_y
                   + t.vertical_force_n[:, None] * normal)
        np.testing.assert_allclose(force, rebuilt, atol=1e-9)
        wrench = (-t.resisting_torque_nm[:, None] * e_y + t.aligning_moment_nm[:, None] * normal
                  + t.overturning_moment_nm[:, None] * e_x)
        np.testing.assert_allclose(torque, wrench, atol=1e-12)


def test_contact_object_state_and_errors():
    soil = SOIL_PRESETS["ishigami_lunar_simulant"]
    contact = WheelSoilContact(soil, WHEEL, **SIM_KW)
    assert isinstance(contact.telemetry, ContactTelemetry)
    assert all(np.all(v == 0.0) for v in contact.telemetry)
    contact.set_state((np.full(4, 0.2), np.full(4, -0.1)))
    s, tb = contact.get_state()
    s[:] = 9.0  # a copy: the contact's state is unchanged
    assert np.all(contact.get_state()[0] == 0.2) and np.all(tb == -0.1)
    contact.reset()
    assert np.all(contact.get_state()[0] == 0.0)
    with pytest.raises(ValueError, match="shape"):
        contact.set_state((np.zeros(3), np.zeros(4)))
    with pytest.raises(ValueError, match="soil must be SoilParameters"):
        contact.soil = "sand"
    contact.soil = SOIL_PRESETS["dry_sand_lll"]
    assert contact.soil is SOIL_PRESETS["dry_sand_lll"]


def test_row_kernel_numpy_and_compiled_agree_on_mixed_soils():
    """The forces of wheels on different soils in one call: the numpy form (one vectorized
    call per distinct soil) and the per-wheel loop give each wheel the same forces."""
    from rover_env.terramechanics.forces import (
        _kernel,
        _kernel_rows_loops,
        _kernel_rows_numpy,
    )

    rng = np.random.default_rng(5)
    soils = list(SOIL_PRESETS.values())[:3]
    rows = np.array([kernel_parameters(soils[k % 3], WHEEL, 9.81) for k in range(9)])
    z, s, beta = rng.uniform(0.005, 0.03, 9), rng.uniform(-0.3, 0.6, 9), rng.uniform(-0.4, 0.4, 9)
    grouped = np.array(_kernel_rows_numpy(z, s, beta, rows, QUADRATURE_TABLE))
    looped = np.array(_kernel_rows_loops(z, s, beta, rows, QUADRATURE_TABLE))
    np.testing.assert_allclose(grouped, looped, rtol=1e-9, atol=1e-12)
    for k in range(3):  # each soil's wheels as a call of their own
        own = np.array(_kernel(z[k::3], s[k::3], beta[k::3], rows[k], QUADRATURE_TABLE))
        np.testing.assert_array_equal(grouped[:, k::3], own)
