"""Wheel-soil contact forces and moments of a rigid wheel on loose soil (paper eqs. 3-18).

The stresses under the wheel (normal stress sigma, eqs. 3-6; Janosi shear, eq. 7-9) are
integrated over the contact patch theta_r..theta_f with one fixed quadrature rule: Gauss-Legendre
with ``QUADRATURE_NODES`` nodes on each of the two segments [theta_r, theta_m] and
[theta_m, theta_f], graded (p = u^2) towards the ends where sigma vanishes. Splitting at theta_m
puts the kink of sigma(theta) at a segment boundary and the grading absorbs the infinite slope
of (cos theta - cos theta_f)^n for n < 1, so the rule converges fast; its error against adaptive
quadrature is tested for every preset (<= 0.5% of max(|F|, 1 N), moments of max(|M|, 0.01 N m)).

Numerical choices (``docs/model.md``, "Numerics"):

* sinkage is clipped to [0, r]; zero sinkage gives an empty patch and exactly zero force;
* the slip ratio is clipped to [-1, 1], and theta_m to [theta_r, theta_f];
* the Janosi shear law saturates symmetrically: ``sign(j) (1 - exp(-|j|/k))``;
* ``cos(theta) - cos(theta_f)`` is clamped at 0 before the power n (no NaN near theta_f);
* sigma is written as ``r^n (k_c/b + k_phi) (cos theta_eq - cos theta_f)^n``, which is eqs. 3, 4
  and 6 combined without the division by ``cos theta_m - cos theta_f`` (0 when theta_m = theta_f);
* the bulldozing force F_s is a magnitude; it is applied against the lateral slip and faded in
  with ``tanh(beta / BULLDOZING_FADE_RAD)`` (76% at 2 deg, 99.5% at 6 deg), so the side force is
  a smooth, odd function of the slip angle instead of jumping by F_s at beta = 0.

The moments of the lateral stresses (the wheel's full wrench). In the wheel frame with the
origin at the wheel centre (x heading, y left, z up), the normal stress is radial and the
longitudinal shear tangential in the x-z plane: their resultant is F_x, F_z through the centre
plus the torque T about the axle, exactly. The lateral stresses act off the centre:

* the lateral shear tau_y acts on the rim at ``(x, z) = (r sin theta, -r cos theta)``;
* the bulldozing resistance of eq. 12 acts on the slice of the wheel's side face at
  ``x = r sin theta``, which reaches ``h(theta)`` below the soil surface (eq. 17). Hegedus's
  pressure on it has a cohesive part that is uniform over the depth (resultant at h/2) and a
  weight part that grows linearly with depth (resultant at 2h/3), so it acts at the depth
  ``d(h) = (c h^2/2 + D2 rho g h^3/3) / (c h + D2 rho g h^2/2)`` below the surface, i.e. at
  ``z = -(r cos theta_f + d(h))``.

A lateral force dF_y at (x, z) has the moment ``x dF_y`` about the normal (z) and ``-z dF_y``
about the heading (x). Integrated with the same rule as the forces:

    M_align = -(r^2 b int tau_y sin(theta) + fade r int R_b (r - h cos theta) sin(theta))
    M_over  = -(r^2 b int tau_y cos(theta) + fade int R_b (r - h cos theta) (r cos theta_f + d))

With the patch ahead of the axle (theta_r = 0 by default) and below it, both have the sign of
F_y; both vanish at beta = 0 and are odd in it. At the paper's operating points the centre of
pressure is 2-3 cm ahead of and about 8 cm below the axle (tested).

Options beyond the paper (off in its preset):

* slip-sinkage: the sinkage exponent is ``n + n1 |s|`` (Ding et al. 2011, n = n0 + n1 s), so
  sigma at a given sinkage drops with slip and a slipping wheel sinks deeper;
* grousers (:class:`~.soil.WheelGeometry` ``grouser_height_m``, ``grouser_count``): the soil is
  sheared at the grouser tips, at the shearing radius ``r_s = r + lambda_s h_g`` of Ding et al.
  (2011), with ``lambda_s = min(1, N (theta_f - theta_r) / 2 pi)`` the fraction of the time a
  grouser is engaged in the contact arc (our choice; Ding et al. fit lambda_s per wheel). The
  tips move at ``r_s omega`` while the slip ratio stays defined on the rim radius (as the
  simulation measures it), so ``j_x = r_s (theta_f - theta) - r (1 - s)(sin theta_f -
  sin theta)``; the shear acts on the area ``r_s b dtheta`` with the arm r_s:
  ``F_x = r_s b int tau_x cos - r b int sigma sin``, ``F_z = r_s b int tau_x sin + r b int
  sigma cos``, ``T = r_s^2 b int tau_x``. The lateral shear and bulldozing stay on the rim.

Sign conventions (wheel frame: x heading, y left, z up; forces *on the wheel* from the soil):
drawbar pull F_x > 0 pushes forward; the side force has the sign opposite to the slip angle;
F_z > 0 supports the wheel; the resisting torque T = r^2 b * integral(tau_x) is > 0 when driving
(it opposes the wheel's spin and is what the motor must supply). The model describes a wheel
rolling forward; for a reversing wheel multiply F_x, T and M_align by
:func:`~rover_env.terramechanics.kinematics.rolling_direction` (its patch lies behind the axle).
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from ..units import MAX_GRAVITY_M_S2, STANDARD_GRAVITY_M_S2
from ..validation import bounded, positive
from .contact_model import N_MODEL_PARAMETERS, PAPER_MODEL, ContactModel, model_parameters
from .soil import SoilParameters, WheelGeometry

__all__ = [
    "ContactForces",
    "contact_forces",
    "contact_forces_numpy",
    "static_sinkage",
    "free_rolling_slip",
    "QUADRATURE_NODES",
    "BULLDOZING_FADE_RAD",
    "STANDARD_GRAVITY_M_S2",
    "MAX_GRAVITY_M_S2",
    "check_gravity",
    "hegedus_coefficients",
    "MAX_SLIP_ANGLE_RAD",
    "bisect_sinkage",
]

QUADRATURE_NODES = 8
#: Largest |slip angle| the model evaluates [rad] (89.91 deg): tan(beta) stays finite; beyond
#: it the shear is saturated anyway.
MAX_SLIP_ANGLE_RAD = 1.5692
#: Columns of a :func:`kernel_parameters` row: 18 of soil and wheel, then the contact model's.
MODEL_COLUMN = 18
N_KERNEL_PARAMETERS = MODEL_COLUMN + N_MODEL_PARAMETERS
#: The contact model's sinkage-exponent terms in a row (rover_env.deformable_terrain records
#: the pressure with the same exponent).
SLIP_ANGLE_SINKAGE_COLUMN = MODEL_COLUMN + 3
SKID_SINKAGE_COLUMN = MODEL_COLUMN + 5
#: First of the four optional columns of a wheel in a rut (rover_env.deformable_terrain): the
#: rut floor's depth below the undisturbed surface [m], the reloading slope k_u [Pa/m] (0: the
#: soil ahead never carried a wheel), and the depth of the rut floor below the soil surface
#: beside the wheel's left and right faces [m]. All four 0 (fresh soil) is the single pass.
RUT_FLOOR_COLUMN = N_KERNEL_PARAMETERS
#: Columns of a row with a rut.
N_RUT_PARAMETERS = N_KERNEL_PARAMETERS + 4
BULLDOZING_FADE_RAD = math.radians(2.0)
# STANDARD_GRAVITY_M_S2 (9.80665, the default gravity of the functions below: it only enters the
# soil weight rho*g of the bulldozing term) and MAX_GRAVITY_M_S2 are rover_env.units',
# re-exported here; the simulation passes its own gravity (SimConfig.gravity_m_s2).

_GL_X, _GL_W = np.polynomial.legendre.leggauss(QUADRATURE_NODES)
_U = 0.5 * (_GL_X + 1.0)  # Gauss-Legendre on [0, 1]
_WU = 0.5 * _GL_W
# Graded nodes: sigma ~ (cos theta - cos theta_f)^n has an infinite slope where the normal stress
# vanishes (at theta_f and, through eq. 4, at theta_r) when n < 1. The substitution p = u^2
# towards that end smooths it (for n = 0.5 the integrand becomes polynomial-like in u).
# Rear segment: fraction p_r of [theta_r, theta_m], dense near theta_r.
_P_REAR = _U**2
_W_REAR = 2.0 * _U * _WU
# Front segment: fraction p_f of [theta_m, theta_f], dense near theta_f.
_P_FRONT = 1.0 - (1.0 - _U) ** 2
_W_FRONT = 2.0 * (1.0 - _U) * _WU


class ContactForces(NamedTuple):
    """Forces and moments on one wheel (or an array of wheels) in the wheel frame [N, N m, rad].

    ``aligning_moment_nm`` is about the surface normal through the wheel centre,
    ``overturning_moment_nm`` about the wheel's heading axis e_x, both right-handed (normal up,
    heading forward): the moments of the lateral stresses, whose centre of pressure lies ahead of
    and below the axle, so both carry the sign of ``side_force_n``.
    """

    drawbar_pull_n: np.ndarray
    side_force_n: np.ndarray
    vertical_force_n: np.ndarray
    resisting_torque_nm: np.ndarray
    entry_angle_rad: np.ndarray
    exit_angle_rad: np.ndarray
    aligning_moment_nm: np.ndarray
    overturning_moment_nm: np.ndarray


def hegedus_coefficients(friction_angle_rad: float) -> tuple[float, float]:
    """Hegedus bulldozing coefficients (D1, D2) of eqs. 14-16 for a vertical blade."""
    x_c = math.pi / 4 - friction_angle_rad / 2
    cot_xc = 1.0 / math.tan(x_c)
    d1 = cot_xc + math.tan(x_c + friction_angle_rad)
    d2 = cot_xc + cot_xc**2 * math.tan(friction_angle_rad)  # cot^2 Xc / cot(phi)
    return d1, d2


def _kernel(z, s, beta, params, nodes):
    """Forces for flat float arrays z, s, beta of equal length M. Works in numpy and numba.

    ``params`` is the float array made by :func:`kernel_parameters`, ``nodes`` the (4, N) array of
    quadrature fractions and weights (rear p, rear w, front p, front w). Returns
    (F_x, F_y, F_z, T, theta_f, theta_r, M_align, M_over), each of length M.
    """
    r, b, c, tan_phi, k_mod, n = params[0], params[1], params[2], params[3], params[4], params[5]
    a0, a1, kx, ky, lam = params[6], params[7], params[8], params[9], params[10]
    d1, d2, rho_g, fade_rad = params[11], params[12], params[13], params[14]
    n1, grouser_h, grouser_count = params[15], params[16], params[17]
    lat_velocity, resultant, skid_heap = params[18], params[19], params[20]
    n_beta, full_face, n_skid, side_sin = params[21], params[22], params[23], params[24]
    p_rear, w_rear, p_front, w_front = nodes[0], nodes[1], nodes[2], nodes[3]
    rut = params.shape[0] > N_KERNEL_PARAMETERS and bool(np.any(params[RUT_FLOOR_COLUMN:] != 0.0))
    z = np.minimum(np.maximum(z, 0.0), r)
    s = np.minimum(np.maximum(s, -1.0), 1.0)
    beta = np.minimum(np.maximum(beta, -MAX_SLIP_ANGLE_RAD), MAX_SLIP_ANGLE_RAD)
    sin_b = np.abs(np.sin(beta))
    cos_f = 1.0 - z / r
    theta_f = np.arccos(cos_f)
    theta_r = -np.arccos(1.0 - lam * z / r)
    theta_m = np.minimum(np.maximum((a0 + a1 * s) * theta_f, theta_r), theta_f)
    n_eff = n + n1 * np.abs(s)  # slip-sinkage (Ding et al. 2011)
    if n_beta != 0.0 or n_skid != 0.0:
        n_eff = n_eff + n_beta * sin_b + n_skid * np.maximum(-s, 0.0)
    k_sigma = (r**n_eff * k_mod).reshape(-1, 1)
    # shearing radius of a wheel with grousers (Ding et al. 2011), see the module docstring
    engaged = np.minimum(grouser_count * (theta_f - theta_r) / (2.0 * np.pi), 1.0)
    r_s = (r + grouser_h * engaged).reshape(-1, 1)

    span_f = theta_f - theta_m
    span_r = theta_m - theta_r
    pr = p_rear.reshape(1, -1)
    # Front segment [theta_m, theta_f]: eq. 3.  Rear segment [theta_r, theta_m]: eq. 4, whose
    # equivalent angle theta_f - (theta - theta_r)/(theta_m - theta_r) (theta_f - theta_m) is,
    # at the rear node of fraction p, theta_f - p (theta_f - theta_m).
    th_front = theta_m.reshape(-1, 1) + span_f.reshape(-1, 1) * p_front.reshape(1, -1)
    th_rear = theta_r.reshape(-1, 1) + span_r.reshape(-1, 1) * pr
    th_eq_rear = theta_f.reshape(-1, 1) - span_f.reshape(-1, 1) * pr
    theta = np.concatenate((th_rear, th_front), axis=1)
    theta_eq = np.concatenate((th_eq_rear, th_front), axis=1)
    weight = np.concatenate(
        (span_r.reshape(-1, 1) * w_rear.reshape(1, -1),
         span_f.reshape(-1, 1) * w_front.reshape(1, -1)),
        axis=1,
    )

    cf = cos_f.reshape(-1, 1)
    sf = np.sin(theta_f).reshape(-1, 1)
    cos_t = np.cos(theta)
    sin_t = np.sin(theta)
    base = np.maximum(np.cos(theta_eq) - cf, 0.0)
    if rut:  # Wong's reloading line up to the Bekker curve (see _forces_one)
        z_floor, k_reload = params[RUT_FLOOR_COLUMN], params[RUT_FLOOR_COLUMN + 1]
        below = z_floor + r * base
        if n == 1.0 and n1 == 0.0 and n_beta == 0.0 and n_skid == 0.0:
            sigma = k_mod * below
        else:
            sigma = k_mod * below ** n_eff.reshape(-1, 1)
        if k_reload > 0.0:
            sigma = np.minimum(k_reload * r * base, sigma)
    elif n == 1.0 and n1 == 0.0 and n_beta == 0.0 and n_skid == 0.0:
        sigma = k_sigma * base
    else:
        sigma = k_sigma * base ** n_eff.reshape(-1, 1)
    tau_max = c + sigma * tan_phi

    one_minus_s = (1.0 - s).reshape(-1, 1)
    j_x = r_s * (theta_f.reshape(-1, 1) - theta) - r * one_minus_s * (sf - sin_t)
    tan_b = np.tan(beta).reshape(-1, 1)
    lateral_factor = np.minimum(one_minus_s, 1.0) if lat_velocity != 0.0 else one_minus_s
    j_y = r * lateral_factor * (theta_f.reshape(-1, 1) - theta) * tan_b
    if resultant != 0.0:  # Janosi on the resultant displacement, stress along it
        q = np.sqrt((j_x / kx) ** 2 + (j_y / ky) ** 2)
        gain = np.where(q > 1e-12, -np.expm1(-q) / np.maximum(q, 1e-12), 1.0)
        tau_x = tau_max * gain * (j_x / kx)
        tau_y = tau_max * gain * (j_y / ky)
    else:
        tau_x = tau_max * np.sign(j_x) * (1.0 - np.exp(-np.abs(j_x) / kx))
        tau_y = tau_max * np.sign(j_y) * (1.0 - np.exp(-np.abs(j_y) / ky))

    h = r * np.maximum(cos_t - cf, 0.0)
    side = np.zeros((z.shape[0], 1))
    if rut:  # the ploughing face's soil surface (see _forces_one)
        side = np.where(beta >= 0.0, params[RUT_FLOOR_COLUMN + 2],
                        params[RUT_FLOOR_COLUMN + 3]).reshape(-1, 1)
        h = np.maximum(h + side, 0.0)
    r_b = d1 * (c * h + 0.5 * d2 * rho_g * h * h)
    blade = r_b * (r - h * cos_t)  # eq. 12's bulldozing integrand
    # depth of the resultant of Hegedus's pressure on the slice below the soil surface
    den = c * h + 0.5 * d2 * rho_g * h * h
    depth = np.where(den > 0.0, (0.5 * c * h * h + d2 * rho_g * h * h * h / 3.0)
                     / np.maximum(den, 1e-300), 0.0)

    r_s = r_s.ravel()
    f_x = b * (r_s * np.sum(weight * tau_x * cos_t, axis=1)
               - r * np.sum(weight * sigma * sin_t, axis=1))
    f_z = b * (r_s * np.sum(weight * tau_x * sin_t, axis=1)
               + r * np.sum(weight * sigma * cos_t, axis=1))
    torque = r_s * r_s * b * np.sum(weight * tau_x, axis=1)
    f_u = r * b * np.sum(weight * tau_y, axis=1)
    f_s = np.sum(weight * blade, axis=1)
    m_u_z = r * r * b * np.sum(weight * tau_y * sin_t, axis=1)
    m_u_x = r * r * b * np.sum(weight * tau_y * cos_t, axis=1)
    m_s_z = r * np.sum(weight * blade * sin_t, axis=1)
    m_s_x = np.sum(weight * blade * (r * cf + (depth - side if rut else depth)), axis=1)
    if full_face != 0.0:  # the whole sunk side face, -theta_f..theta_f (symmetric: twice 0..theta_f)
        th_face = theta_f.reshape(-1, 1) * p_front.reshape(1, -1)
        w_face = 2.0 * theta_f.reshape(-1, 1) * w_front.reshape(1, -1)
        cos_face = np.cos(th_face)
        h_face = r * np.maximum(cos_face - cf, 0.0)
        if rut:
            h_face = np.maximum(h_face + side, 0.0)
        den_face = c * h_face + 0.5 * d2 * rho_g * h_face * h_face
        depth_face = np.where(den_face > 0.0, (0.5 * c * h_face * h_face + d2 * rho_g * h_face
                                               * h_face * h_face / 3.0)
                              / np.maximum(den_face, 1e-300), 0.0)
        slice_face = w_face * d1 * den_face * r * cos_face
        f_s = np.sum(slice_face, axis=1)
        m_s_z = np.zeros_like(f_s)  # the face is symmetric about the axle
        m_s_x = np.sum(slice_face * (r * cf + (depth_face - side if rut else depth_face)), axis=1)
    if skid_heap != 0.0:  # soil heaped ahead of a skidding wheel (a blade as deep as z)
        f_x = f_x - (skid_heap * np.maximum(-s, 0.0) * np.cos(beta) * b * d1
                     * (c * z + 0.5 * d2 * rho_g * z * z))
    fade = np.tanh(beta / fade_rad)
    if side_sin != 0.0:  # the side face ploughs with the lateral part of the travel
        fade = np.sin(beta)
    f_y = -(f_u + fade * f_s)
    m_align = -(m_u_z + fade * m_s_z)
    m_over = -(m_u_x + fade * m_s_x)
    return f_x, f_y, f_z, torque, theta_f, theta_r, m_align, m_over


def _forces_one(z, s, beta, params, nodes):
    """Scalar twin of :func:`_kernel` for one wheel (the numba path loops over wheels with it).

    Same equations, same clipping, same quadrature; the tests compare it with the numpy kernel.
    Returns (F_x, F_y, F_z, T, theta_f, theta_r, M_align, M_over).
    """
    r, b, c, tan_phi, k_mod, n = params[0], params[1], params[2], params[3], params[4], params[5]
    a0, a1, kx, ky, lam = params[6], params[7], params[8], params[9], params[10]
    d1, d2, rho_g, fade_rad = params[11], params[12], params[13], params[14]
    n1, grouser_h, grouser_count = params[15], params[16], params[17]
    lat_velocity, resultant, skid_heap = params[18], params[19], params[20]
    n_beta, full_face, n_skid, side_sin = params[21], params[22], params[23], params[24]
    # a rut under the wheel (rover_env.deformable_terrain): four more columns, all 0 on fresh
    # soil, where the arithmetic below is the single-pass model's, operation for operation
    rut = False
    z_floor = k_reload = side_l = side_r = 0.0
    if params.shape[0] > N_KERNEL_PARAMETERS:
        z_floor, k_reload = params[RUT_FLOOR_COLUMN], params[RUT_FLOOR_COLUMN + 1]
        side_l, side_r = params[RUT_FLOOR_COLUMN + 2], params[RUT_FLOOR_COLUMN + 3]
        rut = z_floor != 0.0 or k_reload != 0.0 or side_l != 0.0 or side_r != 0.0
    z = min(max(z, 0.0), r)
    s = min(max(s, -1.0), 1.0)
    beta = min(max(beta, -MAX_SLIP_ANGLE_RAD), MAX_SLIP_ANGLE_RAD)
    side = side_l if beta >= 0.0 else side_r  # the face that ploughs: towards the lateral slip
    sin_b = abs(math.sin(beta))
    cos_f = 1.0 - z / r
    theta_f = math.acos(cos_f)
    theta_r = -math.acos(1.0 - lam * z / r)
    theta_m = min(max((a0 + a1 * s) * theta_f, theta_r), theta_f)
    n_eff = n + n1 * abs(s)
    if n_beta != 0.0 or n_skid != 0.0:
        n_eff = n_eff + n_beta * sin_b + n_skid * max(-s, 0.0)
    k_sigma = r**n_eff * k_mod
    r_s = r + grouser_h * min(grouser_count * (theta_f - theta_r) / (2.0 * math.pi), 1.0)
    linear = n == 1.0 and n1 == 0.0 and n_beta == 0.0 and n_skid == 0.0
    span_f = theta_f - theta_m
    span_r = theta_m - theta_r
    sin_f = math.sin(theta_f)
    tan_b = math.tan(beta)
    one_minus_s = 1.0 - s
    lateral_factor = min(one_minus_s, 1.0) if lat_velocity != 0.0 else one_minus_s
    sxt = sxs = szt = szs = st = su = ss = muz = mux = msz = msx = 0.0
    for seg in range(2):
        for k in range(nodes.shape[1]):
            if seg == 0:  # rear segment, eq. 4
                frac = nodes[0, k]
                theta = theta_r + span_r * frac
                theta_eq = theta_f - span_f * frac
                w = span_r * nodes[1, k]
            else:  # front segment, eq. 3
                frac = nodes[2, k]
                theta = theta_m + span_f * frac
                theta_eq = theta
                w = span_f * nodes[3, k]
            cos_t = math.cos(theta)
            sin_t = math.sin(theta)
            base = max(math.cos(theta_eq) - cos_f, 0.0)
            if rut:
                # Wong's reloading: the line k_u h' from the rut floor up to the Bekker curve of
                # the depth below the undisturbed surface, z_floor + h' (docs/model.md)
                below = z_floor + r * base
                bekker = k_mod * below if linear else k_mod * below**n_eff
                sigma = min(k_reload * r * base, bekker) if k_reload > 0.0 else bekker
            else:
                sigma = k_sigma * base if linear else k_sigma * base**n_eff
            tau_max = c + sigma * tan_phi
            j_x = r_s * (theta_f - theta) - r * one_minus_s * (sin_f - sin_t)
            j_y = r * lateral_factor * (theta_f - theta) * tan_b
            if resultant != 0.0:  # Janosi on the resultant displacement, stress along it
                q = math.sqrt((j_x / kx) ** 2 + (j_y / ky) ** 2)
                gain = -math.expm1(-q) / q if q > 1e-12 else 1.0
                tau_x = tau_max * gain * (j_x / kx)
                tau_y = tau_max * gain * (j_y / ky)
            else:
                tau_x = tau_max * math.copysign(1.0 - math.exp(-abs(j_x) / kx), j_x)
                tau_y = tau_max * math.copysign(1.0 - math.exp(-abs(j_y) / ky), j_y)
            h = r * max(cos_t - cos_f, 0.0)
            if rut:  # the side face reaches from the soil surface on its side
                h = max(h + side, 0.0)
            den = c * h + 0.5 * d2 * rho_g * h * h
            depth = (0.5 * c * h * h + d2 * rho_g * h * h * h / 3.0) / den if den > 0.0 else 0.0
            if rut:
                depth -= side  # the arm below the rut floor's level: r cos theta_f - side + d
            blade = d1 * den * (r - h * cos_t)
            sxt += w * tau_x * cos_t
            sxs += w * sigma * sin_t
            szt += w * tau_x * sin_t
            szs += w * sigma * cos_t
            st += w * tau_x
            su += w * tau_y
            ss += w * blade
            muz += w * tau_y * sin_t
            mux += w * tau_y * cos_t
            msz += w * blade * sin_t
            msx += w * blade * (r * cos_f + depth)
    if full_face != 0.0:  # the whole sunk side face, -theta_f..theta_f (twice 0..theta_f)
        ss = msz = msx = 0.0
        for k in range(nodes.shape[1]):
            theta = theta_f * nodes[2, k]
            w = 2.0 * theta_f * nodes[3, k]
            cos_t = math.cos(theta)
            h = r * max(cos_t - cos_f, 0.0)
            if rut:
                h = max(h + side, 0.0)
            den = c * h + 0.5 * d2 * rho_g * h * h
            depth = (0.5 * c * h * h + d2 * rho_g * h * h * h / 3.0) / den if den > 0.0 else 0.0
            if rut:
                depth -= side
            slice_force = w * d1 * den * r * cos_t
            ss += slice_force
            msx += slice_force * (r * cos_f + depth)
        # msz stays 0: the face is symmetric about the axle
    fade = math.tanh(beta / fade_rad)
    if side_sin != 0.0:  # the side face ploughs with the lateral part of the travel
        fade = math.sin(beta)
    f_x = b * (r_s * sxt - r * sxs)
    if skid_heap != 0.0:  # soil heaped ahead of a skidding wheel (a blade as deep as z)
        f_x -= (skid_heap * max(-s, 0.0) * math.cos(beta) * b * d1
                * (c * z + 0.5 * d2 * rho_g * z * z))
    f_z = b * (r_s * szt + r * szs)
    f_y = -(r * b * su + fade * ss)
    m_align = -(r * r * b * muz + fade * r * msz)
    m_over = -(r * r * b * mux + fade * msx)
    return f_x, f_y, f_z, r_s * r_s * b * st, theta_f, theta_r, m_align, m_over


def _kernel_loops(z, s, beta, params, nodes):
    """:func:`_kernel` as a loop over wheels of :func:`_forces_one` (fast under numba)."""
    m = z.shape[0]
    out = np.empty((8, m))
    for i in range(m):
        (out[0, i], out[1, i], out[2, i], out[3, i], out[4, i], out[5, i], out[6, i],
         out[7, i]) = _forces_one(z[i], s[i], beta[i], params, nodes)
    return out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7]


def _kernel_rows_loops(z, s, beta, param_rows, nodes):
    """:func:`_kernel_loops` with the parameters of each wheel in its own row of
    ``param_rows`` (M, P): wheels of several rovers on different soils in one call."""
    m = z.shape[0]
    out = np.empty((8, m))
    for i in range(m):
        (out[0, i], out[1, i], out[2, i], out[3, i], out[4, i], out[5, i], out[6, i],
         out[7, i]) = _forces_one(z[i], s[i], beta[i], param_rows[i], nodes)
    return out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7]


def _kernel_rows_numpy(z, s, beta, param_rows, nodes):
    """:func:`_kernel_rows_loops` in numpy: :func:`_kernel` once per distinct parameter row
    (element by element the same arithmetic, so the grouping does not change a result)."""
    unique, group = np.unique(param_rows, axis=0, return_inverse=True)
    group = group.reshape(-1)
    out = np.empty((8, z.shape[0]))
    for k, params in enumerate(unique):
        rows = np.nonzero(group == k)[0]
        out[:, rows] = np.array(_kernel(z[rows], s[rows], beta[rows], params, nodes))
    return tuple(out)


try:  # numba is optional (extra "fast"); the numpy path is the reference the tests compare with.
    import numba as _numba

    _forces_one = _numba.njit(cache=True)(_forces_one)
    _kernel_fast = _numba.njit(cache=True)(_kernel_loops)
    #: The forces of wheels with per-row parameters (the wheel contact's kernel).
    kernel_rows = _numba.njit(cache=True)(_kernel_rows_loops)
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without the extra
    _kernel_fast = _kernel
    kernel_rows = _kernel_rows_numpy
    HAVE_NUMBA = False


#: Quadrature nodes of the kernel: rows rear fraction, rear weight, front fraction, front weight.
QUADRATURE_TABLE = np.stack([_P_REAR, _W_REAR, _P_FRONT, _W_FRONT])


@functools.lru_cache(maxsize=64)
def kernel_parameters(soil: SoilParameters, wheel: WheelGeometry, gravity_m_s2: float,
                      model: ContactModel = PAPER_MODEL) -> np.ndarray:
    """The kernel's parameter array, derived from the parameters (cached: they are frozen).

    Order: r, b, c, tan(phi), k_c/b + k_phi, n, a0, a1, k_x, k_y, lambda, D1, D2, rho g,
    bulldozing fade angle, n1, grouser height, grouser count, then the contact model's columns
    (:func:`~.contact_model.model_parameters`). Callers must not modify it.
    """
    d1, d2 = hegedus_coefficients(soil.friction_angle_rad)
    r, b = float(wheel.radius_m), float(wheel.width_m)
    params = np.array([
        r, b, soil.cohesion_pa, math.tan(soil.friction_angle_rad), soil.k_c / b + soil.k_phi,
        soil.n, soil.a0, soil.a1, soil.k_x_m, soil.k_y_m, soil.sinkage_ratio, d1, d2,
        soil.density_kg_m3 * gravity_m_s2, BULLDOZING_FADE_RAD, soil.n1, wheel.grouser_height_m,
        wheel.grouser_count, *model_parameters(model),
    ], dtype=float)
    params.flags.writeable = False
    return params


def _check_finite(name: str, value: np.ndarray) -> None:
    if not np.all(np.isfinite(value)):
        bad = float(value[~np.isfinite(value)].ravel()[0])
        raise ValueError(f"{name} must be finite, got {bad!r}")


def check_gravity(gravity_m_s2, name: str = "gravity_m_s2") -> float:
    """``gravity_m_s2`` as a float in (0, MAX_GRAVITY_M_S2], else a ValueError naming it (the
    bound of every gravity argument, :class:`rover_env.sim.SimConfig`'s included)."""
    return bounded(name, gravity_m_s2, 0.0, MAX_GRAVITY_M_S2, " m/s^2", low_open=True)


def _evaluate(kernel, soil, wheel, sinkage_m, slip_ratio, slip_angle_rad, gravity_m_s2, model):
    g = check_gravity(gravity_m_s2)  # a scalar: once per call
    model = PAPER_MODEL if model is None else model
    if not isinstance(model, ContactModel):
        raise TypeError(f"model must be ContactModel, got {type(model).__name__}")
    if not isinstance(soil, SoilParameters):
        raise TypeError(f"soil must be SoilParameters, got {type(soil).__name__}")
    if not isinstance(wheel, WheelGeometry):
        raise TypeError(f"wheel must be WheelGeometry, got {type(wheel).__name__}")
    z = np.asarray(sinkage_m, dtype=float)
    s = np.asarray(slip_ratio, dtype=float)
    beta = np.asarray(slip_angle_rad, dtype=float)
    if z.shape == s.shape == beta.shape:
        shape = z.shape
    else:
        shape = np.broadcast_shapes(z.shape, s.shape, beta.shape)
        z, s, beta = (np.broadcast_to(a, shape) for a in (z, s, beta))
    z, s, beta = z.ravel(), s.ravel(), beta.ravel()
    if not math.isfinite(z.sum() + s.sum() + beta.sum()):  # one cheap test on the hot path
        for name, value in (("sinkage_m", z), ("slip_ratio", s), ("slip_angle_rad", beta)):
            _check_finite(name, value)
    out = kernel(z, s, beta, kernel_parameters(soil, wheel, g, model), QUADRATURE_TABLE)
    return ContactForces(*(a.reshape(shape) for a in out))


def contact_forces(
    soil: SoilParameters,
    wheel: WheelGeometry,
    sinkage_m,
    slip_ratio,
    slip_angle_rad,
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
    model: ContactModel | None = None,
) -> ContactForces:
    """Drawbar pull, side force, vertical force and resisting torque of rigid wheels.

    Args:
        soil, wheel: parameters.
        sinkage_m: sinkage z of the wheel's lowest point below the soil surface [m] (clipped to
            [0, r]).
        slip_ratio: s in [-1, 1] (clipped), see :func:`~.kinematics.slip_ratio`.
        slip_angle_rad: beta [rad], see :func:`~.kinematics.slip_angle`.
        gravity_m_s2: gravity for the soil weight rho*g in the bulldozing term (Earth by
            default: the paper's test bed), in (0, ``MAX_GRAVITY_M_S2``] (else ValueError).
        model: the contact model's options (:class:`~.contact_model.ContactModel`); None is
            the paper's model.

    The three arrays broadcast against each other (scalars, shape (4,) for four wheels, (N,)
    for a batch); every field of the result has the broadcast shape. Uses the numba kernel when
    numba is installed, else :func:`contact_forces_numpy` (identical results, tested).
    """
    return _evaluate(_kernel_fast, soil, wheel, sinkage_m, slip_ratio, slip_angle_rad,
                     gravity_m_s2, model)


def contact_forces_numpy(soil, wheel, sinkage_m, slip_ratio, slip_angle_rad,
                         gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
                         model: ContactModel | None = None) -> ContactForces:
    """The pure-numpy reference path of :func:`contact_forces` (same signature)."""
    return _evaluate(_kernel, soil, wheel, sinkage_m, slip_ratio, slip_angle_rad, gravity_m_s2,
                     model)


def static_sinkage(
    soil: SoilParameters,
    wheel: WheelGeometry,
    load_n,
    slip_ratio=0.0,
    slip_angle_rad=0.0,
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
    tolerance_m: float = 1e-9,
    model: ContactModel | None = None,
):
    """Sinkage [m] at which the vertical force F_z equals ``load_n`` (bisection, vectorized).

    F_z increases monotonically with sinkage (tested), so bisection on [0, r] is exact to
    ``tolerance_m``. Raises ValueError when a load is negative or cannot be carried with a
    sinkage below the wheel radius, or for a ``tolerance_m`` that is not finite and > 0.
    """
    positive("tolerance_m", tolerance_m)
    load = np.asarray(load_n, dtype=float)
    _check_finite("load_n", load)
    if np.any(load < 0.0):
        raise ValueError(f"load_n must be >= 0, got {float(load[load < 0].ravel()[0])!r}")
    shape = np.broadcast_shapes(load.shape, np.shape(slip_ratio), np.shape(slip_angle_rad))
    load = np.broadcast_to(load, shape)
    s = np.broadcast_to(np.asarray(slip_ratio, dtype=float), shape)
    beta = np.broadcast_to(np.asarray(slip_angle_rad, dtype=float), shape)
    r = wheel.radius_m
    result, capacity_n = bisect_sinkage(soil, wheel, load, s, beta,
                                        int(np.ceil(np.log2(r / tolerance_m))) + 1,
                                        gravity_m_s2, model)
    too_heavy = load > capacity_n
    if np.any(too_heavy):
        i = np.flatnonzero(too_heavy.ravel())[0]
        raise ValueError(
            f"load_n={float(load.ravel()[i])!r} cannot be carried with sinkage < radius_m={r}: "
            f"the soil supports at most {capacity_n.ravel()[i]:.1f} N"
        )
    return result if result.shape else float(result)


def bisect_sinkage(soil, wheel, load_n: np.ndarray, slip_ratio: np.ndarray,
                   slip_angle_rad: np.ndarray, iterations: int,
                   gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
                   model: ContactModel | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(sinkage_m, capacity_n)``: ``iterations`` bisections on [0, r] for the sinkage where
    F_z equals ``load_n`` (arrays of one shape), and F_z at sinkage r, the most the soil carries
    (a load above it ends the bisection at r). No checks: :func:`static_sinkage` checks its
    arguments and refuses a load above the capacity; a fit scores such a load instead."""
    r = wheel.radius_m
    capacity_n = contact_forces(soil, wheel, np.full(load_n.shape, r), slip_ratio,
                                slip_angle_rad, gravity_m_s2, model).vertical_force_n
    lo = np.zeros(load_n.shape)
    hi = np.full(load_n.shape, float(r))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        f_z = contact_forces(soil, wheel, mid, slip_ratio, slip_angle_rad, gravity_m_s2,
                             model).vertical_force_n
        below = f_z < load_n
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi), capacity_n


def free_rolling_slip(
    soil: SoilParameters,
    wheel: WheelGeometry,
    load_n: float,
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
) -> tuple[float, float]:
    """Slip ratio at which a driven wheel carrying ``load_n`` has zero drawbar pull.

    Returns ``(slip_ratio, sinkage_m)``: the sinkage is the static sinkage at that slip (F_z =
    load), so the pair is a consistent operating point of a wheel that neither pulls nor brakes
    the vehicle. A vehicle whose wheels all turn at omega then travels at r*omega*(1 - s) on
    level ground. Raises ValueError if F_x stays negative up to s = 1 (the wheel bogs down).
    """

    def pull(s: float) -> tuple[float, float]:
        z = static_sinkage(soil, wheel, load_n, s, 0.0, gravity_m_s2)
        return float(contact_forces(soil, wheel, z, s, 0.0, gravity_m_s2).drawbar_pull_n), z

    lo, hi = -1.0, 1.0
    if pull(hi)[0] < 0.0:
        raise ValueError(f"load_n={load_n!r}: drawbar pull is negative at every slip (bogged down)")
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if pull(mid)[0] < 0.0:
            lo = mid
        else:
            hi = mid
    s = 0.5 * (lo + hi)
    return s, pull(s)[1]
