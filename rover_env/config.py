"""One validated, frozen configuration of ``RoverSlopeTraverse-v1``: :class:`EnvConfig`.

Every argument of the env is a field of :class:`EnvConfig`, with the same name, unit suffix and
default; the simulation's numerical settings are the nested :class:`~rover_env.sim.SimConfig`
``sim`` (the ``sim_config`` argument). ``__post_init__`` validates all of them (a bad value is a
``ValueError`` naming the argument and the value) and normalizes them, so two configs that build
the same env compare equal::

    from rover_env.config import EnvConfig

    cfg = EnvConfig(slope_deg=15.0, randomize=True, sensing="realistic")
    env = gym.make("rover_env:RoverSlopeTraverse-v1", config=cfg)
    steep = dataclasses.replace(cfg, slope_deg=20.0)        # fields, validated again
    fine = cfg.with_kwargs(physics_dt_s=1 / 480)          # gym.make keyword arguments
    cfg == EnvConfig.from_kwargs(**cfg.to_kwargs())        # True: gym.make kwargs and back

Normalized values (what the fields hold after ``__post_init__``):

* numbers are Python ``float`` (``grouser_count``, ``render_width``, ``render_height``: ``int``;
  ``randomize``, ``deformable_terrain``: ``bool``), so NumPy scalars are accepted and give equal configs;
* pairs (``slope_deg_range``, ``n1_range``, ``start_pose_noise``, ``traction_margin_range``)
  are tuples of floats;
* ``soil`` is the :class:`~rover_env.terramechanics.SoilParameters`; a preset name is resolved
  through ``SOIL_PRESETS`` and remembered in ``soil_name`` (None for parameters given
  directly). ``sensing`` likewise is the :class:`~rover_env.sensing.SensorNoise`, a preset name
  remembered in ``sensing_name``. The names are labels (``compare=False``): ``soil="x"`` and
  ``soil=SOIL_PRESETS["x"]`` give equal configs; ``to_kwargs`` gives the name when there is one;
* mappings (``soil_ranges``, ``reward_weights``) are :class:`FrozenMapping`: read-only,
  ordered (the order of the soil ranges is the order of the random draws) and hashable.
  ``reward_weights`` holds all five weights (the defaults merged with the given ones);
  ``soil_ranges`` stays None when not given (it means ``DEFAULT_SOIL_RANGES``, which are only
  checked against the soil's physical bounds when randomizing: ``effective_soil_ranges``);
* ``sim`` is a :class:`~rover_env.sim.SimConfig` whose ``physics_dt_s`` is ``physics_dt_s``
  (given as None, a mapping of its fields or a SimConfig, as the ``sim_config`` argument; the
  fields a mapping or None leaves out are the rover's, :meth:`~rover_env.sim.SimConfig.for_rover`);
  ``physics_dt_s`` given as None is the rover's (``RoverSpec.physics_dt_s``).

The config is immutable (assigning a field raises ``dataclasses.FrozenInstanceError``) and
hashable, so it can key a cache or a set of runs. Changing ``physics_dt_s`` through
``dataclasses.replace`` needs a matching ``sim`` too (``replace(cfg, physics_dt_s=dt,
sim=replace(cfg.sim, physics_dt_s=dt))``); ``cfg.with_kwargs(physics_dt_s=dt)`` does it for you.

The bounds below keep the env from hanging, overflowing or leaving its ground (the env's
Arguments table); :mod:`rover_env.envs.slope_traverse` re-exports them.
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
from .rovers import DEFAULT_ROVER, ROVERS, RoverSpec
from .sensing import SENSOR_PRESETS, SensorNoise
from .sim import (
    MIN_PHYSICS_DT_S,
    SimConfig,
    check_physics_dt_s,
    max_stable_physics_dt_s,
    physics_steps_per_period,
)
from .terrain import DEFAULT_HALF_EXTENT_M, MAX_SLOPE_RAD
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

#: Reward weights (see the env docstring, "Rewards"): progress per metre along x,
#: cross-track per metre-second, energy per joule, success bonus and failure penalty.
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


class FrozenMapping(Mapping):
    """A read-only, insertion-ordered, hashable mapping (the config's ``soil_ranges`` and
    ``reward_weights``). Compares equal to a dict with the same items; its repr is the dict's;
    ``dict(m)`` gives a mutable copy."""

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


# ---------------------------------------------------------------------- the config
@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """The validated, frozen arguments of ``RoverSlopeTraverse-v1`` (module docstring).

    One field per env argument, same name and default; ``sim`` is the ``sim_config`` argument.
    The meaning and range of each is in the env's Arguments table
    (:class:`rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`). ``soil_name`` and
    ``sensing_name`` are set from the preset names (see the module docstring) and do not take
    part in equality.
    """

    slope_deg: float = 10.0
    soil: SoilParameters | str = "ishigami_lunar_simulant"
    randomize: bool = False
    slope_deg_range: tuple[float, float] | None = (5.0, 20.0)
    soil_ranges: Mapping[str, tuple[float, float]] | None = None
    n1_range: tuple[float, float] | None = None
    slope_undulation_deg: float = 0.0
    slope_undulation_wavelength_m: float = 1.5
    grouser_height_m: float = 0.0
    grouser_count: int = 0
    contact_model: ContactModel | str = "paper"
    deformable_terrain: bool = False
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
    # the gym.make keyword (None: the rover's); validated equal to sim.physics_dt_s, the value
    # everything reads
    physics_dt_s: float | None = None
    sim: SimConfig | Mapping[str, float] | None = None
    max_steering_deg: float = DEFAULT_MAX_STEERING_DEG
    max_wheel_speed_rad_s: float = DEFAULT_MAX_WHEEL_SPEED_RAD_S
    nominal_wheel_speed_rad_s: float = DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S
    traction_margin_range: tuple[float, float] | None = None
    sensing: SensorNoise | str = "ideal"
    reward_weights: Mapping[str, float] | None = None
    render_mode: str | None = None
    render_width: int = 320
    render_height: int = 240
    rover: RoverSpec | str = DEFAULT_ROVER.name
    soil_name: str | None = dataclasses.field(default=None, compare=False)
    sensing_name: str | None = dataclasses.field(default=None, compare=False)
    contact_model_name: str | None = dataclasses.field(default=None, compare=False)

    # ------------------------------------------------------------------ validation
    def __post_init__(self) -> None:
        # one check per argument, in the order of the fields; the messages quote the value given
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        # the rover first: the wheel geometry and the soil checks read its spec; a spec equal
        # to a built-in one is stored as its name (equal configs, a name in to_kwargs)
        rover = self.rover
        if isinstance(rover, str):
            if rover not in ROVERS:
                raise invalid("rover", rover, f"must be a RoverSpec or one of {sorted(ROVERS)}")
        elif isinstance(rover, RoverSpec):
            if ROVERS.get(rover.name) == rover:
                put("rover", rover.name)
        else:
            raise invalid("rover", rover, f"must be a RoverSpec or one of {sorted(ROVERS)}")
        rover = self.rover_spec
        put("slope_deg", _slope_deg("slope_deg", self.slope_deg))
        soil, soil_name = self.soil, self.soil_name
        given_soil = soil
        if isinstance(soil, str):
            if soil not in SOIL_PRESETS:
                raise ValueError(
                    f"soil={soil!r} is invalid: must be SoilParameters or one of "
                    f"{sorted(SOIL_PRESETS)}"
                )
            put("soil_name", soil)
            put("soil", SOIL_PRESETS[soil])
        elif isinstance(soil, SoilParameters):
            # a name kept by dataclasses.replace stays only while it still names this soil
            put("soil_name", soil_name if soil_name is not None
                and SOIL_PRESETS.get(soil_name) == soil else None)
        else:
            raise ValueError(f"soil={soil!r} is invalid: must be a preset name or SoilParameters")
        soil = self.soil
        randomize = self.randomize
        if not isinstance(randomize, (bool, np.bool_)):
            raise ValueError(f"randomize={randomize!r} is invalid: must be a bool")
        put("randomize", bool(randomize))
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
            put("slope_deg_range", (low, high))
        given_soil_ranges = self.soil_ranges
        ranges = _validate_soil_ranges(DEFAULT_SOIL_RANGES if given_soil_ranges is None
                                       else given_soil_ranges)
        put("soil_ranges", None if given_soil_ranges is None else ranges)
        try:
            wheel = WheelGeometry(rover.wheel_radius_m, rover.wheel_width_m,
                                  self.grouser_height_m, self.grouser_count)
        except ValueError as e:
            raise ValueError(str(e)) from None
        put("grouser_height_m", wheel.grouser_height_m)
        put("grouser_count", wheel.grouser_count)
        contact_model, model_name = self.contact_model, self.contact_model_name
        put("contact_model", resolve_contact_model(contact_model))
        # a name kept by dataclasses.replace stays only while it still names this model
        put("contact_model_name", contact_model if isinstance(contact_model, str) else (
            model_name if model_name is not None
            and CONTACT_MODELS.get(model_name) == contact_model else None))
        n1_range = self.n1_range
        if n1_range is not None:
            put("n1_range", pair("n1_range", n1_range))
            for v in self.n1_range:
                try:
                    dataclasses.replace(soil, n1=v)
                except ValueError as e:
                    raise ValueError(f"n1_range={n1_range!r} is invalid: {e}") from None
        # Each field is validated on its own, so the all-low and all-high soils bound them all.
        # The default ranges are checked only when they are used (randomize=True): a valid soil
        # near a physical bound (SOIL_BOUNDS) must not be rejected for factors never applied.
        # Ranges the caller passed are always checked (an argument error either way). Whether
        # the soils carry the rover is checked with the gravity, once sim_config is read.
        range_soils = []
        for end in (0, 1) if self.randomize or given_soil_ranges is not None else ():
            try:
                range_soils.append(scaled_soil(soil, {k: r[end] for k, r in ranges.items()}))
            except ValueError as e:
                raise invalid("soil_ranges", ranges, str(e)) from None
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
        physics_dt_s, control_period_s = self.physics_dt_s, self.control_period_s
        put("physics_dt_s", check_physics_dt_s(rover.physics_dt_s if physics_dt_s is None
                                               else physics_dt_s))
        put("control_period_s", bounded("control_period_s", control_period_s, 0.0,
                                         MAX_CONTROL_PERIOD_S, " s", low_open=True))
        sim_config = self.sim
        hint = ""
        if sim_config is None:
            sim_config = {}
        elif isinstance(sim_config, SimConfig):
            sim_config = dataclasses.asdict(sim_config)
            hint = (" (to change physics_dt_s, change the SimConfig's too, or use "
                    "EnvConfig.with_kwargs)")
        if not isinstance(sim_config, Mapping):
            raise ValueError(f"sim_config={sim_config!r} is invalid: must be SimConfig or a dict "
                             "of its fields")
        fields = {f.name for f in dataclasses.fields(SimConfig)}
        unknown = sorted(set(sim_config) - fields)
        if unknown:
            raise ValueError(f"sim_config={dict(sim_config)!r} is invalid: unknown fields "
                             f"{unknown} (known: {sorted(fields)})")
        if "physics_dt_s" in sim_config and sim_config["physics_dt_s"] != self.physics_dt_s:
            raise ValueError(f"sim_config={dict(sim_config)!r} is invalid: its physics_dt_s "
                             f"differs from physics_dt_s={physics_dt_s!r}{hint}")
        try:
            put("sim", SimConfig.for_rover(rover, **{**sim_config,
                                                     "physics_dt_s": self.physics_dt_s}))
        except (TypeError, ValueError) as e:
            raise ValueError(f"sim_config={dict(sim_config)!r} is invalid: {e}") from None
        gravity_m_s2 = self.sim.gravity_m_s2
        model = self.contact_model
        _check_bearing("soil", given_soil, soil, wheel, gravity_m_s2, model, rover)
        physics_dt_s = self.sim.physics_dt_s
        _check_stable_step("soil", given_soil, soil, wheel, gravity_m_s2, physics_dt_s, model,
                           rover)
        if self.randomize:
            for scaled in range_soils:
                _check_bearing("soil_ranges", ranges, scaled, wheel, gravity_m_s2, model, rover)
                _check_stable_step("soil_ranges", ranges, scaled, wheel, gravity_m_s2,
                                   physics_dt_s, model, rover)
        # the physics steps of a control step (an integer number, else a ValueError)
        physics_steps_per_period(self.control_period_s, physics_dt_s, "control_period_s")
        # the action scaling validates its three fields (steering and motor limits included)
        # and is built once: the action_scaling property
        scaling = self.action_scaling
        for name in ("max_steering_deg", "max_wheel_speed_rad_s", "nominal_wheel_speed_rad_s"):
            put(name, getattr(scaling, name))
        slope_undulation_deg = self.slope_undulation_deg
        put("slope_undulation_deg", finite("slope_undulation_deg", slope_undulation_deg))
        if not undulation_ok(math.radians(self.slope_undulation_deg)):
            raise invalid("slope_undulation_deg", slope_undulation_deg,
                          f"must be in [0, {MAX_UNDULATION_DEG:g}) deg")
        # the steepest slope an episode can have (the range's top when randomizing)
        if self.randomize and self.slope_deg_range is not None:
            steepest_name, steepest_deg = "slope_deg_range[1]", self.slope_deg_range[1]
        else:
            steepest_name, steepest_deg = "slope_deg", self.slope_deg
        if not combined_slope_ok(math.radians(steepest_deg),
                                 math.radians(self.slope_undulation_deg)):
            raise invalid("slope_undulation_deg", slope_undulation_deg,
                          f"{steepest_name} + slope_undulation_deg = {steepest_deg:g} + "
                          f"{self.slope_undulation_deg:g} deg must be < "
                          f"{math.degrees(MAX_SLOPE_RAD):g} deg")
        put("slope_undulation_wavelength_m", positive("slope_undulation_wavelength_m",
                                                       self.slope_undulation_wavelength_m))
        deformable = self.deformable_terrain
        if not isinstance(deformable, (bool, np.bool_)):
            raise invalid("deformable_terrain", deformable, "must be a bool")
        put("deformable_terrain", bool(deformable))
        if self.deformable_terrain:  # the grid must fit (rover_env.deformable_terrain)
            check_grid_size(*grid_bounds_m(self.goal_distance_m, self.corridor_half_width_m,
                                           self.goal_offset_range_m, self.start_pose_noise[0]))
        sensing = self.sensing
        if isinstance(sensing, SensorNoise):
            put("sensing_name", self.sensing_name if self.sensing_name is not None
                and SENSOR_PRESETS.get(self.sensing_name) == sensing else None)
        elif isinstance(sensing, str) and sensing in SENSOR_PRESETS:
            put("sensing_name", sensing)
            put("sensing", SENSOR_PRESETS[sensing])
        else:
            raise ValueError(f"sensing={sensing!r} is invalid: must be SensorNoise or one of "
                             f"{sorted(SENSOR_PRESETS)}")
        traction_margin_range = self.traction_margin_range
        if traction_margin_range is not None:
            try:
                low, high = traction_margin_range
            except (TypeError, ValueError):
                low = high = None
            if not (is_real(low) and is_real(high)):
                raise invalid("traction_margin_range", traction_margin_range,
                              "must be a pair (low, high)")
            low, high = float(low), float(high)
            if not (math.isfinite(low) and low <= high) or math.isnan(high):
                raise ValueError(f"traction_margin_range={traction_margin_range!r} is invalid: "
                                 "low must be finite and <= high (high may be inf)")
            if low < 0.0:
                raise ValueError(f"traction_margin_range={traction_margin_range!r} is invalid: "
                                 "margins are >= 0")
            put("traction_margin_range", (low, high))
        put("reward_weights", _validate_reward_weights(self.reward_weights))
        if self.render_mode not in RENDER_MODES:
            raise ValueError(
                f"render_mode={self.render_mode!r} is invalid: must be one of "
                f"{list(RENDER_MODES)}"
            )
        for name in ("render_width", "render_height"):
            value = getattr(self, name)
            if not is_int(value) or not 1 <= value <= MAX_RENDER_PX:
                raise invalid(name, value, f"must be an int in [1, {MAX_RENDER_PX}]")
            put(name, int(value))

    # ------------------------------------------------------------------ derived settings
    @functools.cached_property
    def action_scaling(self) -> ActionScaling:
        """The action <-> command mapping of ``max_steering_deg``, ``max_wheel_speed_rad_s`` and
        ``nominal_wheel_speed_rad_s`` (built, and the three validated, in ``__post_init__``)."""
        rover = self.rover_spec
        return ActionScaling(self.max_steering_deg, self.max_wheel_speed_rad_s,
                             self.nominal_wheel_speed_rad_s, rover.n_steered, rover.n_wheels,
                             rover.steer_axle_signs)

    @property
    def rover_spec(self) -> RoverSpec:
        """The rover's spec (its wheels, geometry and masses): ``rover`` itself or the built-in
        spec it names."""
        return self.rover if isinstance(self.rover, RoverSpec) else ROVERS[self.rover]

    @functools.cached_property
    def wheel(self) -> WheelGeometry:
        """The wheel geometry of the soil model (the rover's rim and ``grouser_*``)."""
        rover = self.rover_spec
        return WheelGeometry(rover.wheel_radius_m, rover.wheel_width_m,
                             self.grouser_height_m, self.grouser_count)

    @functools.cached_property
    def effective_soil_ranges(self) -> FrozenMapping:
        """The soil factor ranges a randomized reset draws from (``DEFAULT_SOIL_RANGES`` when
        ``soil_ranges`` is None)."""
        if self.soil_ranges is None:
            return _validate_soil_ranges(DEFAULT_SOIL_RANGES)
        return self.soil_ranges

    @functools.cached_property
    def physics_steps_per_control(self) -> int:
        """Physics steps per control step."""
        return physics_steps_per_period(self.control_period_s, self.sim.physics_dt_s)

    @functools.cached_property
    def bog_window_steps(self) -> int:
        """Control steps of the bogged-down window (at least one)."""
        return max(1, round(self.bog_window_s / self.control_period_s))

    # ------------------------------------------------------------------ keyword arguments
    @classmethod
    def kwarg_names(cls) -> tuple[str, ...]:
        """The env's keyword arguments (``gym.make`` kwargs), in order."""
        return tuple(_KWARG_OF_FIELD.get(f.name, f.name) for f in dataclasses.fields(cls)
                     if f.name not in _LABEL_FIELDS)

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> EnvConfig:
        """The config of the env's keyword arguments (``gym.make`` kwargs; ``sim_config`` is the
        field ``sim``). Unknown names are a TypeError, as for any function."""
        unknown = sorted(set(kwargs) - set(cls.kwarg_names()))
        if unknown:
            raise TypeError(f"RoverSlopeTraverseEnv got unexpected keyword argument(s) "
                            f"{unknown} (known: {list(cls.kwarg_names())})")
        return cls(**{_FIELD_OF_KWARG.get(k, k): v for k, v in kwargs.items()})

    def to_kwargs(self) -> dict[str, Any]:
        """The env's keyword arguments that build this config: ``EnvConfig.from_kwargs(
        **cfg.to_kwargs()) == cfg``. Preset names where there are ones; mappings as dicts;
        ``sim_config`` as a dict of the SimConfig fields but ``physics_dt_s`` (given on its own).
        """
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name in _LABEL_FIELDS:
                continue
            value = getattr(self, f.name)
            if f.name == "soil":
                value = self.soil_name or value
            elif f.name == "sensing":
                value = self.sensing_name or value
            elif f.name == "contact_model":
                value = self.contact_model_name or value
            elif f.name == "sim":
                value = {k: v for k, v in dataclasses.asdict(value).items()
                         if k != "physics_dt_s"}
            elif isinstance(value, FrozenMapping):
                value = dict(value)
            out[_KWARG_OF_FIELD.get(f.name, f.name)] = value
        return out

    def with_kwargs(self, **kwargs: Any) -> EnvConfig:
        """A copy with some keyword arguments changed (``gym.make`` names; the others are kept,
        the SimConfig's fields included when ``physics_dt_s`` changes)."""
        return type(self).from_kwargs(**{**self.to_kwargs(), **kwargs})

    @classmethod
    def signature_parameters(cls) -> list[inspect.Parameter]:
        """Keyword-only parameters, with defaults, of the env's arguments (for the env's
        ``__init__.__signature__``)."""
        params = []
        for f in dataclasses.fields(cls):
            if f.name in _LABEL_FIELDS:
                continue
            params.append(inspect.Parameter(_KWARG_OF_FIELD.get(f.name, f.name),
                                            inspect.Parameter.KEYWORD_ONLY, default=f.default,
                                            annotation=f.type))
        return params


#: Config fields whose env argument has another name.
_KWARG_OF_FIELD = {"sim": "sim_config"}
_FIELD_OF_KWARG = {v: k for k, v in _KWARG_OF_FIELD.items()}
#: Fields that are not env arguments (set from the preset names).
_LABEL_FIELDS = ("soil_name", "sensing_name", "contact_model_name")
