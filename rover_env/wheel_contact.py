"""The soil contact of the rover's wheels: the inner loop of :mod:`rover_env.sim`.

:class:`WheelSoilContact` is to this simulation what a tire object is to a vehicle simulator:
it owns the soil and wheel parameters, the relaxed slip states of its wheels and the compiled
contact step, and turns rigid-body wheel states into the soil's wrench on each wheel.

For each wheel, from its centre position, orientation, velocity and angular velocity (world
frame) and the terrain height and normal under it, one step computes:

1. the contact frame: axle ``a`` (wheel link +y), heading ``e_x = normalize(a x n)`` (the wheel
   heading projected on the tangent plane), lateral ``e_y = n x e_x``, normal ``n``;
2. the sinkage along the normal, ``z = r sqrt(1 - (a.n)^2) - d`` (the lowest point of the
   tilted wheel disc; ``d`` is the height of the centre above the surface along ``n``);
3. ``v_x, v_y, v_n`` of the centre and the spin ``omega = w.a``; the relaxed slip states (one
   implicit step of :func:`~rover_env.terramechanics.kinematics.relax_slip_kernel`, the same
   function :func:`~rover_env.terramechanics.relax_slip` runs) and the damped slip the forces
   see;
4. the terramechanics forces and moments (one kernel call for the wheels at their slip and,
   for the rest correction of the wheels that are slower than about 7 rest speeds, at zero slip;
   see :class:`rover_env.sim.SimConfig`),
   the vertical soil damping, the mirroring for reversing wheels;
5. the complete wrench at the wheel centre: force ``F_x e_x + F_y e_y + F_n n`` and torque
   ``-T e_y + M_align n + M_over e_x`` (the resisting torque about the ground-plane lateral axis,
   the moments of the lateral stresses about the normal and the heading; see
   :mod:`rover_env.terramechanics.forces`).

The step is written once, in array style; with numba installed it is compiled
(:func:`wheel_contact`), and the same source interpreted (:func:`wheel_contact_numpy`) is the
reference the tests compare it with. The compiled step makes the coupled physics step a small
multiple of a bare PyBullet step instead of ten times it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .compiled import HAVE_NUMBA
from .compiled import jit as _jit
from .rovers import DEFAULT_ROVER
from .soil_map import SoilMap
from .terramechanics.contact_model import PAPER_MODEL, ContactModel, resolve_contact_model
from .terramechanics.forces import (
    N_KERNEL_PARAMETERS,
    QUADRATURE_TABLE,
    RUT_FLOOR_COLUMN,
    kernel_parameters,
)
from .terramechanics.forces import kernel_rows as _forces_kernel
from .terramechanics.kinematics import relax_slip_kernel
from .terramechanics.soil import SoilParameters, WheelGeometry

__all__ = ["WheelSoilContact", "ContactTelemetry", "wheel_contact", "wheel_contact_numpy",
           "HAVE_NUMBA", "VERTICAL_SCHEMES", "SLIP_DAMPING_SCHEMES", "N_TELEMETRY"]


class ContactTelemetry(NamedTuple):
    """Per-wheel contact state of the last step, each of shape (n_wheels,) (forces and moments
    in the wheel contact frame, as applied)."""

    slip_ratio: np.ndarray
    slip_angle_rad: np.ndarray
    sinkage_m: np.ndarray
    drawbar_pull_n: np.ndarray
    side_force_n: np.ndarray
    vertical_force_n: np.ndarray
    resisting_torque_nm: np.ndarray
    aligning_moment_nm: np.ndarray
    overturning_moment_nm: np.ndarray
    v_x_m_s: np.ndarray
    v_y_m_s: np.ndarray


#: Below this weight ``1 - tanh(V / rest_speed)`` the rest correction is skipped: its share of
#: F_x and T is then under 1e-6 of the zero-slip values (about 1e-5 N), far below anything the
#: dynamics resolve, and the zero-slip pass costs as much as the forces themselves.
REST_WEIGHT_FLOOR = 1e-6

#: Rows of the step's telemetry array: the ContactTelemetry fields, then the two slip states.
N_TELEMETRY = len(ContactTelemetry._fields)


@_jit
def _cross(a, b):
    """Row-wise cross product of (N, 3) arrays (numba has no np.cross for 2-D arrays)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


@_jit
def _rowdot(a, b):
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


_relax = _jit(relax_slip_kernel)

#: Columns of a default ``sim_rows`` row (the explicit vertical force); a wider row carries the
#: opt-in vertical scheme: [..., scheme code, effective vertical mass kg, sub-steps].
_N_SIM_COLUMNS = 5
#: Codes of SimConfig.vertical_scheme in column 5 of ``sim_rows``.
VERTICAL_SCHEMES = {"explicit": 0, "semi_implicit": 1, "substep": 2}
#: Sinkage increment of the finite difference dF_z/dz of the semi-implicit scheme [m].
_DZ_FD_M = 1e-5


@_jit
def _vertical_force(sinkage, v_n, f_z, slip, beta, soil_rows, sim_rows, nodes):
    """The normal force of each wheel under the opt-in vertical schemes (column 5 of
    ``sim_rows``: 0 explicit, 1 semi-implicit, 2 sub-stepped; column 6 the effective vertical
    mass m [kg] of a wheel, column 7 the number of sub-steps k).

    Both replace the explicit ``F_z(z) - c v_n`` by the average force over the step of a local
    model of the wheel's vertical degree of freedom, ``m du/dt = F_z(z) - c u - F_z(z_0)``,
    ``dz/dt = -u`` (u = v_n, upwards; the rest of the rover is assumed to hold the load the
    soil carries at the step's start, ``F_z(z_0)``), so that PyBullet's explicit step of the
    wheel sees the velocity change the local model integrates stably:

    * semi-implicit: one linearised backward-Euler step with ``K = dF_z/dz`` from a finite
      difference, i.e. ``F_z(z_0) - c_eff u_0`` with
      ``c_eff = (c + K h) / (1 + h c / m + h^2 K / m)`` (-> c as h -> 0; at most m / h);
    * substep: k symplectic-Euler sub-steps of h / k against the nonlinear F_z(z) (one force
      evaluation per sub-step), the force ``F_z(z_0) + m (u_k - u_0) / h``.
    """
    h_s, c = sim_rows[:, 0], sim_rows[:, 3]
    code, mass = sim_rows[:, 5], sim_rows[:, 6]
    f_n = f_z - c * v_n
    semi = np.nonzero((code == 1.0) & (sinkage > 0.0))[0]
    if semi.size:
        dz = np.full(semi.size, _DZ_FD_M)
        _, _, f_up, _, _, _, _, _ = _forces_kernel(sinkage[semi] + dz, slip[semi], beta[semi],
                                                   soil_rows[semi], nodes)
        for j in range(semi.size):
            i = semi[j]
            stiff = max((f_up[j] - f_z[i]) / _DZ_FD_M, 0.0)
            h, mi = h_s[i], mass[i]
            c_eff = (c[i] + stiff * h) / (1.0 + h * c[i] / mi + h * h * stiff / mi)
            f_n[i] = f_z[i] - c_eff * v_n[i]
    sub = np.nonzero((code == 2.0) & (sinkage > 0.0))[0]
    if sub.size:
        k_sub = int(sim_rows[sub[0], 7])
        for j in range(sub.size):
            k_sub = max(k_sub, int(sim_rows[sub[j], 7]))
        z = sinkage[sub].copy()
        u = v_n[sub].copy()
        f_cur = f_z[sub].copy()
        for step in range(k_sub):
            for j in range(sub.size):
                i = sub[j]
                if step < int(sim_rows[i, 7]):
                    hk = h_s[i] / sim_rows[i, 7]
                    force = f_cur[j] if z[j] > 0.0 else 0.0
                    u[j] += hk / mass[i] * (force - f_z[i] - c[i] * u[j])
                    z[j] -= hk * u[j]
            if step + 1 < k_sub:
                _, _, f_new, _, _, _, _, _ = _forces_kernel(np.maximum(z, 0.0), slip[sub],
                                                            beta[sub], soil_rows[sub], nodes)
                f_cur = f_new
        for j in range(sub.size):
            i = sub[j]
            f_n[i] = f_z[i] + mass[i] * (u[j] - v_n[i]) / h_s[i]
    return np.where(sinkage > 0.0, np.maximum(f_n, 0.0), 0.0)


#: Codes of SimConfig.slip_damping_scheme in column 8 of ``sim_rows``.
SLIP_DAMPING_SCHEMES = {"explicit": 0, "implicit": 1, "rest_only": 2}
#: Increments of the finite differences dF_x/ds and dF_y/dbeta of the implicit slip damping.
_DS_FD = 1e-4
_DB_FD_RAD = 1e-4


@_jit
def _slip_damping_gains(sinkage, s_new, tb_new, speed, damp, soil_rows, sim_rows, nodes):
    """The slip-rate damping gains (longitudinal, lateral) [s/m] of each wheel under the opt-in
    slip damping schemes (column 8 of ``sim_rows``: 0 explicit, 1 implicit, 2 rest only;
    column 9 the effective mass m [kg] a wheel's damper acts on).

    The damping term ``tau/sigma`` times the slip states' rate is a viscous damper on the wheel's
    slip velocities of coefficient ``c = C tau / sigma`` (C = dF/d(slip), the slip stiffness of
    the force). Explicit, it is stable only while ``h c / m < 2``. "implicit" takes it at the
    end of the step (backward Euler on ``m du/dt = -c u``): ``c_eff = c / (1 + h c / m)``,
    i.e. the gain ``damp / (1 + h C damp / m)``, with C by finite differences at the relaxed
    state (three more force evaluations per wheel); -> the explicit gain as h -> 0.
    "rest_only" fades it out with the rest weight ``1 - tanh(V / rest_speed)`` (it damps the
    parked wheel's soil spring, and a rolling wheel's slip is damped by the relaxation itself).
    """
    h_s, rest_speed, code, mass = sim_rows[:, 0], sim_rows[:, 4], sim_rows[:, 8], sim_rows[:, 9]
    gain_x = damp.copy()
    gain_y = damp.copy()
    fade = np.nonzero(code == 2.0)[0]
    for j in range(fade.size):
        i = fade[j]
        w = 1.0 - np.tanh(speed[i] / rest_speed[i])
        gain_x[i] = damp[i] * w
        gain_y[i] = damp[i] * w
    imp = np.nonzero((code == 1.0) & (sinkage > 0.0))[0]
    if imp.size:
        n = imp.size
        z3 = np.concatenate((sinkage[imp], sinkage[imp], sinkage[imp]))
        s0 = s_new[imp]
        b0 = np.arctan(tb_new[imp])
        s3 = np.concatenate((s0, np.minimum(s0 + _DS_FD, 1.0), s0))
        b3 = np.concatenate((b0, b0, b0 + _DB_FD_RAD))
        p3 = np.concatenate((soil_rows[imp], soil_rows[imp], soil_rows[imp]))
        f_x3, f_y3, _, _, _, _, _, _ = _forces_kernel(z3, s3, b3, p3, nodes)
        for j in range(n):
            i = imp[j]
            ds = s3[n + j] - s0[j]
            c_s = abs(f_x3[n + j] - f_x3[j]) / ds if ds > 0.0 else 0.0
            c_b = abs(f_y3[2 * n + j] - f_y3[j]) / _DB_FD_RAD
            gain_x[i] = damp[i] / (1.0 + h_s[i] * c_s * damp[i] / mass[i])
            gain_y[i] = damp[i] / (1.0 + h_s[i] * c_b * damp[i] / mass[i])
    return gain_x, gain_y


def _contact_step(state, normal, ground_m, slip_state, tan_beta_state, sim_rows, soil_rows,
                  nodes):
    """state: (N, 13) rows [position(3), quaternion xyzw(4), velocity(3), angular velocity(3)];
    normal: (N, 3) unit terrain normals; ground_m: (N,) terrain heights under the centres;
    slip_state, tan_beta_state: (N,) relaxed slip states before the step;
    sim_rows (N, 5): each wheel's [dt_s, relaxation_length_m, slip_damping_time_s,
    soil_damping_n_s_m, rest_speed_m_s] (or (N, 8), with [vertical scheme code, vertical mass,
    sub-steps] after them: :func:`_vertical_force`); soil_rows (N, P): each wheel's terramechanics kernel
    parameters (``kernel_parameters``; with the four rut columns of
    :mod:`rover_env.deformable_terrain` after them, the sinkage is measured below the rut
    floor); nodes: the quadrature nodes. Parameters come per wheel
    so that the wheels of several rovers (other soils, other settings) go through one call
    (:class:`rover_env.sim.SimBatch`); each row's result is the same whatever the other rows are.

    Returns (force_world (N, 3), torque_world (N, 3), telemetry (13, N)): the telemetry rows are
    the :class:`ContactTelemetry` fields, then the new slip ratio and tan(slip angle) states.
    """
    dt_s, relaxation_m, damping_time_s = sim_rows[:, 0], sim_rows[:, 1], sim_rows[:, 2]
    soil_damping_n_s_m, rest_speed_m_s = sim_rows[:, 3], sim_rows[:, 4]
    r = soil_rows[:, 0]
    m = state.shape[0]
    pos = state[:, 0:3]
    qx, qy, qz, qw = state[:, 3], state[:, 4], state[:, 5], state[:, 6]
    vel = state[:, 7:10]
    ang = state[:, 10:13]
    axle = np.empty_like(pos)  # wheel link +y axis in the world
    axle[:, 0] = 2.0 * (qx * qy - qw * qz)
    axle[:, 1] = 1.0 - 2.0 * (qx * qx + qz * qz)
    axle[:, 2] = 2.0 * (qy * qz + qw * qx)

    a_dot_n = _rowdot(axle, normal)
    e_x = _cross(axle, normal)
    e_x_norm = np.sqrt(_rowdot(e_x, e_x))
    e_x = e_x / np.maximum(e_x_norm, 1e-12).reshape(-1, 1)
    e_y = _cross(normal, e_x)
    height = (pos[:, 2] - ground_m) * normal[:, 2]
    sinkage = r * np.sqrt(np.maximum(1.0 - a_dot_n * a_dot_n, 0.0)) - height
    if soil_rows.shape[1] > N_KERNEL_PARAMETERS:
        # deformable terrain: the sinkage below the rut floor, the surface the wheel meets
        sinkage = sinkage - soil_rows[:, RUT_FLOOR_COLUMN]

    v_x = _rowdot(vel, e_x)
    v_y = _rowdot(vel, e_y)
    v_n = _rowdot(vel, normal)
    w_r = _rowdot(ang, axle) * r

    s_new, tb_new, direction, speed = _relax(slip_state, tan_beta_state, w_r, v_x, v_y,
                                             dt_s / relaxation_m)
    # The forces see the slip state plus a damping term proportional to its rate (sigma ds/dt,
    # evaluated at the new state): it vanishes in steady rolling.
    damp = damping_time_s / relaxation_m
    damp_x, damp_y = damp, damp
    if sim_rows.shape[1] > _N_SIM_COLUMNS + 3:
        damp_x, damp_y = _slip_damping_gains(sinkage, s_new, tb_new, speed, damp, soil_rows,
                                             sim_rows, nodes)
    slip = s_new + damp_x * (direction * (w_r - v_x) - speed * s_new)
    slip = np.minimum(np.maximum(slip, -1.0), 1.0)
    beta = np.arctan(tb_new + damp_y * (v_y - np.abs(v_x) * tb_new))

    # Rest correction: the zero-slip forces are needed only where their weight is not
    # negligible (REST_WEIGHT_FLOOR; a wheel rolling faster than ~7 rest speeds skips them).
    rest = 1.0 - np.tanh(speed / rest_speed_m_s)
    at_rest = np.nonzero(rest > REST_WEIGHT_FLOOR)[0]
    z2 = np.concatenate((sinkage, sinkage[at_rest]))
    s2 = np.concatenate((slip, np.zeros(at_rest.size)))
    b2 = np.concatenate((beta, beta[at_rest]))
    p2 = np.concatenate((soil_rows, soil_rows[at_rest]))
    f_x2, f_y2, f_z2, t2, _, _, m_al2, m_ov2 = _forces_kernel(z2, s2, b2, p2, nodes)
    f_x = f_x2[:m].copy()
    torque = t2[:m].copy()
    for k in range(at_rest.size):
        i = at_rest[k]
        f_x[i] -= rest[i] * f_x2[m + k]
        torque[i] -= rest[i] * t2[m + k]
    f_x = direction * f_x
    torque = direction * torque
    f_y = f_y2[:m]
    # A reversing wheel's contact patch lies behind the axle: the aligning moment flips with it.
    # It fades out at rest like the rolling resistance: the patch ahead of the axle (theta_r = 0)
    # is a rolling wheel's; a parked wheel's patch is symmetric and its side force acts under
    # the axle.
    m_align = direction * (1.0 - rest) * m_al2[:m]
    m_over = m_ov2[:m]
    if sim_rows.shape[1] > _N_SIM_COLUMNS:
        # opt-in vertical schemes (SimConfig.vertical_scheme); rows of code 0 stay explicit
        f_n = _vertical_force(sinkage, v_n, f_z2[:m], slip, beta, soil_rows, sim_rows, nodes)
    else:
        f_n = np.where(sinkage > 0.0, np.maximum(f_z2[:m] - soil_damping_n_s_m * v_n, 0.0),
                       0.0)

    force = (f_x.reshape(-1, 1) * e_x + f_y.reshape(-1, 1) * e_y
             + f_n.reshape(-1, 1) * normal)
    torque_world = (-torque.reshape(-1, 1) * e_y + m_align.reshape(-1, 1) * normal
                    + m_over.reshape(-1, 1) * e_x)
    telemetry = np.empty((13, m))
    telemetry[0] = slip
    telemetry[1] = beta
    telemetry[2] = np.maximum(sinkage, 0.0)
    telemetry[3] = f_x
    telemetry[4] = f_y
    telemetry[5] = f_n
    telemetry[6] = torque
    telemetry[7] = m_align
    telemetry[8] = m_over
    telemetry[9] = v_x
    telemetry[10] = v_y
    telemetry[11] = s_new
    telemetry[12] = tb_new
    return force, torque_world, telemetry


#: The contact step, compiled by numba when it is installed (compiled on first call, cached).
wheel_contact = _jit(_contact_step)
#: The same source, interpreted: the reference the tests compare the compiled step with.
wheel_contact_numpy = _contact_step


class WheelSoilContact:
    """Soil contact of ``n_wheels`` rigid wheels on one soil, with their relaxed slip states.

    Args:
        soil, wheel: terramechanics parameters (the soil may be replaced between steps).
        dt_s: time step of :meth:`step` [s] (the physics step).
        relaxation_length_m, slip_damping_time_s: slip state dynamics (see
            :class:`rover_env.sim.SimConfig`).
        soil_damping_n_s_m: vertical soil damping per wheel [N s/m].
        rest_speed_m_s: speed scale of the rest correction of F_x and T [m/s].
        gravity_m_s2: gravity for the soil weight in the bulldozing term.
        n_wheels: number of wheels (the rover spec's ``n_wheels``; the default rover's).
        vertical_scheme, vertical_mass_kg, vertical_substeps: the time integration of the
            vertical soil force (see :class:`rover_env.sim.SimConfig`); "explicit" (the
            default) ignores the other two.
        model: the wheel-soil model's options, a ContactModel or a name (None: the paper's),
            fixed for the contact's life; its columns ride in every wheel's soil row.
    """

    def __init__(self, soil: SoilParameters, wheel: WheelGeometry, *, dt_s: float,
                 relaxation_length_m: float, slip_damping_time_s: float,
                 soil_damping_n_s_m: float, rest_speed_m_s: float, gravity_m_s2: float,
                 n_wheels: int = DEFAULT_ROVER.n_wheels, vertical_scheme: str = "explicit",
                 vertical_mass_kg: float = 9.0, vertical_substeps: int = 4,
                 slip_damping_scheme: str = "explicit",
                 slip_damping_mass_kg: float = 1.0,
                 model: ContactModel | str | None = None) -> None:
        if not isinstance(wheel, WheelGeometry):
            raise ValueError(f"wheel must be WheelGeometry, got {wheel!r}")
        self._model = PAPER_MODEL if model is None else resolve_contact_model(model)
        self._wheel = wheel
        self.gravity_m_s2 = float(gravity_m_s2)
        self.n_wheels = int(n_wheels)
        #: Each wheel's numerical parameters, a row of the contact step's ``sim_rows``.
        # dt_s in every row: the compiled step takes numbers only (RoverSim passes its SimConfig's)
        row = [dt_s, relaxation_length_m, slip_damping_time_s, soil_damping_n_s_m,
               rest_speed_m_s]
        if vertical_scheme not in VERTICAL_SCHEMES:
            raise ValueError(f"vertical_scheme={vertical_scheme!r} is invalid: must be one of "
                             f"{sorted(VERTICAL_SCHEMES)}")
        if slip_damping_scheme not in SLIP_DAMPING_SCHEMES:
            raise ValueError(f"slip_damping_scheme={slip_damping_scheme!r} is invalid: must be "
                             f"one of {sorted(SLIP_DAMPING_SCHEMES)}")
        # the default row stays 5 wide (bit-identical path)
        if vertical_scheme != "explicit" or slip_damping_scheme != "explicit":
            row += [VERTICAL_SCHEMES[vertical_scheme], vertical_mass_kg, vertical_substeps]
        if slip_damping_scheme != "explicit":
            row += [SLIP_DAMPING_SCHEMES[slip_damping_scheme], slip_damping_mass_kg]
        self._sim_rows = np.tile(np.array(row, dtype=float), (self.n_wheels, 1))
        self.soil = soil
        self.soil_map = None
        self.reset()

    @property
    def wheel(self) -> WheelGeometry:
        return self._wheel

    @property
    def model(self) -> ContactModel:
        """The wheel-soil model's options."""
        return self._model

    @property
    def soil(self) -> SoilParameters:
        """The soil under the wheels; may be replaced between steps (e.g. on an env reset)."""
        return self._soil

    @soil.setter
    def soil(self, soil: SoilParameters) -> None:
        if not isinstance(soil, SoilParameters):
            raise ValueError(f"soil must be SoilParameters, got {soil!r}")
        self._soil = soil
        #: Each wheel's soil parameters, a row of the contact step's ``soil_rows``.
        self._soil_rows = np.tile(kernel_parameters(soil, self._wheel, self.gravity_m_s2,
                                                    self._model), (self.n_wheels, 1))

    @property
    def soil_map(self) -> SoilMap | None:
        """Which soil lies where (:class:`~rover_env.soil_map.SoilMap`), or None: :attr:`soil`
        under every wheel. With a map each wheel takes, at every step, the soil of the map's
        node nearest to its centre (:meth:`mapped_soil_rows`); :attr:`soil` is then only the
        nominal one (static sinkage at a reset)."""
        return self._soil_map

    @soil_map.setter
    def soil_map(self, soil_map: SoilMap | None) -> None:
        if soil_map is not None and not isinstance(soil_map, SoilMap):
            raise ValueError(f"soil_map must be a SoilMap or None, got {soil_map!r}")
        self._soil_map = soil_map
        self._map_rows = None if soil_map is None else np.stack(
            [kernel_parameters(soil, self._wheel, self.gravity_m_s2, self._model)
             for soil in soil_map.soils])

    def mapped_soil_rows(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray | None:
        """The soil rows (len(x_m), ``N_KERNEL_PARAMETERS``) of the soil map's soils under
        wheel centres at world (x, y); None without a soil map."""
        if self._soil_map is None:
            return None
        return self._map_rows[self._soil_map.index_at(x_m, y_m)]

    def reset(self) -> None:
        """Zero the slip states (wheels at rest, soil undeformed sideways) and the telemetry."""
        self._slip = np.zeros(self.n_wheels)
        self._tan_beta = np.zeros(self.n_wheels)
        self._telemetry_rows = np.zeros((N_TELEMETRY, self.n_wheels))

    @property
    def telemetry(self) -> ContactTelemetry:
        """Contact state of the last :meth:`step` (zeros before the first), as copies."""
        return ContactTelemetry(*self._telemetry_rows.copy())

    @property
    def sim_rows(self) -> np.ndarray:
        """Each wheel's numerical parameters, the contact step's ``sim_rows`` (n_wheels, 5 or
        wider; see :func:`wheel_contact`), for a caller that runs the step itself on the
        wheels of several rovers (:class:`rover_env.sim.SimBatch`, the benchmark).

        The contact's own array, not a copy: do not modify it. It is fixed for the contact's
        life, so its identity tells such a caller that its copy is current."""
        return self._sim_rows

    @property
    def soil_rows(self) -> np.ndarray:
        """Each wheel's soil parameters, the contact step's ``soil_rows`` (n_wheels,
        ``N_KERNEL_PARAMETERS``), for the same callers as :attr:`sim_rows`.

        The contact's own array, not a copy: do not modify it. Setting :attr:`soil` replaces
        it (never changes it in place), so its identity tells a caller whether the soil
        changed since it copied the rows."""
        return self._soil_rows

    def telemetry_rows(self) -> np.ndarray:
        """The last step's telemetry as the contact step returns it, (N_TELEMETRY, n_wheels)
        rows in the order of :class:`ContactTelemetry`, a copy: the form a caller that steps
        several rovers' wheels at once keeps them in (:meth:`set_step_result`)."""
        return self._telemetry_rows.copy()

    def set_step_result(self, slip: np.ndarray, tan_beta: np.ndarray,
                        telemetry_rows: np.ndarray) -> None:
        """Take the result of contact steps run outside this object (one kernel call for the
        wheels of several rovers, :class:`rover_env.sim.SimBatch`): the new slip states
        ``(slip_ratio, tan_slip_angle)``, each (n_wheels,), and the telemetry rows
        (N_TELEMETRY, n_wheels), stored as :meth:`step` stores its own (not copied)."""
        self._slip, self._tan_beta = slip, tan_beta
        self._telemetry_rows = telemetry_rows

    def get_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the slip states ``(slip_ratio, tan_slip_angle)`` (for snapshots)."""
        return self._slip.copy(), self._tan_beta.copy()

    def set_state(self, state: tuple[np.ndarray, np.ndarray]) -> None:
        """Restore slip states saved by :meth:`get_state`."""
        slip, tan_beta = (np.array(a, dtype=float) for a in state)
        if slip.shape != (self.n_wheels,) or tan_beta.shape != (self.n_wheels,):
            raise ValueError(f"state must be two arrays of shape ({self.n_wheels},), got "
                             f"{slip.shape} and {tan_beta.shape}")
        self._slip, self._tan_beta = slip, tan_beta

    def step(self, link_states: np.ndarray, normal: np.ndarray, ground_m: np.ndarray):
        """Advance the slip states by one time step and return the soil's wrench on each wheel,
        ``(force_world_n (N, 3), torque_world_nm (N, 3))``, to apply at the wheel centres.

        ``link_states`` (N, 13): position, quaternion (x, y, z, w), linear and angular velocity
        of each wheel in the world frame; ``normal`` (N, 3) and ``ground_m`` (N,): the terrain
        under each wheel centre. The contact state is in :attr:`telemetry` afterwards.
        """
        mapped = self.mapped_soil_rows(link_states[:, 0], link_states[:, 1])
        force, torque, tel = wheel_contact(link_states, normal, ground_m, self._slip,
                                           self._tan_beta, self._sim_rows,
                                           self._soil_rows if mapped is None else mapped,
                                           QUADRATURE_TABLE)
        self.set_step_result(tel[N_TELEMETRY], tel[N_TELEMETRY + 1], tel[:N_TELEMETRY])
        return force, torque
