"""The slope-traverse observation, defined once: a table of blocks from which the space, the
layout and the index map derive, and the function that fills it.

Each block is ``(name, size, low, high)``; the blocks follow each other in the vector in table
order. The per-wheel blocks have one value per wheel (per steering wheel for the steering
angles) of the rover's spec (:func:`observation_table`); :data:`OBSERVATION_TABLE` is the
default rover's. :data:`OBSERVATION_LAYOUT` (name -> ``(start, stop)``), :data:`OBSERVATION_INDEX`
(name -> ``slice``), :data:`OBSERVATION_SIZE` and :func:`observation_space` are computed from
the table, and the env docstring's Observation Space table is checked against it by the tests.

The chassis state in the body frame (:class:`BodyKinematics`) is computed once per control step
and shared by the observation and the env's ``info`` (the exact velocity), so neither depends on
the other having run first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from gymnasium import spaces

from ..rovers import DEFAULT_ROVER, RoverSpec
from ..sensing import Sensors
from ..sim import RoverPose, WheelTelemetry, quat_to_matrix

__all__ = [
    "ObservationBlock",
    "OBSERVATION_TABLE",
    "observation_table",
    "observation_layout",
    "OBSERVATION_LAYOUT",
    "OBSERVATION_INDEX",
    "OBSERVATION_SIZE",
    "BodyKinematics",
    "observation_space",
    "observe",
]


class ObservationBlock(NamedTuple):
    """One named block of the observation vector: ``size`` values, each in [low, high]."""

    name: str
    size: int
    low: float
    high: float


_INF = math.inf

def observation_table(rover: RoverSpec = DEFAULT_ROVER) -> tuple[ObservationBlock, ...]:
    """The observation of a rover, block by block, in vector order (the env docstring
    describes each): the steering angles of its steering wheels, then per wheel its spin rate,
    slip ratio and slip angle."""
    steered, wheels = rover.n_steered, rover.n_wheels
    return (
        ObservationBlock("gravity_body", 3, -1.0, 1.0),
        ObservationBlock("linear_velocity_body_m_s", 3, -_INF, _INF),
        ObservationBlock("angular_velocity_body_rad_s", 3, -_INF, _INF),
        ObservationBlock("steering_angle_rad", steered, -math.pi, math.pi),
        ObservationBlock("wheel_speed_rad_s", wheels, -_INF, _INF),
        ObservationBlock("goal_body_m", 2, -_INF, _INF),
        ObservationBlock("goal_distance_m", 1, 0.0, _INF),
        ObservationBlock("slip_ratio", wheels, -1.0, 1.0),
        ObservationBlock("slip_angle_rad", wheels, -math.pi / 2, math.pi / 2),
    )


#: The default rover's observation, block by block, in vector order.
OBSERVATION_TABLE: tuple[ObservationBlock, ...] = observation_table()


def observation_layout(table: tuple[ObservationBlock, ...]) -> dict[str, tuple[int, int]]:
    """Name and index range [start, stop) of each block of ``table``."""
    layout, start = {}, 0
    for block in table:
        layout[block.name] = (start, start + block.size)
        start += block.size
    return layout


#: Name and index range [start, stop) of each observation block.
OBSERVATION_LAYOUT: dict[str, tuple[int, int]] = observation_layout(OBSERVATION_TABLE)
#: Name -> slice of each block: ``obs[OBSERVATION_INDEX["slip_ratio"]]``.
OBSERVATION_INDEX: Mapping[str, slice] = MappingProxyType(
    {name: slice(a, b) for name, (a, b) in OBSERVATION_LAYOUT.items()})
#: Length of the observation vector.
OBSERVATION_SIZE: int = sum(block.size for block in OBSERVATION_TABLE)


def observation_space(rover: RoverSpec = DEFAULT_ROVER) -> spaces.Box:
    """The float32 Box of the bounds of the rover's table."""
    table = observation_table(rover)
    low = np.concatenate([np.full(b.size, b.low) for b in table])
    high = np.concatenate([np.full(b.size, b.high) for b in table])
    return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)


class BodyKinematics(NamedTuple):
    """The chassis state in the body frame (x forward, y left, z up), exact, of one pose."""

    #: Body -> world rotation matrix.
    rotation: np.ndarray
    #: Unit gravity direction in the body frame (clipped to [-1, 1] against round-off).
    gravity_body: np.ndarray
    velocity_body_m_s: np.ndarray
    angular_velocity_body_rad_s: np.ndarray

    @classmethod
    def of_pose(cls, pose: RoverPose) -> BodyKinematics:
        rot = quat_to_matrix(pose.orientation_xyzw)
        return cls(rot, np.clip(rot.T @ np.array([0.0, 0.0, -1.0]), -1.0, 1.0),
                   rot.T @ pose.linear_velocity_m_s, rot.T @ pose.angular_velocity_rad_s)


def observe(rng: np.random.Generator, sensors: Sensors, body: BodyKinematics, frame: dict,
            telemetry: WheelTelemetry, steering_angle_rad: np.ndarray, goal_x_m: float,
            goal_y_m: float) -> np.ndarray:
    """The observation vector (float32, table order) of one control step.

    ``sensors`` turns the exact gravity, body rates and slip states into estimates (noise from
    ``rng``, the visual-odometry delay line advanced by one step); ``frame`` is the sim's slope
    frame (x, y, yaw of the rover); the goal vector is in the body heading frame.
    """
    gravity, velocity, angular_velocity, slip_ratio, slip_angle = sensors.read(
        rng, body.gravity_body, body.velocity_body_m_s, body.angular_velocity_body_rad_s,
        telemetry.slip_ratio, telemetry.slip_angle_rad)
    dx = goal_x_m - frame["x_m"]
    dy = goal_y_m - frame["y_m"]
    c, s = math.cos(frame["yaw_rad"]), math.sin(frame["yaw_rad"])
    blocks = {
        "gravity_body": gravity,
        "linear_velocity_body_m_s": velocity,
        "angular_velocity_body_rad_s": angular_velocity,
        "steering_angle_rad": steering_angle_rad,
        "wheel_speed_rad_s": telemetry.wheel_speed_rad_s,
        "goal_body_m": [c * dx + s * dy, -s * dx + c * dy],
        "goal_distance_m": [math.hypot(dx, dy)],
        "slip_ratio": np.clip(slip_ratio, -1.0, 1.0),
        "slip_angle_rad": slip_angle,
    }
    return np.concatenate([blocks[b.name] for b in OBSERVATION_TABLE]).astype(np.float32)
