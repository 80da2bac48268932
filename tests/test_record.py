"""train.record: a few frames of the chase camera to .mp4 and .gif, a still to .png, read back;
bad arguments;
Gymnasium's RecordVideo wrapper on the env (needs moviepy, skipped without it)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import rover_env  # noqa: F401
from rover_env.envs.slope_traverse import TERMINATION_REASONS
from train import record

iio = pytest.importorskip("imageio.v3")
pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_record_writes_one_frame_per_step(tmp_path, suffix):
    out = tmp_path / f"clip{suffix}"
    result = record.record_episode("closed_loop", out, "nominal", seed=1, max_steps=4, width=64,
                                   height=48, speed=2.0)
    assert result["frames"] == 5 and result["steps"] == 4 and result["fps"] == 20.0
    frames = iio.imread(out, index=None)
    assert frames.shape == (5, 48, 64, 3) and frames.dtype == np.uint8
    assert frames.std() > 10  # a picture, not a blank
    if suffix == ".gif":
        assert iio.immeta(out)["duration"] == 50  # ms at 2 x the 10 fps real time


def test_record_cli_to_the_episode_end(tmp_path, capsys):
    out = tmp_path / "fixed.gif"
    # paper case A drives straight along the contour: it drifts downhill and misses the goal
    assert record.main(["--policy", "paper_A_max", "--seed", "0", "--out", str(out),
                        "--width", "32", "--height", "24", "--speed", "8"]) == 0
    line = capsys.readouterr().out
    assert "paper_A_max on nominal (seed 0)" in line and "80 fps" in line
    steps = int(line.split(": ")[2].split(" steps, ")[0])
    reason = line.split(" steps, ")[1].split(";")[0]
    assert reason in TERMINATION_REASONS and reason != "goal_reached"
    assert iio.imread(out, index=None).shape == (steps + 1, 24, 32, 3)


def test_record_a_still_of_the_last_frame_on_an_extra_condition(tmp_path, capsys):
    """.png keeps the frame after the last step; the by-name conditions are accepted too."""
    out = tmp_path / "frame.png"
    assert record.main(["--policy", "closed_loop", "--condition", "held-out-deformable",
                        "--max-steps", "3", "--out", str(out), "--width", "64",
                        "--height", "48"]) == 0
    assert "held-out-deformable (seed 0): 3 steps, unfinished; the frame after step 3" in (
        capsys.readouterr().out)
    frame = iio.imread(out)
    env = gym.make("rover_env:RoverSlopeTraverse-v1", condition="held-out-deformable",
                   render_mode="rgb_array", render_width=64, render_height=48)
    from agents.registry import make_agent

    agent = make_agent("closed_loop", env)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        obs, *_ = env.step(agent.predict(obs, deterministic=True)[0])
    np.testing.assert_array_equal(frame, env.render())
    env.close()


def test_record_a_traverse_every_few_steps(tmp_path, capsys):
    """--env takes the traverse (its condition by default traverse-hard); --frame-every K keeps
    the reset's frame, one every K steps and the last, and divides the frame rate."""
    out = tmp_path / "traverse.gif"
    assert record.main(["--env", "rover_env:RoverTraverse-v1", "--policy", "path_planner",
                        "--seed", "3", "--max-steps", "10", "--frame-every", "4",
                        "--speed", "8", "--out", str(out), "--width", "64",
                        "--height", "48"]) == 0
    line = capsys.readouterr().out
    assert "path_planner on traverse-hard (seed 3): 10 steps" in line and "20 fps" in line
    assert iio.imread(out, index=None).shape == (4, 48, 64, 3)  # reset, 4, 8, 10


@pytest.mark.parametrize("argv", [
    ["--policy", "closed_loop", "--out", "x.avi"],
    ["--policy", "closed_loop", "--out", "x.mp4", "--condition", "mars"],
    ["--policy", "no_such_policy", "--out", "x.mp4", "--max-steps", "1"],
    ["--policy", "closed_loop", "--out", "x.mp4", "--speed", "0"],
    ["--policy", "closed_loop", "--out", "x.mp4", "--max-steps", "0"],
    ["--policy", "closed_loop", "--out", "x.mp4", "--frame-every", "0"],
    ["--policy", "closed_loop", "--out", "x.mp4", "--condition", "traverse-hard"],
    ["--env", "rover_env:RoverTraverse-v1", "--policy", "closed_loop", "--out", "x.mp4",
     "--condition", "nominal"],
])
def test_record_cli_rejects_bad_arguments(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        record.main(argv)
    assert exit_info.value.code == 2
    assert "error: " in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # nothing written


def test_gymnasium_record_video_wrapper(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gym.make("rover_env:RoverSlopeTraverse-v1", render_mode="rgb_array", render_width=64,
                   render_height=48)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda episode: True,
                      name_prefix="rover", disable_logger=True)
    try:
        env.reset(seed=0)
        for _ in range(5):
            env.step(np.zeros(8, dtype=np.float32))
    finally:
        env.close()
    (video,) = (tmp_path / "videos").glob("rover-episode-0.mp4")
    assert iio.imread(video, index=None).shape[1:] == (48, 64, 3)
