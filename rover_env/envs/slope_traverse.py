"""The slope-traverse environment: drive a rover (the paper's four-wheeler by default) along the
contour of a loose-soil slope to a goal without sliding out of a corridor, tipping over or bogging down.

This module is the Gymnasium plumbing (spaces, seeding, the control loop, copies) and the
simulator's lifecycle. Data flows one way (env -> task, env -> sim -> rover/terrain/
terramechanics) to the parts beside it: the settings (:mod:`rover_env.config`, by section) and
the configs of a condition's families (:mod:`rover_env.envs.families`); the task
(:mod:`rover_env.envs.task`: episode draw, reward, termination); the observation and ``info``
(:mod:`rover_env.envs.observation`); the rendering (:mod:`rover_env.envs.rendering`).
:class:`rover_env.sim.RoverSim` owns the physics and knows nothing of the task.
"""

from __future__ import annotations

import inspect
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from ..action_scaling import PAPER_WHEEL_SPEED_RAD_S, ActionScaling
from ..config import (
    DEFAULT_REWARD_WEIGHTS,
    DEFAULT_SOIL_RANGES,
    MAX_ARENA_M,
    MAX_BOG_WINDOW_S,
    MAX_CONTROL_PERIOD_S,
    MAX_RENDER_PX,
    MAX_REWARD_WEIGHT,
    MIN_PHYSICS_DT_S,
    EnvConfig,
)
from ..deformable_terrain import DeformationGrid, grid_for_config
from ..sensing import Sensors
from ..sim import RoverSim
from .families import FAMILY_SHARED_SETTINGS, family_configs
from .observation import (
    OBSERVATION_INDEX,
    OBSERVATION_LAYOUT,
    StepState,
    observation_space,
    observe,
    step_info,
)
from .rendering import EnvRenderer, display_available
from .task import (  # noqa: F401 (MAX_CONDITION_DRAWS: re-exported)
    MAX_CONDITION_DRAWS,
    REWARD_NAMES,
    TERMINATION_REASONS,
    Episode,
    SlopeTraverseTask,
)

__all__ = [
    "RoverSlopeTraverseEnv", "EnvConfig", "PAPER_WHEEL_SPEED_RAD_S", "DEFAULT_REWARD_WEIGHTS",
    "DEFAULT_SOIL_RANGES", "OBSERVATION_LAYOUT", "OBSERVATION_INDEX", "REWARD_NAMES",
    "TERMINATION_REASONS", "FAMILY_SHARED_SETTINGS",
    # the bounds of the arguments (defined, with the validation, in rover_env.config)
    "MIN_PHYSICS_DT_S", "MAX_CONTROL_PERIOD_S", "MAX_ARENA_M", "MAX_BOG_WINDOW_S",
    "MAX_REWARD_WEIGHT", "MAX_RENDER_PX",
]


class RoverSlopeTraverseEnv(gym.Env, EzPickle):
    r"""## Description

    A four-wheel, all-wheel-steered rocker rover (35 kg, 0.18 m wheels; the test bed of
    Ishigami, Miwa, Nagatani & Yoshida) stands on a uniform loose-soil slope and must traverse
    it along the contour line to a goal a few metres ahead. The wheel-soil forces come from a
    terramechanics model (sinkage, slip ratio and slip angle -> drawbar pull, side force,
    vertical force, resisting torque), so a rover driven straight along the contour slips and
    slides downhill (the paper's case A); the agent must steer and drive the wheels to
    compensate, holding its line without spending too much drive energy. ``rover=`` picks
    another rover of :data:`rover_env.rovers.ROVERS` (``"rocker_bogie_6wheel"``: a six-wheel
    rocker-bogie, corners steered); the action and observation follow its wheels.

    Frames: the *slope frame* has x along the contour line (the traverse direction) and y uphill
    along the surface; the start is at slope-frame (0, 0), heading +x, downhill on the right.
    The *body frame* is x forward, y left, z up (chassis).

    ## Action Space

    ``Box(-1, 1, (8,), float32)`` for the paper's rover (one steering angle per steering wheel,
    then one speed per wheel: ``ActionScaling.action_dim``), mapped by the env's
    :class:`~rover_env.action_scaling.ActionScaling` (``env.unwrapped.action_scaling``, the
    config's ``rover.action_scaling``; agents use ``ActionScaling.from_env``). Out-of-range
    actions are clipped to [-1, 1]; non-finite or complex actions raise ``ValueError``. Wheel
    order everywhere: the spec's, for the paper's rover front-left (FL), front-right (FR),
    rear-left (RL), rear-right (RR); the six-wheeler's ``(10,)``: 4 corner steering angles, then
    6 wheel speeds (FL, FR, middle-left, middle-right, RL, RR).

    | Num | Action                              | Min | Max | -1 / 0 / +1 maps to                        | Unit  |
    |-----|-------------------------------------|-----|-----|--------------------------------------------|-------|
    | 0-3 | steering angle target FL, FR, RL, RR | -1  | 1   | -max / straight / +max (``max_steering_deg``, linear) | rad   |
    | 4-7 | wheel speed target FL, FR, RL, RR    | -1  | 1   | -max / nominal / +max (``max_wheel_speed_rad_s``, ``nominal_wheel_speed_rad_s``; linear on each side) | rad/s |

    The zero action drives straight ahead at the nominal wheel speed (default 12 rpm), so an
    untrained Gaussian policy moves instead of standing still; full reverse and full speed stay
    reachable. Positive steering turns a wheel to the left
    (towards uphill when heading +x); positive wheel speed rolls the rover forward. The steering
    motors are position servos (time constant 0.05 s, slew limit 1 rad/s), the wheel motors
    velocity servos with a torque limit of 10 N m (:mod:`rover_env.rover`).

    ## Observation Space

    ``Box(low, high, (28,), float32)`` for the paper's rover, ``(34,)`` for the six-wheeler:
    gravity and velocities in the body frame, steering angles, wheel speeds, the goal in the
    rover's frame, per-wheel slip ratio and slip angle (then an optional ``height_scan``); the
    table is the Observation Space of :mod:`rover_env.envs.observation`, which builds it.

    ## Rewards, Starting State, Episode End

    Decided by the task, :mod:`rover_env.envs.task` (its docstring has the formulas and rules):
    the reward is the sum of five terms, each in ``info`` under its name (``reward_progress``,
    ``reward_cross_track``, ``reward_energy``, ``reward_success``, ``reward_failure``); a reset
    places the rover at slope-frame (0, 0) heading +x, drawing slope, soil, goal offset and
    start pose with ``randomize=True``; ``terminated`` on ``"goal_reached"``, ``"missed_goal"``,
    ``"slid_downhill"``, ``"left_corridor_uphill"``, ``"tipped_over"`` or ``"bogged_down"``
    (``info["termination_reason"]``). ``truncated`` only by the time limit: the registered
    ``max_episode_steps=600`` (60 s at the default 0.1 s control period; pass
    ``max_episode_steps`` to ``gym.make`` when changing ``control_period_s``). The environment
    itself never truncates.

    ## Arguments

    | Parameter   | Type              | Default | Description |
    |-------------|-------------------|---------|-------------|
    | `config`    | EnvConfig or None | None    | The settings as one frozen `rover_env.config.EnvConfig` |
    | `condition` | str or None       | None    | A benchmark condition of `rover_env.conditions` (the others then override its families') |
    | `**kwargs`  |                   |         | The settings as keywords: the Arguments of `rover_env.config`, by section (`EnvConfig.kwarg_names()`) |

    Keyword arguments and ``config`` are the same settings (``EnvConfig.from_kwargs(**kwargs)``,
    ``cfg.to_kwargs()``); ``config`` beside either of the others is a ``ValueError``. Settings:
    ``env.unwrapped.config``, by section (``config.terrain.slope_deg``, ...). With a
    ``condition`` (:mod:`rover_env.envs.families`), ``reset(seed=s)`` plays exactly the episode
    ``reset(seed=s)`` of an env made from ``condition.env_kwargs(s)``, whatever the env played
    before; ``env.unwrapped.condition`` is the :class:`~rover_env.conditions.Condition` (else
    None), ``env.unwrapped.episode_family`` and ``info["condition_family"]`` the episode's
    family, ``env.unwrapped.config`` its config.

    ## Copies

    ``pickle``, ``copy.copy`` and ``copy.deepcopy`` give a new env of the same arguments
    (``config.to_kwargs()`` or the condition and its overrides, by ``gymnasium.utils.EzPickle``)
    and spec, with its own PyBullet client, before its first ``reset()``.

    ## Version History

    - v1: the dynamics changed since v0: the zero action drives straight at the nominal wheel
      speed (``nominal_wheel_speed_rad_s``, the paper's 12 rpm; in v0 action 0 was 0 rad/s),
      and each wheel gets the full wrench of the soil stresses (the lateral stresses' aligning
      and overturning moments and the resisting torque about the ground-plane lateral axis;
      the aligning moment faded at rest). Added ``condition=`` (the benchmark conditions of
      :mod:`rover_env.conditions`). The default physics step is 1/120 s (earlier 1/240 s; the
      paper's cases move by at most 0.18 mm / 0.004 deg). The "rgb_array" frame draws the
      course (slope grid, corridor, goal line, ruts). Added ``contact_model=``, ``rover=``,
      ``height_map=``, ``soil_map=`` and ``height_scan=``, each off by default (the default
      episodes unchanged).
    - v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}
    #: The task of each family's config (episode draw, reward, termination).
    task_class: type[SlopeTraverseTask] = SlopeTraverseTask

    def __init__(self, config: EnvConfig | None = None, *, condition: str | None = None,
                 **kwargs: Any) -> None:
        # (its signature, with the keyword arguments and their defaults, is set below the class)
        cond, configs = family_configs(config, condition, kwargs)
        #: The benchmark condition (rover_env.conditions.Condition), or None.
        self.condition = cond
        self._family_names: tuple = (None,) if cond is None else cond.family_names
        #: Each family's task and sensor model.
        self._tasks = tuple(self.task_class(c) for c in configs)
        self._family_sensors = tuple(Sensors(c.sensing.noise, c.task.control_period_s)
                                     for c in configs)
        self._select_family(0)
        super().__init__()
        #: Gymnasium's render mode (``config.render.mode``, one for all families).
        self.render_mode = self.config.render.mode
        #: The action <-> command mapping, shared with the agents (``ActionScaling.from_env``).
        self.action_scaling: ActionScaling = self.config.rover.action_scaling
        # what a pickled or copied env is rebuilt from (after super().__init__(): EzPickle's)
        constructor = (configs[0].to_kwargs() if cond is None
                       else {"condition": cond.name, **kwargs})
        EzPickle.__init__(self, **constructor)
        self._constructor_kwargs = constructor
        self._renderer = EnvRenderer(self.config.render, self.config.task.control_period_s)
        # "human" only with a display, so that check_env (which tries every mode) runs headless
        self.metadata = dict(
            self.metadata, render_fps=round(1.0 / self.config.task.control_period_s),
            render_modes=[m for m in self.metadata["render_modes"]
                          if m != "human" or display_available()])
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.action_scaling.action_dim,),
                                       dtype=np.float32)
        self.observation_space = observation_space(self.config.rover.spec,
                                                   self.config.sensing.height_scan)
        self.sim: RoverSim | None = None
        #: Each family's deformation grid (built at its first deformable episode).
        self._grids: dict[int, DeformationGrid] = {}

    def _select_family(self, index: int) -> None:
        """Make family ``index`` the current one: its config, task and sensors."""
        self._config = self._tasks[index].config
        self._family_index = index
        #: The episode's task (episode draw, reward, termination; rover_env.envs.task).
        self.task = self._tasks[index]
        #: The sensor model (noise and visual-odometry delay line; state of the episode).
        self.sensors = self._family_sensors[index]
        #: Name of the episode's family of ``condition`` (first family's before a reset) or None.
        self.episode_family = self._family_names[index]

    # ------------------------------------------------------------------ copies
    def __getstate__(self) -> dict[str, Any]:
        """The constructor arguments (EzPickle) and the spec ``gym.make`` gave the env."""
        return {**EzPickle.__getstate__(self), "spec": self.spec}

    def __setstate__(self, state: dict[str, Any]) -> None:
        """A new env from the constructor arguments, with its own PyBullet client."""
        EzPickle.__setstate__(self, state)
        self.spec = state["spec"]

    @property
    def constructor_kwargs(self) -> dict[str, Any]:
        """The keyword arguments a copy of this env is built from (``config.to_kwargs()``, or
        ``condition=`` and its overriding arguments), a new dict: what a planner passes to
        build clones that play the env's episodes."""
        return dict(self._constructor_kwargs)

    # ------------------------------------------------------------------ settings (read-only)
    @property
    def config(self) -> EnvConfig:
        """The validated, frozen settings of the current family (:class:`rover_env.config.
        EnvConfig`; the env's only one without a condition)."""
        return self._config

    # ------------------------------------------------------------------ deformable terrain
    @property
    def rut_grid(self) -> DeformationGrid | None:
        """The current family's deformation grid (``deformable_terrain=True``), else None."""
        if not self._config.terrain.deformable:
            return None
        grid = self._grids.get(self._family_index)
        if grid is None:
            grid = self._grids[self._family_index] = grid_for_config(self._config)
        return grid

    def rut_map(self) -> np.ndarray:
        """The plastic sinkage [m] of the terrain's cells, a 2-D array (rows along world y,
        columns along x; :meth:`rut_map_extent` gives its edges): the ruts the wheels left in
        this episode, all zeros after ``reset()``. With ``deformable_terrain=False`` the soil
        remembers no pass: zeros of the shape the grid would have (so that tools reading the map
        work on both)."""
        return (self.rut_grid or grid_for_config(self._config)).rut_map()

    def rut_map_extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m] of :meth:`rut_map`'s outer cell edges, in the
        world's horizontal plane (x along the contour; y horizontal, the slope frame's y times
        cos(slope))."""
        return (self.rut_grid or grid_for_config(self._config)).extent_m

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: pick the condition's family (``family_of_seed(seed)``; without a
        seed one draw ``np_random.integers(n_families)``, multi-family conditions only), draw
        the episode (if randomizing), place the rover, return the first observation and info."""
        super().reset(seed=seed)
        if len(self._tasks) > 1:
            self._select_family(self.condition.family_of_seed(seed) if seed is not None
                                else int(self.np_random.integers(len(self._tasks))))
        episode = self.task.draw_episode(self.np_random)
        self._place_rover(episode)
        state = StepState.read(self.sim)
        self.sensors.reset(state.body.velocity_body_m_s, state.telemetry.slip_ratio,
                           state.telemetry.slip_angle_rad)
        self.task.start_episode(episode, state.frame["x_m"], self.sim.energy_j)
        obs = self._observation(state)
        info = self._info(state, self.task.zero_reward_info(), None)
        if self.render_mode == "human":
            self._renderer.start_clock()
            self.render()
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold the action for one control period, then reward, check the end and observe."""
        self.begin_step(action)
        self.sim.step(self._config.physics_steps_per_control)
        return self.finish_step()

    def begin_step(self, action: np.ndarray) -> None:
        """The first half of :meth:`step`: check the action (clipped to [-1, 1]; ValueError
        unless ``action_scaling.action_dim`` finite real numbers) and set it as the motor
        commands. The loop that steps several envs' physics together
        (:class:`rover_env.vector.LockStep`) then runs ``config.physics_steps_per_control``
        physics steps of this env's sim and calls :meth:`finish_step`."""
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        self.sim.set_commands(*self.action_scaling.commands(
            _checked_action(action, self.action_scaling.action_dim)))

    def finish_step(self) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The second half of :meth:`step`, once the control period's physics has run: read the
        state, reward, check the end, observe. :class:`rover_env.vector.LockStep` calls it for
        each env after stepping all their physics together, so a sub-env's step is this env's
        step."""
        state = StepState.read(self.sim)
        reward, reward_info, reason = self.task.after_step(state.frame, self.sim.energy_j,
                                                           state.telemetry.slip_ratio)
        obs = self._observation(state)
        info = self._info(state, reward_info, reason)
        if self._renderer.after_step(self.sim):  # the trail extended; True in "human" mode
            self.render()
        return obs, reward, reason is not None, False, info

    def render(self) -> np.ndarray | None:
        """"rgb_array": an (H, W, 3) uint8 chase-camera frame (TinyRenderer, works headless):
        the rover, the course on the ground and the trail of the path driven (
        :mod:`rover_env.envs.rendering`). "human": move the GUI camera behind the rover and
        pace the loop to real time."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        grid = self.rut_grid
        return self._renderer.frame(self.sim, None if grid is None
                                    else (grid.rut_map(), grid.extent_m))

    def close(self) -> None:
        """Disconnect the PyBullet client."""
        if self.sim is not None:
            self.sim.close()
        self.sim = None
        self._renderer.forget_course()
        super().close()

    # ------------------------------------------------------------------ internals
    def _place_rover(self, episode: Episode) -> None:
        """Give the sim the episode's terrain and soil (building the sim on the first reset)
        and put the rover at the episode's start, at rest."""
        if self.sim is None:
            self.sim = RoverSim(episode.terrain, episode.soil, self._config.sim,
                                gui=self.render_mode == "human", wheel=self._config.rover.wheel,
                                contact_model=self._config.soil.contact_model,
                                rover=self._config.rover.spec)
        else:
            # same PyBullet client (and GUI window), its world rebuilt: every episode starts
            # from a fresh simulation (same seed, same trajectory, whatever ran before)
            self.sim.rebuild(episode.terrain)
        self.sim.soil = episode.soil  # RoverSim reads .soil at every physics step (and in reset)
        self.sim.soil_map = episode.soil_map  # with a map, the soil under each wheel instead
        self.sim.deformation = self.rut_grid  # (cleared by sim.reset)
        # the slope frame's y is along the surface, the sim's world y horizontal: the cosine
        self.sim.reset(episode.start_x_m,
                       episode.start_y_m * math.cos(math.radians(episode.slope_deg)),
                       episode.start_yaw_rad)
        self._renderer.draw_course(self.sim, episode, self._config.task)

    def _info(self, state: StepState, reward_info: dict[str, float], reason: str | None) -> dict:
        return step_info(state, self.sim, self.task.episode, reward_info, reason,
                         self._config.task.goal_tolerance_m, self.episode_family,
                         self.task.cross_track_error_m(state.frame))

    def _observation(self, state: StepState) -> np.ndarray:
        episode = self.task.episode
        scan = self._config.sensing.height_scan
        return observe(self.np_random, self.sensors, state.body, state.frame, state.telemetry,
                       self.sim.rover.steering_angles_rad(), episode.goal_x_m, episode.goal_y_m,
                       scan and (scan, self.sim.terrain, state.pose.position_m))


def _checked_action(action: np.ndarray, size: int) -> np.ndarray:
    """The action as float64, clipped to [-1, 1]; ValueError unless ``size`` finite real
    numbers."""
    a = np.asarray(action)
    if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"action must be real numbers, got dtype {a.dtype} ({action!r})")
    a = a.astype(np.float64)
    if a.shape != (size,):
        raise ValueError(f"action must have shape ({size},), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite, got {action!r}")
    return np.clip(a, -1.0, 1.0)


# The env's arguments, with their defaults, for inspect.signature and help().
RoverSlopeTraverseEnv.__init__.__signature__ = inspect.Signature([
    inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD),
    inspect.Parameter("config", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None,
                      annotation="EnvConfig | None"),
    inspect.Parameter("condition", inspect.Parameter.KEYWORD_ONLY, default=None,
                      annotation="str | None"),
    *EnvConfig.signature_parameters(),
], return_annotation=None)
