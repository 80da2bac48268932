"""``gym.make(ENV_ID, condition=...)``: the benchmark conditions of :mod:`rover_env.conditions`
through Gymnasium's registry. Seed ``s`` of a condition env is exactly the episode of a fresh env
made from ``condition.env_kwargs(s)``, also when one condition env plays seeds of different
families in a row; overrides reach every family; families that could not share one simulation
are refused; copies rebuild the same condition env."""

from __future__ import annotations

import copy
import inspect
import pickle

import gymnasium as gym
import numpy as np
import pytest

from rover_env import ENV_ID, ENV_NAME, conditions
from rover_env.conditions import CONDITION_NAMES, Condition, get_condition
from rover_env.config import EnvConfig
from rover_env.envs.slope_traverse import FAMILY_SHARED_SETTINGS, RoverSlopeTraverseEnv

pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")

STEPS = 20


def _episode(env, seed: int, steps: int = STEPS) -> dict:
    """Observations, rewards and ends of ``steps`` seeded random actions from reset(seed)."""
    obs, info = env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, 8)).astype(np.float32)
    observations, rewards, ends = [obs], [], []
    for a in actions:
        obs, reward, terminated, truncated, step_info = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        ends.append((terminated, truncated, step_info["termination_reason"]))
        if terminated or truncated:
            break
    return {"obs": np.array(observations), "reward": np.array(rewards), "ends": ends,
            "slope_deg": info["slope_deg"], "soil": info["soil"], "goal_y_m": info["goal_y_m"],
            "family": info["condition_family"]}


def _fresh_episode(condition: str, seed: int) -> dict:
    env = gym.make(ENV_ID, **get_condition(condition).env_kwargs(seed))
    try:
        return _episode(env, seed)
    finally:
        env.close()


def _assert_same_episode(a: dict, b: dict) -> None:
    np.testing.assert_array_equal(a["obs"], b["obs"])
    np.testing.assert_array_equal(a["reward"], b["reward"])
    assert a["ends"] == b["ends"]
    assert (a["slope_deg"], a["soil"], a["goal_y_m"]) == (b["slope_deg"], b["soil"], b["goal_y_m"])


@pytest.mark.parametrize(("condition", "seeds"), [
    ("nominal", (0, 7)),
    ("randomized", (1, 4)),
    ("hard", (2, 5)),
])
def test_seed_of_a_condition_env_is_the_fresh_family_env_episode(condition, seeds):
    env = gym.make(ENV_ID, condition=condition)
    try:
        assert env.unwrapped.condition is get_condition(condition)
        for seed in seeds:
            got = _episode(env, seed)
            assert got["family"] == env.unwrapped.episode_family == condition
            _assert_same_episode(got, _fresh_episode(condition, seed))
    finally:
        env.close()


def test_held_out_env_reused_across_families_leaks_nothing():
    """Every held-out family, played by one env in an order that switches soil, rough slope
    (terrain, undulation phase) and strong sensing (delay line) from episode to episode."""
    cond = get_condition("held-out")
    seeds = (10, 5, 0, 4, 9, 1, 2)  # families 4, 5, 0, 4, 3, 1, 2
    assert {cond.family_of_seed(s) for s in seeds} == set(range(len(cond.families)))
    env = gym.make(ENV_ID, condition="held-out")
    try:
        for seed in seeds:
            got = _episode(env, seed)
            family = cond.family_names[cond.family_of_seed(seed)]
            assert got["family"] == env.unwrapped.episode_family == family
            assert env.unwrapped.config == EnvConfig.from_kwargs(**cond.env_kwargs(seed))
            _assert_same_episode(got, _fresh_episode("held-out", seed))
    finally:
        env.close()


def test_reset_without_seed_draws_the_family_from_np_random():
    families = []
    for _ in range(2):
        env = gym.make(ENV_ID, condition="held-out")
        try:
            env.reset(seed=3)
            families.append([env.reset()[1]["condition_family"] for _ in range(12)])
        finally:
            env.close()
    assert families[0] == families[1]  # seeded through np_random
    assert len(set(families[0])) > 1  # and drawn, not kept
    assert set(families[0]) <= set(get_condition("held-out").family_names)


def test_without_a_condition():
    env = gym.make(ENV_ID, randomize=True)
    try:
        _, info = env.reset(seed=0)
        assert env.unwrapped.condition is None and env.unwrapped.episode_family is None
        assert info["condition_family"] is None
    finally:
        env.close()


def test_overrides_reach_every_family():
    env = gym.make(ENV_ID, condition="held-out", sensing="ideal", goal_distance_m=2.0,
                   physics_dt_s=1 / 240)
    try:
        cond = env.unwrapped.condition
        for seed in range(len(cond.families)):
            env.reset(seed=seed)
            cfg = env.unwrapped.config
            assert cfg == EnvConfig.from_kwargs(**cond.env_kwargs(
                seed, sensing="ideal", goal_distance_m=2.0, physics_dt_s=1 / 240))
            assert (cfg.sensing.name, cfg.task.goal_distance_m, cfg.sim.physics_dt_s) == (
                "ideal", 2.0, 1 / 240)
        assert env.unwrapped.config.physics_steps_per_control == 24
    finally:
        env.close()


def test_bad_condition_arguments():
    with pytest.raises(ValueError, match="condition='easy' is invalid: must be one of") as e:
        gym.make(ENV_ID, condition="easy")
    assert all(repr(name) in str(e.value) for name in CONDITION_NAMES)
    with pytest.raises(ValueError, match="either config= or condition="):
        gym.make(ENV_ID, condition="hard", config=EnvConfig())
    with pytest.raises(ValueError, match=r"condition='hard', family 'hard': slope_deg=-5"):
        gym.make(ENV_ID, condition="hard", slope_deg=-5)


@pytest.mark.parametrize(("setting", "kwargs"), [
    ("physics_dt_s", {"physics_dt_s": 1 / 240}),
    ("control_period_s", {"control_period_s": 0.05}),
    ("sim_config", {"sim_config": {"gravity_m_s2": 3.71}}),
    ("grouser_height_m", {"grouser_height_m": 0.01, "grouser_count": 12}),
    ("max_steering_deg", {"max_steering_deg": 30.0}),
    ("render_mode", {"render_mode": "rgb_array"}),
])
def test_families_that_cannot_share_one_env_are_refused(monkeypatch, setting, kwargs):
    assert setting in FAMILY_SHARED_SETTINGS
    custom = Condition("custom", "families differing in one shared setting",
                       ({"randomize": True}, {"randomize": True, **kwargs}), ("a", "b"))
    monkeypatch.setattr(conditions, "CONDITIONS", {**conditions.CONDITIONS, "custom": custom})
    with pytest.raises(ValueError, match=rf"condition='custom': its families differ in {setting} "):
        RoverSlopeTraverseEnv(condition="custom")
    # families differing only in what an episode may change are accepted
    custom = Condition("custom", "", ({"randomize": True}, {"sensing": "strong"}), ("a", "b"))
    monkeypatch.setattr(conditions, "CONDITIONS", {**conditions.CONDITIONS, "custom": custom})
    RoverSlopeTraverseEnv(condition="custom").close()


@pytest.mark.parametrize("clone", [
    copy.deepcopy,
    lambda e: copy.copy(e.unwrapped),
    lambda e: pickle.loads(pickle.dumps(e)),
], ids=["deepcopy", "copy", "pickle"])
def test_copies_rebuild_the_same_condition_env(clone):
    env = gym.make(ENV_ID, condition="held-out", goal_distance_m=2.0)
    try:
        first = _episode(env, 5, steps=5)
        c = clone(env)
        try:
            assert c.unwrapped.condition is get_condition("held-out")
            assert c.unwrapped.sim is None
            _assert_same_episode(_episode(c, 5, steps=5), first)
            assert c.unwrapped.config == env.unwrapped.config
            assert c.unwrapped.config.task.goal_distance_m == 2.0
        finally:
            c.close()
    finally:
        env.close()


def test_signature_and_docstring_name_the_condition_argument():
    param = inspect.signature(RoverSlopeTraverseEnv.__init__).parameters["condition"]
    assert param.default is None and param.kind is inspect.Parameter.KEYWORD_ONLY
    doc = RoverSlopeTraverseEnv.__doc__
    assert "| `condition`" in doc
    history = doc.split("## Version History", 1)[1]
    assert "- v1:" in history and "condition=" in history and "- v0: initial" in history


def test_only_v1_is_registered():
    assert gym.spec(ENV_NAME).version == 1
    for old in ("RoverSlopeTraverse-v0", "rover_env:RoverSlopeTraverse-v0"):
        with pytest.raises(gym.error.DeprecatedEnv, match="RoverSlopeTraverse-v1"):
            gym.make(old)
