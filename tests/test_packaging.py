"""rover_env installs like any Gymnasium env package: the wheel holds the URDF, the shipped
policy and the configs (package data), and works outside the checkout, with only its base
dependencies importable (what a plain ``pip install .`` gives): the env, the shipped policy's
evaluation and every console script's ``--help``."""

from __future__ import annotations

import importlib.metadata as metadata
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from setuptools import find_namespace_packages

REPO = Path(__file__).resolve().parent.parent
_IGNORE = shutil.ignore_patterns(".git", ".venv", "results", "runs", "build", "dist",
                                 "__pycache__", "*.egg-info", ".pytest_cache", ".ruff_cache")


#: Packages of the checkout the wheel does not install: the one-off analyses behind
#: docs/experiments (their commands run from a checkout).
NOT_INSTALLED = {"train.studies", "train.benchmarks"}


def _pyproject() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text())


def test_package_list_matches_the_source_tree():
    """pyproject.toml lists the packages (assets/ is mapped to rover_env.assets): the list is
    every folder with an __init__.py under rover_env/, agents/ and train/, plus the assets, but
    the one-off studies (NOT_INSTALLED)."""
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    found = {p for p in find_namespace_packages(str(REPO), include=["rover_env*", "agents*",
                                                                     "train*"])
             if (REPO / p.replace(".", "/") / "__init__.py").is_file()}
    assert NOT_INSTALLED <= found
    assert listed == (found - NOT_INSTALLED) | {"rover_env.assets"}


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


def _base_closure() -> set[str]:
    """The base dependencies of pyproject.toml and, recursively, what they require (as
    installed here, markers evaluated, no extras)."""
    seen: set[str] = set()
    todo = [canonicalize_name(Requirement(r).name)
            for r in _pyproject()["project"]["dependencies"]]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        try:
            requires = metadata.requires(name) or []
        except metadata.PackageNotFoundError:
            continue
        for text in requires:
            req = Requirement(text)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(canonicalize_name(req.name))
    return seen


@pytest.fixture(scope="module")
def base_site(tmp_path_factory) -> Path:
    """A site folder holding only the base dependencies and what they require (links to this
    venv's installed files): with the wheel, what a clean ``pip install .`` gives."""
    site = tmp_path_factory.mktemp("base_site")
    for name in sorted(_base_closure()):
        try:
            files = metadata.files(name) or []
        except metadata.PackageNotFoundError:
            continue
        for top in {f.parts[0] for f in files if f.parts and f.parts[0] != ".."}:
            source = Path(metadata.distribution(name).locate_file(top))
            if source.exists() and not (site / top).exists():
                (site / top).symlink_to(source)
    return site


def _run_outside(target: Path, code: str, cwd: Path, *, check: bool = True,
                 base_site: Path | None = None) -> subprocess.CompletedProcess:
    """``code`` in a child process in ``cwd`` with the installed wheel first on the path;
    with ``base_site``, nothing else importable but the standard library and that folder
    (no site-packages: ``python -S``)."""
    path = [str(target)] + ([str(base_site)] if base_site is not None else [])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    flags = ["-S"] if base_site is not None else []
    out = subprocess.run([sys.executable, *flags, "-c", code], cwd=cwd, env=env,
                         capture_output=True, text=True, timeout=600)
    if check:
        assert out.returncode == 0, out.stderr[-3000:]
    return out


def _console_script(target: Path, name: str) -> str:
    """Code running the installed console script ``name`` with ``args`` as its command line."""
    script = target / "bin" / name
    assert script.is_file(), f"{name} not installed in {target / 'bin'}"
    return ("import runpy\n"
            f"sys.argv = [{str(script)!r}, *ARGS]\n"
            f"runpy.run_path({str(script)!r}, run_name='__main__')\n")


def test_the_wheel_leaves_the_studies_out(installed):
    for package in NOT_INSTALLED:
        assert not (installed / package.replace(".", "/")).exists(), package
    assert (installed / "train" / "evaluate.py").is_file()


def test_wheel_holds_the_package_data(installed):
    assets = installed / "rover_env" / "assets"
    for name in ("rover/rover.urdf", "policies/ppo_rover_slope_traverse.zip",
                 "policies/ppo_rover_slope_traverse_vecnormalize.pkl", "policies/config.yml",
                 "policies/best_fixed_ishigami_lunar_simulant_10deg.json",
                 "policies/traverse/ppo_rover_traverse.zip",
                 "policies/traverse/ppo_rover_traverse_vecnormalize.pkl",
                 "policies/traverse/config.yml"):
        assert (assets / name).is_file(), name
    assert (installed / "train" / "hyperparams" / "ppo_residual_v5.yml").is_file()
    data = installed / "rover_env" / "terramechanics" / "data"
    for name in ("cmu_k10_single_wheel.csv", "LICENSE-3d-terramechanics.txt", "README.md"):
        assert (data / name).is_file(), name  # the measured trials, their source and licence


def test_installed_wheel_runs_outside_the_checkout(installed, base_site, tmp_path):
    """From another folder, with only the wheel and its base dependencies importable:
    gym.make with a condition and one step, one step on the calibrated contact model, the
    measured single-wheel trials loaded and predicted, then a one-episode ``--policy shipped``
    evaluation."""
    code = (
        "import gymnasium as gym, numpy as np, rover_env, agents, train\n"
        f"root = {str(installed)!r}\n"
        "for m in (rover_env, agents, train):\n"
        "    assert m.__file__.startswith(root), m.__file__\n"
        "env = gym.make(rover_env.ENV_ID, condition='hard')\n"
        "obs, _ = env.reset(seed=0)\n"
        "obs, r, term, trunc, info = env.step(np.zeros(8, np.float32))\n"
        "assert np.all(np.isfinite(obs)) and np.isfinite(r)\n"
        "env.close()\n"
        "env = gym.make(rover_env.ENV_ID, contact_model='calibrated_cmu')\n"
        "env.reset(seed=0)\n"
        "assert np.isfinite(env.step(np.zeros(8, np.float32))[1])\n"
        "from rover_env.terramechanics.single_wheel import load_tests, predict\n"
        "from rover_env.terramechanics import SOIL_PRESETS, CONTACT_MODELS\n"
        "tests = load_tests('cmu_k10_smooth')\n"
        "assert len(tests) == 189 and np.all(predict(tests[:3], SOIL_PRESETS["
        "'cmu_sand_calibrated'], CONTACT_MODELS['calibrated_cmu']).carried)\n"
        "from train import evaluate\n"
        "evaluate.main(['--policy', 'shipped', '--conditions', 'nominal', '--episodes', '1',\n"
        "               '--workers', '1', '--out', 'eval'])\n"
        "print(open('eval/episodes.csv').read())\n"
    )
    out = _run_outside(installed, code, tmp_path, base_site=base_site).stdout
    assert "shipped,nominal,0,1,goal_reached" in out


@pytest.mark.parametrize("name", sorted(_pyproject()["project"]["scripts"]))
def test_console_script_help_runs_from_the_base_install(installed, base_site, tmp_path, name):
    """``<script> --help`` from the installed wheel, in another folder, without the extras:
    exit status 0, the usage line names the script."""
    code = "import sys\nARGS = ['--help']\n" + _console_script(installed, name)
    out = _run_outside(installed, code, tmp_path, base_site=base_site)
    assert out.stdout.startswith(f"usage: {name} "), out.stdout[:300]


def test_record_without_the_video_extra_fails_with_one_line(installed, base_site, tmp_path):
    code = ("import sys\nARGS = ['--policy', 'paper_A_12rpm', '--out', 'a.gif']\n"
            + _console_script(installed, "rover-record"))
    out = _run_outside(installed, code, tmp_path, check=False, base_site=base_site)
    assert out.returncode == 1
    assert out.stderr.strip().splitlines() == [
        "rover-record: writing .gif needs imageio, which is not installed: install the video "
        "extra (pip install 'rover_env[video]')"]
    assert not (tmp_path / "a.gif").exists()
