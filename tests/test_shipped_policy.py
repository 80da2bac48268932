"""The shipped policy loads with its statistics and drives the nominal condition."""

from __future__ import annotations

import gymnasium as gym

import rover_env  # noqa: F401
from agents.rollout import run_episode
from train.evaluate import CONDITIONS, make_agent


def test_shipped_policy_reaches_the_goal_on_the_nominal_condition():
    (kwargs,) = CONDITIONS["nominal"]
    env = gym.make("rover_env:RoverSlopeTraverse-v0", **kwargs)
    try:
        agent = make_agent("shipped", env)
        out = run_episode(agent, env, seed=0)
        again = run_episode(agent, env, seed=0)
    finally:
        env.close()
    assert out["success"] and out["termination_reason"] == "goal_reached"
    assert out["return"] == again["return"]  # deterministic actions, seeded condition
