"""Height maps and soil maps reach the slope task: config keywords, per-episode draws, the
contact reading the soil under each wheel, and the plane case against the uniform slope."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from rover_env import ENV_ID
from rover_env.config import EnvConfig
from rover_env.height_map import HeightMapTerrain
from rover_env.soil_map import SOIL_MAP_RECIPES, SoilMap, SoilMapRecipe
from rover_env.terrain import SlopeTerrain
from rover_env.terrain_generators import TERRAIN_RECIPES, TerrainRecipe
from rover_env.terrain_grid import COURSE_GRID
from rover_env.terramechanics import SOIL_PRESETS

STEPS = 40


def _rollout(env, seed, steps=STEPS):
    """Observations of ``steps`` control steps of a fixed action (forward, slight steer)."""
    obs, _ = env.reset(seed=seed)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    action[: env.unwrapped.config.rover.spec.n_steered] = 0.2
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(action)
        out.append(obs)
    return np.array(out)


def test_the_default_config_has_no_maps():
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    episode = env.unwrapped.task.episode
    assert isinstance(episode.terrain, SlopeTerrain) and episode.soil_map is None
    assert env.unwrapped.sim.soil_map is None
    env.close()


def test_map_keywords_take_preset_names_and_round_trip():
    cfg = EnvConfig.from_kwargs(height_map="cratered", soil_map="drifts")
    assert cfg.terrain.height_map == TERRAIN_RECIPES["cratered"]
    assert cfg.soil.soil_map == SOIL_MAP_RECIPES["drifts"]
    kwargs = cfg.to_kwargs()
    assert kwargs["height_map"] == "cratered" and kwargs["soil_map"] == "drifts"
    assert EnvConfig.from_kwargs(**kwargs) == cfg
    assert EnvConfig.keyword_paths()["height_map"] == "terrain.height_map"
    assert EnvConfig.keyword_paths()["soil_map"] == "soil.soil_map"


@pytest.mark.parametrize("kwargs, keyword", [
    (dict(height_map="moon"), "height_map"),
    (dict(height_map=3.0), "height_map"),
    (dict(soil_map="swamp"), "soil_map"),
    (dict(height_map="dunes", slope_undulation_deg=5.0), "slope_undulation_deg"),
    (dict(height_map="cratered", goal_distance_m=12.0), "height_map"),  # course off the map
    (dict(soil_map=SoilMapRecipe(COURSE_GRID, drift="snow_us")), "soil_map"),  # cannot carry
])
def test_bad_maps_are_refused_naming_the_keyword(kwargs, keyword):
    with pytest.raises(ValueError, match=keyword):
        EnvConfig.from_kwargs(**kwargs)


def test_a_recipe_is_drawn_per_seed_and_replays_exactly():
    env = gym.make(ENV_ID, height_map="mixed", soil_map="drifts")
    env.reset(seed=3)
    heights = env.unwrapped.sim.terrain.heights_m.copy()
    soils = env.unwrapped.sim.soil_map.indices.copy()
    env.reset(seed=4)
    assert not np.array_equal(env.unwrapped.sim.terrain.heights_m, heights)
    assert not np.array_equal(env.unwrapped.sim.soil_map.indices, soils)
    a = _rollout(env, 3)
    assert np.array_equal(env.unwrapped.sim.terrain.heights_m, heights)
    assert np.array_equal(env.unwrapped.sim.soil_map.indices, soils)
    b = _rollout(env, 3)
    np.testing.assert_array_equal(a, b)
    env.close()


def test_the_recipe_takes_the_episode_slope():
    env = gym.make(ENV_ID, height_map="rocky", randomize=True)
    for seed in (0, 1):
        env.reset(seed=seed)
        episode = env.unwrapped.task.episode
        assert isinstance(episode.terrain, HeightMapTerrain)
        # rocks sit on the base plane: the least-squares plane is the episode's slope
        assert math.degrees(episode.terrain.slope_along_y_rad) == pytest.approx(
            episode.slope_deg, abs=0.1)
    env.close()


def test_a_plane_height_map_drives_as_the_uniform_slope():
    """Bilinear heights and central-difference normals are exact on a plane: the rover on a
    featureless 10 deg height map follows the SlopeTerrain run up to float32 heights."""
    plane = gym.make(ENV_ID)
    mapped = gym.make(ENV_ID, height_map=TerrainRecipe(COURSE_GRID))
    a, b = _rollout(plane, 0, 60), _rollout(mapped, 0, 60)
    np.testing.assert_allclose(b, a, atol=2e-3)
    fa, fb = plane.unwrapped.sim.slope_frame(), mapped.unwrapped.sim.slope_frame()
    assert fb["x_m"] == pytest.approx(fa["x_m"], abs=1e-3)
    assert fb["y_m"] == pytest.approx(fa["y_m"], abs=1e-3)
    plane.close()
    mapped.close()


def test_a_uniform_soil_map_of_the_nominal_soil_changes_nothing():
    soil = SOIL_PRESETS["ishigami_lunar_simulant"]
    plain = gym.make(ENV_ID)
    mapped = gym.make(ENV_ID, soil_map=SoilMap.uniform(soil, COURSE_GRID))
    np.testing.assert_array_equal(_rollout(plain, 1), _rollout(mapped, 1))
    plain.close()
    mapped.close()


def test_each_wheel_reads_the_soil_under_it():
    """Crust on one side of x = 0.3 m, drift beyond: the contact gives each wheel the rows of
    the soil under its centre, and a looser soil sinks a parked rover's wheels deeper."""
    crust, drift = SOIL_PRESETS["lete_sand"], SOIL_PRESETS["dry_sand_lll"]
    grid = COURSE_GRID
    indices = (grid.node_x_m()[None, :] > 0.3).astype(np.uint8) * np.ones((grid.ny, 1),
                                                                            dtype=np.uint8)
    split = SoilMap(indices, (crust, drift), grid.cell_size_m, grid.origin_m)
    env = gym.make(ENV_ID, soil_map=split)
    env.reset(seed=0)
    contact = env.unwrapped.sim.contact
    x = np.array([0.0, 0.6, 0.0, 0.6])
    rows = contact.mapped_soil_rows(x, np.zeros(4))
    crust_rows = SoilMap.uniform(crust, grid)
    np.testing.assert_array_equal(rows[0], rows[2])
    np.testing.assert_array_equal(rows[1], rows[3])
    assert not np.array_equal(rows[0], rows[1])
    contact.soil_map = crust_rows
    np.testing.assert_array_equal(contact.mapped_soil_rows(x, np.zeros(4))[1], rows[0])
    env.close()

    def parked_sinkage(soil_map):
        e = gym.make(ENV_ID, slope_deg=0.0, soil_map=soil_map, nominal_wheel_speed_rad_s=0.0)
        e.reset(seed=0)
        for _ in range(20):  # the zero action: wheels at the nominal speed, here 0
            _, _, _, _, info = e.step(np.zeros(e.action_space.shape, dtype=np.float32))
        e.close()
        return info["sinkage_m"]

    firm = parked_sinkage(SoilMap.uniform(crust, grid))
    loose = parked_sinkage(SoilMap.uniform(drift, grid))
    assert np.all(loose > firm + 1e-3)


def test_check_env_passes_on_maps():
    env = gym.make(ENV_ID, height_map="mixed", soil_map="drifts")
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


# ---------------------------------------------------------------------- the height scan
def test_the_height_scan_reads_the_plane_in_the_heading_frame():
    """On a uniform 10 deg slope heading +x the scan rises to the left (uphill, +y) by
    tan(10 deg) per metre and is level along the heading; turned to heading +y it rises
    ahead instead."""
    from rover_env.height_scan import HeightScan

    scan = HeightScan(rows=3, cols=5, spacing_m=0.2, ahead_m=0.5)
    slope = SlopeTerrain(math.radians(10.0))
    x, y = scan.points_heading_frame_m()
    assert x[0] == pytest.approx(0.7) and x[-1] == pytest.approx(0.3)  # farthest row first
    assert y[0] == pytest.approx(0.4) and y[4] == pytest.approx(-0.4)  # each row left to right
    np.testing.assert_allclose(scan.read(slope, (1.0, 0.5), 0.0), y * math.tan(math.radians(10)),
                               atol=1e-12)
    np.testing.assert_allclose(scan.read(slope, (1.0, 0.5), math.pi / 2),
                               x * math.tan(math.radians(10)), atol=1e-12)
    with pytest.raises(ValueError, match="rows"):
        HeightScan(rows=0)
    with pytest.raises(ValueError, match="spacing_m"):
        HeightScan(spacing_m=-0.1)


def test_the_height_scan_joins_the_observation_with_the_sensing_noise():
    from rover_env.envs.observation import observation_layout, observation_table
    from rover_env.height_scan import HeightScan

    plain = gym.make(ENV_ID)
    env = gym.make(ENV_ID, height_scan=True, height_map="rocky")
    assert env.observation_space.shape == (plain.observation_space.shape[0] + 81,)
    spec = env.unwrapped.config.rover.spec
    start, stop = observation_layout(observation_table(spec, HeightScan()))["height_scan_m"]
    obs, _ = env.reset(seed=2)
    pose = env.unwrapped.sim.pose()
    heading = env.unwrapped.sim.slope_frame(pose)["yaw_rad"]
    exact = HeightScan().read(env.unwrapped.sim.terrain, pose.position_m[:2], heading)
    np.testing.assert_allclose(obs[start:stop], exact, atol=5e-3)  # the rover's yaw ~ 0
    # the rest is the observation of the same env without the scan, exactly
    no_scan = gym.make(ENV_ID, height_map="rocky")
    np.testing.assert_array_equal(obs[:start], no_scan.reset(seed=2)[0])
    no_scan.close()
    noisy = gym.make(ENV_ID, height_scan=True, sensing="realistic")
    a, b = noisy.reset(seed=5)[0], noisy.reset(seed=5)[0]
    np.testing.assert_array_equal(a, b)
    ideal_scan = gym.make(ENV_ID, height_scan=True).reset(seed=5)[0][start:stop]
    err = a[start:stop] - ideal_scan
    assert 0.003 < float(np.std(err)) < 0.03  # 1 cm per point
    check_env(env.unwrapped, skip_render_check=True)
    for e in (plain, env, noisy):
        e.close()


def test_info_on_maps_has_the_soil_and_the_slope_under_each_wheel():
    plain = gym.make(ENV_ID)
    _, info = plain.reset(seed=0)
    assert "wheel_soil_index" not in info  # the plane slope: the info as before
    plain.close()
    env = gym.make(ENV_ID, height_map=TerrainRecipe(COURSE_GRID), soil_map="drifts")
    _, info = env.reset(seed=0)
    assert info["wheel_soil_index"].shape == (4,)
    assert set(info["wheel_soil_index"].tolist()) <= {0, 1}
    # a featureless 10 deg map: 10 deg under every wheel
    np.testing.assert_allclose(info["wheel_ground_slope_deg"], 10.0, atol=0.01)
    env.close()
