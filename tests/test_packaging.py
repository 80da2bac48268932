"""rover_env installs like any Gymnasium env package: the wheel holds the URDF, the shipped
policy and the configs (package data), and works outside the checkout."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib
from setuptools import find_namespace_packages

REPO = Path(__file__).resolve().parent.parent
_IGNORE = shutil.ignore_patterns(".git", ".venv", "results", "runs", "build", "dist",
                                 "__pycache__", "*.egg-info", ".pytest_cache", ".ruff_cache")


def _pyproject() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text())


def test_package_list_matches_the_source_tree():
    """pyproject.toml lists the packages (assets/ is mapped to rover_env.assets): the list is
    every folder with an __init__.py under rover_env/, agents/ and train/, plus the assets."""
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    found = {p for p in find_namespace_packages(str(REPO), include=["rover_env*", "agents*",
                                                                     "train*"])
             if (REPO / p.replace(".", "/") / "__init__.py").is_file()}
    assert listed == found | {"rover_env.assets"}


def test_console_scripts_name_existing_functions():
    import importlib

    scripts = _pyproject()["project"]["scripts"]
    assert {"rover-train", "rover-evaluate"} <= set(scripts)
    for target in scripts.values():
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), target


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The wheel of a copy of the checkout, installed (without dependencies: they are this
    venv's) into a fresh target folder outside the checkout."""
    root = tmp_path_factory.mktemp("wheel")
    src = root / "src"
    shutil.copytree(REPO, src, ignore=_IGNORE)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                    "--no-build-isolation", "-w", str(root / "dist"), str(src)], check=True)
    (wheel,) = (root / "dist").glob("rover_env-*.whl")
    target = root / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(target), str(wheel)], check=True)
    return target


def _run_outside(target: Path, code: str, cwd: Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(target)}
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def test_wheel_holds_the_package_data(installed):
    assets = installed / "rover_env" / "assets"
    for name in ("rover/rover.urdf", "policies/ppo_rover_slope_traverse.zip",
                 "policies/ppo_rover_slope_traverse_vecnormalize.pkl", "policies/config.yml",
                 "policies/best_fixed_ishigami_lunar_simulant_10deg.json"):
        assert (assets / name).is_file(), name
    assert (installed / "train" / "hyperparams" / "ppo_residual_v5.yml").is_file()


def test_installed_wheel_runs_outside_the_checkout(installed, tmp_path):
    """From another folder, with the wheel's packages first on the path: gym.make with a
    condition and one step, then a one-episode ``--policy shipped`` evaluation."""
    code = (
        "import gymnasium as gym, numpy as np, rover_env, agents, train\n"
        f"root = {str(installed)!r}\n"
        "for m in (rover_env, agents, train):\n"
        "    assert m.__file__.startswith(root), m.__file__\n"
        "env = gym.make(rover_env.ENV_ID, condition='hard')\n"
        "obs, _ = env.reset(seed=0)\n"
        "obs, r, term, trunc, info = env.step(np.zeros(8, np.float32))\n"
        "assert np.all(np.isfinite(obs)) and np.isfinite(r)\n"
        "from train import evaluate\n"
        "evaluate.main(['--policy', 'shipped', '--conditions', 'nominal', '--episodes', '1',\n"
        "               '--workers', '1', '--out', 'eval'])\n"
        "print(open('eval/episodes.csv').read())\n"
    )
    out = _run_outside(installed, code, tmp_path)
    assert "shipped,nominal,0,1,goal_reached" in out
