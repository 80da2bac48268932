"""The observation is defined once (``rover_env.envs.observation.OBSERVATION_TABLE``): the space,
``OBSERVATION_LAYOUT``, ``OBSERVATION_INDEX`` and the Observation Space table of the module's
docstring (the env's reference points there) agree with it, and the vector the env returns is
filled in table order."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from rover_env.envs import observation
from rover_env.envs.observation import (
    OBSERVATION_INDEX,
    OBSERVATION_LAYOUT,
    OBSERVATION_SIZE,
    OBSERVATION_TABLE,
    observation_space,
)
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")

#: The layout agents and trained policies were built on (it must not move).
RECORDED_LAYOUT = {
    "gravity_body": (0, 3),
    "linear_velocity_body_m_s": (3, 6),
    "angular_velocity_body_rad_s": (6, 9),
    "steering_angle_rad": (9, 13),
    "wheel_speed_rad_s": (13, 17),
    "goal_body_m": (17, 19),
    "goal_distance_m": (19, 20),
    "slip_ratio": (20, 24),
    "slip_angle_rad": (24, 28),
}


def _docstring_rows() -> list[tuple[tuple[int, int], float, float]]:
    """``((start, stop), min, max)`` of each row of the docstring's Observation Space table."""
    section = observation.__doc__.split("## Observation Space", 1)[1].split("##", 1)[0]
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or not re.fullmatch(r"\d+(-\d+)?", cells[0]):
            continue
        first, _, last = cells[0].partition("-")
        rows.append(((int(first), int(last or first) + 1), _bound(cells[2]), _bound(cells[3])))
    return rows


def _bound(cell: str) -> float:
    """A Min/Max cell: a number, ``inf``, ``pi`` or ``pi/N``, optionally negative."""
    sign, body = (-1.0, cell[1:]) if cell.startswith("-") else (1.0, cell)
    if body == "inf":
        return sign * math.inf
    if body.startswith("pi"):
        return sign * math.pi / float(body.partition("/")[2] or 1)
    return sign * float(body)


def test_layout_is_the_recorded_one():
    assert OBSERVATION_LAYOUT == RECORDED_LAYOUT
    assert list(OBSERVATION_LAYOUT) == [b.name for b in OBSERVATION_TABLE]
    assert OBSERVATION_SIZE == 28
    assert {k: (s.start, s.stop) for k, s in OBSERVATION_INDEX.items()} == RECORDED_LAYOUT


def test_docstring_table_rows_are_the_table():
    rows = _docstring_rows()
    assert rows == [((a, b), block.low, block.high)
                    for block, (a, b) in zip(OBSERVATION_TABLE, OBSERVATION_LAYOUT.values(),
                                             strict=True)]
    box = f"Box(low, high, ({OBSERVATION_SIZE},), float32)"
    assert box in observation.__doc__ and box in RoverSlopeTraverseEnv.__doc__
    assert "rover_env.envs.observation" in RoverSlopeTraverseEnv.__doc__


def test_space_bounds_are_the_table():
    space = observation_space()
    assert space.shape == (OBSERVATION_SIZE,) and space.dtype == np.float32
    for block in OBSERVATION_TABLE:
        index = OBSERVATION_INDEX[block.name]
        assert np.all(space.low[index] == np.float32(block.low))
        assert np.all(space.high[index] == np.float32(block.high))
    env = RoverSlopeTraverseEnv()
    try:
        assert env.observation_space == space
    finally:
        env.close()


def test_blocks_hold_what_their_names_say():
    """With ideal sensing the velocity and slip blocks are info's exact values (computed once
    per step for both) and the goal distance is the distance to info's goal."""
    env = RoverSlopeTraverseEnv(randomize=True)
    try:
        env.reset(seed=2)
        for _ in range(15):
            obs, _, _, _, info = env.step(np.zeros(8, dtype=np.float32))
        np.testing.assert_allclose(obs[OBSERVATION_INDEX["linear_velocity_body_m_s"]],
                                   info["velocity_body_m_s"], rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(obs[OBSERVATION_INDEX["slip_angle_rad"]],
                                   info["slip_angle_rad"], rtol=1e-6, atol=1e-7)
        distance = math.hypot(info["goal_x_m"] - info["x_m"], info["goal_y_m"] - info["y_m"])
        assert obs[OBSERVATION_INDEX["goal_distance_m"]][0] == pytest.approx(distance, rel=1e-6)
        np.testing.assert_allclose(obs[OBSERVATION_INDEX["wheel_speed_rad_s"]],
                                   env.sim.telemetry.wheel_speed_rad_s, rtol=1e-6)
    finally:
        env.close()


def test_the_per_wheel_blocks_follow_the_rover_spec():
    import dataclasses

    from rover_env.envs.observation import observation_layout, observation_table
    from rover_env.rovers import DEFAULT_ROVER

    assert observation_table(DEFAULT_ROVER) == OBSERVATION_TABLE
    # the same rover with its rear wheels not steering: two steering angles, four of the rest
    wheels = DEFAULT_ROVER.wheels[:2] + tuple(
        dataclasses.replace(w, steer_link=None, steer_joint=None) for w in DEFAULT_ROVER.wheels[2:])
    masses = tuple(m for m in DEFAULT_ROVER.link_masses_kg if m[0] not in
                   {"rear_left_steer", "rear_right_steer"})
    rover = dataclasses.replace(DEFAULT_ROVER, wheels=wheels, link_masses_kg=masses,
                                mass_kg=DEFAULT_ROVER.mass_kg - 3.0)
    sizes = {b.name: b.size for b in observation_table(rover)}
    assert sizes["steering_angle_rad"] == 2
    assert sizes["wheel_speed_rad_s"] == sizes["slip_ratio"] == sizes["slip_angle_rad"] == 4
    layout = observation_layout(observation_table(rover))
    assert observation_space(rover).shape == (OBSERVATION_SIZE - 2,) == (
        max(stop for _, stop in layout.values()),)
