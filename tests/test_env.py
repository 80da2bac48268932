"""Tests of the RoverSlopeTraverse-v1 environment: API conformance (Gymnasium and SB3
checkers), observations finite and inside the space, seeding, randomization, argument
validation, reward bookkeeping, termination, rendering and registration.

The model for these is dm_control's ``suite_test.py``: finite observations matching the spec,
same seed -> same trajectory, randomized starts, and no observation that stays constant.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

from rover_env import ENV_ID
from rover_env.envs.slope_traverse import (
    DEFAULT_REWARD_WEIGHTS,
    OBSERVATION_LAYOUT,
    PAPER_WHEEL_SPEED_RAD_S,
    REWARD_NAMES,
    TERMINATION_REASONS,
    RoverSlopeTraverseEnv,
)
from rover_env.terramechanics import SOIL_PRESETS

REWARD_KEYS = REWARD_NAMES
INFO_KEYS = ("x_m", "y_m", "yaw_rad", "speed_m_s", "slip_ratio", "slip_angle_rad", "sinkage_m",
             "energy_j", "is_success", "cross_track_error_m", "goal_y_m", "termination_reason",
             "soil", "slope_deg", "traction_margin", "condition_family") + REWARD_KEYS

# Observation bounds of +-inf (velocities, goal vector) are deliberate: Gymnasium warns.
pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")


def _straight_action(env: RoverSlopeTraverseEnv, wheel_speed_rad_s: float) -> np.ndarray:
    """Zero steering, all four wheels at ``wheel_speed_rad_s``."""
    return env.unwrapped.action_scaling.action(0.0, wheel_speed_rad_s)


def _rollout(env, seed: int, n_steps: int):
    """Observations and rewards of ``n_steps`` seeded random actions (stops at an end)."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    observations, rewards = [obs], []
    for _ in range(n_steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards)


@pytest.fixture
def env():
    e = RoverSlopeTraverseEnv()
    yield e
    e.close()


# ---------------------------------------------------------------------- API conformance
@pytest.mark.parametrize(("randomize", "render_mode"), [(False, None), (True, "rgb_array")])
def test_gymnasium_check_env_headless(randomize, render_mode, monkeypatch):
    """check_env as a user calls it, render check included, on a machine without a display:
    it builds the env in every advertised render mode, so "human" is not advertised there.
    Its only warnings are the deliberate infinite observation bounds."""
    from gymnasium.utils.env_checker import check_env

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    e = gym.make(ENV_ID, randomize=randomize, render_mode=render_mode)
    e.action_space.seed(0)  # the checker samples an action before it seeds the action space
    try:
        assert e.unwrapped.metadata["render_modes"] == ["rgb_array"]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(e.unwrapped)
    finally:
        e.close()
    messages = sorted({re.sub(r"\x1b\[[0-9;]*m", "", str(w.message)) for w in caught})
    assert messages == [
        "WARN: A Box observation space maximum value is infinity. This is probably too high.",
        "WARN: A Box observation space minimum value is -infinity. This is probably too low.",
    ]


def test_human_render_mode_is_advertised_with_a_display(monkeypatch):
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setenv("DISPLAY", ":0")
    e = RoverSlopeTraverseEnv()  # (no GUI opens before reset)
    assert e.metadata["render_modes"] == ["human", "rgb_array"]
    monkeypatch.delenv("DISPLAY")
    with pytest.raises(RuntimeError, match="render_mode='human' needs a display"):
        RoverSlopeTraverseEnv(render_mode="human")
    assert RoverSlopeTraverseEnv.metadata["render_modes"] == ["human", "rgb_array"]


def test_sb3_check_env():
    from stable_baselines3.common.env_checker import check_env

    e = RoverSlopeTraverseEnv(randomize=True)
    e.action_space.seed(0)  # the checker seeds reset() but samples actions unseeded
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # SB3 warnings flag spaces its algorithms mishandle
            check_env(e, warn=True)
    finally:
        e.close()


def test_spaces_and_layout(env):
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (8,), np.float32)
    assert env.observation_space.shape == (28,)
    assert env.observation_space.dtype == np.float32
    covered = sorted(i for a, b in OBSERVATION_LAYOUT.values() for i in range(a, b))
    assert covered == list(range(28))


def test_registered_time_limit_truncates_not_terminates():
    e = gym.make(ENV_ID)
    try:
        assert e.spec.max_episode_steps == 600
        e.close()
        e = gym.make(ENV_ID, max_episode_steps=3)
        e.reset(seed=0)
        action = _straight_action(e.unwrapped, PAPER_WHEEL_SPEED_RAD_S)
        ends = [e.step(action)[2:4] for _ in range(3)]
        assert ends == [(False, False), (False, False), (False, True)]
    finally:
        e.close()


def test_gym_make_in_fresh_process():
    code = ("import gymnasium as gym; e = gym.make('rover_env:RoverSlopeTraverse-v1'); "
            "o, _ = e.reset(seed=0); assert o.shape == (28,); e.close()")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr


# ---------------------------------------------------------------------- observations
def test_observations_finite_in_space_and_not_constant():
    e = RoverSlopeTraverseEnv(randomize=True)
    try:
        observations = []
        for seed in range(3):
            obs, _ = _rollout(e, seed, 60)
            observations.append(obs)
        obs = np.concatenate(observations)
        assert np.all(np.isfinite(obs))
        assert all(e.observation_space.contains(o) for o in obs)
        assert np.all(obs.std(axis=0) > 0), "an observation component stays constant"
    finally:
        e.close()


def test_info_has_required_keys(env):
    _, info = env.reset(seed=0)
    assert set(INFO_KEYS) <= set(info)
    env.action_space.seed(0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert set(INFO_KEYS) <= set(info)
    for key in ("slip_ratio", "slip_angle_rad", "sinkage_m"):
        assert info[key].shape == (4,)
    assert info["soil"] == SOIL_PRESETS["ishigami_lunar_simulant"]
    assert info["slope_deg"] == 10.0
    assert info["energy_j"] > 0.0


# ---------------------------------------------------------------------- seeding, randomization
def test_same_seed_same_trajectory():
    e1, e2 = RoverSlopeTraverseEnv(randomize=True), RoverSlopeTraverseEnv(randomize=True)
    try:
        obs_a, rew_a = _rollout(e1, 7, 50)
        _rollout(e1, 8, 10)  # another episode in between: the reused sim must not remember it
        obs_b, rew_b = _rollout(e1, 7, 50)
        obs_c, rew_c = _rollout(e2, 7, 50)  # a fresh environment
        assert len(obs_a) > 20
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(obs_a, obs_c)
        np.testing.assert_array_equal(rew_a, rew_b)
        np.testing.assert_array_equal(rew_a, rew_c)
    finally:
        e1.close()
        e2.close()


def test_randomize_different_seeds_give_different_conditions():
    e = RoverSlopeTraverseEnv(randomize=True)
    try:
        conditions = []
        for seed in range(5):
            _, info = e.reset(seed=seed)
            conditions.append((info["slope_deg"], info["soil"], info["goal_y_m"], info["y_m"]))
        slopes, soils, goals, starts = zip(*conditions, strict=True)
        assert len(set(slopes)) == 5 and all(5.0 <= s <= 20.0 for s in slopes)
        assert len(set(soils)) == 5
        assert len(set(goals)) == 5 and all(abs(g) <= 0.5 for g in goals)
        assert len(set(starts)) == 5
    finally:
        e.close()


def test_nominal_condition_without_randomize(env):
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        assert info["slope_deg"] == 10.0
        assert info["goal_y_m"] == 0.0
        assert info["x_m"] == pytest.approx(0.0, abs=1e-9)
        assert info["y_m"] == pytest.approx(0.0, abs=1e-9)


def test_random_actions_over_randomized_conditions_never_nan():
    e = RoverSlopeTraverseEnv(randomize=True, slope_deg_range=(0.0, 30.0))
    try:
        e.reset(seed=123)
        e.action_space.seed(123)
        reasons = set()
        for _ in range(2000):
            obs, reward, terminated, truncated, info = e.step(e.action_space.sample())
            assert np.all(np.isfinite(obs)) and math.isfinite(reward)
            assert np.all(np.isfinite(info["sinkage_m"])) and math.isfinite(info["energy_j"])
            if terminated or truncated:
                reasons.add(info["termination_reason"])
                e.reset()
        assert reasons <= set(TERMINATION_REASONS) | {None}
    finally:
        e.close()


# ---------------------------------------------------------------------- arguments
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"slope_deg": -5}, "slope_deg"),
        ({"slope_deg": 75.0}, "slope_deg"),
        ({"soil": "mud"}, "soil"),
        ({"control_period_s": 0.105}, "control_period_s"),
        ({"control_period_s": 0.0}, "control_period_s"),
        ({"physics_dt_s": 0.05}, "physics_dt_s"),
        ({"render_mode": "x"}, "render_mode"),
        ({"max_wheel_speed_rad_s": 5.0}, "max_wheel_speed_rad_s"),
        ({"max_steering_deg": 120.0}, "max_steering_deg"),
        ({"goal_distance_m": float("nan")}, "goal_distance_m"),
        ({"slope_deg_range": (20.0, 5.0)}, "slope_deg_range"),
        ({"soil_ranges": {"stickiness": (0.5, 1.5)}}, "soil_ranges"),
        ({"soil_ranges": {"friction_angle_rad": (0.5, 3.0)}}, "soil_ranges"),
        ({"reward_weights": {"speed": 1.0}}, "reward_weights"),
        ({"reward_weights": {"energy": -1.0}}, "reward_weights"),
        ({"start_pose_noise": 0.1}, "start_pose_noise"),
        ({"randomize": "yes"}, "randomize"),
    ],
)
def test_invalid_kwargs_raise_value_error_naming_argument(kwargs, name):
    with pytest.raises(ValueError, match=name) as excinfo:
        RoverSlopeTraverseEnv(**kwargs)
    (value,) = kwargs.values()
    if not isinstance(value, (dict, tuple, float)) or isinstance(value, bool):
        assert repr(value) in str(excinfo.value)


def test_invalid_kwargs_through_gym_make():
    with pytest.raises(ValueError, match="slope_deg=-5"):
        gym.make(ENV_ID, slope_deg=-5)


def test_soil_parameters_instance_accepted():
    soil = SOIL_PRESETS["dry_sand_lll"]
    e = RoverSlopeTraverseEnv(soil=soil, slope_deg=5.0)
    try:
        _, info = e.reset(seed=0)
        assert info["soil"] is soil and info["slope_deg"] == 5.0
    finally:
        e.close()


def test_render_fps_follows_control_period():
    e = RoverSlopeTraverseEnv(control_period_s=0.05)
    try:
        assert e.metadata["render_fps"] == 20
        assert RoverSlopeTraverseEnv.metadata["render_fps"] == 10
    finally:
        e.close()


# ---------------------------------------------------------------------- actions
def test_actions_clipped_and_non_finite_rejected(env):
    env.reset(seed=0)
    obs_big = env.step(np.full(8, 5.0, dtype=np.float32))[0]
    env.reset(seed=0)
    obs_one = env.step(np.ones(8, dtype=np.float32))[0]
    np.testing.assert_array_equal(obs_big, obs_one)
    bad = np.zeros(8, dtype=np.float32)
    bad[3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        env.step(bad)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(7, dtype=np.float32))


# ---------------------------------------------------------------------- reward, termination
def _assert_terms_add_up(reward, info):
    total = 0.0
    for key in REWARD_KEYS:
        total += info[key]
    assert reward == total


def test_reward_terms_add_up_and_success_ends_episode():
    e = RoverSlopeTraverseEnv(goal_distance_m=0.3)
    try:
        e.reset(seed=0)
        action = _straight_action(e, PAPER_WHEEL_SPEED_RAD_S)
        for _ in range(100):
            _, reward, terminated, truncated, info = e.step(action)
            _assert_terms_add_up(reward, info)
            assert not truncated
            if terminated:
                break
        assert terminated and info["termination_reason"] == "goal_reached"
        assert info["is_success"] is True
        assert info["reward_success"] == DEFAULT_REWARD_WEIGHTS["success"]
        assert info["reward_failure"] == 0.0
    finally:
        e.close()


def test_failure_terminations():
    # Standing still: never armed by progress, so the bog-down rule arms after bog_arm_time_s
    # and ends the episode at once (no progress over the last 3 s).
    e = RoverSlopeTraverseEnv()
    try:
        e.reset(seed=0)
        steps = 0
        terminated = False
        stop = _straight_action(e, 0.0)
        while not terminated and steps < 200:
            _, reward, terminated, _, info = e.step(stop)
            _assert_terms_add_up(reward, info)
            steps += 1
        assert info["termination_reason"] == "bogged_down"
        assert steps == round(e.config.task.bog_arm_time_s / e.config.task.control_period_s)
        assert info["reward_failure"] == -DEFAULT_REWARD_WEIGHTS["failure"]
        assert info["is_success"] is False
    finally:
        e.close()
    # Driving straight in a narrow corridor: slides out of it downhill.
    e = RoverSlopeTraverseEnv(corridor_half_width_m=0.03, goal_tolerance_m=0.02)
    try:
        e.reset(seed=0)
        action = _straight_action(e, PAPER_WHEEL_SPEED_RAD_S)
        for _ in range(200):
            _, reward, terminated, _, info = e.step(action)
            if terminated:
                break
        assert info["termination_reason"] == "slid_downhill"
        assert info["y_m"] < -0.03
    finally:
        e.close()


def test_careful_launch_is_not_ended_by_the_bog_down_rule():
    """Standing still for 5 s, then backing up 2 s before driving: round 1's rule ended this
    at 3 s; now the rule arms only after 0.05 m of progress (or 10 s)."""
    e = RoverSlopeTraverseEnv()
    try:
        e.reset(seed=0)
        plan = ([_straight_action(e, 0.0)] * 50 + [_straight_action(e, -0.5)] * 20
                + [_straight_action(e, 2.0)] * 60)
        for k, action in enumerate(plan):
            _, _, terminated, truncated, info = e.step(action)
            assert not (terminated or truncated), (k, info["termination_reason"])
        assert info["x_m"] > 0.1
    finally:
        e.close()


def test_zero_action_drives_straight_at_the_nominal_speed():
    e = RoverSlopeTraverseEnv(slope_deg=0.0)
    try:
        e.reset(seed=0)
        for _ in range(30):
            _, _, _, _, info = e.step(np.zeros(8, dtype=np.float32))
        speeds = e.sim.telemetry.wheel_speed_rad_s
        np.testing.assert_allclose(speeds, PAPER_WHEEL_SPEED_RAD_S, rtol=1e-3)
        assert info["x_m"] > 0.15 and abs(info["y_m"]) < 0.01
    finally:
        e.close()


def test_paper_case_a_straight_drive_slides_downhill(env):
    """Case A: 12 rpm, no steering, along the contour of the 10 deg slope: the rover slips
    downhill (y decreases) while it advances."""
    _, info0 = env.reset(seed=0)
    action = _straight_action(env, PAPER_WHEEL_SPEED_RAD_S)
    ys = []
    for _ in range(100):  # 10 s
        _, _, terminated, _, info = env.step(action)
        ys.append(info["y_m"])
        assert not terminated
    assert info["x_m"] > 0.5
    assert info["y_m"] < info0["y_m"] - 0.05
    assert ys[-1] < ys[len(ys) // 2] < ys[0]


# ---------------------------------------------------------------------- rendering
def test_rgb_array_frame():
    e = RoverSlopeTraverseEnv(render_mode="rgb_array", render_width=160, render_height=120)
    try:
        e.reset(seed=0)
        e.action_space.seed(0)
        e.step(e.action_space.sample())
        frame = e.render()
        assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
        assert frame.std() > 10.0, "blank frame"
        # The rover (grey/white) stands in the middle of the sand-coloured frame.
        centre = frame[40:100, 50:110].astype(float)
        sand = np.array([0.76, 0.66, 0.47]) * 255
        assert np.abs(centre - sand).sum(axis=-1).max() > 100.0
    finally:
        e.close()
