"""Longer checks, run by `make test-slow` (not by `make test`)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from agents import FixedSteeringAgent, SlipCompensatingController
from agents.best_fixed import search_best_fixed
from agents.rollout import run_episode
from rover_env import ENV_ID
from rover_env.units import PAPER_WHEEL_RPM, rad_s_to_rpm

pytestmark = pytest.mark.slow


def test_full_grid_best_fixed_on_the_nominal_condition():
    """The default 5-deg grid at both wheel speeds (242 episodes, about 100 s): the README's
    figures (front 10 / rear 10 deg at 2.5 rad/s, 0.040 m; 12 candidates succeed)."""
    results = search_best_fixed(10.0)
    best = results[0]
    assert (best.front_deg, best.rear_deg) == (10.0, 10.0)
    assert best.wheel_rpm == pytest.approx(rad_s_to_rpm(2.5))
    assert best.mean_cross_track_error_m == pytest.approx(0.040, abs=0.002)
    assert sum(r.success for r in results) == 12


def test_closed_loop_beats_best_fixed_on_randomized_conditions():
    """The benchmark's randomized condition (realistic sensing, margin >= 2), 30 seeds."""
    env = gym.make(ENV_ID, condition="randomized")
    try:
        closed = [run_episode(SlipCompensatingController(), env, seed) for seed in range(30)]
        fixed = [run_episode(FixedSteeringAgent(10.0, 10.0, PAPER_WHEEL_RPM), env, seed) for seed in range(30)]
    finally:
        env.close()
    closed_rate = np.mean([o["success"] for o in closed])
    fixed_rate = np.mean([o["success"] for o in fixed])
    assert closed_rate == pytest.approx(25 / 30, abs=0.01)
    assert fixed_rate == pytest.approx(5 / 30, abs=0.01)
