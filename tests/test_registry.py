"""agents.registry: every policy name builds an agent with SB3's predict() for the env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from agents import AGENT_NAMES, BASELINES, make_agent
from agents.registry import (
    SHIPPED_TRAVERSE,
    check_policy_spec,
    policy_label,
    shipped_model_path,
    shipped_traverse_model_path,
)
from rover_env import ENV_ID


@pytest.fixture(scope="module")
def env():
    e = gym.make(ENV_ID, randomize=True)
    yield e
    e.close()


@pytest.mark.parametrize("name", [n for n in AGENT_NAMES if n != SHIPPED_TRAVERSE])
def test_every_name_acts_within_the_action_space(env, name):
    obs, _ = env.reset(seed=2)
    agent = make_agent(name, env)
    action, _ = agent.predict(obs, episode_start=np.array([True]), deterministic=True)
    action = np.asarray(action).reshape(-1)
    assert action.shape == (8,) and np.all(np.isfinite(action))
    assert np.all(np.abs(action) <= 1.0)


def test_the_traverse_policy_acts_on_the_traverse_and_refuses_the_slope_task(env):
    """shipped_traverse: a residual on the path follower, package data; on the slope task (no
    height scan in its observation) a ValueError saying so."""
    from rover_env import TRAVERSE_ENV_ID

    path = shipped_traverse_model_path()
    assert path.is_file() and path.parent.name == "traverse"
    check_policy_spec(SHIPPED_TRAVERSE)
    with pytest.raises(ValueError, match="trained on observations of size 175"):
        make_agent(SHIPPED_TRAVERSE, env)
    with pytest.raises(ValueError, match="needs the env"):
        make_agent(SHIPPED_TRAVERSE)
    traverse = gym.make(TRAVERSE_ENV_ID, condition="traverse-hard")
    try:
        agent = make_agent(SHIPPED_TRAVERSE, traverse)
        obs, _ = traverse.reset(seed=1)
        start = np.array([True])
        for _ in range(5):
            action, _ = agent.predict(obs, episode_start=start, deterministic=True)
            start = np.array([False])
            assert action.shape == (8,) and np.all(np.abs(action) <= 1.0)
            obs, *_ = traverse.step(action)
    finally:
        traverse.close()


def test_paper_cases_and_best_fixed_differ_as_named(env):
    obs, _ = env.reset(seed=0)
    actions = {n: np.asarray(make_agent(n, env).predict(obs)[0]) for n in BASELINES
               if n != "closed_loop"}
    # 12 rpm and max speed share the angles of a case but not the wheel speed
    assert np.array_equal(actions["paper_C_12rpm"][:4], actions["paper_C_max"][:4])
    assert actions["paper_C_12rpm"][4] < actions["paper_C_max"][4]
    assert not np.array_equal(actions["paper_A_12rpm"], actions["paper_C_12rpm"])


def test_unknown_names_are_rejected_with_the_known_ones():
    with pytest.raises(ValueError, match="closed_loop"):
        make_agent("closed_lop")
    with pytest.raises(ValueError, match="privileged_planner"):
        check_policy_spec("no/such/model.zip")
    with pytest.raises(ValueError, match="needs the env"):
        make_agent("privileged_planner")


def test_shipped_policy_is_package_data():
    path = shipped_model_path()
    assert path.is_file() and path.parent.name == "policies"
    check_policy_spec("shipped")


def test_policy_labels():
    assert policy_label("closed_loop") == "closed_loop"
    assert policy_label("runs/r1/model.zip") == "r1/model"
    assert policy_label("runs/r1/checkpoints/model_100_steps.zip") == "r1/model_100_steps"
