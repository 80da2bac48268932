"""The distilled student (agents.student, train.distill): a tiny DAgger run trains, saves, loads
and predicts deterministically, and the student sees nothing privileged."""

from __future__ import annotations

import dataclasses
import json

import gymnasium as gym
import numpy as np
import pytest

import rover_env  # noqa: F401
from agents.registry import make_agent
from agents.student import StudentFeatures, is_student_file, load_student
from rover_env import ENV_ID
from train import distill, evaluate

TINY = ["--iterations", "2", "--episodes-per-iter", "2", "--max-steps", "25",
        "--teacher-crab-deg", "0", "20", "--teacher-horizon", "4", "--window", "3",
        "--hidden", "16", "--epochs", "2", "--workers", "0", "--seed", "3"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("distill")
    summary = distill.main(["--out", str(out), *TINY])
    return out, summary


def test_a_resumed_run_is_the_straight_run(run, tmp_path):
    """One iteration, then --resume to two: the same data and the same student as the fixture's
    two iterations in one go; --resume with a changed argument or nothing to do is refused."""
    straight, _ = run
    out = tmp_path / "resumed"
    distill.main(["--out", str(out), *TINY, "--iterations", "1"])  # the last --iterations wins
    summary = distill.main(["--out", str(out), "--resume", *TINY])
    assert [r["iteration"] for r in summary["iterations"]] == [0, 1]
    assert summary["resumed"][0]["from_iteration"] == 1
    a, b = np.load(straight / "dataset.npz"), np.load(out / "dataset.npz")
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    obs = np.load(straight / "dataset.npz")["x"][:5]
    base = np.zeros((5, 8), dtype=np.float32)
    np.testing.assert_array_equal(load_student(straight / "student_iter1.zip").act(obs, base),
                                  load_student(out / "student_iter1.zip").act(obs, base))
    with pytest.raises(ValueError, match="nothing to do"):
        distill.main(["--out", str(out), "--resume", *TINY])
    with pytest.raises(ValueError, match="holds no run to continue"):
        distill.main(["--out", str(tmp_path / "empty"), "--resume", *TINY])
    with pytest.raises(ValueError, match="--lr is 0.01, the run's was 0.001"):
        distill.main(["--out", str(out), "--resume", *TINY, "--iterations", "3", "--lr", "0.01"])


def _rollout(agent, env, seed: int, steps: int):
    obs, _ = env.reset(seed=seed)
    observations, actions = [], []
    for k in range(steps):
        action, _ = agent.predict(obs, episode_start=np.array([k == 0]), deterministic=True)
        observations.append(obs)
        actions.append(action)
        obs, *_ = env.step(action)
    return np.stack(observations), np.stack(actions)


def test_dagger_run_writes_sizes_and_a_loadable_student(run):
    out, summary = run
    rows = summary["iterations"]
    assert [r["beta"] for r in rows] == [1.0, 0.5]
    assert rows[0]["student_driven_steps"] == 0 and rows[1]["student_driven_steps"] > 0
    assert rows[1]["aggregate_steps"] == rows[0]["new_steps"] + rows[1]["new_steps"]
    # 2 crab angles x 2 wheel speeds x 4 steps of horizon at steps 0, 10, 20 of 25
    assert rows[0]["teacher_sim_steps_per_label"] == pytest.approx(3 * 16 / 25)
    saved = json.loads((out / "summary.json").read_text())
    assert saved["iterations"][1]["new_steps"] == rows[1]["new_steps"]
    assert all(ep["seed"] >= 100000 for ep in saved["episodes"])
    path = out / "student.zip"
    assert is_student_file(path)
    env = gym.make(ENV_ID, condition="randomized")
    try:
        a = _rollout(make_agent(str(path), env), env, seed=100500, steps=8)[1]
        b = _rollout(load_student(path), env, seed=100500, steps=8)[1]
        np.testing.assert_array_equal(a, b)  # deterministic, and the same via the registry
        assert a.shape == (8, 8) and np.all(np.abs(a) <= 1.0)
    finally:
        env.close()


def test_student_inputs_are_the_realistic_observation_history(run):
    """The dataset's student inputs are built from exactly the observations an env with
    sensing="realistic" returns for the executed actions, and nothing else."""
    out, summary = run
    data = np.load(out / "dataset.npz")
    student = load_student(out / "student.zip")
    for ep in summary["episodes"]:
        rows = data["episode"] == ep["episode"]
        env = gym.make(ENV_ID, condition=ep["condition"], sensing="realistic")
        try:
            assert env.unwrapped.config.sensing.name == "realistic"
            obs, _ = env.reset(seed=ep["seed"])
            features = StudentFeatures(student.config)
            for k, (action, x) in enumerate(zip(data["executed"][rows], data["x"][rows])):
                np.testing.assert_array_equal(obs, data["obs"][rows][k])
                built, _ = features(obs[None, :], np.array([k == 0]))
                np.testing.assert_array_equal(built[0].astype(np.float32), x)
                features.push_action(action[None, :])
                obs, *_ = env.step(action)
        finally:
            env.close()


def test_a_privileged_change_does_not_change_the_action(run):
    """The same observations give the same actions whatever the env's true soil: the student
    reads the observation history only."""
    out, _ = run
    env = gym.make(ENV_ID, condition="randomized", sensing="realistic")
    try:
        observations, actions = _rollout(load_student(out / "student.zip"), env, 100501, 8)
        sim = env.unwrapped.sim
        sim.soil = dataclasses.replace(sim.soil, cohesion_pa=sim.soil.cohesion_pa * 3.0)
        replay = load_student(out / "student.zip")
        again = np.stack([replay.predict(o, episode_start=np.array([k == 0]))[0]
                          for k, o in enumerate(observations)])
        np.testing.assert_array_equal(actions, again)
        # and the observations do change the action: the input is not ignored
        shifted = observations.copy()
        shifted[:, 0:3] = observations[::-1, 0:3]
        other = load_student(out / "student.zip")
        moved = np.stack([other.predict(o, episode_start=np.array([k == 0]))[0]
                          for k, o in enumerate(shifted + 0.05)])
        assert not np.array_equal(moved, actions)
    finally:
        env.close()


def test_export_and_the_reserved_seeds(run, tmp_path):
    from train.export_policy import STEM, export_student

    out, _ = run
    (tmp_path / f"{STEM}_vecnormalize.pkl").write_bytes(b"stale")
    shipped = export_student(out / "student.zip", tmp_path)
    assert is_student_file(shipped) and not (tmp_path / f"{STEM}_vecnormalize.pkl").exists()
    env = gym.make(ENV_ID, condition="randomized")
    try:
        a = _rollout(make_agent(str(shipped), env), env, 100502, 5)[1]
        b = _rollout(load_student(out / "student.zip"), env, 100502, 5)[1]
        np.testing.assert_array_equal(a, b)
    finally:
        env.close()
    with pytest.raises(ValueError, match="reserved"):
        distill.main(["--out", str(tmp_path / "x"), "--first-seed", "30100", *TINY])


def test_pairs_are_paired_on_seeds(tmp_path):
    path = tmp_path / "episodes.csv"
    rest = ",goal_reached,2.5,10,20,0.1,500,0.2,0.03"  # the other train.evaluate columns
    lines = [",".join(evaluate.COLUMNS)]
    for seed, (a, b) in enumerate([(1, 0), (1, 0), (1, 1), (0, 1), (0, 0)]):
        lines += [f"s,hard,{seed},{a}{rest}", f"c,hard,{seed},{b}{rest}"]
    path.write_text("\n".join(lines) + "\n")
    (row,) = distill.pairs([path], "s", ["c"])
    assert (row["won"], row["lost"], row["episodes"]) == (2, 1, 5)
    assert row["difference"] == pytest.approx(0.2) and row["mcnemar_p"] == pytest.approx(1.0)


def _fake_distill_run(path, seed, success, select_episodes=20):
    path.mkdir(parents=True)
    iterations = [{"aggregate_steps": 100 * (i + 1), **({"select_success": s} if s is not None
                                                        else {})}
                  for i, s in enumerate(success)]
    (path / "summary.json").write_text(json.dumps({
        "args": {"seed": seed, "select_episodes": select_episodes, "select_condition": "hard"},
        "iterations": iterations, "selected_iteration": len(success) - 1,
        "controller_select_success": 0.4}))


def test_student_curves_plot_each_run_and_reject_runs_without_selection(tmp_path, capsys):
    from train.studies import student_curves

    _fake_distill_run(tmp_path / "s1", 1, [0.2, 0.5, 0.55])
    _fake_distill_run(tmp_path / "s2", 2, [0.3, 0.45, 0.6])
    out = tmp_path / "curves.png"
    curves = student_curves.main([str(tmp_path / "s1"), str(tmp_path / "s2"), "--out", str(out)])
    assert [c["seed"] for c in curves] == [1, 2]
    assert list(curves[1]["labels"]) == [100, 200, 300]
    assert out.stat().st_size > 10_000
    assert "| s2 | 2 (selected) | 300 | 0.60 |" in capsys.readouterr().out
    _fake_distill_run(tmp_path / "s3", 3, [0.3, None])
    with pytest.raises(SystemExit):
        student_curves.main([str(tmp_path / "s3"), "--out", str(out)])
    assert "no selection scores" in capsys.readouterr().err
