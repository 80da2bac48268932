"""rover_env.soak: the report's counts, reproducibility, skipped conditions, and that a NaN or an
exception in the env is counted (a soak that could not see them would prove nothing)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from rover_env import soak
from rover_env.envs.slope_traverse import TERMINATION_REASONS, RoverSlopeTraverseEnv

_VARIABLE = ("wall_time_s", "steps_per_s")
_ENDS = set(TERMINATION_REASONS) | {"time_limit", "unfinished"}


def _fixed(report):
    return {k: v for k, v in report.items() if k not in _VARIABLE}


def test_tiny_soak_counts_every_step_and_is_reproducible():
    a = soak.run_soak(150, seed=3, episodes_per_env=2, max_episode_steps=10)
    assert a["steps"] == 150 and a["non_finite"] == a["exceptions"] == a["out_of_space"] == 0
    assert sum(a["steps_by_mode"].values()) == 150
    assert set(a["steps_by_mode"]) == set(soak.ACTION_MODES)  # 15+ episodes cover all 7 modes
    assert sum(sum(c.values()) for c in a["end_reasons"].values()) == a["episodes"]
    assert set().union(*a["end_reasons"].values()) <= _ENDS
    assert sum(a["steps_by_randomize"].values()) == 150 and 0 < a["max_speed_m_s"] < 20
    b = soak.run_soak(150, seed=3, episodes_per_env=2, max_episode_steps=10)
    assert _fixed(a) == _fixed(b)
    c = soak.run_soak(150, seed=4, episodes_per_env=2, max_episode_steps=10)
    assert _fixed(c) != _fixed(a)


def test_a_soil_that_cannot_carry_the_rover_is_skipped_not_an_exception():
    r = soak.run_soak(100, seed=0, episodes_per_env=1, max_episode_steps=10,
                      soils=("snow_us", "lunar_nominal"))
    assert r["skipped_combinations"] >= 1 and r["exceptions"] == 0
    assert all(key.startswith("snow_us|") for key in r["skipped"])
    assert "cannot carry the rover" in next(iter(r["skipped"].values()))["error"]
    assert set(r["steps_by_soil"]) == {"lunar_nominal"}


def test_exceptions_and_non_finite_values_are_counted(monkeypatch):
    original = RoverSlopeTraverseEnv.step
    calls = {"n": 0}

    def faulty(self, action):
        calls["n"] += 1
        obs, reward, terminated, truncated, info = original(self, action)
        if calls["n"] == 5:
            raise RuntimeError("injected")
        if calls["n"] == 8:
            obs = obs.copy()
            obs[0] = np.nan
        if calls["n"] == 9:
            reward = float("inf")
        return obs, reward, terminated, truncated, info

    monkeypatch.setattr(RoverSlopeTraverseEnv, "step", faulty)
    r = soak.run_soak(30, seed=0, max_episode_steps=10, soils=("lunar_nominal",))
    assert r["exceptions"] == 1 and "RuntimeError: injected" in r["exception_samples"][0]["error"]
    assert r["non_finite"] == 2 and r["out_of_space"] == 1  # NaN is outside the Box
    assert [s["keys"] for s in r["non_finite_samples"]] == [["observation"], ["reward"]]
    assert r["steps"] == 30  # the soak went on with the next condition


def test_unknown_mode_and_bad_budget_are_value_errors():
    with pytest.raises(ValueError, match="mode='spin'"):
        soak.run_soak(10, modes=("spin",))
    with pytest.raises(ValueError, match="steps=0"):
        soak.run_soak(0)


@pytest.mark.slow
def test_short_soak_from_the_command_line(tmp_path):
    out = tmp_path / "soak.json"
    proc = subprocess.run(
        [sys.executable, "-m", "rover_env.soak", "--steps", "2000", "--out", str(out),
         "--max-episode-steps", "100"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    r = json.loads(out.read_text())
    assert r["steps"] == 2000 and r["seed"] == 0
    assert r["non_finite"] == r["exceptions"] == r["out_of_space"] == 0
    assert set(r["steps_by_mode"]) == set(soak.ACTION_MODES)
    assert set(r["steps_by_randomize"]) == {"False", "True"}
    assert len(r["steps_by_soil"]) >= 5 and r["max_speed_m_s"] < 20
    assert set(r["steps_by_contact_model"]) == {"calibrated_cmu", "paper"}


class _CountingBar:
    """What run_soak needs of a progress bar: ``n`` and ``update(n)``."""

    def __init__(self) -> None:
        self.n = 0
        self.updates = 0

    def update(self, n: int) -> None:
        self.n += n
        self.updates += 1


def test_the_progress_bar_counts_every_step():
    bar = _CountingBar()
    r = soak.run_soak(60, seed=1, episodes_per_env=2, max_episode_steps=10, progress_bar=bar)
    assert bar.n == r["steps"] == 60 and bar.updates == r["episodes"] >= 6


def test_soak_runs_without_tqdm_and_without_a_bar(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # a non-train install: import fails
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    assert soak.main(["--steps", "20", "--out", str(tmp_path / "s.json"), "--max-episode-steps",
                      "10", "--no-progress-bar"]) == 0
    assert json.loads((tmp_path / "s.json").read_text())["steps"] == 20


# ---------------------------------------------------------------- the native vector env


def test_vector_soak_counts_sub_env_steps_and_autoresets():
    r = soak.run_soak(200, seed=3, num_envs=4, max_episode_steps=5, memory_block=10)
    assert r["num_envs"] == 4 and r["steps"] == 200 and r["vector_steps"] == 50
    assert r["non_finite"] == r["exceptions"] == r["out_of_space"] == 0
    assert r["autoresets"] >= 30  # 5-step episodes: every sub-env resets every 5 steps
    assert r["episodes"] == r["autoresets"] + r["sub_envs"]  # one start per reset
    assert sum(sum(c.values()) for c in r["end_reasons"].values()) == r["episodes"]
    assert set().union(*r["end_reasons"].values()) <= _ENDS
    assert sum(r["steps_by_mode"].values()) == sum(r["steps_by_soil"].values()) == 200
    assert set(r["steps_by_mode"]) == set(soak.ACTION_MODES)  # modes per sub-env episode
    assert 0 < r["max_speed_m_s"] < 20
    mem = r["memory"]  # RSS growth reported (no bound on it: a short run is all warm-up)
    assert mem["block_autoresets"] == 10 and len(mem["samples"]) == r["autoresets"] // 10
    assert isinstance(mem["rss_growth_mb"], float) and mem["rss_start_mb"] > 0
    assert mem["rss_growth_mb"] == pytest.approx(mem["rss_end_mb"] - mem["rss_start_mb"],
                                                 abs=0.11)
    assert isinstance(mem["rss_growth_after_first_block_mb"], float)


def test_vector_soak_is_reproducible():
    a = soak.run_soak(120, seed=5, num_envs=4, max_episode_steps=6)
    b = soak.run_soak(120, seed=5, num_envs=4, max_episode_steps=6)
    counts = ("steps", "vector_steps", "episodes", "autoresets", "envs", "non_finite",
              "out_of_space", "exceptions", "max_speed_m_s", "end_reasons", "steps_by_mode",
              "steps_by_soil", "steps_by_randomize", "steps_by_slope_band_deg", "skipped")
    assert {k: a[k] for k in counts} == {k: b[k] for k in counts}
    c = soak.run_soak(120, seed=6, num_envs=4, max_episode_steps=6)
    assert {k: c[k] for k in counts} != {k: a[k] for k in counts}


def test_vector_soak_rebuilds_after_its_episodes_and_rounds_the_budget_up():
    r = soak.run_soak(30, seed=0, num_envs=4, episodes_per_env=1, max_episode_steps=3,
                      soils=("lunar_nominal",))
    assert r["steps"] == 32 and r["vector_steps"] == 8  # 30 rounded up to a multiple of 4
    assert r["envs"] >= 2  # 4 ended episodes (3 steps each) rebuild the vector env


def test_vector_soak_skips_a_soil_that_cannot_carry_the_rover():
    r = soak.run_soak(40, seed=0, num_envs=4, max_episode_steps=5,
                      soils=("snow_us", "lunar_nominal"))
    assert r["skipped_combinations"] >= 1 and r["exceptions"] == 0
    assert all(key.startswith("snow_us|") for key in r["skipped"])
    assert set(r["steps_by_soil"]) == {"lunar_nominal"}


def test_vector_soak_counts_non_finite_final_observations_and_exceptions(monkeypatch):
    from rover_env.vector import RoverSlopeTraverseVectorEnv

    original = RoverSlopeTraverseVectorEnv.step
    calls = {"n": 0}

    def faulty(self, actions):
        calls["n"] += 1
        obs, rewards, terminations, truncations, infos = original(self, actions)
        if calls["n"] == 2:
            raise RuntimeError("injected")
        if "final_obs" in infos and calls["n"] > 3 and not calls.get("nan"):
            i = int(np.flatnonzero(infos["_final_obs"])[0])
            infos["final_obs"][i] = np.full_like(infos["final_obs"][i], np.nan)
            calls["nan"] = True
        return obs, rewards, terminations, truncations, infos

    monkeypatch.setattr(RoverSlopeTraverseVectorEnv, "step", faulty)
    r = soak.run_soak(80, seed=0, num_envs=2, max_episode_steps=4, soils=("lunar_nominal",))
    assert r["exceptions"] == 1 and "RuntimeError: injected" in r["exception_samples"][0]["error"]
    assert r["non_finite"] == 1 and r["out_of_space"] == 1
    assert r["non_finite_samples"][0]["where"] == "final"
    assert r["non_finite_samples"][0]["keys"] == ["observation"]
    assert r["steps"] == 80  # the soak went on with a new vector env


def test_num_envs_one_is_the_single_env_soak():
    a = soak.run_soak(40, seed=2, episodes_per_env=2, max_episode_steps=10)
    b = soak.run_soak(40, seed=2, episodes_per_env=2, max_episode_steps=10, num_envs=1)
    assert _fixed(a) == _fixed(b) and a["num_envs"] == 1 and "memory" not in a
    with pytest.raises(ValueError, match="num_envs=0"):
        soak.run_soak(10, num_envs=0)


def test_vector_soak_from_main(tmp_path):
    out = tmp_path / "v.json"
    assert soak.main(["--num-envs", "4", "--steps", "40", "--max-episode-steps", "5",
                      "--memory-block", "4", "--out", str(out), "--no-progress-bar"]) == 0
    r = json.loads(out.read_text())
    assert r["num_envs"] == 4 and r["steps"] == 40 and r["autoresets"] >= 8
    assert r["memory"]["samples"] and "rss_growth_mb" in r["memory"]


def test_traverse_soak_covers_its_conditions_and_is_reproducible():
    from rover_env import TRAVERSE_ENV_ID
    from rover_env.envs.traverse_task import TRAVERSE_TERMINATION_REASONS

    a = soak.run_soak(240, seed=5, episodes_per_env=2, max_episode_steps=20,
                      env_id=TRAVERSE_ENV_ID)
    assert a["env_id"] == TRAVERSE_ENV_ID and a["steps"] == 240
    assert set(a["steps_by_condition"]) == {"traverse-easy", "traverse-hard", "traverse-drifts"}
    assert sum(a["steps_by_condition"].values()) == 240
    assert a["non_finite"] == a["exceptions"] == a["out_of_space"] == 0
    assert sum(a["steps_by_soil"].values()) == 240
    ends = set(TRAVERSE_TERMINATION_REASONS) | {"time_limit", "unfinished"}
    assert set().union(*a["end_reasons"].values()) <= ends
    b = soak.run_soak(240, seed=5, episodes_per_env=2, max_episode_steps=20,
                      env_id=TRAVERSE_ENV_ID)
    assert _fixed(a) == _fixed(b)
    with pytest.raises(ValueError, match="num_envs=4 is invalid"):
        soak.run_soak(10, num_envs=4, env_id=TRAVERSE_ENV_ID)
    with pytest.raises(ValueError, match="env_id='CartPole-v1' is invalid"):
        soak.run_soak(10, env_id="CartPole-v1")
