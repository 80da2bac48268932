"""train.native_vec_env: SB3's VecEnv conventions over the native vector env (against SB3's
DummyVecEnv over gym.make envs), and ``train.train --vec-env native`` with a tiny budget."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.vec_env import DummyVecEnv

from rover_env import ENV_ID
from rover_env.vector import unbatch_info
from train import train as train_mod
from train.native_vec_env import NativeVecEnv, SubprocNativeVecEnv, make_native_vec_env

REPO = Path(__file__).resolve().parent.parent
KWARGS = {"condition": "held-out", "goal_distance_m": 0.3}


def _actions(steps: int, n: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    a = rng.normal(0.0, 0.3, (steps, n, 8))
    a[..., 4:] += 0.5
    return np.clip(a, -1, 1).astype(np.float32)


def test_steps_as_sb3s_dummy_vec_env_does():
    """obs, rewards, dones, infos (terminal_observation, TimeLimit.truncated) and reset_infos
    equal DummyVecEnv's over gym.make envs with the same seeds (VecEnv.seed, then reset)."""
    n, steps = 3, 50
    native = make_native_vec_env("RoverSlopeTraverse-v1", n, 4, {**KWARGS, "max_episode_steps": 25})
    dummy = DummyVecEnv([lambda: gym.make(ENV_ID, max_episode_steps=25, **KWARGS)
                         for _ in range(n)])
    try:
        assert isinstance(native, NativeVecEnv)
        assert native.num_envs == n
        assert native.observation_space == dummy.observation_space
        assert native.action_space == dummy.action_space
        dummy.seed(4)
        obs_n, obs_d = native.reset(), dummy.reset()
        assert isinstance(obs_n, np.ndarray)
        np.testing.assert_array_equal(obs_n, obs_d)
        assert native.reset_infos[1]["x_m"] == dummy.reset_infos[1]["x_m"]
        ends = truncations = 0
        for a in _actions(steps, n):
            o_n, r_n, d_n, i_n = native.step(a)
            o_d, r_d, d_d, i_d = dummy.step(a)
            np.testing.assert_allclose(o_n, o_d, rtol=0, atol=1e-6)
            np.testing.assert_allclose(r_n, r_d, rtol=0, atol=1e-6)
            assert r_n.dtype == r_d.dtype and d_n.dtype == d_d.dtype
            np.testing.assert_array_equal(d_n, d_d)
            for i in range(n):
                assert set(i_n[i]) - {"episode"} == set(i_d[i]), i
                assert i_n[i]["termination_reason"] == i_d[i]["termination_reason"]
                np.testing.assert_allclose(i_n[i]["slip_ratio"], i_d[i]["slip_ratio"], atol=1e-6)
                if d_n[i]:
                    ends += 1
                    truncations += i_n[i]["TimeLimit.truncated"]
                    assert i_n[i]["TimeLimit.truncated"] == i_d[i]["TimeLimit.truncated"]
                    np.testing.assert_allclose(i_n[i]["terminal_observation"],
                                               i_d[i]["terminal_observation"], atol=1e-6)
                    assert native.reset_infos[i]["time_s"] == 0.0
                    assert dummy.reset_infos[i]["time_s"] == 0.0
                    assert set(i_n[i]["episode"]) == {"r", "l", "t", "is_success"}
        assert ends >= 3 and 1 <= truncations < ends
    finally:
        native.close()
        dummy.close()


def test_attributes_methods_and_seeds_reach_the_sub_envs():
    venv = make_native_vec_env("RoverSlopeTraverse-v1", 2, 0, {"randomize": True})
    try:
        assert [c.task.goal_tolerance_m for c in venv.get_attr("config")] == [0.2, 0.2]
        venv.set_attr("custom_flag", 7, indices=[1])
        assert venv.get_attr("custom_flag", indices=1) == [7]
        assert venv.env_is_wrapped(gym.Wrapper) == [False, False]
        assert venv.seed(10) == [10, 11]
        first = venv.reset()
        venv.seed(10)
        np.testing.assert_array_equal(venv.reset(), first)  # the seeds of seed(), once
        single = gym.make(ENV_ID, randomize=True)
        np.testing.assert_array_equal(first[1], single.reset(seed=11)[0])
        single.close()
        assert not np.array_equal(venv.reset(), first)  # without seed(): np_random goes on
        (frame,) = venv.env_method("render", indices=[0])
        assert frame.shape == (240, 320, 3)
        assert len(venv.get_images()) == 2
    finally:
        venv.close()


def test_unbatch_info_and_refusals():
    infos = {"a": np.array([1.0, 2.0]), "_a": np.array([True, False]),
             "n": {"b": np.array([None, "x"], dtype=object), "_b": np.array([False, True])},
             "_n": np.array([False, True])}
    assert unbatch_info(infos, 2) == [{"a": 1.0}, {"n": {"b": "x"}}]
    with pytest.raises(ValueError, match="no mask"):
        unbatch_info({"a": np.zeros(2)}, 2)
    sync = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="sync")
    with pytest.raises(ValueError, match="SAME_STEP"):
        NativeVecEnv(sync)
    sync.close()


def test_native_vec_env_flag_is_parsed_and_refuses_env_wrappers(tmp_path):
    assert train_mod.parse_args([]).vec_env == "sb3"
    assert train_mod.parse_args(["--vec-env", "native"]).vec_env == "native"
    cfg = train_mod.parse_args(["--vec-env", "native", "--hyperparams",
                                "train/hyperparams/ppo_residual.yml", "--out", str(tmp_path)])
    with pytest.raises(ValueError, match="env_wrapper"):
        train_mod.train(cfg)
    assert not list(tmp_path.iterdir())  # refused before the run folder is made


def test_train_ppo_with_native_vec_env_writes_model_vecnormalize_and_checkpoints(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "train.train", "--algo", "ppo", "--vec-env", "native",
         "--seed", "2", "--total-timesteps", "128", "--n-envs", "2", "--eval-freq", "512",
         "--eval-episodes", "1", "--checkpoint-freq", "512", "--out", str(tmp_path),
         "--run-name", "nat", "--no-progress-bar"],
        cwd=REPO, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = tmp_path / "nat"
    for name in ("model.zip", "vecnormalize.pkl", "best_model.zip", "evaluations.npz",
                 "config.yml"):
        assert (run / name).is_file(), name
    assert list((run / "checkpoints").glob("model_*_steps.zip"))
    assert list((run / "monitor").glob("*monitor.csv"))
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["flags"]["vec_env"] == "native"
    assert config["hyperparams"]["n_steps"] * 2 <= yaml.safe_load(
        (run / "train_summary.json").read_text())["num_timesteps"]


def test_sub_envs_split_over_processes_step_as_in_one():
    """3 sub-envs over 2 worker processes (cycled per-env kwargs, autoresets): obs, rewards,
    dones, infos and reset_infos equal the one-process NativeVecEnv's; attribute access maps
    the indices; bad action shapes and process counts are clear errors."""
    per_env = [{"condition": "hard"}, {"condition": "held-out"}]
    kwargs = {"goal_distance_m": 0.3, "max_episode_steps": 25}
    one = make_native_vec_env("RoverSlopeTraverse-v1", 3, 4, kwargs, env_kwargs_per_env=per_env)
    two = make_native_vec_env("RoverSlopeTraverse-v1", 3, 4, kwargs, env_kwargs_per_env=per_env,
                              processes=2)
    try:
        assert isinstance(two, SubprocNativeVecEnv) and [s.stop for s in two.slices] == [2, 3]
        assert two.observation_space == one.observation_space
        np.testing.assert_array_equal(two.reset(), one.reset())
        assert [i["x_m"] for i in two.reset_infos] == [i["x_m"] for i in one.reset_infos]
        ends = 0
        for a in _actions(40, 3):
            o1, r1, d1, i1 = one.step(a)
            o2, r2, d2, i2 = two.step(a)
            np.testing.assert_array_equal(o2, o1)
            np.testing.assert_array_equal(r2, r1)
            np.testing.assert_array_equal(d2, d1)
            for x, y in zip(i2, i1, strict=True):
                assert x["termination_reason"] == y["termination_reason"]
                if "terminal_observation" in y:
                    np.testing.assert_array_equal(x["terminal_observation"],
                                                  y["terminal_observation"])
            ends += int(d1.sum())
        assert ends >= 3
        assert [c.task.goal_tolerance_m for c in two.get_attr("config", indices=[2, 0])] == [
            0.2, 0.2]
        two.set_attr("custom_flag", 5, indices=2)
        assert two.get_attr("custom_flag", indices=[2]) == [5]
        assert [c.task.goal_distance_m for c in two.env_method("get_wrapper_attr", "config")] == [
            0.3, 0.3, 0.3]
        with pytest.raises(ValueError, match="3 rows"):
            two.step(np.zeros((2, 8), np.float32))
        bad = np.zeros((3, 8), np.float32)
        bad[2, 0] = np.nan  # refused before any worker steps
        with pytest.raises(ValueError, match=r"sub-envs \[2\] are not finite"):
            two.step(bad)
        with pytest.raises(AttributeError, match="no_such_method"):  # raised in a worker
            two.env_method("no_such_method", indices=[2])
        o2, *_ = two.step(np.zeros((3, 8), np.float32))  # and the workers live on
        assert o2.shape == (3, one.observation_space.shape[0])
    finally:
        one.close()
        two.close()
    with pytest.raises(ValueError, match="processes=4 is invalid"):
        make_native_vec_env("RoverSlopeTraverse-v1", 3, 0, {}, processes=4)
