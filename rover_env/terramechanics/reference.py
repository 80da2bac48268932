"""Reference values of the wheel-soil forces by adaptive quadrature, to check the fixed rule.

    python -m rover_env.terramechanics.reference      # worst error of every preset, as JSON

:func:`reference_forces` evaluates the paper's integrals (eqs. 3-18) literally, with eq. 4's
division and eq. 6's sigma_m, by scipy's adaptive ``quad`` split at theta_m.
:func:`worst_quadrature_error` compares :func:`~.forces.contact_forces` with it over sinkage
1-40 mm, slip ratio -0.9..0.9 and slip angle -40..40 deg: the worst of
|F - F_ref| / max(|F_ref|, 1 N) over F_x, F_y, F_z and T. Needs scipy (the ``dev`` extra); the
library itself never imports this module.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np

from .forces import BULLDOZING_FADE_RAD, STANDARD_GRAVITY_M_S2, contact_forces, hegedus_coefficients
from .soil import SOIL_PRESETS, SoilParameters, WheelGeometry

__all__ = ["reference_forces", "worst_quadrature_error", "QUADRATURE_SOILS", "GRID"]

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
    """(F_x, F_y, F_z, T) of one wheel state: the paper's integrals, evaluated literally
    (eqs. 3-18) with scipy's adaptive quad."""
    from scipy import integrate

    r, b = wheel.radius_m, wheel.width_m
    theta_f = math.acos(1 - z / r)
    theta_r = -math.acos(1 - soil.sinkage_ratio * z / r)
    theta_m = min(max((soil.a0 + soil.a1 * s) * theta_f, theta_r), theta_f)
    sigma_m = r**soil.n * (soil.k_c / b + soil.k_phi) * (math.cos(theta_m) - math.cos(theta_f)) ** soil.n
    denom = math.cos(theta_m) - math.cos(theta_f)
    tan_phi = math.tan(soil.friction_angle_rad)
    d1, d2 = hegedus_coefficients(soil.friction_angle_rad)

    def sigma(t):
        if t >= theta_m:
            num = math.cos(t) - math.cos(theta_f)
        else:
            num = math.cos(theta_f - (t - theta_r) / (theta_m - theta_r) * (theta_f - theta_m)) - math.cos(theta_f)
        return sigma_m * (max(num, 0.0) / denom) ** soil.n

    def shear(j, k):
        return math.copysign(1 - math.exp(-abs(j) / k), j)

    def tau_x(t):
        j = r * (theta_f - t - (1 - s) * (math.sin(theta_f) - math.sin(t)))
        return (soil.cohesion_pa + sigma(t) * tan_phi) * shear(j, soil.k_x_m)

    def tau_y(t):
        j = r * (1 - s) * (theta_f - t) * math.tan(beta)
        return (soil.cohesion_pa + sigma(t) * tan_phi) * shear(j, soil.k_y_m)

    def bulldozing(t):
        h = r * (math.cos(t) - math.cos(theta_f))
        return d1 * (soil.cohesion_pa * h + d2 * soil.density_kg_m3 * g * h * h / 2) * (r - h * math.cos(t))

    def q(fun):
        return integrate.quad(fun, theta_r, theta_f, points=[theta_m], epsabs=1e-12, epsrel=1e-10, limit=200)[0]

    f_x = r * b * q(lambda t: tau_x(t) * math.cos(t) - sigma(t) * math.sin(t))
    f_z = r * b * q(lambda t: tau_x(t) * math.sin(t) + sigma(t) * math.cos(t))
    f_u = r * b * q(tau_y)
    f_s = q(bulldozing)
    torque = r * r * b * q(tau_x)
    f_y = -(f_u + math.tanh(beta / BULLDOZING_FADE_RAD) * f_s)
    return f_x, f_y, f_z, torque



def worst_quadrature_error(soil: SoilParameters, wheel: WheelGeometry) -> float:
    """Worst relative error of contact_forces against reference_forces over GRID."""
    z, s, b = (a.ravel() for a in np.meshgrid(*GRID, indexing="ij"))
    fast = contact_forces(soil, wheel, z, s, b)
    worst = 0.0
    for i in range(z.size):
        ref = reference_forces(soil, wheel, z[i], s[i], b[i])
        got = (fast.drawbar_pull_n[i], fast.side_force_n[i], fast.vertical_force_n[i],
               fast.resisting_torque_nm[i])
        for g, r in zip(got, ref):
            worst = max(worst, abs(g - r) / max(abs(r), 1.0))
    return worst


def main() -> dict[str, float]:
    wheel = WheelGeometry(0.09, 0.11)
    result = {name: worst_quadrature_error(soil, wheel) for name, soil in QUADRATURE_SOILS.items()}
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
