"""One validated, frozen configuration of ``RoverSlopeTraverse-v1``: :class:`EnvConfig`, made of
sections.

The env's keyword arguments stay flat (``gym.make(ENV_ID, slope_deg=15.0)``); the config groups
them into seven frozen sections, each a small dataclass that validates and normalizes its own
fields in its ``__post_init__`` (a bad value is a ``ValueError`` naming the ``gym.make`` keyword
and quoting the value):

| section   | class                  | what it holds: the ``gym.make`` keywords (the field, where its name differs) |
|-----------|------------------------|-----------------------------------------------------------------------|
| `rover`   | :class:`RoverConfig`   | the rover and what it drives with: ``rover`` (``spec``), the action's limits ``max_steering_deg``, ``max_wheel_speed_rad_s``, ``nominal_wheel_speed_rad_s``, the paddles on its wheels ``grouser_height_m``, ``grouser_count`` |
| `terrain` | :class:`TerrainConfig` | the ground's shape and memory: ``slope_deg``, ``slope_deg_range``, ``slope_undulation_deg``, ``slope_undulation_wavelength_m``, ``deformable_terrain`` (``deformable``), ``height_map`` |
| `soil`    | :class:`SoilConfig`    | the soil and the wheel-soil model: ``soil`` (``nominal``), ``soil_ranges`` (``ranges``), ``n1_range``, ``contact_model``, ``soil_map`` |
| `task`    | :class:`TaskConfig`    | the episode: ``randomize``, ``start_pose_noise``, ``goal_offset_range_m``, ``goal_distance_m``, ``goal_tolerance_m``, ``corridor_half_width_m``, ``max_tilt_deg``, the ``bog_*`` rule, ``control_period_s``, ``traction_margin_range``, ``reward_weights`` |
| `sensing` | :class:`SensingConfig` | the sensor noise and the height scan: ``sensing`` (``noise``), ``height_scan`` |
| `sim`     | :class:`~rover_env.sim.SimConfig` | the simulation's numerical settings (by default the rover's, ``SimConfig.for_rover``): ``physics_dt_s`` (``sim.physics_dt_s``, stored there only) and ``sim_config`` (its other fields) |
| `render`  | :class:`RenderConfig`  | ``render_mode`` (``mode``), ``render_width`` (``width``), ``render_height`` (``height``) |

A section field's ``gym.make`` keyword is its name unless the field says otherwise (field
metadata ``"keyword"``, where the keyword would repeat the section: ``soil.nominal`` rather than
``soil.soil``); :meth:`EnvConfig.keyword_paths` lists where each keyword lives. What no section
can check alone, :meth:`EnvConfig.__post_init__` checks on the composed sections: the soil (and,
randomizing, every soil of its ranges) carries the rover at the sim's gravity and is soft enough
for a stable physics step; the control period is a whole number of physics steps; the steepest
slope an episode can have plus the undulation stays below the terrain's limit (the top of the
slope range only when the task randomizes); the deformation grid fits the task's arena. ::

    from rover_env.config import EnvConfig, TerrainConfig, TaskConfig

    cfg = EnvConfig.from_kwargs(slope_deg=15.0, randomize=True, sensing="realistic")
    cfg.terrain.slope_deg, cfg.task.randomize, cfg.sim.physics_dt_s      # read by section
    env = gym.make("rover_env:RoverSlopeTraverse-v1", config=cfg)
    steep = cfg.with_kwargs(slope_deg=20.0)               # gym.make keywords, validated again
    steep == dataclasses.replace(cfg, terrain=dataclasses.replace(cfg.terrain, slope_deg=20.0))
    EnvConfig(terrain=TerrainConfig(slope_deg=15.0), task=TaskConfig(randomize=True))
    cfg == EnvConfig.from_kwargs(**cfg.to_kwargs())        # True: gym.make kwargs and back

Normalized values (what the fields hold after ``__post_init__``):

* numbers are Python ``float`` (``grouser_count``, ``render.width``, ``render.height``: ``int``;
  ``randomize``, ``deformable``: ``bool``), so NumPy scalars are accepted and give equal configs;
* pairs (``slope_deg_range``, ``n1_range``, ``start_pose_noise``, ``traction_margin_range``)
  are tuples of floats;
* ``rover.spec`` is the :class:`~rover_env.rovers.RoverSpec` (a name is resolved through
  ``ROVERS``); ``to_kwargs`` gives the name of a built-in spec;
* ``soil.nominal`` is the :class:`~rover_env.terramechanics.SoilParameters`; a preset name is
  resolved through ``SOIL_PRESETS`` and remembered in ``soil.name`` (None for parameters given
  directly). ``sensing.noise`` likewise is the :class:`~rover_env.sensing.SensorNoise`, a preset
  name remembered in ``sensing.name``, and ``soil.contact_model`` the
  :class:`~rover_env.terramechanics.contact_model.ContactModel`, a name in
  ``soil.contact_model_name``. The names are labels (``compare=False``): ``soil="x"`` and
  ``soil=SOIL_PRESETS["x"]`` give equal configs; ``to_kwargs`` gives the name when there is one
  (``dataclasses.replace`` keeps a name while it still names the value);
* mappings (``soil.ranges``, ``task.reward_weights``) are :class:`FrozenMapping`: read-only,
  ordered (the order of the soil ranges is the order of the random draws) and hashable.
  ``reward_weights`` holds all five weights (the defaults merged with the given ones);
  ``soil.ranges`` stays None when not given (it means ``DEFAULT_SOIL_RANGES``, which are only
  checked against the soil's physical bounds when randomizing: ``soil.effective_ranges``).

The config and its sections are immutable (assigning a field raises
``dataclasses.FrozenInstanceError``), hashable and picklable, so a config can key a cache or a
set of runs.

## Arguments

``gym.make("rover_env:RoverSlopeTraverse-v1", **kwargs)`` (and :meth:`EnvConfig.from_kwargs`),
by section. Numbers may be Python or NumPy scalars (``np.float32`` included). Invalid values,
and values outside the ranges below, raise ``ValueError`` naming the argument and the value. The
ranges keep the env from hanging (``physics_dt_s``, ``control_period_s``), overflowing
(``bog_window_s``, reward weights) or leaving its 100 m x 100 m ground (``goal_distance_m``,
``corridor_half_width_m``); the constants are ``MIN_PHYSICS_DT_S``, ``MAX_CONTROL_PERIOD_S``,
``MAX_ARENA_M``, ``MAX_BOG_WINDOW_S``, ``MAX_REWARD_WEIGHT`` and ``MAX_RENDER_PX``
(:mod:`rover_env.envs.slope_traverse` re-exports them). The env's own arguments beside these
(``config``, ``condition``) are in its docstring.

### rover

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `rover`                 | str or RoverSpec          | "ishigami_4wheel"           | The rover: a name of `rover_env.rovers.ROVERS` or a `RoverSpec`; the action and the per-wheel observation blocks follow its wheels |
| `max_steering_deg`      | float                     | 45.0                        | Steering angle at action +-1, (0, 90] deg |
| `max_wheel_speed_rad_s` | float                     | 2.5                         | Wheel speed at action +-1, (0, 3] rad/s |
| `nominal_wheel_speed_rad_s` | float                 | 1.2566 (12 rpm)             | Wheel speed at action 0, [0, `max_wheel_speed_rad_s`) rad/s |
| `grouser_height_m`      | float                     | 0.0                         | Paddle (grouser) height on every wheel, [0, 0.045] m (the paper's test bed: 0.01) |
| `grouser_count`         | int                       | 0                           | Paddles per wheel (>= 1 when `grouser_height_m` > 0) |

### terrain

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `slope_deg`             | float                     | 10.0                        | Nominal slope inclination, [0, 60) deg |
| `slope_deg_range`       | (float, float) or None    | (5.0, 20.0)                 | Slope range when randomizing (None: keep `slope_deg`) |
| `slope_undulation_deg`  | float                     | 0.0                         | Rough slope: the local cross-slope inclination varies by +- this along the traverse, [0, 30) deg (`UndulatingSlopeTerrain`; phase drawn per episode when randomizing) |
| `slope_undulation_wavelength_m` | float             | 1.5                         | Wavelength of that variation along x, > 0 m |
| `deformable_terrain`    | bool                      | False                       | The soil keeps the wheels' ruts over the episode and the wheels behind feel them (multi-pass: `rover_env.deformable_terrain`); `info["rut_depth_m"]`, `env.unwrapped.rut_map()` |
| `height_map`            | str, HeightMapTerrain, TerrainRecipe or None | None         | The ground as a height map: a fixed `rover_env.height_map.HeightMapTerrain` (an array, `.npy` or 16-bit PNG; its own slope along y), or a `rover_env.terrain_generators.TerrainRecipe` (craters, dunes, rocks on the episode's slope, drawn per reset from the env's generator) or its name in `TERRAIN_RECIPES` ("cratered", "dunes", "rocky", "mixed"); the map must hold the course; None: the plane slope |

### soil

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `soil`                  | str or SoilParameters     | "ishigami_lunar_simulant"   | Nominal soil: a name in `SOIL_PRESETS` or parameters |
| `soil_ranges`           | dict[str, (float, float)] or None | `DEFAULT_SOIL_RANGES` | Factor ranges on `SoilParameters` fields when randomizing (None or {}: keep `soil`) |
| `n1_range`              | (float, float) or None    | None                        | Slip-sinkage coefficient `n1` drawn from this range when randomizing (absolute values, replaces the soil's; None: keep it) |
| `contact_model`         | str or ContactModel       | "paper"                     | Wheel-soil model: the paper's, or options beyond it (`ContactModel`; a name in `CONTACT_MODELS`, e.g. "calibrated_cmu", fitted to measured single-wheel trials) |
| `soil_map`              | str, SoilMap, SoilMapRecipe or None | None                  | Which soil lies where: a fixed `rover_env.soil_map.SoilMap` (a soil index per node of a grid), a `SoilMapRecipe` (drift patches in a crust, drawn per reset) or its name in `SOIL_MAP_RECIPES` ("drifts"); each wheel takes the soil of the node nearest to it at every physics step, `soil` then sets only the start's static sinkage and the traction margin; every soil of the map must carry the rover; None: `soil` everywhere |

### task

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `randomize`             | bool                      | False                       | Draw slope, soil, goal offset and start pose at each reset |
| `start_pose_noise`      | (float, float)            | (0.05, 5.0)                 | Start position half-range (m) and yaw half-range (deg) when randomizing |
| `goal_offset_range_m`   | float                     | 0.5                         | Half-range of the goal's lateral (y) offset when randomizing (larger than the tolerance: reaching the goal takes steering to it) |
| `goal_distance_m`       | float                     | 3.0                         | Goal x (along the contour), (0, 45] m |
| `goal_tolerance_m`      | float                     | 0.2                         | Accepted \\|y - y_g\\| when crossing the goal x |
| `corridor_half_width_m` | float                     | 1.0                         | Allowed \\|y - y_g\\| at any time, (0, 45] m |
| `max_tilt_deg`          | float                     | 45.0                        | Roll/pitch (relative to the surface) counted as tipped over |
| `bog_window_s`          | float                     | 3.0                         | Window of the bogged-down test, (0, 60] s (rounded to whole control periods, at least one) |
| `bog_min_speed_m_s`     | float                     | 0.01                        | Minimum mean progress speed over the window |
| `bog_arm_distance_m`    | float                     | 0.05                        | Progress along x that arms the bogged-down test, >= 0 |
| `bog_arm_time_s`        | float                     | 10.0                        | Time after which the test is armed anyway, > 0 |
| `bog_max_slip`          | float                     | 0.9                         | Maximum mean slip ratio over the window |
| `control_period_s`      | float                     | 0.1                         | Action hold time, (0, 1] s; an integer multiple of `physics_dt_s` |
| `traction_margin_range` | (float, float) or None    | None                        | When randomizing, redraw the slope and soil until `info["traction_margin"]` is in [low, high] (rejection sampling, at most 1000 draws) |
| `reward_weights`        | dict[str, float] or None  | `DEFAULT_REWARD_WEIGHTS`    | Weights in [0, 1e6]; given keys override the defaults |

### sensing

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `sensing`               | str or SensorNoise        | "ideal"                     | Sensor noise and visual-odometry delay on the observation: "ideal", "realistic", "strong" (`SENSOR_PRESETS`) or a `SensorNoise` |
| `height_scan`           | HeightScan, bool or None  | None                        | Append an egocentric height scan to the observation (`rover_env.height_scan.HeightScan`; True: 9 x 9 points 0.15 m apart centred 0.4 m ahead), heights relative to the ground under the base, with the sensing's `height_scan_std_m` noise |

### sim

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `physics_dt_s`          | float or None             | None (the rover's: 1/120)   | Physics time step, [1e-4, 0.02] s (`sim.physics_dt_s`; None: the rover's `RoverSpec.physics_dt_s`, 1/120 s for the paper's rover) |
| `sim_config`            | SimConfig or dict or None | None (the rover's)          | The simulation's other numerical settings (`rover_env.sim.SimConfig`: slip relaxation, soil damping, rest speed, gravity, torque limit; the fields left out are the rover's, `SimConfig.for_rover`); a physics_dt_s in it must equal `physics_dt_s` |

### render

| Parameter               | Type                      | Default                     | Description |
|-------------------------|---------------------------|-----------------------------|-------------|
| `render_mode`           | str or None               | None                        | None, "human" (PyBullet GUI; needs a display: without DISPLAY on Linux, RuntimeError, and the instance's `metadata["render_modes"]` leaves it out) or "rgb_array" (chase camera, headless: the slope, its grid, the corridor, the goal line and disc, the ruts; `rover_env.camera`) |
| `render_width`          | int                       | 320                         | Width of "rgb_array" frames, [1, 4096] px |
| `render_height`         | int                       | 240                         | Height of "rgb_array" frames, [1, 4096] px |
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from .action_scaling import (
    DEFAULT_MAX_STEERING_DEG,
    DEFAULT_MAX_WHEEL_SPEED_RAD_S,
    DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S,
    ActionScaling,
)
from .deformable_terrain import check_grid_size, grid_bounds_m
from .height_map import HeightMapTerrain
from .height_scan import HeightScan
from .rovers import DEFAULT_ROVER, ROVERS, RoverSpec
from .sensing import SENSOR_PRESETS, SensorNoise
from .sim import (
    MIN_PHYSICS_DT_S,
    SimConfig,
    check_physics_dt_s,
    max_stable_physics_dt_s,
    physics_steps_per_period,
)
from .soil_map import SOIL_MAP_RECIPES, SoilMap, SoilMapRecipe
from .terrain import DEFAULT_HALF_EXTENT_M, MAX_SLOPE_RAD
from .terrain_generators import TERRAIN_RECIPES, TerrainRecipe
from .terrain_grid import TerrainGrid
from .terramechanics import SOIL_PRESETS, SoilParameters, WheelGeometry, static_sinkage
from .terramechanics.contact_model import CONTACT_MODELS, ContactModel, resolve_contact_model
from .undulating_terrain import MAX_UNDULATION_DEG, combined_slope_ok, undulation_ok
from .validation import (
    bounded,
    finite,
    invalid,
    is_int,
    is_real,
    non_negative,
    pair,
    positive,
)

__all__ = [
    "EnvConfig",
    "RoverConfig",
    "TerrainConfig",
    "SoilConfig",
    "TaskConfig",
    "SensingConfig",
    "SimConfig",
    "RenderConfig",
    "FrozenMapping",
    "DEFAULT_REWARD_WEIGHTS",
    "DEFAULT_SOIL_RANGES",
    "MIN_PHYSICS_DT_S",
    "MAX_CONTROL_PERIOD_S",
    "MAX_ARENA_M",
    "MAX_BOG_WINDOW_S",
    "MAX_REWARD_WEIGHT",
    "MAX_RENDER_PX",
    "RENDER_MODES",
    "scaled_soil",
]

#: Reward weights (rover_env.envs.task, "Rewards"): progress per metre along x, cross-track per
#: metre-second, energy per joule, success bonus and failure penalty.
DEFAULT_REWARD_WEIGHTS: dict[str, float] = {
    "progress": 10.0,
    "cross_track": 1.0,
    "energy": 0.01,
    "success": 20.0,
    "failure": 20.0,
}

#: Default randomization of the soil: multiplicative factor ranges (low, high) applied to the
#: nominal soil's fields. The moduli and cohesion of one lunar simulant vary by tens of percent
#: between batches and compaction states; the friction angle by a few degrees (x0.85-1.1 on
#: 37.2 deg gives 31.6-40.9 deg). The sinkage exponent n is left fixed because the units of
#: k_c and k_phi depend on it.
DEFAULT_SOIL_RANGES: dict[str, tuple[float, float]] = {
    "cohesion_pa": (0.5, 1.5),
    "friction_angle_rad": (0.85, 1.1),
    "k_c": (0.5, 1.5),
    "k_phi": (0.5, 1.5),
    "k_x_m": (0.75, 1.3),
    "k_y_m": (0.75, 1.3),
}

#: Values of ``render_mode``.
RENDER_MODES = (None, "human", "rgb_array")

# Bounds of the task and loop arguments (the Arguments table). Beyond them the env would hang,
# overflow or leave the simulated ground, rather than fail: each is a ValueError instead.
# MIN_PHYSICS_DT_S, the finest physics step, is SimConfig's (rover_env.sim), re-exported here.
#: Longest action hold: 1 s (a 1 Hz controller; rover steering loops run at 1-100 Hz).
MAX_CONTROL_PERIOD_S = 1.0
#: Farthest goal and widest corridor: 5 m inside the edge of the ground body (its half size,
#: ``DEFAULT_HALF_EXTENT_M`` = 50 m), where the chassis would fall off.
MAX_ARENA_M = DEFAULT_HALF_EXTENT_M - 5.0
#: Longest bogged-down window: 60 s, the registered time limit at the default control period.
MAX_BOG_WINDOW_S = 60.0
#: Largest reward weight: 1e6 x the per-step terms (|progress| ~ 0.01 m, energy ~ 1 J, a
#: cross-track of at most 45 m s) keeps every reward finite even in float32.
MAX_REWARD_WEIGHT = 1e6
#: Largest "rgb_array" frame side (a 4K frame): TinyRenderer allocates width x height buffers.
MAX_RENDER_PX = 4096


# ---------------------------------------------------------------------- validation helpers
def _slope_deg(name: str, value: Any) -> float:
    number = finite(name, value)
    max_deg = math.degrees(MAX_SLOPE_RAD)
    if not 0.0 <= number < max_deg:
        raise invalid(name, value, f"must be in [0, {max_deg:g}) deg")
    return number


def _bool(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise invalid(name, value, "must be a bool")
    return bool(value)


def _bearing_load_n(gravity_m_s2: float, rover: RoverSpec) -> float:
    """Wheel load the soil must carry: 1.5 x one wheel's share of the rover's weight (the
    downhill wheels on a slope carry up to about 1.4 x their share)."""
    return 1.5 * rover.mass_kg * gravity_m_s2 / rover.n_wheels


def _check_bearing(name: str, value: Any, soil: SoilParameters, wheel: WheelGeometry,
                   gravity_m_s2: float, model: ContactModel, rover: RoverSpec) -> None:
    """ValueError naming the argument if ``soil`` cannot carry the rover's wheels at the
    configured gravity."""
    try:
        static_sinkage(soil, wheel, _bearing_load_n(gravity_m_s2, rover),
                       gravity_m_s2=gravity_m_s2, model=model)
    except ValueError as e:
        raise invalid(name, value, f"the soil cannot carry the rover ({e})") from None


def _check_stable_step(name: str, value: Any, soil: SoilParameters, wheel: WheelGeometry,
                      gravity_m_s2: float, physics_dt_s: float, model: ContactModel,
                      rover: RoverSpec) -> None:
    """ValueError naming the argument if ``soil`` is too stiff for the physics step: the
    explicit soil force is unstable past :func:`rover_env.sim.max_stable_physics_dt_s`."""
    limit_s = max_stable_physics_dt_s(soil, wheel, gravity_m_s2, mass_kg=rover.wheel_link_mass_kg,
                                      model=model, rover=rover)
    if physics_dt_s > limit_s:
        raise invalid(name, value, f"the soil is too stiff for physics_dt_s={physics_dt_s:.6g} "
                      f"s: its vertical stiffness under a wheel needs physics_dt_s <= "
                      f"{limit_s:.3g} s (1/{math.ceil(1.0 / limit_s)} s) for a stable explicit "
                      "soil force (rover_env.sim.max_stable_physics_dt_s)")


def _validate_soil_ranges(ranges: Any) -> FrozenMapping:
    """Factor ranges keyed by SoilParameters field, each (low, high) with 0 < low <= high."""
    if not isinstance(ranges, Mapping):
        raise ValueError(f"soil_ranges={ranges!r} is invalid: must be a dict field -> (low, high)")
    names = {f.name for f in dataclasses.fields(SoilParameters)}
    out: dict[str, tuple[float, float]] = {}
    for key, value in ranges.items():
        if key not in names:
            raise ValueError(
                f"soil_ranges={dict(ranges)!r} is invalid: {key!r} is not a SoilParameters "
                f"field ({sorted(names)})"
            )
        low, high = pair(f"soil_ranges[{key!r}]", value)
        if low <= 0.0:
            raise ValueError(
                f"soil_ranges[{key!r}]={value!r} is invalid: factors must be > 0"
            )
        out[key] = (low, high)
    return FrozenMapping(out)


def _validate_reward_weights(weights: Any) -> FrozenMapping:
    """The default weights updated with ``weights`` (None: the defaults), each in [0, 1e6]."""
    out = dict(DEFAULT_REWARD_WEIGHTS)
    if weights is None:
        return FrozenMapping(out)
    if not isinstance(weights, Mapping):
        raise ValueError(f"reward_weights={weights!r} is invalid: must be a dict")
    for key, value in weights.items():
        if key not in DEFAULT_REWARD_WEIGHTS:
            raise ValueError(
                f"reward_weights={dict(weights)!r} is invalid: unknown key {key!r} (known: "
                f"{list(DEFAULT_REWARD_WEIGHTS)})"
            )
        out[key] = bounded(f"reward_weights[{key!r}]", value, 0.0, MAX_REWARD_WEIGHT)
    return FrozenMapping(out)


def scaled_soil(soil: SoilParameters, factors: Mapping[str, float]) -> SoilParameters:
    """``soil`` with each named field multiplied by its factor (validated by SoilParameters)."""
    return dataclasses.replace(soil, **{k: getattr(soil, k) * f for k, f in factors.items()})


def _range_soils(soil: SoilParameters, ranges: FrozenMapping) -> tuple[SoilParameters, ...]:
    """The all-low and the all-high soil of ``ranges`` (each field is validated on its own, so
    these two bound every soil drawn); ValueError naming ``soil_ranges`` if one is invalid."""
    soils = []
    for end in (0, 1):
        try:
            soils.append(scaled_soil(soil, {k: r[end] for k, r in ranges.items()}))
        except ValueError as e:
            raise invalid("soil_ranges", ranges, str(e)) from None
    return tuple(soils)


class FrozenMapping(Mapping):
    """A read-only, insertion-ordered, hashable mapping (the config's ``soil.ranges`` and
    ``task.reward_weights``). Compares equal to a dict with the same items; its repr is the
    dict's; ``dict(m)`` gives a mutable copy."""

    __slots__ = ("_data",)

    def __init__(self, items: Mapping | Any = ()) -> None:
        object.__setattr__(self, "_data", dict(items))

    def __getitem__(self, key: Any) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __hash__(self) -> int:
        return hash(frozenset(self._data.items()))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Mapping):
            return self._data == dict(other.items())
        return NotImplemented

    def __repr__(self) -> str:
        return repr(self._data)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __reduce__(self):
        return (type(self), (self._data,))


def _map_or_preset(keyword: str, value: Any, name: str | None, presets: Mapping[str, Any],
                   kinds: tuple[type, ...]) -> tuple[Any, str | None]:
    """``(value, preset name)`` of a map field given as a preset name, an instance of
    ``kinds`` or None; a name kept by ``dataclasses.replace`` stays only while it still names
    the value. ValueError naming ``keyword`` otherwise."""
    if isinstance(value, str) and value in presets:
        return presets[value], value
    if value is None or isinstance(value, kinds):
        return value, name if name is not None and presets.get(name) == value else None
    raise invalid(keyword, value, f"must be a {', a '.join(k.__name__ for k in kinds)}, None "
                  f"or one of {sorted(presets)}")


# ---------------------------------------------------------------------- the sections
def _keyword(default: Any, keyword: str) -> Any:
    """A section field whose ``gym.make`` keyword is ``keyword`` rather than its name."""
    return dataclasses.field(default=default, metadata={"keyword": keyword})


def _label() -> Any:
    """A section field that is no keyword: the preset name of a value given by name (set in
    ``__post_init__``), which takes no part in equality."""
    return dataclasses.field(default=None, compare=False, metadata={"label": True})


class _Section:
    """What the sections share: their fields are ``gym.make`` keywords (module docstring), each
    validated and normalized by the section's ``__post_init__``."""

    @classmethod
    def _keyword_fields(cls) -> list[tuple[str, dataclasses.Field]]:
        """(``gym.make`` keyword, field) of each field but the labels, in field order."""
        return [(f.metadata.get("keyword", f.name), f) for f in dataclasses.fields(cls)
                if not f.metadata.get("label")]

    @classmethod
    def keywords(cls) -> dict[str, str]:
        """``gym.make`` keyword -> field name, in field order (labels are no keywords)."""
        return {keyword: f.name for keyword, f in cls._keyword_fields()}

    @classmethod
    def parameters(cls) -> list[inspect.Parameter]:
        """Keyword-only parameters of the section's keywords, with defaults and types."""
        return [inspect.Parameter(keyword, inspect.Parameter.KEYWORD_ONLY, default=f.default,
                                  annotation=f.type) for keyword, f in cls._keyword_fields()]

    @classmethod
    def from_kwargs(cls, **kwargs: Any):
        """The section of some of its ``gym.make`` keywords (the others at their defaults)."""
        fields = cls.keywords()
        return cls(**{fields[k]: v for k, v in kwargs.items()})

    def to_kwargs(self) -> dict[str, Any]:
        """The section's ``gym.make`` keywords: preset names where there are ones, mappings as
        dicts."""
        return {k: self.keyword_value(name) for k, name in self.keywords().items()}

    def keyword_value(self, name: str) -> Any:
        """The ``gym.make`` value of field ``name`` (a mapping as a dict); sections whose values
        have preset names give the name."""
        value = getattr(self, name)
        return dict(value) if isinstance(value, FrozenMapping) else value

    def _put(self, name: str, value: Any) -> None:
        """Store a normalized value in the frozen section (``__post_init__`` only)."""
        object.__setattr__(self, name, value)


@dataclasses.dataclass(frozen=True)
class RoverConfig(_Section):
    """The rover and what it drives with: its spec (keyword ``rover``), the action's limits (the
    :class:`~rover_env.action_scaling.ActionScaling`, built once: :attr:`action_scaling`) and the
    paddles on its wheels (with the spec's rim: :attr:`wheel`). Everything here is built once per
    env, so the families of a condition share this section."""

    spec: RoverSpec | str = _keyword(DEFAULT_ROVER.name, "rover")
    max_steering_deg: float = DEFAULT_MAX_STEERING_DEG
    max_wheel_speed_rad_s: float = DEFAULT_MAX_WHEEL_SPEED_RAD_S
    nominal_wheel_speed_rad_s: float = DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S
    grouser_height_m: float = 0.0
    grouser_count: int = 0

    def __post_init__(self) -> None:
        spec = self.spec
        if isinstance(spec, str) and spec in ROVERS:
            self._put("spec", ROVERS[spec])
        elif not isinstance(spec, RoverSpec):
            raise invalid("rover", spec, f"must be a RoverSpec or one of {sorted(ROVERS)}")
        # the wheel geometry validates the paddles against the rim (its messages name them)
        try:
            wheel = self.wheel
        except ValueError as e:
            raise ValueError(str(e)) from None
        self._put("grouser_height_m", wheel.grouser_height_m)
        self._put("grouser_count", wheel.grouser_count)
        # the action scaling validates the three limits (its messages name them)
        scaling = self.action_scaling
        for name in ("max_steering_deg", "max_wheel_speed_rad_s", "nominal_wheel_speed_rad_s"):
            self._put(name, getattr(scaling, name))

    @functools.cached_property
    def wheel(self) -> WheelGeometry:
        """The wheel geometry of the soil model (the spec's rim and the paddles)."""
        return WheelGeometry(self.spec.wheel_radius_m, self.spec.wheel_width_m,
                             self.grouser_height_m, self.grouser_count)

    @functools.cached_property
    def action_scaling(self) -> ActionScaling:
        """The action <-> command mapping of the three limits and the spec's wheels."""
        return ActionScaling(self.max_steering_deg, self.max_wheel_speed_rad_s,
                             self.nominal_wheel_speed_rad_s, self.spec.n_steered,
                             self.spec.n_wheels, self.spec.steer_axle_signs)

    def keyword_value(self, name: str) -> Any:
        if name == "spec" and ROVERS.get(self.spec.name) == self.spec:
            return self.spec.name
        return super().keyword_value(name)


@dataclasses.dataclass(frozen=True)
class TerrainConfig(_Section):
    """The ground's shape (a uniform or undulating slope, with ``randomize`` drawn from
    ``slope_deg_range``, or a ``height_map``: fixed, or a recipe built per episode on the
    episode's slope; ``height_map_name`` the recipe's preset name) and whether the soil keeps
    the wheels' ruts (keyword ``deformable_terrain``)."""

    slope_deg: float = 10.0
    slope_deg_range: tuple[float, float] | None = (5.0, 20.0)
    slope_undulation_deg: float = 0.0
    slope_undulation_wavelength_m: float = 1.5
    deformable: bool = _keyword(False, "deformable_terrain")
    height_map: HeightMapTerrain | TerrainRecipe | str | None = None
    height_map_name: str | None = _label()

    def __post_init__(self) -> None:
        value, name = _map_or_preset("height_map", self.height_map, self.height_map_name,
                                     TERRAIN_RECIPES, (HeightMapTerrain, TerrainRecipe))
        self._put("height_map", value)
        self._put("height_map_name", name)
        self._put("slope_deg", _slope_deg("slope_deg", self.slope_deg))
        slope_deg_range = self.slope_deg_range
        if slope_deg_range is not None:
            low, high = pair("slope_deg_range", slope_deg_range)
            for v in (low, high):
                try:
                    _slope_deg("slope_deg_range", v)
                except ValueError:
                    raise ValueError(
                        f"slope_deg_range={slope_deg_range!r} is invalid: bounds must be in "
                        f"[0, {math.degrees(MAX_SLOPE_RAD):g}) deg"
                    ) from None
            self._put("slope_deg_range", (low, high))
        undulation = self.slope_undulation_deg
        self._put("slope_undulation_deg", finite("slope_undulation_deg", undulation))
        if not undulation_ok(math.radians(self.slope_undulation_deg)):
            raise invalid("slope_undulation_deg", undulation,
                          f"must be in [0, {MAX_UNDULATION_DEG:g}) deg")
        self._put("slope_undulation_wavelength_m", positive(
            "slope_undulation_wavelength_m", self.slope_undulation_wavelength_m))
        self._put("deformable", _bool("deformable_terrain", self.deformable))
        if self.height_map is not None and self.slope_undulation_deg > 0.0:
            raise invalid("slope_undulation_deg", self.slope_undulation_deg,
                          "must be 0 with a height_map (the map is the ground's shape)")

    @property
    def map_grid(self) -> TerrainGrid | None:
        """The grid of the height map (fixed or of its recipe), else None."""
        if self.height_map is None:
            return None
        return self.height_map.grid

    def steepest_slope(self, randomize: bool) -> tuple[str, float]:
        """(keyword, deg) of the steepest mean slope an episode can have: a fixed height
        map's own slope along y, else the top of the range when randomizing with one, else
        ``slope_deg``."""
        if isinstance(self.height_map, HeightMapTerrain):
            return "height_map", abs(math.degrees(self.height_map.slope_along_y_rad))
        if randomize and self.slope_deg_range is not None:
            return "slope_deg_range[1]", self.slope_deg_range[1]
        return "slope_deg", self.slope_deg

    def keyword_value(self, name: str) -> Any:
        if name == "height_map" and self.height_map_name is not None:
            return self.height_map_name
        return super().keyword_value(name)


@dataclasses.dataclass(frozen=True)
class SoilConfig(_Section):
    """The soil: the nominal one (keyword ``soil``), how a randomized episode varies it
    (``ranges``, keyword ``soil_ranges``; ``n1_range``), the wheel-soil model
    (``contact_model``) and which soil lies where (``soil_map``: fixed, or a recipe drawn per
    episode). ``name``, ``contact_model_name`` and ``soil_map_name`` are the preset names of
    values given by name (labels, module docstring)."""

    nominal: SoilParameters | str = _keyword("ishigami_lunar_simulant", "soil")
    ranges: Mapping[str, tuple[float, float]] | None = _keyword(None, "soil_ranges")
    n1_range: tuple[float, float] | None = None
    contact_model: ContactModel | str = "paper"
    soil_map: SoilMap | SoilMapRecipe | str | None = None
    name: str | None = _label()
    contact_model_name: str | None = _label()
    soil_map_name: str | None = _label()

    def __post_init__(self) -> None:
        value, name = _map_or_preset("soil_map", self.soil_map, self.soil_map_name,
                                     SOIL_MAP_RECIPES, (SoilMap, SoilMapRecipe))
        self._put("soil_map", value)
        self._put("soil_map_name", name)
        soil = self.nominal
        if isinstance(soil, str):
            if soil not in SOIL_PRESETS:
                raise ValueError(
                    f"soil={soil!r} is invalid: must be SoilParameters or one of "
                    f"{sorted(SOIL_PRESETS)}"
                )
            self._put("name", soil)
            self._put("nominal", SOIL_PRESETS[soil])
        elif isinstance(soil, SoilParameters):
            # a name kept by dataclasses.replace stays only while it still names this soil
            self._put("name", self.name if self.name is not None
                      and SOIL_PRESETS.get(self.name) == soil else None)
        else:
            raise ValueError(f"soil={soil!r} is invalid: must be a preset name or SoilParameters")
        # ranges the caller passed are always checked (an argument error either way); the
        # default ones only when they are used (EnvConfig, when the task randomizes): a valid
        # soil near a physical bound (SOIL_BOUNDS) must not be rejected for factors never applied
        if self.ranges is not None:
            self._put("ranges", _validate_soil_ranges(self.ranges))
            _range_soils(self.nominal, self.ranges)
        model, model_name = self.contact_model, self.contact_model_name
        self._put("contact_model", resolve_contact_model(model))
        # a name kept by dataclasses.replace stays only while it still names this model
        self._put("contact_model_name", model if isinstance(model, str) else (
            model_name if model_name is not None and CONTACT_MODELS.get(model_name) == model
            else None))
        n1_range = self.n1_range
        if n1_range is not None:
            self._put("n1_range", pair("n1_range", n1_range))
            for v in self.n1_range:
                try:
                    dataclasses.replace(self.nominal, n1=v)
                except ValueError as e:
                    raise ValueError(f"n1_range={n1_range!r} is invalid: {e}") from None

    @functools.cached_property
    def effective_ranges(self) -> FrozenMapping:
        """The soil factor ranges a randomized reset draws from (``DEFAULT_SOIL_RANGES`` when
        ``ranges`` is None)."""
        if self.ranges is None:
            return _validate_soil_ranges(DEFAULT_SOIL_RANGES)
        return self.ranges

    def keyword_value(self, name: str) -> Any:
        if name == "nominal":
            return self.name or self.nominal
        if name == "contact_model":
            return self.contact_model_name or self.contact_model
        if name == "soil_map" and self.soil_map_name is not None:
            return self.soil_map_name
        return super().keyword_value(name)

    @property
    def map_soils(self) -> tuple[SoilParameters, ...]:
        """The soils of the soil map (fixed or of its recipe); () without one."""
        return () if self.soil_map is None else tuple(self.soil_map.soils)


@dataclasses.dataclass(frozen=True)
class TaskConfig(_Section):
    """The episode (:mod:`rover_env.envs.task`): whether a reset draws it (``randomize``,
    within ``traction_margin_range``), the start and goal, the corridor, the end rules (tilt,
    the bogged-down rule), the control period and the reward weights."""

    randomize: bool = False
    start_pose_noise: tuple[float, float] = (0.05, 5.0)
    goal_offset_range_m: float = 0.5
    goal_distance_m: float = 3.0
    goal_tolerance_m: float = 0.2
    corridor_half_width_m: float = 1.0
    max_tilt_deg: float = 45.0
    bog_window_s: float = 3.0
    bog_min_speed_m_s: float = 0.01
    bog_arm_distance_m: float = 0.05
    bog_arm_time_s: float = 10.0
    bog_max_slip: float = 0.9
    control_period_s: float = 0.1
    traction_margin_range: tuple[float, float] | None = None
    reward_weights: Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        put = self._put
        put("randomize", _bool("randomize", self.randomize))
        start_pose_noise = self.start_pose_noise
        try:
            xy_noise, yaw_noise = start_pose_noise
        except (TypeError, ValueError):
            raise ValueError(
                f"start_pose_noise={start_pose_noise!r} is invalid: must be a pair "
                "(xy_m, yaw_deg)"
            ) from None
        xy_noise = non_negative("start_pose_noise", xy_noise)
        yaw_noise = non_negative("start_pose_noise", yaw_noise)
        if yaw_noise > 90.0:
            raise ValueError(
                f"start_pose_noise={start_pose_noise!r} is invalid: yaw half-range must be "
                "<= 90 deg"
            )
        put("start_pose_noise", (xy_noise, yaw_noise))
        goal_distance_m, goal_tolerance_m = self.goal_distance_m, self.goal_tolerance_m
        corridor_half_width_m = self.corridor_half_width_m
        put("goal_offset_range_m", non_negative("goal_offset_range_m", self.goal_offset_range_m))
        put("goal_distance_m", bounded("goal_distance_m", goal_distance_m, 0.0, MAX_ARENA_M,
                                        " m", low_open=True))
        put("goal_tolerance_m", positive("goal_tolerance_m", goal_tolerance_m))
        put("corridor_half_width_m", bounded("corridor_half_width_m", corridor_half_width_m,
                                              0.0, MAX_ARENA_M, " m", low_open=True))
        if self.goal_tolerance_m > self.corridor_half_width_m:
            raise ValueError(
                f"goal_tolerance_m={goal_tolerance_m!r} is invalid: must be <= "
                f"corridor_half_width_m={corridor_half_width_m!r}"
            )
        if self.randomize and (
            self.goal_offset_range_m + xy_noise >= self.corridor_half_width_m
        ):
            raise ValueError(
                f"corridor_half_width_m={corridor_half_width_m!r} is invalid: must exceed "
                "goal_offset_range_m + start_pose_noise[0] so the rover starts inside it"
            )
        if xy_noise >= self.goal_distance_m:
            raise ValueError(
                f"start_pose_noise={start_pose_noise!r} is invalid: position half-range must "
                f"be < goal_distance_m={goal_distance_m!r}"
            )
        max_tilt_deg = self.max_tilt_deg
        put("max_tilt_deg", positive("max_tilt_deg", max_tilt_deg))
        if self.max_tilt_deg >= 90.0:
            raise ValueError(f"max_tilt_deg={max_tilt_deg!r} is invalid: must be in (0, 90)")
        put("bog_window_s", bounded("bog_window_s", self.bog_window_s, 0.0, MAX_BOG_WINDOW_S,
                                     " s", low_open=True))
        put("bog_min_speed_m_s", non_negative("bog_min_speed_m_s", self.bog_min_speed_m_s))
        put("bog_arm_distance_m", non_negative("bog_arm_distance_m", self.bog_arm_distance_m))
        put("bog_arm_time_s", positive("bog_arm_time_s", self.bog_arm_time_s))
        put("bog_max_slip", positive("bog_max_slip", self.bog_max_slip))
        put("control_period_s", bounded("control_period_s", self.control_period_s, 0.0,
                                         MAX_CONTROL_PERIOD_S, " s", low_open=True))
        margins = self.traction_margin_range
        if margins is not None:
            try:
                low, high = margins
            except (TypeError, ValueError):
                low = high = None
            if not (is_real(low) and is_real(high)):
                raise invalid("traction_margin_range", margins, "must be a pair (low, high)")
            low, high = float(low), float(high)
            if not (math.isfinite(low) and low <= high) or math.isnan(high):
                raise ValueError(f"traction_margin_range={margins!r} is invalid: "
                                 "low must be finite and <= high (high may be inf)")
            if low < 0.0:
                raise ValueError(f"traction_margin_range={margins!r} is invalid: "
                                 "margins are >= 0")
            put("traction_margin_range", (low, high))
        put("reward_weights", _validate_reward_weights(self.reward_weights))

    @functools.cached_property
    def bog_window_steps(self) -> int:
        """Control steps of the bogged-down window (at least one)."""
        return max(1, round(self.bog_window_s / self.control_period_s))


@dataclasses.dataclass(frozen=True)
class SensingConfig(_Section):
    """What the observation's sensors add to the exact values (:mod:`rover_env.sensing`): the
    :class:`~rover_env.sensing.SensorNoise` ``noise`` (keyword ``sensing``); ``name`` is its
    preset name when given by name (a label). ``height_scan``: the egocentric height scan
    appended to the observation (:class:`~rover_env.height_scan.HeightScan`), or None."""

    noise: SensorNoise | str = _keyword("ideal", "sensing")
    height_scan: HeightScan | bool | None = None
    name: str | None = _label()

    def __post_init__(self) -> None:
        scan = self.height_scan
        if scan is True:
            self._put("height_scan", HeightScan())
        elif scan is False or scan is None:
            self._put("height_scan", None)
        elif not isinstance(scan, HeightScan):
            raise invalid("height_scan", scan, "must be a HeightScan, True (the default "
                          "scan), False or None")
        noise = self.noise
        if isinstance(noise, SensorNoise):
            self._put("name", self.name if self.name is not None
                      and SENSOR_PRESETS.get(self.name) == noise else None)
        elif isinstance(noise, str) and noise in SENSOR_PRESETS:
            self._put("name", noise)
            self._put("noise", SENSOR_PRESETS[noise])
        else:
            raise ValueError(f"sensing={noise!r} is invalid: must be SensorNoise or one of "
                             f"{sorted(SENSOR_PRESETS)}")

    def keyword_value(self, name: str) -> Any:
        if name == "noise":
            return self.name or self.noise
        return super().keyword_value(name)


@dataclasses.dataclass(frozen=True)
class RenderConfig(_Section):
    """How the env renders: ``mode`` (keyword ``render_mode``) and the "rgb_array" frame size
    (``width``, ``height``)."""

    mode: str | None = _keyword(None, "render_mode")
    width: int = _keyword(320, "render_width")
    height: int = _keyword(240, "render_height")

    def __post_init__(self) -> None:
        if self.mode not in RENDER_MODES:
            raise ValueError(f"render_mode={self.mode!r} is invalid: must be one of "
                             f"{list(RENDER_MODES)}")
        for name, keyword in (("width", "render_width"), ("height", "render_height")):
            value = getattr(self, name)
            if not is_int(value) or not 1 <= value <= MAX_RENDER_PX:
                raise invalid(keyword, value, f"must be an int in [1, {MAX_RENDER_PX}]")
            self._put(name, int(value))


def _sim_of_kwargs(sim_config: Any, physics_dt_s: Any, rover: RoverSpec) -> SimConfig:
    """The SimConfig of the ``sim_config`` and ``physics_dt_s`` keywords for ``rover``:
    ``sim_config`` (None, a mapping of SimConfig fields or a SimConfig; the fields a mapping or
    None leaves out are the rover's, :meth:`~rover_env.sim.SimConfig.for_rover`) with the physics
    step ``physics_dt_s`` (None: the rover's); a physics step in ``sim_config`` must be that
    one."""
    physics_dt_s = check_physics_dt_s(rover.physics_dt_s if physics_dt_s is None
                                      else physics_dt_s)
    hint = ""
    if sim_config is None:
        sim_config = {}
    elif isinstance(sim_config, SimConfig):
        sim_config = dataclasses.asdict(sim_config)
        hint = (" (give physics_dt_s equal to the SimConfig's, or build the config by section: "
                "EnvConfig(sim=SimConfig(...)))")
    if not isinstance(sim_config, Mapping):
        raise ValueError(f"sim_config={sim_config!r} is invalid: must be SimConfig or a dict "
                         "of its fields")
    fields = {f.name for f in dataclasses.fields(SimConfig)}
    unknown = sorted(set(sim_config) - fields)
    if unknown:
        raise ValueError(f"sim_config={dict(sim_config)!r} is invalid: unknown fields "
                         f"{unknown} (known: {sorted(fields)})")
    if "physics_dt_s" in sim_config and sim_config["physics_dt_s"] != physics_dt_s:
        raise ValueError(f"sim_config={dict(sim_config)!r} is invalid: its physics_dt_s "
                         f"differs from physics_dt_s={physics_dt_s!r}{hint}")
    try:
        return SimConfig.for_rover(rover, **{**sim_config, "physics_dt_s": physics_dt_s})
    except (TypeError, ValueError) as e:
        raise ValueError(f"sim_config={dict(sim_config)!r} is invalid: {e}") from None


#: Margin of the course around the start, goal and corridor that a map must hold [m]: more
#: than half a rover's length.
COURSE_MARGIN_M = 0.5


def _course_box_m(task: TaskConfig) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) of world positions the slope task's course can reach
    before it ends: from behind the start to past the goal, the corridor around any goal
    offset, with :data:`COURSE_MARGIN_M` (y along the surface, which bounds the world y)."""
    y_half = task.goal_offset_range_m + task.corridor_half_width_m + COURSE_MARGIN_M
    return (-task.start_pose_noise[0] - COURSE_MARGIN_M,
            task.goal_distance_m + COURSE_MARGIN_M, -y_half, y_half)


# ---------------------------------------------------------------------- the config
@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """The validated, frozen arguments of ``RoverSlopeTraverse-v1``, by section (module
    docstring). Each section defaults to its defaults, ``sim`` to the rover's
    (:meth:`~rover_env.sim.SimConfig.for_rover`: its physics step and soil damping);
    :meth:`from_kwargs` builds a config from the flat ``gym.make`` keywords, :meth:`to_kwargs`
    gives them back. ``__post_init__`` checks what involves several sections (module
    docstring)."""

    rover: RoverConfig = dataclasses.field(default_factory=RoverConfig)
    terrain: TerrainConfig = dataclasses.field(default_factory=TerrainConfig)
    soil: SoilConfig = dataclasses.field(default_factory=SoilConfig)
    task: TaskConfig = dataclasses.field(default_factory=TaskConfig)
    sensing: SensingConfig = dataclasses.field(default_factory=SensingConfig)
    sim: SimConfig | None = None
    render: RenderConfig = dataclasses.field(default_factory=RenderConfig)

    # ------------------------------------------------------------------ cross-section checks
    def __post_init__(self) -> None:
        if self.sim is None and isinstance(self.rover, RoverConfig):
            object.__setattr__(self, "sim", SimConfig.for_rover(self.rover.spec))
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            section = SimConfig if f.name == "sim" else f.default_factory
            if not isinstance(value, section):
                raise ValueError(f"{f.name}={value!r} is invalid: must be a {section.__name__} "
                                 "(rover_env.config)")
        rover, terrain, soil, task = self.rover.spec, self.terrain, self.soil, self.task
        gravity_m_s2, physics_dt_s = self.sim.gravity_m_s2, self.sim.physics_dt_s
        wheel, model = self.rover.wheel, soil.contact_model
        given_soil = soil.name or soil.nominal
        _check_bearing("soil", given_soil, soil.nominal, wheel, gravity_m_s2, model, rover)
        _check_stable_step("soil", given_soil, soil.nominal, wheel, gravity_m_s2, physics_dt_s,
                           model, rover)
        if task.randomize:
            ranges = soil.effective_ranges
            for scaled in _range_soils(soil.nominal, ranges):
                _check_bearing("soil_ranges", ranges, scaled, wheel, gravity_m_s2, model, rover)
                _check_stable_step("soil_ranges", ranges, scaled, wheel, gravity_m_s2,
                                   physics_dt_s, model, rover)
        for mapped in soil.map_soils:  # every soil a wheel can meet on the soil map
            _check_bearing("soil_map", soil.soil_map_name or soil.soil_map, mapped, wheel,
                           gravity_m_s2, model, rover)
            _check_stable_step("soil_map", soil.soil_map_name or soil.soil_map, mapped, wheel,
                               gravity_m_s2, physics_dt_s, model, rover)
        course = _course_box_m(task)
        maps = (("height_map", terrain.height_map_name or terrain.height_map, terrain.map_grid),
                ("soil_map", soil.soil_map_name or soil.soil_map,
                 None if soil.soil_map is None else soil.soil_map.grid))
        for keyword, value, grid in maps:
            if grid is not None and not grid.contains(course[:2], course[2:]).all():
                x_min, x_max, y_min, y_max = grid.extent_m
                raise ValueError(
                    f"{keyword}={value!r} is invalid: its map, x in [{x_min:g}, {x_max:g}] m and y in [{y_min:g}, "
                    f"{y_max:g}] m, must hold the course, x in [{course[0]:g}, {course[1]:g}] m "
                    f"and y in [{course[2]:g}, {course[3]:g}] m (the start, the goal and the "
                    "corridor with a 0.5 m margin)")
        # the physics steps of a control step (an integer number, else a ValueError)
        physics_steps_per_period(task.control_period_s, physics_dt_s, "control_period_s")
        steepest_name, steepest_deg = terrain.steepest_slope(task.randomize)
        undulation_deg = terrain.slope_undulation_deg
        if not combined_slope_ok(math.radians(steepest_deg), math.radians(undulation_deg)):
            # the section holds the normalized float: quoted as the rule quotes it
            raise ValueError(f"slope_undulation_deg={undulation_deg:g} is invalid: "
                             f"{steepest_name} + slope_undulation_deg = {steepest_deg:g} + "
                             f"{undulation_deg:g} deg must be < "
                             f"{math.degrees(MAX_SLOPE_RAD):g} deg")
        if terrain.deformable:  # the grid must fit (rover_env.deformable_terrain)
            check_grid_size(*grid_bounds_m(task.goal_distance_m, task.corridor_half_width_m,
                                           task.goal_offset_range_m, task.start_pose_noise[0]))

    # ------------------------------------------------------------------ derived settings
    @functools.cached_property
    def physics_steps_per_control(self) -> int:
        """Physics steps per control step."""
        return physics_steps_per_period(self.task.control_period_s, self.sim.physics_dt_s)

    # ------------------------------------------------------------------ keyword arguments
    @classmethod
    def _sections(cls) -> tuple[tuple[str, type[_Section] | None], ...]:
        """(field, section class) in keyword order; None for ``sim``, whose keywords are
        ``physics_dt_s`` and ``sim_config`` (SimConfig, the simulation's, knows no keywords)."""
        return tuple((f.name, None if f.name == "sim" else f.default_factory)
                     for f in dataclasses.fields(cls))

    @classmethod
    def keyword_paths(cls) -> dict[str, str]:
        """Where each ``gym.make`` keyword lives, in keyword order: ``"slope_deg"`` ->
        ``"terrain.slope_deg"``, ``"soil"`` -> ``"soil.nominal"``, ``"physics_dt_s"`` ->
        ``"sim.physics_dt_s"``, ``"sim_config"`` -> ``"sim"`` (its other fields)."""
        out: dict[str, str] = {}
        for name, section in cls._sections():
            if section is None:
                out.update(physics_dt_s="sim.physics_dt_s", sim_config="sim")
            else:
                out.update({k: f"{name}.{field}" for k, field in section.keywords().items()})
        return out

    @classmethod
    def kwarg_names(cls) -> tuple[str, ...]:
        """The env's keyword arguments (``gym.make`` kwargs), in order (section by section)."""
        return tuple(cls.keyword_paths())

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> EnvConfig:
        """The config of the env's keyword arguments (``gym.make`` kwargs). Unknown names are a
        TypeError, as for any function."""
        unknown = sorted(set(kwargs) - set(cls.kwarg_names()))
        if unknown:
            raise TypeError(f"RoverSlopeTraverseEnv got unexpected keyword argument(s) "
                            f"{unknown} (known: {list(cls.kwarg_names())})")
        sections: dict[str, Any] = {}
        for name, section in cls._sections():
            if section is not None:
                sections[name] = section.from_kwargs(
                    **{k: v for k, v in kwargs.items() if k in section.keywords()})
        sections["sim"] = _sim_of_kwargs(kwargs.get("sim_config"), kwargs.get("physics_dt_s"),
                                         sections["rover"].spec)
        return cls(**sections)

    def to_kwargs(self) -> dict[str, Any]:
        """The env's keyword arguments that build this config: ``EnvConfig.from_kwargs(
        **cfg.to_kwargs()) == cfg``. Preset names where there are ones; mappings as dicts;
        ``sim_config`` as a dict of the SimConfig fields but ``physics_dt_s`` (given on its own).
        """
        out: dict[str, Any] = {}
        for name, section in self._sections():
            if section is None:
                sim = dataclasses.asdict(self.sim)
                out["physics_dt_s"] = sim.pop("physics_dt_s")
                out["sim_config"] = sim
            else:
                out.update(getattr(self, name).to_kwargs())
        return out

    def with_kwargs(self, **kwargs: Any) -> EnvConfig:
        """A copy with some keyword arguments changed (``gym.make`` names; the others are kept,
        the SimConfig's fields included when ``physics_dt_s`` changes)."""
        return type(self).from_kwargs(**{**self.to_kwargs(), **kwargs})

    @classmethod
    def signature_parameters(cls) -> list[inspect.Parameter]:
        """Keyword-only parameters, with defaults, of the env's arguments (for the env's
        ``__init__.__signature__``)."""
        params: list[inspect.Parameter] = []
        for _, section in cls._sections():
            if section is None:
                kind = inspect.Parameter.KEYWORD_ONLY
                params += [inspect.Parameter("physics_dt_s", kind, default=None,
                                             annotation="float | None"),
                           inspect.Parameter("sim_config", kind, default=None,
                                             annotation="SimConfig | Mapping[str, float] | None")]
            else:
                params += section.parameters()
        return params
