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
"""

from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from ..config import EnvConfig, scaled_soil
from ..terrain import SlopeTerrain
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
    terrain: SlopeTerrain = dataclasses.field(compare=False, repr=False)


class BogDownDetector:
    """The bogged-down rule (env docstring, "Episode End" 5) with its state: the arm and the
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
    def of_config(cls, config: EnvConfig) -> BogDownDetector:
        return cls(config.bog_window_steps, config.control_period_s, config.bog_min_speed_m_s,
                   config.bog_max_slip, config.bog_arm_distance_m, config.bog_arm_time_s)

    def reset(self, x_m: float) -> None:
        """A new episode starting at slope-frame x ``x_m``: disarmed, empty windows."""
        self._x_history_m.clear()
        self._x_history_m.append(x_m)
        self._slip_history.clear()
        self._x_start_m = x_m
        self.steps = 0
        self.armed_step = None

    def record(self, x_m: float, mean_slip_ratio: float) -> None:
        """The x and four-wheel mean slip ratio at the end of a control step."""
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
        self.bog_down = BogDownDetector.of_config(config)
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
        rover = self.config.rover_spec
        return traction_margin(soil, self.config.wheel, math.radians(slope_deg), rover.mass_kg,
                               self.config.sim.gravity_m_s2, n_wheels=rover.n_wheels)

    def nominal_episode(self) -> Episode:
        """The episode of ``randomize=False``: nominal slope and soil, goal straight ahead,
        start at the origin heading +x."""
        cfg = self.config
        return Episode(cfg.slope_deg, cfg.soil, self.traction_margin(cfg.slope_deg, cfg.soil),
                       cfg.goal_distance_m, 0.0, 0.0, 0.0, 0.0, 0.0, self._terrain(cfg.slope_deg, 0.0))

    def draw_episode(self, rng: np.random.Generator) -> Episode:
        """The episode of the next reset. Without ``randomize`` the nominal one (no draw);
        with it, in this fixed order (so that a seed always gives the same episode): slope and
        soil, redrawn until their traction margin is in ``traction_margin_range``; goal y;
        start x, y; start yaw; the undulation phase (rough slopes only)."""
        cfg = self.config
        if not cfg.randomize:
            return self.nominal_episode()
        slope_deg, soil, margin = self._draw_slope_and_soil_in_margin(rng)
        goal_y = float(rng.uniform(-cfg.goal_offset_range_m, cfg.goal_offset_range_m))
        xy_noise_m, yaw_noise_deg = cfg.start_pose_noise
        x0, y0 = (float(v) for v in rng.uniform(-xy_noise_m, xy_noise_m, 2))
        yaw0 = math.radians(float(rng.uniform(-yaw_noise_deg, yaw_noise_deg)))
        phase = float(rng.uniform(0.0, 2.0 * math.pi)) if cfg.slope_undulation_deg > 0.0 else 0.0
        return Episode(slope_deg, soil, margin, cfg.goal_distance_m, goal_y, x0, y0, yaw0, phase,
                       self._terrain(slope_deg, phase))

    def _draw_slope_and_soil_in_margin(self, rng: np.random.Generator
                                       ) -> tuple[float, SoilParameters, float]:
        cfg = self.config
        low, high = cfg.traction_margin_range or (-math.inf, math.inf)
        for _ in range(MAX_CONDITION_DRAWS):
            slope_deg, soil = self._draw_slope_and_soil(rng)
            margin = self.traction_margin(slope_deg, soil)
            if low <= margin <= high:
                return slope_deg, soil, margin
        raise RuntimeError(
            f"traction_margin_range={cfg.traction_margin_range!r}: no slope and soil in "
            f"{MAX_CONDITION_DRAWS} draws from slope_deg_range={cfg.slope_deg_range!r} "
            f"and soil_ranges has a traction margin in it"
        )

    def _draw_slope_and_soil(self, rng: np.random.Generator) -> tuple[float, SoilParameters]:
        """One draw of the slope [deg] and soil (uniform, in a fixed order: slope, each soil
        factor, n1)."""
        cfg = self.config
        slope_deg = cfg.slope_deg
        if cfg.slope_deg_range is not None:
            slope_deg = float(rng.uniform(*cfg.slope_deg_range))
        ranges = cfg.effective_soil_ranges
        factors = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in ranges.items()}
        try:
            soil = scaled_soil(cfg.soil, factors)
        except ValueError as e:
            raise ValueError(f"soil_ranges={ranges!r} gave an invalid soil: {e}") from e
        if cfg.n1_range is not None:
            soil = dataclasses.replace(soil, n1=float(rng.uniform(*cfg.n1_range)))
        return slope_deg, soil

    def _terrain(self, slope_deg: float, phase_rad: float) -> SlopeTerrain:
        cfg = self.config
        if cfg.slope_undulation_deg > 0.0:
            return UndulatingSlopeTerrain(math.radians(slope_deg),
                                          math.radians(cfg.slope_undulation_deg),
                                          cfg.slope_undulation_wavelength_m, phase_rad)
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
        reward, reward_info = self.reward(x_m - self._x_prev_m, abs(frame["y_m"] - episode.goal_y_m),
                                          energy_j - self._energy_prev_j, reason)
        self._x_prev_m = x_m
        self._energy_prev_j = energy_j
        return reward, reward_info, reason

    # ------------------------------------------------------------------ a control step
    def termination_reason(self, episode: Episode, frame: dict) -> str | None:
        """The first end condition that holds (env docstring, "Episode End"), or None.
        ``frame`` is the slope frame after the step, already recorded in ``bog_down``."""
        cfg = self.config
        max_tilt = math.radians(cfg.max_tilt_deg)
        if abs(frame["roll_rad"]) > max_tilt or abs(frame["pitch_rad"]) > max_tilt:
            return "tipped_over"
        dy = frame["y_m"] - episode.goal_y_m
        if frame["x_m"] >= episode.goal_x_m:
            return "goal_reached" if abs(dy) <= cfg.goal_tolerance_m else "missed_goal"
        if dy < -cfg.corridor_half_width_m:
            return "slid_downhill"
        if dy > cfg.corridor_half_width_m:
            return "left_corridor_uphill"
        if self.bog_down.bogged_down(frame["x_m"]):
            return "bogged_down"
        return None

    def reward(self, progress_m: float, cross_track_error_m: float, energy_j: float,
               reason: str | None) -> tuple[float, dict[str, float]]:
        """``(reward, reward_info)`` of a control step (env docstring, "Rewards"):
        ``progress_m`` along x and ``energy_j`` of drive energy during the step,
        ``cross_track_error_m`` = |y - y_g| after it, ``reason`` its termination reason."""
        cfg = self.config
        w = cfg.reward_weights
        failed = reason is not None and reason != "goal_reached"
        terms = {
            "reward_progress": w["progress"] * progress_m,
            "reward_cross_track": -w["cross_track"] * cross_track_error_m * cfg.control_period_s,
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
