"""The six-wheel rocker-bogie rover: its physics checks (it stands on the 10 deg slope, the
differential keeps the body between the rockers, its wheel loads carry its weight) and every
API path of the paper's rover (check_env, make_vec, the baselines, the paper's cases)."""

import math

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

import rover_env  # noqa: F401  (registers the envs)
from agents import make_agent
from agents.residual import ResidualActionWrapper
from rover_env.rovers import ROCKER_BOGIE_6WHEEL, ROVERS
from rover_env.sim import RoverSim, SimConfig
from rover_env.terrain import FlatTerrain, SlopeTerrain
from rover_env.terramechanics import SOIL_PRESETS

SPEC = ROCKER_BOGIE_6WHEEL
SOIL = SOIL_PRESETS["ishigami_lunar_simulant"]


def _settle(terrain, seconds: float):
    sim = RoverSim(terrain, SOIL, rover=SPEC)
    sim.reset()
    sim.step(round(seconds / sim.config.physics_dt_s))
    return sim


def test_spec_shape():
    assert ROVERS["rocker_bogie_6wheel"] is SPEC
    assert SPEC.n_wheels == 6 and SPEC.n_steered == 4
    assert SPEC.steer_axle_signs == (1, 1, -1, -1)
    assert [SPEC.wheels[i].name for i in SPEC.steered_wheels] == [
        "front_left", "front_right", "rear_left", "rear_right"]
    assert SPEC.rocker_names == ("left", "right", "left_bogie", "right_bogie")
    assert SPEC.mass_kg == 11.5
    assert (SPEC.wheelbase_m, SPEC.track_m) == pytest.approx((0.50, 0.41))
    cfg = SimConfig.for_rover(SPEC)
    assert (cfg.physics_dt_s, cfg.soil_damping_n_s_m) == (1 / 240, 90.0)


def test_loads_add_up_to_the_weight_and_are_equal_on_flat_ground():
    sim = _settle(FlatTerrain(), 2.0)
    try:
        weight_n = SPEC.mass_kg * sim.config.gravity_m_s2
        # averaged over the last 0.5 s (the parked bogies chatter by a few N, docs/rovers.md)
        history = []
        for _ in range(120):
            sim.step()
            history.append(sim.telemetry.vertical_force_n.copy())
        loads = np.mean(history, axis=0)
        assert loads.sum() == pytest.approx(weight_n, rel=0.02)
        # the link masses' centres are placed so that every wheel carries one sixth
        np.testing.assert_allclose(loads, weight_n / 6, rtol=0.05)
    finally:
        sim.close()


def test_stands_on_the_10_deg_slope():
    sim = _settle(SlopeTerrain(math.radians(10.0)), 1.0)
    try:
        start = sim.slope_frame()
        sim.step(round(5.0 / sim.config.physics_dt_s))
        end = sim.slope_frame()
        # the soil spring creeps downhill (the paper's rover too: 60 mm in 10 s)
        assert math.hypot(end["x_m"] - start["x_m"], end["y_m"] - start["y_m"]) < 0.04
        assert abs(end["yaw_rad"] - start["yaw_rad"]) < math.radians(2.0)
        assert abs(end["roll_rad"]) < math.radians(12.0)
    finally:
        sim.close()


def test_differential_keeps_the_body_between_the_rockers():
    sim = _settle(FlatTerrain(), 0.5)
    try:
        rover = sim.rover
        cid = sim.client_id
        # lift the front left wheel's rocker: the differential turns the other rocker the
        # opposite way, the bogies follow the ground
        left = rover.rocker_joint_ids[0]
        for _ in range(240):
            p.setJointMotorControl2(rover.body_id, int(left), p.POSITION_CONTROL,
                                    targetPosition=-0.2, force=50.0, physicsClientId=cid)
            sim.step()
        angles = rover.rocker_angles_rad()
        assert angles[0] == pytest.approx(-0.2, abs=0.02)
        assert angles[1] == pytest.approx(-angles[0], abs=0.01)
    finally:
        sim.close()


def test_gym_api():
    env = gym.make("rover_env:RoverSlopeTraverse-v1", rover="rocker_bogie_6wheel")
    try:
        check_env(env.unwrapped, skip_render_check=True)
        assert env.action_space.shape == (10,)
        assert env.observation_space.shape == (34,)
        assert env.unwrapped.config.sim.physics_dt_s == SPEC.physics_dt_s
    finally:
        env.close()
    vec = gym.make_vec("rover_env:RoverSlopeTraverse-v1", num_envs=2, rover="rocker_bogie_6wheel")
    try:
        obs, _ = vec.reset(seed=3)
        assert obs.shape == (2, 34)
        obs, reward, *_ = vec.step(np.zeros((2, 10), dtype=np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
    finally:
        vec.close()


def test_controller_reaches_the_goal_and_fixed_angles_steer_front_and_rear():
    env = gym.make("rover_env:RoverSlopeTraverse-v1", condition="nominal",
                   rover="rocker_bogie_6wheel")
    try:
        agent = make_agent("closed_loop", env)
        obs, info = env.reset(seed=11)
        start, done = True, False
        while not done:
            action, _ = agent.predict(obs, episode_start=np.array([start]))
            obs, _, terminated, truncated, info = env.step(action)
            start, done = False, terminated or truncated
        assert info["termination_reason"] == "goal_reached"
        fixed = make_agent("paper_B_12rpm", env)
        action, _ = fixed.predict(obs)
        steer, _ = env.unwrapped.action_scaling.commands(action)
        np.testing.assert_allclose(np.degrees(steer), [15.0, 15.0, 0.0, 0.0], atol=1e-5)
    finally:
        env.close()


def test_models_of_another_rover_are_refused():
    env = gym.make("rover_env:RoverSlopeTraverse-v1", rover="rocker_bogie_6wheel")
    try:
        with pytest.raises(ValueError, match="trained for rover 'ishigami_4wheel'"):
            make_agent("shipped", env)
        with pytest.raises(ValueError, match="rover='rocker_bogie_6wheel' is invalid"):
            ResidualActionWrapper(env)
    finally:
        env.close()


def test_paper_cases_run_on_it(tmp_path):
    from train import reproduce_paper

    data = reproduce_paper.run_case(reproduce_paper.PAPER_CASES["slope-B"], None,
                                    duration_s=2.0, rover=SPEC)
    assert tuple(data) == reproduce_paper.columns(SPEC)
    assert "sinkage_m_middle_left" in data
    assert data["x_m"][-1] > 0.05  # drives along the contour
    assert np.all(np.isfinite(np.column_stack(list(data.values()))))


def test_a_batch_mixes_wheel_counts_exactly():
    from rover_env.rovers import DEFAULT_ROVER
    from rover_env.sim import SimBatch

    def make(spec):
        sim = RoverSim(SlopeTerrain(math.radians(10.0)), SOIL, rover=spec)
        sim.reset()
        sim.set_commands(np.radians(np.full(spec.n_steered, 10.0)),
                         np.full(spec.n_wheels, 1.26))
        return sim

    alone = [make(DEFAULT_ROVER), make(SPEC)]
    together = [make(DEFAULT_ROVER), make(SPEC)]
    try:
        counts = [12, 24]  # 0.1 s each: 1/120 s and 1/240 s steps
        for _ in range(5):
            for sim, n in zip(alone, counts):
                sim.step(n)
            SimBatch(together).step(counts)
        for a, b in zip(alone, together):
            np.testing.assert_array_equal(a.pose().position_m, b.pose().position_m)
            np.testing.assert_array_equal(a.telemetry.vertical_force_n,
                                          b.telemetry.vertical_force_n)
            assert a.time_s == b.time_s
    finally:
        for sim in alone + together:
            sim.close()


def test_controller_hands_a_share_of_the_crab_to_the_heading():
    from agents.closed_loop import FIXED_WHEEL_HEADING_SHARE, SlipCompensatingController
    from rover_env.rovers import DEFAULT_ROVER

    assert SlipCompensatingController(rover=DEFAULT_ROVER).heading_share == 0.0
    assert SlipCompensatingController(rover=SPEC).heading_share == FIXED_WHEEL_HEADING_SHARE
    for bad in (-0.1, 1.5, float("nan"), "half"):
        with pytest.raises(ValueError, match="heading_share="):
            SlipCompensatingController(rover=SPEC, heading_share=bad)
