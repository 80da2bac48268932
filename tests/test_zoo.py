"""rl-zoo3: train/hyperparams/zoo_ppo.yml is the zoo's format with train.train's PPO settings
(fast, no zoo needed), and ``python -m rl_zoo3.train`` trains on it, on the benchmark's "hard"
condition by id (slow; ``make test-slow`` installs the ``zoo`` extra and sets
``REQUIRE_RL_ZOO3=1``, so that a missing rl_zoo3 fails there instead of skipping)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import rover_env  # noqa: F401
from rover_env import ENV_NAME as ENV
from rover_env.envs.slope_traverse import TERMINATION_REASONS

REPO = Path(__file__).resolve().parent.parent
ZOO_YAML = REPO / "train" / "hyperparams" / "zoo_ppo.yml"


def _require_rl_zoo3() -> None:
    """Skip without rl_zoo3, unless REQUIRE_RL_ZOO3 is set (``make test-slow``): then fail."""
    if os.environ.get("REQUIRE_RL_ZOO3"):
        import rl_zoo3  # noqa: F401
    else:
        pytest.importorskip("rl_zoo3")


def _zoo_train(tmp_path, env_id: str, budget: int = 2000, *extra: str):
    return subprocess.run(
        [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", env_id,
         "--gym-packages", "rover_env", "-conf", str(ZOO_YAML), "-f", str(tmp_path / "logs"),
         "-n", str(budget), "--seed", "0", "--num-threads", "1", *extra],
        cwd=REPO, capture_output=True, text=True, timeout=900,
        env={**os.environ, "PYTHONHASHSEED": "0"})


def test_zoo_yaml_has_train_py_ppo_settings_and_a_valid_env():
    zoo = yaml.safe_load(ZOO_YAML.read_text())[ENV]
    ours = yaml.safe_load((REPO / "train" / "hyperparams" / "ppo.yml").read_text())[ENV]
    for key in ("policy", "n_envs", "env_kwargs", "n_steps", "batch_size", "n_epochs", "gamma",
                "gae_lambda", "learning_rate", "ent_coef", "clip_range", "max_grad_norm",
                "policy_kwargs"):
        assert zoo[key] == ours[key], key
    assert zoo["n_timesteps"] == ours["n_timesteps"]
    assert {k: v for k, v in ours["normalize"].items() if k != "gamma"} == zoo["normalize"]
    # only keys the zoo's ExperimentManager consumes or PPO accepts
    assert "eval_env_kwargs" not in zoo
    env = gym.make(ENV, **zoo["env_kwargs"])
    try:
        obs, _ = env.reset(seed=0)
        assert env.observation_space.contains(obs)
    finally:
        env.close()


@pytest.mark.slow
def test_rl_zoo3_trains_a_tiny_budget_on_the_hard_condition(tmp_path):
    """The zoo's --env-kwargs replace the YAML's (``condition: randomized``): every training
    env is ``gym.make(id, condition="hard")``."""
    _require_rl_zoo3()
    from stable_baselines3 import PPO

    from agents.rollout import run_episode
    from agents.sb3_policy import load_policy
    from rover_env.conditions import HARD_MARGIN_BAND

    assert yaml.safe_load(ZOO_YAML.read_text())[ENV]["env_kwargs"] == {"condition": "randomized"}
    proc = _zoo_train(tmp_path, ENV, 2000, "--env-kwargs", "condition:'hard'")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    run = tmp_path / "logs" / "ppo" / f"{ENV}_1"
    # the zoo saves the hyperparameters it used as an OrderedDict (a python/object YAML tag)
    saved = dict(yaml.unsafe_load((run / ENV / "config.yml").read_text()))
    assert saved["n_envs"] == 4 and saved["env_kwargs"] == {"condition": "hard"}
    # the zoo's make_vec_env passes them to gym.make: hard's episodes
    hard = gym.make(ENV, **saved["env_kwargs"])
    try:
        for seed in range(3):
            hard.reset(seed=seed)
            assert HARD_MARGIN_BAND[0] <= hard.unwrapped.task.episode.traction_margin \
                <= HARD_MARGIN_BAND[1]
    finally:
        hard.close()
    model = PPO.load(run / f"{ENV}.zip", device="cpu")
    assert model.num_timesteps == 2048  # one rollout of 4 envs x 512 steps covers -n 2000
    # the project's agents load it with its statistics (README "rl-zoo3")
    agent = load_policy(run / f"{ENV}.zip", vecnormalize_path=run / ENV / "vecnormalize.pkl",
                        algo="ppo")
    assert agent.vec_normalize is not None and agent.vec_normalize.obs_rms.count > 2000
    env = gym.make(ENV, max_episode_steps=20)
    try:
        out = run_episode(agent, env, seed=0)
        assert out["termination_reason"] in (*TERMINATION_REASONS, "time_limit")
        assert np.isfinite(out["return"])
    finally:
        env.close()


@pytest.mark.slow
def test_rl_zoo3_needs_the_plain_env_id(tmp_path):
    """The zoo checks --env against Gymnasium's registry keys itself, so the module-prefixed
    id that gym.make accepts is refused; --gym-packages rover_env registers the plain id."""
    pytest.importorskip("rl_zoo3")
    proc = _zoo_train(tmp_path, f"rover_env:{ENV}", budget=1)
    assert proc.returncode != 0 and "not found in gym registry" in proc.stderr
