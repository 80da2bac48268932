"""RLlib's name for the env: ``register()`` makes ``"RoverSlopeTraverse-v1"`` an RLlib env.

    from rover_env.rllib import register
    register()
    PPOConfig().environment("RoverSlopeTraverse-v1", env_config={"randomize": True, ...})

Why: RLlib's env runners are Ray actors, often on other machines, and Gymnasium's registry
(filled by ``import rover_env``) is per process: a remote worker that did not import rover_env
does not know the id. Ray Tune's registry (``ray.tune.registry.register_env``) is stored in
the Ray cluster and seen by every worker. The creator, :func:`make_env`, takes RLlib's
``env_config`` dict as ``gym.make`` keyword arguments: the env's own (``slope_deg``,
``randomize``, ``sensing`` ...) and Gymnasium's (``max_episode_steps`` for short episodes).

Ray is imported only inside :func:`register`: ``rover_env`` imports without it (Ray is the
optional ``ray`` extra).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from . import ENV_ID, ENV_NAME

#: The name registered by default: the Gymnasium id, so that configs read the same in both.


def make_env(env_config: Mapping[str, Any] | None = None):
    """The env of one RLlib env runner: ``gym.make("rover_env:RoverSlopeTraverse-v1",
    **env_config)`` (an RLlib ``EnvContext`` is a dict of exactly those kwargs)."""
    import gymnasium as gym

    return gym.make(ENV_ID, **dict(env_config or {}))


def register(name: str = ENV_NAME) -> str:
    """Register :func:`make_env` with Ray under ``name``; returns the name. Call it in the
    driver before building the algorithm (Ray ships the registration to the workers)."""
    from ray.tune.registry import register_env

    register_env(name, make_env)
    return name
