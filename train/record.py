"""Record one episode of a policy as a video, through the env's ``rgb_array`` chase camera.

    python -m train.record --policy shipped --condition nominal --seed 0 --out shipped.mp4
    python -m train.record --policy best_fixed_12rpm --seed 0 --out fixed.gif --speed 4
    python -m train.record --policy shipped --seed 0 --max-steps 60 --out frame.png  # one frame
    python -m train.record --env rover_env:RoverTraverse-v1 --policy path_planner \
        --condition traverse-hard --seed 3 --out traverse.gif --speed 6

``--policy`` takes what :mod:`train.evaluate` takes (a baseline name, ``shipped`` or a model
``.zip``), ``--env`` the task (the slope task, or the traverse with its ``traverse-*``
conditions), ``--condition`` one of its conditions (the seed picks the entry of a condition
that has several, as in the evaluation, and seeds the episode). ``.mp4`` is written with
imageio's ffmpeg plugin (H.264, the binary shipped by imageio-ffmpeg), ``.gif`` with Pillow. One
frame is taken at the reset and one per control step (``--frame-every K``: one every K steps,
and the last); played at ``--speed`` x real time (the env's ``render_fps`` is 1 / control
period, 10 fps by default; ``K`` divides the frame rate). ``.png`` keeps the last frame
only (the episode's end, or the step ``--max-steps`` stops at).

Needs the ``video`` extra (``pip install "rover_env[video]"``, or ``-e ".[video]"`` in a
checkout; it is in ``dev`` too): without it the command stops with one line saying so.
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rover_env import ENV_ID, TRAVERSE_ENV_ID
from rover_env.cli import command_prog, int_at_least, positive_float

__all__ = ["record_episode", "main", "VIDEO_SUFFIXES"]

VIDEO_SUFFIXES = (".mp4", ".gif", ".png")
#: The modules a video needs, by suffix (.gif, .png: Pillow, a matplotlib dependency).
_VIDEO_MODULES = {".mp4": ("imageio", "imageio_ffmpeg"), ".gif": ("imageio", "PIL"),
                  ".png": ("imageio", "PIL")}
VIDEO_EXTRA_HINT = "pip install 'rover_env[video]'"


def check_video_support(out: Path) -> None:
    """ImportError naming the video extra unless the packages writing ``out`` are installed."""
    missing = []
    for module in _VIDEO_MODULES[out.suffix]:
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append(module)
    if missing:
        raise ImportError(f"writing {out.suffix} needs {', '.join(missing)}, which is not "
                          f"installed: install the video extra ({VIDEO_EXTRA_HINT})")


class _Writer:
    """Frames appended one at a time: streamed to ffmpeg for .mp4, gathered for .gif, the last
    one kept for .png."""

    def __init__(self, out: Path, fps: float) -> None:
        import imageio.v2 as iio2

        self.out, self.fps, self.frames = out, fps, []
        self.count = 0
        self._mp4 = None
        if out.suffix == ".mp4":
            # even sizes for yuv420p; imageio pads other sizes up with a warning
            self._mp4 = iio2.get_writer(str(out), format="FFMPEG", mode="I", fps=fps,
                                        codec="libx264", macro_block_size=2,
                                        ffmpeg_log_level="error")

    def append(self, frame: np.ndarray) -> None:
        self.count += 1
        if self._mp4 is not None:
            self._mp4.append_data(frame)
        elif self.out.suffix == ".png":
            self.frames = [frame]
        else:
            self.frames.append(frame)

    def close(self) -> None:
        if self._mp4 is not None:
            self._mp4.close()
            return
        import imageio.v3 as iio3

        if self.out.suffix == ".png":
            iio3.imwrite(self.out, self.frames[-1], plugin="pillow")
            return
        # Pillow's GIF frame duration is in milliseconds (multiples of 10 in most viewers)
        iio3.imwrite(self.out, np.stack(self.frames), plugin="pillow",
                     duration=max(10, round(1000.0 / self.fps / 10) * 10), loop=0)


def record_episode(policy: str, out: str | Path, condition: str = "nominal", seed: int = 0, *,
                   speed: float = 1.0, max_steps: int | None = None, width: int = 320,
                   height: int = 240, env_id: str = ENV_ID,
                   frame_every: int = 1) -> dict[str, Any]:
    """Drive one deterministic episode of ``policy`` on ``condition`` and write it to ``out``
    (.mp4, .gif, or .png for the last frame): a frame at the reset, then one every
    ``frame_every`` control steps and the last one. Returns frames, fps, steps, the end reason
    and the output path."""
    import gymnasium as gym

    import rover_env  # noqa: F401  (registers the env)
    from agents.registry import make_agent
    from rover_env.conditions import get_condition

    out = Path(out)
    if out.suffix not in VIDEO_SUFFIXES:
        raise ValueError(f"out={str(out)!r} is invalid: must end in one of {VIDEO_SUFFIXES}")
    get_condition(condition)  # ValueError naming the conditions
    check_video_support(out)
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed={speed!r} is invalid: must be finite and > 0")
    if isinstance(frame_every, bool) or not isinstance(frame_every, int) or frame_every < 1:
        raise ValueError(f"frame_every={frame_every!r} is invalid: must be an int >= 1")
    env = gym.make(env_id, condition=condition, render_mode="rgb_array", render_width=width,
                   render_height=height)
    try:
        agent = make_agent(policy, env)
        fps = env.metadata["render_fps"] * speed / frame_every
        out.parent.mkdir(parents=True, exist_ok=True)
        writer = _Writer(out, fps)
        try:
            obs, info = env.reset(seed=seed)
            writer.append(env.render())
            episode_start = np.array([True])
            steps, reason = 0, "unfinished"
            while max_steps is None or steps < max_steps:
                action, _ = agent.predict(obs, state=None, episode_start=episode_start,
                                          deterministic=True)
                episode_start = np.array([False])
                obs, _, terminated, truncated, info = env.step(action)
                steps += 1
                ended = terminated or truncated
                if ended or steps % frame_every == 0 or steps == max_steps:
                    writer.append(env.render())
                if ended:
                    reason = info["termination_reason"] or "time_limit"
                    break
        finally:
            writer.close()
    finally:
        env.close()
    return {"out": str(out), "frames": writer.count, "fps": fps, "steps": steps,
            "end_reason": reason, "policy": policy, "condition": condition, "seed": seed,
            "env": env_id}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=command_prog("train.record"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", required=True,
                        help="baseline name, 'shipped' or a model .zip (as train.evaluate)")
    parser.add_argument("--env", choices=(ENV_ID, TRAVERSE_ENV_ID), default=ENV_ID,
                        help=f"the task (default {ENV_ID})")
    parser.add_argument("--condition", default=None,
                        help="a condition of rover_env.conditions for the task, as "
                             "train.evaluate's (default nominal; traverse-hard on the traverse)")
    parser.add_argument("--seed", type=int_at_least(0), default=0)
    parser.add_argument("--out", type=Path, required=True,
                        help="output .mp4 or .gif, or .png for the last frame")
    parser.add_argument("--speed", type=positive_float, default=1.0,
                        help="playback speed-up over real time (default 1)")
    parser.add_argument("--max-steps", type=int_at_least(1), default=None,
                        help="stop after this many control steps (default: the episode's end)")
    parser.add_argument("--frame-every", type=int_at_least(1), default=1, metavar="K",
                        help="a frame every K control steps (default 1; a GIF at --speed 8 "
                             "plays smoothly at K = 4, 20 fps)")
    parser.add_argument("--width", type=int_at_least(16), default=320)
    parser.add_argument("--height", type=int_at_least(16), default=240)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.out.suffix not in VIDEO_SUFFIXES:
        parser.error(f"argument --out: must end in one of {VIDEO_SUFFIXES}, got {str(args.out)!r}")
    from rover_env.conditions import CONDITION_NAMES, EXTRA_CONDITIONS, TRAVERSE_CONDITIONS

    names = ([*TRAVERSE_CONDITIONS] if args.env == TRAVERSE_ENV_ID
             else [*CONDITION_NAMES, *EXTRA_CONDITIONS])
    if args.condition is None:
        args.condition = "traverse-hard" if args.env == TRAVERSE_ENV_ID else "nominal"
    if args.condition not in names:
        parser.error(f"argument --condition: must be one of {names} for {args.env}, got "
                     f"{args.condition!r}")
    try:
        check_video_support(args.out)
    except ImportError as e:
        raise SystemExit(f"{parser.prog}: {e}") from None
    try:
        result = record_episode(args.policy, args.out, args.condition, args.seed,
                                speed=args.speed, max_steps=args.max_steps, width=args.width,
                                height=args.height, env_id=args.env,
                                frame_every=args.frame_every)
    except ValueError as e:  # e.g. an unknown policy name
        parser.error(str(e))
    written = (f"the frame after step {result['steps']}" if args.out.suffix == ".png" else
               f"{result['frames']} frames at {result['fps']:g} fps")
    print(f"record: {result['policy']} on {result['condition']} (seed {result['seed']}): "
          f"{result['steps']} steps, {result['end_reason']}; {written} -> {result['out']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
