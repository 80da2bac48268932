"""The traverse's classical baseline: cost map, A*, corner cutting, and the planned path."""

import math

import gymnasium as gym
import numpy as np
import pytest

from agents.path_planner import CostMapSettings, astar, cost_map, shortcut
from agents.registry import make_agent
from rover_env import TRAVERSE_ENV_ID
from rover_env.height_map import HeightMapTerrain
from rover_env.terrain_generators import CraterField
from rover_env.terrain_grid import TRAVERSE_GRID


def test_astar_goes_around_a_wall_and_the_shortcut_straightens_it():
    cost = np.zeros((30, 40))
    cost[5:30, 20] = np.inf  # a wall with a gap at the top rows 0-4
    path = astar(cost, (25, 5), (25, 35))
    assert path[0] == (25, 5) and path[-1] == (25, 35)
    assert all(np.isfinite(cost[c]) for c in path)
    assert min(r for r, _ in path) < 5  # through the gap
    legs = shortcut(cost, path)
    assert 3 <= len(legs) < len(path) / 4
    # free field: one straight leg
    assert shortcut(np.zeros((10, 10)), astar(np.zeros((10, 10)), (0, 0), (9, 9))) == [(0, 0),
                                                                                       (9, 9)]


def test_astar_climbs_no_steeper_than_its_limit():
    """A ramp rising 0.4 m per 1 m (21.8 deg) along +x: no move up it (diagonals 15.8 deg
    included); down it, fine."""
    cost = np.zeros((20, 20))
    height = np.tile(np.arange(20) * 0.1 * 0.4, (20, 1))  # 0.1 m cells
    settings = CostMapSettings(max_climb_deg=12.0)
    up = astar(cost, (10, 0), (10, 19), height, settings)
    assert up == [(10, 0), (10, 19)]  # no path: the straight line is returned
    down = astar(cost, (10, 19), (10, 0), height, settings)
    assert len(down) == 20  # downhill is allowed


def test_a_crater_is_impassable_and_the_plan_goes_around_it():
    grid = TRAVERSE_GRID
    xs, ys = grid.node_x_m()[None, :], grid.node_y_m()[:, None]
    crater = CraterField(1.0, (2.0, 2.0))
    heights = crater.profile_m(np.hypot(xs - 2.5, ys) / 1.0, 2.0)
    terrain = HeightMapTerrain(heights, grid.cell_size_m, grid.origin_m)
    cost, height, (x0, y0) = cost_map(terrain, 0.0)
    c = CostMapSettings().cell_m
    centre = (int(round((0.0 - y0) / c)), int(round((2.5 - x0) / c)))
    wall = (centre[0], int(round((2.5 - 0.8 - x0) / c)))  # the bowl's wall, 0.8 R out
    assert not np.isfinite(cost[wall])  # 31 deg: impassable (the floor is not, but unreachable)
    start = (centre[0], int(round((0.0 - x0) / c)))
    goal = (centre[0], int(round((5.0 - x0) / c)))
    path = astar(cost, start, goal, height)
    distance = [math.hypot(x0 + col * c - 2.5, y0 + row * c) for row, col in path]
    assert min(distance) > 1.0  # outside the rim


def test_the_planner_plans_a_path_from_the_rover_to_the_goal():
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-easy")
    agent = make_agent("path_planner", env)
    obs, _ = env.reset(seed=0)
    action, _ = agent.predict(obs, episode_start=np.array([True]))
    assert action.shape == env.action_space.shape and np.all(np.abs(action) <= 1.0)
    ep = env.unwrapped.task.episode
    path = agent.path_m
    assert np.linalg.norm(path[0]) < 0.1
    np.testing.assert_allclose(path[-1], (ep.goal_x_m, ep.goal_y_m))
    assert np.all(np.linalg.norm(np.diff(path, axis=0), axis=1) <= 0.15)
    env.close()


def test_the_planner_needs_its_env():
    with pytest.raises(ValueError, match="path_planner"):
        make_agent("path_planner", None)
