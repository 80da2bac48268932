"""Load a trained Stable-Baselines3 policy with its VecNormalize statistics as one agent.

``load_policy(model_path)`` returns an object with SB3's ``predict()`` that normalizes raw env
observations with the saved statistics before calling the model, so that a trained policy goes
through the same evaluation path as the baselines (which see raw observations). If the run's
``config.yml`` says it was trained through a residual wrapper (:mod:`agents.residual`) or the
history wrapper (:mod:`agents.history`), the result is the matching
:class:`~agents.residual.ResidualAgent` or :class:`~agents.history.HistoryAgent`.

A model path may be a run's ``model.zip`` or ``best_model.zip``, a checkpoint
``<run>/checkpoints/model_<N>_steps.zip`` or an exported policy (``<stem>.zip`` beside
``<stem>_vecnormalize.pkl`` and ``config.yml``); each is paired with its own statistics.
"""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import numpy as np

__all__ = ["SB3Policy", "load_policy", "run_config_path", "vecnormalize_path_for"]

_CHECKPOINT = re.compile(r"^(?P<prefix>.+)_(?P<steps>\d+)_steps$")


class SB3Policy:
    """A trained model plus the VecNormalize that holds its observation statistics.

    ``vec_normalize`` is a VecNormalize without a venv (as unpickled from its ``.pkl``); only
    its ``normalize_obs`` is used, so the transform is SB3's own (mean, variance, epsilon, clip).
    """

    def __init__(self, model, vec_normalize=None, name: str = "sb3_policy") -> None:
        self.model = model
        self.vec_normalize = vec_normalize
        self.name = name

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """VecNormalize's observation transform (identity without statistics)."""
        if self.vec_normalize is None:
            return observation
        return self.vec_normalize.normalize_obs(observation)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = self.normalize(np.asarray(observation, dtype=np.float64))
        return self.model.predict(obs, state=state, episode_start=episode_start,
                                  deterministic=deterministic)


def run_config_path(model_path: str | Path) -> Path:
    """The ``config.yml`` of the run a model belongs to: beside it, or one folder up for a
    checkpoint in ``<run>/checkpoints/``."""
    model_path = Path(model_path)
    beside = model_path.parent / "config.yml"
    if not beside.is_file() and model_path.parent.name == "checkpoints":
        return model_path.parent.parent / "config.yml"
    return beside


def vecnormalize_path_for(model_path: str | Path) -> Path | None:
    """The VecNormalize pickle saved with ``model_path``, or None if there is none.

    Checkpoint ``<prefix>_<N>_steps.zip`` -> ``<prefix>_vecnormalize_<N>_steps.pkl`` (SB3's
    CheckpointCallback names); ``best_model.zip`` -> ``best_vecnormalize.pkl``; ``<stem>.zip``
    -> ``<stem>_vecnormalize.pkl``; otherwise the run's ``vecnormalize.pkl``, but only for the
    run's final ``model.zip`` (any other model must have its own statistics).
    """
    model_path = Path(model_path)
    folder, stem = model_path.parent, model_path.stem
    match = _CHECKPOINT.match(stem)
    if match:
        candidates = [f"{match['prefix']}_vecnormalize_{match['steps']}_steps.pkl"]
    elif stem.endswith("_model"):
        candidates = [f"{stem.removesuffix('_model')}_vecnormalize.pkl"]
    else:
        candidates = [f"{stem}_vecnormalize.pkl"]
        if stem == "model":
            candidates.append("vecnormalize.pkl")
    for name in candidates:
        if (folder / name).is_file():
            return folder / name
    return None


def load_policy(model_path: str | Path, vecnormalize_path: str | Path | None = None,
                name: str | None = None, device: str = "cpu", algo: str | None = None,
                env=None):
    """Load ``model_path`` (a PPO or SAC ``.zip``) with its VecNormalize statistics; ``env``
    is the env the agent will drive (a residual on the ``path_planner`` base plans in it).

    The algorithm is ``algo`` or, by default, the one recorded in the run's ``config.yml``
    (:func:`run_config_path`). The statistics are ``vecnormalize_path`` or the pickle saved with
    the model (:func:`vecnormalize_path_for`); if the run normalized observations and none is
    found, FileNotFoundError: a policy fed unnormalized observations would act at random.
    """
    import yaml
    from stable_baselines3 import PPO, SAC

    model_path = Path(model_path)
    if not model_path.is_file():
        raise FileNotFoundError(f"model_path={str(model_path)!r} does not exist")
    config_path = run_config_path(model_path)
    config = yaml.safe_load(config_path.read_text()) if config_path.is_file() else {}
    algo = algo or (config.get("flags") or {}).get("algo")
    if algo is None:
        raise ValueError(f"model_path={str(model_path)!r}: no config.yml of its run; pass algo")
    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"{config_path}: algo={algo!r} is not supported")
    model = classes[algo].load(str(model_path), device=device)
    hyperparams = config.get("hyperparams") or {}
    if vecnormalize_path is None:
        vecnormalize_path = vecnormalize_path_for(model_path)
        normalize = hyperparams.get("normalize")
        if vecnormalize_path is None and normalize and (not isinstance(normalize, dict)
                                                        or normalize.get("norm_obs", True)):
            raise FileNotFoundError(
                f"model_path={str(model_path)!r}: its run normalized observations ({config_path})"
                " but no VecNormalize pickle was saved with it; pass vecnormalize_path")
    vec_normalize = None
    if vecnormalize_path is not None:
        with open(vecnormalize_path, "rb") as fh:
            vec_normalize = pickle.load(fh)
        vec_normalize.training = False
    policy = SB3Policy(model, vec_normalize, name=name or model_path.stem)
    wrapper = hyperparams.get("env_wrapper") or {}
    for cls_path, kwargs in wrapper.items():
        if cls_path == "agents.residual.ResidualActionWrapper":
            from .residual import ResidualAgent

            return ResidualAgent(policy, name=policy.name, env=env, **(kwargs or {}))
        if cls_path == "agents.history.HistoryObservationWrapper":
            from .history import HistoryAgent

            return HistoryAgent(policy, name=policy.name, **(kwargs or {}))
        raise ValueError(f"{config_path}: env_wrapper {cls_path!r} is not supported")
    return policy
