"""RoverSlopeTraverse-v1 and its PyBullet client: no display for "human" rendering is a clear
error, copies and pickles get their own client, changing the slope creates no PyBullet
shapes."""

from __future__ import annotations

import copy
import os
import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest

from rover_env import ENV_ID
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="DISPLAY is X11's")
def test_human_render_without_display_is_a_clear_error():
    """PyBullet's GUI ends the process when there is no X display; the env says so first
    (in a subprocess, so that a regression cannot end the test run)."""
    code = ("import gymnasium as gym\n"
            "try:\n"
            "    gym.make('rover_env:RoverSlopeTraverse-v1', render_mode='human')\n"
            "except RuntimeError as e:\n"
            "    print('RuntimeError:', e)\n")
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60, env=env)
    assert result.returncode == 0, result.stderr
    assert "RuntimeError: render_mode='human' needs a display, but DISPLAY is not set" in (
        result.stdout)


@pytest.mark.parametrize("clone", [
    copy.deepcopy,  # gym.make's wrappers and the env
    lambda e: copy.copy(e.unwrapped),  # a shallow copy of the wrappers would share the env
    lambda e: pickle.loads(pickle.dumps(e)),
], ids=["deepcopy", "copy", "pickle"])
def test_copies_get_their_own_pybullet_client(clone):
    e = gym.make(ENV_ID, randomize=True)
    obs, _ = e.reset(seed=3)
    c = clone(e)
    try:
        assert c.unwrapped is not e.unwrapped and c.unwrapped.sim is None
        assert c.unwrapped.config.task.randomize and c.spec.id == "RoverSlopeTraverse-v1"
        obs_copy, _ = c.reset(seed=3)
        np.testing.assert_array_equal(obs_copy, obs)
        assert c.unwrapped.sim.client_id != e.unwrapped.sim.client_id
        e.close()  # the copy keeps working without the original
        obs_copy, *_ = c.step(np.zeros(8, dtype=np.float32))
        assert np.all(np.isfinite(obs_copy))
    finally:
        c.close()
        e.close()


def test_slope_changes_create_no_pybullet_shapes():
    """Each randomized reset draws a new slope; the world is rebuilt (resetSimulation frees
    every shape; a removed body's shapes are never freed: they leaked ~4.7 KB per reset), so
    the same shapes and bodies exist after every reset."""
    e = RoverSlopeTraverseEnv(randomize=True)
    try:
        e.reset(seed=0)
        cid = e.sim.client_id

        def next_shape_id() -> int:
            return p.createCollisionShape(p.GEOM_SPHERE, radius=0.01, physicsClientId=cid)

        first, bodies = next_shape_id(), p.getNumBodies(physicsClientId=cid)
        slopes = {e.reset()[1]["slope_deg"] for _ in range(200)}
        assert len(slopes) == 200
        assert next_shape_id() == first  # the probe shape of before was freed with the world
        assert p.getNumBodies(physicsClientId=cid) == bodies
    finally:
        e.close()


def test_a_reused_env_plays_each_seed_as_a_fresh_env_does():
    """16 held-out episodes (every family, the slip-sinkage soil's belly strikes included) in
    one env against a fresh env per seed, 60 seeded random actions each: bit-identical. Before
    the world was rebuilt at reset, PyBullet's contact caches from the previous episode moved
    seed 15's reward by 1.4e-4 (and seeds 3 and 9 by 5e-15 and 2e-16)."""
    from rover_env.conditions import get_condition

    def play(env, seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in np.random.default_rng(seed).uniform(-1, 1, (60, 8)).astype(np.float32):
            obs, reward, terminated, truncated, _ = env.step(a)
            out.append(np.append(obs, reward))
            if terminated or truncated:
                break
        return out

    reused = gym.make(ENV_ID, condition="held-out")
    try:
        for seed in range(16):
            fresh = gym.make(ENV_ID, **get_condition("held-out").env_kwargs(seed))
            try:
                want = play(fresh, seed)
            finally:
                fresh.close()
            got = play(reused, seed)
            assert len(got) == len(want), seed
            for a, b in zip(got, want):
                np.testing.assert_array_equal(a, b, err_msg=f"seed {seed}")
    finally:
        reused.close()
