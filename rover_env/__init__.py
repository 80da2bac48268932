"""rover_env: Gymnasium environments for planetary rovers on loose soil: the slope traverse
(``RoverSlopeTraverse-v1``) and the start-to-goal traverse of a height map (``RoverTraverse-v1``).

Importing the package only registers the environments with Gymnasium, so that
``gym.make("rover_env:RoverSlopeTraverse-v1", condition="hard")`` works in any process
(including SubprocVecEnv children); the environment module itself is imported by ``gym.make``.
Only v1 is registered: ``gym.make`` of v0 raises Gymnasium's ``DeprecatedEnv`` naming v1 (the
version history is in :class:`rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`).
``gym.make_vec(ENV_ID, num_envs=N)`` gives the native vector env
(:class:`rover_env.vector.RoverSlopeTraverseVectorEnv`, the registered ``vector_entry_point``);
``vectorization_mode="sync"`` or ``"async"`` gives Gymnasium's wrappers of N single envs.
"""

import gymnasium

#: The registered name (what rl-zoo3 and RLlib configs use) and the id ``gym.make`` takes from
#: any process (the module prefix imports the package, which registers it).
ENV_NAME = "RoverSlopeTraverse-v1"
ENV_ID = f"rover_env:{ENV_NAME}"

#: Control steps of the registered time limit: 60 s at the default control period of 0.1 s.
SLOPE_TRAVERSE_MAX_EPISODE_STEPS = 600

gymnasium.register(
    id=ENV_NAME,
    entry_point="rover_env.envs.slope_traverse:RoverSlopeTraverseEnv",
    vector_entry_point="rover_env.vector:RoverSlopeTraverseVectorEnv",
    max_episode_steps=SLOPE_TRAVERSE_MAX_EPISODE_STEPS,
)

#: The traverse task's registered name and id (rover_env.envs.traverse).
TRAVERSE_ENV_NAME = "RoverTraverse-v1"
TRAVERSE_ENV_ID = f"rover_env:{TRAVERSE_ENV_NAME}"

#: Control steps of the traverse's time limit: 150 s at 0.1 s (5 m at 0.05 m/s, with detours).
TRAVERSE_MAX_EPISODE_STEPS = 1500

gymnasium.register(
    id=TRAVERSE_ENV_NAME,
    entry_point="rover_env.envs.traverse:RoverTraverseEnv",
    vector_entry_point="rover_env.vector:RoverTraverseVectorEnv",
    max_episode_steps=TRAVERSE_MAX_EPISODE_STEPS,
)
