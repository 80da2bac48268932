"""Reference values of the wheel-soil forces by adaptive quadrature, to check the fixed rule.

    python -m rover_env.terramechanics.reference      # worst error of every preset, as JSON

:func:`reference_forces` evaluates the paper's integrals (eqs. 3-18) literally, with eq. 4's
division and eq. 6's sigma_m, by scipy's adaptive ``quad`` split at theta_m.
:func:`worst_quadrature_error` compares :func:`~.forces.contact_forces` with it over sinkage
1-40 mm, slip ratio -0.9..0.9 and slip angle -40..40 deg: the worst of
|F - F_ref| / max(|F_ref|, 1 N) over F_x, F_y, F_z and T and of |M - M_ref| / max(|M_ref|,
0.01 N m) over the aligning and overturning moments. Needs scipy (the ``dev`` extra); the
library itself never imports this module.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np

from .forces import BULLDOZING_FADE_RAD, STANDARD_GRAVITY_M_S2, contact_forces, hegedus_coefficients
from .soil import SOIL_PRESETS, SoilParameters, WheelGeometry

__all__ = ["reference_forces", "worst_quadrature_error", "QUADRATURE_SOILS", "GRID", "RIM",
           "PADDLES"]

#: The rover's wheel without and with the paper's test-bed paddles (0.01 m; 16 assumed).
RIM = WheelGeometry(0.09, 0.11)
PADDLES = WheelGeometry(0.09, 0.11, grouser_height_m=0.01, grouser_count=16)

#: The presets, plus Table 1 with a rebound (theta_r < 0) to exercise eq. 4's rear segment.
QUADRATURE_SOILS: dict[str, SoilParameters] = dict(
    SOIL_PRESETS,
    table1_with_rebound=dataclasses.replace(SOIL_PRESETS["ishigami_lunar_simulant"],
                                            sinkage_ratio=0.4),
)
#: Sinkage [m], slip ratio, slip angle [rad] of the comparison grid.
GRID = (
    np.array([0.001, 0.005, 0.012, 0.025, 0.04]),
    np.array([-0.9, -0.4, 0.0, 0.3, 0.9]),
    np.radians([-40.0, -8.0, 0.0, 3.0, 40.0]),
)


def reference_forces(soil, wheel, z, s, beta, g=STANDARD_GRAVITY_M_S2):
    """(F_x, F_y, F_z, T, M_align, M_over) of one wheel state: the paper's integrals, evaluated
    literally (eqs. 3-18) with scipy's adaptive quad, with the slip-sinkage exponent, the
    grousers' shearing radius and the lateral stresses' moments as derived in :mod:`.forces`."""
    from scipy import integrate

    r, b = wheel.radius_m, wheel.width_m
    theta_f = math.acos(1 - z / r)
    theta_r = -math.acos(1 - soil.sinkage_ratio * z / r)
    theta_m = min(max((soil.a0 + soil.a1 * s) * theta_f, theta_r), theta_f)
    n = soil.n + soil.n1 * abs(s)
    sigma_m = r**n * (soil.k_c / b + soil.k_phi) * (math.cos(theta_m) - math.cos(theta_f)) ** n
    denom = math.cos(theta_m) - math.cos(theta_f)
    tan_phi = math.tan(soil.friction_angle_rad)
    d1, d2 = hegedus_coefficients(soil.friction_angle_rad)
    c, rho_g = soil.cohesion_pa, soil.density_kg_m3 * g
    engaged = min(wheel.grouser_count * (theta_f - theta_r) / (2 * math.pi), 1.0)
    r_s = r + wheel.grouser_height_m * engaged

    def sigma(t):
        if t >= theta_m:
            num = math.cos(t) - math.cos(theta_f)
        else:
            num = math.cos(theta_f - (t - theta_r) / (theta_m - theta_r) * (theta_f - theta_m)) - math.cos(theta_f)
        return sigma_m * (max(num, 0.0) / denom) ** n

    def shear(j, k):
        return math.copysign(1 - math.exp(-abs(j) / k), j)

    def tau_x(t):
        j = r_s * (theta_f - t) - r * (1 - s) * (math.sin(theta_f) - math.sin(t))
        return (c + sigma(t) * tan_phi) * shear(j, soil.k_x_m)

    def tau_y(t):
        j = r * (1 - s) * (theta_f - t) * math.tan(beta)
        return (c + sigma(t) * tan_phi) * shear(j, soil.k_y_m)

    def h(t):
        return r * (math.cos(t) - math.cos(theta_f))

    def bulldozing(t):
        return d1 * (c * h(t) + d2 * rho_g * h(t) ** 2 / 2) * (r - h(t) * math.cos(t))

    def depth(t):
        """Depth below the surface of the resultant of Hegedus's pressure on a slice of depth
        h: the cohesive part is uniform (centroid h/2), the weight part grows linearly with
        depth (centroid 2h/3)."""
        hh = h(t)
        return (c * hh * hh / 2 + d2 * rho_g * hh**3 / 3) / (c * hh + d2 * rho_g * hh * hh / 2)

    def q(fun):
        return integrate.quad(fun, theta_r, theta_f, points=[theta_m], epsabs=1e-12, epsrel=1e-10, limit=200)[0]

    f_x = r_s * b * q(lambda t: tau_x(t) * math.cos(t)) - r * b * q(lambda t: sigma(t) * math.sin(t))
    f_z = r_s * b * q(lambda t: tau_x(t) * math.sin(t)) + r * b * q(lambda t: sigma(t) * math.cos(t))
    torque = r_s * r_s * b * q(tau_x)
    fade = math.tanh(beta / BULLDOZING_FADE_RAD)
    # lateral shear on the rim at (x, z) = (r sin t, -r cos t); bulldozing on the side face's
    # slice at x = r sin t, its resultant at depth(t) below the surface z = -r cos(theta_f)
    f_y = -(r * b * q(tau_y) + fade * q(bulldozing))
    m_align = -(r * r * b * q(lambda t: tau_y(t) * math.sin(t))
                + fade * r * q(lambda t: bulldozing(t) * math.sin(t)))
    m_over = -(r * r * b * q(lambda t: tau_y(t) * math.cos(t))
               + fade * q(lambda t: bulldozing(t) * (r * math.cos(theta_f) + depth(t))))
    return f_x, f_y, f_z, torque, m_align, m_over


#: Floors of the relative error: 1 N for forces, 1 N at 1 cm for moments.
FORCE_FLOOR_N = 1.0
MOMENT_FLOOR_NM = 0.01


def worst_quadrature_error(soil: SoilParameters, wheel: WheelGeometry) -> float:
    """Worst relative error of contact_forces against reference_forces over GRID:
    |F - F_ref| / max(|F_ref|, 1 N) for F_x, F_y, F_z and T (N m read as N at 1 m), and
    |M - M_ref| / max(|M_ref|, 0.01 N m) for the aligning and overturning moments."""
    z, s, b = (a.ravel() for a in np.meshgrid(*GRID, indexing="ij"))
    fast = contact_forces(soil, wheel, z, s, b)
    fields = (fast.drawbar_pull_n, fast.side_force_n, fast.vertical_force_n,
              fast.resisting_torque_nm, fast.aligning_moment_nm, fast.overturning_moment_nm)
    floors = (FORCE_FLOOR_N,) * 4 + (MOMENT_FLOOR_NM,) * 2
    worst = 0.0
    for i in range(z.size):
        ref = reference_forces(soil, wheel, z[i], s[i], b[i])
        for got, r, floor in zip(fields, ref, floors):
            worst = max(worst, abs(got[i] - r) / max(abs(r), floor))
    return worst


def main() -> dict[str, float]:
    result = {name: worst_quadrature_error(soil, RIM) for name, soil in QUADRATURE_SOILS.items()}
    for name in ("ishigami_lunar_simulant", "ishigami_lunar_simulant_slip_sinkage"):
        result[f"{name}+paddles"] = worst_quadrature_error(QUADRATURE_SOILS[name], PADDLES)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
