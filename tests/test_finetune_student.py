"""PPO fine-tuning of a student (train.finetune_student): the PPO actor starts as the student
exactly, a tiny run writes loadable student files, bad arguments are clear errors."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import VecEnvWrapper

import rover_env  # noqa: F401
from agents.registry import make_agent
from agents.student import StudentAgent, StudentConfig, StudentNet, load_student, save_student
from rover_env import ENV_ID
from train import finetune_student as ft
from train.native_vec_env import NativeVecEnv


def _random_student(seed: int, hidden=(16, 16), window: int = 3) -> StudentNet:
    """A student whose residual is not zero (the trained last layer is), normalisation set."""
    torch.manual_seed(seed)
    net = StudentNet(StudentConfig(window=window, hidden=hidden))
    with torch.no_grad():
        for p in net.mlp.parameters():
            p.normal_(0.0, 0.3)
    rng = np.random.default_rng(seed)
    net.set_normalisation(rng.normal(0.0, 0.1, net.config.input_size),
                          rng.uniform(0.5, 2.0, net.config.input_size))
    return net


class _LastObs(VecEnvWrapper):
    """Keeps the raw observations and dones under the student wrapper."""

    def reset(self):
        self.obs = self.venv.reset()
        self.dones = np.ones(self.num_envs, bool)
        return self.obs

    def step_wait(self):
        self.obs, rewards, self.dones, infos = self.venv.step_wait()
        return self.obs, rewards, self.dones, infos


def test_the_ppo_actor_starts_as_the_student():
    """Through autoresets (15-step episodes), the PPO model's deterministic action executed by
    the wrapper equals the student agent's action on the same raw observations."""
    net = _random_student(0)
    vector = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                          max_episode_steps=15, condition="hard")
    raw = _LastObs(NativeVecEnv(vector))
    raw.seed(5)
    venv = ft.StudentFeatureVecEnv(raw, net)
    model = ft.ppo_from_student(net, venv, seed=0, n_steps=16, batch_size=16)
    agent = StudentAgent(net)
    z = venv.reset()
    starts, autoresets = np.ones(2, bool), 0
    for _ in range(40):
        u, _ = model.predict(z, deterministic=True)
        executed = venv.env_action(u)
        expected, _ = agent.predict(raw.obs, episode_start=starts)
        np.testing.assert_allclose(executed, expected, atol=2e-6)
        z, _, dones, infos = venv.step(u)
        assert z.shape == (2, net.config.input_size) and np.all(np.abs(z) <= 10.0)
        for i in np.flatnonzero(dones):
            assert infos[i]["terminal_observation"].shape == (net.config.input_size,)
        starts, autoresets = dones, autoresets + int(dones.sum())
    assert autoresets >= 4  # 40 steps of episodes of at most 15
    venv.close()


def test_student_from_ppo_round_trips_the_weights():
    net = _random_student(1)
    vector = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point")
    venv = ft.StudentFeatureVecEnv(NativeVecEnv(vector), net)
    model = ft.ppo_from_student(net, venv, seed=0, n_steps=16, batch_size=16)
    with torch.no_grad():
        model.policy.action_net.bias.add_(0.5)
    back = ft.student_from_ppo(model, net)
    x = torch.randn(4, net.config.input_size, generator=torch.Generator().manual_seed(2))
    assert torch.equal(back.input_mean, net.input_mean)
    assert not torch.allclose(back(x), net(x))  # the change came back ...
    with torch.no_grad():
        model.policy.action_net.bias.sub_(0.5)
    np.testing.assert_allclose(ft.student_from_ppo(model, net)(x).detach().numpy(),
                               net(x).detach().numpy(),
                               atol=1e-6)  # ... and only it
    venv.close()


def test_a_tiny_finetune_writes_students(tmp_path):
    src = save_student(_random_student(2), tmp_path / "base.zip")
    out = tmp_path / "ft"
    summary = ft.main(["--student", str(src), "--out", str(out), "--steps", "64",
                       "--critic-warmup-steps", "32", "--checkpoint-steps", "32",
                       "--num-envs", "2", "--n-steps", "16", "--batch-size", "16",
                       "--n-epochs", "1", "--seed", "3"])
    assert [c["steps"] for c in summary["checkpoints"]] == [32, 64]
    assert summary["selected_steps"] == 64  # no selection: the last checkpoint
    assert json.loads((out / "summary.json").read_text())["selected_steps"] == 64
    env = gym.make(ENV_ID, condition="hard")
    agent = make_agent(str(out / "student.zip"), env)
    obs, _ = env.reset(seed=0)
    action, _ = agent.predict(obs, episode_start=np.array([True]), deterministic=True)
    assert action.shape == (8,) and np.all(np.abs(action) <= 1.0)
    assert load_student(out / "student_ft32.zip").summary["finetune_steps"] == 32
    env.close()


@pytest.mark.parametrize("extra, message", [
    (["--conditions", "nope"], "--conditions 'nope' is invalid"),
    (["--select-episodes", "101"], "--select-episodes 101 is invalid"),
    (["--learning-rate", "0"], "--learning-rate 0.0 is invalid"),
    (["--log-std", "nan"], "--log-std nan is invalid"),
])
def test_bad_arguments_are_clear_errors(tmp_path, extra, message):
    src = save_student(_random_student(4), tmp_path / "base.zip")
    with pytest.raises(ValueError, match=message):
        ft.main(["--student", str(src), "--out", str(tmp_path / "o"), *extra])


def test_a_missing_student_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="is not a file"):
        ft.main(["--student", str(tmp_path / "none.zip"), "--out", str(tmp_path / "o")])
