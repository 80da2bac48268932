"""The task apart from the Gymnasium plumbing (``rover_env/envs/task.py``): the episode draw,
the reward terms ``(reward, reward_info)``, the termination order and the bog-down detector,
tested on plain values without a simulation."""

from __future__ import annotations

import ast
import inspect
import math

import numpy as np
import pytest

from rover_env.config import DEFAULT_REWARD_WEIGHTS, EnvConfig
from rover_env.envs import task as task_mod
from rover_env.envs.task import (
    REWARD_NAMES,
    TERMINATION_REASONS,
    BogDownDetector,
    SlopeTraverseTask,
)
from rover_env.undulating_terrain import UndulatingSlopeTerrain


def _frame(x_m=0.0, y_m=0.0, roll_rad=0.0, pitch_rad=0.0) -> dict:
    return {"x_m": x_m, "y_m": y_m, "yaw_rad": 0.0, "roll_rad": roll_rad,
            "pitch_rad": pitch_rad, "speed_m_s": 0.0}


def test_reward_names_are_the_weights():
    assert REWARD_NAMES == tuple(f"reward_{k}" for k in DEFAULT_REWARD_WEIGHTS)


def test_reward_terms_and_their_sum():
    task = SlopeTraverseTask(EnvConfig.from_kwargs(reward_weights={"energy": 0.5}))
    reward, info = task.reward(progress_m=0.01, cross_track_error_m=0.2, energy_j=2.0,
                               reason=None)
    assert list(info) == list(REWARD_NAMES)
    assert info == pytest.approx({"reward_progress": 0.1, "reward_cross_track": -0.02,
                                  "reward_energy": -1.0, "reward_success": 0.0,
                                  "reward_failure": 0.0})
    assert reward == sum(info.values())
    _, info = task.reward(0.0, 0.0, 0.0, "goal_reached")
    assert (info["reward_success"], info["reward_failure"]) == (20.0, 0.0)
    for reason in TERMINATION_REASONS[1:]:
        _, info = task.reward(0.0, 0.0, 0.0, reason)
        assert (info["reward_success"], info["reward_failure"]) == (0.0, -20.0)


def test_termination_order():
    task = SlopeTraverseTask(EnvConfig())
    episode = task.episode  # goal at (3, 0), tolerance 0.2, corridor 1.0, tilt 45 deg
    tilt = math.radians(46.0)
    cases = [
        (_frame(x_m=3.1, y_m=0.1, roll_rad=tilt), "tipped_over"),
        (_frame(x_m=3.1, pitch_rad=-tilt), "tipped_over"),
        (_frame(x_m=3.0, y_m=0.1), "goal_reached"),
        (_frame(x_m=3.0, y_m=-0.3), "missed_goal"),
        (_frame(x_m=1.0, y_m=-1.01), "slid_downhill"),
        (_frame(x_m=1.0, y_m=1.01), "left_corridor_uphill"),
        (_frame(x_m=1.0, y_m=0.5), None),
    ]
    for frame, reason in cases:
        task.bog_down.reset(0.0)
        assert task.termination_reason(episode, frame) == reason, frame


def test_bog_down_detector_arms_after_time_or_progress():
    # a 3-step window at 1 s per step; armed after 0.05 m of progress or 10 s
    bog = BogDownDetector(window_steps=3, control_period_s=1.0, min_speed_m_s=0.01,
                          max_slip=0.9, arm_distance_m=0.05, arm_time_s=10.0)
    bog.reset(0.0)
    for step in range(1, 10):  # standing still, not armed yet
        bog.record(0.0, 0.0)
        assert not bog.bogged_down(0.0) and bog.armed_step is None, step
    bog.record(0.0, 0.0)
    assert bog.bogged_down(0.0) and bog.armed_step == 10
    # progress arms it: a full window of creeping ends the episode, a fast one does not
    bog.reset(1.0)
    for x in (1.02, 1.06):
        bog.record(x, 0.0)
        assert not bog.bogged_down(x)
    assert bog.armed_step == 2  # armed, but the window is not full yet
    bog.record(1.08, 0.0)
    assert not bog.bogged_down(1.08)  # 0.08 m in 3 s
    bog.record(1.04, 0.0)
    assert bog.bogged_down(1.04)  # backed up: 0.02 m over the last 3 s < 0.01 m/s
    # a reset forgets the arm and the windows
    bog.reset(0.0)
    assert bog.armed_step is None and bog.steps == 0


def test_bog_down_detector_slip_rule():
    bog = BogDownDetector(window_steps=2, control_period_s=1.0, min_speed_m_s=0.01,
                          max_slip=0.9, arm_distance_m=0.05, arm_time_s=10.0)
    bog.reset(0.0)
    for x, slip in ((0.5, 0.95), (1.0, 0.95)):  # fast, but spinning in place
        bog.record(x, slip)
        result = bog.bogged_down(x)
    assert result
    bog.reset(0.0)
    for x, slip in ((0.5, 0.95), (1.0, 0.8)):  # mean 0.875 <= 0.9
        bog.record(x, slip)
        result = bog.bogged_down(x)
    assert not result


def test_nominal_episode_draws_nothing():
    task = SlopeTraverseTask(EnvConfig.from_kwargs(slope_deg=12.0))
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    episode = task.draw_episode(rng)
    assert rng.bit_generator.state == state
    assert (episode.slope_deg, episode.goal_y_m, episode.start_x_m, episode.start_yaw_rad) == (
        12.0, 0.0, 0.0, 0.0)
    assert episode.terrain.slope_rad == pytest.approx(math.radians(12.0))


def test_randomized_episode_is_a_function_of_the_generator(monkeypatch):
    cfg = EnvConfig.from_kwargs(randomize=True, slope_undulation_deg=5.0,
                                traction_margin_range=(2.0, 3.0))
    a = SlopeTraverseTask(cfg).draw_episode(np.random.default_rng(4))
    b = SlopeTraverseTask(cfg).draw_episode(np.random.default_rng(4))
    c = SlopeTraverseTask(cfg).draw_episode(np.random.default_rng(5))
    assert a == b and a != c
    assert 2.0 <= a.traction_margin <= 3.0 and 5.0 <= a.slope_deg <= 20.0
    assert isinstance(a.terrain, UndulatingSlopeTerrain)
    assert a.terrain.phase_rad == a.undulation_phase_rad != 0.0
    monkeypatch.setattr(task_mod, "MAX_CONDITION_DRAWS", 5)  # (each draw solves for the margin)
    with pytest.raises(RuntimeError, match="no slope and soil in 5 draws"):
        SlopeTraverseTask(EnvConfig.from_kwargs(randomize=True,
                                                traction_margin_range=(50.0, 60.0))
                          ).draw_episode(np.random.default_rng(0))


def test_after_step_keeps_the_episode_bookkeeping():
    task = SlopeTraverseTask(EnvConfig())
    task.start_episode(task.nominal_episode(), x_m=0.0, energy_j=0.0)
    r1, info1, reason1 = task.after_step(_frame(x_m=0.01, y_m=0.1), 1.0, np.zeros(4))
    r2, info2, reason2 = task.after_step(_frame(x_m=0.03, y_m=0.1), 1.5, np.zeros(4))
    assert (reason1, reason2) == (None, None)
    assert info1["reward_progress"] == pytest.approx(0.1)  # 0.01 m at 10 per m
    assert info2["reward_progress"] == pytest.approx(0.2)  # the next 0.02 m
    assert info2["reward_energy"] == pytest.approx(-0.005)  # 0.5 J at 0.01 per J
    assert task.bog_down.steps == 2


def test_the_task_does_not_reach_into_the_env_or_gymnasium():
    tree = ast.parse(inspect.getsource(task_mod))
    imported = {node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {a.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                 for a in node.names}
    assert not any("slope_traverse" in m or "gymnasium" in m or m.endswith("sim")
                   for m in imported), imported
