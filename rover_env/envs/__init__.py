"""Gymnasium environments of the rover package: spaces, reward, termination, randomization and
rendering on top of :mod:`rover_env.sim`. Registered in :mod:`rover_env` (``__init__``)."""

from .slope_traverse import RoverSlopeTraverseEnv

__all__ = ["RoverSlopeTraverseEnv"]
