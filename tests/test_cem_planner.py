"""The CEM teacher (agents.cem_planner): deterministic, validated, valid actions, leaves no trace
in the env, and reaches the goal on an easy nominal episode with a tiny budget."""

from __future__ import annotations

import numpy as np
import pytest

from agents.cem_planner import CEMPlanner
from agents.registry import make_agent
from agents.rollout import run_episode
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

TINY = dict(population=3, iterations=1, elites=2, horizon_steps=4, replan_steps=2, grid=False,
            backend="sequential")


@pytest.fixture
def env():
    e = RoverSlopeTraverseEnv(randomize=True)
    yield e
    e.close()


def _actions(env, episode_seed, steps, **kwargs):
    planner = CEMPlanner(env, **{**TINY, **kwargs})
    obs, _ = env.reset(seed=episode_seed)
    out = []
    for k in range(steps):
        action, _ = planner.predict(obs, episode_start=np.array([k == 0]))
        out.append(action)
        obs, *_ = env.step(action)
    return np.array(out), planner


def test_same_seed_same_actions_and_the_env_is_untouched(env):
    a, planner = _actions(env, 7, 5)
    b, _ = _actions(env, 7, 5)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (5, 8) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0)
    # 3 replans of (1 grid at the start: 16) or (1 shifted + 3 samples) rollouts of <= 4 steps
    assert 0 < planner.rollout_steps <= (16 + 3 + 2 * 4) * 4
    # its generator comes from the episode seed and its own seed
    draws = [_actions(env, s, 1, seed=k)[1]._rng.random() for s, k in ((7, 0), (7, 0), (8, 0),
                                                                      (7, 1))]
    assert draws[0] == draws[1] and len(set(draws)) == 3
    # the rollouts leave no trace: a twin env driven by the same actions sees the same states
    twin = RoverSlopeTraverseEnv(randomize=True)
    try:
        planner = CEMPlanner(env, **TINY)
        obs, _ = env.reset(seed=3)
        twin.reset(seed=3)
        for k in range(3):
            action, _ = planner.predict(obs, episode_start=np.array([k == 0]))
            obs, reward, *_ = env.step(action)
            obs_twin, reward_twin, *_ = twin.step(action)
            np.testing.assert_array_equal(obs, obs_twin)
            assert reward == reward_twin
    finally:
        twin.close()


def test_the_vector_backend_plans_as_the_sequential_one(env):
    """Candidates in the clone vector env score as in the env's own simulator: same actions."""
    seq, _ = _actions(env, 5, 4, backend="sequential")
    vec, planner = _actions(env, 5, 4, backend="vector")
    assert planner._clones.clones is not None and planner._clones.clones.num_envs == 17
    np.testing.assert_array_equal(seq, vec)
    planner.close()
    assert planner._clones.clones is None


def test_the_vector_backend_on_fresh_and_rutted_soil_plans_as_the_sequential_one():
    """On deformable terrain the first replan's batches (the grid, then a population reusing the
    same clones) each start from the env's soil, fresh at first: the same actions."""
    env = RoverSlopeTraverseEnv(deformable_terrain=True)
    try:
        seq, _ = _actions(env, 2, 4, backend="sequential")
        vec, planner = _actions(env, 2, 4, backend="vector")
        np.testing.assert_array_equal(seq, vec)
        planner.close()
    finally:
        env.close()


@pytest.mark.parametrize("field, value", [
    ("population", 0), ("iterations", -1), ("elites", 4), ("horizon_steps", 0),
    ("replan_steps", 5), ("n_knots", 9), ("grid", 1), ("crab_range_deg", (10.0, -10.0)),
    ("crab_range_deg", (0.0, 80.0)), ("heading_offset_range_deg", 3.0),
    ("wheel_speed_range_rad_s", (0.0, 9.0)), ("init_std", (1.0, 2.0)),
    ("init_std", (1.0, -2.0, 0.1)), ("min_std_fraction", 2.0), ("k_psi", float("nan")),
    ("cross_track_weight", -1.0), ("seed", -3), ("population", 2.5), ("backend", "ray"),
])
def test_invalid_arguments_name_field_and_value(env, field, value):
    kwargs = {**TINY, "horizon_steps": 4, field: value}
    with pytest.raises(ValueError, match=f"{field}=") as err:
        CEMPlanner(env, **kwargs)
    assert repr(value) in str(err.value)


def test_registered_and_reaches_the_goal_on_the_nominal_slope():
    env = RoverSlopeTraverseEnv()
    try:
        with pytest.raises(ValueError, match="needs the env"):
            make_agent("privileged_cem")
        assert make_agent("privileged_cem", env).name == "privileged_cem"
        planner = CEMPlanner(env, population=4, iterations=1, elites=2, horizon_steps=10,
                             replan_steps=10, backend="sequential")
        out = run_episode(planner, env, seed=0)
        assert out["success"], out["termination_reason"]
    finally:
        env.close()
