"""Past one machine with Ray (the ray extra): train.evaluate's Ray backend gives the local
backend's CSV and report; train.sweep runs a tiny Tune sweep of train.train; RLlib trains one
PPO iteration on the env registered by rover_env.rllib.

Every test that needs Ray uses the module's ``ray_session`` (a local Ray of 2 CPUs, started once)
and is skipped when Ray is not installed; the error tests for a missing Ray run without it.
"""

from __future__ import annotations

import csv
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from agents.registry import policy_label
from train import evaluate
from train.scaleout import ray_backend

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def ray_session():
    """A local Ray with 2 CPUs for the whole module (the code under test reuses it), shut down
    after."""
    ray = pytest.importorskip("ray")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def _without_command_and_wall_time(report: str) -> str:
    """The report less its header's command line and wall time (which name the backend and
    differ between runs)."""
    return re.sub(r"Command: `[^`]*`; wall time \d+ s\.", "Command: ...", report)


def test_ray_backend_writes_the_local_backends_csv_and_report(ray_session, tmp_path):
    common = ["--policy", "closed_loop", "best_fixed_12rpm", "--conditions", "nominal",
              "--episodes", "2", "--first-seed", "3"]
    evaluate.main([*common, "--workers", "1", "--out", str(tmp_path / "local")])
    evaluate.main([*common, "--backend", "ray", "--out", str(tmp_path / "ray")])
    local, remote = (tmp_path / "local" / "episodes.csv").read_text(), \
        (tmp_path / "ray" / "episodes.csv").read_text()
    assert local == remote
    rows = list(csv.DictReader(local.splitlines()))
    assert [(r["policy"], r["seed"]) for r in rows] == [
        ("closed_loop", "3"), ("closed_loop", "4"), ("best_fixed_12rpm", "3"),
        ("best_fixed_12rpm", "4")]
    reports = [(tmp_path / b / "report.md").read_text() for b in ("local", "ray")]
    assert "--backend ray" in reports[1]
    assert _without_command_and_wall_time(reports[0]) == _without_command_and_wall_time(reports[1])
    # the session of the test is reused, not shut down
    assert ray_session.is_initialized()


def test_map_jobs_keeps_the_order_of_the_jobs(ray_session):
    jobs = ["runs/a/best_model.zip", "closed_loop", "b/model.zip", "paper_A_max"]
    assert ray_backend.map_jobs(policy_label, jobs) == [
        "a/best_model", "closed_loop", "b/model", "paper_A_max"]


def test_backend_ray_without_ray_is_a_clear_error(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(ray_backend, "ray_available", lambda: False)
    with pytest.raises(SystemExit) as exc:
        evaluate.main(["--policy", "closed_loop", "--episodes", "1", "--backend", "ray",
                       "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--backend" in err and "not installed" in err and ".[ray]" in err
    with pytest.raises(ImportError, match=r"\.\[ray\]"):
        ray_backend.require_ray()


@pytest.mark.parametrize(("args", "message"), [
    (["--address", "127.0.0.1:6379"], "needs --backend ray"),
    (["--backend", "ray", "--address", " "], "must not be empty"),
    (["--backend", "dask"], "invalid choice"),
])
def test_backend_flags_are_validated(args, message, tmp_path, capsys):
    with pytest.raises(SystemExit):
        evaluate.main(["--policy", "closed_loop", "--episodes", "1", *args, "--out",
                       str(tmp_path)])
    err = capsys.readouterr().err
    assert message in err and ("--address" in err or "--backend" in err)


# ---------------------------------------------------------------------- train.sweep
def _sweep_config(tmp_path: Path, **overrides) -> Path:
    config = {
        "name": "tiny", "algo": "ppo", "metric": "last_mean_reward", "mode": "max",
        "num_samples": 1, "sampler_seed": 0, "cpus_per_trial": 1,
        "fixed": {"total_timesteps": 64, "n_envs": 1, "eval_freq": 64, "eval_episodes": 1,
                  "checkpoint_freq": 100000, "n_steps": 32, "batch_size": 32, "n_epochs": 1},
        "search": {"seed": {"grid": [0, 1]}, "learning_rate": {"choice": [1.0e-4]}},
        **overrides,
    }
    path = tmp_path / "sweep.yml"
    path.write_text(yaml.safe_dump(config))
    return path


def test_sweep_runs_one_train_run_per_trial_and_writes_one_table(ray_session, tmp_path,
                                                                 capsys):
    from train import sweep

    out = sweep.main(["--config", str(_sweep_config(tmp_path)), "--storage-path",
                      str(tmp_path / "storage")])
    csv_path = tmp_path / "storage" / "tiny" / "results.csv"
    assert out["csv"] == csv_path
    with csv_path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert sorted(r["config/seed"] for r in rows) == ["0", "1"]
    for r in rows:
        run = Path(r["run_dir"])
        # each trial's run folder sits in its trial folder under the storage path
        assert run.parent.parent == tmp_path / "storage" / "tiny"
        assert (run / "model.zip").is_file() and (run / "evaluations.npz").is_file()
        config = yaml.safe_load((run / "config.yml").read_text())
        assert config["flags"]["seed"] == int(r["config/seed"])
        assert config["hyperparams"]["learning_rate"] == 1.0e-4
        assert config["hyperparams"]["n_steps"] == 32
        assert float(r["num_timesteps"]) == 64
        assert float(r["last_mean_reward"]) == float(r["best_mean_reward"])  # one evaluation
    best = max(rows, key=lambda r: float(r["last_mean_reward"]))
    assert out["best_config"]["seed"] == int(best["config/seed"])
    assert "best config by last_mean_reward" in capsys.readouterr().out


@pytest.mark.parametrize(("overrides", "message"), [
    ({"metric": "reward"}, "metric='reward' is invalid"),
    ({"mode": "up"}, "mode='up' is invalid"),
    ({"search": {"learnin_rate": {"grid": [1e-4]}}}, "learnin_rate"),
    ({"search": {"seed": [0, 1]}}, "search.seed=[0, 1] is invalid"),
    ({"search": {"learning_rate": {"loguniform": [0, 1]}}}, "low must be > 0"),
    ({"search": {"seed": {"uniform": [2, 1]}}}, "low < high"),
    ({"fixed": {"out": "elsewhere"}}, "may not set ['out']"),
    ({"fixed": {"total_timesteps": 0}}, "train.train rejected"),
    ({"colour": "red"}, "unknown keys ['colour']"),
])
def test_sweep_config_errors_name_the_key(overrides, message, tmp_path):
    from train import sweep

    with pytest.raises(ValueError) as exc:
        sweep.load_config(_sweep_config(tmp_path, **overrides))
    assert message in str(exc.value)


def test_sweep_rejects_a_uri_storage_path(tmp_path, capsys):
    pytest.importorskip("ray")
    from train import sweep

    with pytest.raises(SystemExit):
        sweep.main(["--config", str(_sweep_config(tmp_path)), "--storage-path", "s3://b/x"])
    assert "argument --storage-path: 's3://b/x' is a URI" in capsys.readouterr().err


def test_example_sweep_config_is_valid():
    from train import sweep

    cfg = sweep.load_config(REPO / "train" / "sweeps" / "example.yml")
    assert cfg.fixed["total_timesteps"] <= 1000 and "seed" in cfg.search


# ---------------------------------------------------------------------- RLlib
def test_rllib_ppo_trains_one_iteration_on_a_remote_env_runner(ray_session, tmp_path):
    """One iteration on one remote env runner: the env comes from the Ray registry
    (rover_env.rllib.register), not from Gymnasium's registry of the driver."""
    from train.scaleout import rllib_ppo

    out = rllib_ppo.main(["--iterations", "1", "--num-env-runners", "1", "--train-batch-size",
                          "64", "--minibatch-size", "32", "--num-epochs", "1",
                          "--max-episode-steps", "16", "--env-config", '{"slope_deg": 12}',
                          "--seed", "0", "--out", str(tmp_path / "ckpt")])
    (row,) = out["history"]
    assert row["env_steps"] >= 64
    assert row["episode_return_mean"] == row["episode_return_mean"]  # episodes of 16 steps ended
    assert out["checkpoint"] == tmp_path / "ckpt" and any((tmp_path / "ckpt").iterdir())


def test_rllib_creator_takes_env_config_as_gym_make_kwargs():
    from rover_env.rllib import make_env

    env = make_env({"slope_deg": 12.0, "max_episode_steps": 3})
    try:
        env.reset(seed=0)
        assert env.unwrapped.config.terrain.slope_deg == 12.0
        steps = 0
        while True:
            steps += 1
            *_, terminated, truncated, _ = env.step(env.action_space.sample() * 0)
            if terminated or truncated:
                break
        assert truncated and steps == 3
    finally:
        env.close()


def test_register_names_the_env_in_the_ray_registry(ray_session):
    from ray.tune.registry import ENV_CREATOR, _global_registry

    from rover_env import rllib

    assert rllib.register() == "RoverSlopeTraverse-v1"
    assert _global_registry.contains(ENV_CREATOR, "RoverSlopeTraverse-v1")


def test_rover_env_and_the_clis_import_without_ray():
    code = ("import sys; sys.modules['ray'] = None\n"
            "import rover_env, rover_env.rllib, train.evaluate, train.sweep, train.scaleout.rllib_ppo\n"
            "from train.scaleout import ray_backend\n"
            "try:\n    rover_env.rllib.register()\nexcept ImportError:\n    print('no ray')\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "no ray"


@pytest.mark.parametrize(("args", "message"), [
    (["--train-batch-size", "32", "--minibatch-size", "64"], "argument --minibatch-size: 64"),
    (["--env-config", "[1]"], "argument --env-config"),
    (["--env-config", "{nope"], "is not JSON"),
    (["--num-env-runners", "-1"], "argument --num-env-runners"),
    (["--lr", "0"], "argument --lr"),
])
def test_rllib_ppo_flags_are_validated(args, message, tmp_path, capsys):
    from train.scaleout import rllib_ppo

    with pytest.raises(SystemExit):
        rllib_ppo.parse_args([*args, "--out", str(tmp_path / "ckpt")])
    assert message in capsys.readouterr().err
