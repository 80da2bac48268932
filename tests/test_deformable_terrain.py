"""Deformable terrain (rover_env.deformable_terrain): the soil keeps the wheels' ruts, the wheels
behind feel them. Seeded and short: the rover on flat Table-1 soil drives straight, so its rear
wheels run in the front wheels' ruts after one wheelbase (0.44 m, about 50 control steps)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import rover_env
from rover_env.config import EnvConfig
from rover_env.deformable_terrain import (
    CELL_SIZE_M,
    MAX_GRID_CELLS,
    DeformationGrid,
    ReloadParameters,
    grid_bounds_m,
)
from rover_env.terramechanics import SOIL_PRESETS, WheelGeometry
from rover_env.terramechanics.forces import (
    QUADRATURE_TABLE,
    RUT_FLOOR_COLUMN,
    _kernel_rows_numpy,
    kernel_parameters,
    kernel_rows,
)
from rover_env.vector import RoverSlopeTraverseVectorEnv

STRAIGHT = np.zeros(8, np.float32)  # straight ahead at 12 rpm
#: Control steps until the rear wheels are well inside the front wheels' ruts.
PAST_WHEELBASE = 60


def _drive(env, steps, seed=0, action=STRAIGHT):
    _, info = env.reset(seed=seed)
    infos = [info]
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(action)
        infos.append(info)
        if terminated or truncated:
            break
    return infos


@pytest.fixture(scope="module")
def flat_run():
    env = gym.make(rover_env.ENV_ID, deformable_terrain=True, slope_deg=0.0)
    try:
        infos = _drive(env, PAST_WHEELBASE)
        yield env, infos
    finally:
        env.close()


def test_rear_wheels_in_the_ruts_sink_less_below_the_surface_they_meet(flat_run):
    _, infos = flat_run
    first, last = infos[10], infos[-1]
    # before the rear wheels reach the ruts: every wheel on fresh soil
    assert np.all(first["rut_depth_m"] == 0.0)
    # after: the rear wheels (RL, RR) run in ruts 2 cm deep and sink far less below their floor
    front_sink, rear_sink = last["sinkage_m"][:2], last["sinkage_m"][2:]
    assert np.all(last["rut_depth_m"][:2] == 0.0)
    assert np.all(last["rut_depth_m"][2:] > 0.015)
    assert np.all(rear_sink < 0.5 * first["sinkage_m"][2:])
    # ... but deeper in total than on the first pass (a rut deepens with each pass)
    assert np.all(rear_sink + last["rut_depth_m"][2:] > first["sinkage_m"][2:])
    assert np.all(front_sink > 0.02)


def test_rut_map_shows_the_tracks_and_reset_clears_it():
    env = gym.make(rover_env.ENV_ID, deformable_terrain=True, slope_deg=0.0)
    try:
        _drive(env, 20)
        ruts = env.unwrapped.rut_map()
        assert ruts.ndim == 2 and ruts.max() > 0.02
        x_min, x_max, y_min, y_max = env.unwrapped.rut_map_extent()
        assert ruts.shape == (round((y_max - y_min) / CELL_SIZE_M),
                              round((x_max - x_min) / CELL_SIZE_M))
        # two tracks (left and right wheels) about a track width (0.42 m) apart
        rows = np.flatnonzero(ruts.max(axis=1) > 0.01)
        y = y_min + (rows + 0.5) * CELL_SIZE_M
        assert y.min() == pytest.approx(-0.21, abs=0.07) and y.max() == pytest.approx(0.21,
                                                                                       abs=0.07)
        _, info = env.reset(seed=1)
        assert np.all(env.unwrapped.rut_map() == 0.0)
        assert np.all(info["rut_depth_m"] == 0.0)
    finally:
        env.close()


def test_same_seed_same_trajectory_and_ruts():
    def run():
        env = gym.make(rover_env.ENV_ID, deformable_terrain=True, randomize=True,
                       slope_undulation_deg=5.0, grouser_height_m=0.01, grouser_count=12)
        try:
            infos = _drive(env, 15, seed=4, action=np.full(8, 0.3, np.float32))
            return (np.array([i["x_m"] for i in infos]), np.array([i["y_m"] for i in infos]),
                    env.unwrapped.rut_map())
        finally:
            env.close()

    a, b = run(), run()
    for u, v in zip(a, b, strict=True):
        np.testing.assert_array_equal(u, v)
    assert a[2].max() > 0.0


def test_option_off_is_the_single_pass_model(flat_run):
    """deformable_terrain=False: no grid, zero rut depths, zero rut map of the grid's shape, and
    the episode of an env without the argument (bit for bit). With the option on, the front
    wheels on fresh soil see exactly the single-pass forces until the rear wheels meet a rut."""
    env_on, infos_on = flat_run
    env = gym.make(rover_env.ENV_ID, slope_deg=0.0)
    try:
        infos = _drive(env, 30)
        assert env.unwrapped.rut_grid is None
        assert env.unwrapped.rut_map().shape == env_on.unwrapped.rut_map().shape
        assert np.all(env.unwrapped.rut_map() == 0.0)
        assert all(np.all(i["rut_depth_m"] == 0.0) for i in infos)
    finally:
        env.close()
    # before the rear wheels reach the ruts, the deformable run is the single-pass run exactly
    for a, b in zip(infos[:30], infos_on[:30], strict=True):
        assert a["x_m"] == b["x_m"] and np.array_equal(a["sinkage_m"], b["sinkage_m"])


def test_vector_env_steps_deformable_sub_envs_like_single_envs():
    kwargs = {"deformable_terrain": True, "randomize": True}
    envs = RoverSlopeTraverseVectorEnv(2, env_kwargs_per_env=[kwargs, {"randomize": True}])
    single = gym.make(rover_env.ENV_ID, **kwargs)
    try:
        envs.reset(seed=[5, 6])
        single.reset(seed=5)
        for _ in range(12):
            _, _, _, _, infos = envs.step(np.zeros((2, 8), np.float32))
            _, _, _, _, info = single.step(STRAIGHT)
        np.testing.assert_array_equal(infos["rut_depth_m"][0], info["rut_depth_m"])
        assert infos["x_m"][0] == info["x_m"]
        np.testing.assert_array_equal(envs.envs[0].rut_map(), single.unwrapped.rut_map())
        assert envs.envs[0].rut_map().max() > 0.0 and np.all(infos["rut_depth_m"][1] == 0.0)
    finally:
        envs.close()
        single.close()


def test_config_validates_the_option():
    assert EnvConfig().terrain.deformable is False
    assert EnvConfig.from_kwargs(deformable_terrain=np.bool_(True)).terrain.deformable is True
    for bad in (1, "yes", None):
        with pytest.raises(ValueError, match="deformable_terrain"):
            EnvConfig.from_kwargs(deformable_terrain=bad)
    # an arena the grid cannot cover at 1 cm: a clear error, not a 1 GB array
    with pytest.raises(ValueError, match="deformable_terrain.*MAX_GRID_CELLS"):
        EnvConfig.from_kwargs(deformable_terrain=True, goal_distance_m=40.0,
                              corridor_half_width_m=40.0)
    EnvConfig.from_kwargs(goal_distance_m=40.0, corridor_half_width_m=40.0)  # fine without it
    x_min, x_max, y_min, y_max = grid_bounds_m(3.0, 1.0, 0.5, 0.05)
    assert x_min < -1.0 and x_max > 3.9 and y_min <= -1.9 and y_max >= 1.9
    assert (x_max - x_min) * (y_max - y_min) / CELL_SIZE_M**2 < MAX_GRID_CELLS


def _wheel_state(x_m, y_m, z_m, yaw_rad=0.0):
    """One wheel's link state: at (x, y, z), axle along the yawed +y, at rest."""
    q = [0.0, 0.0, math.sin(yaw_rad / 2), math.cos(yaw_rad / 2)]
    return np.array([[x_m, y_m, z_m, *q, 0, 0, 0, 0, 0, 0]] * 4, dtype=float)


def test_grid_reads_fresh_soil_outside_and_records_nothing_there():
    grid = DeformationGrid(0.0, 1.0, -0.5, 0.5)
    params = kernel_parameters(SOIL_PRESETS["ishigami_lunar_simulant"],
                               WheelGeometry(0.09, 0.11), 9.81)
    rows = np.zeros((4, RUT_FLOOR_COLUMN + 4))
    rows[:, :RUT_FLOOR_COLUMN] = params
    normal = np.tile([0.0, 0.0, 1.0], (4, 1))
    ground = np.zeros(4)
    tel = np.zeros((13, 4))
    tel[2] = 0.02  # 2 cm below the floor
    # inside: the pass is recorded under the wheel, the 0.44 m further wheel reads it later
    state = _wheel_state(0.5, 0.0, 0.09 - 0.02)
    grid.write(state, normal, ground, rows, tel)
    assert grid.rut_map().max() == pytest.approx(0.02 - 8.26e5 * 0.02 / (5.03e8 * 0.02),
                                                  rel=0.01)
    behind = _wheel_state(0.5 - 0.03, 0.0, 0.09 - 0.02)
    grid.read(behind, normal, ground, rows)
    assert np.all(rows[:, RUT_FLOOR_COLUMN] > 0.0) and np.all(rows[:, RUT_FLOOR_COLUMN + 1] > 0)
    # outside: fresh soil (all four rut columns zero) and nothing written
    before = grid.rut_map()
    for x, y in ((-0.3, 0.0), (1.3, 0.0), (0.5, 0.8), (0.5, -0.8)):
        out = _wheel_state(x, y, 0.09 - 0.02)
        grid.read(out, normal, ground, rows)
        assert np.all(rows[:, RUT_FLOOR_COLUMN:] == 0.0)
        grid.write(out, normal, ground, rows, tel)
    np.testing.assert_array_equal(grid.rut_map(), before)
    grid.reset()
    assert np.all(grid.rut_map() == 0.0)


@pytest.mark.parametrize(("option", "slip", "beta"), [("slip_angle_sinkage", 0.2, 1.0),
                                                     ("skid_sinkage", -0.5, 0.0)])
def test_the_rut_records_the_pressure_of_the_contact_models_exponent(option, slip, beta):
    """A pass records the pressure k z^n_eff the kernel applied, the contact model's sinkage
    terms in n_eff: the rut's plastic part z - p / k_u scales by z^(delta n) in p."""
    from rover_env.terramechanics import ContactModel

    wheel, z = WheelGeometry(0.09, 0.11), 0.02
    plastic = {}
    for label, model in (("paper", ContactModel()), ("option", ContactModel(**{option: 0.5}))):
        grid = DeformationGrid(0.0, 1.0, -0.5, 0.5)
        rows = np.zeros((4, RUT_FLOOR_COLUMN + 4))
        rows[:, :RUT_FLOOR_COLUMN] = kernel_parameters(SOIL_PRESETS["ishigami_lunar_simulant"],
                                                       wheel, 9.81, model)
        tel = np.zeros((13, 4))
        tel[0], tel[1], tel[2] = slip, beta, z
        grid.write(_wheel_state(0.5, 0.0, 0.09 - z), np.tile([0.0, 0.0, 1.0], (4, 1)),
                   np.zeros(4), rows, tel)
        plastic[label] = grid.rut_map().max()
    n1 = SOIL_PRESETS["ishigami_lunar_simulant"].n1
    delta_n = 0.5 * (abs(math.sin(beta)) if option == "slip_angle_sinkage" else max(-slip, 0.0))
    assert n1 == 0.0 and delta_n > 0
    assert (z - plastic["option"]) / (z - plastic["paper"]) == pytest.approx(z ** delta_n,
                                                                            rel=1e-9)


def test_grid_and_reload_arguments_are_validated():
    with pytest.raises(ValueError, match="cell_size_m"):
        DeformationGrid(0.0, 1.0, 0.0, 1.0, cell_size_m=0.02)
    with pytest.raises(ValueError, match="x_max_m"):
        DeformationGrid(1.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="a_u_pa_m2"):
        ReloadParameters(0.0, 0.0)
    with pytest.raises(ValueError, match="k0_pa_m"):
        ReloadParameters(-1.0, 1e8)


def test_kernel_rut_columns_zero_is_the_single_pass_and_both_paths_agree():
    params = kernel_parameters(SOIL_PRESETS["ishigami_lunar_simulant"],
                               WheelGeometry(0.09, 0.11), 9.81)
    z = np.array([0.005, 0.028, 0.01, 0.02])
    s = np.array([0.1, 0.2, 0.3, -0.2])
    beta = np.array([0.1, -0.1, 0.05, 0.2])
    rows = np.tile(np.concatenate([params, [0.02, 1.0e7, 0.02, -0.005]]), (4, 1))
    rows[1, RUT_FLOOR_COLUMN:] = 0.0
    fast = np.array(kernel_rows(z, s, beta, rows, QUADRATURE_TABLE))
    np.testing.assert_allclose(fast, np.array(_kernel_rows_numpy(z, s, beta, rows,
                                                                 QUADRATURE_TABLE)),
                               rtol=1e-9, atol=1e-9)
    plain = np.array(kernel_rows(z, s, beta, np.tile(params, (4, 1)), QUADRATURE_TABLE))
    np.testing.assert_array_equal(fast[:, 1], plain[:, 1])  # zeros: bit for bit
    # a rut wall beside the ploughing face (left face, beta > 0) adds side force
    wall = rows[[0, 0]].copy()
    wall[1, RUT_FLOOR_COLUMN + 2] = 0.0
    f_y = np.array(kernel_rows(z[[0, 0]], s[[0, 0]], beta[[0, 0]], wall, QUADRATURE_TABLE))[1]
    assert abs(f_y[0]) > abs(f_y[1])


def test_held_out_deformable_is_a_separate_condition():
    from rover_env.conditions import CONDITION_NAMES, HELD_OUT_FAMILIES, get_condition

    cond = get_condition("held-out-deformable")
    assert cond.families[0]["deformable_terrain"] is True
    # the report's conditions and the held-out seeds -> families stay as they were
    assert "held-out-deformable" not in CONDITION_NAMES and len(HELD_OUT_FAMILIES) == 6
    assert get_condition("held-out").family_of_seed(7) == 1
    env = gym.make(rover_env.ENV_ID, condition="held-out-deformable")
    try:
        _, info = env.reset(seed=3)
        assert env.unwrapped.config.terrain.deformable
        assert info["condition_family"] == "deformable"
    finally:
        env.close()


def test_the_grid_records_the_rovers_wheels():
    from rover_env.config import EnvConfig
    from rover_env.deformable_terrain import grid_for_config

    assert DeformationGrid(0.0, 1.0, -0.5, 0.5, n_wheels=6).last_floor_m.shape == (6,)
    assert grid_for_config(EnvConfig()).last_floor_m.shape == (4,)
    with pytest.raises(ValueError, match="n_wheels=0"):
        DeformationGrid(0.0, 1.0, -0.5, 0.5, n_wheels=0)
