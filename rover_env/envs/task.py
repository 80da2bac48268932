"""The slope-traverse task apart from the Gymnasium plumbing (dm_control's Task/Physics split).

:class:`SlopeTraverseTask` holds one :class:`~rover_env.config.EnvConfig` and decides, from
plain values the env reads off the simulation:

* what an episode is (:meth:`~SlopeTraverseTask.draw_episode`: slope and soil by rejection
  sampling on the traction margin, goal, start pose, undulation phase, the terrain object);
* what a control step earns (:meth:`~SlopeTraverseTask.reward`, ``(reward, reward_info)`` as
  MuJoCo v5's ``_get_rew``; the term names are :data:`REWARD_NAMES`);
* whether it ends the episode (:meth:`~SlopeTraverseTask.termination_reason`, one of
  :data:`TERMINATION_REASONS`), the bog-down rule being a :class:`BogDownDetector` with its
  own state.

The task never calls into the env or the simulation: data flows env -> task.

The env's Rewards, Starting State and Episode End (the sections of
:class:`rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`'s reference that this module
decides):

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
(:meth:`SlopeTraverseTask.draw_episode`). With ``randomize=False`` (default) the condition is the fixed nominal one and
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
   (0.01 m/s), or the slip ratio averaged over the wheels and that window exceeds
   ``bog_max_slip`` (0.9). (A rover that stops, drives backwards or digs in.) The rule is
   armed once the rover has made ``bog_arm_distance_m`` (0.05 m) of progress along x, or
   after ``bog_arm_time_s`` (10 s) whatever it does: a careful launch (steering first,
   creeping, backing up a little) is not ended, a rover that never gets going is
   (:class:`BogDownDetector`).

All but ``"goal_reached"`` are failures (``reward_failure``). ``truncated`` only by the time
limit: the registered ``max_episode_steps=600`` (60 s at the default 0.1 s control period;
pass ``max_episode_steps`` to ``gym.make`` when changing ``control_period_s``). The
environment itself never truncates.
"""

from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from ..config import EnvConfig, TaskConfig, scaled_soil
from ..height_map import HeightMapTerrain
from ..soil_map import SoilMap, SoilMapRecipe
from ..terrain import SlopeTerrain, Terrain
from ..terrain_generators import TerrainRecipe
from ..terramechanics import SoilParameters
from ..traction import traction_margin
from ..undulating_terrain import UndulatingSlopeTerrain

__all__ = [
    "REWARD_NAMES",
    "TERMINATION_REASONS",
    "MAX_CONDITION_DRAWS",
    "Episode",
    "BogDownDetector",
    "SlopeTraverseTask",
]

#: The reward terms, in the order they are summed; ``info`` has each under its name, and the
#: weight of ``reward_<term>`` is ``reward_weights[<term>]``.
REWARD_NAMES: tuple[str, ...] = ("reward_progress", "reward_cross_track", "reward_energy",
                                 "reward_success", "reward_failure")

#: Values of ``info["termination_reason"]`` (None while the episode runs or when it is
#: truncated by the time limit). All but "goal_reached" are failures.
TERMINATION_REASONS: tuple[str, ...] = (
    "goal_reached",
    "missed_goal",
    "slid_downhill",
    "left_corridor_uphill",
    "tipped_over",
    "bogged_down",
)

#: Most draws rejection sampling may take to meet ``traction_margin_range``.
MAX_CONDITION_DRAWS = 1000


@dataclasses.dataclass(frozen=True)
class Episode:
    """What a reset decides before the rover moves (all positions in the slope frame)."""

    slope_deg: float
    soil: SoilParameters
    #: Traction margin of slope and soil (:func:`rover_env.traction.traction_margin`).
    traction_margin: float
    goal_x_m: float
    goal_y_m: float
    start_x_m: float
    #: Start y, measured along the surface (uphill).
    start_y_m: float
    start_yaw_rad: float
    #: Phase of the rough slope's undulation (0 on a uniform slope).
    undulation_phase_rad: float
    #: The ground the wheels' soil contact reads.
    terrain: Terrain = dataclasses.field(compare=False, repr=False)
    #: Which soil lies where (the config's soil map, or the episode's draw of its recipe);
    #: None: ``soil`` everywhere.
    soil_map: SoilMap | None = dataclasses.field(default=None, compare=False, repr=False)


def child_generator(rng: np.random.Generator) -> np.random.Generator:
    """A generator seeded by one draw of ``rng`` (a map's own stream: its size does not shift
    the draws after it)."""
    return np.random.default_rng(int(rng.integers(2**63)))


class BogDownDetector:
    """The bogged-down rule (module docstring, "Episode End" 5) with its state: the arm and the
    windows of x and mean slip ratio over the last ``window_steps`` control steps.

    Call :meth:`reset` at the start of an episode, :meth:`record` after every control step and
    :meth:`bogged_down` when the rule is to be checked (it arms the rule first).
    """

    def __init__(self, window_steps: int, control_period_s: float, min_speed_m_s: float,
                 max_slip: float, arm_distance_m: float, arm_time_s: float) -> None:
        self.window_steps = window_steps
        self.control_period_s = control_period_s
        self.min_speed_m_s = min_speed_m_s
        self.max_slip = max_slip
        self.arm_distance_m = arm_distance_m
        self.arm_time_s = arm_time_s
        self._x_history_m: collections.deque[float] = collections.deque(maxlen=window_steps + 1)
        self._slip_history: collections.deque[float] = collections.deque(maxlen=window_steps)
        self._x_start_m = 0.0
        self.steps = 0
        #: The control step at which the rule was armed, or None.
        self.armed_step: int | None = None

    @classmethod
    def of_config(cls, task: TaskConfig) -> BogDownDetector:
        """The detector of a config's task section."""
        return cls(task.bog_window_steps, task.control_period_s, task.bog_min_speed_m_s,
                   task.bog_max_slip, task.bog_arm_distance_m, task.bog_arm_time_s)

    def reset(self, x_m: float) -> None:
        """A new episode starting at slope-frame x ``x_m``: disarmed, empty windows."""
        self._x_history_m.clear()
        self._x_history_m.append(x_m)
        self._slip_history.clear()
        self._x_start_m = x_m
        self.steps = 0
        self.armed_step = None

    def record(self, x_m: float, mean_slip_ratio: float) -> None:
        """The x and the wheels' mean slip ratio at the end of a control step."""
        self.steps += 1
        self._x_history_m.append(x_m)
        self._slip_history.append(mean_slip_ratio)

    def bogged_down(self, x_m: float) -> bool:
        """Arm the rule if due (progress >= ``arm_distance_m`` or time >= ``arm_time_s``), then
        whether the armed rule holds over a full window."""
        if self.armed_step is None and (
                x_m - self._x_start_m >= self.arm_distance_m
                or self.steps * self.control_period_s >= self.arm_time_s - 1e-9):
            self.armed_step = self.steps
        if self.armed_step is None or self.steps < self.window_steps:
            return False
        window_s = self.window_steps * self.control_period_s
        speed = (self._x_history_m[-1] - self._x_history_m[0]) / window_s
        return bool(speed < self.min_speed_m_s or np.mean(self._slip_history) > self.max_slip)


class SlopeTraverseTask:
    """Episode draw, reward and termination of one :class:`~rover_env.config.EnvConfig`
    (module docstring). ``bog_down`` is the episode's :class:`BogDownDetector`."""

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.bog_down = BogDownDetector.of_config(config.task)
        #: The current episode (:meth:`start_episode`; before it, the nominal one).
        self.episode = self.nominal_episode()
        self._x_prev_m = 0.0
        self._energy_prev_j = 0.0

    # ------------------------------------------------------------------ the episode
    def traction_margin(self, slope_deg: float, soil: SoilParameters) -> float:
        """Traction margin of the rover on ``soil`` at ``slope_deg`` (this config's wheel and
        gravity), on the paper's contact model whatever ``contact_model`` is: the margin defines
        a condition's draw, so a seed draws the same slope, soil and goal under every contact
        model and models compare on the same episodes."""
        rover = self.config.rover
        return traction_margin(soil, rover.wheel, math.radians(slope_deg), rover.spec.mass_kg,
                               self.config.sim.gravity_m_s2, n_wheels=rover.spec.n_wheels)

    def nominal_episode(self) -> Episode:
        """The episode of ``randomize=False``: nominal slope and soil, goal straight ahead,
        start at the origin heading +x; a height-map or soil-map recipe drawn from a
        generator of seed 0 (a reset draws them from the env's)."""
        return self._nominal_episode(np.random.default_rng(0))

    def _nominal_episode(self, rng: np.random.Generator) -> Episode:
        """The nominal episode on maps drawn from ``rng`` (no draw without a recipe)."""
        slope_deg, soil = self._fixed_slope_deg(), self.config.soil.nominal
        return self._with_maps(Episode(slope_deg, soil, self.traction_margin(slope_deg, soil),
                                       self.config.task.goal_distance_m, 0.0, 0.0, 0.0, 0.0,
                                       0.0, self._terrain(slope_deg, 0.0)), rng)

    def draw_episode(self, rng: np.random.Generator) -> Episode:
        """The episode of the next reset. Without ``randomize`` the nominal one (no draw);
        with it, in this fixed order (so that a seed always gives the same episode): slope and
        soil, redrawn until their traction margin is in ``traction_margin_range``; goal y;
        start x, y; start yaw; the undulation phase (rough slopes only). Then, randomizing or
        not, a height-map recipe's map and a soil-map recipe's map, each from one draw of a
        seed for its own generator (none for the default flat-slope config)."""
        task = self.config.task
        if not task.randomize:
            return self._nominal_episode(rng)
        slope_deg, soil, margin = self._draw_slope_and_soil_in_margin(rng)
        goal_y = float(rng.uniform(-task.goal_offset_range_m, task.goal_offset_range_m))
        xy_noise_m, yaw_noise_deg = task.start_pose_noise
        x0, y0 = (float(v) for v in rng.uniform(-xy_noise_m, xy_noise_m, 2))
        yaw0 = math.radians(float(rng.uniform(-yaw_noise_deg, yaw_noise_deg)))
        rough = self.config.terrain.slope_undulation_deg > 0.0
        phase = float(rng.uniform(0.0, 2.0 * math.pi)) if rough else 0.0
        return self._with_maps(Episode(slope_deg, soil, margin, task.goal_distance_m, goal_y, x0,
                                       y0, yaw0, phase, self._terrain(slope_deg, phase)), rng)

    def _fixed_slope_deg(self) -> float:
        """The slope without a draw: a fixed height map's own (along y), else ``slope_deg``."""
        height_map = self.config.terrain.height_map
        if isinstance(height_map, HeightMapTerrain):
            return abs(math.degrees(height_map.slope_along_y_rad))
        return self.config.terrain.slope_deg

    def _with_maps(self, episode: Episode, rng: np.random.Generator) -> Episode:
        """``episode`` on the config's maps: a height-map recipe built at the episode's slope
        and a soil-map recipe, each from a generator seeded by one draw of ``rng``."""
        height_map, soil_map = self.config.terrain.height_map, self.config.soil.soil_map
        if isinstance(height_map, TerrainRecipe):
            recipe = dataclasses.replace(height_map, slope_deg=episode.slope_deg)
            episode = dataclasses.replace(episode, terrain=recipe.build(child_generator(rng)))
        if isinstance(soil_map, SoilMapRecipe):
            soil_map = soil_map.build(child_generator(rng))
        return episode if soil_map is None else dataclasses.replace(episode, soil_map=soil_map)

    def _draw_slope_and_soil_in_margin(self, rng: np.random.Generator
                                       ) -> tuple[float, SoilParameters, float]:
        margins = self.config.task.traction_margin_range
        low, high = margins or (-math.inf, math.inf)
        for _ in range(MAX_CONDITION_DRAWS):
            slope_deg, soil = self._draw_slope_and_soil(rng)
            margin = self.traction_margin(slope_deg, soil)
            if low <= margin <= high:
                return slope_deg, soil, margin
        raise RuntimeError(
            f"traction_margin_range={margins!r}: no slope and soil in "
            f"{MAX_CONDITION_DRAWS} draws from "
            f"slope_deg_range={self.config.terrain.slope_deg_range!r} "
            f"and soil_ranges has a traction margin in it"
        )

    def _draw_slope_and_soil(self, rng: np.random.Generator) -> tuple[float, SoilParameters]:
        """One draw of the slope [deg] and soil (uniform, in a fixed order: slope, each soil
        factor, n1); a fixed height map keeps its own slope."""
        terrain, soil_config = self.config.terrain, self.config.soil
        slope_deg = self._fixed_slope_deg()
        if terrain.slope_deg_range is not None and not isinstance(terrain.height_map,
                                                                  HeightMapTerrain):
            slope_deg = float(rng.uniform(*terrain.slope_deg_range))
        ranges = soil_config.effective_ranges
        factors = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in ranges.items()}
        try:
            soil = scaled_soil(soil_config.nominal, factors)
        except ValueError as e:
            raise ValueError(f"soil_ranges={ranges!r} gave an invalid soil: {e}") from e
        if soil_config.n1_range is not None:
            soil = dataclasses.replace(soil, n1=float(rng.uniform(*soil_config.n1_range)))
        return slope_deg, soil

    def _terrain(self, slope_deg: float, phase_rad: float) -> Terrain:
        """The ground of an episode: a fixed height map, else the (undulating) slope (a
        height-map recipe replaces it in :meth:`_with_maps`)."""
        terrain = self.config.terrain
        if isinstance(terrain.height_map, HeightMapTerrain):
            return terrain.height_map
        if terrain.slope_undulation_deg > 0.0:
            return UndulatingSlopeTerrain(math.radians(slope_deg),
                                          math.radians(terrain.slope_undulation_deg),
                                          terrain.slope_undulation_wavelength_m, phase_rad)
        return SlopeTerrain(math.radians(slope_deg))

    # ------------------------------------------------------------------ the episode's state
    def start_episode(self, episode: Episode, x_m: float, energy_j: float) -> None:
        """Begin ``episode`` with the rover at slope-frame x ``x_m`` and the sim's drive energy
        at ``energy_j``."""
        self.episode = episode
        self._x_prev_m = x_m
        self._energy_prev_j = energy_j
        self.bog_down.reset(x_m)

    def after_step(self, frame: dict, energy_j: float, slip_ratio: np.ndarray
                   ) -> tuple[float, dict[str, float], str | None]:
        """``(reward, reward_info, termination_reason)`` of the control step that ended at
        slope frame ``frame``, sim drive energy ``energy_j`` and per-wheel ``slip_ratio``."""
        episode = self.episode
        x_m = frame["x_m"]
        self.bog_down.record(x_m, float(np.mean(slip_ratio)))
        reason = self.termination_reason(episode, frame)
        reward, reward_info = self.reward(x_m - self._x_prev_m, self.cross_track_error_m(frame),
                                          energy_j - self._energy_prev_j, reason)
        self._x_prev_m = x_m
        self._energy_prev_j = energy_j
        return reward, reward_info, reason

    def cross_track_error_m(self, frame: dict) -> float:
        """How far the rover at slope frame ``frame`` is off its course: |y - y_g|."""
        return abs(frame["y_m"] - self.episode.goal_y_m)

    # ------------------------------------------------------------------ a control step
    def tipped_over(self, frame: dict) -> bool:
        """|roll| or |pitch| relative to the surface above ``max_tilt_deg``."""
        max_tilt = math.radians(self.config.task.max_tilt_deg)
        return abs(frame["roll_rad"]) > max_tilt or abs(frame["pitch_rad"]) > max_tilt

    def termination_reason(self, episode: Episode, frame: dict) -> str | None:
        """The first end condition that holds (module docstring, "Episode End"), or None.
        ``frame`` is the slope frame after the step, already recorded in ``bog_down``."""
        task = self.config.task
        if self.tipped_over(frame):
            return "tipped_over"
        dy = frame["y_m"] - episode.goal_y_m
        if frame["x_m"] >= episode.goal_x_m:
            return "goal_reached" if abs(dy) <= task.goal_tolerance_m else "missed_goal"
        if dy < -task.corridor_half_width_m:
            return "slid_downhill"
        if dy > task.corridor_half_width_m:
            return "left_corridor_uphill"
        if self.bog_down.bogged_down(frame["x_m"]):
            return "bogged_down"
        return None

    def reward(self, progress_m: float, cross_track_error_m: float, energy_j: float,
               reason: str | None) -> tuple[float, dict[str, float]]:
        """``(reward, reward_info)`` of a control step (module docstring, "Rewards"):
        ``progress_m`` along x and ``energy_j`` of drive energy during the step,
        ``cross_track_error_m`` = |y - y_g| after it, ``reason`` its termination reason."""
        task = self.config.task
        w = task.reward_weights
        failed = reason is not None and reason != "goal_reached"
        terms = {
            "reward_progress": w["progress"] * progress_m,
            "reward_cross_track": -w["cross_track"] * cross_track_error_m * task.control_period_s,
            "reward_energy": -w["energy"] * energy_j,
            "reward_success": w["success"] if reason == "goal_reached" else 0.0,
            "reward_failure": -w["failure"] if failed else 0.0,
        }
        reward = 0.0
        for name in REWARD_NAMES:  # summed in this order, term by term
            reward += terms[name]
        return float(reward), terms

    @staticmethod
    def zero_reward_info() -> dict[str, float]:
        """The reward terms of a reset (all 0)."""
        return dict.fromkeys(REWARD_NAMES, 0.0)
