"""The traverse environment: drive a rover from a start to a goal across a generated height map
(craters, rocks, drifts of loose sand), going around what it cannot cross.

The slope-traverse env (:class:`~rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`: the
same spaces, physics, sensing, arguments, copies and rendering) with the traverse's task
(:mod:`rover_env.envs.traverse_task`: goal point and bearing, blocking craters, rewards on the
distance to the goal, ``"left_map"``). Registered as ``rover_env:RoverTraverse-v1``; its
benchmark conditions are ``rover_env.conditions.TRAVERSE_CONDITIONS``.
"""

from __future__ import annotations

import inspect
from typing import Any

from ..config import EnvConfig
from .slope_traverse import RoverSlopeTraverseEnv
from .traverse_task import TraverseTask

__all__ = ["RoverTraverseEnv", "TRAVERSE_DEFAULTS"]

#: The settings of ``gym.make("rover_env:RoverTraverse-v1")`` without ``config`` or
#: ``condition`` (keywords given override them): the cratered traverse map, goals 5 m away at
#: a drawn bearing, reached within 0.3 m, the height scan in the observation.
TRAVERSE_DEFAULTS: dict[str, Any] = {"height_map": "traverse_cratered", "randomize": True,
                                     "goal_distance_m": 5.0, "goal_tolerance_m": 0.3,
                                     "height_scan": True}


class RoverTraverseEnv(RoverSlopeTraverseEnv):
    """Start-to-goal traverse of a height map (module docstring). Observation, action,
    arguments and copies as :class:`~rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`;
    Starting State, Rewards and Episode End in :mod:`rover_env.envs.traverse_task`
    (``info["termination_reason"]`` one of ``TRAVERSE_TERMINATION_REASONS``). The config must
    have a ``height_map`` holding every goal (ValueError otherwise); without ``config`` and
    ``condition`` the keywords default to :data:`TRAVERSE_DEFAULTS`."""

    task_class = TraverseTask

    def __init__(self, config: EnvConfig | None = None, *, condition: str | None = None,
                 **kwargs: Any) -> None:
        if config is None and condition is None:
            kwargs = {**TRAVERSE_DEFAULTS, **kwargs}
        super().__init__(config, condition=condition, **kwargs)


RoverTraverseEnv.__init__.__signature__ = inspect.signature(RoverSlopeTraverseEnv.__init__)
