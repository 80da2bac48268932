"""Coupled simulation: settling, holding on a slope, manoeuvres without force spikes, energy.

The measurements are the functions of ``train.studies.sim_checks`` (which prints them for the README);
here they must stay inside stated bounds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.sim import RoverSim, SimConfig
from rover_env.terrain import FlatTerrain
from rover_env.terramechanics import SOIL_PRESETS
from rover_env.units import PAPER_WHEEL_SPEED_RAD_S
from train.studies import sim_checks

TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]
W_12RPM = PAPER_WHEEL_SPEED_RAD_S
#: The largest wheel force any manoeuvre may produce, over the static wheel load.
FORCE_BOUND = 2.0


def test_settles_to_static_sinkage_on_flat_ground():
    s = sim_checks.settle()
    assert s["sinkage_rel_error_max"] < 0.05  # each wheel within 5% of static_sinkage(its load)
    assert s["normal_force_sum_rel_error"] < 0.005  # the soil carries the whole rover
    assert s["sinkage_m"] == pytest.approx(0.0278, abs=0.0002)
    assert s["speed_m_s"] < 1e-4


def test_parked_on_10_deg_slope_does_not_creep():
    """Holds still to under 1 um/s (measured 7e-11 m/s). Without fading the aligning moment at
    rest, the parked rover rocked in yaw by +-0.008 deg at 7e-6 m/s."""
    s = sim_checks.parked_on_slope(10.0)
    assert s["creep_m_s"] < 1e-6
    assert s["side_force_sum_over_pull"] == pytest.approx(1.0, abs=0.02)


def test_manoeuvres_without_force_spikes():
    m = sim_checks.manoeuvres()
    for key, value in m.items():
        if key.endswith("_peak_over_load"):
            assert value < FORCE_BOUND, key
    assert m["forward_x_m"] > 0.2  # it started
    assert m["stopped_speed_m_s"] < 1e-3  # it stopped
    assert m["reversed_x_m"] < m["forward_x_m"] - 0.2  # it reversed
    assert m["spot_turn_yaw_deg"] > 20.0  # left wheels back, right wheels forward: CCW
    assert m["spot_turn_drift_m"] < 0.02  # on the spot


def test_energy_is_the_motor_work():
    sim = RoverSim(FlatTerrain(), TABLE1)
    try:
        per_s = round(1.0 / sim.config.physics_dt_s)
        sim.reset()
        sim.step(per_s)
        assert sim.energy_j < 1e-3  # parked: no work
        sim.set_commands(np.zeros(4), np.full(4, W_12RPM))
        sim.step(per_s * 4)
        t = sim.telemetry
        # steady state: the motors supply the soil's resisting torque at the wheel speed
        power_w = float(np.sum(t.motor_torque_nm * t.wheel_speed_rad_s))
        assert power_w == pytest.approx(float(np.sum(t.resisting_torque_nm)) * W_12RPM, rel=0.02)
        e0 = sim.energy_j
        sim.step(per_s)
        assert sim.energy_j - e0 == pytest.approx(power_w * 1.0, rel=0.02)
    finally:
        sim.close()


def test_terrain_swap_keeps_the_client():
    from rover_env.terrain import SlopeTerrain

    sim = RoverSim(FlatTerrain(), TABLE1)
    try:
        client = sim.client_id
        sim.set_terrain(SlopeTerrain(math.radians(10)))
        sim.reset()
        sim.step(240)
        assert sim.client_id == client
        assert sim.slope_frame()["y_m"] == pytest.approx(0.0, abs=0.01)  # soil deflection only
        assert sim.telemetry.vertical_force_n.sum() > 300.0  # standing on the new ground
    finally:
        sim.close()


def test_config_validation():
    with pytest.raises(ValueError, match="physics_dt_s"):
        SimConfig(physics_dt_s=0.0)
    with pytest.raises(ValueError, match="relaxation_length_m"):
        SimConfig(relaxation_length_m=-1.0)
    with pytest.raises(ValueError, match="soil"):
        RoverSim(FlatTerrain(), "not a soil")


def test_quat_to_matrix_of_one_quaternion_is_the_batch_row():
    """The single-quaternion path (plain floats) is the batched numpy path bit for bit."""
    from rover_env.sim import quat_to_matrix

    rng = np.random.default_rng(3)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    batch = quat_to_matrix(q)
    np.testing.assert_array_equal(np.stack([quat_to_matrix(row) for row in q]), batch)
    np.testing.assert_allclose(batch @ np.swapaxes(batch, 1, 2), np.broadcast_to(np.eye(3),
                                                                             batch.shape),
                               atol=1e-12)
