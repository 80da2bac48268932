"""Baselines: the paper's fixed cases, the best fixed angle, the closed-loop controller."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import rover_env  # noqa: F401  (registers the env)
from agents import FixedSteeringAgent, SlipCompensatingController, paper_cases
from agents.best_fixed import main as best_fixed_main
from agents.best_fixed import search_best_fixed
from agents.rollout import EpisodeOutcome, run_episode
from rover_env import ENV_ID


@pytest.fixture
def env():
    e = gym.make(ENV_ID)
    yield e
    e.close()


def test_fixed_agent_maps_degrees_and_rpm_to_actions():
    agent = FixedSteeringAgent(15.0, -9.0, 12.0)
    action, state = agent.predict(np.zeros(28))
    np.testing.assert_allclose(action[:4], [15 / 45, 15 / 45, -9 / 45, -9 / 45], rtol=1e-6)
    # 12 rpm is the env's nominal wheel speed: action 0 (the zero action drives)
    np.testing.assert_allclose(action[4:], 0.0, atol=1e-7)
    fast, _ = FixedSteeringAgent(0.0, 0.0, 2.5 * 60 / (2 * math.pi)).predict(np.zeros(28))
    np.testing.assert_allclose(fast[4:], 1.0, rtol=1e-6)
    assert state is None
    batch, _ = agent.predict(np.zeros((3, 28)))
    assert batch.shape == (3, 8)
    with pytest.raises(ValueError, match="front_deg"):
        FixedSteeringAgent(60.0, 0.0)
    with pytest.raises(ValueError, match="wheel_rpm"):
        FixedSteeringAgent(0.0, 0.0, wheel_rpm=100.0)


def test_paper_case_a_fails_on_the_nominal_condition(env):
    cases = paper_cases()
    assert set(cases) == {"A", "B", "C"}
    out = run_episode(cases["A"], env)
    assert not out["success"]  # the paper: slides off the slope, fails to traverse
    assert out["termination_reason"] in ("missed_goal", "slid_downhill")
    assert isinstance(out, EpisodeOutcome)  # printed with rounded floats


def test_an_episode_outcome_keeps_its_values_and_prints_them_rounded():
    time_s = 1800 * (1 / 120) - 2.1e-13  # the sum of 1800 physics steps, as the sim adds them
    out = EpisodeOutcome({"success": True, "termination_reason": "goal_reached",
                          "time_s": time_s, "energy_j": 123.456789, "steps": 150})
    assert out["time_s"] == time_s and out == dict(out)
    assert repr(out) == str(out) == ("{'success': True, 'termination_reason': 'goal_reached', "
                                     "'time_s': 15, 'energy_j': 123.457, 'steps': 150}")


def test_best_fixed_beats_the_paper_cases(env):
    """On the nominal condition (goal tolerance 0.2 m) none of the paper's cases reaches the goal:
    A slides below it, B curves out of the corridor uphill, C crabs above it. A small grid that
    contains the paper's angles finds equal front and rear angles of 5 deg that do."""
    paper = {name: run_episode(agent, env) for name, agent in paper_cases().items()}
    assert {name: o["termination_reason"] for name, o in paper.items()} == {
        "A": "missed_goal", "B": "left_corridor_uphill", "C": "missed_goal"}
    results = search_best_fixed(10.0, angles_deg=(0.0, 5.0, 15.0), wheel_rpms=(12.0,))
    best = results[0]
    assert best.success
    assert (best.front_deg, best.rear_deg) == (5.0, 5.0)
    assert best.mean_cross_track_error_m < min(o["mean_cross_track_error_m"] for o in paper.values())


def test_best_fixed_cli_writes_json(tmp_path, capsys):
    best_fixed_main(["--slope-deg", "10", "--angles-deg", "5", "15", "--wheel-rpms", "12",
                     "--out", str(tmp_path)])
    assert (tmp_path / "best_fixed_ishigami_lunar_simulant_10deg.json").is_file()
    assert "best fixed angles" in capsys.readouterr().out


def test_closed_loop_succeeds_on_the_nominal_condition(env):
    controller = SlipCompensatingController()
    out = run_episode(controller, env)
    assert out["success"]
    assert out["mean_cross_track_error_m"] < 0.03


def _evaluate_closed_loop(seed: int) -> list[float]:
    """Episode rewards of the controller on randomized conditions through SB3's
    ``evaluate_policy``. DummyVecEnv passes ``seed`` to the first reset only; the automatic
    resets that follow draw from the env's generator, which that reset has seeded."""
    venv = DummyVecEnv([lambda: Monitor(gym.make(ENV_ID, randomize=True))])
    venv.seed(seed)
    try:
        rewards, _ = evaluate_policy(SlipCompensatingController(), venv, n_eval_episodes=2,
                                     return_episode_rewards=True)
    finally:
        venv.close()
    return rewards


def test_closed_loop_through_sb3_evaluate_policy():
    rewards = _evaluate_closed_loop(seed=1)
    assert np.all(np.isfinite(rewards)) and np.mean(rewards) > 0
    # the conditions are seeded: the same seed gives the same episodes
    assert _evaluate_closed_loop(seed=1) == rewards
