"""Per-wheel soil contact from rigid-body wheel states: the inner loop of :mod:`rover_env.sim`.

For each wheel, from its centre position, orientation, velocity and angular velocity (world
frame) and the terrain height and normal under it, this computes in one pass:

1. the contact frame: axle ``a`` (wheel link +y), heading ``e_x = normalize(a x n)`` (the wheel
   heading projected on the tangent plane), lateral ``e_y = n x e_x``, normal ``n``;
2. the sinkage along the normal, ``z = r sqrt(1 - (a.n)^2) - d`` (the lowest point of the
   tilted wheel disc; ``d`` is the height of the centre above the surface along ``n``);
3. ``v_x, v_y, v_n`` of the centre and the spin ``omega = w.a``; the relaxed slip states
   (one implicit step of :func:`rover_env.terramechanics.relax_slip`) and the damped slip the
   forces see;
4. the terramechanics forces (one kernel call for 8 wheel states: the 4 wheels at their slip
   and at zero slip, for the rest correction, see :class:`rover_env.sim.SimConfig`), the vertical
   soil damping, the mirroring for reversing wheels;
5. the world force ``F_x e_x + F_y e_y + F_n n`` and torque ``-T a`` to apply at the centre.

It is written once in array style so that the same source runs as plain numpy
(:func:`wheel_contact_numpy`, the reference the tests compare with the public terramechanics
functions) and compiled by numba (:func:`wheel_contact`), which makes the coupled physics step a
small multiple of a bare PyBullet step instead of ten times it.
"""

from __future__ import annotations

import types

import numpy as np

from .terramechanics import forces as _forces

__all__ = ["wheel_contact", "wheel_contact_numpy", "TELEMETRY_ROWS", "HAVE_NUMBA"]

#: Rows of the telemetry array returned by the kernels, each of length 4 (one per wheel).
TELEMETRY_ROWS = (
    "slip_ratio", "slip_angle_rad", "sinkage_m", "drawbar_pull_n", "side_force_n",
    "vertical_force_n", "resisting_torque_nm", "v_x_m_s", "v_y_m_s", "slip_state",
    "tan_slip_angle_state",
)


def _cross(a, b):
    """Row-wise cross product of (N, 3) arrays (numba has no np.cross for 2-D arrays)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _rowdot(a, b):
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


def _contact_source(state, normal, ground_m, slip_state, tan_beta_state, sim_params, soil_params,
                    nodes):
    """state: (4, 13) rows [position(3), quaternion xyzw(4), velocity(3), angular velocity(3)];
    normal: (4, 3) unit terrain normals; ground_m: (4,) terrain heights under the centres;
    sim_params: [dt_s, relaxation_length_m, slip_damping_time_s, soil_damping_n_s_m,
    rest_speed_m_s]; soil_params, nodes: the terramechanics kernel's parameter and node arrays.

    Returns (force_world (4, 3), torque_world (4, 3), telemetry (11, 4), rows TELEMETRY_ROWS).
    The names ``contact_kernel``, ``cross`` and ``rowdot`` are bound when the function is built
    (numpy or numba versions, see the bottom of this module).
    """
    dt_s, relaxation_m, damping_time_s = sim_params[0], sim_params[1], sim_params[2]
    soil_damping_n_s_m, rest_speed_m_s = sim_params[3], sim_params[4]
    r = soil_params[0]
    pos = state[:, 0:3]
    qx, qy, qz, qw = state[:, 3], state[:, 4], state[:, 5], state[:, 6]
    vel = state[:, 7:10]
    ang = state[:, 10:13]
    axle = np.empty_like(pos)  # wheel link +y axis in the world
    axle[:, 0] = 2.0 * (qx * qy - qw * qz)
    axle[:, 1] = 1.0 - 2.0 * (qx * qx + qz * qz)
    axle[:, 2] = 2.0 * (qy * qz + qw * qx)

    a_dot_n = rowdot(axle, normal)
    e_x = cross(axle, normal)
    e_x_norm = np.sqrt(rowdot(e_x, e_x))
    e_x = e_x / np.maximum(e_x_norm, 1e-12).reshape(-1, 1)
    e_y = cross(normal, e_x)
    height = (pos[:, 2] - ground_m) * normal[:, 2]
    sinkage = r * np.sqrt(np.maximum(1.0 - a_dot_n * a_dot_n, 0.0)) - height

    v_x = rowdot(vel, e_x)
    v_y = rowdot(vel, e_y)
    v_n = rowdot(vel, normal)
    w_r = rowdot(ang, axle) * r

    # Relaxed slip (same formulas as terramechanics.relax_slip, tested against it).
    direction = np.where(np.where(np.abs(w_r) >= np.abs(v_x), w_r, v_x) < 0.0, -1.0, 1.0)
    speed = np.maximum(np.abs(w_r), np.abs(v_x))
    rate = dt_s / relaxation_m
    s_new = (slip_state + rate * direction * (w_r - v_x)) / (1.0 + rate * speed)
    s_new = np.minimum(np.maximum(s_new, -1.0), 1.0)
    tb_new = (tan_beta_state + rate * v_y) / (1.0 + rate * np.abs(v_x))
    tb_new = np.minimum(np.maximum(tb_new, -1e3), 1e3)
    damp = damping_time_s / relaxation_m
    slip = s_new + damp * (direction * (w_r - v_x) - speed * s_new)
    slip = np.minimum(np.maximum(slip, -1.0), 1.0)
    beta = np.arctan(tb_new + damp * (v_y - np.abs(v_x) * tb_new))

    z8 = np.concatenate((sinkage, sinkage))
    s8 = np.concatenate((slip, np.zeros(4)))
    b8 = np.concatenate((beta, beta))
    f_x8, f_y8, f_z8, t8, _, _ = contact_kernel(z8, s8, b8, soil_params, nodes)
    rest = 1.0 - np.tanh(speed / rest_speed_m_s)
    f_x = direction * (f_x8[:4] - rest * f_x8[4:])
    torque = direction * (t8[:4] - rest * t8[4:])
    f_y = f_y8[:4]
    f_n = np.where(sinkage > 0.0, np.maximum(f_z8[:4] - soil_damping_n_s_m * v_n, 0.0), 0.0)

    force = (f_x.reshape(-1, 1) * e_x + f_y.reshape(-1, 1) * e_y
             + f_n.reshape(-1, 1) * normal)
    torque_world = -torque.reshape(-1, 1) * axle
    telemetry = np.empty((11, 4))
    telemetry[0] = slip
    telemetry[1] = beta
    telemetry[2] = np.maximum(sinkage, 0.0)
    telemetry[3] = f_x
    telemetry[4] = f_y
    telemetry[5] = f_n
    telemetry[6] = torque
    telemetry[7] = v_x
    telemetry[8] = v_y
    telemetry[9] = s_new
    telemetry[10] = tb_new
    return force, torque_world, telemetry


def _bind(name: str, **names):
    """The contact function with its helper names bound (a new function object per binding)."""
    fn = types.FunctionType(_contact_source.__code__, {**globals(), **names}, name)
    fn.__doc__ = _contact_source.__doc__
    return fn


#: Pure-numpy reference path.
wheel_contact_numpy = _bind("wheel_contact_numpy", contact_kernel=_forces._kernel, cross=_cross,
                            rowdot=_rowdot)

try:
    import numba as _numba

    #: numba-compiled path (compiled on first call, cached on disk).
    wheel_contact = _numba.njit(cache=True)(_bind(
        "wheel_contact", contact_kernel=_forces._kernel_fast,
        cross=_numba.njit(cache=True)(_cross), rowdot=_numba.njit(cache=True)(_rowdot)))
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - only without the "fast" extra
    wheel_contact = wheel_contact_numpy
    HAVE_NUMBA = False
