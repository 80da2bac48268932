"""Rendering for the env: the chase camera and the goal marker (the env itself calls no PyBullet).

* :func:`chase_camera`: eye, target and up vector behind and above the rover, looking along its
  heading projected on the slope;
* :func:`render_rgb`: an (H, W, 3) uint8 frame from PyBullet's TinyRenderer (works headless);
* :func:`point_gui_camera`: the same view in the PyBullet GUI;
* :class:`GoalMarker`: a visual-only disc at the goal (no collision, no mass), created only when
  rendering so that the physics world is the same in every render mode.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

__all__ = ["chase_camera", "render_rgb", "point_gui_camera", "GoalMarker",
           "CAMERA_BACK_M", "CAMERA_UP_M", "CAMERA_AHEAD_M", "CAMERA_FOV_DEG"]

#: Chase camera: distance behind the rover along its heading, height along the surface normal
#: and look-ahead of the target point [m]; vertical field of view [deg].
CAMERA_BACK_M = 2.0
CAMERA_UP_M = 1.2
CAMERA_AHEAD_M = 0.6
CAMERA_FOV_DEG = 60.0
GOAL_MARKER_RGBA = (0.1, 0.8, 0.2, 1.0)


def chase_camera(position_m, heading, surface_normal):
    """(eye, target, up) lists in the world frame for a rover at ``position_m`` heading along
    ``heading`` (any vector; projected on the surface) on a surface of normal
    ``surface_normal``."""
    normal = np.asarray(surface_normal, dtype=float)
    h = np.asarray(heading, dtype=float)
    h = h - h.dot(normal) * normal
    h /= max(float(np.linalg.norm(h)), 1e-9)
    base = np.asarray(position_m, dtype=float)
    eye = base - CAMERA_BACK_M * h + CAMERA_UP_M * normal
    target = base + CAMERA_AHEAD_M * h
    return eye.tolist(), target.tolist(), normal.tolist()


def render_rgb(client_id: int, eye, target, up, width: int, height: int) -> np.ndarray:
    """An (height, width, 3) uint8 frame of the view (TinyRenderer)."""
    view = p.computeViewMatrix(list(eye), list(target), list(up), physicsClientId=client_id)
    proj = p.computeProjectionMatrixFOV(CAMERA_FOV_DEG, width / height, 0.05, 50.0,
                                        physicsClientId=client_id)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client_id)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()


def point_gui_camera(client_id: int, eye, target) -> None:
    """Move the PyBullet GUI's camera to look from ``eye`` at ``target``."""
    back = np.asarray(eye) - np.asarray(target)
    dist = float(np.linalg.norm(back))
    yaw_deg = math.degrees(math.atan2(-back[1], -back[0])) - 90.0
    pitch_deg = -math.degrees(math.asin(back[2] / dist))
    p.resetDebugVisualizerCamera(dist, yaw_deg, pitch_deg, list(target),
                                 physicsClientId=client_id)


class GoalMarker:
    """A visual-only disc of radius ``radius_m`` (the goal tolerance) lying on the slope."""

    def __init__(self, client_id: int, radius_m: float) -> None:
        self.client_id = client_id
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=radius_m, length=0.01,
                                  rgbaColor=list(GOAL_MARKER_RGBA), physicsClientId=client_id)
        self.body_id = p.createMultiBody(baseMass=0.0, baseVisualShapeIndex=vis,
                                         baseCollisionShapeIndex=-1, physicsClientId=client_id)

    def place(self, goal_x_m: float, goal_y_m: float, terrain) -> None:
        """At slope-frame (goal_x_m, goal_y_m) of a slope terrain (``uphill``, ``slope_rad``)."""
        pos = np.array([goal_x_m, 0.0, 0.0]) + goal_y_m * terrain.uphill
        orn = p.getQuaternionFromEuler([terrain.slope_rad, 0.0, 0.0])
        p.resetBasePositionAndOrientation(self.body_id, pos.tolist(), orn,
                                          physicsClientId=self.client_id)
