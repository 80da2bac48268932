"""How the slope-traverse env renders (its ``render`` section): an "rgb_array" chase-camera frame,
or the "human" PyBullet GUI's camera moved behind the rover and the loop paced to real time; the
course drawn on the ground in both (:mod:`rover_env.camera` draws it on a plane,
:mod:`rover_env.map_markings` on a height map) and a trail of the path driven (a dot every
:data:`~rover_env.map_markings.TRAIL_SPACING_M` of travel, extended after every control step).

The course is visual-only bodies created after the rover, so the physics, and every seeded
trajectory, is the same in every render mode.
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

from ..camera import CourseMarkings, chase_camera, point_gui_camera, render_rgb
from ..config import RenderConfig, TaskConfig
from ..map_markings import MapMarkings, Trail
from ..sim import RoverSim, quat_to_matrix
from ..terrain import SlopeTerrain
from .task import Episode

__all__ = ["EnvRenderer", "display_available"]


def display_available() -> bool:
    """Whether PyBullet's GUI can open: on Linux it needs an X display (``DISPLAY``)."""
    return not sys.platform.startswith("linux") or bool(os.environ.get("DISPLAY"))


class EnvRenderer:
    """The rendering of one env: its render settings, the course of the current episode and,
    for "human", the wall clock that paces the loop to one control period per frame.

    Raises RuntimeError for ``mode="human"`` without a display (PyBullet's GUI would end the
    process)."""

    def __init__(self, render: RenderConfig, control_period_s: float) -> None:
        if render.mode == "human" and not display_available():
            raise RuntimeError(
                "render_mode='human' needs a display, but DISPLAY is not set (PyBullet's GUI "
                "would end the process); use render_mode='rgb_array', which renders headless, "
                "or run under a display server such as xvfb-run"
            )
        self.config = render
        self.control_period_s = control_period_s
        #: The course drawn on the ground (visual-only bodies) of the current episode, else None.
        self.markings: CourseMarkings | MapMarkings | None = None
        #: The path driven in the current episode, else None.
        self.trail: Trail | None = None
        self._wall_time_s = 0.0

    def draw_course(self, sim: RoverSim, episode: Episode, task: TaskConfig) -> None:
        """Draw the episode's course on the sim's ground, once the rover is placed: on a plane
        the grid, corridor, goal line and disc; on a height map its textured mesh (relief,
        soil, grid, start and goal discs) and the goal pole; on every terrain the trail, its
        first dot at the start. Nothing without a render mode."""
        self.markings = self.trail = None
        if self.config.mode is None:
            return
        if isinstance(sim.terrain, SlopeTerrain):
            self.markings = CourseMarkings(
                sim.client_id, sim.terrain, sim.terrain_id, start_x_m=episode.start_x_m,
                goal_x_m=episode.goal_x_m, goal_y_m=episode.goal_y_m,
                goal_tolerance_m=task.goal_tolerance_m,
                corridor_half_width_m=task.corridor_half_width_m)
        elif hasattr(sim.terrain, "grid"):
            cos_a = math.cos(math.radians(episode.slope_deg))  # slope-frame y -> world y
            self.markings = MapMarkings(
                sim.client_id, sim.terrain,
                start_xy_m=(episode.start_x_m, episode.start_y_m * cos_a),
                goal_xy_m=(episode.goal_x_m, episode.goal_y_m * cos_a),
                goal_tolerance_m=task.goal_tolerance_m, soil_map=episode.soil_map)
        self.trail = Trail(sim.client_id, sim.terrain)
        self.trail.record(sim.pose().position_m)

    def forget_course(self) -> None:
        """Drop the course and the trail (their bodies went with the sim's world)."""
        self.markings = self.trail = None

    def after_step(self, sim: RoverSim) -> bool:
        """After every control step: extend the trail to the rover (so a frame shows the path
        driven whichever steps were rendered); whether the step is to be rendered ("human")."""
        if self.trail is not None:
            self.trail.record(sim.pose().position_m)
        return self.config.mode == "human"

    def start_clock(self) -> None:
        """Restart the real-time pacing (at a reset)."""
        self._wall_time_s = time.perf_counter()

    def frame(self, sim: RoverSim, ruts: tuple[np.ndarray, tuple[float, float, float, float]]
              | None = None) -> np.ndarray | None:
        """"rgb_array": the (H, W, 3) uint8 frame; "human": the GUI camera moved and the loop
        paced to real time (None). ``ruts`` (a rut map and its extent) are drawn first."""
        pose = sim.pose()
        heading = quat_to_matrix(pose.orientation_xyzw)[:, 0]
        eye, target, up = chase_camera(pose.position_m, heading, sim.terrain.surface_normal)
        if isinstance(self.markings, CourseMarkings) and ruts is not None:
            self.markings.show_ruts(*ruts)
        if self.config.mode == "human":
            point_gui_camera(sim.client_id, eye, target)
            delay = self.control_period_s - (time.perf_counter() - self._wall_time_s)
            if delay > 0:
                time.sleep(delay)
            self._wall_time_s = time.perf_counter()
            return None
        return render_rgb(sim.client_id, eye, target, up, self.config.width, self.config.height)
