"""The analysis tools of issue 10 and 11: seed-mean learning curves, the behaviour figure,
training throughput."""

from __future__ import annotations

import numpy as np
import pytest


def _fake_run(path, steps, successes):
    path.mkdir()
    np.savez(path / "evaluations.npz", timesteps=np.array(steps),
             successes=np.array(successes, dtype=float))
    return path


def test_learning_curve_mean_over_seeds(tmp_path):
    from train import plot_learning_curves

    a = _fake_run(tmp_path / "s1", [10, 20, 30], [[0, 0], [1, 0], [1, 1]])
    b = _fake_run(tmp_path / "s2", [10, 20], [[1, 0], [1, 1]])
    rows = plot_learning_curves.main([str(a), str(b), "--mean", "cfg",
                                      "--out", str(tmp_path / "lc.png")])
    # evaluation by evaluation up to the shortest run; mean of the per-run rates
    assert rows == [("cfg", 10, 0.25), ("cfg", 20, 0.75)]
    assert (tmp_path / "lc.png").stat().st_size > 5_000
    c = _fake_run(tmp_path / "s3", [14, 24], [[1, 1], [0, 0]])  # a resumed run: other steps
    rows = plot_learning_curves.main([str(a), str(c), "--mean", "cfg",
                                      "--out", str(tmp_path / "x.png")])
    assert rows == [("cfg", 12, 0.5), ("cfg", 22, 0.25)]


def test_learning_curve_from_checkpoint_evaluations(tmp_path):
    import csv
    import json

    from agents.registry import policy_label
    from train import plot_learning_curves

    assert policy_label("runs/r1/checkpoints/model_100_steps.zip") == "r1/model_100_steps"
    (tmp_path / "r1").mkdir()
    (tmp_path / "r1" / "train_summary.json").write_text(json.dumps({"num_timesteps": 300}))
    results = {"r1/model_100_steps": [0, 0, 1, 0], "r1/model_200_steps": [1, 0, 1, 0],
               "r1/model": [1, 1, 1, 0], "closed_loop": [0, 1, 0, 0]}
    path = tmp_path / "episodes.csv"
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, ["policy", "condition", "seed", "success"])
        w.writeheader()
        for policy, successes in results.items():
            for seed, success in enumerate(successes):
                w.writerow({"policy": policy, "condition": "hard", "seed": 10 + seed,
                            "success": success})
    rows = plot_learning_curves.main(["--episodes-csv", str(path), "--runs-dir", str(tmp_path),
                                      "--baseline", "closed_loop",
                                      "--out", str(tmp_path / "lc.png")])
    assert rows == [("r1", 100, 0.25), ("r1", 200, 0.5), ("r1", 300, 0.75)]
    with pytest.raises(SystemExit):
        plot_learning_curves.main(["--episodes-csv", str(path), "--baseline", "nope",
                                   "--out", str(tmp_path / "x.png")])


def test_behaviour_traces_and_figure(tmp_path):
    from train.studies import behaviour

    traces = behaviour.main(["--policy", "closed_loop", "paper_A_12rpm", "--condition",
                             "nominal", "--seed", "0", "--out", str(tmp_path / "b.png")])
    ctrl, fixed = traces["closed_loop"], traces["paper_A_12rpm"]
    assert ctrl["success"] and ctrl["termination_reason"] == "goal_reached"
    # the closed loop steers, a fixed angle does not
    assert np.ptp(ctrl["front_steer_deg"]) > 1.0
    assert np.ptp(fixed["front_steer_deg"]) < 1e-9
    assert np.all(np.diff(ctrl["t_s"]) > 0)
    assert (tmp_path / "b.png").stat().st_size > 20_000
    # the same episode twice: the same trace
    again = behaviour.trace("closed_loop", "nominal", 0)
    np.testing.assert_array_equal(again["y_rel_m"], ctrl["y_rel_m"])


def test_behaviour_rejects_bad_arguments(tmp_path):
    from train.studies import behaviour

    with pytest.raises(SystemExit):
        behaviour.main(["--policy", "closed_loop", "--condition", "mars",
                        "--out", str(tmp_path / "b.png")])
    with pytest.raises(SystemExit):
        behaviour.main(["--policy", "closed_loop", "--find", "0", "3",
                        "--out", str(tmp_path / "b.png")])


def test_throughput_counts_steps():
    from train.studies import throughput

    rate = throughput.steps_per_s(1, 256)
    assert np.isfinite(rate) and rate > 0
    native = throughput.steps_per_s(2, 256, native=True)
    assert np.isfinite(native) and native > 0


def test_episode_seeds_make_a_fixed_episode_set():
    """After reset(seed=s), the i-th automatic reset is the episode reset(seed=s + i), however
    long the episodes before it ran."""
    import gymnasium as gym

    import rover_env  # noqa: F401
    from train.common import EpisodeSeeds

    kwargs = dict(randomize=True, sensing="realistic")
    wrapped = EpisodeSeeds(gym.make("rover_env:RoverSlopeTraverse-v1", **kwargs))
    plain = gym.make("rover_env:RoverSlopeTraverse-v1", **kwargs)
    try:
        obs, _ = wrapped.reset(seed=5)
        for extra_steps, seed in ((3, 6), (0, 7)):
            for _ in range(extra_steps):  # consume noise draws: must not shift the next episode
                wrapped.step(np.full(8, 0.1, np.float32))
            obs, info = wrapped.reset()
            ref, ref_info = plain.reset(seed=seed)
            np.testing.assert_array_equal(obs, ref)
            assert info["traction_margin"] == ref_info["traction_margin"]
    finally:
        wrapped.close()
        plain.close()


def test_export_a_checkpoint_with_its_statistics(tmp_path):
    from train.export_policy import STEM, export

    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "config.yml").write_text("flags: {algo: ppo}\n")
    (run / "checkpoints" / "model_10_steps.zip").write_bytes(b"weights-10")
    (run / "checkpoints" / "model_vecnormalize_10_steps.pkl").write_bytes(b"stats-10")
    (run / "vecnormalize.pkl").write_bytes(b"stats-final")
    dest = tmp_path / "shipped"
    export(run, dest=dest, model=run / "checkpoints" / "model_10_steps.zip")
    assert (dest / f"{STEM}.zip").read_bytes() == b"weights-10"
    assert (dest / f"{STEM}_vecnormalize.pkl").read_bytes() == b"stats-10"
    assert (dest / "config.yml").is_file()
    other = tmp_path / "other"
    other.mkdir()
    (other / "config.yml").write_text("flags: {algo: ppo}\n")
    with pytest.raises(ValueError, match="is not a model of run"):
        export(other, dest=dest, model=run / "checkpoints" / "model_10_steps.zip")
    traverse = tmp_path / "traverse"
    export(run, dest=traverse, model=run / "checkpoints" / "model_10_steps.zip",
           stem="ppo_rover_traverse")
    assert (traverse / "ppo_rover_traverse.zip").read_bytes() == b"weights-10"
    assert (traverse / "ppo_rover_traverse_vecnormalize.pkl").read_bytes() == b"stats-10"
    with pytest.raises(ValueError, match="stem='a/b' is invalid"):
        export(run, dest=traverse, model=run / "checkpoints" / "model_10_steps.zip", stem="a/b")


def test_benchmark_reports_the_env_step_ratio_of_case_c_at_12_rpm():
    import math

    from rover_env.action_scaling import PAPER_WHEEL_SPEED_RAD_S, ActionScaling
    from train.benchmarks import env_step as benchmark

    steer, wheels = ActionScaling().commands(benchmark.CASE_C_ACTION)
    np.testing.assert_allclose(np.degrees(steer), 15.0, rtol=1e-6)
    np.testing.assert_allclose(wheels, PAPER_WHEEL_SPEED_RAD_S, rtol=1e-6)
    out = benchmark.main(["--steps", "50", "--env-steps", "5"])
    assert out["physics_steps_per_env_step"] == 12  # the default 1/120 s
    assert math.isclose(out["env_step_to_bare_step_ratio"],
                        out["env_step_ms"] * 1e3 / out["bare_step_us"])
    assert math.isclose(out["env_step_ratio_floor"], 12 * (
        1 + (out["pybullet_io_us"] + out["contact_kernel_us"]) / out["bare_step_us"]))
    assert out["env_step_ratio_floor"] < out["env_step_to_bare_step_ratio"]
    assert math.isclose(out["shared_world_to_bare_step_ratio"],
                        out["shared_world_step_us_per_rover"] / out["bare_step_us"])
    for name, total in (("single", "env_step_to_bare_step_ratio"),
                        ("vector_per_sub_env", "vector_env_step_to_bare_step_ratio")):
        parts = out["decomposition_in_bare_steps"][name]
        assert parts["step_simulation"] == 12 and parts["contact_kernel"] > 0
        assert math.isclose(sum(parts.values()), out[total])


def test_benchmark_pybullet_io_leaves_the_simulation_untouched():
    import math

    from rover_env.sim import RoverSim
    from rover_env.terrain import SlopeTerrain
    from rover_env.terramechanics import SOIL_PRESETS
    from train.benchmarks import env_step as benchmark

    sim = RoverSim(SlopeTerrain(math.radians(10.0)), SOIL_PRESETS["ishigami_lunar_simulant"])
    try:
        sim.reset()
        sim.set_commands(np.zeros(4), np.full(4, 1.25))
        sim.step(60)
        snapshot = sim.save_state()
        io = benchmark._pybullet_io(sim)
        trajectories = []
        for with_io in (False, True):
            sim.restore_state(snapshot)
            for _ in range(30):
                if with_io:
                    io()
                sim.step(1)
            trajectories.append(sim.pose().position_m)
        np.testing.assert_array_equal(*trajectories)
        sim.remove_state(snapshot)
    finally:
        sim.close()


def test_benchmark_shared_world_steps_each_rover_as_its_own_world_would():
    """The shared world of the benchmark holds copies of the rover in the simulation's state:
    one bare stepSimulation moves each copy as the rover alone in its world moves (they do not
    touch each other), offset along the contour."""
    import math

    import pybullet as p

    from rover_env.sim import RoverSim
    from rover_env.terrain import SlopeTerrain
    from rover_env.terramechanics import SOIL_PRESETS
    from train.benchmarks import env_step as benchmark

    sim = RoverSim(SlopeTerrain(math.radians(10.0)), SOIL_PRESETS["ishigami_lunar_simulant"])
    try:
        sim.reset()
        sim.set_commands(np.zeros(4), np.full(4, 1.25))
        sim.step(60)
        shared = benchmark._SharedWorld(sim, 3)
        try:
            for _ in range(10):
                p.stepSimulation(physicsClientId=sim.client_id)
                p.stepSimulation(physicsClientId=shared.client_id)
            alone = p.getBasePositionAndOrientation(sim.rover.body_id,
                                                    physicsClientId=sim.client_id)
            for i in range(3):
                body = p.getBodyUniqueId(i + 1, physicsClientId=shared.client_id)
                pos, orn = p.getBasePositionAndOrientation(body,
                                                           physicsClientId=shared.client_id)
                dx = benchmark.SHARED_WORLD_SPACING_M * (i - 1)
                np.testing.assert_allclose(pos, np.add(alone[0], (dx, 0.0, 0.0)), atol=1e-9)
                np.testing.assert_allclose(orn, alone[1], atol=1e-9)
            assert shared.median_step_us(5) > 0
        finally:
            shared.close()
    finally:
        sim.close()


def test_residual_saturation_counts_steps_at_the_bound():
    from train.studies import residual_saturation

    out = residual_saturation.saturation("shipped", "nominal", [0])
    assert out["steps"] > 50 and out["success"] == 1.0
    assert out["at_bound"].shape == (8,) and np.all((0 <= out["at_bound"]) & (out["at_bound"] <= 1))
    # a threshold just above 0 counts every step with a non-zero residual
    assert np.all(residual_saturation.saturation("shipped", "nominal", [0],
                                                 threshold=1e-12)["at_bound"] > 0.5)
    with pytest.raises(ValueError, match="policy='closed_loop' is not a residual policy"):
        residual_saturation.saturation("closed_loop", "nominal", [0])
