"""Coupled simulation: settling, holding on a slope, manoeuvres without force spikes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.sim import RoverSim, SimConfig
from rover_env.terrain import FlatTerrain, SlopeTerrain
from rover_env.terramechanics import SOIL_PRESETS, static_sinkage

TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]
W_12RPM = 12 * 2 * math.pi / 60


@pytest.fixture
def flat_sim():
    sim = RoverSim(FlatTerrain(), TABLE1)
    yield sim
    sim.close()


def test_settles_to_static_sinkage_on_flat_ground(flat_sim):
    sim = flat_sim
    sim.reset()
    sim.step(480)
    tel = sim.telemetry
    # every wheel sits within 5% of the static sinkage of the load it actually carries
    expected = static_sinkage(TABLE1, sim.wheel, tel.vertical_force_n)
    np.testing.assert_allclose(tel.sinkage_m, expected, rtol=0.05)
    # and the soil carries the whole rover: the normal forces add up to the weight
    weight = sim.rover.total_mass_kg() * sim.config.gravity_m_s2
    assert tel.vertical_force_n.sum() == pytest.approx(weight, rel=0.005)
    assert np.linalg.norm(sim.pose().linear_velocity_m_s) < 1e-4


def test_parked_on_10_deg_slope_does_not_creep():
    sim = RoverSim(SlopeTerrain(math.radians(10)), TABLE1)
    try:
        sim.reset()
        sim.step(480)  # settle 2 s
        p0 = sim.pose().position_m
        sim.step(720)  # then watch 3 s
        creep_m_s = np.linalg.norm(sim.pose().position_m - p0) / 3.0
        assert creep_m_s < 1e-3
        # the side forces hold the downhill pull of gravity
        pull = sim.rover.total_mass_kg() * sim.config.gravity_m_s2 * math.sin(math.radians(10))
        assert sim.telemetry.side_force_n.sum() == pytest.approx(pull, rel=0.02)
    finally:
        sim.close()


def _run(sim, steering_deg, wheel_rad_s, duration_s):
    """Drive for a while; return the largest wheel force magnitude seen [N]."""
    sim.set_commands(np.radians(steering_deg), np.asarray(wheel_rad_s, dtype=float))
    biggest = 0.0
    for _ in range(round(duration_s / sim.config.physics_dt_s)):
        sim.step(1)
        t = sim.telemetry
        mag = np.sqrt(t.drawbar_pull_n**2 + t.side_force_n**2 + t.vertical_force_n**2)
        assert np.all(np.isfinite(mag)) and np.all(np.isfinite(t.slip_ratio))
        assert np.all(np.isfinite(t.slip_angle_rad))
        biggest = max(biggest, float(mag.max()))
    return biggest


FORCE_BOUND = 2.0  # x the static wheel load: the largest wheel force any manoeuvre may produce


def test_start_stop_reverse_without_force_spikes(flat_sim):
    sim = flat_sim
    sim.reset()
    sim.step(240)
    bound = FORCE_BOUND * sim.wheel_mass_share_n
    w = np.full(4, W_12RPM)
    assert _run(sim, [0, 0, 0, 0], w, 3.0) < bound  # start from rest
    x_fwd = sim.slope_frame()["x_m"]
    assert x_fwd > 0.2
    assert _run(sim, [0, 0, 0, 0], 0 * w, 2.0) < bound  # stop
    assert sim.slope_frame()["speed_m_s"] < 1e-3
    assert _run(sim, [0, 0, 0, 0], -w, 3.0) < bound  # reverse
    assert sim.slope_frame()["x_m"] < x_fwd - 0.2
    assert _run(sim, [0, 0, 0, 0], np.full(4, 2.5), 1.0) < bound  # full speed forward...
    assert _run(sim, [0, 0, 0, 0], np.full(4, -2.5), 1.0) < bound  # ...and straight into reverse


def test_turn_on_the_spot(flat_sim):
    sim = flat_sim
    steer = [-45, 45, 45, -45]  # every wheel tangent to the circle through the four wheels
    sim.reset(steering_rad=np.radians(steer))
    sim.step(120)
    bound = FORCE_BOUND * sim.wheel_mass_share_n
    w = W_12RPM
    assert _run(sim, steer, [-w, w, -w, w], 4.0) < bound
    sf = sim.slope_frame()
    assert math.degrees(sf["yaw_rad"]) > 20.0  # left wheels back, right wheels forward: CCW
    assert math.hypot(sf["x_m"], sf["y_m"]) < 0.02  # on the spot
    # the other sense, and wheels fighting each other (pointing at the centre) stay finite too
    assert _run(sim, steer, [w, -w, w, -w], 2.0) < bound
    assert _run(sim, [45, -45, -45, 45], [-w, w, -w, w], 2.0) < bound


def test_energy_is_the_motor_work(flat_sim):
    sim = flat_sim
    sim.reset()
    sim.step(240)
    assert sim.energy_j < 1e-3  # parked: no work
    sim.set_commands(np.zeros(4), np.full(4, W_12RPM))
    sim.step(240 * 4)
    t = sim.telemetry
    # steady state: the motors supply the soil's resisting torque at the wheel speed
    power_w = float(np.sum(t.motor_torque_nm * t.wheel_speed_rad_s))
    assert power_w == pytest.approx(float(np.sum(t.resisting_torque_nm)) * W_12RPM, rel=0.02)
    e0 = sim.energy_j
    sim.step(240)
    assert sim.energy_j - e0 == pytest.approx(power_w * 1.0, rel=0.02)


def test_config_validation():
    with pytest.raises(ValueError, match="physics_dt_s"):
        SimConfig(physics_dt_s=0.0)
    with pytest.raises(ValueError, match="relaxation_length_m"):
        SimConfig(relaxation_length_m=-1.0)
    with pytest.raises(ValueError, match="soil"):
        RoverSim(FlatTerrain(), "not a soil")
