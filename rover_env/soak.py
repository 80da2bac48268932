"""Soak test of RoverSlopeTraverse-v1: many env steps over a randomized matrix of conditions and
action modes, counting everything that should never happen.

    python -m rover_env.soak --steps 1000000 --out results/soak.json   # make soak

The matrix, drawn from one ``numpy.random.Generator`` seeded by ``--seed`` (default 0), so a run
is reproducible step for step:

* a condition per env: a soil preset (all of ``SOIL_PRESETS``), a slope uniform in [0, 59] deg
  and ``randomize`` on or off (on: the env draws the slope from ``(slope, slope + 10)`` deg, at
  most 59, and the soil from its default ``soil_ranges`` at every reset);
* ``--episodes-per-env`` episodes in each env (default 4), each seeded from the generator and
  driven by one action mode, the modes taken in turn (:data:`ACTION_MODES`): random, full
  reverse, point turns, flip-flop steering, bang-bang, zero (the nominal 12 rpm), max forward.

The env is built with ``gymnasium.make`` (time limit and passive checker included). Counted:

* ``steps``: env steps taken (exactly ``--steps``);
* ``non_finite``: steps (and resets) whose observation, reward or a numeric ``info`` value is
  NaN or infinite;
* ``out_of_space``: observations outside ``observation_space``;
* ``exceptions``: anything raised by ``reset`` or ``step`` (the env is then closed and the soak
  moves on to the next condition), with samples of the first ones;
* ``end_reasons``: per action mode, how its episodes ended (``termination_reason``,
  ``"time_limit"`` for a truncation, ``"unfinished"`` for the episode the budget cut short);
* ``max_speed_m_s``: the fastest chassis speed seen (and where, ``max_speed_at``), a guard
  against the rover being thrown; sliding down a 59 deg slope reaches a few m/s.

**Skipped combinations.** Some soils cannot carry the rover: the env checks at construction that
the soil (and, when randomizing, the extremes of its ranges) carries the wheel load with a
sinkage below the wheel radius, and raises ``ValueError`` otherwise (snow_us sinks its wheels
whatever the slope). That is the env refusing an impossible task, which is what it should do, so
the soak records such a condition under ``skipped`` (with the message) and draws another; it is
not an exception. Any other error at construction is.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import traceback
import warnings
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from . import ENV_NAME as ENV_ID
from .cli import int_at_least
from .progress import add_progress_bar_flag, progress_bar, progress_enabled
from .terramechanics import SOIL_PRESETS  # importing the package registered the env

__all__ = ["ACTION_MODES", "MAX_SOAK_SLOPE_DEG", "run_soak", "main"]

#: Steepest slope of the matrix [deg] (the env accepts [0, 60)).
MAX_SOAK_SLOPE_DEG = 59.0
#: Width of the slope range drawn when randomizing [deg].
RANDOMIZED_SLOPE_SPAN_DEG = 10.0
#: Action modes, in the order the episodes take them.
ACTION_MODES: tuple[str, ...] = (
    "random", "full_reverse", "point_turn", "flip_flop_steering", "bang_bang", "zero",
    "max_forward",
)
_SAMPLES = 20  # exception / non-finite samples kept in the report


def _action(mode: str, rng: np.random.Generator, step: int, sign: float) -> np.ndarray:
    """One action (steering FL, FR, RL, RR; wheel speed FL, FR, RL, RR), normalized to [-1, 1].
    ``sign`` (+-1, drawn per episode) picks the direction of point turns and flip-flops."""
    if mode == "random":
        a = rng.uniform(-1.0, 1.0, 8)
    elif mode == "full_reverse":
        a = np.r_[np.zeros(4), -np.ones(4)]
    elif mode == "point_turn":
        # wheels steered to the limit towards a circle about the centre, sides driven apart
        a = np.r_[[-1.0, 1.0, 1.0, -1.0], sign * np.array([-1.0, 1.0, -1.0, 1.0])]
    elif mode == "flip_flop_steering":
        a = np.r_[np.full(4, sign if step % 2 == 0 else -sign), np.zeros(4)]
    elif mode == "bang_bang":
        a = rng.choice([-1.0, 1.0], 8)
    elif mode == "zero":
        a = np.zeros(8)
    elif mode == "max_forward":
        a = np.r_[np.zeros(4), np.ones(4)]
    else:
        raise ValueError(f"mode={mode!r} is invalid: must be one of {ACTION_MODES}")
    return a.astype(np.float32)


def _non_finite_info(info: dict[str, Any]) -> list[str]:
    """Keys of the numeric ``info`` values that are not finite."""
    bad = []
    for key, value in info.items():
        if isinstance(value, (bool, np.bool_)) or value is None:
            continue
        if isinstance(value, (int, float, np.number)) and not math.isfinite(float(value)):
            bad.append(key)
        elif isinstance(value, np.ndarray) and value.dtype.kind in "fc" and not np.all(
                np.isfinite(value)):
            bad.append(key)
    return bad


def _condition(rng: np.random.Generator, soils: Sequence[str]) -> dict[str, Any]:
    soil = soils[int(rng.integers(len(soils)))]
    slope = float(rng.uniform(0.0, MAX_SOAK_SLOPE_DEG))
    randomize = bool(rng.integers(2))
    kwargs: dict[str, Any] = {"soil": soil, "slope_deg": slope, "randomize": randomize}
    if randomize:
        kwargs["slope_deg_range"] = (slope, min(slope + RANDOMIZED_SLOPE_SPAN_DEG,
                                                MAX_SOAK_SLOPE_DEG))
    return kwargs


def run_soak(steps: int, seed: int = 0, *, episodes_per_env: int = 4,
             max_episode_steps: int | None = None, soils: Sequence[str] | None = None,
             modes: Sequence[str] = ACTION_MODES, progress=None,
             progress_bar=None) -> dict[str, Any]:
    """Run the soak for ``steps`` env steps and return the report (see the module docstring).

    ``max_episode_steps`` overrides the registered time limit (600 steps); ``soils`` defaults to
    every preset; ``progress``, if given, is called as ``progress(report_so_far)`` about every
    30 s of wall time; ``progress_bar`` (a tqdm bar, or anything with ``update(n)`` and
    ``n``), if given, is moved to the steps done after every episode.
    """
    if steps < 1 or episodes_per_env < 1:
        raise ValueError(f"steps={steps!r}, episodes_per_env={episodes_per_env!r}: must be >= 1")
    soils = tuple(sorted(SOIL_PRESETS) if soils is None else soils)
    modes = tuple(modes)
    for mode in modes:
        _action(mode, np.random.default_rng(0), 0, 1.0)  # validates the name
    rng = np.random.default_rng(seed)
    make_kwargs = {} if max_episode_steps is None else {"max_episode_steps": max_episode_steps}
    report: dict[str, Any] = {
        "env_id": ENV_ID, "seed": seed, "requested_steps": steps,
        "episodes_per_env": episodes_per_env, "max_episode_steps": max_episode_steps,
        "steps": 0, "episodes": 0, "envs": 0, "non_finite": 0, "out_of_space": 0,
        "exceptions": 0, "max_speed_m_s": 0.0, "max_speed_at": None,
    }
    end_reasons: dict[str, Counter] = {m: Counter() for m in modes}
    steps_by_mode: Counter = Counter()
    steps_by_soil: Counter = Counter()
    steps_by_randomize: Counter = Counter()
    steps_by_slope_band: Counter = Counter()
    skipped: dict[str, dict[str, Any]] = {}
    exception_samples: list[dict[str, Any]] = []
    non_finite_samples: list[dict[str, Any]] = []
    mode_index = int(rng.integers(len(modes)))
    start = last_progress = time.perf_counter()

    def snapshot() -> dict[str, Any]:
        wall = time.perf_counter() - start
        return {
            **report, "wall_time_s": round(wall, 1),
            "steps_per_s": round(report["steps"] / wall, 1) if wall > 0 else None,
            "end_reasons": {m: dict(sorted(c.items())) for m, c in end_reasons.items()},
            "steps_by_mode": dict(steps_by_mode),
            "steps_by_soil": dict(sorted(steps_by_soil.items())),
            "steps_by_randomize": {str(k): v for k, v in sorted(steps_by_randomize.items())},
            "steps_by_slope_band_deg": {f"{10 * k}-{10 * k + 10}": v
                                        for k, v in sorted(steps_by_slope_band.items())},
            "skipped_combinations": sum(s["count"] for s in skipped.values()),
            "skipped": skipped,
            "exception_samples": exception_samples,
            "non_finite_samples": non_finite_samples,
        }

    def record_exception(where: str, condition: dict[str, Any], mode: str | None) -> None:
        report["exceptions"] += 1
        if len(exception_samples) < _SAMPLES:
            exception_samples.append({
                "where": where, "condition": condition, "mode": mode, "step": report["steps"],
                "error": "".join(traceback.format_exception_only(*sys.exc_info()[:2])).strip(),
            })

    def record_non_finite(where: str, keys: list[str], condition, mode) -> None:
        report["non_finite"] += 1
        if len(non_finite_samples) < _SAMPLES:
            non_finite_samples.append({"where": where, "keys": keys, "condition": condition,
                                       "mode": mode, "step": report["steps"]})

    def check(obs, reward, info, where, condition, mode, space) -> None:
        keys = _non_finite_info(info)
        if not np.all(np.isfinite(obs)):
            keys.append("observation")
        if reward is not None and not math.isfinite(float(reward)):
            keys.append("reward")
        if keys:
            record_non_finite(where, keys, condition, mode)
        if not space.contains(obs):
            report["out_of_space"] += 1
        speed = info.get("speed_m_s")
        if speed is not None and math.isfinite(speed) and speed > report["max_speed_m_s"]:
            report["max_speed_m_s"] = float(speed)
            report["max_speed_at"] = {"condition": condition, "mode": mode,
                                      "slope_deg": info.get("slope_deg")}

    while report["steps"] < steps:
        condition = _condition(rng, soils)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the passive checker's space warnings
                env = gym.make(ENV_ID, **condition, **make_kwargs)
        except ValueError as e:  # the env refuses the condition: skipped, not an exception
            key = f"{condition['soil']}|randomize={condition['randomize']}"
            entry = skipped.setdefault(key, {"count": 0, "error": str(e)[:300]})
            entry["count"] += 1
            if sum(s["count"] for s in skipped.values()) > 1000 + 10 * report["envs"]:
                raise RuntimeError(f"the soak skipped every condition: {skipped}") from None
            continue
        except Exception:
            record_exception("make", condition, None)
            continue
        report["envs"] += 1
        space = env.observation_space
        try:
            for _ in range(episodes_per_env):
                if report["steps"] >= steps:
                    break
                mode = modes[mode_index % len(modes)]
                mode_index += 1
                sign = float(rng.choice([-1.0, 1.0]))
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        obs, info = env.reset(seed=int(rng.integers(2**31 - 1)))
                except Exception:
                    record_exception("reset", condition, mode)
                    break
                check(obs, None, info, "reset", condition, mode, space)
                report["episodes"] += 1
                slope_band = min(int(info.get("slope_deg", condition["slope_deg"]) // 10), 5)
                reason, k, failed = "unfinished", 0, False
                while report["steps"] < steps:
                    action = _action(mode, rng, k, sign)
                    try:
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore")
                            obs, reward, terminated, truncated, info = env.step(action)
                    except Exception:
                        record_exception("step", condition, mode)
                        reason, failed = "exception", True
                        break
                    k += 1
                    report["steps"] += 1
                    steps_by_mode[mode] += 1
                    steps_by_soil[condition["soil"]] += 1
                    steps_by_randomize[condition["randomize"]] += 1
                    steps_by_slope_band[slope_band] += 1
                    check(obs, reward, info, "step", condition, mode, space)
                    if terminated:
                        reason = str(info.get("termination_reason"))
                        break
                    if truncated:
                        reason = "time_limit"
                        break
                end_reasons[mode][reason] += 1
                if progress_bar is not None:
                    progress_bar.update(report["steps"] - progress_bar.n)
                if failed:
                    break
                if progress is not None and time.perf_counter() - last_progress > 30.0:
                    last_progress = time.perf_counter()
                    progress(snapshot())
        finally:
            try:
                env.close()
            except Exception:
                record_exception("close", condition, None)
    return snapshot()


def _write(path: Path, report: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    os.replace(tmp, path)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rover_env.soak", description=__doc__.split(
        "\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int_at_least(1), required=True, help="env steps")
    parser.add_argument("--out", type=Path, required=True, help="JSON report")
    parser.add_argument("--seed", type=int, default=0, help="seed of the matrix (default 0)")
    parser.add_argument("--episodes-per-env", type=int_at_least(1), default=4)
    parser.add_argument("--max-episode-steps", type=int_at_least(1), default=None,
                        help="time limit in steps (default: the registered 600)")
    add_progress_bar_flag(parser)
    args = parser.parse_args(argv)

    def progress(report: dict[str, Any]) -> None:
        _write(args.out, {**report, "partial": True})
        print(f"soak: {report['steps']}/{args.steps} steps, {report['wall_time_s']:.0f} s, "
              f"non_finite {report['non_finite']}, exceptions {report['exceptions']}, "
              f"out_of_space {report['out_of_space']}", file=sys.stderr, flush=True)

    bar = progress_bar(total=args.steps, desc="soak", unit="step",
                       enabled=progress_enabled(args.progress_bar))
    try:
        report = run_soak(args.steps, args.seed, episodes_per_env=args.episodes_per_env,
                          max_episode_steps=args.max_episode_steps, progress=progress,
                          progress_bar=bar)
    finally:
        bar.close()
    _write(args.out, report)
    print(f"soak: {report['steps']} steps, {report['episodes']} episodes in {report['envs']} envs, "
          f"{report['wall_time_s']:.0f} s: non_finite {report['non_finite']}, exceptions "
          f"{report['exceptions']}, out_of_space {report['out_of_space']}, skipped "
          f"{report['skipped_combinations']}, max speed {report['max_speed_m_s']:.2f} m/s "
          f"-> {args.out}")
    return 0 if report["non_finite"] == report["exceptions"] == report["out_of_space"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
