"""The slope-traverse observation, defined once: a table of blocks from which the space, the
layout and the index map derive, and the function that fills it.

Each block is ``(name, size, low, high)``; the blocks follow each other in the vector in table
order. The per-wheel blocks have one value per wheel (per steering wheel for the steering
angles) of the rover's spec (:func:`observation_table`); :data:`OBSERVATION_TABLE` is the
default rover's. :data:`OBSERVATION_LAYOUT` (name -> ``(start, stop)``), :data:`OBSERVATION_INDEX`
(name -> ``slice``), :data:`OBSERVATION_SIZE` and :func:`observation_space` are computed from
the table, and the Observation Space table below is checked against it by the tests.

What the env reads off the simulation is read once per control step (:class:`StepState`: the
pose, its slope frame, the wheel telemetry and the chassis state in the body frame,
:class:`BodyKinematics`) and shared by the task, the observation and the env's ``info``
(:func:`step_info`: the exact values beside the observation), so none depends on another having
run first.

## Observation Space

The env's observation space (:class:`rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`):
``Box(low, high, (28,), float32)`` for the paper's rover (the table below); another rover's
per-wheel blocks have one value per wheel (per steering wheel for the steering angles), in its
spec's order: the six-wheeler's observation is ``(34,)`` (:func:`observation_table`). The
layout is also in
``OBSERVATION_LAYOUT`` (name -> ``(start, stop)``) and ``OBSERVATION_INDEX`` (name -> slice);
both, the space and this table come from one table of blocks, :data:`OBSERVATION_TABLE` (the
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

With ``height_scan`` (:class:`~rover_env.height_scan.HeightScan`, off by default) the
``height_scan_m`` block follows: ``rows x cols`` ground heights around the rover in its
heading frame relative to the ground under it (m, +-inf; 81 values for the default scan).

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from gymnasium import spaces

from ..height_scan import HeightScan
from ..rovers import DEFAULT_ROVER, RoverSpec
from ..sensing import Sensors
from ..sim import RoverPose, RoverSim, WheelTelemetry, quat_to_matrix
from ..terrain import SlopeTerrain, Terrain
from .task import Episode

__all__ = [
    "ObservationBlock",
    "OBSERVATION_TABLE",
    "observation_table",
    "observation_layout",
    "OBSERVATION_LAYOUT",
    "OBSERVATION_INDEX",
    "OBSERVATION_SIZE",
    "BodyKinematics",
    "StepState",
    "step_info",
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

def observation_table(rover: RoverSpec = DEFAULT_ROVER, height_scan: HeightScan | None = None
                      ) -> tuple[ObservationBlock, ...]:
    """The observation of a rover, block by block, in vector order (the module docstring's
    table describes each): the steering angles of its steering wheels, then per wheel its spin
    rate, slip ratio and slip angle; with a ``height_scan``, its points last."""
    steered, wheels = rover.n_steered, rover.n_wheels
    scan = () if height_scan is None else (
        ObservationBlock("height_scan_m", height_scan.size, -_INF, _INF),)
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
    ) + scan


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


def observation_space(rover: RoverSpec = DEFAULT_ROVER, height_scan: HeightScan | None = None
                      ) -> spaces.Box:
    """The float32 Box of the bounds of the rover's table (with the height scan's block)."""
    table = observation_table(rover, height_scan)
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


class StepState(NamedTuple):
    """What the env reads off the simulation once per control step (and at reset)."""

    pose: RoverPose
    #: The slope frame of the pose (RoverSim.slope_frame).
    frame: dict
    telemetry: WheelTelemetry
    body: BodyKinematics

    @classmethod
    def read(cls, sim: RoverSim) -> StepState:
        """Pose, slope frame, wheel telemetry and body-frame kinematics of the sim's last
        physics step, each read (computed) once."""
        pose = sim.pose()
        return cls(pose, sim.slope_frame(pose), sim.telemetry, BodyKinematics.of_pose(pose))


def step_info(state: StepState, sim: RoverSim, episode: Episode, reward_info: dict[str, float],
              reason: str | None, goal_tolerance_m: float,
              condition_family: str | None, cross_track_error_m: float) -> dict:
    """The env's ``info`` of a control step (or a reset): the exact pose, velocities and
    per-wheel states, the drive energy, the goal and the cross-track error, the end, the
    episode's soil, slope and traction margin, the condition's family, then the reward terms
    ``reward_info``; ``cross_track_error_m`` is the task's (how far off its course). On a height
    or soil map also ``wheel_soil_index`` and ``wheel_ground_slope_deg`` (the ground's
    inclination under each wheel). Arrays are copies."""
    frame, tel = state.frame, state.telemetry
    info: dict = {
        "x_m": frame["x_m"],
        "y_m": frame["y_m"],
        "yaw_rad": frame["yaw_rad"],
        "roll_rad": frame["roll_rad"],
        "pitch_rad": frame["pitch_rad"],
        "speed_m_s": frame["speed_m_s"],
        "time_s": sim.time_s,
        "velocity_body_m_s": state.body.velocity_body_m_s.copy(),
        "slip_ratio": tel.slip_ratio.copy(),
        "slip_angle_rad": tel.slip_angle_rad.copy(),
        "sinkage_m": tel.sinkage_m.copy(),
        "rut_depth_m": sim.rut_depth_m.copy(),
        "energy_j": sim.energy_j,
        "goal_x_m": episode.goal_x_m,
        "goal_y_m": episode.goal_y_m,
        "cross_track_error_m": cross_track_error_m,
        "is_success": reason == "goal_reached",
        "termination_reason": reason,
        "soil": episode.soil,
        "slope_deg": episode.slope_deg,
        "traction_margin": episode.traction_margin,
        "goal_tolerance_m": goal_tolerance_m,
        "condition_family": condition_family,
    }
    if episode.soil_map is not None or not isinstance(episode.terrain, SlopeTerrain):
        # on a map, what lies under each wheel: its soil (index into the map's soils) and the
        # local inclination of the ground
        wheels, normal, _ = sim.wheel_contact_inputs()
        info["wheel_soil_index"] = (np.zeros(len(wheels), dtype=int) if episode.soil_map is None
                                    else episode.soil_map.index_at(wheels[:, 0], wheels[:, 1]))
        info["wheel_ground_slope_deg"] = np.degrees(np.arccos(np.clip(normal[:, 2], -1.0, 1.0)))
    info.update(reward_info)
    return info


def observe(rng: np.random.Generator, sensors: Sensors, body: BodyKinematics, frame: dict,
            telemetry: WheelTelemetry, steering_angle_rad: np.ndarray, goal_x_m: float,
            goal_y_m: float, scan: tuple[HeightScan, Terrain, np.ndarray] | None = None
            ) -> np.ndarray:
    """The observation vector (float32, table order) of one control step.

    ``sensors`` turns the exact gravity, body rates and slip states into estimates (noise from
    ``rng``, the visual-odometry delay line advanced by one step); ``frame`` is the sim's slope
    frame (x, y, yaw of the rover); the goal vector is in the body heading frame. ``scan``:
    the height scan, the terrain and the base's world position it reads (heading from
    ``body``), its noise drawn last.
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
    parts = [blocks[b.name] for b in OBSERVATION_TABLE]
    if scan is not None:
        height_scan, terrain, position_m = scan
        heading = body.rotation[:, 0]
        parts.append(height_scan.read(terrain, position_m[:2],
                                      math.atan2(heading[1], heading[0]), rng,
                                      sensors.noise.height_scan_std_m))
    return np.concatenate(parts).astype(np.float32)
