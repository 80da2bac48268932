"""Soil and wheel parameters (SI units) and the named soil presets.

Every parameter set is a frozen dataclass validated in ``__post_init__``: a bad value raises
``ValueError`` naming the field and the value, so that nothing downstream produces a NaN.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

import numpy as np

__all__ = ["SoilParameters", "WheelGeometry", "SOIL_PRESETS"]


def _as_float(obj, name: str) -> float:
    """The field ``name`` of a frozen dataclass as a Python float (numpy scalars accepted)."""
    value = getattr(obj, name)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}={value!r} is invalid: must be a real number")
    value = float(value)
    object.__setattr__(obj, name, value)
    return value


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
        n1: slip-sinkage coefficient [-], in [0, 2] with n + n1 <= 3 (default 0: off). The
            sinkage exponent becomes n + n1 |s| (Ding et al. 2011), so a slipping wheel digs in:
            single-wheel tests on loose sand show several times the static sinkage at s = 0.6.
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
    n1: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = _as_float(self, f.name)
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
        _require(0.0 <= self.n1 <= 2.0, "n1", self.n1, "must be in [0, 2]")
        _require(self.n + self.n1 <= 3.0, "n1", self.n1, f"n + n1 must be <= 3 (n = {self.n!r})")


@dataclass(frozen=True)
class WheelGeometry:
    """Rigid wheel: radius and width [m], both > 0, and optional grousers (paddles).

    Attributes:
        radius_m: rim radius r [m] (the sinkage and the normal stress refer to the rim).
        width_m: width b [m].
        grouser_height_m: grouser (paddle) height h_g [m], in [0, radius_m / 2] (default 0).
        grouser_count: number of grousers around the rim, an int >= 0 (default 0); must be
            >= 1 when ``grouser_height_m > 0``.

    Grousers shear the soil at their tips: the shearing radius is
    ``r_s = r + lambda_s h_g`` (Ding et al. 2011), with ``lambda_s`` the fraction of time a
    grouser is engaged in the contact arc, ``min(1, N (theta_f - theta_r) / 2 pi)``.
    """

    radius_m: float
    width_m: float
    grouser_height_m: float = 0.0
    grouser_count: int = 0

    def __post_init__(self) -> None:
        for name in ("radius_m", "width_m", "grouser_height_m"):
            value = _as_float(self, name)
            _require(math.isfinite(value), name, value, "must be finite")
        for name in ("radius_m", "width_m"):
            _require(getattr(self, name) > 0.0, name, getattr(self, name), "must be finite and > 0")
        h, count = self.grouser_height_m, self.grouser_count
        _require(0.0 <= h <= 0.5 * self.radius_m, "grouser_height_m", h,
                 f"must be in [0, radius_m / 2 = {0.5 * self.radius_m!r}]")
        if isinstance(count, (bool, np.bool_)) or not isinstance(count, numbers.Integral) or count < 0:
            raise ValueError(f"grouser_count={count!r} is invalid: must be an int >= 0")
        object.__setattr__(self, "grouser_count", int(count))
        if h > 0.0 and count == 0:
            raise ValueError(f"grouser_count={count!r} is invalid: must be >= 1 when "
                             f"grouser_height_m={h!r} > 0")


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
    # Table 1 with slip-sinkage (Ding et al. 2011, J. Terramechanics 48(1):27-45, n = n0 + n1 s).
    # Their smooth wheel on lunar simulant sank from about 5 to 17.5 mm between s = 0 and 0.6
    # under 80 N (Fig. 9, as digitised in roverdevkit's validation data): 3.5x. Our 0.09 m
    # wheel already sinks 28 mm at rest, so it can sink at most 3.2x before the rim is buried;
    # n1 = 0.7 gives 2.5x at s = 0.6 and 1.6x at s = 0.3 under 85.8 N (tested). Off in the
    # paper's preset; a wheel that spins on this soil digs itself in.
    "ishigami_lunar_simulant_slip_sinkage": SoilParameters(
        cohesion_pa=800.0, friction_angle_rad=37.2 * _DEG, k_c=1.37e3, k_phi=8.14e5, n=1.0,
        a0=0.40, a1=0.15, k_x_m=0.018, k_y_m=0.019, density_kg_m3=1600.0, sinkage_ratio=0.0,
        n1=0.7,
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
