"""The slope-traverse environment: drive the four-wheel rover along the contour of a loose-soil
slope to a goal without sliding out of a corridor, tipping over or bogging down.

Three parts, data flowing one way (env -> task, env -> sim -> rover/terrain/terramechanics):

* the task (:mod:`rover_env.envs.task`): episode draw, reward, termination;
* the observation (:mod:`rover_env.envs.observation`): its table and the function filling it;
* this module: the Gymnasium plumbing (spaces, seeding, benchmark conditions, the control
  loop, ``info``, rendering, copies) and the simulator's lifecycle;
  :class:`rover_env.sim.RoverSim` owns the physics and knows nothing of the task.
"""

from __future__ import annotations

import inspect
import logging
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from ..action_scaling import PAPER_WHEEL_SPEED_RAD_S
from ..camera import CourseMarkings, chase_camera, point_gui_camera, render_rgb
from ..conditions import Condition, get_condition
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
from ..sim import RoverPose, RoverSim, WheelTelemetry, quat_to_matrix
from .observation import (
    OBSERVATION_INDEX,
    OBSERVATION_LAYOUT,
    BodyKinematics,
    observation_space,
    observe,
)
from .task import (  # noqa: F401 (MAX_CONDITION_DRAWS: importable from here as before)
    MAX_CONDITION_DRAWS,
    REWARD_NAMES,
    TERMINATION_REASONS,
    Episode,
    SlopeTraverseTask,
)

log = logging.getLogger(__name__)

__all__ = [
    "RoverSlopeTraverseEnv",
    "EnvConfig",
    "PAPER_WHEEL_SPEED_RAD_S",
    "DEFAULT_REWARD_WEIGHTS",
    "DEFAULT_SOIL_RANGES",
    "OBSERVATION_LAYOUT",
    "OBSERVATION_INDEX",
    "REWARD_NAMES",
    "TERMINATION_REASONS",
    "FAMILY_SHARED_SETTINGS",
    # the bounds of the arguments (defined, with the validation, in rover_env.config)
    "MIN_PHYSICS_DT_S",
    "MAX_CONTROL_PERIOD_S",
    "MAX_ARENA_M",
    "MAX_BOG_WINDOW_S",
    "MAX_REWARD_WEIGHT",
    "MAX_RENDER_PX",
]

#: EnvConfig attributes the families of one condition env must agree on: the simulation
#: (time step, numerical settings, wheel geometry), the control loop, the action mapping, the
#: renderer and the rover are built once per env, not per episode.
FAMILY_SHARED_SETTINGS: tuple[str, ...] = (
    "physics_dt_s", "control_period_s", "sim", "wheel", "action_scaling", "render_mode",
    "render_width", "render_height", "rover")


def display_available() -> bool:
    """Whether PyBullet's GUI can open: on Linux it needs an X display (``DISPLAY``)."""
    return not sys.platform.startswith("linux") or bool(os.environ.get("DISPLAY"))


class _StepState(NamedTuple):
    """What the env reads off the simulation once per control step (and at reset)."""

    pose: RoverPose
    #: The slope frame of the pose (RoverSim.slope_frame).
    frame: dict
    telemetry: WheelTelemetry
    body: BodyKinematics


def _from_config(name: str, doc: str | None = None) -> property:
    """A read-only env attribute that is the config field ``name``."""
    return property(lambda self: getattr(self._config, name),
                    doc=doc or f"``config.{name}`` (read-only).")


def _from_episode(name: str, doc: str) -> property:
    """A read-only env attribute that is the current episode's field ``name``."""
    return property(lambda self: getattr(self.task.episode, name), doc=doc)


def _family_configs(config: EnvConfig | None, condition: str | None,
                    kwargs: Mapping[str, Any]) -> tuple[Condition | None, tuple[EnvConfig, ...]]:
    """The condition (or None) and the config of each family (one without a condition)."""
    if condition is None:
        if config is None:
            return None, (EnvConfig.from_kwargs(**kwargs),)
        if kwargs:
            raise ValueError(
                f"RoverSlopeTraverseEnv takes either config= or keyword arguments, not "
                f"both (got config and {sorted(kwargs)}); for a variation of a config use "
                "config.with_kwargs(...) or dataclasses.replace(config, ...)"
            )
        if not isinstance(config, EnvConfig):
            raise ValueError(f"config={config!r} is invalid: must be an EnvConfig "
                             "(rover_env.config)")
        return None, (config,)
    if config is not None:
        raise ValueError(f"RoverSlopeTraverseEnv takes either config= or condition=, not both "
                         f"(got config and condition={condition!r}); keyword arguments beside "
                         "condition= override its families'")
    cond = get_condition(condition)
    configs = []
    for index, family in enumerate(cond.family_names):
        try:
            configs.append(EnvConfig.from_kwargs(**cond.family_kwargs(index, **kwargs)))
        except ValueError as e:
            raise ValueError(f"condition={cond.name!r}, family {family!r}: {e}") from e
    for name in FAMILY_SHARED_SETTINGS:
        values = [getattr(c, name) for c in configs]
        if any(v != values[0] for v in values[1:]):
            by_family = ", ".join(f"{f}: {v!r}" for f, v in zip(cond.family_names, values,
                                                                 strict=True))
            raise ValueError(
                f"condition={cond.name!r}: its families differ in {name} ({by_family}); the "
                f"families of one env must agree on {', '.join(FAMILY_SHARED_SETTINGS)}")
    return cond, tuple(configs)


class RoverSlopeTraverseEnv(gym.Env, EzPickle):
    r"""## Description

    A four-wheel, all-wheel-steered rocker rover (35 kg, 0.18 m wheels; the test bed of
    Ishigami, Miwa, Nagatani & Yoshida) stands on a uniform loose-soil slope and must traverse
    it along the contour line to a goal a few metres ahead. The wheel-soil forces come from a
    terramechanics model (sinkage, slip ratio and slip angle -> drawbar pull, side force,
    vertical force, resisting torque), so a rover driven straight along the contour slips and
    slides downhill (the paper's case A); the agent must steer and drive the wheels to
    compensate, holding its line without spending too much drive energy.

    Frames: the *slope frame* has x along the contour line (the traverse direction) and y uphill
    along the surface; the start is at slope-frame (0, 0), heading +x, downhill on the rover's
    right. The *body frame* is x forward, y left, z up (chassis).

    ## Action Space

    ``Box(-1, 1, (8,), float32)`` for the paper's rover (one steering angle per steering wheel,
    then one speed per wheel: ``ActionScaling.action_dim``), mapped by the env's :class:`~rover_env.action_scaling.
    ActionScaling` (``env.unwrapped.action_scaling``; agents use ``ActionScaling.from_env``).
    Out-of-range actions are clipped to [-1, 1]; non-finite or complex actions raise
    ``ValueError``. Wheel order everywhere: front-left (FL), front-right (FR), rear-left (RL),
    rear-right (RR).

    | Num | Action                              | Min | Max | -1 / 0 / +1 maps to                        | Unit  |
    |-----|-------------------------------------|-----|-----|--------------------------------------------|-------|
    | 0-3 | steering angle target FL, FR, RL, RR | -1  | 1   | -max / straight / +max (``max_steering_deg``, linear) | rad   |
    | 4-7 | wheel speed target FL, FR, RL, RR    | -1  | 1   | -max / nominal / +max (``max_wheel_speed_rad_s``, ``nominal_wheel_speed_rad_s``; linear on each side) | rad/s |

    The zero action drives straight ahead at the nominal wheel speed (default the paper's
    12 rpm = 1.2566 rad/s), so an untrained Gaussian policy moves instead of standing still;
    full reverse and full speed stay reachable. Positive steering turns a wheel to the left
    (towards uphill when heading +x); positive wheel speed rolls the rover forward. The steering motors
    are position servos (time constant 0.05 s, slew limit 1 rad/s), the wheel motors velocity
    servos with a torque limit of 10 N m (see :mod:`rover_env.rover`).

    ## Observation Space

    ``Box(low, high, (28,), float32)``. The layout is also in ``OBSERVATION_LAYOUT`` (name ->
    ``(start, stop)``) and ``OBSERVATION_INDEX`` (name -> slice); both, the space and this table
    come from one table of blocks, :data:`rover_env.envs.observation.OBSERVATION_TABLE` (the
    tests check the rows below against it).

    | Num   | Observation                                             | Min   | Max  | Unit  |
    |-------|---------------------------------------------------------|-------|------|-------|
    | 0-2   | gravity direction (unit vector) in the body frame x,y,z | -1    | 1    | -     |
    | 3-5   | chassis linear velocity in the body frame x, y, z       | -inf  | inf  | m/s   |
    | 6-8   | chassis angular velocity in the body frame x, y, z      | -inf  | inf  | rad/s |
    | 9-12  | steering joint angles FL, FR, RL, RR                    | -pi   | pi   | rad   |
    | 13-16 | wheel spin rates FL, FR, RL, RR                         | -inf  | inf  | rad/s |
    | 17-18 | goal position ahead of / to the left of the rover (body heading) | -inf | inf | m |
    | 19    | distance to the goal in the slope plane                 | 0     | inf  | m     |
    | 20-23 | slip ratio estimate FL, FR, RL, RR                      | -1    | 1    | -     |
    | 24-27 | slip angle estimate FL, FR, RL, RR                      | -pi/2 | pi/2 | rad   |

    The gravity direction and body rates are what an IMU gives; the goal comes from the
    rover's localization. Slip ratio and slip angle are the per-wheel slip states the soil
    model sees (relaxed versions of ``s = (r w - v_x) / max(r w, v_x)`` and
    ``beta = atan(v_y / |v_x|)``, equal to them in steady rolling; see :mod:`rover_env.sim`);
    a real rover estimates them by comparing wheel odometry (``r w``) with the wheel-centre
    velocity from visual odometry, so they are legitimate observations. All values are read at
    the end of the control period (the wheel values from its last physics step).

    The velocities, spin rates and the goal vector have no bound the env enforces (a rover
    sliding down a steep slope keeps speeding up; one driving away from the goal sees it
    recede), so their bounds are +-inf rather than a guess; Gymnasium's ``check_env`` warns
    about infinite bounds ("probably too high"), which is expected here. The training scripts
    scale the observation with VecNormalize's running statistics, not with the bounds, and a
    trained model stores this space: finite bounds would be a new env version.

    With ``sensing="ideal"`` (default) these are the simulator's exact values. ``"realistic"``
    and ``"strong"`` (:mod:`rover_env.sensing`) add what a real rover's estimates have: the body
    velocity and the slip estimates come from visual odometry, 0.3 s (strong: 0.6 s) late and
    noisy (velocity 0.005 m/s, slip ratio 0.05, slip angle 2 deg per sample; strong: twice
    that); gravity and body rates get IMU noise. All noise comes from ``np_random``. The exact
    values are in ``info`` (``velocity_body_m_s``, ``slip_ratio``, ``slip_angle_rad``).

    ## Rewards

    Per control step (``dt = control_period_s``), with slope-frame position (x, y), the goal's
    y ``y_g``, the drive energy ``E`` (motor work, sum of ``|tau w| dt`` over the physics steps)
    and the weights ``w`` (``reward_weights``, defaults in ``DEFAULT_REWARD_WEIGHTS``):

    - ``reward_progress    = w_progress * (x_t - x_{t-1})``  (``w_progress`` = 10 per m)
    - ``reward_cross_track = -w_cross_track * |y_t - y_g| * dt``  (1 per m s)
    - ``reward_energy      = -w_energy * (E_t - E_{t-1})``  (0.01 per J)
    - ``reward_success     = w_success`` if the goal is reached, else 0  (20)
    - ``reward_failure     = -w_failure`` on a failure termination, else 0  (20)

    ``reward = reward_progress + reward_cross_track + reward_energy + reward_success +
    reward_failure``; each term is in ``info`` under its name. For scale: at the paper's
    0.09 m/s the 3 m traverse earns 30 for progress and takes ~35 s, costing ~5 for energy and
    ~7 for a mean cross-track error of 0.2 m. Time-limit truncation carries no penalty.

    ## Starting State

    The rover is placed at slope-frame ``(0, 0)`` heading +x, its body aligned with the surface,
    wheels at the static sinkage of a quarter of its weight, at rest, steering at 0. The goal is
    at ``(goal_distance_m, y_g)`` with ``y_g = 0``. With ``randomize=True`` every reset draws
    (uniformly, from ``self.np_random``): the slope from ``slope_deg_range``, each soil field in
    ``soil_ranges`` as a factor on the nominal soil, the slip-sinkage coefficient ``n1`` from
    ``n1_range`` (if given), ``y_g`` from
    ``+-goal_offset_range_m``, and the start x, y from ``+-start_pose_noise[0]`` m and the yaw
    from ``+-start_pose_noise[1]`` deg, then (rough slopes) the undulation phase; slope and soil
    are redrawn until their traction margin is in ``traction_margin_range``
    (:class:`rover_env.envs.task.SlopeTraverseTask` owns this draw, the reward and the
    termination). With ``randomize=False`` (default) the condition is the fixed nominal one and
    the seed has no effect.

    ## Episode End

    ``terminated`` (checked after each control step, in this order; the reason is in
    ``info["termination_reason"]``):

    1. ``"tipped_over"``: |roll| or |pitch| relative to the surface > ``max_tilt_deg`` (45).
    2. ``"goal_reached"`` (success): x >= goal x while ``|y - y_g| <= goal_tolerance_m`` (0.2 m).
    3. ``"missed_goal"``: x >= goal x with ``|y - y_g| > goal_tolerance_m``.
    4. ``"slid_downhill"``: ``y < y_g - corridor_half_width_m`` (1.0 m);
       ``"left_corridor_uphill"``: ``y > y_g + corridor_half_width_m``.
    5. ``"bogged_down"``: once the rule is armed and ``bog_window_s`` (3 s) have passed, the mean
       speed of progress along x over the last ``bog_window_s`` is below ``bog_min_speed_m_s``
       (0.01 m/s), or the slip ratio averaged over the four wheels and that window exceeds
       ``bog_max_slip`` (0.9). (A rover that stops, drives backwards or digs in.) The rule is
       armed once the rover has made ``bog_arm_distance_m`` (0.05 m) of progress along x, or
       after ``bog_arm_time_s`` (10 s) whatever it does: a careful launch (steering first,
       creeping, backing up a little) is not ended, a rover that never gets going is
       (:class:`rover_env.envs.task.BogDownDetector`).

    All but ``"goal_reached"`` are failures (``reward_failure``). ``truncated`` only by the time
    limit: the registered ``max_episode_steps=600`` (60 s at the default 0.1 s control period;
    pass ``max_episode_steps`` to ``gym.make`` when changing ``control_period_s``). The
    environment itself never truncates.

    ## Arguments

    ``gym.make("rover_env:RoverSlopeTraverse-v1", **kwargs)``. Numbers may be Python or NumPy
    scalars (``np.float32`` included). Invalid values, and values outside the ranges below,
    raise ``ValueError`` naming the argument and the value. The ranges keep the env from
    hanging (``physics_dt_s``, ``control_period_s``), overflowing (``bog_window_s``, reward
    weights) or leaving its 100 m x 100 m ground (``goal_distance_m``,
    ``corridor_half_width_m``); the constants are ``MIN_PHYSICS_DT_S``, ``MAX_CONTROL_PERIOD_S``,
    ``MAX_ARENA_M``, ``MAX_BOG_WINDOW_S``, ``MAX_REWARD_WEIGHT`` and ``MAX_RENDER_PX``.

    The arguments can also come as a benchmark condition: ``gym.make(ENV_ID, condition="hard")``
    (``rover_env.ENV_ID``; the names are those of :data:`rover_env.conditions.CONDITIONS`:
    ``"nominal"``, ``"randomized"``, ``"hard"``, ``"held-out"``; another name is a
    ``ValueError`` listing them). The env then takes each family's keyword arguments; keyword
    arguments given beside ``condition`` override the family's, in every family
    (``condition="hard", physics_dt_s=1/120``). ``reset(seed=s)`` plays family
    ``condition.family_of_seed(s)`` (``s % n``), exactly the episode ``reset(seed=s)`` of an env
    made from ``condition.env_kwargs(s)``, whatever episodes the env played before; ``reset()``
    without a seed draws the family uniformly from ``np_random`` (after seeding it, before the
    episode's own draws; single-family conditions draw nothing). The families of one env must
    agree on what the simulation, spaces and control loop are built with (``physics_dt_s``,
    ``control_period_s``, ``sim_config``, the action scaling, the grousers and the render
    settings): otherwise ``ValueError``. ``env.unwrapped.condition`` is the
    :class:`~rover_env.conditions.Condition` (None without one), ``env.unwrapped.episode_family``
    and ``info["condition_family"]`` the name of the episode's family (None without a
    condition), and ``env.unwrapped.config`` that family's config (before the first reset: the
    first family's). ``condition=None`` (default) is the keyword arguments alone.

    The arguments can also come as one object: ``gym.make(..., config=EnvConfig(...))``
    (:class:`rover_env.config.EnvConfig`, also importable from this module), a frozen,
    hashable dataclass with one field per argument below (same name and default; ``sim`` is
    ``sim_config``), validated and normalized when it is built. Pass either ``config`` or
    keyword arguments: both is a ``ValueError``, and so are ``config`` and ``condition``. Variations: ``dataclasses.replace(cfg, ...)``
    or ``cfg.with_kwargs(...)``; ``cfg.to_kwargs()`` gives the keyword arguments back (for run
    configs; ``EnvConfig.from_kwargs(**cfg.to_kwargs()) == cfg``). The env's settings are
    ``env.unwrapped.config``; its attributes of the same names (``slope_deg``, ``soil``,
    ``goal_tolerance_m``, ``control_period_s``, ``sim_config``, ``action_scaling``, ...) are
    read-only views of it.

    | Parameter               | Type                      | Default                     | Description |
    |-------------------------|---------------------------|-----------------------------|-------------|
    | `condition`             | str or None               | None                        | A benchmark condition of `rover_env.conditions` (the others then override its families') |
    | `slope_deg`             | float                     | 10.0                        | Nominal slope inclination, [0, 60) deg |
    | `soil`                  | str or SoilParameters     | "ishigami_lunar_simulant"   | Nominal soil: a name in `SOIL_PRESETS` or parameters |
    | `randomize`             | bool                      | False                       | Draw slope, soil, goal offset and start pose at each reset |
    | `slope_deg_range`       | (float, float) or None    | (5.0, 20.0)                 | Slope range when randomizing (None: keep `slope_deg`) |
    | `soil_ranges`           | dict[str, (float, float)] or None | `DEFAULT_SOIL_RANGES` | Factor ranges on `SoilParameters` fields when randomizing (None or {}: keep `soil`) |
    | `n1_range`              | (float, float) or None    | None                        | Slip-sinkage coefficient `n1` drawn from this range when randomizing (absolute values, replaces the soil's; None: keep it) |
    | `slope_undulation_deg`  | float                     | 0.0                         | Rough slope: the local cross-slope inclination varies by +- this along the traverse, [0, 30) deg (`UndulatingSlopeTerrain`; phase drawn per episode when randomizing) |
    | `slope_undulation_wavelength_m` | float             | 1.5                         | Wavelength of that variation along x, > 0 m |
    | `grouser_height_m`      | float                     | 0.0                         | Paddle (grouser) height on every wheel, [0, 0.045] m (the paper's test bed: 0.01) |
    | `grouser_count`         | int                       | 0                           | Paddles per wheel (>= 1 when `grouser_height_m` > 0) |
    | `contact_model`         | str or ContactModel       | "paper"                     | Wheel-soil model: the paper's, or options beyond it (`ContactModel`; a name in `CONTACT_MODELS`, e.g. "calibrated_cmu", fitted to measured single-wheel trials) |
    | `deformable_terrain`    | bool                      | False                       | The soil keeps the wheels' ruts over the episode and the wheels behind feel them (multi-pass: `rover_env.deformable_terrain`); `info["rut_depth_m"]`, `env.unwrapped.rut_map()` |
    | `start_pose_noise`      | (float, float)            | (0.05, 5.0)                 | Start position half-range (m) and yaw half-range (deg) when randomizing |
    | `goal_offset_range_m`   | float                     | 0.5                         | Half-range of the goal's lateral (y) offset when randomizing (larger than the tolerance: reaching the goal takes steering to it) |
    | `goal_distance_m`       | float                     | 3.0                         | Goal x (along the contour), (0, 45] m |
    | `goal_tolerance_m`      | float                     | 0.2                         | Accepted \|y - y_g\| when crossing the goal x |
    | `corridor_half_width_m` | float                     | 1.0                         | Allowed \|y - y_g\| at any time, (0, 45] m |
    | `max_tilt_deg`          | float                     | 45.0                        | Roll/pitch (relative to the surface) counted as tipped over |
    | `bog_window_s`          | float                     | 3.0                         | Window of the bogged-down test, (0, 60] s (rounded to whole control periods, at least one) |
    | `bog_min_speed_m_s`     | float                     | 0.01                        | Minimum mean progress speed over the window |
    | `bog_arm_distance_m`    | float                     | 0.05                        | Progress along x that arms the bogged-down test, >= 0 |
    | `bog_arm_time_s`        | float                     | 10.0                        | Time after which the test is armed anyway, > 0 |
    | `bog_max_slip`          | float                     | 0.9                         | Maximum mean slip ratio over the window |
    | `control_period_s`      | float                     | 0.1                         | Action hold time, (0, 1] s; an integer multiple of `physics_dt_s` |
    | `sim_config`            | SimConfig or dict or None | None (SimConfig defaults)   | The simulation's numerical settings (`rover_env.sim.SimConfig`: slip relaxation, soil damping, rest speed, gravity, torque limit); its physics_dt_s must equal `physics_dt_s` |
    | `physics_dt_s`          | float                     | 1/120                       | Physics time step, [1e-4, 0.02] s |
    | `max_steering_deg`      | float                     | 45.0                        | Steering angle at action +-1, (0, 90] deg |
    | `max_wheel_speed_rad_s` | float                     | 2.5                         | Wheel speed at action +-1, (0, 3] rad/s |
    | `nominal_wheel_speed_rad_s` | float                 | 1.2566 (12 rpm)             | Wheel speed at action 0, [0, `max_wheel_speed_rad_s`) rad/s |
    | `sensing`               | str or SensorNoise        | "ideal"                     | Sensor noise and visual-odometry delay on the observation: "ideal", "realistic", "strong" (`SENSOR_PRESETS`) or a `SensorNoise` |
    | `traction_margin_range` | (float, float) or None    | None                        | When randomizing, redraw the slope and soil until `info["traction_margin"]` is in [low, high] (rejection sampling, at most 1000 draws) |
    | `reward_weights`        | dict[str, float] or None  | `DEFAULT_REWARD_WEIGHTS`    | Weights in [0, 1e6]; given keys override the defaults |
    | `render_mode`           | str or None               | None                        | None, "human" (PyBullet GUI; needs a display: without DISPLAY on Linux, RuntimeError, and the instance's `metadata["render_modes"]` leaves it out) or "rgb_array" (chase camera, headless: the slope, its grid, the corridor, the goal line and disc, the ruts; `rover_env.camera`) |
    | `render_width`          | int                       | 320                         | Width of "rgb_array" frames, [1, 4096] px |
    | `render_height`         | int                       | 240                         | Height of "rgb_array" frames, [1, 4096] px |
    | `rover`                 | str or RoverSpec          | "ishigami_4wheel"           | The rover: a name of `rover_env.rovers.ROVERS` or a `RoverSpec`; the action and the per-wheel observation blocks follow its wheels |

    ## Copies

    ``pickle``, ``copy.copy`` and ``copy.deepcopy`` give a new env built from the same
    arguments (``config.to_kwargs()``, or the condition name and its overriding keyword
    arguments, through ``gymnasium.utils.EzPickle``) and spec, with its own PyBullet client,
    before its first ``reset()``: a PyBullet client cannot be shared or serialized.

    ## Version History

    - v1: the dynamics changed since v0: the zero action drives straight at the nominal wheel
      speed (``nominal_wheel_speed_rad_s``, the paper's 12 rpm; in v0 action 0 was 0 rad/s),
      and each wheel gets the full wrench of the soil stresses (the lateral stresses' aligning
      and overturning moments and the resisting torque about the ground-plane lateral axis;
      the aligning moment faded at rest). Added
      ``condition=`` (the benchmark conditions of :mod:`rover_env.conditions` through the
      registry). The default physics step is 1/120 s (earlier 1/240 s; the
      paper's cases move by at most 0.18 mm / 0.004 deg, ``physics_dt_s=1/240`` gives the
      earlier step). The "rgb_array" frame draws the course (slope grid, corridor, goal line,
      ruts) with the camera's up the world's vertical; the dynamics are the same. Added
      ``contact_model=`` (the paper's wheel-soil model by default, its episodes unchanged).
    - v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, config: EnvConfig | None = None, *, condition: str | None = None,
                 **kwargs: Any) -> None:
        # (its signature, with the keyword arguments and their defaults, is set below the class)
        cond, configs = _family_configs(config, condition, kwargs)
        #: The benchmark condition (rover_env.conditions.Condition), or None.
        self.condition = cond
        self._family_names: tuple[str | None, ...] = (
            (None,) if cond is None else cond.family_names)
        #: One task (episode draw, reward, termination) and sensor model per family.
        self._tasks = tuple(SlopeTraverseTask(c) for c in configs)
        self._family_sensors = tuple(Sensors(c.sensing, c.control_period_s) for c in configs)
        self._select_family(0)
        super().__init__()
        # the arguments, so that a pickled or copied env is rebuilt with its own PyBullet client
        # (after super().__init__(), which reaches EzPickle.__init__ without them)
        constructor = (configs[0].to_kwargs() if cond is None
                       else {"condition": cond.name, **kwargs})
        EzPickle.__init__(self, **constructor)
        self._constructor_kwargs = constructor
        if self.render_mode == "human" and not display_available():
            raise RuntimeError(
                "render_mode='human' needs a display, but DISPLAY is not set (PyBullet's GUI "
                "would end the process); use render_mode='rgb_array', which renders headless, "
                "or run under a display server such as xvfb-run"
            )
        # the modes this env can open here: without a display "human" is not one of them, so
        # that tools trying every advertised mode (Gymnasium's check_env) run headless
        self.metadata = dict(
            self.metadata, render_fps=round(1.0 / self.control_period_s),
            render_modes=[m for m in self.metadata["render_modes"]
                          if m != "human" or display_available()])
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.action_scaling.action_dim,),
                                       dtype=np.float32)
        self.observation_space = observation_space(self.config.rover_spec)
        self.sim: RoverSim | None = None
        #: Each family's deformation grid (built at its first deformable episode).
        self._grids: dict[int, DeformationGrid] = {}
        self._family_index = 0
        #: The course drawn on the ground when rendering (visual-only bodies), else None.
        self._markings: CourseMarkings | None = None
        self._wall_time_s = 0.0

    def _select_family(self, index: int) -> None:
        """Make family ``index`` the current one: its config, task and sensors."""
        self._config = self._tasks[index].config
        self._family_index = index
        #: The episode's task (episode draw, reward, termination; rover_env.envs.task).
        self.task = self._tasks[index]
        #: The sensor model (noise and visual-odometry delay line; state of the episode).
        self.sensors = self._family_sensors[index]
        #: Name of the episode's family of ``condition`` (before the first reset: the first
        #: family's), or None without a condition.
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

    slope_deg = _from_config("slope_deg")
    soil = _from_config("soil", "The nominal soil (``config.soil``, SoilParameters).")
    soil_name = _from_config("soil_name", "The nominal soil's preset name, or None.")
    randomize = _from_config("randomize")
    slope_deg_range = _from_config("slope_deg_range")
    n1_range = _from_config("n1_range")
    slope_undulation_deg = _from_config("slope_undulation_deg")
    slope_undulation_wavelength_m = _from_config("slope_undulation_wavelength_m")
    goal_offset_range_m = _from_config("goal_offset_range_m")
    goal_distance_m = _from_config("goal_distance_m")
    goal_tolerance_m = _from_config("goal_tolerance_m")
    corridor_half_width_m = _from_config("corridor_half_width_m")
    max_tilt_deg = _from_config("max_tilt_deg")
    bog_window_s = _from_config("bog_window_s")
    bog_min_speed_m_s = _from_config("bog_min_speed_m_s")
    bog_arm_distance_m = _from_config("bog_arm_distance_m")
    bog_arm_time_s = _from_config("bog_arm_time_s")
    bog_max_slip = _from_config("bog_max_slip")
    control_period_s = _from_config("control_period_s")
    physics_dt_s = property(lambda self: self._config.sim.physics_dt_s,
                            doc="The physics step [s]: ``config.sim.physics_dt_s`` (read-only).")
    max_steering_deg = _from_config("max_steering_deg")
    max_wheel_speed_rad_s = _from_config("max_wheel_speed_rad_s")
    traction_margin_range = _from_config("traction_margin_range")
    reward_weights = _from_config("reward_weights", "All five reward weights (read-only mapping).")
    render_mode = _from_config("render_mode")
    render_width = _from_config("render_width")
    render_height = _from_config("render_height")
    sim_config = _from_config("sim", "The simulation's numerical settings (``config.sim``).")
    sensor_noise = _from_config("sensing", "The sensor noise (``config.sensing``, SensorNoise).")

    soil_ranges = _from_config("effective_soil_ranges",
                               "The soil factor ranges of randomized resets "
                               "(``config.effective_soil_ranges``).")

    @property
    def start_xy_noise_m(self) -> float:
        return self._config.start_pose_noise[0]

    @property
    def start_yaw_noise_deg(self) -> float:
        return self._config.start_pose_noise[1]

    # derived by the config once (cached there); the reset and step read them
    wheel = _from_config("wheel", "Wheel geometry of the soil model (rim and paddles).")
    action_scaling = _from_config(
        "action_scaling",
        "The action <-> command mapping, shared with the agents (ActionScaling.from_env).")
    physics_steps_per_control = _from_config("physics_steps_per_control",
                                             "Physics steps per control step.")
    bog_window_steps = _from_config("bog_window_steps",
                                    "Control steps of the bogged-down window.")

    @property
    def max_steering_rad(self) -> float:
        return self.action_scaling.max_steering_rad

    # the current episode (rover_env.envs.task.Episode; before the first reset, the nominal one)
    episode_slope_deg = _from_episode("slope_deg", "The episode's slope [deg].")
    episode_soil = _from_episode("soil", "The episode's soil (SoilParameters).")
    episode_traction_margin = _from_episode(
        "traction_margin", "Traction margin of the episode's slope and soil (rover_env.traction).")
    goal_x_m = _from_episode("goal_x_m", "The episode's goal x (slope frame) [m].")
    goal_y_m = _from_episode("goal_y_m", "The episode's goal y (slope frame) [m].")

    # ------------------------------------------------------------------ deformable terrain
    @property
    def rut_grid(self) -> DeformationGrid | None:
        """The current family's deformation grid (``deformable_terrain=True``), else None."""
        if not self._config.deformable_terrain:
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
        grid = self.rut_grid
        if grid is None:
            return np.zeros(grid_for_config(self._config).shape)
        return grid.rut_map()

    def rut_map_extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m] of :meth:`rut_map`'s outer cell edges, in the
        world's horizontal plane (x along the contour; y horizontal, the slope frame's y times
        cos(slope))."""
        grid = self.rut_grid
        return (grid or grid_for_config(self._config)).extent_m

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
        state = self._read_state()
        self.sensors.reset(state.body.velocity_body_m_s, state.telemetry.slip_ratio,
                           state.telemetry.slip_angle_rad)
        self.task.start_episode(episode, state.frame["x_m"], self.sim.energy_j)
        obs = self._observation(state)
        info = self._info(state, self.task.zero_reward_info(), None)
        if self.render_mode == "human":
            self._wall_time_s = time.perf_counter()
            self.render()
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold the action for one control period, then reward, check the end and observe."""
        self.begin_step(action)
        self.sim.step(self.physics_steps_per_control)
        return self.finish_step()

    def begin_step(self, action: np.ndarray) -> None:
        """The first half of :meth:`step`: check the action (clipped to [-1, 1]; ValueError
        unless ``action_scaling.action_dim`` finite real numbers) and set it as the motor commands. The loop that steps
        several envs' physics together (:class:`rover_env.vector.LockStep`) then runs
        ``physics_steps_per_control`` physics steps of this env's sim and calls
        :meth:`finish_step`."""
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        self.sim.set_commands(*self.action_scaling.commands(
            _checked_action(action, self.action_scaling.action_dim)))

    def finish_step(self) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The second half of :meth:`step`, once the control period's physics has run: read the
        state, reward, check the end, observe. :class:`rover_env.vector.LockStep` calls it for
        each env after stepping all their physics together, so a sub-env's step is this env's
        step."""
        state = self._read_state()
        reward, reward_info, reason = self.task.after_step(state.frame, self.sim.energy_j,
                                                           state.telemetry.slip_ratio)
        obs = self._observation(state)
        info = self._info(state, reward_info, reason)
        if self.render_mode == "human":
            self.render()
        return obs, reward, reason is not None, False, info

    def render(self) -> np.ndarray | None:
        """"rgb_array": an (H, W, 3) uint8 chase-camera frame (TinyRenderer, works headless) of
        the rover on the slope, the course drawn on it (:class:`rover_env.camera.
        CourseMarkings`: grid, corridor, goal line, ruts).
        "human": move the GUI camera behind the rover and pace the loop to real time."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        eye, target, up = self._camera()
        cid = self.sim.client_id
        if self._markings is not None and self.rut_grid is not None:
            self._markings.show_ruts(self.rut_map(), self.rut_map_extent())
        if self.render_mode == "human":
            point_gui_camera(cid, eye, target)
            now = time.perf_counter()
            delay = self.control_period_s - (now - self._wall_time_s)
            if delay > 0:
                time.sleep(delay)
            self._wall_time_s = time.perf_counter()
            return None
        return render_rgb(cid, eye, target, up, self.render_width, self.render_height)

    def close(self) -> None:
        """Disconnect the PyBullet client."""
        self._close_sim()
        super().close()

    # ------------------------------------------------------------------ internals
    def _place_rover(self, episode: Episode) -> None:
        """Give the sim the episode's terrain and soil (building the sim on the first reset)
        and put the rover at the episode's start, at rest."""
        if self.sim is None:
            self.sim = RoverSim(episode.terrain, episode.soil, self._config.sim,
                                gui=self.render_mode == "human", wheel=self.wheel,
                                contact_model=self._config.contact_model,
                                rover=self._config.rover_spec)
        else:
            # same PyBullet client (and GUI window), its world rebuilt: every episode is played
            # in the state of a fresh simulation (same seed, same trajectory, whatever the env
            # played before); the ground body is the mean plane, the wheels' soil contact reads
            # the terrain object
            self.sim.rebuild(episode.terrain)
        self.sim.soil = episode.soil  # RoverSim reads .soil at every physics step (and in reset)
        self.sim.deformation = self.rut_grid  # (cleared by sim.reset)
        # The slope frame's y is measured along the surface; the sim places the rover at world
        # (x, y) with y horizontal, hence the cosine.
        self.sim.reset(episode.start_x_m,
                       episode.start_y_m * math.cos(math.radians(episode.slope_deg)),
                       episode.start_yaw_rad)
        if self.render_mode is not None:
            # visual only, after the rover: the physics is that of every render mode
            self._markings = CourseMarkings(
                self.sim.client_id, self.sim.terrain, self.sim.terrain_id,
                start_x_m=episode.start_x_m,
                goal_x_m=episode.goal_x_m, goal_y_m=episode.goal_y_m,
                goal_tolerance_m=self.goal_tolerance_m,
                corridor_half_width_m=self.corridor_half_width_m)

    def _close_sim(self) -> None:
        if self.sim is not None:
            self.sim.close()
        self.sim = None
        self._markings = None

    def _read_state(self) -> _StepState:
        """Pose, slope frame, wheel telemetry and body-frame kinematics, each read (computed)
        once per control step and passed to the task, the observation and ``info``."""
        pose = self.sim.pose()
        return _StepState(pose, self.sim.slope_frame(pose), self.sim.telemetry,
                          BodyKinematics.of_pose(pose))

    def _observation(self, state: _StepState) -> np.ndarray:
        episode = self.task.episode
        return observe(self.np_random, self.sensors, state.body, state.frame, state.telemetry,
                       self.sim.rover.steering_angles_rad(), episode.goal_x_m, episode.goal_y_m)

    def _info(self, state: _StepState, reward_info: dict[str, float],
              reason: str | None) -> dict[str, Any]:
        frame, tel, episode = state.frame, state.telemetry, self.task.episode
        info: dict[str, Any] = {
            "x_m": frame["x_m"],
            "y_m": frame["y_m"],
            "yaw_rad": frame["yaw_rad"],
            "roll_rad": frame["roll_rad"],
            "pitch_rad": frame["pitch_rad"],
            "speed_m_s": frame["speed_m_s"],
            "time_s": self.sim.time_s,
            "velocity_body_m_s": state.body.velocity_body_m_s.copy(),
            "slip_ratio": tel.slip_ratio.copy(),
            "slip_angle_rad": tel.slip_angle_rad.copy(),
            "sinkage_m": tel.sinkage_m.copy(),
            "rut_depth_m": self.sim.rut_depth_m.copy(),
            "energy_j": self.sim.energy_j,
            "goal_x_m": episode.goal_x_m,
            "goal_y_m": episode.goal_y_m,
            "cross_track_error_m": abs(frame["y_m"] - episode.goal_y_m),
            "is_success": reason == "goal_reached",
            "termination_reason": reason,
            "soil": episode.soil,
            "slope_deg": episode.slope_deg,
            "traction_margin": episode.traction_margin,
            "goal_tolerance_m": self.goal_tolerance_m,
            "condition_family": self.episode_family,
        }
        info.update(reward_info)
        return info

    def _camera(self) -> tuple[Sequence[float], Sequence[float], Sequence[float]]:
        """Chase camera eye, target and up vector (world frame) behind and above the rover."""
        pose = self.sim.pose()
        heading = quat_to_matrix(pose.orientation_xyzw)[:, 0]
        return chase_camera(pose.position_m, heading, self.sim.terrain.surface_normal)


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
