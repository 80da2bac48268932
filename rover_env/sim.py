"""The all-wheel dynamics simulation: PyBullet rigid-body rover + terramechanics wheel forces.

Each physics step (default 1/120 s, :data:`DEFAULT_PHYSICS_DT_S`):

1. read the wheel links' poses and velocities in one ``getLinkStates`` call;
2. build each wheel's contact frame from the terrain normal ``n`` under the wheel centre and
   the wheel's axle ``a``: heading ``e_x = normalize(a x n)`` (the wheel heading projected on the
   tangent plane), lateral ``e_y = n x e_x``, ``e_z = n``;
3. sinkage along the normal: ``z = r sqrt(1 - (a.n)^2) - d`` with ``d`` the height of the wheel
   centre above the surface along ``n`` (the lowest point of the tilted wheel disc);
4. ``v_x, v_y`` of the wheel centre in that frame and the spin ``omega = w.a`` -> relaxed slip
   ratio and slip angle (:func:`~rover_env.terramechanics.relax_slip`) -> ``contact_forces``;
5. apply ``F_x e_x + F_y e_y + F_z n`` at the wheel centre (the paper applies the wheel forces at
   each wheel's centre of gravity) and the torque ``-T e_y + M_align n + M_over e_x`` on the
   wheel: the resisting torque about the ground-plane lateral axis and the moments of the
   lateral stresses, whose centre of pressure lies ahead of and below the axle (the complete
   wrench of the stresses, so applying it at the centre is exact), then step.

Steps 2-5 run in :class:`rover_env.wheel_contact.WheelSoilContact`, which owns the slip states
and one numba-compiled contact step for the wheels.

How the wheels are supported: the wheels have no rigid contact with the ground (no collision
shapes). Their sinkage comes from their position, the vertical force from the soil model, plus a
vertical damping ``-c_z v_n`` for the soil's plasticity (the pressure-sinkage law alone is an
undamped spring); the normal force is never negative (soil does not pull). The chassis and
rockers keep rigid contacts with the terrain body for belly strikes and tip-over.

At rest the rolling resistance of the model (F_x(s=0) < 0) is faded out (see
``SimConfig.rest_speed_m_s``): otherwise a parked rover is pushed backwards by a resistance that
only a rolling wheel has.

Slip at low speed: eq. 1 and 2 divide by the travel speed. Here the slip states follow
first-order relaxation dynamics with relaxation length ``relaxation_length_m`` (steady rolling
gives eq. 1 and 2 exactly; a stopped wheel's soil deflects like a spring, so a parked rover holds
on a slope instead of creeping), and a damping term ``slip_damping_time_s`` times the rate of
the slip state is added to the slip the forces see (it vanishes in steady rolling, and damps the
otherwise undamped soil spring of a parked wheel).

The simulation knows nothing of rewards: it exposes pose, velocities and per-wheel telemetry
(:class:`WheelTelemetry`), motor torques and the drive energy.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pybullet as p

from . import rover as rover_mod
from .rover import Rover
from .rovers import DEFAULT_ROVER, RoverSpec
from .soil_map import SoilMap
from .terrain import SlopeTerrain, Terrain
from .terramechanics import (
    PAPER_MODEL,
    ContactModel,
    SoilParameters,
    WheelGeometry,
    contact_forces,
    static_sinkage,
)
from .terramechanics.forces import (
    N_KERNEL_PARAMETERS,
    N_RUT_PARAMETERS,
    QUADRATURE_TABLE,
    check_gravity,
)
from .units import EARTH_GRAVITY_M_S2
from .validation import finite, invalid, is_int, non_negative, positive
from .wheel_contact import (
    N_TELEMETRY,
    SLIP_DAMPING_SCHEMES,
    VERTICAL_SCHEMES,
    WheelSoilContact,
    wheel_contact,
)

log = logging.getLogger(__name__)

__all__ = ["SimConfig", "RoverSim", "WheelTelemetry", "RoverPose", "quat_to_matrix",
           "DEFAULT_PHYSICS_DT_S", "MIN_PHYSICS_DT_S", "MAX_PHYSICS_DT_S", "check_physics_dt_s",
           "physics_steps_per_period", "WHEEL_LINK_MASS_KG", "max_stable_physics_dt_s"]

#: Default physics step: 120 Hz, the largest step that passes the convergence checks against
#: 1/240 s (PyBullet's default, and the env's earlier one): with the implicit slip
#: damping (``SimConfig``'s default with it) the paper's five cases within 0.78 mm / 0.035 deg
#: of the explicit 1/240 s runs (docs/experiments/vertical_scheme.md); with the explicit
#: damper 1/100 s already drifts 1.4 mm / 0.18 deg, 1/80 s 51 mm (docs/experiments/physics_dt.md).
DEFAULT_PHYSICS_DT_S = 1.0 / 120.0
#: Finest physics step: 10 kHz, 83 x the default 120 Hz. With the env's longest control period
#: (1 s, ``rover_env.config.MAX_CONTROL_PERIOD_S``) it keeps a control step to at most 10^4
#: physics steps (~0.5 s of wall time); finer steps hang the env.
MIN_PHYSICS_DT_S = 1e-4
#: Coarsest physics step: 50 Hz; coarser steps make the soil contact unstable.
MAX_PHYSICS_DT_S = 0.02
#: Mass of the default rover's wheel link [kg], the lightest body the soil's vertical force
#: moves: the mass of :func:`max_stable_physics_dt_s` (the lightest is the conservative choice).
WHEEL_LINK_MASS_KG = DEFAULT_ROVER.wheel_link_mass_kg


@functools.lru_cache(maxsize=4096)
def max_stable_physics_dt_s(soil: SoilParameters, wheel: WheelGeometry,
                            gravity_m_s2: float = EARTH_GRAVITY_M_S2,
                            mass_kg: float = WHEEL_LINK_MASS_KG,
                            model: ContactModel = PAPER_MODEL,
                            rover: RoverSpec = DEFAULT_ROVER) -> float:
    """Largest physics step [s] at which the soil spring under a wheel is integrated stably:
    ``2 sqrt(m / K)``, the limit ``omega h < 2`` of the symplectic (semi-implicit) Euler step
    PyBullet takes, with ``K = dF_z/dz`` at the static sinkage of one wheel's share of the
    rover's weight (``rover.mass_kg / rover.n_wheels``) and ``m`` the wheel link's mass.

    Why: the soil's vertical force is applied explicitly (``docs/simulation.md``), so a soil
    stiffer than ``4 m / h^2`` makes the wheels chatter and, far enough past it, throws the
    rover. Measured against it: the presets' K is 4.8e3 (Table 1) to 3.7e4 N/m (LETE sand;
    bound 10.4 ms, above the default 8.3 ms; LETE tips over at 1/60 s and runs 24% slow at
    1/80 s, docs/experiments/vertical_scheme.md); the corner soils at the plate-pressure limit
    have 6e5-1e7 N/m (bounds 0.6-2.5 ms) and at 1/120 s threw the rover at 14-22 m/s.
    Cached: the env checks the same soils (a condition's, its ranges' corners) at every
    construction."""
    load_n = rover.mass_kg * gravity_m_s2 / rover.n_wheels
    z = float(static_sinkage(soil, wheel, load_n, gravity_m_s2=gravity_m_s2, model=model))
    dz = max(1e-3 * z, 1e-9)
    fz = contact_forces(soil, wheel, np.array([z + dz, max(z - dz, 0.0)]), 0.0, 0.0,
                        gravity_m_s2, model).vertical_force_n
    stiffness = float(fz[0] - fz[1]) / (z + dz - max(z - dz, 0.0))
    return 2.0 * math.sqrt(mass_kg / max(stiffness, 1e-12))


#: Most sub-steps of ``SimConfig.vertical_scheme="substep"`` (each is a force evaluation).
MAX_VERTICAL_SUBSTEPS = 64


def check_physics_dt_s(value, name: str = "physics_dt_s") -> float:
    """A physics step [s] as a float in [MIN_PHYSICS_DT_S, MAX_PHYSICS_DT_S], else ValueError."""
    dt = positive(name, value)
    if dt < MIN_PHYSICS_DT_S:
        raise invalid(name, value, f"must be >= {MIN_PHYSICS_DT_S:g} s")
    if dt > MAX_PHYSICS_DT_S:
        raise invalid(name, value, f"must be <= {MAX_PHYSICS_DT_S:g} s")
    return dt


def physics_steps_per_period(period_s: float, physics_dt_s: float,
                             name: str = "period_s") -> int:
    """The whole number of physics steps in ``period_s`` (e.g. a control period), else a
    ValueError naming ``name``. The multiple is checked relative to float32's resolution (6e-8),
    so that np.float32 periods and steps pass."""
    n_steps = round(period_s / physics_dt_s)
    if n_steps < 1 or not math.isclose(n_steps * physics_dt_s, period_s, rel_tol=1e-6):
        raise invalid(name, period_s,
                      f"must be an integer multiple of physics_dt_s={physics_dt_s!r}")
    return int(n_steps)


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """Numerical settings of the coupled simulation (SI units).

    Attributes:
        physics_dt_s: physics time step (PyBullet fixedTimeStep), in [MIN_PHYSICS_DT_S,
            MAX_PHYSICS_DT_S]. The simulation's one value of it: the client's time step, the
            contact rows' step, the rover's steering gain and the clock are set from it.
        gravity_m_s2: gravity magnitude (Earth, ``rover_env.units.EARTH_GRAVITY_M_S2``: the
            paper's test bed), in (0, ``MAX_GRAVITY_M_S2``] m/s^2.
        relaxation_length_m: slip relaxation length sigma. 0.01 m, about a third of the contact
            patch length at the static sinkage: short enough that at 0.09 m/s the slip lags
            by 0.11 s, long enough that the parked-wheel soil spring is stable at 240 Hz.
        slip_damping_time_s: damping of the slip states (s); 0.02 s damps the parked-wheel
            spring (natural period ~0.1 s) to a damping ratio of about 0.5.
        soil_damping_n_s_m: vertical damping c_z per wheel (N s/m). The soil spring is about
            5 kN/m per wheel at the static sinkage; 300 N s/m with ~9 kg per wheel gives a
            damping ratio of about 0.7.
        rest_speed_m_s: below about this wheel speed the rolling part of the model fades out.
            The model's F_x(s = 0) < 0 (compaction resistance) and T(s = 0) > 0 describe a
            *rolling* wheel's asymmetric stress; a wheel at rest has neither. The simulation
            applies ``F(s) - (1 - tanh(V / rest_speed_m_s)) F(s = 0)`` for F_x and T, with V the
            larger of |r omega| and |v_x|: the full model above ~2 rest speeds, a pure
            slip-displacement spring at rest. The aligning moment (the side force acting ahead
            of the axle, on a rolling wheel's patch) fades out the same way, by
            ``tanh(V / rest_speed_m_s)``: a parked wheel's patch is symmetric. 0.01 m/s is 11%
            of the paper's travel speed.
        wheel_torque_limit_nm: drive torque limit of each wheel motor.
        vertical_scheme: time integration of the vertical soil force (opt-in study,
            docs/experiments/vertical_scheme.md): "explicit" (the default: ``F_z(z) - c_z v_n``
            from the state at the step's start), "semi_implicit" (a linearised backward-Euler
            step of each wheel's vertical degree of freedom, dF_z/dz by finite difference) or
            "substep" (``vertical_substeps`` sub-steps of that degree of freedom against the
            nonlinear F_z, the averaged force applied); see
            :func:`rover_env.wheel_contact._vertical_force`.
        vertical_mass_kg: effective mass of a wheel's vertical degree of freedom in those two
            schemes (9 kg: a quarter of the rover); unused by "explicit".
        vertical_substeps: sub-steps of "substep", an int in [1, MAX_VERTICAL_SUBSTEPS].
        slip_damping_scheme: time integration of the slip-rate damping term
            (docs/experiments/vertical_scheme.md): "implicit" (the default since the physics
            step became 1/120 s: the damper taken at the step's end, the gain over
            ``1 + h c / slip_damping_mass_kg``, c = the slip stiffness times the gain; at
            1/120 s the explicit damper chatters and doubles the wheel-force peak of a sudden
            stop, 2.08 against 1.17 x the static load), "explicit" (the gain
            ``slip_damping_time_s / relaxation_length_m`` on the rate at the step's start: the
            default before, with 1/240 s) or
            "rest_only" (the gain faded out with the rest weight); see
            :func:`rover_env.wheel_contact._slip_damping_gains`.
        slip_damping_mass_kg: effective mass [kg] the "implicit" damper acts on (1 kg: about
            the yaw inertia over four wheel lever arms squared, the mode that chatters).

    The numerical fields are finite and > 0 (``slip_damping_time_s`` may be 0); they are stored
    as floats (``vertical_substeps`` as an int).
    """

    physics_dt_s: float = DEFAULT_PHYSICS_DT_S
    gravity_m_s2: float = EARTH_GRAVITY_M_S2
    relaxation_length_m: float = 0.01
    slip_damping_time_s: float = 0.02
    soil_damping_n_s_m: float = 300.0
    rest_speed_m_s: float = 0.01
    wheel_torque_limit_nm: float = rover_mod.WHEEL_TORQUE_LIMIT_NM
    vertical_scheme: str = "explicit"
    vertical_mass_kg: float = 9.0
    vertical_substeps: int = 4
    slip_damping_scheme: str = "implicit"
    slip_damping_mass_kg: float = 1.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            name, value = f.name, getattr(self, f.name)
            if name in ("vertical_scheme", "slip_damping_scheme"):
                schemes = VERTICAL_SCHEMES if name == "vertical_scheme" else SLIP_DAMPING_SCHEMES
                if not isinstance(value, str) or value not in schemes:
                    raise invalid(name, value, f"must be one of {sorted(schemes)}")
                continue
            if name == "vertical_substeps":
                if not is_int(value) or not 1 <= value <= MAX_VERTICAL_SUBSTEPS:
                    raise invalid(name, value,
                                  f"must be an int in [1, {MAX_VERTICAL_SUBSTEPS}]")
                object.__setattr__(self, name, int(value))
                continue
            if name == "physics_dt_s":
                value = check_physics_dt_s(value)
            elif name == "gravity_m_s2":
                value = check_gravity(value)
            elif name == "slip_damping_time_s":
                value = non_negative(name, value)
            else:
                value = positive(name, value)
            object.__setattr__(self, name, value)

    @classmethod
    def for_rover(cls, rover: RoverSpec, **fields) -> SimConfig:
        """The settings a rover is simulated with: its spec's ``physics_dt_s`` and
        ``soil_damping_n_s_m`` (the step its suspension needs, the damping of its wheel load),
        the other fields' defaults, then ``fields`` (any SimConfig field) over them."""
        if not isinstance(rover, RoverSpec):
            raise invalid("rover", rover, "must be a RoverSpec")
        return cls(**{"physics_dt_s": rover.physics_dt_s,
                      "soil_damping_n_s_m": rover.soil_damping_n_s_m, **fields})


class WheelTelemetry(NamedTuple):
    """Per-wheel state of the last physics step, each shape (n_wheels,) in order WHEEL_NAMES
    (forces in the wheel contact frame, as applied)."""

    slip_ratio: np.ndarray
    slip_angle_rad: np.ndarray
    sinkage_m: np.ndarray
    drawbar_pull_n: np.ndarray
    side_force_n: np.ndarray
    vertical_force_n: np.ndarray
    resisting_torque_nm: np.ndarray
    aligning_moment_nm: np.ndarray
    overturning_moment_nm: np.ndarray
    motor_torque_nm: np.ndarray
    wheel_speed_rad_s: np.ndarray
    v_x_m_s: np.ndarray
    v_y_m_s: np.ndarray


class RoverPose(NamedTuple):
    """Base (chassis) state in the world frame."""

    position_m: np.ndarray  # (3,)
    orientation_xyzw: np.ndarray  # (4,)
    roll_pitch_yaw_rad: np.ndarray  # (3,)
    linear_velocity_m_s: np.ndarray  # (3,)
    angular_velocity_rad_s: np.ndarray  # (3,)


def quat_to_matrix(q_xyzw: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) in PyBullet's (x, y, z, w) order."""
    q = np.asarray(q_xyzw, dtype=float)
    if q.shape == (4,):  # one quaternion (every env step): the same arithmetic on floats
        x, y, z, w = q.tolist()
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ])
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


class RoverSim:
    """The rover on a terrain of one soil, stepped with terramechanics wheel forces.

    Args:
        terrain: ground geometry (height and normal under each wheel).
        soil: soil parameters.
        config: numerical settings; None: the rover's (:meth:`SimConfig.for_rover`).
        gui: open the PyBullet GUI instead of a headless (DIRECT) client.
        wheel: wheel geometry for the soil model (default: the rover's rim, no grousers); its
            radius and width must be the rover's (the URDF's).
        contact_model: the wheel-soil model's options
            (:class:`~rover_env.terramechanics.ContactModel` or a name of ``CONTACT_MODELS``;
            None: the paper's model).
        rover: the rover's spec (:mod:`rover_env.rovers`); None: the default rover.
    """

    def __init__(self, terrain: Terrain, soil: SoilParameters, config: SimConfig | None = None,
                 gui: bool = False, wheel: WheelGeometry | None = None,
                 contact_model: ContactModel | str | None = None,
                 rover: RoverSpec | None = None) -> None:
        self.terrain = terrain
        #: The rover's spec (wheels, geometry, masses).
        self.spec = spec = rover_mod.DEFAULT_SPEC if rover is None else rover
        if not isinstance(spec, RoverSpec):
            raise ValueError(f"rover={rover!r} is invalid: must be a RoverSpec")
        self.config = config or SimConfig.for_rover(spec)
        wheel = wheel or WheelGeometry(spec.wheel_radius_m, spec.wheel_width_m)
        if not isinstance(wheel, WheelGeometry) or (wheel.radius_m, wheel.width_m) != (
                spec.wheel_radius_m, spec.wheel_width_m):
            raise ValueError(f"wheel={wheel!r} is invalid: must be WheelGeometry with the "
                             f"rover's radius_m={spec.wheel_radius_m} and "
                             f"width_m={spec.wheel_width_m}")
        cfg = self.config
        #: The soil contact of the rover's wheels (slip states, soil and wheel parameters).
        self.contact = WheelSoilContact(
            soil, wheel, dt_s=cfg.physics_dt_s, relaxation_length_m=cfg.relaxation_length_m,
            slip_damping_time_s=cfg.slip_damping_time_s,
            soil_damping_n_s_m=cfg.soil_damping_n_s_m, rest_speed_m_s=cfg.rest_speed_m_s,
            gravity_m_s2=cfg.gravity_m_s2, n_wheels=spec.n_wheels,
            vertical_scheme=cfg.vertical_scheme,
            vertical_mass_kg=cfg.vertical_mass_kg, vertical_substeps=cfg.vertical_substeps,
            slip_damping_scheme=cfg.slip_damping_scheme,
            slip_damping_mass_kg=cfg.slip_damping_mass_kg, model=contact_model)
        self.client_id = p.connect(p.GUI if gui else p.DIRECT)
        try:
            self._build_world(terrain)
        except Exception:
            p.disconnect(self.client_id)
            self.client_id = None
            raise
        self.wheel_mass_share_n = (self.rover.total_mass_kg() * self.config.gravity_m_s2
                                   / spec.n_wheels)
        #: The physics loop of this simulation alone (:meth:`step`).
        self._batch: SimBatch | None = None
        #: The deformation grid of a deformable terrain (rover_env.deformable_terrain), or None
        #: (every wheel on fresh soil); cleared by :meth:`reset`.
        self.deformation = None
        self._reset_state()

    # ------------------------------------------------------------------ set-up
    def _build_world(self, terrain: Terrain) -> None:
        """Populate the (empty) PyBullet world: settings, ground body, rover."""
        cid = self.client_id
        p.setTimeStep(self.config.physics_dt_s, physicsClientId=cid)
        p.setGravity(0.0, 0.0, -self.config.gravity_m_s2, physicsClientId=cid)
        self.terrain = terrain
        self.terrain_id = terrain.add_to_pybullet(cid)
        self.rover = Rover(cid, wheel_torque_limit_nm=self.config.wheel_torque_limit_nm,
                           physics_dt_s=self.config.physics_dt_s, spec=self.spec)
        self._body = self.rover.body_id
        self._wheel_links = [int(i) for i in self.rover.wheel_link_ids]
        self._wheel_joints = [int(i) for i in self.rover.wheel_joint_ids]

    def rebuild(self, terrain: Terrain) -> None:
        """Empty the PyBullet world (``resetSimulation``) and build it again on ``terrain``, in
        the same client (and GUI window): afterwards the client is in the state of a newly
        constructed simulation's, so an episode played after it is bit-identical to one played
        in a fresh simulation. (Re-posing the bodies is not: PyBullet keeps contact manifolds
        and broadphase pairs from earlier contacts, e.g. a belly strike, and their order
        changes the constraint solver's rounding, measured 1e-16 to 1e-4 in an env's reward
        60 steps later.) Costs about one URDF load (~13 ms). Snapshots of :meth:`save_state`
        do not survive it; call :meth:`reset` afterwards to place the rover."""
        p.resetSimulation(physicsClientId=self.client_id)
        self._build_world(terrain)
        self._batch = None
        self._reset_state()

    def _reset_state(self) -> None:
        self.time_s = 0.0
        self.energy_j = 0.0
        self.contact.reset()
        self._last_joints = None

    @property
    def rut_depth_m(self) -> np.ndarray:
        """Each wheel's rut depth at the last physics step: the depth of the surface it met
        below the undisturbed soil [m] (zeros without a deformation grid), a copy."""
        if self.deformation is None:
            return np.zeros(self.spec.n_wheels)
        return self.deformation.last_floor_m.copy()

    @property
    def wheel(self) -> WheelGeometry:
        """The wheel geometry of the soil model."""
        return self.contact.wheel

    @property
    def soil(self) -> SoilParameters:
        """The soil under the rover; may be replaced between steps (e.g. on env reset)."""
        return self.contact.soil

    @soil.setter
    def soil(self, soil: SoilParameters) -> None:
        self.contact.soil = soil

    @property
    def soil_map(self) -> SoilMap | None:
        """Which soil lies where (the contact's :attr:`~WheelSoilContact.soil_map`), or None:
        :attr:`soil` everywhere."""
        return self.contact.soil_map

    @soil_map.setter
    def soil_map(self, soil_map: SoilMap | None) -> None:
        self.contact.soil_map = soil_map

    def static_sinkage_m(self, load_n: float | None = None) -> float:
        """Sinkage at which one wheel carries ``load_n`` (default: a quarter of the weight)."""
        load = self.wheel_mass_share_n if load_n is None else load_n
        return float(static_sinkage(self.soil, self.wheel, load,
                                    gravity_m_s2=self.config.gravity_m_s2,
                                    model=self.contact.model))

    def reset(self, x_m: float = 0.0, y_m: float = 0.0, yaw_rad: float = 0.0,
              steering_rad=None) -> None:
        """Place the rover on the terrain at (x, y) with heading ``yaw_rad`` (about the surface
        normal, 0 = +x), its wheels at the static sinkage of a quarter of its weight, at rest.

        The base orientation aligns the body's z with the terrain normal at (x, y); steering
        joints start at ``steering_rad`` (default 0) so no time is spent turning them.
        """
        for name, v in (("x_m", x_m), ("y_m", y_m), ("yaw_rad", yaw_rad)):
            finite(name, v)
        n = self.terrain.normal(x_m, y_m).reshape(3)
        h = float(self.terrain.height_m(x_m, y_m))
        # Body frame: z = n, x = heading rotated by yaw inside the tangent plane.
        ref = np.array([1.0, 0.0, 0.0])
        e1 = ref - ref.dot(n) * n
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        bx = math.cos(yaw_rad) * e1 + math.sin(yaw_rad) * e2
        by = np.cross(n, bx)
        rot = np.column_stack([bx, by, n])
        quat = _matrix_to_quat(rot)
        sink = self.static_sinkage_m()
        centre = np.array([x_m, y_m, h]) + n * (self.spec.nominal_base_height_m - sink)
        self.rover.reset(centre, quat)
        steer = (np.zeros(self.spec.n_steered) if steering_rad is None
                 else np.asarray(steering_rad, dtype=float))
        for j, q in zip(self.rover.steer_joint_ids, steer):
            p.resetJointState(self._body, int(j), float(q), 0.0, physicsClientId=self.client_id)
        self.rover.set_steering_rad(steer)
        self.rover.set_wheel_speeds_rad_s(np.zeros(self.spec.n_wheels))
        self._reset_state()
        if self.deformation is not None:
            self.deformation.reset()

    def set_terrain(self, terrain: Terrain) -> None:
        """Replace the ground (e.g. a new slope on an env reset) in the same PyBullet client;
        call :meth:`reset` afterwards to place the rover on it."""
        p.removeBody(self.terrain_id, physicsClientId=self.client_id)
        self.terrain = terrain
        self.terrain_id = terrain.add_to_pybullet(self.client_id)

    def set_commands(self, steering_rad, wheel_speed_rad_s) -> None:
        """Steering angle targets [rad] and wheel spin-rate targets [rad/s], order WHEEL_NAMES.
        Clipped to the actuator limits (see :mod:`rover_env.rover`)."""
        self.rover.set_steering_rad(steering_rad)
        self.rover.set_wheel_speeds_rad_s(wheel_speed_rad_s)

    # ------------------------------------------------------------------ snapshots
    def save_state(self) -> tuple:
        """A snapshot of everything a step depends on: the PyBullet state (``saveState``) and
        :meth:`step_state`. Restore it with :meth:`restore_state`, free it with
        :meth:`remove_state`."""
        return (p.saveState(physicsClientId=self.client_id), *self.step_state())

    def restore_state(self, snapshot: tuple) -> None:
        """Put the simulation back to a :meth:`save_state` snapshot (which stays valid)."""
        p.restoreState(snapshot[0], physicsClientId=self.client_id)
        self.set_step_state(snapshot[1:])

    def step_state(self) -> tuple:
        """Everything a step depends on besides PyBullet's own state, as copies: the slip
        states, the clock and energy, the last joint readings, the motor targets and a
        deformable terrain's ruts (None without a deformation grid). Another simulation of the
        same configuration takes it with :meth:`set_step_state` once its PyBullet state is this
        one's (a planner's clones, restored from this client's ``saveBullet`` file): a
        ``saveState`` snapshot does not cross clients, this does."""
        grid = None if self.deformation is None else self.deformation.get_state()
        return (self.contact.get_state(), self.time_s, self.energy_j, self._last_joints,
                self.rover.steering_target_rad, self.rover.wheel_speed_target_rad_s, grid)

    def set_step_state(self, state: tuple) -> None:
        """Take a :meth:`step_state` (this simulation's or another's; it stays valid): the
        PyBullet state is the caller's to restore first."""
        contact, self.time_s, self.energy_j, self._last_joints, steer, wheels, grid = state
        if self.deformation is not None:
            self.deformation.set_state(grid)
        self.contact.set_state(contact)
        self.set_commands(steer, wheels)

    def remove_state(self, snapshot: tuple) -> None:
        """Free a snapshot's PyBullet state."""
        p.removeState(snapshot[0], physicsClientId=self.client_id)

    # ------------------------------------------------------------------ the loop
    def wheel_forces(self):
        """Compute (without applying) the soil's wrench on the wheels from the current state and
        advance the slip states by one physics step (the contact state is then in
        ``self.contact.telemetry``).

        Returns ``(force_world_n, torque_world_nm, positions_m)``, each (n_wheels, 3).
        """
        state, normal, ground = self.wheel_contact_inputs()
        force, torque = self.contact.step(state, normal, ground)
        return force, torque, state[:, 0:3]

    @property
    def bullet_handles(self) -> tuple[int, int, list[int], list[int]]:
        """``(client_id, body_id, wheel_link_ids, wheel_joint_ids)``, order WHEEL_NAMES: what
        the PyBullet calls of a physics step take (:class:`SimBatch`, the benchmark's timing of
        them), the ids as lists of Python ints (PyBullet wants those). Do not modify them."""
        return self.client_id, self._body, self._wheel_links, self._wheel_joints

    def record_physics_step(self, joint_states) -> None:
        """Account for one physics step the loop (:class:`SimBatch`) took of this simulation:
        the clock, the drive energy (``|omega tau| dt`` of each wheel motor) and the wheel
        joint readings (``getJointStates`` of ``wheel_joint_ids``) that :attr:`telemetry`
        reports."""
        dt = self.config.physics_dt_s
        self.energy_j += sum(abs(s[1] * s[3]) for s in joint_states) * dt
        self.time_s += dt
        self._last_joints = joint_states

    def wheel_contact_inputs(self):
        """The wheel-soil step's inputs in the current state: ``(link_states (n_wheels, 13):
        position, quaternion (x, y, z, w), linear and angular velocity of each wheel in the
        world frame, normal (n_wheels, 3), ground_m (n_wheels,))``, the terrain under each
        wheel centre."""
        states = p.getLinkStates(self._body, self._wheel_links, computeLinkVelocity=1,
                                 computeForwardKinematics=1, physicsClientId=self.client_id)
        state = np.array([s[0] + s[1] + s[6] + s[7] for s in states])
        ground, normal = self.terrain.height_and_normal(state[:, 0], state[:, 1])
        return state, normal, ground

    def step(self, n_steps: int = 1) -> None:
        """Advance ``n_steps`` physics steps, applying the soil forces before each: the loop of
        :class:`SimBatch`, with this simulation alone (so a sub-env of the vector env and the
        single env run the same code)."""
        if self._batch is None:
            self._batch = SimBatch([self])
        self._batch.step([n_steps])

    @property
    def telemetry(self) -> WheelTelemetry:
        """Per-wheel state of the last physics step (see :class:`WheelTelemetry`)."""
        js = self._last_joints
        if js is None:
            zero = np.zeros(self.spec.n_wheels)
            return WheelTelemetry(*([zero.copy() for _ in WheelTelemetry._fields]))
        return WheelTelemetry(
            **self.contact.telemetry._asdict(),
            motor_torque_nm=np.array([s[3] for s in js]),
            wheel_speed_rad_s=np.array([s[1] for s in js]),
        )

    # ------------------------------------------------------------------ readings
    def pose(self) -> RoverPose:
        """Base pose and velocity in the world frame."""
        cid = self.client_id
        pos, orn = p.getBasePositionAndOrientation(self._body, physicsClientId=cid)
        lin, ang = p.getBaseVelocity(self._body, physicsClientId=cid)
        return RoverPose(np.array(pos), np.array(orn),
                         np.array(p.getEulerFromQuaternion(orn)), np.array(lin), np.array(ang))

    def slope_frame(self, pose: RoverPose | None = None) -> dict:
        """Position and heading in the slope frame: x along the contour, y uphill along the
        surface (the terrain's mean ``uphill`` and ``surface_normal``; world y and z for a
        terrain without a mean slope),
        yaw of the body x axis in the tangent plane
        (0 = along +x, positive = turned uphill/left), roll and pitch relative to the surface;
        and the world y (``world_y_m``, horizontal: where the base is on a map)."""
        pose = pose or self.pose()
        e_up, n = self.terrain.uphill, self.terrain.surface_normal
        rot = quat_to_matrix(pose.orientation_xyzw)
        bx, by = rot[:, 0], rot[:, 1]
        yaw = math.atan2(bx.dot(e_up), bx[0])
        # clipped against round-off (min/max: np.clip's cost on scalars is the frame's largest)
        pitch = -math.asin(min(max(float(bx.dot(n)), -1.0), 1.0))
        roll = math.asin(min(max(float(by.dot(n)), -1.0), 1.0))
        return {
            "x_m": float(pose.position_m[0]),
            "y_m": float(pose.position_m.dot(e_up)),
            "yaw_rad": yaw,
            "roll_rad": roll,
            "pitch_rad": pitch,
            "speed_m_s": float(np.linalg.norm(pose.linear_velocity_m_s)),
            "world_y_m": float(pose.position_m[1]),
        }

    def close(self) -> None:
        """Disconnect the PyBullet client (idempotent)."""
        if self.client_id is not None and p.isConnected(self.client_id):
            p.disconnect(self.client_id)
        self.client_id = None

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


def _matrix_to_quat(rot: np.ndarray) -> list[float]:
    """Quaternion (x, y, z, w) of a proper rotation matrix."""
    m = rot
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return [x, y, z, w]


# ---------------------------------------------------------------------- the physics loop
def _is_uniform_slope(terrain) -> bool:
    """Whether the terrain's per-step query is SlopeTerrain's (height y tan, constant normal)."""
    return (isinstance(terrain, SlopeTerrain)
            and type(terrain).height_and_normal is SlopeTerrain.height_and_normal)


class SimBatch:
    """``N`` simulations (each its own PyBullet client) stepped with one contact-kernel call per
    physics step for all their wheels (rovers of any wheel counts): the physics loop of :meth:`RoverSim.step` (a batch of
    one) and of the vector env (:mod:`rover_env.vector`).

    Each simulation keeps its own client, terrain, soil and slip states, so each one's physics
    is the single simulation's: per physics step, every simulation's wheel states are read, the
    contact step of all wheels is one call of :func:`rover_env.wheel_contact.wheel_contact`
    (parameters per wheel row; a row's result does not depend on the other rows), the terrain
    under the wheels of uniform slopes is read for all of them at once, then each simulation's
    forces are applied and its client stepped. Afterwards every simulation's state (slip states,
    telemetry, drive energy, clock, last joint readings) is what stepping it alone leaves.

    The simulations may be reset, get new terrains or soils between :meth:`step` calls (an env
    reset does): the per-row parameters are re-read when a simulation's soil parameters or
    terrain object changed.
    """

    def __init__(self, sims: Sequence[RoverSim]) -> None:
        self.sims = list(sims)
        n = len(self.sims)
        if n < 1:
            raise ValueError("SimBatch needs at least one simulation")
        #: Wheels of each rover, and its first row: simulation i has the kernel rows
        #: row_starts[i] .. row_starts[i] + wheel_counts[i] (rovers of any wheel counts mix).
        self.wheel_counts = [sim.spec.n_wheels for sim in self.sims]
        self.row_starts = np.concatenate(([0], np.cumsum(self.wheel_counts)[:-1])).tolist()
        rows = sum(self.wheel_counts)
        # 5 columns unless a simulation uses an opt-in vertical scheme (its rows are wider;
        # the others' extra columns are 0, the explicit code)
        width = max(sim.contact.sim_rows.shape[1] for sim in self.sims)
        # copies of the contacts' rows (dt_s column included: each sim's SimConfig's), stacked
        # for one kernel call; re-copied when a contact's rows change (_refresh)
        self._sim_rows = np.zeros((rows, width))
        self._soil_rows = np.zeros((rows, N_KERNEL_PARAMETERS))
        self._tan_rows = np.zeros(rows)
        self._normal_rows = np.zeros((rows, 3))
        self._slow_terrain: list[int] = []
        self._mapped_soil: list[int] = []
        self._deformable: list[int] = []
        self._keys: list[tuple | None] = [None] * n
        self._cache: dict[tuple[int, ...], tuple] = {}

    @classmethod
    def of(cls, sims: Sequence[RoverSim], batch: SimBatch | None = None) -> SimBatch:
        """``batch`` if it holds exactly ``sims`` (the same objects, in order), else a new
        batch of them: what a stepper of several envs calls every step, since an env may
        replace its simulation."""
        if batch is not None and len(batch.sims) == len(sims) and all(
                a is b for a, b in zip(batch.sims, sims)):
            return batch
        return cls(sims)

    def _refresh(self) -> None:
        """Re-read each simulation's contact parameters and terrain if they changed."""
        changed = False
        # deformable terrains add the four rut columns (zeros, fresh soil, for the others)
        width = (N_RUT_PARAMETERS if any(sim.deformation is not None for sim in self.sims)
                 else N_KERNEL_PARAMETERS)
        if self._soil_rows.shape[1] != width:
            self._soil_rows = np.zeros((self._soil_rows.shape[0], width))
            self._keys = [None] * len(self.sims)
        for i, sim in enumerate(self.sims):
            contact = sim.contact
            # the objects themselves (not their ids, which a freed object's successor may reuse)
            key = (contact.soil_rows, contact.sim_rows, sim.terrain, sim.deformation,
                   contact.soil_map)
            seen = self._keys[i]
            if seen is not None and all(a is b for a, b in zip(key, seen)):
                continue
            changed = True
            self._keys[i] = key
            rows = self._rows(i)
            self._sim_rows[rows, :contact.sim_rows.shape[1]] = contact.sim_rows
            self._soil_rows[rows, :N_KERNEL_PARAMETERS] = contact.soil_rows
            self._soil_rows[rows, N_KERNEL_PARAMETERS:] = 0.0
            if _is_uniform_slope(sim.terrain):
                # y * tan and the constant normal, as SlopeTerrain.height_and_normal gives them
                self._tan_rows[rows] = float(sim.terrain.height_m(0.0, 1.0))
                self._normal_rows[rows] = sim.terrain.normal(0.0, 0.0)
        if changed:
            self._slow_terrain = [i for i, sim in enumerate(self.sims)
                                  if not _is_uniform_slope(sim.terrain)]
            self._deformable = [i for i, sim in enumerate(self.sims)
                                if sim.deformation is not None]
            self._mapped_soil = [i for i, sim in enumerate(self.sims)
                                 if sim.contact.soil_map is not None]
            self._cache = {}

    def _rows(self, i: int) -> slice:
        """Simulation ``i``'s rows of the stacked arrays."""
        return slice(self.row_starts[i], self.row_starts[i] + self.wheel_counts[i])

    def _rows_of(self, active: tuple[int, ...]) -> tuple:
        """(row index or None for all, sim rows, soil rows, tan rows, normal rows, each active
        simulation's first row in them, slow terrains as (first row in the active rows, sim
        index), deformable terrains likewise, soil maps likewise) of a set of active
        simulations."""
        cached = self._cache.get(active)
        if cached is None:
            if len(active) == len(self.sims):
                starts = self.row_starts
                cached = (None, self._sim_rows, self._soil_rows, self._tan_rows,
                          self._normal_rows, starts,
                          [(starts[i], i) for i in self._slow_terrain],
                          [(starts[i], i) for i in self._deformable],
                          [(starts[i], i) for i in self._mapped_soil])
            else:
                idx = np.concatenate([np.arange(self._rows(i).start, self._rows(i).stop)
                                      for i in active])
                counts = [self.wheel_counts[i] for i in active]
                starts = np.concatenate(([0], np.cumsum(counts)[:-1])).tolist()
                slow = [(starts[k], i) for k, i in enumerate(active) if i in self._slow_terrain]
                deform = [(starts[k], i) for k, i in enumerate(active) if i in self._deformable]
                mapped = [(starts[k], i) for k, i in enumerate(active) if i in self._mapped_soil]
                cached = (idx, self._sim_rows[idx], self._soil_rows[idx], self._tan_rows[idx],
                          self._normal_rows[idx], starts, slow, deform, mapped)
            self._cache[active] = cached
        return cached

    def step(self, n_steps: Sequence[int]) -> None:
        """Advance simulation ``i`` by ``n_steps[i]`` physics steps (each as
        :meth:`RoverSim.step` does it); a simulation with fewer steps sits out the later ones."""
        sims = self.sims
        if len(n_steps) != len(sims):
            raise ValueError(f"n_steps must have one count per simulation ({len(sims)}), got "
                             f"{len(n_steps)}")
        self._refresh()
        counts = [int(k) for k in n_steps]
        states = [sim.contact.get_state() for sim in sims]
        slip = np.concatenate([s for s, _ in states])
        tan_beta = np.concatenate([tb for _, tb in states])
        tel_rows = np.concatenate([sim.contact.telemetry_rows() for sim in sims], axis=1)
        get_links, apply_force, apply_torque = p.getLinkStates, p.applyExternalForce, \
            p.applyExternalTorque
        step_sim, get_joints, world = p.stepSimulation, p.getJointStates, p.WORLD_FRAME
        handles = [sim.bullet_handles for sim in sims]
        all_active = tuple(range(len(sims)))
        for k in range(max(counts, default=0)):
            active = all_active if all(c > k for c in counts) else tuple(
                i for i in all_active if counts[i] > k)
            if not active:
                break
            (idx, sim_rows, soil_rows, tan_rows, normal_rows, starts, slow,
             deform, mapped) = self._rows_of(active)
            state = np.array([s[0] + s[1] + s[6] + s[7]
                              for i in active
                              for s in get_links(handles[i][1], handles[i][2],
                                                 computeLinkVelocity=1,
                                                 computeForwardKinematics=1,
                                                 physicsClientId=handles[i][0])])
            ground = state[:, 1] * tan_rows
            normal = normal_rows
            if slow:
                normal = normal_rows.copy()
                for start, i in slow:
                    r = slice(start, start + self.wheel_counts[i])
                    sims[i].terrain.write_height_and_normal(state[r, 0], state[r, 1], ground[r],
                                                            normal[r])
            if idx is None:
                s_prev, tb_prev = slip, tan_beta
            else:
                s_prev, tb_prev = slip[idx], tan_beta[idx]
            for start, i in mapped:  # the soil under each wheel: its kernel row's soil columns
                r = slice(start, start + self.wheel_counts[i])
                soil_rows[r, :N_KERNEL_PARAMETERS] = sims[i].contact.mapped_soil_rows(
                    state[r, 0], state[r, 1])
            for start, i in deform:  # the rut under each wheel: its kernel row's rut columns
                sims[i].deformation.read(state, normal, ground, soil_rows, start)
            force, torque, tel = wheel_contact(state, normal, ground, s_prev, tb_prev, sim_rows,
                                               soil_rows, QUADRATURE_TABLE)
            for start, i in deform:  # and the wheels' pass, back into the grid
                sims[i].deformation.write(state, normal, ground, soil_rows, tel, start)
            if idx is None:
                slip, tan_beta = tel[N_TELEMETRY], tel[N_TELEMETRY + 1]
                tel_rows = tel[:N_TELEMETRY]
            else:
                slip = slip.copy()
                tan_beta = tan_beta.copy()
                slip[idx], tan_beta[idx] = tel[N_TELEMETRY], tel[N_TELEMETRY + 1]
                tel_rows = tel_rows.copy()
                tel_rows[:, idx] = tel[:N_TELEMETRY]
            fl, tl, pl = force.tolist(), torque.tolist(), state[:, 0:3].tolist()
            for pos, i in enumerate(active):
                cid, body, links, joints = handles[i]
                base = starts[pos]
                for w in range(self.wheel_counts[i]):
                    apply_force(body, links[w], fl[base + w], pl[base + w], world,
                                physicsClientId=cid)
                    apply_torque(body, links[w], tl[base + w], world, physicsClientId=cid)
                step_sim(physicsClientId=cid)
                sims[i].record_physics_step(get_joints(body, joints, physicsClientId=cid))
        for i, sim in enumerate(sims):
            rows = self._rows(i)
            sim.contact.set_step_result(slip[rows], tan_beta[rows], tel_rows[:, rows])
