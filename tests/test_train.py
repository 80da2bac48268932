"""Training and evaluation scripts with tiny budgets (each script in a subprocess)."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import rover_env  # noqa: F401
from agents.residual import ResidualAgent
from agents.sb3_policy import SB3Policy, load_policy
from train import evaluate

REPO = Path(__file__).resolve().parent.parent


def _run(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("runs")
    _run("-m", "train.train", "--algo", "ppo", "--seed", "3", "--total-timesteps", "256",
         "--n-envs", "2", "--eval-freq", "128", "--eval-episodes", "1", "--checkpoint-freq",
         "128", "--out", str(out), "--run-name", "tiny", "--no-progress-bar")
    return out / "tiny"


def test_training_writes_a_loadable_model_and_its_config(tiny_run):
    for name in ("model.zip", "vecnormalize.pkl", "best_model.zip", "best_vecnormalize.pkl",
                 "config.yml", "evaluations.npz", "train_summary.json"):
        assert (tiny_run / name).is_file(), name
    assert list((tiny_run / "checkpoints").glob("model_*_steps.zip"))
    assert list((tiny_run / "tb").iterdir())
    config = yaml.safe_load((tiny_run / "config.yml").read_text())
    assert config["flags"]["seed"] == 3 and config["resolved"]["total_timesteps"] == 256
    assert config["hyperparams"]["env_kwargs"] == {"randomize": True}
    evals = np.load(tiny_run / "evaluations.npz")
    assert "successes" in evals.files
    policy = load_policy(tiny_run / "model.zip")
    assert isinstance(policy, SB3Policy) and policy.obs_rms is not None
    env = gym.make("rover_env:RoverSlopeTraverse-v0")
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert action.shape == (8,) and env.action_space.contains(np.clip(action, -1, 1))
    env.close()


def test_save_load_round_trip_gives_the_same_actions(tiny_run):
    """Our loader against SB3's own VecNormalize.load + PPO.load path, and against itself."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize.load(str(tiny_run / "vecnormalize.pkl"),
                             DummyVecEnv([lambda: gym.make("rover_env:RoverSlopeTraverse-v0")]))
    venv.training = False
    model = PPO.load(str(tiny_run / "model.zip"), device="cpu")
    ours, again = load_policy(tiny_run / "model.zip"), load_policy(tiny_run / "model.zip")
    env = gym.make("rover_env:RoverSlopeTraverse-v0", randomize=True)
    obs, _ = env.reset(seed=1)
    for _ in range(20):
        reference, _ = model.predict(venv.normalize_obs(obs[None]), deterministic=True)
        a, _ = ours.predict(obs)
        np.testing.assert_allclose(a, reference[0], atol=1e-6)
        np.testing.assert_array_equal(a, again.predict(obs)[0])
        obs, *_ = env.step(a)
    env.close()
    venv.close()


def test_resume_continues_the_run(tiny_run):
    _run("-m", "train.train", "--resume", str(tiny_run), "--total-timesteps", "768",
         "--no-progress-bar")
    from stable_baselines3 import PPO

    # PPO collects whole rollouts (n_steps 512 x 2 envs): from 1024 done, up to >= 768 is none
    # left; so resume to a larger budget
    steps = PPO.load(str(tiny_run / "model.zip")).num_timesteps
    _run("-m", "train.train", "--resume", str(tiny_run), "--total-timesteps", str(steps + 1),
         "--no-progress-bar")
    assert PPO.load(str(tiny_run / "model.zip")).num_timesteps > steps
    assert (tiny_run / "monitor_resume2").is_dir()


def test_residual_and_sac_runs(tmp_path):
    _run("-m", "train.train", "--algo", "ppo", "--hyperparams", "train/hyperparams/ppo_residual.yml",
         "--total-timesteps", "128", "--n-envs", "1", "--eval-freq", "10000", "--out",
         str(tmp_path), "--run-name", "res", "--no-progress-bar")
    agent = load_policy(tmp_path / "res" / "model.zip")
    assert isinstance(agent, ResidualAgent) and agent.scale == 0.3
    _run("-m", "train.train", "--algo", "sac", "--total-timesteps", "200", "--n-envs", "1",
         "--eval-freq", "10000", "--out", str(tmp_path), "--run-name", "sac", "--no-progress-bar")
    assert isinstance(load_policy(tmp_path / "sac" / "model.zip"), SB3Policy)


def test_evaluate_writes_episodes_csv_and_report(tiny_run, tmp_path):
    evaluate.main(["--policy", str(tiny_run / "model.zip"), "closed_loop", "paper_A_12rpm",
                   "--episodes", "2", "--workers", "1", "--out", str(tmp_path)])
    with (tmp_path / "episodes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == evaluate.COLUMNS
    assert len(rows) == 3 * 3 * 2
    assert {r["condition"] for r in rows} == {"nominal", "randomized", "held-out"}
    assert all(r["seed"] in ("0", "1") for r in rows)
    closed = [r for r in rows if r["policy"] == "closed_loop" and r["condition"] == "nominal"]
    assert all(r["success"] == "1" for r in closed)
    report = (tmp_path / "report.md").read_text()
    assert "## held-out" in report and "closed_loop" in report
    for png in ("trajectories_nominal.png", "success_and_error.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_evaluate_rejects_unknown_policy(tmp_path):
    with pytest.raises(ValueError, match="policy='nope'"):
        evaluate.main(["--policy", "nope", "--episodes", "1", "--out", str(tmp_path)])
