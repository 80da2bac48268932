"""The traverse task: from a start to a goal across a height map, around what is in the way.

:class:`TraverseTask` is the slope task (:mod:`rover_env.envs.task`) with another course: the
goal is a point on the map, not a line across the slope, and the rover may go around craters
and drifts to reach it. Positions are in the map's slope frame (x along the mean plane's
contours, y uphill along it), as in the slope task.

## Starting State

The rover starts at slope-frame (0, 0). The goal lies ``goal_distance_m`` away at a bearing
(from +x, positive uphill) drawn per reset from +-:data:`GOAL_BEARING_RANGE_DEG` with
``randomize=True`` (0 without); the rover heads at the bearing plus the start-yaw noise
(``start_pose_noise[1]``). The map is the config's ``height_map`` (a recipe is built per reset
on the episode's slope); then, with probability :data:`BLOCKING_CRATER_PROBABILITY`, a crater
of :data:`BLOCKING_CRATER_DIAMETER_M` is dug across the straight line, between
:data:`BLOCKING_CRATER_SPAN` of the way (those episodes need a detour), and the start and the
goal are levelled to the base plane (:data:`PAD_RADII_M`); on a soil map drawn from a recipe
the pads are also firm ground (its first soil, the crust, within the outer radius: a rover
is not landed, nor a goal set, in a drift). Each draw comes after the slope task's, from the
env's generator.

## Rewards

The slope task's five terms (``REWARD_NAMES``), with the progress the decrease of the distance
to the goal and the cross-track error the distance from the straight start-goal line.

## Episode End

In this order: ``"tipped_over"`` (as the slope task), ``"goal_reached"`` (the base within
``goal_tolerance_m`` of the goal), ``"left_map"`` (the base within :data:`MAP_EDGE_MARGIN_M`
of the map's edge or beyond), ``"bogged_down"`` (the slope task's rule on the distance travelled,
whatever the direction: a detour is no bog). ``truncated`` by the registered time limit
(``rover_env.TRAVERSE_MAX_EPISODE_STEPS``, 150 s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..config import EnvConfig
from ..height_map import HeightMapTerrain
from ..soil_map import SoilMap, SoilMapRecipe
from ..terrain_generators import CraterField
from .task import Episode, SlopeTraverseTask, child_generator

__all__ = [
    "TraverseTask",
    "TRAVERSE_TERMINATION_REASONS",
    "GOAL_BEARING_RANGE_DEG",
    "BLOCKING_CRATER_PROBABILITY",
    "BLOCKING_CRATER_DIAMETER_M",
    "BLOCKING_CRATER_SPAN",
    "MAP_EDGE_MARGIN_M",
    "PAD_RADII_M",
]

#: Values of ``info["termination_reason"]`` of the traverse (None while it runs).
TRAVERSE_TERMINATION_REASONS: tuple[str, ...] = (
    "goal_reached", "tipped_over", "left_map", "bogged_down")
#: Half-range of the goal's bearing from +x [deg] when randomizing.
GOAL_BEARING_RANGE_DEG = 30.0
#: Share of the episodes with a crater across the straight line.
BLOCKING_CRATER_PROBABILITY = 0.5
#: Diameter range of that crater [m]: deep (0.2 D) and wide enough that the paper's rover
#: (0.5 m wheelbase, 0.09 m wheels) cannot drive through its bowl.
BLOCKING_CRATER_DIAMETER_M = (1.6, 2.2)
#: Where along the straight line the crater's centre lies (fractions of the distance).
BLOCKING_CRATER_SPAN = (0.4, 0.6)
#: The blocking crater's shape (fresh simple crater: depth 0.2 D, rim 0.04 D).
BLOCKING_CRATER = CraterField(1.0, BLOCKING_CRATER_DIAMETER_M)
#: The level pads at the start and the goal: the base plane within the first radius, blended
#: into the map by the second [m].
PAD_RADII_M = (0.6, 1.2)
#: The base must stay this far inside the map [m] (half the rover's length).
MAP_EDGE_MARGIN_M = 0.3


def _pad_distances_m(episode: Episode, grid) -> tuple[np.ndarray, np.ndarray]:
    """Each node's horizontal distance [m] from the start and from the goal (the pads'
    centres; slope-frame y is along the surface, so its world y is y cos(slope))."""
    xs, ys = grid.node_x_m()[None, :], grid.node_y_m()[:, None]
    cos_a = math.cos(math.radians(episode.slope_deg))
    return tuple(np.hypot(xs - px, ys - py * cos_a)
                 for px, py in ((episode.start_x_m, episode.start_y_m),
                                (episode.goal_x_m, episode.goal_y_m)))


class TraverseTask(SlopeTraverseTask):
    """Episode draw, reward and termination of the traverse (module docstring) for one
    config, which must have a ``height_map`` holding every goal it can draw."""

    def __init__(self, config: EnvConfig) -> None:
        height_map = config.terrain.height_map
        if height_map is None:
            raise ValueError("height_map=None is invalid for the traverse: it needs a height "
                             "map (a HeightMapTerrain, a TerrainRecipe or a preset name)")
        x_min, x_max, y_min, y_max = height_map.grid.extent_m
        d = config.task.goal_distance_m
        reach = d + config.task.goal_tolerance_m + MAP_EDGE_MARGIN_M
        bearing = math.radians(GOAL_BEARING_RANGE_DEG) if config.task.randomize else 0.0
        need = (-MAP_EDGE_MARGIN_M, reach, -reach * math.sin(bearing) - MAP_EDGE_MARGIN_M,
                reach * math.sin(bearing) + MAP_EDGE_MARGIN_M)
        if not (x_min <= need[0] and need[1] <= x_max and y_min <= need[2] and need[3] <= y_max):
            raise ValueError(
                f"goal_distance_m={d!r} is invalid with this height_map: its map, x in "
                f"[{x_min:g}, {x_max:g}] m and y in [{y_min:g}, {y_max:g}] m, must hold every "
                f"goal and the start, x in [{need[0]:g}, {need[1]:g}] m and y in "
                f"[{need[2]:g}, {need[3]:g}] m")
        self._start_xy_m = np.zeros(2)
        self._goal_xy_m = np.array([d, 0.0])
        self._distance_prev_m = d
        self._last_xy_m = np.zeros(2)
        #: Distance the base has travelled this episode [m] (what the bog-down rule watches).
        self._odometer_m = 0.0
        super().__init__(config)

    # ------------------------------------------------------------------ the episode
    def draw_episode(self, rng: np.random.Generator) -> Episode:
        """The slope task's draw (slope, soil, start pose, maps), then the goal's bearing
        (randomizing) and the blocking crater (a recipe's map), each from ``rng``."""
        episode = super().draw_episode(rng)
        d = self.config.task.goal_distance_m
        bearing = 0.0
        if self.config.task.randomize:
            limit = math.radians(GOAL_BEARING_RANGE_DEG)
            bearing = float(rng.uniform(-limit, limit))
        episode = dataclasses.replace(
            episode, goal_x_m=d * math.cos(bearing), goal_y_m=d * math.sin(bearing),
            start_x_m=0.0, start_y_m=0.0, start_yaw_rad=episode.start_yaw_rad + bearing)
        if not isinstance(self.config.terrain.height_map, HeightMapTerrain):  # a recipe's map
            episode = dataclasses.replace(episode, terrain=self._course_map(episode,
                                                                            child_generator(rng)))
        if isinstance(self.config.soil.soil_map, SoilMapRecipe):
            episode = dataclasses.replace(episode, soil_map=self._firm_pads(episode))
        return episode

    def _firm_pads(self, episode: Episode) -> SoilMap:
        """The episode's soil map with its first soil (the crust) within the outer pad radius
        of the start and the goal."""
        soil_map = episode.soil_map
        grid = soil_map.grid
        indices = soil_map.indices.copy()
        for r in _pad_distances_m(episode, grid):
            indices[r <= PAD_RADII_M[1]] = 0
        return SoilMap(indices, soil_map.soils, grid.cell_size_m, grid.origin_m)

    def _course_map(self, episode: Episode, rng: np.random.Generator) -> HeightMapTerrain:
        """The episode's map with, drawn from ``rng`` (probability, diameter, place), a crater
        across the straight start-goal line, and the start and the goal on level pads (the
        base plane within :data:`PAD_RADII_M`: a rover is not placed on a rock or a crater
        wall, a goal is not at the bottom of a bowl)."""
        terrain = episode.terrain
        grid = terrain.grid
        xs, ys = grid.node_x_m()[None, :], grid.node_y_m()[:, None]
        cos_a = math.cos(math.radians(episode.slope_deg))
        heights = terrain.heights_m.astype(float)
        if rng.uniform() < BLOCKING_CRATER_PROBABILITY:
            diameter_m = float(rng.uniform(*BLOCKING_CRATER_DIAMETER_M))
            u = float(rng.uniform(*BLOCKING_CRATER_SPAN))
            cx, cy = u * episode.goal_x_m, u * episode.goal_y_m * cos_a  # world (y horizontal)
            heights = heights + BLOCKING_CRATER.profile_m(
                np.hypot(xs - cx, ys - cy) / (diameter_m / 2), diameter_m)
        plane = ys * math.tan(math.radians(episode.slope_deg))  # (ny, 1), broadcast
        inner, outer = PAD_RADII_M
        for r in _pad_distances_m(episode, grid):
            w = np.clip((r - inner) / (outer - inner), 0.0, 1.0)
            w = w * w * (3.0 - 2.0 * w)  # smoothstep: the pad's edge has no kink
            heights = plane + w * (heights - plane)
        return HeightMapTerrain(heights, grid.cell_size_m, grid.origin_m,
                                terrain.collision_cell_size_m)

    def start_episode(self, episode: Episode, x_m: float, energy_j: float) -> None:
        """Begin ``episode``: the course is the straight line from its start to its goal."""
        super().start_episode(episode, x_m, energy_j)
        self._start_xy_m = np.array([episode.start_x_m, episode.start_y_m])
        self._goal_xy_m = np.array([episode.goal_x_m, episode.goal_y_m])
        self._distance_prev_m = float(np.linalg.norm(self._goal_xy_m - self._start_xy_m))
        self._last_xy_m = self._start_xy_m.copy()
        self._odometer_m = 0.0
        self.bog_down.reset(0.0)

    # ------------------------------------------------------------------ a control step
    def distance_to_goal_m(self, frame: dict) -> float:
        """Distance from the base at slope frame ``frame`` to the goal [m]."""
        return math.hypot(self._goal_xy_m[0] - frame["x_m"], self._goal_xy_m[1] - frame["y_m"])

    def cross_track_error_m(self, frame: dict) -> float:
        """Distance from the straight start-goal line [m]."""
        line = self._goal_xy_m - self._start_xy_m
        norm = float(np.linalg.norm(line))
        dx, dy = frame["x_m"] - self._start_xy_m[0], frame["y_m"] - self._start_xy_m[1]
        return abs(line[0] * dy - line[1] * dx) / norm if norm > 0 else math.hypot(dx, dy)

    def after_step(self, frame: dict, energy_j: float, slip_ratio: np.ndarray
                   ) -> tuple[float, dict[str, float], str | None]:
        """``(reward, reward_info, termination_reason)`` of the control step that ended at
        ``frame`` (module docstring)."""
        distance = self.distance_to_goal_m(frame)
        here = np.array([frame["x_m"], frame["y_m"]])
        self._odometer_m += float(np.linalg.norm(here - self._last_xy_m))
        self._last_xy_m = here
        self.bog_down.record(self._odometer_m, float(np.mean(slip_ratio)))
        reason = self._reason(frame, distance)
        reward, reward_info = self.reward(self._distance_prev_m - distance,
                                          self.cross_track_error_m(frame),
                                          energy_j - self._energy_prev_j, reason)
        self._distance_prev_m = distance
        self._energy_prev_j = energy_j
        return reward, reward_info, reason

    def _reason(self, frame: dict, distance_m: float) -> str | None:
        task = self.config.task
        if self.tipped_over(frame):
            return "tipped_over"
        if distance_m <= task.goal_tolerance_m:
            return "goal_reached"
        x_min, x_max, y_min, y_max = self.episode.terrain.grid.extent_m
        wx, wy = frame["x_m"], frame["world_y_m"]
        m = MAP_EDGE_MARGIN_M
        if not (x_min + m <= wx <= x_max - m and y_min + m <= wy <= y_max - m):
            return "left_map"
        if self.bog_down.bogged_down(self._odometer_m):
            return "bogged_down"
        return None
