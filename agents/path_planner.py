"""A classical traverse baseline: A* over a cost map of the privileged map, followed by the
slip-compensating controller, the way flight rovers drive (a local map, a path through it, a
path follower).

* :func:`cost_map`: on a coarse grid over the episode's height map (``cell_m``), the terrain's
  relief under the rover's footprint (highest minus lowest ground within ``footprint_m``,
  after removing the mean plane), its tilt beyond the mean slope, and the soil (a drift of the
  soil map costs more); cells whose relief exceeds ``max_relief_m`` or whose tilt exceeds
  ``max_tilt_deg`` are impassable.
* :func:`astar`: the cheapest 8-connected path through it (cost = length x (1 + cell cost +
  a climbing cost on the move's uphill grade; no move steeper than ``max_climb_deg``),
  its corners cut where a straight leg crosses nothing costlier (:func:`shortcut`).
* :class:`PathFollowingController`: at each control step, the point ``lookahead_m`` ahead along
  the path replaces the goal the :class:`~agents.closed_loop.SlipCompensatingController`
  steers to; the last ``lookahead_m`` aims at the goal itself. On a terrain without a map
  (the slope task's plane) the cost map spans the start and the goal.

Privileged: it reads the episode's map, soil map and the rover's pose from the env (what a
rover's stereo map and localization give, without their errors).
"""

from __future__ import annotations

import dataclasses
import heapq
import math

import numpy as np
from scipy import ndimage

from rover_env.envs.observation import observation_layout, observation_table

from .closed_loop import SlipCompensatingController

__all__ = ["CostMapSettings", "cost_map", "astar", "shortcut", "PathFollowingController"]

#: The share of the crab angle the follower's controller takes by its heading: all of it, the
#: body turns to the path (selected on traverse seeds 320000-320049,
#: ``python -m train.studies.tune_path_follower``; docs/experiments/terrain_maps.md).
HEADING_SHARE = 1.0
#: On a terrain without a map (the plane slope), the cost map spans the start and the goal
#: with this margin [m].
PLANE_MARGIN_M = 1.0
#: The 8 moves of the grid search: (d_row, d_col, length in cells).
_MOVES = tuple((dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
               if dr or dc)


@dataclasses.dataclass(frozen=True)
class CostMapSettings:
    """How :func:`cost_map` weighs the ground. Defaults sized for the paper's rover (0.09 m
    wheels, 0.5 m x 0.6 m footprint): a relief of 0.12 m under it (a wheel radius and a half,
    a crater wall) stops it, so does a tilt 20 deg beyond the mean slope.

    Attributes:
        cell_m: grid cell [m].
        footprint_m: half-size of the square window the relief is taken over [m].
        max_relief_m: relief above which a cell is impassable [m].
        max_tilt_deg: tilt beyond the mean slope above which a cell is impassable [deg].
        relief_cost_per_m: cost per metre of relief.
        tilt_cost_per_rad: cost per radian of tilt beyond the mean slope.
        soil_costs: extra cost of each soil index of the soil map (missing: 0).
        climb_cost_per_grade: cost of a move per unit of its uphill grade (rise over run):
            climbing a loose slope takes the drawbar pull a contour traverse keeps for steering.
        max_climb_deg: steepest climb a move may take [deg] (the paper's rover slips to a stop
            climbing its 10-15 deg test slopes head-on).
    """

    cell_m: float = 0.1
    footprint_m: float = 0.3
    max_relief_m: float = 0.12
    max_tilt_deg: float = 20.0
    relief_cost_per_m: float = 20.0
    tilt_cost_per_rad: float = 5.0
    soil_costs: tuple[float, ...] = (0.0, 4.0)
    climb_cost_per_grade: float = 20.0
    max_climb_deg: float = 12.0


def cost_map(terrain, slope_deg: float, soil_map=None, settings: CostMapSettings = CostMapSettings(),
             extent_m: tuple[float, float, float, float] | None = None
             ) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """The cost of every cell of a coarse grid over ``extent_m`` (x_min, x_max, y_min, y_max;
    default: ``terrain``'s map) (module docstring): ``(cost (ny, nx), height (ny, nx) [m],
    (x0, y0))``, world coordinates of cell [0, 0]'s centre, ``inf`` where impassable."""
    x_min, x_max, y_min, y_max = terrain.grid.extent_m if extent_m is None else extent_m
    c = settings.cell_m
    xs = np.arange(x_min + c / 2, x_max, c)
    ys = np.arange(y_min + c / 2, y_max, c)
    gx, gy = np.meshgrid(xs, ys)
    height = terrain.height_m(gx, gy)
    relief = height - gy * math.tan(math.radians(slope_deg))
    window = 2 * int(round(settings.footprint_m / c)) + 1
    span = ndimage.maximum_filter(relief, window) - ndimage.minimum_filter(relief, window)
    dz_dy, dz_dx = np.gradient(relief, c)
    tilt = np.arctan(np.hypot(dz_dx, dz_dy))
    cost = settings.relief_cost_per_m * span + settings.tilt_cost_per_rad * tilt
    if soil_map is not None:
        extra = np.zeros(len(soil_map.soils))
        n = min(len(extra), len(settings.soil_costs))
        extra[:n] = settings.soil_costs[:n]
        cost = cost + extra[soil_map.index_at(gx, gy)]
    blocked = (span > settings.max_relief_m) | (tilt > math.radians(settings.max_tilt_deg))
    return np.where(blocked, np.inf, cost), height, (float(xs[0]), float(ys[0]))


def astar(cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
          height: np.ndarray | None = None, settings: CostMapSettings = CostMapSettings()
          ) -> list[tuple[int, int]]:
    """The cheapest 8-connected path of (row, col) cells from ``start`` to ``goal`` over
    ``cost`` (a step costs its length in cells x (1 + the cost of the cell it enters +, with
    ``height``, ``climb_cost_per_grade`` x its uphill grade; steeper than ``max_climb_deg``
    is no move)); the straight line when no path exists (the follower then drives it and the
    task decides)."""
    max_grade = math.tan(math.radians(settings.max_climb_deg))
    run_m = settings.cell_m
    ny, nx = cost.shape
    if not (np.isfinite(cost[goal]) and np.isfinite(cost[start])):
        cost = np.where(np.isfinite(cost), cost, 1e3)  # start or goal blocked: keep going
    gr, gc = goal
    best = {start: 0.0}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    frontier = [(math.hypot(start[0] - gr, start[1] - gc), 0.0, start)]
    while frontier:
        _, g, cell = heapq.heappop(frontier)
        if cell == goal:
            path = [cell]
            while cell in parent:
                cell = parent[cell]
                path.append(cell)
            return path[::-1]
        if g > best.get(cell, math.inf):
            continue
        r, col = cell
        for dr, dc, length in _MOVES:
            nr, nc = r + dr, col + dc
            if not (0 <= nr < ny and 0 <= nc < nx) or not math.isfinite(cost[nr, nc]):
                continue
            step = 1.0 + cost[nr, nc]
            if height is not None:
                grade = (height[nr, nc] - height[r, col]) / (length * run_m)
                if grade > max_grade:
                    continue
                step += settings.climb_cost_per_grade * max(grade, 0.0)
            ng = g + length * step
            if ng < best.get((nr, nc), math.inf):
                best[(nr, nc)] = ng
                parent[(nr, nc)] = cell
                heapq.heappush(frontier, (ng + math.hypot(nr - gr, nc - gc), ng, (nr, nc)))
    return [start, goal]


def shortcut(cost: np.ndarray, cells: list[tuple[int, int]], slack: float = 0.5
             ) -> list[tuple[int, int]]:
    """The path with corners cut: from each kept cell, on to the farthest later cell whose
    straight segment crosses no cell costlier than the path's own cells there plus ``slack``
    (A*'s 8 directions become straight legs the follower can drive)."""
    if len(cells) <= 2:
        return list(cells)
    on_path = np.array([cost[c] for c in cells])

    def clear(i: int, j: int) -> bool:
        (r0, c0), (r1, c1) = cells[i], cells[j]
        n = int(max(abs(r1 - r0), abs(c1 - c0))) * 2 + 1
        rows = np.rint(np.linspace(r0, r1, n)).astype(int)
        cols = np.rint(np.linspace(c0, c1, n)).astype(int)
        return bool(np.all(cost[rows, cols] <= on_path[i:j + 1].max() + slack))

    out, i = [cells[0]], 0
    while i < len(cells) - 1:
        j = len(cells) - 1
        while j > i + 1 and not clear(i, j):
            j -= 1
        out.append(cells[j])
        i = j
    return out


class PathFollowingController:
    """A* on the privileged cost map at every episode start, then the slip-compensating
    controller steering to the path point ``lookahead_m`` ahead (module docstring). Needs the
    env it drives (a :class:`~rover_env.envs.traverse.RoverTraverseEnv` or a slope env on a
    height map); one env, not a batch."""

    def __init__(self, env, lookahead_m: float = 0.6, settings: CostMapSettings = CostMapSettings(),
                 name: str = "path_planner") -> None:
        self.env = env.unwrapped
        self.lookahead_m = float(lookahead_m)
        self.settings = settings
        self.name = name
        rover = self.env.config.rover.spec
        # the crab angle by heading: a path turns further than a crab reaches
        self.controller = SlipCompensatingController(
            scaling=self.env.action_scaling, rover=rover, heading_share=HEADING_SHARE)
        layout = observation_layout(observation_table(rover))
        self._goal_block = slice(*layout["goal_body_m"])
        self._distance_block = slice(*layout["goal_distance_m"])
        #: The path of the current episode, slope-frame (x, y) of its points (n, 2).
        self.path_m: np.ndarray | None = None
        self._next = 0

    def plan(self) -> np.ndarray:
        """Plan the current episode's path (slope-frame points, start to goal)."""
        episode = self.env.task.episode
        cos_a = math.cos(math.radians(episode.slope_deg))
        frame = self.env.sim.slope_frame()
        extent = None
        if not hasattr(episode.terrain, "grid"):  # a plane: the box around start and goal
            xs = (frame["x_m"], episode.goal_x_m)
            ys = (frame["world_y_m"], episode.goal_y_m * cos_a)
            extent = (min(xs) - PLANE_MARGIN_M, max(xs) + PLANE_MARGIN_M,
                      min(ys) - PLANE_MARGIN_M, max(ys) + PLANE_MARGIN_M)
        cost, height, (x0, y0) = cost_map(episode.terrain, episode.slope_deg, episode.soil_map,
                                          self.settings, extent)
        c = self.settings.cell_m
        ny, nx = cost.shape

        def cell(x_m, y_world_m):
            return (min(max(int(round((y_world_m - y0) / c)), 0), ny - 1),
                    min(max(int(round((x_m - x0) / c)), 0), nx - 1))

        cells = shortcut(cost, astar(cost, cell(frame["x_m"], frame["world_y_m"]),
                                     cell(episode.goal_x_m, episode.goal_y_m * cos_a), height,
                                     self.settings))
        corners = np.array([(x0 + col * c, (y0 + row * c) / cos_a) for row, col in cells])
        corners[-1] = (episode.goal_x_m, episode.goal_y_m)
        # the legs resampled every cell, for the lookahead search
        legs = [np.linspace(a, b, max(2, int(np.linalg.norm(b - a) / c) + 1))[:-1]
                for a, b in zip(corners[:-1], corners[1:])]
        path = np.vstack(legs + [corners[-1:]])
        self.path_m, self._next = path, 0
        return path

    def _target(self, frame: dict) -> np.ndarray:
        """The path point ``lookahead_m`` beyond the path point nearest the rover (searched
        forward from the last one, so the target never runs back)."""
        path = self.path_m
        here = np.array([frame["x_m"], frame["y_m"]])
        ahead = path[self._next:min(len(path), self._next + 40)]
        self._next += int(np.argmin(np.linalg.norm(ahead - here, axis=1)))
        rest = np.linalg.norm(path[self._next:] - here, axis=1)
        beyond = np.nonzero(rest >= self.lookahead_m)[0]
        return path[self._next + beyond[0]] if beyond.size else path[-1]

    def integrator_state_rad(self) -> np.ndarray:
        """The follower's controller's integrator states (1, 2) [rad] (what a residual policy
        on this base observes, :mod:`agents.residual`)."""
        return self.controller.integrator_state_rad()

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """SB3-style predict for the env's observation ``(obs_size,)`` or a batch of one
        ``(1, obs_size)``: the controller's action with the goal blocks pointing at the
        lookahead target."""
        obs = np.array(observation, dtype=np.float64)
        if obs.ndim == 2 and obs.shape[0] != 1:
            raise ValueError(f"observation of shape {obs.shape} is invalid: the path follower "
                             "drives one env (one observation or a batch of one)")
        if episode_start is not None and bool(np.asarray(episode_start).reshape(-1)[0]) \
                or self.path_m is None:
            self.plan()
        frame = self.env.sim.slope_frame()
        tx, ty = self._target(frame)
        dx, dy = tx - frame["x_m"], ty - frame["y_m"]
        c, s = math.cos(frame["yaw_rad"]), math.sin(frame["yaw_rad"])
        row = obs.reshape(-1)
        row[self._goal_block] = (c * dx + s * dy, -s * dx + c * dy)
        row[self._distance_block] = math.hypot(dx, dy)
        return self.controller.predict(row.reshape(obs.shape), state=state,
                                       episode_start=episode_start,
                                       deterministic=deterministic)
