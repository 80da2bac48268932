"""Wheel slip kinematics: slip ratio (paper eq. 1) and slip angle (eq. 2), regularized.

Both definitions are singular at zero speed. The regularization used here:

* slip ratio: ``s = d * (r*omega - v_x) / max(|r*omega|, |v_x|, v_eps)``, where ``d`` is the sign of
  whichever of ``r*omega`` and ``v_x`` is larger in magnitude (the rolling direction). For
  ``|r omega|, |v_x| >= v_eps`` this *is* eq. 1 in both of its branches, for forward and reverse
  travel; below ``v_eps`` the slip goes linearly to 0 instead of jumping; the result is clipped
  to [-1, 1] (skidding against the spin direction saturates at the limits).
* slip angle: ``beta = atan2(v_y, max(|v_x|, v_eps))``. For forward travel faster than ``v_eps``
  this is eq. 2; reversing keeps the sign of ``v_y`` (the model is mirrored front-to-back, see
  :func:`rolling_direction`), so a positive slip angle always means slipping towards +y; at rest it
  is 0, and a pure sideways slide tends to +-90 deg.

``v_eps`` defaults to 1e-3 m/s (the clamp one public simulator uses). The dynamic simulation
replaces these static formulas at low speed with relaxed slip states (:func:`relax_slip`),
because a velocity-regularized slip is too stiff to integrate at 240 Hz and cannot hold a rover
still on a slope.
"""

from __future__ import annotations

import numpy as np

from ..validation import positive

__all__ = [
    "V_EPS_M_S",
    "slip_ratio",
    "slip_angle",
    "rolling_direction",
    "relax_slip",
    "relax_slip_kernel",
]

V_EPS_M_S = 1e-3


def rolling_direction(omega_rad_s, v_x_m_s, radius_m):
    """+1 for a wheel rolling forward, -1 reversing: the sign of the larger of r*omega and v_x.

    The wheel-soil model describes forward rolling; for a reversing wheel it is mirrored, i.e. the
    drawbar pull and the resisting torque are multiplied by this sign. Zero maps to +1.
    """
    w = np.asarray(omega_rad_s, dtype=float) * radius_m
    v = np.asarray(v_x_m_s, dtype=float)
    dominant = np.where(np.abs(w) >= np.abs(v), w, v)
    return np.where(dominant < 0.0, -1.0, 1.0)


def slip_ratio(omega_rad_s, v_x_m_s, radius_m, v_eps_m_s: float = V_EPS_M_S):
    """Slip ratio s in [-1, 1] (eq. 1): positive when driving, negative when braking/skidding.

    Array in, array out (broadcasts); finite for any finite input, including 0/0.
    """
    w = np.asarray(omega_rad_s, dtype=float) * radius_m
    v = np.asarray(v_x_m_s, dtype=float)
    direction = rolling_direction(omega_rad_s, v_x_m_s, radius_m)
    denom = np.maximum(np.maximum(np.abs(w), np.abs(v)), v_eps_m_s)
    return np.clip(direction * (w - v) / denom, -1.0, 1.0)


def slip_angle(v_x_m_s, v_y_m_s, v_eps_m_s: float = V_EPS_M_S):
    """Slip angle beta [rad] in (-pi/2, pi/2] (eq. 2), with the sign of the lateral velocity.

    Array in, array out (broadcasts); 0 at rest.
    """
    v_x = np.asarray(v_x_m_s, dtype=float)
    v_y = np.asarray(v_y_m_s, dtype=float)
    return np.arctan2(v_y, np.maximum(np.abs(v_x), v_eps_m_s))


def relax_slip_kernel(slip_ratio_prev, tan_slip_angle_prev, w_r_m_s, v_x_m_s, v_y_m_s, rate):
    """The slip update of :func:`relax_slip` on 1-D float arrays (runs in numpy and numba).

    ``w_r_m_s`` is the circumferential speed r*omega, ``rate`` = dt / relaxation length.
    Returns ``(slip_ratio, tan_slip_angle, direction, speed)``: the new states (clipped) and the
    rolling direction d and speed V of the dynamics below, which the simulation's slip damping
    also needs. This is the one implementation: the compiled wheel contact calls it too.
    """
    dominant = np.where(np.abs(w_r_m_s) >= np.abs(v_x_m_s), w_r_m_s, v_x_m_s)
    direction = np.where(dominant < 0.0, -1.0, 1.0)
    speed = np.maximum(np.abs(w_r_m_s), np.abs(v_x_m_s))
    s = (slip_ratio_prev + rate * direction * (w_r_m_s - v_x_m_s)) / (1.0 + rate * speed)
    tan_b = (tan_slip_angle_prev + rate * v_y_m_s) / (1.0 + rate * np.abs(v_x_m_s))
    s = np.minimum(np.maximum(s, -1.0), 1.0)
    tan_b = np.minimum(np.maximum(tan_b, -1e3), 1e3)
    return s, tan_b, direction, speed


def relax_slip(
    slip_ratio_prev,
    tan_slip_angle_prev,
    omega_rad_s,
    v_x_m_s,
    v_y_m_s,
    radius_m: float,
    dt_s: float,
    relaxation_length_m: float,
):
    """One implicit step of the first-order (relaxation-length) slip dynamics.

    Steady-state rolling gives back eq. 1 and eq. 2; at low speed the slip states integrate the
    slip *displacement* instead of dividing by a vanishing speed:

        sigma * ds/dt        = d (r omega - v_x) - V s,        V = max(|r omega|, |v_x|)
        sigma * d(tan b)/dt  = v_y - |v_x| tan b

    (sigma the relaxation length, d the rolling direction). This is the standard
    relaxation-length treatment of tyre slip (Pacejka): the soil under a stopped wheel deflects
    like a spring, so the wheel holds on a slope, and the update, being implicit, is stable for
    any speed and time step. Inputs broadcast. Returns ``(slip_ratio, tan_slip_angle)``, the
    slip ratio clipped to [-1, 1] and tan(beta) to [-1e3, 1e3].

    Raises ValueError for a time step or relaxation length that is not finite and > 0.
    """
    for name, value in (("dt_s", dt_s), ("relaxation_length_m", relaxation_length_m),
                        ("radius_m", radius_m)):
        positive(name, value)
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (
        slip_ratio_prev, tan_slip_angle_prev, omega_rad_s, v_x_m_s, v_y_m_s)))
    shape = arrays[0].shape
    s_prev, tb_prev, omega, v_x, v_y = (a.ravel() for a in arrays)
    s, tan_b, _, _ = relax_slip_kernel(s_prev, tb_prev, omega * radius_m, v_x, v_y,
                                       dt_s / relaxation_length_m)
    return s.reshape(shape), tan_b.reshape(shape)
