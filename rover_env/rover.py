"""The PyBullet rover: loads a :class:`~rover_env.rovers.RoverSpec`'s URDF (package data
``rover_env.assets``), finds its joints and links by the spec's names, adds the rocker
differentials and drives the steering and wheel motors.

The rover is the four-wheel, all-wheel-steered rocker test bed of Ishigami et al. (paper
section 3.1; ``assets/rover/README.md`` lists every dimension and assumed value). The wheels
have no collision shapes: the terramechanics module supplies all wheel-soil forces, which
``rover_env.sim`` applies to the wheel links before each physics step. This module only owns
the rigid body, its joints and its motors; it knows nothing about soil, terrain or rewards.

Frames: base (``body``) frame x forward, y left, z up, origin at the chassis box centre (which
is also the chassis centre of mass). Each wheel link frame has its origin at the wheel centre;
positive wheel joint velocity (axis +y) rolls the rover forward (+x).
"""

from __future__ import annotations

import logging
import pathlib
from collections.abc import Sequence

import numpy as np
import pybullet as p

from .rovers import DEFAULT_ROVER, RoverSpec
from .validation import positive

logger = logging.getLogger(__name__)

#: The rover this module's constants describe (the default of :class:`Rover`); its geometry,
#: link and joint names live in :mod:`rover_env.rovers`.
DEFAULT_SPEC: RoverSpec = DEFAULT_ROVER

#: Wheel order used by every per-wheel array in this package: front-left, front-right,
#: rear-left, rear-right.
WHEEL_NAMES: tuple[str, ...] = DEFAULT_SPEC.wheel_names
#: Rocker order for per-rocker arrays.
ROCKER_NAMES: tuple[str, ...] = DEFAULT_SPEC.rocker_names

#: Total mass of the URDF [kg] (the paper's "about 35 kg"; tested against PyBullet's sum).
ROVER_MASS_KG = DEFAULT_SPEC.mass_kg
#: Wheel radius without paddles (paper: 0.18 m diameter).
WHEEL_RADIUS_M = DEFAULT_SPEC.wheel_radius_m
#: Wheel width (paper Table 1, b).
WHEEL_WIDTH_M = DEFAULT_SPEC.wheel_width_m
#: Height of the base (chassis box centre) above flat ground at which all four wheel centres
#: are exactly WHEEL_RADIUS_M above the ground (zero sinkage), with all joints at zero.
NOMINAL_BASE_HEIGHT_M = DEFAULT_SPEC.nominal_base_height_m
#: Height of the rocker pivots above the base frame origin (a URDF value, for reference).
ROCKER_PIVOT_Z_IN_BASE_M = DEFAULT_SPEC.rocker_pivot_z_in_base_m
#: Wheel-centre spacing front to rear and left to right (see assets/rover/README.md).
WHEELBASE_M = DEFAULT_SPEC.wheelbase_m
TRACK_M = DEFAULT_SPEC.track_m

#: The rover URDF, package data of ``rover_env.assets`` (the repository's top-level ``assets/``,
#: mapped into the package by pyproject.toml), so that an installed wheel finds it too.
DEFAULT_URDF_PATH: pathlib.Path = DEFAULT_SPEC.urdf_path

#: Default wheel drive torque limit. Assumed (the paper gives none): climbing a 30 deg slope
#: needs m g sin(30 deg) r / 4 = 3.9 N m per wheel for 35 kg; soil compaction and bulldozing
#: resistance at high slip add about as much again, so 10 N m leaves a margin without making
#: the motors unrealistically strong for a 35 kg rover with geared DC wheel motors.
WHEEL_TORQUE_LIMIT_NM = 10.0
#: Wheel motor no-load speed limit (assumed; the paper runs at 12 rpm = 1.26 rad/s).
#: Commands are clipped to +-this value.
WHEEL_MAX_SPEED_RAD_S = 3.0

#: Steering actuator torque limit (assumed: enough to twist a loaded wheel in loose soil,
#: about 90 N normal load times a ~0.1 m patch lever with friction ~0.7 plus margin).
STEER_TORQUE_LIMIT_NM = 15.0
#: Steering slew-rate limit (assumed; a geared steering servo turning ~57 deg/s).
STEER_MAX_SPEED_RAD_S = 1.0
#: Time constant of the steering position loop. PyBullet's POSITION_CONTROL commands a
#: joint velocity of ``position_gain * error / dt``; we set ``position_gain = dt / tau``
#: from the current physics time step so the response does not depend on the time step.
STEER_TIME_CONSTANT_S = 0.05
#: PyBullet velocity gain of the steering position loop (1 = track the target velocity 0).
STEER_VELOCITY_GAIN = 1.0
#: Steering joint limits (URDF: +-pi/2); commands are clipped to these.
STEER_LIMIT_RAD = np.pi / 2

#: Viscous damping of the passive rocker pivots, N m s/rad. Assumed: bearings and the
#: differential linkage; small against the ~40 N m gravity moments on a rocker, but enough to
#: damp the rocker's pendulum-like oscillation (the steering links and wheels hang below the
#: pivot) in free fall or over bumps.
ROCKER_DAMPING_NM_S_RAD = 1.0
#: Viscous damping of the steering joints (gearbox drag, assumed).
STEER_DAMPING_NM_S_RAD = 0.1
#: Viscous damping of the wheel joints: zero, the wheel motors' velocity loop and the soil
#: resisting torque are the only wheel-axis torques.
WHEEL_DAMPING_NM_S_RAD = 0.0
#: Torque the rocker differential may transmit. Each rocker carries about half the rover's
#: weight at a lever of half the wheelbase: 35 kg * 9.81 / 2 * 0.22 m = 38 N m; the limit is
#: far above that so the differential never slips.
DIFFERENTIAL_MAX_TORQUE_NM = 1000.0
#: Error reduction of the differential's position drift, per step (PyBullet ``erp``). The
#: gear constraint is a velocity constraint; without this the rocker angles would drift
#: away from left = -right over a long run.
DIFFERENTIAL_ERP = 0.2


class Rover:
    """A PyBullet rover body with named joints, a rocker differential and motors.

    Args:
        client_id: PyBullet physics client id.
        base_position_m: initial world position of the base frame (chassis box centre).
            The default puts the wheel centres at WHEEL_RADIUS_M above flat ground at z = 0.
        base_orientation_xyzw: initial base orientation quaternion (x, y, z, w).
        urdf_path: URDF to load; the spec's (``spec.urdf_path``) if None. It must use the
            spec's link and joint names.
        wheel_torque_limit_nm: drive torque limit of each wheel motor (> 0).
        physics_dt_s: the client's physics step [s], from which the steering loop's gain is
            derived (:class:`rover_env.sim.RoverSim` passes its ``SimConfig``'s, the value it
            sets the client's step to); None: read from the client at every steering command
            (a rover in a client whose step its caller sets and may change).
        spec: the rover's link and joint names, wheels and rocker couplings; DEFAULT_SPEC if
            None.

    Attributes:
        body_id: PyBullet body unique id.
        spec: the rover's :class:`~rover_env.rovers.RoverSpec`.
        wheel_link_ids, wheel_joint_ids: shape (n_wheels,), order ``spec.wheel_names`` (a wheel
            link's index equals its joint's index in PyBullet).
        steer_link_ids, steer_joint_ids: shape (n_steered,), order ``spec.steered_wheels``.
        rocker_link_ids, rocker_joint_ids: shape (n_rockers,), order ``spec.rocker_names``.
        differential_ids: PyBullet constraint ids of the rocker differentials, order
            ``spec.differentials``; differential_id: the first.
        wheel_torque_limit_nm: the drive torque limit in use.
    """

    def __init__(
        self,
        client_id: int,
        base_position_m: Sequence[float] = (0.0, 0.0, NOMINAL_BASE_HEIGHT_M),
        base_orientation_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
        urdf_path: str | pathlib.Path | None = None,
        wheel_torque_limit_nm: float = WHEEL_TORQUE_LIMIT_NM,
        physics_dt_s: float | None = None,
        spec: RoverSpec | None = None,
    ) -> None:
        self.wheel_torque_limit_nm = positive("wheel_torque_limit_nm", wheel_torque_limit_nm)
        self._physics_dt_s = None if physics_dt_s is None else positive("physics_dt_s",
                                                                        physics_dt_s)
        self.client_id = int(client_id)
        self.spec = spec = DEFAULT_SPEC if spec is None else spec
        if not isinstance(spec, RoverSpec):
            raise TypeError(f"spec must be a RoverSpec, got {spec!r}")
        self.urdf_path = pathlib.Path(urdf_path) if urdf_path is not None else spec.urdf_path
        if not self.urdf_path.is_file():
            raise FileNotFoundError(f"rover URDF not found: {self.urdf_path}")
        base_position_m = _vector(base_position_m, 3, "base_position_m")
        base_orientation_xyzw = _vector(base_orientation_xyzw, 4, "base_orientation_xyzw")

        # URDF_USE_INERTIA_FROM_FILE: without it PyBullet recomputes inertias from the
        # collision shapes, and the wheels and steering links (no collision) get ~1e-6 kg m^2.
        self.body_id = p.loadURDF(
            str(self.urdf_path),
            basePosition=base_position_m.tolist(),
            baseOrientation=base_orientation_xyzw.tolist(),
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=self.client_id,
        )

        joints: dict[str, int] = {}
        links: dict[str, int] = {}
        base_name = p.getBodyInfo(self.body_id, physicsClientId=self.client_id)[0].decode()
        links[base_name] = -1
        for j in range(p.getNumJoints(self.body_id, physicsClientId=self.client_id)):
            info = p.getJointInfo(self.body_id, j, physicsClientId=self.client_id)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
        self._link_index = links

        def joint(name: str) -> int:
            try:
                return joints[name]
            except KeyError:
                raise ValueError(f"joint {name!r} not found in {self.urdf_path}") from None

        def link(name: str) -> int:
            try:
                return links[name]
            except KeyError:
                raise ValueError(f"link {name!r} not found in {self.urdf_path}") from None

        if link(spec.base_link) != -1:
            raise ValueError(f"base link of {self.urdf_path} must be {spec.base_link!r}, "
                             f"got {base_name!r}")
        steered = [spec.wheels[i] for i in spec.steered_wheels]
        self.wheel_joint_ids = np.array([joint(w.joint) for w in spec.wheels], dtype=int)
        self.wheel_link_ids = np.array([link(w.link) for w in spec.wheels], dtype=int)
        self.steer_joint_ids = np.array([joint(w.steer_joint) for w in steered], dtype=int)
        self.steer_link_ids = np.array([link(w.steer_link) for w in steered], dtype=int)
        self.rocker_joint_ids = np.array([joint(r.joint) for r in spec.rockers], dtype=int)
        self.rocker_link_ids = np.array([link(r.link) for r in spec.rockers], dtype=int)
        if len(links) != spec.link_count:
            logger.warning(
                "rover URDF %s has %d links, expected %d", self.urdf_path, len(links),
                spec.link_count
            )
        # lists for the PyBullet calls (they want Python ints)
        self._wheel_joints = self.wheel_joint_ids.tolist()
        self._steer_joints = self.steer_joint_ids.tolist()
        self._rocker_joints = self.rocker_joint_ids.tolist()

        for j in self._rocker_joints:
            p.changeDynamics(
                self.body_id,
                j,
                jointDamping=ROCKER_DAMPING_NM_S_RAD,
                physicsClientId=self.client_id,
            )
        for j in self._steer_joints:
            p.changeDynamics(
                self.body_id, j, jointDamping=STEER_DAMPING_NM_S_RAD, physicsClientId=self.client_id
            )
        for j in self._wheel_joints:
            p.changeDynamics(
                self.body_id, j, jointDamping=WHEEL_DAMPING_NM_S_RAD, physicsClientId=self.client_id
            )
        # Passive rockers: switch off PyBullet's default velocity motor (it would act as a brake).
        p.setJointMotorControlArray(
            self.body_id,
            self._rocker_joints,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self._rocker_joints),
            forces=[0.0] * len(self._rocker_joints),
            physicsClientId=self.client_id,
        )
        # A differential: PyBullet's JOINT_GEAR enforces ratio * qdot_a + qdot_b = 0 (its
        # example: "gearRatio > 0 reverses direction"), so gearRatio = +1 gives
        # q_a = -q_b, which keeps the body pitch at the mean of the two rocker pitches.
        # (gearRatio = -1 would lock both rockers to turn together.)
        rocker_index = {name: i for i, name in enumerate(spec.rocker_names)}
        differential_ids = []
        for d in spec.differentials:
            cid = p.createConstraint(
                self.body_id,
                int(self.rocker_link_ids[rocker_index[d.rocker_a]]),
                self.body_id,
                int(self.rocker_link_ids[rocker_index[d.rocker_b]]),
                jointType=p.JOINT_GEAR,
                jointAxis=[0, 1, 0],
                parentFramePosition=[0, 0, 0],
                childFramePosition=[0, 0, 0],
                physicsClientId=self.client_id,
            )
            p.changeConstraint(
                cid,
                gearRatio=float(d.gear_ratio),
                maxForce=DIFFERENTIAL_MAX_TORQUE_NM,
                erp=DIFFERENTIAL_ERP,
                physicsClientId=self.client_id,
            )
            differential_ids.append(cid)
        self.differential_ids = tuple(differential_ids)
        self.differential_id = differential_ids[0] if differential_ids else None
        self._steer_target_rad = np.zeros(spec.n_steered)
        self._wheel_target_rad_s = np.zeros(spec.n_wheels)
        self.set_steering_rad(self._steer_target_rad)
        self.set_wheel_speeds_rad_s(self._wheel_target_rad_s)
        logger.debug(
            "loaded rover %s as body %d, mass %.2f kg",
            self.urdf_path,
            self.body_id,
            self.total_mass_kg(),
        )

    # ------------------------------------------------------------------ commands
    def set_steering_rad(self, angles_rad: Sequence[float] | np.ndarray) -> None:
        """Command the steering angles (order ``spec.steered_wheels``), positive = wheel turns
        left.

        Position control with torque limit STEER_TORQUE_LIMIT_NM, slew-rate limit
        STEER_MAX_SPEED_RAD_S and time constant STEER_TIME_CONSTANT_S; angles are clipped to
        +-STEER_LIMIT_RAD. Holds until the next call. The PyBullet position gain is derived
        from the physics step (the constructor's ``physics_dt_s``; without it the client's at
        the time of the call: then call again after setTimeStep).
        """
        target = np.clip(_vector(angles_rad, self.spec.n_steered, "angles_rad"),
                         -STEER_LIMIT_RAD, STEER_LIMIT_RAD)
        self._steer_target_rad = target
        dt_s = self._physics_dt_s
        if dt_s is None:
            dt_s = p.getPhysicsEngineParameters(physicsClientId=self.client_id)["fixedTimeStep"]
        gain = min(1.0, dt_s / STEER_TIME_CONSTANT_S)
        for j, q in zip(self._steer_joints, target.tolist(), strict=True):
            # setJointMotorControlArray takes no maxVelocity, hence one call per joint.
            p.setJointMotorControl2(
                self.body_id,
                j,
                p.POSITION_CONTROL,
                targetPosition=q,
                targetVelocity=0.0,
                force=STEER_TORQUE_LIMIT_NM,
                positionGain=gain,
                velocityGain=STEER_VELOCITY_GAIN,
                maxVelocity=STEER_MAX_SPEED_RAD_S,
                physicsClientId=self.client_id,
            )

    def set_wheel_speeds_rad_s(self, omega_rad_s: Sequence[float] | np.ndarray) -> None:
        """Command the wheel spin rates (order ``spec.wheel_names``), positive = rolls forward.

        Velocity control; each motor applies at most ``wheel_torque_limit_nm``. Speeds are
        clipped to +-WHEEL_MAX_SPEED_RAD_S. Holds until the next call.
        """
        target = np.clip(
            _vector(omega_rad_s, self.spec.n_wheels, "omega_rad_s"),
            -WHEEL_MAX_SPEED_RAD_S, WHEEL_MAX_SPEED_RAD_S,
        )
        self._wheel_target_rad_s = target
        p.setJointMotorControlArray(
            self.body_id,
            self._wheel_joints,
            p.VELOCITY_CONTROL,
            targetVelocities=target.tolist(),
            forces=[self.wheel_torque_limit_nm] * len(self._wheel_joints),
            physicsClientId=self.client_id,
        )

    @property
    def steering_target_rad(self) -> np.ndarray:
        """The steering angles the motors hold [rad], shape (n_steered,), order
        ``spec.steered_wheels``: the last :meth:`set_steering_rad` command after clipping, a
        copy (a snapshot's or a clone's motor targets)."""
        return self._steer_target_rad.copy()

    @property
    def wheel_speed_target_rad_s(self) -> np.ndarray:
        """The wheel spin rates the motors hold [rad/s], shape (n_wheels,), order WHEEL_NAMES:
        the last :meth:`set_wheel_speeds_rad_s` command after clipping, a copy."""
        return self._wheel_target_rad_s.copy()

    # ------------------------------------------------------------------ readings
    def steering_angles_rad(self) -> np.ndarray:
        """Steering joint angles, shape (n_steered,), order ``spec.steered_wheels``."""
        states = p.getJointStates(self.body_id, self._steer_joints, physicsClientId=self.client_id)
        return np.array([s[0] for s in states])

    def wheel_speeds_rad_s(self) -> np.ndarray:
        """Wheel joint spin rates, shape (n_wheels,), order WHEEL_NAMES (one getJointStates
        call)."""
        states = p.getJointStates(self.body_id, self._wheel_joints, physicsClientId=self.client_id)
        return np.array([s[1] for s in states])

    def wheel_motor_torques_nm(self) -> np.ndarray:
        """Torque each wheel motor applied during the last stepSimulation, shape (n_wheels,).

        PyBullet's ``appliedJointMotorTorque``; sign: positive drives the wheel forward.
        """
        states = p.getJointStates(self.body_id, self._wheel_joints, physicsClientId=self.client_id)
        return np.array([s[3] for s in states])

    def wheel_joint_states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Wheel angles (rad), spin rates (rad/s) and motor torques (N m), each shape (n_wheels,),
        from a single getJointStates call (for the simulation loop)."""
        states = p.getJointStates(self.body_id, self._wheel_joints, physicsClientId=self.client_id)
        arr = np.array([(s[0], s[1], s[3]) for s in states])
        return arr[:, 0], arr[:, 1], arr[:, 2]

    def rocker_angles_rad(self) -> np.ndarray:
        """Rocker joint angles relative to the body, shape (n_rockers,), order ROCKER_NAMES.

        Positive = rocker pitched nose-down about +y (front wheel lower). With the
        differential, left ~= -right.
        """
        states = p.getJointStates(self.body_id, self._rocker_joints, physicsClientId=self.client_id)
        return np.array([s[0] for s in states])

    def total_mass_kg(self) -> float:
        """Sum of the masses of all links, as PyBullet holds them."""
        return float(
            sum(
                p.getDynamicsInfo(self.body_id, i, physicsClientId=self.client_id)[0]
                for i in range(-1, p.getNumJoints(self.body_id, physicsClientId=self.client_id))
            )
        )

    def link_index(self, name: str) -> int:
        """PyBullet link index of a named link (-1 for the base ``body``)."""
        return self._link_index[name]

    # ------------------------------------------------------------------ reset
    def reset(
        self,
        base_position_m: Sequence[float] = (0.0, 0.0, NOMINAL_BASE_HEIGHT_M),
        base_orientation_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    ) -> None:
        """Put the base at a pose with zero velocity, every joint at angle 0 and rate 0, and
        the motor commands back to steering 0 and wheel speed 0."""
        pos = _vector(base_position_m, 3, "base_position_m")
        orn = _vector(base_orientation_xyzw, 4, "base_orientation_xyzw")
        p.resetBasePositionAndOrientation(
            self.body_id, pos.tolist(), orn.tolist(), physicsClientId=self.client_id
        )
        p.resetBaseVelocity(self.body_id, [0, 0, 0], [0, 0, 0], physicsClientId=self.client_id)
        for j in range(p.getNumJoints(self.body_id, physicsClientId=self.client_id)):
            p.resetJointState(self.body_id, j, 0.0, 0.0, physicsClientId=self.client_id)
        self.set_steering_rad(np.zeros(self.spec.n_steered))
        self.set_wheel_speeds_rad_s(np.zeros(self.spec.n_wheels))


def _vector(values: Sequence[float] | np.ndarray, n: int, name: str) -> np.ndarray:
    """A finite float vector of length n, or ValueError naming the argument."""
    arr = np.asarray(values, dtype=float).reshape(-1)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {n} finite numbers, got {values!r}")
    return arr
