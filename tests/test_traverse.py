"""The traverse task (rover_env:RoverTraverse-v1): registration, episode draw, rewards and ends."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from rover_env import TRAVERSE_ENV_ID, TRAVERSE_MAX_EPISODE_STEPS
from rover_env.conditions import TRAVERSE_CONDITIONS, get_condition
from rover_env.config import EnvConfig
from rover_env.envs.traverse_task import (
    GOAL_BEARING_RANGE_DEG,
    PAD_RADII_M,
    TRAVERSE_TERMINATION_REASONS,
    TraverseTask,
)


def _frame(x_m=0.0, y_m=0.0, world_y_m=None, roll_rad=0.0, pitch_rad=0.0):
    return {"x_m": x_m, "y_m": y_m, "world_y_m": y_m if world_y_m is None else world_y_m,
            "yaw_rad": 0.0, "roll_rad": roll_rad, "pitch_rad": pitch_rad, "speed_m_s": 0.0}


def test_registered_with_its_time_limit_and_conditions():
    env = gym.make(TRAVERSE_ENV_ID)
    assert env.spec.max_episode_steps == TRAVERSE_MAX_EPISODE_STEPS
    assert env.unwrapped.config.terrain.height_map_name == "traverse_cratered"
    env.close()
    assert set(TRAVERSE_CONDITIONS) == {"traverse-easy", "traverse-hard", "traverse-drifts"}
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-drifts")
    assert env.unwrapped.config.soil.soil_map_name == "traverse_drifts"
    assert get_condition("traverse-easy") is TRAVERSE_CONDITIONS["traverse-easy"]
    env.close()


def test_the_traverse_needs_a_map_that_holds_its_goals():
    with pytest.raises(ValueError, match="height_map"):
        TraverseTask(EnvConfig())
    with pytest.raises(ValueError, match="goal_distance_m"):
        gym.make(TRAVERSE_ENV_ID, height_map="cratered", goal_distance_m=7.0)  # 7.6 m > 7.5


def test_episodes_replay_per_seed_with_goals_at_a_drawn_bearing_and_level_pads():
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-easy")
    bearings = []
    for seed in range(6):
        env.reset(seed=seed)
        ep = env.unwrapped.task.episode
        d = math.hypot(ep.goal_x_m, ep.goal_y_m)
        assert d == pytest.approx(5.0)
        bearing = math.degrees(math.atan2(ep.goal_y_m, ep.goal_x_m))
        assert abs(bearing) <= GOAL_BEARING_RANGE_DEG
        bearings.append(bearing)
        # start and goal on the base plane (pads)
        t = ep.terrain
        cos_a, tan_a = math.cos(math.radians(ep.slope_deg)), math.tan(math.radians(ep.slope_deg))
        for px, py in ((0.0, 0.0), (ep.goal_x_m, ep.goal_y_m * cos_a)):
            ang = np.linspace(0, 2 * np.pi, 12)
            x = px + 0.9 * PAD_RADII_M[0] * np.cos(ang)
            y = py + 0.9 * PAD_RADII_M[0] * np.sin(ang)
            np.testing.assert_allclose(t.height_m(x, y), y * tan_a, atol=1e-5)
    assert len(set(np.round(bearings, 6))) == 6
    a = [env.reset(seed=3)[0] for _ in range(2)]
    np.testing.assert_array_equal(a[0], a[1])
    env.close()


def test_the_pads_are_firm_ground_on_a_drawn_soil_map():
    """On traverse-drifts the start and the goal are on the crust (soil 0) within the outer pad
    radius, while drifts cover the map elsewhere."""
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-drifts")
    try:
        for seed in range(8):
            env.reset(seed=seed)
            ep = env.unwrapped.task.episode
            cos_a = math.cos(math.radians(ep.slope_deg))
            assert 0.1 < ep.soil_map.cover_fraction(1) < 0.4
            ang = np.linspace(0, 2 * np.pi, 16)
            for px, py in ((0.0, 0.0), (ep.goal_x_m, ep.goal_y_m * cos_a)):
                for r in (0.0, 0.5, 0.95 * PAD_RADII_M[1]):
                    index = ep.soil_map.index_at(px + r * np.cos(ang), py + r * np.sin(ang))
                    assert not index.any()
    finally:
        env.close()


def test_some_episodes_have_a_crater_across_the_straight_line():
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-easy")
    lows = []
    for seed in range(12):
        env.reset(seed=seed)
        ep = env.unwrapped.task.episode
        u = np.linspace(0.3, 0.7, 41)
        cos_a, tan_a = math.cos(math.radians(ep.slope_deg)), math.tan(math.radians(ep.slope_deg))
        y = u * ep.goal_y_m * cos_a
        relief = ep.terrain.height_m(u * ep.goal_x_m, y) - y * tan_a
        lows.append(float(relief.min()))
    blocked = sum(low < -0.2 for low in lows)  # a 1.6-2.2 m crater is 0.3-0.4 m deep
    assert 2 <= blocked <= 10
    env.close()


def test_rewards_and_ends_on_the_distance_to_the_goal():
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-easy")
    env.reset(seed=1)
    task = env.unwrapped.task
    ep = task.episode
    gx, gy = ep.goal_x_m, ep.goal_y_m
    # one metre closer along the line: progress 10 per m, on the line no cross-track error
    d0 = math.hypot(gx, gy)
    f = _frame(gx / d0, gy / d0)
    energy = 0.0  # the drive energy at the reset
    reward, info, reason = task.after_step(f, energy, np.zeros(4))
    assert reason is None
    assert info["reward_progress"] == pytest.approx(10.0)
    assert task.cross_track_error_m(f) == pytest.approx(0.0, abs=1e-12)
    assert task.cross_track_error_m(_frame(0.0, 1.0)) == pytest.approx(abs(gx) / d0)
    assert task.after_step(_frame(gx + 0.1, gy), energy, np.zeros(4))[2] == "goal_reached"
    assert task.after_step(_frame(-2.0, 0.0), energy, np.zeros(4))[2] == "left_map"
    assert task.after_step(_frame(1.0, 0.0, roll_rad=1.0), energy, np.zeros(4))[2] == \
        "tipped_over"
    assert set(TRAVERSE_TERMINATION_REASONS) == {"goal_reached", "tipped_over", "left_map",
                                                 "bogged_down"}
    env.close()


def test_check_env_and_info():
    env = gym.make(TRAVERSE_ENV_ID, condition="traverse-drifts", height_scan=True)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert np.all(np.isfinite(obs))
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample() * 0)
    assert np.isfinite(reward) and info["cross_track_error_m"] >= 0.0
    env.close()


def test_evaluate_scores_the_traverse_by_env_and_refuses_the_other_tasks_conditions(tmp_path,
                                                                                 capsys):
    import csv

    from train import evaluate

    out = tmp_path / "t"
    evaluate.main(["--env", TRAVERSE_ENV_ID, "--policy", "closed_loop", "--episodes", "1",
                   "--conditions", "traverse-easy", "--workers", "1", "--no-progress-bar",
                   "--out", str(out)])
    with open(out / "episodes.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["condition"] for r in rows] == ["traverse-easy"]
    assert rows[0]["termination_reason"] in (*TRAVERSE_TERMINATION_REASONS, "time_limit")
    with pytest.raises(SystemExit):
        evaluate.main(["--env", TRAVERSE_ENV_ID, "--conditions", "nominal", "--out",
                       str(tmp_path / "x")])
    assert "not a condition of --env" in capsys.readouterr().err
