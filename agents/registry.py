"""Policies by name: the baselines, the privileged planner, the shipped policy, or a model path.

    from agents import make_agent
    agent = make_agent("closed_loop", env)      # any name of AGENT_NAMES, or a model .zip
    action, state = agent.predict(obs)

Every agent has Stable-Baselines3's ``predict()``, so learned and fixed policies go through one
evaluation path. The names:

* ``closed_loop``: :class:`agents.closed_loop.SlipCompensatingController`;
* ``best_fixed_12rpm``, ``best_fixed_max``: the best fixed front/rear angle of the nominal
  condition at the paper's 12 rpm and at the env's maximum wheel speed (2.5 rad/s = 23.9 rpm),
  from the package data ``rover_env.assets/policies/best_fixed_ishigami_lunar_simulant_10deg.json``
  (written by ``python -m agents.best_fixed --out assets/policies``);
* ``paper_A_12rpm`` ... ``paper_C_max``: the paper's cases A-C at 12 rpm and at the maximum
  wheel speed (:func:`agents.fixed.paper_cases`);
* ``privileged_planner``: the upper bound, :class:`agents.planner.PrivilegedPlanner`, which
  knows the soil and the slope (it needs the env it plans in);
* ``privileged_cem``: the stronger privileged teacher, :class:`agents.cem_planner.CEMPlanner`
  (continuous crab, heading offset and wheel speed optimised by the cross-entropy method; it
  also needs the env);
* ``path_planner``: the traverse's classical baseline, :class:`agents.path_planner.
  PathFollowingController` (A* over a cost map of the privileged map, followed by the
  controller; it needs the env);
* ``shipped``: the shipped policy, the package data ``rover_env.assets/policies/
  ppo_rover_slope_traverse.zip`` with its VecNormalize statistics and run config;
* ``shipped_traverse``: the traverse's shipped policy (``RoverTraverse-v1``; it needs the env),
  a residual on ``path_planner``: ``rover_env.assets/policies/traverse/ppo_rover_traverse.zip``;
* a path ending in ``.zip``: a trained model (:func:`agents.sb3_policy.load_policy`), or a
  distilled student (:func:`agents.student.load_student`, told apart by its ``student.json``).
"""

from __future__ import annotations

import importlib.resources
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rover_env.action_scaling import ActionScaling
from rover_env.rovers import DEFAULT_ROVER

from .best_fixed import ENV_MAX_WHEEL_RPM, best_fixed_stem
from .fixed import PAPER_WHEEL_RPM, FixedSteeringAgent, paper_cases

__all__ = [
    "AGENT_NAMES",
    "BASELINES",
    "CEM_PLANNER",
    "PLANNER",
    "PATH_PLANNER",
    "SHIPPED",
    "SHIPPED_TRAVERSE",
    "best_fixed_table",
    "check_policy_spec",
    "make_agent",
    "policy_label",
    "shipped_model_path",
    "shipped_traverse_model_path",
    "trained_rover",
]

PLANNER = "privileged_planner"
CEM_PLANNER = "privileged_cem"
#: The traverse's classical baseline: A* on the privileged map + the controller.
PATH_PLANNER = "path_planner"
SHIPPED = "shipped"
#: The traverse's shipped policy: residual PPO on the path follower (``RoverTraverse-v1`` only).
SHIPPED_TRAVERSE = "shipped_traverse"
#: The baselines: neither learned nor privileged (the report pairs policies with the best one).
BASELINES: tuple[str, ...] = ("closed_loop", "best_fixed_12rpm", "best_fixed_max",
                              *(f"paper_{c}_{s}" for s in ("12rpm", "max") for c in "ABC"))
#: Every name :func:`make_agent` takes besides a model path.
AGENT_NAMES: tuple[str, ...] = (*BASELINES, PLANNER, CEM_PLANNER, PATH_PLANNER, SHIPPED,
                                SHIPPED_TRAVERSE)

_POLICIES = "policies"
_SHIPPED_STEM = "ppo_rover_slope_traverse"
_SHIPPED_TRAVERSE_FILE = "traverse/ppo_rover_traverse.zip"
#: The condition the best fixed angles were searched on (nominal: the paper's soil and slope).
_BEST_FIXED_SOIL, _BEST_FIXED_SLOPE_DEG = "ishigami_lunar_simulant", 10.0


def _policy_file(name: str) -> Path:
    """A file of the shipped policies (package data ``rover_env.assets/policies``)."""
    return Path(str(importlib.resources.files("rover_env.assets") / _POLICIES / name))


def shipped_model_path() -> Path:
    """The shipped policy's model ``.zip`` (its statistics and config.yml lie beside it)."""
    return _policy_file(f"{_SHIPPED_STEM}.zip")


def shipped_traverse_model_path() -> Path:
    """The traverse's shipped policy's model ``.zip`` (its statistics and config.yml beside)."""
    return _policy_file(_SHIPPED_TRAVERSE_FILE)


def best_fixed_table(rover: str = DEFAULT_ROVER.name) -> dict[str, dict]:
    """The best fixed angles of a rover by wheel speed (``best_by_wheel_rpm`` of its shipped
    JSON, ``python -m agents.best_fixed --rover ...``); ValueError for a rover without one."""
    path = _policy_file(best_fixed_stem(_BEST_FIXED_SOIL, _BEST_FIXED_SLOPE_DEG, rover) + ".json")
    if not path.is_file():
        raise ValueError(f"rover={rover!r} has no best fixed angles shipped ({path.name}); "
                         "search them with python -m agents.best_fixed --rover ...")
    return json.loads(path.read_text())["best_by_wheel_rpm"]


def _best_fixed(speed: str, env, scaling: ActionScaling | None,
                name: str) -> FixedSteeringAgent:
    rover = (getattr(env, "unwrapped", env).config.rover.spec.name if env is not None
             else DEFAULT_ROVER.name)
    table = best_fixed_table(rover)
    key = f"{PAPER_WHEEL_RPM:g}" if speed == "12rpm" else next(
        k for k in table if k != f"{PAPER_WHEEL_RPM:g}")
    best = table[key]
    return FixedSteeringAgent(best["front_deg"], best["rear_deg"], best["wheel_rpm"], scaling,
                              name=name)


def _paper_case(case: str, speed: str, scaling: ActionScaling | None):
    rpm = PAPER_WHEEL_RPM if speed == "12rpm" else ENV_MAX_WHEEL_RPM
    return paper_cases(rpm, scaling)[case]


def _closed_loop(env, scaling: ActionScaling | None):
    from .closed_loop import SlipCompensatingController

    rover = getattr(env, "unwrapped", env).config.rover.spec if env is not None else None
    return SlipCompensatingController(scaling=scaling, rover=rover)


def _planner(env):
    from .planner import PrivilegedPlanner

    if env is None:
        raise ValueError(f"policy={PLANNER!r} needs the env it plans in")
    return PrivilegedPlanner(env)


def _cem_planner(env):
    from .cem_planner import CEMPlanner

    if env is None:
        raise ValueError(f"policy={CEM_PLANNER!r} needs the env it plans in")
    return CEMPlanner(env, name=CEM_PLANNER)


def _path_planner(env):
    from .path_planner import PathFollowingController

    if env is None:
        raise ValueError(f"policy={PATH_PLANNER!r} needs the env it plans in")
    return PathFollowingController(env, name=PATH_PLANNER)


def _load_zip(path, name: str, scaling: ActionScaling | None = None, env=None):
    """A model ``.zip``: a distilled student or an SB3 model with its statistics (``env``: the
    env it will drive)."""
    from .student import is_student_file

    if is_student_file(path):
        from .student import load_student

        return load_student(path, name=name, scaling=scaling)
    from .sb3_policy import load_policy

    return load_policy(path, name=name, env=env)


def _shipped(scaling: ActionScaling | None = None, env=None):
    return _load_zip(shipped_model_path(), SHIPPED, scaling, env)


def _shipped_traverse(env):
    if env is None:
        raise ValueError(f"policy={SHIPPED_TRAVERSE!r} needs the env it plans in")
    return _load_zip(shipped_traverse_model_path(), SHIPPED_TRAVERSE, env=env)


def _factories() -> dict[str, Callable[[Any, ActionScaling | None], Any]]:
    out: dict[str, Callable] = {
        "closed_loop": _closed_loop,
        PLANNER: lambda env, scaling: _planner(env),
        CEM_PLANNER: lambda env, scaling: _cem_planner(env),
        PATH_PLANNER: lambda env, scaling: _path_planner(env),
        SHIPPED: lambda env, scaling: _shipped(scaling, env),
        SHIPPED_TRAVERSE: lambda env, scaling: _shipped_traverse(env),
    }
    for speed in ("12rpm", "max"):
        out[f"best_fixed_{speed}"] = (
            lambda env, scaling, s=speed: _best_fixed(s, env, scaling, f"best_fixed_{s}"))
        for case in "ABC":
            out[f"paper_{case}_{speed}"] = (
                lambda env, scaling, c=case, s=speed: _paper_case(c, s, scaling))
    return out


def check_policy_spec(spec: str) -> None:
    """ValueError (or FileNotFoundError for a missing shipped policy) unless ``spec`` is a name
    of :data:`AGENT_NAMES` or an existing model ``.zip``: for command lines, before any work."""
    if spec == SHIPPED and not shipped_model_path().is_file():
        raise FileNotFoundError(f"policy='shipped': {shipped_model_path()} is missing")
    if spec == SHIPPED_TRAVERSE and not shipped_traverse_model_path().is_file():
        raise FileNotFoundError(f"policy={SHIPPED_TRAVERSE!r}: {shipped_traverse_model_path()} "
                                "is missing")
    if spec in AGENT_NAMES:
        return
    if not (Path(spec).suffix == ".zip" and Path(spec).is_file()):
        raise ValueError(f"policy={spec!r} is neither an existing model .zip nor one of "
                         f"{list(AGENT_NAMES)}")


def trained_rover(path: str | Path) -> str:
    """The rover a model ``.zip`` was trained for: the ``rover`` of its run's env kwargs
    (``config.yml``, an SB3 run) or of its ``student.json`` summary (a student); the default
    rover's name when neither names one (every model trained before the rover was an
    argument)."""
    from .sb3_policy import run_config_path
    from .student import is_student_file, load_student_net

    path = Path(path)
    if is_student_file(path):
        return str(load_student_net(path)[1].get("rover", DEFAULT_ROVER.name))
    config_path = run_config_path(path)
    if config_path.is_file():
        import yaml

        hyperparams = (yaml.safe_load(config_path.read_text()) or {}).get("hyperparams") or {}
        return str((hyperparams.get("env_kwargs") or {}).get("rover", DEFAULT_ROVER.name))
    return DEFAULT_ROVER.name


def _check_rover(spec: str, path: str | Path, env) -> None:
    """ValueError unless the model at ``path`` was trained for ``env``'s rover: its network's
    observation and action sizes are that rover's."""
    if env is None:
        return
    rover = getattr(env, "unwrapped", env).config.rover.spec.name
    trained = trained_rover(path)
    if trained != rover:
        raise ValueError(f"policy={spec!r} was trained for rover {trained!r}, not for the env's "
                         f"rover={rover!r}: its observations and actions are another rover's; "
                         "train one for this rover (train.train with env_kwargs rover) or use "
                         "a baseline (closed_loop, best_fixed_*, paper_*, privileged_*)")


def make_agent(spec: str, env=None):
    """An agent with ``predict()`` from a policy name (:data:`AGENT_NAMES`) or a model ``.zip``
    path (an SB3 model or a student), for ``env``'s action scaling (default: the env's default
    scaling). A model trained for another rover than ``env``'s is a ValueError."""
    scaling = ActionScaling.from_env(env) if env is not None else None
    if spec == SHIPPED:
        _check_rover(spec, shipped_model_path(), env)
    if spec == SHIPPED_TRAVERSE:
        _check_rover(spec, shipped_traverse_model_path(), env)
    factory = _factories().get(spec)
    if factory is not None:
        return factory(env, scaling)
    if Path(spec).suffix == ".zip":
        _check_rover(spec, spec, env)
        return _load_zip(spec, policy_label(spec), scaling, env)
    raise ValueError(f"policy={spec!r} is neither a model .zip nor one of {list(AGENT_NAMES)}")


def policy_label(spec: str) -> str:
    """A policy's label in reports: its name, or ``<run>/<stem>`` for a model path (also for
    a checkpoint in ``<run>/checkpoints/``)."""
    path = Path(spec)
    if path.suffix != ".zip":
        return spec
    run = path.parent.parent if path.parent.name == "checkpoints" else path.parent
    return f"{run.name}/{path.stem}"
