"""rover_env: Gymnasium environments for a four-wheel planetary rover on loose soil.

Importing the package only registers the environments with Gymnasium, so that
``gym.make("rover_env:RoverSlopeTraverse-v0")`` works in any process (including SubprocVecEnv
children); the environment module itself is imported by ``gym.make``.
"""

import gymnasium

#: Control steps of the registered time limit: 60 s at the default control period of 0.1 s.
SLOPE_TRAVERSE_MAX_EPISODE_STEPS = 600

gymnasium.register(
    id="RoverSlopeTraverse-v0",
    entry_point="rover_env.envs.slope_traverse:RoverSlopeTraverseEnv",
    max_episode_steps=SLOPE_TRAVERSE_MAX_EPISODE_STEPS,
)
