"""Tests of the PyBullet rover: URDF numbers, names, differential and motors (DIRECT mode)."""

from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from rover_env import rover as rv
from rover_env.rover import (
    DEFAULT_URDF_PATH,
    NOMINAL_BASE_HEIGHT_M,
    WHEEL_NAMES,
    WHEEL_RADIUS_M,
    Rover,
)

DT_S = 1.0 / 240.0


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    p.setTimeStep(DT_S, physicsClientId=cid)
    yield cid
    p.disconnect(cid)


def _fix_base(rover: Rover, client: int) -> None:
    """Hold the base in the air at its current pose (no ground contact)."""
    pos, orn = p.getBasePositionAndOrientation(rover.body_id, physicsClientId=client)
    p.createConstraint(
        rover.body_id,
        -1,
        -1,
        -1,
        p.JOINT_FIXED,
        [0, 0, 0],
        [0, 0, 0],
        pos,
        childFrameOrientation=orn,
        physicsClientId=client,
    )


def _step(client: int, n: int) -> None:
    for _ in range(n):
        p.stepSimulation(physicsClientId=client)


def test_default_urdf_exists():
    assert DEFAULT_URDF_PATH.is_file()
    # assets/ is at the repository top level, next to the rover_env package
    assert DEFAULT_URDF_PATH.parents[2] / "rover_env" == Path(rv.__file__).resolve().parent


def test_mass_and_names(client):
    rover = Rover(client)
    assert 34.0 <= rover.total_mass_kg() <= 36.0
    assert rover.total_mass_kg() == pytest.approx(rv.ROVER_MASS_KG, abs=1e-6)
    names = ["body", "left_rocker", "right_rocker"]
    names += [f"{w}_steer" for w in WHEEL_NAMES] + [f"{w}_wheel" for w in WHEEL_NAMES]
    ids = {rover.link_index(n) for n in names}
    assert len(names) == 11 and len(ids) == 11
    assert rover.link_index("body") == -1
    for arr, n in (
        (rover.wheel_link_ids, 4),
        (rover.wheel_joint_ids, 4),
        (rover.steer_joint_ids, 4),
        (rover.rocker_joint_ids, 2),
    ):
        assert arr.shape == (n,) and np.issubdtype(arr.dtype, np.integer)
    for k, w in enumerate(WHEEL_NAMES):
        info = p.getJointInfo(rover.body_id, int(rover.wheel_joint_ids[k]), physicsClientId=client)
        assert info[1].decode() == f"{w}_wheel_joint"
        assert info[12].decode() == f"{w}_wheel"
        assert np.allclose(info[13], (0, 1, 0))  # spin axis +y
        info = p.getJointInfo(rover.body_id, int(rover.steer_joint_ids[k]), physicsClientId=client)
        assert np.allclose(info[13], (0, 0, 1))
        assert info[8] == pytest.approx(-np.pi / 2, abs=1e-6)
        assert info[9] == pytest.approx(np.pi / 2, abs=1e-6)
    for j in rover.rocker_joint_ids:
        info = p.getJointInfo(rover.body_id, int(j), physicsClientId=client)
        assert np.allclose(info[13], (0, 1, 0))
        assert info[8] == pytest.approx(-0.5) and info[9] == pytest.approx(0.5)


def test_inertia_from_file(client):
    """PyBullet must use the URDF inertias (it recomputes them from collision shapes
    otherwise, and the wheels have none)."""
    rover = Rover(client)
    mass, _, inertia = p.getDynamicsInfo(
        rover.body_id, int(rover.wheel_link_ids[0]), physicsClientId=client
    )[:3]
    assert inertia[1] == pytest.approx(0.5 * mass * WHEEL_RADIUS_M**2, rel=1e-6)


def test_geometry_at_nominal_height(client):
    rover = Rover(client)
    states = p.getLinkStates(rover.body_id, rover.wheel_link_ids.tolist(), physicsClientId=client)
    centres = np.array([s[4] for s in states])
    assert np.allclose(centres[:, 2], WHEEL_RADIUS_M, atol=1e-9)
    # FL, FR, RL, RR: wheelbase 0.44 m, track 0.42 m
    assert np.allclose(
        centres[:, :2], [[0.22, 0.21], [0.22, -0.21], [-0.22, 0.21], [-0.22, -0.21]], atol=1e-9
    )
    lo, hi = np.array(p.getAABB(rover.body_id, -1, physicsClientId=client))
    assert hi[2] == pytest.approx(0.46, abs=1e-3)  # top of the rover
    assert NOMINAL_BASE_HEIGHT_M == pytest.approx(
        p.getBasePositionAndOrientation(rover.body_id, physicsClientId=client)[0][2]
    )


def test_wheels_have_no_collision(client):
    rover = Rover(client)
    for link in rover.wheel_link_ids:
        assert p.getCollisionShapeData(rover.body_id, int(link), physicsClientId=client) == ()
    assert len(p.getCollisionShapeData(rover.body_id, -1, physicsClientId=client)) == 1


def test_differential_moves_rockers_oppositely(client):
    rover = Rover(client)
    _fix_base(rover, client)
    left, right = (int(j) for j in rover.rocker_joint_ids)
    for _ in range(120):  # 0.5 s of 3 N m on the left rocker only
        p.setJointMotorControl2(
            rover.body_id, left, p.TORQUE_CONTROL, force=3.0, physicsClientId=client
        )
        p.stepSimulation(physicsClientId=client)
    q_left, q_right = rover.rocker_angles_rad()
    assert q_left > 0.05
    assert q_right == pytest.approx(-q_left, abs=0.005)


def test_differential_corrects_offset(client):
    """The gear constraint is velocity-level; its erp pulls an offset back to left = -right."""
    rover = Rover(client)
    _fix_base(rover, client)
    p.resetJointState(rover.body_id, int(rover.rocker_joint_ids[0]), 0.2, physicsClientId=client)
    _step(client, 240)
    q_left, q_right = rover.rocker_angles_rad()
    assert q_left + q_right == pytest.approx(0.0, abs=0.005)


def test_steering_reaches_target(client):
    rover = Rover(client)
    _fix_base(rover, client)
    target = np.array([0.3, 0.3, -0.3, 0.3])
    rover.set_steering_rad(target)
    _step(client, 240)  # 1 s
    assert np.allclose(rover.steering_angles_rad(), target, atol=0.01)
    # commands beyond the joint limits are clipped
    rover.set_steering_rad([3.0, -3.0, 0.0, 0.0])
    _step(client, 720)
    assert np.allclose(rover.steering_angles_rad()[:2], [np.pi / 2, -np.pi / 2], atol=0.02)


def test_steering_from_the_given_physics_step_is_that_of_the_clients(client):
    """A rover given the physics step (RoverSim gives its SimConfig's) steers exactly as one
    that reads the client's step back."""
    angles = []
    for dt_s in (None, DT_S):
        cid = p.connect(p.DIRECT)
        try:
            p.setGravity(0, 0, -9.81, physicsClientId=cid)
            p.setTimeStep(DT_S, physicsClientId=cid)
            rover = Rover(cid, physics_dt_s=dt_s)
            _fix_base(rover, cid)
            rover.set_steering_rad([0.3, 0.3, -0.3, 0.3])
            _step(cid, 30)
            angles.append(rover.steering_angles_rad())
        finally:
            p.disconnect(cid)
    assert np.array_equal(angles[0], angles[1]) and np.all(angles[0] != 0.0)
    with pytest.raises(ValueError, match="physics_dt_s"):
        Rover(client, physics_dt_s=0.0)


def test_wheel_speed_no_load(client):
    rover = Rover(client)
    _fix_base(rover, client)
    omega = np.array([1.2566, -1.0, 0.5, 2.0])
    rover.set_wheel_speeds_rad_s(omega)
    _step(client, 48)
    assert np.allclose(rover.wheel_speeds_rad_s(), omega, atol=1e-3)
    torques = rover.wheel_motor_torques_nm()
    assert torques.shape == (4,) and np.all(np.abs(torques) < 0.05)  # no load
    angles, rates, tq = rover.wheel_joint_states()
    assert np.allclose(rates, omega, atol=1e-3) and np.allclose(tq, torques)


def test_positive_wheel_speed_rolls_forward(client):
    """Positive joint rate turns the wheel so that its bottom point moves backwards (-x)."""
    rover = Rover(client)
    _fix_base(rover, client)
    rover.set_wheel_speeds_rad_s([1.0] * 4)
    _step(client, 24)
    states = p.getLinkStates(
        rover.body_id, rover.wheel_link_ids.tolist(), computeLinkVelocity=1, physicsClientId=client
    )
    for s in states:
        omega_world = np.array(s[7])
        v_bottom = np.cross(omega_world, [0.0, 0.0, -WHEEL_RADIUS_M])
        assert v_bottom[0] == pytest.approx(-WHEEL_RADIUS_M * 1.0, rel=1e-3)


def test_wheel_torque_limit(client):
    rover = Rover(client, wheel_torque_limit_nm=0.01)
    _fix_base(rover, client)
    rover.set_wheel_speeds_rad_s([3.0] * 4)
    p.stepSimulation(physicsClientId=client)
    assert np.all(np.abs(rover.wheel_motor_torques_nm()) <= 0.01 + 1e-9)
    assert np.all(rover.wheel_speeds_rad_s() < 3.0)
    with pytest.raises(ValueError, match="wheel_torque_limit_nm"):
        Rover(client, wheel_torque_limit_nm=0.0)


def test_reset(client):
    rover = Rover(client)
    rover.set_steering_rad([0.4] * 4)
    rover.set_wheel_speeds_rad_s([1.0] * 4)
    _step(client, 60)
    rover.reset((1.0, 2.0, 0.5), (0.0, 0.0, np.sin(0.25), np.cos(0.25)))
    pos, orn = p.getBasePositionAndOrientation(rover.body_id, physicsClientId=client)
    lin, ang = p.getBaseVelocity(rover.body_id, physicsClientId=client)
    assert np.allclose(pos, (1.0, 2.0, 0.5)) and np.allclose(lin, 0) and np.allclose(ang, 0)
    assert np.allclose(orn, (0.0, 0.0, np.sin(0.25), np.cos(0.25)))
    assert np.allclose(rover.steering_angles_rad(), 0) and np.allclose(
        rover.wheel_speeds_rad_s(), 0
    )
    assert np.allclose(rover.rocker_angles_rad(), 0)


def test_falls_onto_belly_without_wheel_forces(client):
    """With no soil forces the wheels pass through the ground and the chassis/rockers land
    on it: the collision boxes work."""
    plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    p.createMultiBody(0, plane, physicsClientId=client)
    rover = Rover(client)
    _step(client, 480)
    z = p.getBasePositionAndOrientation(rover.body_id, physicsClientId=client)[0][2]
    assert 0.05 < z < NOMINAL_BASE_HEIGHT_M - 0.1
