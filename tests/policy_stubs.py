"""Stand-in networks for tests of the policy wrappers (not a test module)."""

from __future__ import annotations

import numpy as np


class RecordingNetwork:
    """A stand-in network: seeded uniform actions in [-1, 1], remembering what it was shown."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.seen: list[np.ndarray] = []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(obs).reshape(-1, np.asarray(obs).shape[-1])
        self.seen.append(obs[0].astype(np.float32))
        return self.rng.uniform(-1, 1, (obs.shape[0], 8)), state
