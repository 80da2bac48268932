"""Load a trained Stable-Baselines3 policy with its VecNormalize statistics as one agent.

``load_policy(model_path)`` returns an object with SB3's ``predict()`` that normalizes raw env
observations with the saved statistics before calling the model, so that a trained policy goes
through the same evaluation path as the baselines (which see raw observations). If the run's
``config.yml`` beside the model says it was trained through a residual wrapper
(:mod:`agents.residual`), the result is the matching :class:`~agents.residual.ResidualAgent`.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

__all__ = ["SB3Policy", "load_policy"]


class SB3Policy:
    """A trained model plus the observation normalization it was trained with."""

    def __init__(self, model, obs_rms=None, clip_obs: float = 10.0, epsilon: float = 1e-8,
                 name: str = "sb3_policy") -> None:
        self.model = model
        self.obs_rms = obs_rms
        self.clip_obs = float(clip_obs)
        self.epsilon = float(epsilon)
        self.name = name

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """VecNormalize's observation transform (identity without statistics)."""
        if self.obs_rms is None:
            return observation
        obs = (observation - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon)
        return np.clip(obs, -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = self.normalize(np.asarray(observation, dtype=np.float64))
        return self.model.predict(obs, state=state, episode_start=episode_start,
                                  deterministic=deterministic)


def load_policy(model_path: str | Path, vecnormalize_path: str | Path | None = None,
                name: str | None = None, device: str = "cpu", algo: str | None = None):
    """Load ``model_path`` (a PPO or SAC ``.zip``) and, if present, its VecNormalize pickle.

    The algorithm is ``algo`` or, by default, the one recorded in the run's ``config.yml``
    beside the model (written by ``train.train``).

    Without ``vecnormalize_path`` it looks beside the model for ``<stem>_vecnormalize.pkl``,
    ``best_vecnormalize.pkl`` (for ``best_model.zip``) or ``vecnormalize.pkl``.
    """
    from stable_baselines3 import PPO, SAC

    model_path = Path(model_path)
    if not model_path.is_file():
        raise FileNotFoundError(f"model_path={str(model_path)!r} does not exist")
    import yaml

    config_path = model_path.parent / "config.yml"
    config = yaml.safe_load(config_path.read_text()) if config_path.is_file() else {}
    algo = algo or (config.get("flags") or {}).get("algo")
    if algo is None:
        raise ValueError(f"model_path={str(model_path)!r}: no config.yml beside it; pass algo")
    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"{config_path}: algo={algo!r} is not supported")
    model = classes[algo].load(str(model_path), device=device)
    if vecnormalize_path is None:
        stem = model_path.stem.replace("_model", "")
        for candidate in (f"{model_path.stem}_vecnormalize.pkl", f"{stem}_vecnormalize.pkl",
                          "vecnormalize.pkl"):
            if (model_path.parent / candidate).is_file():
                vecnormalize_path = model_path.parent / candidate
                break
    obs_rms, clip_obs, eps = None, 10.0, 1e-8
    if vecnormalize_path is not None:
        with open(vecnormalize_path, "rb") as fh:
            vn = pickle.load(fh)
        if vn.norm_obs:
            obs_rms, clip_obs, eps = vn.obs_rms, vn.clip_obs, vn.epsilon
    policy = SB3Policy(model, obs_rms, clip_obs, eps, name=name or model_path.stem)
    wrapper = (config.get("hyperparams") or {}).get("env_wrapper") or {}
    for cls_path, kwargs in wrapper.items():
        if cls_path != "agents.residual.ResidualActionWrapper":
            raise ValueError(f"{config_path}: env_wrapper {cls_path!r} is not supported")
        from .residual import ResidualAgent

        return ResidualAgent(policy, name=policy.name, **(kwargs or {}))
    return policy
