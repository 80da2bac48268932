"""Soil and wheel parameters (SI units) and the named soil presets.

Every parameter set is a frozen dataclass validated in ``__post_init__``: a bad value raises
``ValueError`` naming the field and the value, so that nothing downstream produces a NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

__all__ = ["SoilParameters", "WheelGeometry", "SOIL_PRESETS"]


def _require(condition: bool, name: str, value: float, rule: str) -> None:
    if not condition:
        raise ValueError(f"{name}={value!r} is invalid: {rule}")


@dataclass(frozen=True)
class SoilParameters:
    """Terramechanics parameters of one soil (Bekker pressure-sinkage, Janosi shear, Wong-Reece
    stress distribution, Hegedus bulldozing).

    Attributes:
        cohesion_pa: cohesion c [Pa], >= 0.
        friction_angle_rad: internal friction angle phi [rad], in (0, pi/2).
        k_c: cohesive modulus of deformation [N/m^(n+1)], >= 0.
        k_phi: frictional modulus of deformation [N/m^(n+2)], >= 0 (k_c + k_phi > 0).
        n: sinkage exponent [-], in (0, 3].
        a0, a1: angle of maximum normal stress theta_m = (a0 + a1 s) theta_f [-]; a0 in (0, 1),
            a1 in [0, 1).
        k_x_m, k_y_m: Janosi shear deformation moduli, longitudinal and lateral [m], > 0.
        density_kg_m3: bulk density rho [kg/m^3], > 0; enters the bulldozing term as rho*g.
        sinkage_ratio: lambda in [0, 1] of the exit angle theta_r = -acos(1 - lambda z / r);
            0 means no rebound behind the wheel (theta_r = 0).
    """

    cohesion_pa: float
    friction_angle_rad: float
    k_c: float
    k_phi: float
    n: float
    a0: float
    a1: float
    k_x_m: float
    k_y_m: float
    density_kg_m3: float
    sinkage_ratio: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{f.name}={value!r} is invalid: must be a real number")
            _require(math.isfinite(value), f.name, value, "must be finite")
        _require(self.cohesion_pa >= 0.0, "cohesion_pa", self.cohesion_pa, "must be >= 0")
        _require(
            0.0 < self.friction_angle_rad < math.pi / 2,
            "friction_angle_rad",
            self.friction_angle_rad,
            "must be in (0, pi/2) rad, i.e. (0, 90) deg",
        )
        _require(self.k_c >= 0.0, "k_c", self.k_c, "must be >= 0")
        _require(self.k_phi >= 0.0, "k_phi", self.k_phi, "must be >= 0")
        _require(self.k_c + self.k_phi > 0.0, "k_phi", self.k_phi, "k_c + k_phi must be > 0")
        _require(0.0 < self.n <= 3.0, "n", self.n, "must be in (0, 3]")
        _require(0.0 < self.a0 < 1.0, "a0", self.a0, "must be in (0, 1)")
        _require(0.0 <= self.a1 < 1.0, "a1", self.a1, "must be in [0, 1)")
        _require(self.k_x_m > 0.0, "k_x_m", self.k_x_m, "must be > 0")
        _require(self.k_y_m > 0.0, "k_y_m", self.k_y_m, "must be > 0")
        _require(self.density_kg_m3 > 0.0, "density_kg_m3", self.density_kg_m3, "must be > 0")
        _require(
            0.0 <= self.sinkage_ratio <= 1.0, "sinkage_ratio", self.sinkage_ratio, "must be in [0, 1]"
        )


@dataclass(frozen=True)
class WheelGeometry:
    """Rigid wheel: radius and width [m], both > 0."""

    radius_m: float
    width_m: float

    def __post_init__(self) -> None:
        for name in ("radius_m", "width_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{name}={value!r} is invalid: must be a real number")
            _require(math.isfinite(value) and value > 0.0, name, value, "must be finite and > 0")


_DEG = math.pi / 180.0

# Where a source gives no a0/a1 (Wong's tables do not), the paper's a0 = 0.40, a1 = 0.15 are used
# (Ishigami et al. cite a0 ~ 0.4, 0 <= a1 <= 0.3 as typical). Where it gives one shear modulus K,
# k_y = k_x = K. Densities are not in Wong's pressure-sinkage tables; the values below are typical
# bulk densities for the soil class and are assumptions.
SOIL_PRESETS: dict[str, SoilParameters] = {
    # Ishigami, Miwa, Nagatani, Yoshida, Table 1 (lunar regolith simulant). k_x = 0.018 m and
    # k_y = 0.019 m lie inside the table's ranges 0.014-0.023 and 0.016-0.022 m (mid-range).
    # The paper gives no density: 1600 kg/m^3 is an ASSUMPTION (typical of dry lunar simulants).
    # sinkage_ratio 0: theta_r = 0, no rebound.
    "ishigami_lunar_simulant": SoilParameters(
        cohesion_pa=800.0, friction_angle_rad=37.2 * _DEG, k_c=1.37e3, k_phi=8.14e5, n=1.0,
        a0=0.40, a1=0.15, k_x_m=0.018, k_y_m=0.019, density_kg_m3=1600.0, sinkage_ratio=0.0,
    ),
    # Wong, Theory of Ground Vehicles, dry sand (Land Locomotion Lab). K 0.01-0.025 m: 0.018 m
    # (mid-range). Density 1600 kg/m^3 assumed.
    "dry_sand_lll": SoilParameters(
        cohesion_pa=1.04e3, friction_angle_rad=28.0 * _DEG, k_c=0.99e3, k_phi=1528.43e3, n=1.1,
        a0=0.40, a1=0.15, k_x_m=0.018, k_y_m=0.018, density_kg_m3=1600.0,
    ),
    # Wong, LETE sand. K = 0.012 m. Density 1650 kg/m^3 assumed.
    "lete_sand": SoilParameters(
        cohesion_pa=1.3e3, friction_angle_rad=31.1 * _DEG, k_c=102e3, k_phi=5301e3, n=0.793,
        a0=0.40, a1=0.15, k_x_m=0.012, k_y_m=0.012, density_kg_m3=1650.0,
    ),
    # Wong, sandy loam. Source gives no K: 0.025 m assumed (Wong's typical range for loams).
    # Density 1500 kg/m^3 assumed.
    "sandy_loam": SoilParameters(
        cohesion_pa=1.72e3, friction_angle_rad=29.0 * _DEG, k_c=5.27e3, k_phi=1515.04e3, n=0.7,
        a0=0.40, a1=0.15, k_x_m=0.025, k_y_m=0.025, density_kg_m3=1500.0,
    ),
    # Wong, clayey soil. K = 0.006 m. Density 1800 kg/m^3 assumed.
    "clayey_soil": SoilParameters(
        cohesion_pa=4.14e3, friction_angle_rad=13.0 * _DEG, k_c=13.19e3, k_phi=692.15e3, n=0.5,
        a0=0.40, a1=0.15, k_x_m=0.006, k_y_m=0.006, density_kg_m3=1800.0,
    ),
    # Wong, snow (U.S.). K = 0.03 m. Density 400 kg/m^3 assumed (settled snow).
    "snow_us": SoilParameters(
        cohesion_pa=1.03e3, friction_angle_rad=19.7 * _DEG, k_c=4.37e3, k_phi=196.72e3, n=1.6,
        a0=0.40, a1=0.15, k_x_m=0.03, k_y_m=0.03, density_kg_m3=400.0,
    ),
    # Lunar soil, nominal values as copied from Wong / Bekker. K about 0.018 m. Density
    # 1600 kg/m^3 assumed (Apollo bulk densities are 1500-1700 kg/m^3).
    "lunar_nominal": SoilParameters(
        cohesion_pa=170.0, friction_angle_rad=35.0 * _DEG, k_c=1.4e3, k_phi=820e3, n=1.0,
        a0=0.40, a1=0.15, k_x_m=0.018, k_y_m=0.018, density_kg_m3=1600.0,
    ),
}
