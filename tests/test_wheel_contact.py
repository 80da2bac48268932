"""The compiled wheel-contact step against its numpy twin and the public terramechanics API."""

from __future__ import annotations

import numpy as np

from rover_env.terramechanics import SOIL_PRESETS, WheelGeometry, contact_forces, relax_slip
from rover_env.terramechanics.forces import QUADRATURE_TABLE, kernel_parameters
from rover_env.wheel_contact import TELEMETRY_ROWS, wheel_contact, wheel_contact_numpy

WHEEL = WheelGeometry(0.09, 0.11)
SIM = np.array([1 / 240, 0.01, 0.02, 300.0, 0.01])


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


def test_numba_and_numpy_wheel_contact_agree():
    rng = np.random.default_rng(3)
    for name, soil in SOIL_PRESETS.items():
        params = kernel_parameters(soil, WHEEL, 9.81)
        for _ in range(20):
            args = _random_inputs(rng)
            fast = wheel_contact(*args, SIM, params, QUADRATURE_TABLE)
            ref = wheel_contact_numpy(*args, SIM, params, QUADRATURE_TABLE)
            for a, b in zip(fast, ref):
                np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, err_msg=name)


def test_wheel_contact_matches_public_api():
    """Same slip states and forces as composing relax_slip and contact_forces by hand."""
    rng = np.random.default_rng(4)
    soil = SOIL_PRESETS["ishigami_lunar_simulant"]
    params = kernel_parameters(soil, WHEEL, 9.81)
    r = WHEEL.radius_m
    for _ in range(20):
        state, normal, ground, s0, tb0 = _random_inputs(rng)
        force, torque, tel = wheel_contact(state, normal, ground, s0, tb0, SIM, params,
                                           QUADRATURE_TABLE)
        t = dict(zip(TELEMETRY_ROWS, tel))
        q = state[:, 3:7]
        x, y, z, w = q.T
        axle = np.stack([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)], 1)
        e_x = np.cross(axle, normal)
        e_x /= np.linalg.norm(e_x, axis=1, keepdims=True)
        e_y = np.cross(normal, e_x)
        omega = np.einsum("ij,ij->i", state[:, 10:13], axle)
        v_x = np.einsum("ij,ij->i", state[:, 7:10], e_x)
        v_y = np.einsum("ij,ij->i", state[:, 7:10], e_y)
        s_new, tb_new = relax_slip(s0, tb0, omega, v_x, v_y, r, SIM[0], SIM[1])
        np.testing.assert_allclose(t["slip_state"], s_new, atol=1e-12)
        np.testing.assert_allclose(t["tan_slip_angle_state"], tb_new, atol=1e-12)
        # side force: a plain contact_forces call at the reported sinkage, slip and slip angle
        f = contact_forces(soil, WHEEL, t["sinkage_m"], t["slip_ratio"], t["slip_angle_rad"], 9.81)
        np.testing.assert_allclose(t["side_force_n"], f.side_force_n, atol=1e-9)
        # and the world force is the sum of the three components in the contact frame
        rebuilt = (t["drawbar_pull_n"][:, None] * e_x + t["side_force_n"][:, None] * e_y
                   + t["vertical_force_n"][:, None] * normal)
        np.testing.assert_allclose(force, rebuilt, atol=1e-9)
        np.testing.assert_allclose(torque, -t["resisting_torque_nm"][:, None] * axle, atol=1e-12)
