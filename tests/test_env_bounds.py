"""Bounds of RoverSlopeTraverse-v1's task and loop arguments: values that would hang the env,
overflow or leave the ground are ValueErrors naming the argument and the value; the extreme
accepted values run; NumPy scalars (np.float32) are accepted wherever floats are; actions
must be real numbers."""

from __future__ import annotations

import inspect
import math
import time

import numpy as np
import pytest

from rover_env import config
from rover_env.envs.slope_traverse import (
    MAX_ARENA_M,
    MAX_BOG_WINDOW_S,
    MAX_CONTROL_PERIOD_S,
    MAX_RENDER_PX,
    MAX_REWARD_WEIGHT,
    MIN_PHYSICS_DT_S,
    RoverSlopeTraverseEnv,
)

pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"control_period_s": 1e4}, "control_period_s=10000.0 is invalid: must be in (0, 1] s"),
    ({"control_period_s": 1.05}, "control_period_s=1.05 is invalid"),
    ({"physics_dt_s": 1e-7}, "physics_dt_s=1e-07 is invalid: must be >= 0.0001 s"),
    ({"physics_dt_s": 5e-5, "control_period_s": 0.1}, "physics_dt_s=5e-05 is invalid"),
    ({"goal_distance_m": 1e300}, "goal_distance_m=1e+300 is invalid: must be in (0, 45] m"),
    ({"goal_distance_m": 46.0}, "goal_distance_m=46.0 is invalid"),
    ({"corridor_half_width_m": 1e3}, "corridor_half_width_m=1000.0 is invalid"),
    ({"bog_window_s": 1e300}, "bog_window_s=1e+300 is invalid: must be in (0, 60] s"),
    ({"reward_weights": {"success": 1e308}},
     "reward_weights['success']=1e+308 is invalid: must be in [0, 1e+06]"),
    ({"reward_weights": {"progress": 2e6}}, "reward_weights['progress']=2000000.0 is invalid"),
    ({"render_width": 10**6}, "render_width=1000000 is invalid: must be an int in [1, 4096]"),
    ({"render_height": 0}, "render_height=0 is invalid"),
    ({"goal_distance_m": 3 + 0j}, "goal_distance_m=(3+0j) is invalid: must be a real number"),
])
def test_out_of_range_arguments_name_field_and_value(kwargs, message):
    with pytest.raises(ValueError) as excinfo:
        RoverSlopeTraverseEnv(**kwargs)
    assert message in str(excinfo.value)


def test_bounds_are_the_documented_constants():
    assert (MIN_PHYSICS_DT_S, MAX_CONTROL_PERIOD_S, MAX_ARENA_M, MAX_BOG_WINDOW_S,
            MAX_REWARD_WEIGHT, MAX_RENDER_PX) == (1e-4, 1.0, 45.0, 60.0, 1e6, 4096)
    doc = inspect.getdoc(config)  # the Arguments table
    for text in ("(0, 45] m", "(0, 60] s", "(0, 1] s", "[1e-4, 0.02] s", "[0, 1e6]",
                 "[1, 4096] px"):
        assert text in doc


def test_extreme_accepted_values_run_and_stay_finite():
    e = RoverSlopeTraverseEnv(control_period_s=MAX_CONTROL_PERIOD_S, goal_distance_m=MAX_ARENA_M,
                              corridor_half_width_m=MAX_ARENA_M, bog_window_s=MAX_BOG_WINDOW_S,
                              reward_weights=dict.fromkeys(
                                  ("progress", "cross_track", "energy", "success", "failure"),
                                  MAX_REWARD_WEIGHT))
    try:
        e.reset(seed=0)
        t0 = time.perf_counter()
        obs, reward, *_ = e.step(np.zeros(8, dtype=np.float32))  # 240 physics steps
        assert time.perf_counter() - t0 < 5.0
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
        assert e.observation_space.contains(obs)
    finally:
        e.close()
    e = RoverSlopeTraverseEnv(physics_dt_s=MIN_PHYSICS_DT_S, control_period_s=0.01)
    try:
        e.reset(seed=0)
        assert e.config.physics_steps_per_control == 100
        assert np.all(np.isfinite(e.step(np.zeros(8, dtype=np.float32))[0]))
    finally:
        e.close()


def test_numpy_float32_scalars_are_accepted_wherever_floats_are():
    defaults = {name: par.default for name, par in
                inspect.signature(RoverSlopeTraverseEnv.__init__).parameters.items()}
    kwargs = {name: np.float32(value) for name, value in defaults.items()
              if isinstance(value, float)}
    kwargs.update({name: tuple(np.float32(v) for v in value) for name, value in defaults.items()
                   if isinstance(value, tuple)})
    # physics_dt_s defaults to None (the rover's step): given here as the default rover's
    kwargs["physics_dt_s"] = np.float32(1.0 / 120.0)
    assert {"control_period_s", "goal_distance_m", "slope_deg_range"} <= set(kwargs)
    kwargs["reward_weights"] = {"progress": np.float32(5.0)}
    e = RoverSlopeTraverseEnv(randomize=True, **kwargs)
    try:
        assert e.config.physics_steps_per_control == 12
        e.reset(seed=0)
        obs, reward, *_ = e.step(np.zeros(8, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
    finally:
        e.close()


@pytest.mark.parametrize("action", [
    np.zeros(8, dtype=np.complex128), [0.5 + 0.1j] * 8, np.zeros(8, dtype=bool), ["0.5"] * 8,
], ids=["complex", "complex-list", "bool", "str"])
def test_actions_must_be_real_numbers(action):
    e = RoverSlopeTraverseEnv()
    try:
        e.reset(seed=0)
        with pytest.raises(ValueError, match="action must be real numbers, got dtype"):
            e.step(action)
        obs, *_ = e.step(np.zeros(8, dtype=np.int64))  # integers are real numbers
        assert np.all(np.isfinite(obs))
    finally:
        e.close()
