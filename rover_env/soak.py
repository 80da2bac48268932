"""Soak test of RoverSlopeTraverse-v1 (or RoverTraverse-v1): many env steps over a randomized
matrix of conditions and action modes, counting everything that should never happen.

    python -m rover_env.soak --steps 1000000 --out results/soak.json   # make soak
    python -m rover_env.soak --num-envs 16 --steps 1000000 --out results/soak_vector.json
    python -m rover_env.soak --env rover_env:RoverTraverse-v1 --steps 500000 --out results/soak_traverse.json

The matrix, drawn from one ``numpy.random.Generator`` seeded by ``--seed`` (default 0), so a run
is reproducible step for step:

* a condition per env: a soil preset (all of ``SOIL_PRESETS``), a slope uniform in [0, 59] deg
  and ``randomize`` on or off (on: the env draws the slope from ``(slope, slope + 10)`` deg, at
  most 59, and the soil from its default ``soil_ranges`` at every reset), and a contact model
  (each of ``CONTACT_MODELS``);
* ``--episodes-per-env`` episodes in each env (default 4), each seeded from the generator and
  driven by one action mode, the modes taken in turn (:data:`ACTION_MODES`): random, full
  reverse, point turns, flip-flop steering, bang-bang, zero (the nominal 12 rpm), max forward.

**The traverse** (``--env rover_env:RoverTraverse-v1``, single env): a condition per env is one
of ``TRAVERSE_CONDITIONS`` (its generated height map, and soil map for ``traverse-drifts``),
drawn per reset on a slope range ``(lo, lo + 10)`` deg with ``lo`` uniform in
[0, :data:`MAX_TRAVERSE_SOAK_SLOPE_DEG`], a soil preset (on the conditions without a soil
map; ``soil_map`` counts the others) and a contact model; the action modes as above.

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

**The vector env** (``--num-envs N``, N >= 2; N = 1, the default, is the single-env soak above).
The same matrix drives :class:`rover_env.vector.RoverSlopeTraverseVectorEnv`, built with
``gym.make_vec(..., num_envs=N, vectorization_mode="vector_entry_point")`` and one condition
per sub-env (``env_kwargs_per_env``; a condition the env refuses is skipped and redrawn, as
above). It is reset with one seed per sub-env drawn from the generator and then stepped with
same-step autoreset: each sub-env's episode has its own action mode (taken in turn, as above)
and direction, its actions are stacked into the (N, 8) batch, and an autoreset sub-env starts
its next episode with the next mode. Once every sub-env has ended an episode and
``--episodes-per-env`` x N episodes have ended, the vector env is closed and rebuilt on N new
conditions (so that long episodes on gentle slopes end too, while the sub-envs on steep slopes,
whose episodes end within seconds, go through many). Differences in the report:

* ``steps`` counts sub-env steps (N per vector step; the budget is rounded up to a multiple of
  N), ``vector_steps`` the vector steps, ``envs`` the vector envs built, ``sub_envs`` their
  sub-envs; ``autoresets`` counts the sub-envs reset in the step their episode ended;
* every sub-env's observation is checked in the single observation space, and so is the final
  observation (``info["final_obs"]``) of each autoreset sub-env, with its ``final_info`` and
  reward as the ended episode's last step (the new episode's first observation and info are
  checked as a reset); ``unfinished`` episodes are those cut short by the budget or the rebuild;
* ``memory``: the process's resident set size (``/proc/self/statm``, else the peak from
  ``resource.getrusage``) after the first reset (``rss_start_mb``), after every
  ``--memory-block`` autoresets (default 1000; ``samples``: ``[autoresets, rss_mb]``) and at the
  end, before the last vector env is closed (``rss_end_mb``; ``rss_after_close_mb`` after);
  ``rss_growth_mb`` = end - start, ``rss_growth_after_first_block_mb`` = end - the first
  block's sample (past one-off warm-up allocations; None before a block).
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
from . import TRAVERSE_ENV_ID
from .cli import command_prog, int_at_least
from .conditions import TRAVERSE_CONDITIONS
from .config import EnvConfig
from .progress import add_progress_bar_flag, progress_bar, progress_enabled
from .rovers import DEFAULT_ROVER, ROVERS, RoverSpec
from .terramechanics import CONTACT_MODELS, SOIL_PRESETS  # importing the package registered the env
from .vector import unbatch_info

__all__ = ["ACTION_MODES", "MAX_SOAK_SLOPE_DEG", "MEMORY_BLOCK_AUTORESETS", "main", "rss_mb",
           "run_soak", "run_vector_soak"]

#: Steepest slope of the matrix [deg] (the env accepts [0, 60)).
MAX_SOAK_SLOPE_DEG = 59.0
#: Steepest lower end of a traverse's slope range [deg] (its maps add craters and dunes on top).
MAX_TRAVERSE_SOAK_SLOPE_DEG = 20.0
#: Width of the slope range drawn when randomizing [deg].
RANDOMIZED_SLOPE_SPAN_DEG = 10.0
#: Action modes, in the order the episodes take them.
ACTION_MODES: tuple[str, ...] = (
    "random", "full_reverse", "point_turn", "flip_flop_steering", "bang_bang", "zero",
    "max_forward",
)
_SAMPLES = 20  # exception / non-finite samples kept in the report
#: Autoresets between two memory samples of the vector soak (``--memory-block``).
MEMORY_BLOCK_AUTORESETS = 1000


def _action(mode: str, rng: np.random.Generator, step: int, sign: float,
            rover: RoverSpec = DEFAULT_ROVER) -> np.ndarray:
    """One action of ``rover`` (its steering actions, then its wheel speeds, in spec order),
    normalized to [-1, 1]. ``sign`` (+-1, drawn per episode) picks the direction of point turns
    and flip-flops."""
    n_steer, n_wheel = rover.n_steered, rover.n_wheels
    if mode == "random":
        a = rng.uniform(-1.0, 1.0, n_steer + n_wheel)
    elif mode == "full_reverse":
        a = np.r_[np.zeros(n_steer), -np.ones(n_wheel)]
    elif mode == "point_turn":
        # steering wheels to the limit towards a circle about the centre (front-left and
        # rear-right clockwise), the left side driven against the right
        side = np.array([1.0 if w.centre_in_base_m[1] > 0.0 else -1.0 for w in rover.wheels])
        axle = np.array(rover.steer_axle_signs, dtype=float)
        a = np.r_[-axle * side[list(rover.steered_wheels)], -sign * side]
    elif mode == "flip_flop_steering":
        a = np.r_[np.full(n_steer, sign if step % 2 == 0 else -sign), np.zeros(n_wheel)]
    elif mode == "bang_bang":
        a = rng.choice([-1.0, 1.0], n_steer + n_wheel)
    elif mode == "zero":
        a = np.zeros(n_steer + n_wheel)
    elif mode == "max_forward":
        a = np.r_[np.zeros(n_steer), np.ones(n_wheel)]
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


def _condition(rng: np.random.Generator, soils: Sequence[str],
               rover: str | None = None) -> dict[str, Any]:
    soil = soils[int(rng.integers(len(soils)))]
    slope = float(rng.uniform(0.0, MAX_SOAK_SLOPE_DEG))
    randomize = bool(rng.integers(2))
    kwargs: dict[str, Any] = {"soil": soil, "slope_deg": slope, "randomize": randomize}
    if randomize:
        kwargs["slope_deg_range"] = (slope, min(slope + RANDOMIZED_SLOPE_SPAN_DEG,
                                                MAX_SOAK_SLOPE_DEG))
    return _with_model_and_rover(rng, kwargs, rover)


def _with_model_and_rover(rng: np.random.Generator, kwargs: dict[str, Any],
                          rover: str | None) -> dict[str, Any]:
    """``kwargs`` with a contact model drawn from ``rng`` and the ``rover`` (if any)."""
    models = sorted(CONTACT_MODELS)
    kwargs["contact_model"] = models[int(rng.integers(len(models)))]
    if rover is not None:
        kwargs["rover"] = rover
    return kwargs


def _traverse_condition(rng: np.random.Generator, soils: Sequence[str],
                        rover: str | None = None) -> dict[str, Any]:
    """A traverse condition of the matrix (module docstring)."""
    names = sorted(TRAVERSE_CONDITIONS)
    name = names[int(rng.integers(len(names)))]
    low = float(rng.uniform(0.0, MAX_TRAVERSE_SOAK_SLOPE_DEG))
    kwargs: dict[str, Any] = {"condition": name, "randomize": True,
                              "slope_deg_range": (low, low + RANDOMIZED_SLOPE_SPAN_DEG)}
    soil = soils[int(rng.integers(len(soils)))]
    has_soil_map = any("soil_map" in family for family in TRAVERSE_CONDITIONS[name].families)
    if not has_soil_map:
        kwargs["soil"] = soil
    return _with_model_and_rover(rng, kwargs, rover)


class _Tally:
    """What both soaks count: the report's counters, end reasons, steps by mode, soil,
    randomize and slope band, skipped conditions, and samples of exceptions and non-finite
    values (one implementation for the single env and the vector env)."""

    def __init__(self, report: dict[str, Any], modes: Sequence[str]) -> None:
        self.report = report
        self.end_reasons: dict[str, Counter] = {m: Counter() for m in modes}
        self.steps_by_mode: Counter = Counter()
        self.steps_by_soil: Counter = Counter()
        self.steps_by_contact_model: Counter = Counter()
        self.steps_by_condition: Counter = Counter()
        self.steps_by_randomize: Counter = Counter()
        self.steps_by_slope_band: Counter = Counter()
        self.skipped: dict[str, dict[str, Any]] = {}
        self.exception_samples: list[dict[str, Any]] = []
        self.non_finite_samples: list[dict[str, Any]] = []
        self.start = time.perf_counter()

    def count_step(self, mode: str, condition: dict[str, Any], slope_band: int) -> None:
        self.steps_by_mode[mode] += 1
        self.steps_by_soil[condition.get("soil", "soil_map")] += 1
        self.steps_by_contact_model[condition["contact_model"]] += 1
        if "condition" in condition:
            self.steps_by_condition[condition["condition"]] += 1
        self.steps_by_randomize[condition["randomize"]] += 1
        self.steps_by_slope_band[slope_band] += 1

    def record_exception(self, where: str, condition: Any, mode: str | None,
                         error: str | None = None) -> None:
        """An exception (``error``: its text; default the one being handled)."""
        self.report["exceptions"] += 1
        if len(self.exception_samples) < _SAMPLES:
            if error is None:
                error = "".join(traceback.format_exception_only(*sys.exc_info()[:2])).strip()
            self.exception_samples.append({"where": where, "condition": condition, "mode": mode,
                                           "step": self.report["steps"], "error": error})

    def check(self, obs, reward, info, where, condition, mode, space) -> None:
        """Count non-finite values and observations outside ``space``; track the top speed."""
        report = self.report
        keys = _non_finite_info(info)
        if not np.all(np.isfinite(obs)):
            keys.append("observation")
        if reward is not None and not math.isfinite(float(reward)):
            keys.append("reward")
        if keys:
            report["non_finite"] += 1
            if len(self.non_finite_samples) < _SAMPLES:
                self.non_finite_samples.append({"where": where, "keys": keys,
                                                "condition": condition, "mode": mode,
                                                "step": report["steps"]})
        if not space.contains(obs):
            report["out_of_space"] += 1
        speed = info.get("speed_m_s")
        if speed is not None and math.isfinite(speed) and speed > report["max_speed_m_s"]:
            report["max_speed_m_s"] = float(speed)
            slope = info.get("slope_deg")
            report["max_speed_at"] = {"condition": condition, "mode": mode,
                                      "slope_deg": None if slope is None else float(slope)}

    def skip(self, condition: dict[str, Any], error: Exception, built: int) -> None:
        """A condition the env refuses (not an exception); RuntimeError when nearly every
        condition is refused (``built``: envs built so far)."""
        key = f"{condition.get('soil', 'soil_map')}|randomize={condition['randomize']}"
        entry = self.skipped.setdefault(key, {"count": 0, "error": str(error)[:300]})
        entry["count"] += 1
        if sum(s["count"] for s in self.skipped.values()) > 1000 + 10 * built:
            raise RuntimeError(f"the soak skipped every condition: {self.skipped}") from None

    def snapshot(self, **extra: Any) -> dict[str, Any]:
        """The report so far (``extra`` entries appended)."""
        report = self.report
        wall = time.perf_counter() - self.start
        return {
            **report, "wall_time_s": round(wall, 1),
            "steps_per_s": round(report["steps"] / wall, 1) if wall > 0 else None,
            "end_reasons": {m: dict(sorted(c.items())) for m, c in self.end_reasons.items()},
            "steps_by_mode": dict(self.steps_by_mode),
            "steps_by_soil": dict(sorted(self.steps_by_soil.items())),
            "steps_by_contact_model": dict(sorted(self.steps_by_contact_model.items())),
            "steps_by_condition": dict(sorted(self.steps_by_condition.items())),
            "steps_by_randomize": {str(k): v
                                   for k, v in sorted(self.steps_by_randomize.items())},
            "steps_by_slope_band_deg": {f"{10 * k}-{10 * k + 10}": v
                                        for k, v in sorted(self.steps_by_slope_band.items())},
            "skipped_combinations": sum(s["count"] for s in self.skipped.values()),
            "skipped": self.skipped,
            "exception_samples": self.exception_samples,
            "non_finite_samples": self.non_finite_samples,
            **extra,
        }


def _setup(seed: int, soils: Sequence[str] | None, modes: Sequence[str],
           max_episode_steps: int | None):
    """(soils, modes, rng, gym.make kwargs) of a soak; ValueError on an unknown mode."""
    modes = tuple(modes)
    for mode in modes:
        _action(mode, np.random.default_rng(0), 0, 1.0)  # validates the name
    make_kwargs = {} if max_episode_steps is None else {"max_episode_steps": max_episode_steps}
    return (tuple(sorted(SOIL_PRESETS) if soils is None else soils), modes,
            np.random.default_rng(seed), make_kwargs)


def run_soak(steps: int, seed: int = 0, *, episodes_per_env: int = 4,
             max_episode_steps: int | None = None, soils: Sequence[str] | None = None,
             modes: Sequence[str] = ACTION_MODES, progress=None,
             progress_bar=None, num_envs: int = 1,
             memory_block: int = MEMORY_BLOCK_AUTORESETS,
             rover: str | None = None, env_id: str = ENV_ID) -> dict[str, Any]:
    """Run the soak for ``steps`` env steps and return the report (see the module docstring).

    ``max_episode_steps`` overrides the registered time limit (600 steps, the traverse 1500); ``soils`` defaults to
    every preset; ``progress``, if given, is called as ``progress(report_so_far)`` about every
    30 s of wall time; ``progress_bar`` (a tqdm bar, or anything with ``update(n)`` and
    ``n``), if given, is moved to the steps done after every episode. ``num_envs`` >= 2 runs
    :func:`run_vector_soak` (``memory_block`` is its argument); 1 is the single env.
    ``rover``: every env with this rover (a name of ``ROVERS``; None: the env's default, and no
    ``rover`` keyword in the conditions). ``env_id``: the slope task (default) or
    ``TRAVERSE_ENV_ID`` (single env only: the vector soak's matrix is the slope task's).
    """
    if env_id not in (ENV_ID, TRAVERSE_ENV_ID):
        raise ValueError(f"env_id={env_id!r} is invalid: must be {ENV_ID!r} or "
                         f"{TRAVERSE_ENV_ID!r}")
    if env_id == TRAVERSE_ENV_ID and num_envs != 1:
        raise ValueError(f"num_envs={num_envs!r} is invalid for {TRAVERSE_ENV_ID!r}: its soak "
                         "runs the single env (the vector soak's matrix is the slope task's)")
    if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
        raise ValueError(f"num_envs={num_envs!r} is invalid: must be an integer >= 1")
    if num_envs > 1:
        return run_vector_soak(steps, seed, num_envs=num_envs, episodes_per_env=episodes_per_env,
                               max_episode_steps=max_episode_steps, soils=soils, modes=modes,
                               progress=progress, progress_bar=progress_bar,
                               memory_block=memory_block, rover=rover)
    if steps < 1 or episodes_per_env < 1:
        raise ValueError(f"steps={steps!r}, episodes_per_env={episodes_per_env!r}: must be >= 1")
    soils, modes, rng, make_kwargs = _setup(seed, soils, modes, max_episode_steps)
    spec = DEFAULT_ROVER if rover is None else ROVERS[rover]
    report: dict[str, Any] = {
        "env_id": env_id, "num_envs": 1, "seed": seed, "rover": spec.name,
        "requested_steps": steps,
        "episodes_per_env": episodes_per_env, "max_episode_steps": max_episode_steps,
        "steps": 0, "episodes": 0, "envs": 0, "non_finite": 0, "out_of_space": 0,
        "exceptions": 0, "max_speed_m_s": 0.0, "max_speed_at": None,
    }
    tally = _Tally(report, modes)
    mode_index = int(rng.integers(len(modes)))
    last_progress = tally.start

    draw_condition = _traverse_condition if env_id == TRAVERSE_ENV_ID else _condition
    while report["steps"] < steps:
        condition = draw_condition(rng, soils, rover)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the passive checker's space warnings
                env = gym.make(env_id, **condition, **make_kwargs)
        except ValueError as e:  # the env refuses the condition: skipped, not an exception
            tally.skip(condition, e, report["envs"])
            continue
        except Exception:
            tally.record_exception("make", condition, None)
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
                    tally.record_exception("reset", condition, mode)
                    break
                tally.check(obs, None, info, "reset", condition, mode, space)
                report["episodes"] += 1
                slope_band = min(int(info.get("slope_deg", condition.get("slope_deg", 0.0))
                                     // 10), 5)
                reason, k, failed = "unfinished", 0, False
                while report["steps"] < steps:
                    action = _action(mode, rng, k, sign, spec)
                    try:
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore")
                            obs, reward, terminated, truncated, info = env.step(action)
                    except Exception:
                        tally.record_exception("step", condition, mode)
                        reason, failed = "exception", True
                        break
                    k += 1
                    report["steps"] += 1
                    tally.count_step(mode, condition, slope_band)
                    tally.check(obs, reward, info, "step", condition, mode, space)
                    if terminated:
                        reason = str(info.get("termination_reason"))
                        break
                    if truncated:
                        reason = "time_limit"
                        break
                tally.end_reasons[mode][reason] += 1
                if progress_bar is not None:
                    progress_bar.update(report["steps"] - progress_bar.n)
                if failed:
                    break
                if progress is not None and time.perf_counter() - last_progress > 30.0:
                    last_progress = time.perf_counter()
                    progress(tally.snapshot())
        finally:
            try:
                env.close()
            except Exception:
                tally.record_exception("close", condition, None)
    return tally.snapshot()


def rss_mb() -> tuple[float, str]:
    """The process's resident set size [MB] and where it came from: ``/proc/self/statm``
    (current RSS) where there is one, else ``resource.getrusage`` (peak RSS)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20, "/proc/self/statm"
    except (OSError, ValueError, IndexError, AttributeError):
        import resource

        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, B on macOS
        return peak / (2**20 if sys.platform == "darwin" else 2**10), "getrusage_peak"


def _sub_infos(infos: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """Each sub-env's entries of a vector env's ``info`` (:func:`rover_env.vector.unbatch_info`),
    the ``final_obs`` / ``final_info`` of autoresets left out (they are checked as such)."""
    return [{k: v for k, v in info.items() if k not in ("final_obs", "final_info")}
            for info in unbatch_info(infos, n)]


def run_vector_soak(steps: int, seed: int = 0, *, num_envs: int = 16,
                    episodes_per_env: int = 4, max_episode_steps: int | None = None,
                    soils: Sequence[str] | None = None, modes: Sequence[str] = ACTION_MODES,
                    progress=None, progress_bar=None,
                    memory_block: int = MEMORY_BLOCK_AUTORESETS,
                    rover: str | None = None) -> dict[str, Any]:
    """The soak through the native vector env (module docstring, "The vector env"): ``steps``
    sub-env steps (rounded up to a multiple of ``num_envs``), the other arguments as
    :func:`run_soak`'s; ``memory_block``: autoresets between two RSS samples."""
    if steps < 1 or episodes_per_env < 1 or memory_block < 1:
        raise ValueError(f"steps={steps!r}, episodes_per_env={episodes_per_env!r}, "
                         f"memory_block={memory_block!r}: must be >= 1")
    if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
        raise ValueError(f"num_envs={num_envs!r} is invalid: must be an integer >= 1")
    n = num_envs
    soils, modes, rng, make_kwargs = _setup(seed, soils, modes, max_episode_steps)
    spec = DEFAULT_ROVER if rover is None else ROVERS[rover]
    report: dict[str, Any] = {
        "env_id": ENV_ID, "num_envs": n, "seed": seed, "rover": spec.name,
        "requested_steps": steps,
        "episodes_per_env": episodes_per_env, "max_episode_steps": max_episode_steps,
        "steps": 0, "vector_steps": 0, "episodes": 0, "autoresets": 0, "envs": 0,
        "sub_envs": 0, "non_finite": 0, "out_of_space": 0, "exceptions": 0,
        "max_speed_m_s": 0.0, "max_speed_at": None,
    }
    tally = _Tally(report, modes)
    memory: dict[str, Any] = {"rss_source": None, "block_autoresets": memory_block,
                              "rss_start_mb": None, "rss_end_mb": None, "rss_max_mb": None,
                              "rss_growth_mb": None, "rss_growth_after_first_block_mb": None,
                              "samples": []}
    mode_index = int(rng.integers(len(modes)))
    # each sub-env's episode: action mode, direction, step, slope band
    sub_modes, signs, ks, bands = [modes[0]] * n, [1.0] * n, [0] * n, [0] * n
    last_progress = tally.start

    def begin_episode(i: int, info_i: dict[str, Any], condition: dict[str, Any]) -> None:
        nonlocal mode_index
        sub_modes[i] = modes[mode_index % len(modes)]
        mode_index += 1
        signs[i] = float(rng.choice([-1.0, 1.0]))
        ks[i] = 0
        bands[i] = min(int(float(info_i.get("slope_deg", condition["slope_deg"])) // 10), 5)
        report["episodes"] += 1

    def sample_memory() -> float:
        rss, source = rss_mb()
        memory["rss_source"] = source
        memory["rss_max_mb"] = round(max(memory["rss_max_mb"] or 0.0, rss), 1)
        return round(rss, 1)

    def snapshot(final: bool = False) -> dict[str, Any]:
        if memory["rss_start_mb"] is not None:
            end = memory["rss_end_mb"] if final else sample_memory()
            memory["rss_growth_mb"] = round(end - memory["rss_start_mb"], 1)
            if memory["samples"]:
                memory["rss_growth_after_first_block_mb"] = round(
                    end - memory["samples"][0][1], 1)
            if not final:
                memory["rss_end_mb"] = end
        mem = dict(memory, samples=[list(x) for x in memory["samples"]])
        if final:
            mem["rss_after_close_mb"] = round(rss_mb()[0], 1)
        return tally.snapshot(memory=mem)

    def draw_condition() -> dict[str, Any]:
        """A condition the env accepts (its config is checked without building an env)."""
        while True:
            condition = _condition(rng, soils, rover)
            try:
                EnvConfig.from_kwargs(**condition)
            except ValueError as e:
                tally.skip(condition, e, report["sub_envs"])
                continue
            return condition

    def make_vec(conditions: list[dict[str, Any]]):
        """The vector env on ``conditions`` (one refused by the env itself is redrawn)."""
        while True:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    return gym.make_vec(ENV_ID, num_envs=n,
                                        vectorization_mode="vector_entry_point",
                                        env_kwargs_per_env=conditions, **make_kwargs)
            except ValueError as e:
                head = str(e).split(":", 1)[0]
                if not head.startswith("sub-env ") or not head[8:].isdigit():
                    raise
                k = int(head[8:])
                tally.skip(conditions[k], e, report["sub_envs"])
                conditions[k] = draw_condition()

    while report["steps"] < steps:
        conditions = [draw_condition() for _ in range(n)]
        try:
            envs = make_vec(conditions)
        except Exception:
            tally.record_exception("make", conditions, None)
            continue
        report["envs"] += 1
        report["sub_envs"] += n
        space = envs.single_observation_space
        cut_short = True  # whether the sub-envs' current episodes end unfinished
        try:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    obs, infos = envs.reset(seed=[int(s) for s in rng.integers(2**31 - 1,
                                                                               size=n)])
                sub_infos = _sub_infos(infos, n)
            except Exception:
                tally.record_exception("reset", conditions, None)
                continue
            for i in range(n):
                info_i = sub_infos[i]
                begin_episode(i, info_i, conditions[i])
                tally.check(obs[i], None, info_i, "reset", conditions[i], sub_modes[i], space)
            if memory["rss_start_mb"] is None:
                memory["rss_start_mb"] = sample_memory()
            ended, ended_by_sub_env = 0, np.zeros(n, dtype=bool)
            while report["steps"] < steps and not (ended >= episodes_per_env * n
                                                   and ended_by_sub_env.all()):
                actions = np.stack([_action(sub_modes[i], rng, ks[i], signs[i], spec)
                                    for i in range(n)])
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        obs, rewards, terminations, truncations, infos = envs.step(actions)
                    sub_infos = _sub_infos(infos, n)
                    final_infos = _sub_infos(infos.get("final_info", {}), n)
                except Exception:
                    tally.record_exception("step", conditions, None)
                    for mode in sub_modes:
                        tally.end_reasons[mode]["exception"] += 1
                    cut_short = False
                    break
                report["vector_steps"] += 1
                report["steps"] += n
                final_mask = infos.get("_final_obs", np.zeros(n, dtype=bool))
                for i in range(n):
                    mode, condition = sub_modes[i], conditions[i]
                    ks[i] += 1
                    tally.count_step(mode, condition, bands[i])
                    info_i = sub_infos[i]
                    done = bool(terminations[i] or truncations[i])
                    if not done:
                        tally.check(obs[i], rewards[i], info_i, "step", condition, mode, space)
                        continue
                    if final_mask[i]:
                        final_i = final_infos[i]
                        tally.check(np.asarray(infos["final_obs"][i]), rewards[i], final_i,
                                    "final", condition, mode, space)
                        reason = (str(final_i.get("termination_reason")) if terminations[i]
                                  else "time_limit")
                    else:  # an ended episode must come with its final observation
                        reason = "no_final_obs"
                        tally.record_exception("autoreset", condition, mode,
                                               error=f"sub-env {i} ended its episode without "
                                               "info['final_obs']")
                    tally.end_reasons[mode][reason] += 1
                    ended += 1
                    ended_by_sub_env[i] = True
                    report["autoresets"] += 1
                    begin_episode(i, info_i, condition)
                    tally.check(obs[i], None, info_i, "reset", condition, sub_modes[i], space)
                    if report["autoresets"] % memory_block == 0:
                        memory["samples"].append([report["autoresets"], sample_memory()])
                if progress_bar is not None:
                    progress_bar.update(report["steps"] - progress_bar.n)
                if progress is not None and time.perf_counter() - last_progress > 30.0:
                    last_progress = time.perf_counter()
                    progress(snapshot())
            memory["rss_end_mb"] = sample_memory()  # (the vector env still open)
            if cut_short:  # the episodes cut short by the budget or the rebuild
                for mode in sub_modes:
                    tally.end_reasons[mode]["unfinished"] += 1
        finally:
            try:
                envs.close()
            except Exception:
                tally.record_exception("close", conditions, None)
    return snapshot(final=True)


def _write(path: Path, report: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    os.replace(tmp, path)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=command_prog("rover_env.soak"), description=__doc__.split(
        "\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int_at_least(1), required=True,
                        help="env steps (sub-env steps with --num-envs N >= 2)")
    parser.add_argument("--env", choices=(ENV_ID, TRAVERSE_ENV_ID), default=ENV_ID,
                        help=f"the task soaked (default {ENV_ID}; {TRAVERSE_ENV_ID}: single env)")
    parser.add_argument("--num-envs", type=int_at_least(1), default=1,
                        help="1 (default): the single env; N >= 2: the native vector env with "
                             "N sub-envs")
    parser.add_argument("--memory-block", type=int_at_least(1),
                        default=MEMORY_BLOCK_AUTORESETS,
                        help="vector env: autoresets between two RSS samples (default "
                             f"{MEMORY_BLOCK_AUTORESETS})")
    parser.add_argument("--out", type=Path, required=True, help="JSON report")
    parser.add_argument("--seed", type=int, default=0, help="seed of the matrix (default 0)")
    parser.add_argument("--episodes-per-env", type=int_at_least(1), default=4)
    parser.add_argument("--max-episode-steps", type=int_at_least(1), default=None,
                        help="time limit in steps (default: the registered one, 600 for the "
                             "slope task, 1500 for the traverse)")
    parser.add_argument("--rover", choices=sorted(ROVERS), default=None,
                        help="every env with this rover (default: the env's, ishigami_4wheel)")
    add_progress_bar_flag(parser)
    args = parser.parse_args(argv)
    if args.env == TRAVERSE_ENV_ID and args.num_envs != 1:
        parser.error(f"argument --num-envs: {args.num_envs} is invalid with --env {args.env}: "
                     "the traverse's soak runs the single env")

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
                          progress_bar=bar, num_envs=args.num_envs,
                          memory_block=args.memory_block, rover=args.rover, env_id=args.env)
    finally:
        bar.close()
    _write(args.out, report)
    if args.num_envs > 1:
        mem = report["memory"]
        print(f"soak (vector env, {args.num_envs} sub-envs): {report['steps']} sub-env steps, "
              f"{report['episodes']} episodes ({report['autoresets']} autoresets) in "
              f"{report['envs']} vector envs, {report['wall_time_s']:.0f} s: non_finite "
              f"{report['non_finite']}, exceptions {report['exceptions']}, out_of_space "
              f"{report['out_of_space']}, skipped {report['skipped_combinations']}, max speed "
              f"{report['max_speed_m_s']:.2f} m/s, RSS {mem['rss_start_mb']} -> "
              f"{mem['rss_end_mb']} MB (growth {mem['rss_growth_mb']} MB) -> {args.out}")
        return 0 if report["non_finite"] == report["exceptions"] == report["out_of_space"] == 0 \
            else 1
    print(f"soak: {report['steps']} steps, {report['episodes']} episodes in {report['envs']} envs, "
          f"{report['wall_time_s']:.0f} s: non_finite {report['non_finite']}, exceptions "
          f"{report['exceptions']}, out_of_space {report['out_of_space']}, skipped "
          f"{report['skipped_combinations']}, max speed {report['max_speed_m_s']:.2f} m/s "
          f"-> {args.out}")
    return 0 if report["non_finite"] == report["exceptions"] == report["out_of_space"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
