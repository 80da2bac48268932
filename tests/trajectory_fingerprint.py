"""Fingerprints of seeded episodes: the observations, rewards, x and termination of a few
setups under a fixed, seeded action sequence. A refactor that must keep the behaviour
bit-identical keeps :func:`exact_digests` unchanged (compare before and after with
``python -m tests.trajectory_fingerprint``); the test suite checks :func:`rounded_digests`
(values rounded to 6 significant digits, so that a last-bit difference of another CPU's
compiled kernel does not turn CI red) against the values recorded before the refactor.
"""

from __future__ import annotations

import hashlib
import json
import sys

import gymnasium as gym
import numpy as np

import rover_env

#: Setups: the default, randomized + realistic sensing, and rough / grouser / Mars-gravity ones.
SETUPS: dict[str, dict] = {
    "default": {},
    "randomized_realistic": {"randomize": True, "sensing": "realistic"},
    "rough": {"randomize": True, "slope_undulation_deg": 5.0},
    "grouser": {"grouser_height_m": 0.01, "grouser_count": 12, "slope_deg": 15.0},
    "mars_gravity": {"sim_config": {"gravity_m_s2": 3.71}, "randomize": True},
}
SEEDS = (0, 3)
STEPS = 25


def _env_id() -> str:
    return rover_env.ENV_ID


def episode_arrays(kwargs: dict, seed: int, steps: int = STEPS) -> dict[str, np.ndarray]:
    """Run ``steps`` control steps from ``reset(seed=seed)`` with actions drawn from a
    generator seeded by ``seed``; stop at termination."""
    env = gym.make(_env_id(), **kwargs)
    try:
        obs, _ = env.reset(seed=seed)
        actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, 8)).astype(np.float32)
        observations, rewards, xs, ends = [obs], [], [], []
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            observations.append(obs)
            rewards.append(reward)
            xs.append(info["x_m"])
            ends.append(f"{terminated}/{truncated}/{info['termination_reason']}")
            if terminated or truncated:
                break
    finally:
        env.close()
    return {"obs": np.asarray(observations, np.float64), "reward": np.asarray(rewards),
            "x": np.asarray(xs), "end": np.array(ends)}


def _digest(arrays: dict[str, np.ndarray], digits: int | None) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = arrays[name]
        if a.dtype.kind == "f":
            if digits is not None:
                a = np.array([float(f"{v:.{digits}g}") for v in a.ravel()])
            h.update(np.ascontiguousarray(a, np.float64).tobytes())
        else:
            h.update("|".join(a.tolist()).encode())
    return h.hexdigest()[:16]


def digests(digits: int | None) -> dict[str, str]:
    return {f"{name}/seed{seed}": _digest(episode_arrays(kwargs, seed), digits)
            for name, kwargs in SETUPS.items() for seed in SEEDS}


def exact_digests() -> dict[str, str]:
    return digests(None)


def rounded_digests() -> dict[str, str]:
    return digests(6)


if __name__ == "__main__":
    json.dump({"exact": exact_digests(), "rounded": rounded_digests()}, sys.stdout, indent=1)
    print()
