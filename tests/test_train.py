"""Training and evaluation scripts with tiny budgets (each script in a subprocess): outputs,
flag validation, interrupting, resuming, evaluating checkpoints."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import rover_env  # noqa: F401
from agents.residual import ResidualAgent
from agents.sb3_policy import SB3Policy, load_policy
from rover_env.conditions import FEASIBLE_MARGIN
from train import common, evaluate
from train import train as train_mod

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
    # the training distribution is the benchmark's "randomized" condition, by name; learning
    # curves on "nominal"
    assert config["hyperparams"]["env_kwargs"] == {"condition": "randomized"}
    assert config["hyperparams"]["eval_env_kwargs"] == {"condition": "nominal"}
    evals = np.load(tiny_run / "evaluations.npz")
    assert "successes" in evals.files
    policy = load_policy(tiny_run / "model.zip")
    assert isinstance(policy, SB3Policy) and policy.vec_normalize is not None
    env = gym.make("rover_env:RoverSlopeTraverse-v1")
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert action.shape == (8,) and env.action_space.contains(np.clip(action, -1, 1))
    env.close()


def test_save_load_round_trip_gives_the_same_actions(tiny_run):
    """Our loader against SB3's own VecNormalize.load + PPO.load path, and against itself."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize.load(str(tiny_run / "vecnormalize.pkl"),
                             DummyVecEnv([lambda: gym.make("rover_env:RoverSlopeTraverse-v1")]))
    venv.training = False
    model = PPO.load(str(tiny_run / "model.zip"), device="cpu")
    ours, again = load_policy(tiny_run / "model.zip"), load_policy(tiny_run / "model.zip")
    env = gym.make("rover_env:RoverSlopeTraverse-v1", randomize=True)
    obs, _ = env.reset(seed=1)
    for _ in range(20):
        reference, _ = model.predict(venv.normalize_obs(obs[None]), deterministic=True)
        a, _ = ours.predict(obs)
        np.testing.assert_allclose(a, reference[0], atol=1e-6)
        np.testing.assert_array_equal(a, again.predict(obs)[0])
        obs, *_ = env.step(a)
    env.close()
    venv.close()


def test_residual_and_sac_runs(tmp_path):
    _run("-m", "train.train", "--algo", "ppo", "--hyperparams", "train/hyperparams/ppo_residual.yml",
         "--total-timesteps", "128", "--n-envs", "1", "--eval-freq", "10000", "--out",
         str(tmp_path), "--run-name", "res", "--no-progress-bar")
    agent = load_policy(tmp_path / "res" / "model.zip")
    assert isinstance(agent, ResidualAgent) and np.all(agent.scale == 0.3)
    _run("-m", "train.train", "--algo", "sac", "--total-timesteps", "200", "--n-envs", "1",
         "--eval-freq", "10000", "--out", str(tmp_path), "--run-name", "sac", "--no-progress-bar")
    assert isinstance(load_policy(tmp_path / "sac" / "model.zip"), SB3Policy)


def test_evaluate_writes_episodes_csv_and_report(tiny_run, tmp_path):
    evaluate.main(["--policy", str(tiny_run / "model.zip"), "closed_loop", "paper_A_12rpm",
                   "--episodes", "2", "--workers", "1", "--conditions", "nominal", "held-out",
                   "--out", str(tmp_path)])
    with (tmp_path / "episodes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == evaluate.COLUMNS
    assert len(rows) == 3 * 2 * 2
    assert {r["condition"] for r in rows} == {"nominal", "held-out"}
    assert all(r["seed"] in ("0", "1") for r in rows)
    closed = [r for r in rows if r["policy"] == "closed_loop" and r["condition"] == "nominal"]
    assert all(r["success"] == "1" and r["termination_reason"] == "goal_reached" for r in closed)
    # held-out is feasible by construction: every episode's margin is above the threshold
    assert all(float(r["traction_margin"]) >= FEASIBLE_MARGIN
               for r in rows if r["condition"] == "held-out")
    report = (tmp_path / "report.md").read_text()
    assert "## held-out" in report and "closed_loop" in report
    assert "Wilson" in report and "exact McNemar p" in report and "Paired with the best" in report
    for png in ("trajectories_nominal.png", "success_and_error.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_evaluate_rows_do_not_depend_on_the_chunk_size(tmp_path):
    """A (policy, condition) split into seed chunks (one worker job each) writes the same rows,
    in the same order, as one job over all seeds, trajectories included."""
    jobs = evaluate.make_jobs(["closed_loop", "paper_A_12rpm"], ["nominal"], [4, 5, 6], 2)
    assert [(j[0], j[2], j[4]) for j in jobs] == [
        ("closed_loop", [4, 5], evaluate.TRAJECTORIES_PER_POLICY),
        ("closed_loop", [6], evaluate.TRAJECTORIES_PER_POLICY - 2),
        ("paper_A_12rpm", [4, 5], evaluate.TRAJECTORIES_PER_POLICY),
        ("paper_A_12rpm", [6], evaluate.TRAJECTORIES_PER_POLICY - 2)]
    whole = evaluate._evaluate_one(("closed_loop", "nominal", [4, 5, 6], "c", 2, {}))
    parts = [r for seeds, recorded in (([4, 5], 2), ([6], 0))
             for r in evaluate._evaluate_one(("closed_loop", "nominal", seeds, "c", recorded,
                                              {}))]
    assert parts == whole  # trajectories included: seeds 4 and 5 recorded, 6 not
    assert ["trajectory" in r for r in whole] == [True, True, False]
    outputs = []
    for chunk in ("1", "3"):
        out = tmp_path / f"chunk{chunk}"
        evaluate.main(["--policy", "closed_loop", "--episodes", "3", "--first-seed", "4",
                       "--workers", "1", "--conditions", "nominal", "hard", "held-out",
                       "--chunk-episodes", chunk, "--out", str(out)])
        outputs.append((out / "episodes.csv").read_text())
    assert outputs[0] == outputs[1]
    assert outputs[0].count("\n") == 1 + 3 * 3


@pytest.mark.parametrize("spec, condition, overrides", [
    ("closed_loop", "nominal", {}),
    ("closed_loop", "held-out", {"max_episode_steps": 40}),  # every family, time limits
    ("shipped", "hard", {"max_episode_steps": 40}),
    ("paper_A_12rpm", "randomized", {"deformable_terrain": True, "max_episode_steps": 60}),
])
def test_evaluate_in_lockstep_writes_the_rows_of_one_env_in_turn(spec, condition, overrides):
    """Envs playing a job's seeds together (one batched physics step) give each seed the row
    one env playing them one after another gives, trajectories included."""
    seeds = [4, 5, 6, 7, 8]
    one = evaluate._evaluate_one((spec, condition, seeds, "p", 2, overrides))
    together = evaluate._evaluate_one((spec, condition, seeds, "p", 2, overrides, 3))
    assert together == one
    assert [r["seed"] for r in together] == seeds
    assert ("trajectory" in together[0]) == (condition == "nominal")


def test_run_episodes_uses_at_most_one_env_per_seed_and_refuses_other_wrappers():
    import gymnasium as gym

    from agents.registry import make_agent
    from agents.rollout import run_episode, run_episodes
    from rover_env import ENV_ID

    envs = [gym.make(ENV_ID, max_episode_steps=30) for _ in range(3)]
    try:
        agents = [make_agent("closed_loop", env) for env in envs]
        assert run_episodes(agents, envs, []) == []
        together = run_episodes(agents, envs, [7])  # two envs never reset: left out
        assert together == [run_episode(agents[0], envs[0], seed=7)]
        assert together[0]["termination_reason"] == "time_limit"
        wrapped = [gym.wrappers.ClipReward(env, -1.0, 1.0) for env in envs]
        with pytest.raises(ValueError, match="no wrappers but gym.make's"):
            run_episodes(agents, wrapped, [7])
        with pytest.raises(ValueError, match="one agent per env"):
            run_episodes(agents[:2], envs, [7])
    finally:
        for env in envs:
            env.close()


def test_physics_dt_reaches_every_env_of_the_condition():
    """--physics-dt overrides the env's physics step: the same seed at 1/240 s ends the same way
    but not bit-identically (held-out has several envs: one per variant)."""
    default = evaluate._evaluate_one(("closed_loop", "nominal", [0], "c", 0, {}))
    coarse = evaluate._evaluate_one(("closed_loop", "nominal", [0], "c", 0,
                                     {"physics_dt_s": 1 / 240}))
    assert default[0]["success"] == coarse[0]["success"] == 1
    assert default[0]["cross_track_error_m"] != coarse[0]["cross_track_error_m"]
    assert abs(default[0]["cross_track_error_m"] - coarse[0]["cross_track_error_m"]) < 0.01
    jobs = evaluate.make_jobs(["closed_loop"], ["held-out"], [0, 1], 50, {"physics_dt_s": 0.005})
    assert jobs[0][5] == {"physics_dt_s": 0.005}


def test_deformable_terrain_flag_reaches_the_envs(tmp_path, monkeypatch):
    """--deformable-terrain adds deformable_terrain=True to every job's env kwargs (that the
    env option changes the episodes is tests/test_deformable_terrain.py's)."""
    seen = []
    real = evaluate.make_jobs
    monkeypatch.setattr(evaluate, "make_jobs",
                        lambda *a: seen.append(a[4]) or real(*a))
    evaluate.main(["--policy", "closed_loop", "--episodes", "1", "--conditions", "nominal",
                   "--deformable-terrain", "--no-progress-bar", "--out", str(tmp_path / "e")])
    assert seen == [{"deformable_terrain": True}]


def test_contact_model_flag_reaches_the_envs_and_the_effect_study_pairs_two_runs(tmp_path,
                                                                                 monkeypatch):
    """--contact-model NAME sets every job's contact model; train.studies.contact_model_effect
    pairs two such runs seed by seed (the same episodes under either model)."""
    from train.studies import contact_model_effect

    seen = []
    real = evaluate.make_jobs
    monkeypatch.setattr(evaluate, "make_jobs",
                        lambda *a: seen.append(a[4]) or real(*a))
    for model in ("paper", "calibrated_cmu"):
        evaluate.main(["--policy", "closed_loop", "paper_A_12rpm", "--episodes", "2",
                       "--conditions", "nominal", "--contact-model", model,
                       "--no-progress-bar", "--out", str(tmp_path / model)])
    assert seen == [{"contact_model": "paper"}, {"contact_model": "calibrated_cmu"}]
    first = contact_model_effect.load_outcomes(tmp_path / "paper")
    second = contact_model_effect.load_outcomes(tmp_path / "calibrated_cmu")
    assert set(first) == {("nominal", "closed_loop"), ("nominal", "paper_A_12rpm")}
    result = contact_model_effect.compare(first, second, "closed_loop", block=1)
    row = result["nominal"]["policies"]["paper_A_12rpm"]
    a, b = first[("nominal", "paper_A_12rpm")], second[("nominal", "paper_A_12rpm")]
    assert row["first"][0] == np.mean(list(a.values()))
    assert row["second"][0] == np.mean(list(b.values()))
    assert len(row["gain_blocks"]) == 2
    text = contact_model_effect.markdown(result, ("paper", "calibrated_cmu"), "closed_loop")
    assert "| paper_A_12rpm |" in text and "(reference)" in text
    with pytest.raises(ValueError, match="reference='shipped' is not among"):
        contact_model_effect.compare(first, second, "shipped")
    with pytest.raises(ValueError, match="no episodes.csv"):
        contact_model_effect.load_outcomes(tmp_path)


def test_the_physics_before_the_speed_round_reaches_the_envs(tmp_path, monkeypatch):
    """--physics-dt 1/240 --slip-damping-scheme explicit: every job's env runs the physics of
    before the speed round (the default is 1/120 s with the implicit slip damping)."""
    seen = []
    real = evaluate.make_jobs
    monkeypatch.setattr(evaluate, "make_jobs",
                        lambda *a: seen.append(a[4]) or real(*a))
    evaluate.main(["--policy", "closed_loop", "--episodes", "1", "--conditions", "nominal",
                   "--physics-dt", str(1 / 240), "--slip-damping-scheme", "explicit",
                   "--no-progress-bar", "--out", str(tmp_path / "e")])
    assert seen == [{"physics_dt_s": 1 / 240, "sim_config": {"slip_damping_scheme": "explicit"}}]
    from rover_env import ENV_ID

    env = gym.make(ENV_ID, **seen[0])
    sim = env.unwrapped.config.sim
    assert (sim.physics_dt_s, sim.slip_damping_scheme) == (1 / 240, "explicit")
    env.close()


def test_extra_conditions_are_evaluated_and_reported_by_name(tmp_path):
    """held-out-deformable (rover_env.conditions.EXTRA_CONDITIONS) is not in the default
    evaluation but runs by name, and train.report keeps it."""
    from train import report

    out = tmp_path / "e"
    evaluate.main(["--policy", "closed_loop", "--episodes", "1", "--conditions",
                   "held-out-deformable", "--no-progress-bar", "--out", str(out)])
    with open(out / "episodes.csv") as fh:
        assert {r["condition"] for r in csv.DictReader(fh)} == {"held-out-deformable"}
    # only nominal episodes are recorded: no empty trajectory figure, none linked
    assert not (out / "trajectories_nominal.png").exists()
    assert "trajectories_nominal" not in (out / "report.md").read_text()
    assert (out / "success_and_error.png").exists()
    report.main(["--episodes-csv", str(out / "episodes.csv"), "--out", str(tmp_path / "r")])
    assert "held-out-deformable" in (tmp_path / "r" / "report.md").read_text()


def test_sensing_noise_scale_reaches_the_envs(tmp_path, monkeypatch):
    """--sensing-noise-scale K replaces every job's sensing by the realistic preset times K."""
    from rover_env.sensing import SENSOR_PRESETS

    seen = []
    real = evaluate.make_jobs
    monkeypatch.setattr(evaluate, "make_jobs",
                        lambda *a: seen.append(a[4]) or real(*a))
    evaluate.main(["--policy", "closed_loop", "--episodes", "1", "--conditions", "hard",
                   "--sensing-noise-scale", "4", "--no-progress-bar", "--out", str(tmp_path)])
    noise = seen[0]["sensing"]
    assert noise.slip_ratio_std == pytest.approx(4 * SENSOR_PRESETS["realistic"].slip_ratio_std)
    assert noise.odometry_delay_s == pytest.approx(1.2)


def test_report_gives_success_by_family_for_held_out():
    """held-out's section has a row per policy of success by family, seed s in family s % 6;
    a condition of one family has none."""
    from rover_env.conditions import HELD_OUT_FAMILIES

    names = list(HELD_OUT_FAMILIES)
    rows = [{"policy": "closed_loop", "condition": c, "seed": s, "success": int(s % 6 == 0),
             "termination_reason": "goal_reached" if s % 6 == 0 else "slid_downhill",
             "traction_margin": 3.0, "time_s": 20.0, "cross_track_error_m": 0.1,
             "energy_j": 500.0, "mean_slip_ratio": 0.3, "max_sinkage_m": 0.04}
            for c in ("held-out", "hard") for s in range(12)]
    summary = evaluate.summarize(rows)
    assert summary[("closed_loop", "held-out")]["families"] == {
        name: (1.0 if i == 0 else 0.0, 2) for i, name in enumerate(names)}
    assert summary[("closed_loop", "hard")]["families"] == {}
    lines = evaluate.report_lines(summary, ["closed_loop"], "held-out")
    assert "| policy | " + " | ".join(names) + " |" in lines
    assert "| closed_loop | 1.00 (2) | " + " | ".join(["0.00 (2)"] * 5) + " |" in lines
    assert not any("by family" in line
                   for line in evaluate.report_lines(summary, ["closed_loop"], "hard"))


@pytest.mark.parametrize(("args", "flag"), [
    (["--conditions"], "--conditions"), (["--policy"], "--policy"),
    (["--sensing-noise-scale", "-1"], "--sensing-noise-scale"),
    (["--sensing-noise-scale", "20"], "--sensing-noise-scale"),
    (["--chunk-episodes", "0"], "--chunk-episodes"), (["--physics-dt", "-1"], "--physics-dt"),
    (["--physics-dt", "0.5"], "--physics-dt"),
    (["--conditions", "nominal", "nominal"], "--conditions"),
    (["--policy", "closed_loop", "closed_loop"], "--policy"), (["--episodes", "0"], "--episodes"),
    (["--workers", "0"], "--workers"), (["--first-seed", "-1"], "--first-seed"),
    (["--contact-model", "bekker"], "--contact-model"),
])
def test_evaluate_flags_are_checked_before_any_work(args, flag, tmp_path, capsys):
    out = tmp_path / "eval"
    with pytest.raises(SystemExit) as excinfo:
        evaluate.main(["--policy", "closed_loop", "--episodes", "1", *args, "--out", str(out)])
    assert excinfo.value.code == 2 and f"argument {flag}" in capsys.readouterr().err
    assert not out.exists()


def test_evaluate_rejects_unknown_policy(tmp_path):
    with pytest.raises(ValueError, match="policy='nope'"):
        evaluate.main(["--policy", "nope", "--episodes", "1", "--out", str(tmp_path)])


# ---------------------------------------------------------------------- flags
@pytest.mark.parametrize(("flag", "value"), [
    ("--total-timesteps", "0"), ("--total-timesteps", "-5"), ("--total-timesteps", "1.5"),
    ("--n-envs", "0"), ("--n-envs", "-1"), ("--eval-freq", "0"), ("--eval-episodes", "0"),
    ("--checkpoint-freq", "-1"), ("--seed", "-1"), ("--algo", "dqn"), ("--run-name", "a/b"),
    ("--hyperparams", "no_such.yml"), ("--resume", "no_such_run"),
])
def test_bad_flag_values_are_usage_errors_naming_flag_and_value(flag, value, capsys):
    with pytest.raises(SystemExit) as excinfo:
        train_mod.parse_args([flag, value])
    assert excinfo.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {flag}" in err and value in err


def test_flags_are_typed_and_unset_ones_are_none():
    cfg = train_mod.parse_args(["--total-timesteps", "64", "--seed", "7", "--no-progress-bar"])
    assert (cfg.total_timesteps, cfg.seed, cfg.progress_bar) == (64, 7, False)
    assert cfg.n_envs is None and cfg.hyperparams is None  # None: the YAML's value


def test_resume_takes_only_the_budget_and_runtime_flags(tmp_path, capsys):
    (tmp_path / "config.yml").write_text("flags: {}\n")
    with pytest.raises(SystemExit):
        train_mod.parse_args(["--resume", str(tmp_path), "--n-envs", "3"])
    assert "--n-envs cannot be given with --resume" in capsys.readouterr().err
    cfg = train_mod.parse_args(["--resume", str(tmp_path), "--total-timesteps", "9"])
    assert cfg.resume == str(tmp_path) and cfg.total_timesteps == 9


@pytest.mark.parametrize(("key", "value"), [("n_timesteps", 0), ("n_envs", -1), ("n_envs", 1.5)])
def test_hyperparams_yaml_counts_are_validated(tmp_path, key, value):
    table = yaml.safe_load((REPO / "train/hyperparams/ppo.yml").read_text())
    table["RoverSlopeTraverse-v1"][key] = value
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump(table))
    with pytest.raises(ValueError, match=f"{key}={value!r}"):
        common.load_hyperparams("ppo", "RoverSlopeTraverse-v1", str(path))


# ---------------------------------------------------------------------- interrupt and resume
def _descendants(pid: int) -> list[int]:
    """Process ids of every descendant of ``pid`` (the forkserver and its workers)."""
    children = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(stat[1]) == pid:
                children.append(int(entry))
    return children + [d for c in children for d in _descendants(c)]


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.fixture(scope="module")
def interrupted_run(tmp_path_factory) -> dict:
    """A 2-worker PPO run sent SIGINT on its whole process group (as Ctrl-C does) once it has
    written its first evaluation; the outcome and the timing of its exit."""
    if not Path("/proc/self/stat").is_file():
        pytest.skip("needs /proc to find the worker processes")
    out = tmp_path_factory.mktemp("interrupted")
    log_out, log_err = (out / "stdout.txt").open("w+"), (out / "stderr.txt").open("w+")
    proc = subprocess.Popen(
        [sys.executable, "-m", "train.train", "--seed", "5", "--total-timesteps", "1000000",
         "--n-envs", "2", "--eval-freq", "256", "--eval-episodes", "1", "--checkpoint-freq",
         "128", "--out", str(out), "--run-name", "run", "--no-progress-bar"],
        cwd=REPO, stdout=log_out, stderr=log_err, start_new_session=True)
    run = out / "run"
    try:
        deadline = time.monotonic() + 120
        while not (run / "evaluations.npz").is_file():
            assert proc.poll() is None and time.monotonic() < deadline, "training did not start"
            time.sleep(0.05)
        workers = _descendants(proc.pid)
        t0 = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=60)
        exit_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    log_out.seek(0)
    log_err.seek(0)
    return {"run": run, "returncode": proc.returncode, "exit_s": exit_s, "workers": workers,
            "stdout": log_out.read(), "stderr": log_err.read()}


def test_interrupt_saves_the_current_state_and_exits_within_seconds(interrupted_run):
    from stable_baselines3 import PPO

    r = interrupted_run
    assert r["returncode"] == 128 + signal.SIGINT, r["stderr"][-3000:]
    assert r["exit_s"] < 5.0
    assert "Traceback" not in r["stderr"] and "EOFError" not in r["stderr"]
    lines = r["stdout"].strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("interrupted by SIGINT at ")
    steps = PPO.load(str(r["run"] / "model.zip"), device="cpu").num_timesteps
    assert f" at {steps} steps: saved model.zip + vecnormalize.pkl in " in lines[0]
    assert steps >= 256 and (r["run"] / "vecnormalize.pkl").is_file()
    summary = yaml.safe_load((r["run"] / "train_summary.json").read_text())
    assert summary["num_timesteps"] == steps and summary["interrupted_by"] == "SIGINT"
    assert len(r["workers"]) >= 3  # the forkserver and two workers
    time.sleep(0.5)
    assert not [pid for pid in r["workers"] if _running(pid)]


def test_newest_saved_state_by_num_timesteps(tiny_run, tmp_path):
    """model.zip (1024 steps) against checkpoints before and after it; a tie takes model.zip."""
    shutil.copy(tiny_run / "model.zip", tmp_path / "model.zip")
    (tmp_path / "checkpoints").mkdir()
    for steps in (512, 1024):
        (tmp_path / "checkpoints" / f"model_{steps}_steps.zip").touch()
    newest = train_mod.saved_states(tmp_path)[-1]
    assert (newest.num_timesteps, newest.model_path.name) == (1024, "model.zip")
    assert newest.vecnormalize_path == tmp_path / "vecnormalize.pkl"
    (tmp_path / "checkpoints" / "model_2048_steps.zip").touch()
    newest = train_mod.saved_states(tmp_path)[-1]
    assert (newest.num_timesteps, newest.model_path.name) == (2048, "model_2048_steps.zip")
    assert newest.vecnormalize_path.name == "model_vecnormalize_2048_steps.pkl"


def test_resume_continues_from_the_interrupted_state_and_appends_evaluations(interrupted_run,
                                                                           capsys):
    from stable_baselines3 import PPO

    run = interrupted_run["run"]
    steps = PPO.load(str(run / "model.zip"), device="cpu").num_timesteps
    checkpoints = train_mod.saved_states(run)[:-1]
    assert checkpoints and checkpoints[-1].num_timesteps < steps  # model.zip is the newest
    before = dict(np.load(run / "evaluations.npz"))
    weights = hashlib.sha256((run / "model.zip").read_bytes()).hexdigest()

    # a budget the run has reached already: nothing is trained, no weights are replaced
    train_mod.main(["--resume", str(run), "--total-timesteps", str(steps), "--no-progress-bar"])
    assert "nothing to train" in capsys.readouterr().out
    assert hashlib.sha256((run / "model.zip").read_bytes()).hexdigest() == weights
    assert not (run / "monitor_resume1").exists()

    # PPO collects whole rollouts (n_steps 512 x 2 envs = 1024): the run goes on from the start
    # of the rollout it was interrupted in (never learned from) to the budget rounded up to
    # whole rollouts, as an uninterrupted run would
    rollout = 1024
    start, budget = steps - steps % rollout, -(-(steps + 1) // rollout) * rollout
    _run("-m", "train.train", "--resume", str(run), "--total-timesteps", str(steps + 1),
         "--no-progress-bar")
    assert PPO.load(str(run / "model.zip"), device="cpu").num_timesteps == budget
    assert (run / "monitor_resume1").is_dir()
    after = np.load(run / "evaluations.npz")
    kept = before["timesteps"] <= start  # later ones were of the discarded steps
    n = int(kept.sum())
    for key in ("timesteps", "results", "ep_lengths", "successes"):
        np.testing.assert_array_equal(after[key][:n], before[key][kept])
    # every 256 steps of the run (--eval-freq), the first part's and the resumed part's
    np.testing.assert_array_equal(after["timesteps"], np.arange(256, budget + 1, 256))


def test_an_interrupted_run_resumes_to_the_budget_with_the_run_checkpoint_names(tmp_path,
                                                                               monkeypatch,
                                                                               capsys):
    """SIGINT in the middle of the third rollout (rollouts of 32 steps x 2 envs = 64), then
    --resume: the run ends at the budget (300) rounded up to whole rollouts, 320 steps, as an
    uninterrupted one would, its checkpoints every 40 steps of the run, no bar drawn into a
    stdout that is not a terminal, and the summary is strict JSON (no evaluation ran:
    best_mean_reward null)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    hp = yaml.safe_load((REPO / "train" / "hyperparams" / "ppo.yml").read_text())
    hp["RoverSlopeTraverse-v1"].update(n_steps=32, batch_size=64, n_epochs=1, n_envs=2)
    hyperparams = tmp_path / "ppo_tiny.yml"
    hyperparams.write_text(yaml.safe_dump(hp))
    rollout, total, checkpoint_freq, interrupt_at = 64, 300, 40, 150

    class InterruptAt(BaseCallback):
        """Sends this process SIGINT (as Ctrl-C does) once the run has ``interrupt_at`` steps."""

        def _on_step(self) -> bool:
            if self.num_timesteps == interrupt_at:
                os.kill(os.getpid(), signal.SIGINT)
            return True

    callbacks = train_mod._callbacks

    def with_interrupt(*args, **kwargs):
        eval_cb, callback_list = callbacks(*args, **kwargs)
        callback_list.callbacks.append(InterruptAt())
        return eval_cb, callback_list

    monkeypatch.setattr(train_mod, "_callbacks", with_interrupt)
    with pytest.raises(SystemExit) as stopped:
        train_mod.main(["--seed", "7", "--hyperparams", str(hyperparams), "--vec-env", "native",
                        "--total-timesteps", str(total), "--eval-freq", "100000",
                        "--checkpoint-freq", str(checkpoint_freq), "--out", str(tmp_path),
                        "--run-name", "run", "--no-progress-bar"])
    assert stopped.value.code == 128 + signal.SIGINT
    run = tmp_path / "run"
    steps = PPO.load(str(run / "model.zip"), device="cpu").num_timesteps
    assert interrupt_at < steps < 3 * rollout
    monkeypatch.setattr(train_mod, "_callbacks", callbacks)

    budget = -(-total // rollout) * rollout
    capsys.readouterr()
    train_mod.main(["--resume", str(run), "--torch-threads", "1"])  # the bar's flag on (default)
    printed = capsys.readouterr()
    assert "━" not in printed.out + printed.err  # stdout is not a terminal: no bar
    assert printed.out.startswith(f"run written to {run} ({budget} steps in ")
    assert PPO.load(str(run / "model.zip"), device="cpu").num_timesteps == budget
    names = sorted((p.name for p in (run / "checkpoints").glob("model_*_steps.zip")),
                   key=lambda name: int(name.split("_")[1]))
    assert names == [f"model_{n}_steps.zip" for n in range(checkpoint_freq, budget + 1,
                                                            checkpoint_freq)]

    def no_constants(name):
        raise AssertionError(f"train_summary.json holds {name}, which is not JSON")

    summary = json.loads((run / "train_summary.json").read_text(), parse_constant=no_constants)
    assert summary["num_timesteps"] == budget and summary["best_mean_reward"] is None
    assert summary["interrupted_by"] is None
    assert summary["wall_time_s"] > summary["learn_time_s"] > 0
    resumed_from = steps - steps % rollout
    assert summary["steps_per_s"] == pytest.approx((budget - resumed_from)
                                                   / summary["learn_time_s"])


def test_checkpoint_is_evaluable_with_its_own_vecnormalize(tiny_run, tmp_path):
    ckpt = tiny_run / "checkpoints" / "model_512_steps.zip"
    with (tiny_run / "checkpoints" / "model_vecnormalize_512_steps.pkl").open("rb") as fh:
        own = pickle.load(fh)
    with (tiny_run / "vecnormalize.pkl").open("rb") as fh:
        final = pickle.load(fh)
    assert own.obs_rms.count < final.obs_rms.count
    policy = load_policy(ckpt)
    assert policy.vec_normalize.obs_rms.count == own.obs_rms.count
    obs = np.linspace(-1.0, 1.0, 28)
    np.testing.assert_array_equal(policy.normalize(obs), own.normalize_obs(obs))

    evaluate.main(["--policy", str(ckpt), "--conditions", "nominal", "--episodes", "1",
                   "--workers", "1", "--out", str(tmp_path / "eval")])
    with (tmp_path / "eval" / "episodes.csv").open() as fh:
        assert [r["policy"] for r in csv.DictReader(fh)] == ["tiny/model_512_steps"]  # its run

    # a model saved without the statistics its run normalized with is refused
    lone = tmp_path / "run" / "checkpoints"
    lone.mkdir(parents=True)
    shutil.copy(tiny_run / "config.yml", tmp_path / "run" / "config.yml")
    shutil.copy(ckpt, lone / ckpt.name)
    with pytest.raises(FileNotFoundError, match="no VecNormalize pickle"):
        load_policy(lone / ckpt.name)


def test_close_vec_env_terminates_a_stuck_worker():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = SubprocVecEnv([lambda: gym.make("CartPole-v1")] * 2, start_method="forkserver")
    stuck = venv.processes[0]
    os.kill(stuck.pid, signal.SIGSTOP)  # SB3's close() would wait for it forever
    t0 = time.monotonic()
    common.close_vec_env(venv, timeout_s=1.0)
    assert time.monotonic() - t0 < 5.0
    assert venv.closed and not any(p.is_alive() for p in venv.processes)


def test_make_vec_env_builds_the_envs_as_sb3_does(tmp_path):
    """Same first observations and action-space samples as SB3's make_vec_env, Monitor files
    per env, for the same seed."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env

    kwargs = {"randomize": True, "sensing": "realistic"}
    ours = common.make_vec_env("RoverSlopeTraverse-v1", 2, 5, kwargs, tmp_path / "m")
    theirs = sb3_make_vec_env("rover_env:RoverSlopeTraverse-v1", n_envs=2, seed=5,
                              env_kwargs=kwargs)
    try:
        np.testing.assert_array_equal(ours.reset(), theirs.reset())
        for a, b in zip(ours.get_attr("action_space"), theirs.get_attr("action_space"),
                        strict=True):
            np.testing.assert_array_equal(a.sample(), b.sample())
    finally:
        common.close_vec_env(ours)
        theirs.close()
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["0.monitor.csv",
                                                                  "1.monitor.csv"]


def test_env_kwargs_per_env_reach_env_i_mod_len():
    venv = common.make_vec_env(
        "RoverSlopeTraverse-v1", 1, 0, {"randomize": True, "traction_margin_range": [2.0, 99.0]},
        env_kwargs_per_env=[{"traction_margin_range": [2.0, 2.5]}])
    try:
        venv.reset()
        margins = [venv.envs[0].unwrapped.task.episode.traction_margin]
        for _ in range(3):
            venv.envs[0].reset()
            margins.append(venv.envs[0].unwrapped.task.episode.traction_margin)
    finally:
        venv.close()
    assert all(2.0 <= m <= 2.5 for m in margins), margins
    with pytest.raises(ValueError, match="env_kwargs_per_env=.*non-empty list of mappings"):
        common.per_env_kwargs({"traction_margin_range": [2.0, 2.5]})
    with pytest.raises(ValueError, match="env_kwargs_per_env"):
        common.per_env_kwargs([])


# ---------------------------------------------------------------------- hyperparameter files
_YMLS = common.hyperparams_files()
_TRAIN_YMLS = [p for p in _YMLS if p.name != "zoo_ppo.yml"]  # the zoo's own format


def test_the_hyperparams_layout():
    """The shipped and baseline configs at the top, the superseded experiments archived."""
    top = {p.name for p in _YMLS if p.parent == common.HYPERPARAMS_DIR}
    archived = {p.name for p in _YMLS if p.parent == common.ARCHIVE_DIR}
    assert top == {"ppo.yml", "sac.yml", "ppo_residual.yml", "ppo_residual_v5.yml",
                   "ppo_residual_traverse.yml", "zoo_ppo.yml"}
    assert archived == {"ppo_residual_v2.yml", "ppo_residual_v3.yml", "ppo_residual_v4.yml",
                        "ppo_residual_v2_hardtrain.yml", "ppo_scratch_v2.yml"}


def _as_tuples(kwargs) -> dict:
    """YAML's lists as the conditions' tuples, to compare kwargs."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in kwargs.items()}


def test_as_tuples_sees_a_condition_spelled_out():
    from rover_env.conditions import get_condition

    spelled = {"randomize": True, "sensing": "realistic", "traction_margin_range": [2.0, math.inf]}
    assert _as_tuples(spelled) == dict(get_condition("randomized").families[0])


def _algo_of(path: Path) -> str:
    return "sac" if path.name.startswith("sac") else "ppo"


@pytest.mark.parametrize("path", _TRAIN_YMLS, ids=lambda p: p.name)
def test_each_hyperparams_yml_loads_and_its_env_kwargs_build_an_env(path):
    """Through train.train's loader; every env of the run (env_kwargs updated per env, and the
    evaluation env) is built and reset; a condition is named, not repeated."""
    import yaml

    from rover_env.conditions import CONDITIONS, TRAVERSE_CONDITIONS

    (env_name,) = yaml.safe_load(path.read_text())  # one env id per file
    assert env_name in (rover_env.ENV_NAME, rover_env.TRAVERSE_ENV_NAME)
    conditions = TRAVERSE_CONDITIONS if env_name == rover_env.TRAVERSE_ENV_NAME else CONDITIONS
    hp = common.load_hyperparams(_algo_of(path), env_name, path)
    train_kwargs = dict(hp.get("env_kwargs") or {})
    assert train_kwargs.get("condition") in conditions, train_kwargs
    per_env = common.per_env_kwargs(hp.get("env_kwargs_per_env")) or [{}]
    kwargs_list = [{**train_kwargs, **e} for e in per_env]
    if "eval_env_kwargs" in hp:
        assert hp["eval_env_kwargs"].get("condition") in conditions
        kwargs_list.append(dict(hp["eval_env_kwargs"]))
    for kwargs in kwargs_list:
        for condition in conditions.values():  # no yml spells out a condition's kwargs
            assert _as_tuples({k: v for k, v in kwargs.items() if k != "condition"}) not in [
                _as_tuples(f) for f in condition.families], (path.name, kwargs)
        env = common.make_env(env_name, False, **kwargs)
        try:
            obs, info = env.reset(seed=0)
            assert env.observation_space.contains(obs)
        finally:
            env.close()


def test_the_shipped_config_trains_on_randomized_with_the_hard_band_in_every_other_env():
    from rover_env.conditions import HARD_MARGIN_BAND

    hp = common.load_hyperparams("ppo", rover_env.ENV_NAME,
                                 common.HYPERPARAMS_DIR / "ppo_residual_v5.yml")
    assert hp["env_kwargs"] == {"condition": "randomized"}
    assert hp["env_kwargs_per_env"] == [{}, {"traction_margin_range": list(HARD_MARGIN_BAND)}]
    assert hp["eval_env_kwargs"] == {"condition": "hard"}


def test_the_training_env_of_a_condition_is_the_condition_env():
    """``condition`` reaches gym.make through make_vec_env: the first episode of the training
    env seeded s is the benchmark's episode s of "randomized" (and with an override, its
    band)."""
    from rover_env import ENV_ID

    for extra, band in (({}, None), ({"traction_margin_range": [2.0, 2.5]}, (2.0, 2.5))):
        venv = common.make_vec_env(rover_env.ENV_NAME, 1, 11, {"condition": "randomized"},
                                   env_kwargs_per_env=[extra])
        env = gym.make(ENV_ID, condition="randomized", **extra)
        try:
            obs = venv.reset()
            reference, _ = env.reset(seed=11)
            np.testing.assert_array_equal(obs[0], reference)
            margin = venv.envs[0].unwrapped.task.episode.traction_margin
            assert margin == env.unwrapped.task.episode.traction_margin
            if band is not None:
                assert band[0] <= margin <= band[1]
        finally:
            common.close_vec_env(venv)
            env.close()


def test_a_moved_hyperparams_path_names_the_archive(capsys):
    with pytest.raises(SystemExit):
        train_mod.parse_args(["--hyperparams", "train/hyperparams/ppo_residual_v2.yml"])
    assert "archive" in capsys.readouterr().err
    cfg = train_mod.parse_args(["--hyperparams",
                                str(common.ARCHIVE_DIR / "ppo_residual_v2.yml")])
    assert cfg.hyperparams.endswith("archive/ppo_residual_v2.yml")
