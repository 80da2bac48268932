"""Soil and wheel parameters (SI units) and the named soil presets.

Every parameter set is a frozen dataclass validated in ``__post_init__``: a bad value raises
``ValueError`` naming the field and the value, so that nothing downstream produces a NaN. The soil
fields must also lie in the physical ranges of :data:`SOIL_BOUNDS` (measured soils, with their
sources): a cohesion of 8 MPa or a density of 1.6e7 kg/m^3 is a number, not a soil, and the wheel
model turns it into forces that throw the rover at tens of m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..validation import finite, invalid, is_int

__all__ = ["SoilParameters", "WheelGeometry", "SOIL_PRESETS", "SOIL_BOUNDS",
           "MAX_PLATE_PRESSURE_PA"]


def _as_float(obj, name: str) -> float:
    """The field ``name`` of a frozen dataclass as a finite Python float (numpy scalars
    accepted), stored back."""
    value = finite(name, getattr(obj, name))
    object.__setattr__(obj, name, value)
    return value


def _require(condition: bool, name: str, value: float, rule: str) -> None:
    if not condition:
        raise invalid(name, value, rule)


_DEG = math.pi / 180.0

#: Physical range [low, high] of the measured soil fields (SI units, as the fields), each a
#: margin around the soils measured for vehicle mobility. Sources: Wong, *Theory of Ground
#: Vehicles* (4th ed., 2008), Table 2.3 (Bekker's and Wong's pressure-sinkage and shear values,
#: 20+ terrains from snow and muskeg to heavy clay) and Sec. 2.4 (the shear modulus K); Bekker,
#: *Introduction to Terrain-Vehicle Systems* (1969); Carrier, Olhoeft & Mendell, "Physical
#: properties of the lunar surface", Lunar Sourcebook ch. 9 (1991); Ishigami et al. Table 1.
#: The units of k_c and k_phi depend on n, so the moduli are bounded once more through the
#: pressure they give, :data:`MAX_PLATE_PRESSURE_PA`.
SOIL_BOUNDS: dict[str, tuple[float, float]] = {
    # Wong's Table 2.3 spans 0.17 kPa (lunar soil) to 68.95 kPa (heavy and lean clay, WES);
    # stiff clays reach ~100 kPa undrained. Above that the ground is not loose soil.
    "cohesion_pa": (0.0, 1.0e5),
    # Table 2.3: 6 deg (heavy clay, 40% moisture) to 38 deg (sandy loam); dense lunar regolith
    # to ~50 deg (Lunar Sourcebook), dense angular gravels ~50-55 deg. The lower end stays open
    # (> 0): tan(phi) = 0 is a frictionless material. Upper: 55 deg.
    "friction_angle_rad": (0.0, 55.0 * _DEG),
    # k_c [N/m^(n+1)]: Table 2.3 spans 0.06e3 (Grenville loam) to 102e3 (LETE sand): <= 1e6.
    "k_c": (0.0, 1.0e6),
    # k_phi [N/m^(n+2)]: Table 2.3 spans 43e3 (wet sandy loam) to 5880e3 (Grenville loam):
    # <= 1e8 (17 x the largest; a soil stiffer than that barely lets the wheel sink).
    "k_phi": (0.0, 1.0e8),
    # Table 2.3: 0.11 (heavy clay) to 1.6 (snow).
    "n": (0.05, 2.0),
    # Janosi K: Wong Sec. 2.4 gives ~0.6 cm for clay at maximum compaction, 1 cm for firm sand,
    # 2.5 cm for loose sand, 2.5-5 cm for fresh snow and larger values for muskeg; Ishigami
    # Table 1 1.4-2.3 cm. 1 mm (a sixth of the clay value) to 0.2 m.
    "k_x_m": (1.0e-3, 0.2),
    "k_y_m": (1.0e-3, 0.2),
    # Bulk density: fresh snow from ~50 kg/m^3, dry mineral soils 1100-2200, lunar regolith
    # 1500-1900 (Lunar Sourcebook). A bulk density cannot exceed the density of the grains
    # (2650 for quartz, ~3100 for lunar basalt): 20 to 3000 kg/m^3.
    "density_kg_m3": (20.0, 3000.0),
}

#: Largest Bekker plate pressure ``(k_c / 0.1 m + k_phi) (0.01 m)^n`` [Pa]: what the soil
#: pushes back with under a 10 cm wide plate sunk by 1 cm (the bevameter test the moduli come
#: from). The stiffest soil of Wong's Table 2.3, heavy clay (WES, 25% moisture), gives 0.92 MPa;
#: the sandy soils 10-200 kPa. Twice heavy clay is the limit: beyond it the "soil" is rock-like
#: (n = 0.05 with k_phi = 1e8 gives 79 MPa and throws the rover at 70-100 m/s).
MAX_PLATE_PRESSURE_PA = 2.0e6
_PLATE_WIDTH_M, _PLATE_SINKAGE_M = 0.1, 0.01

_UNITS = {"cohesion_pa": " Pa", "k_c": " N/m^(n+1)", "k_phi": " N/m^(n+2)", "k_x_m": " m",
          "k_y_m": " m", "density_kg_m3": " kg/m^3"}


def _check_bounds(obj) -> None:
    for name, (low, high) in SOIL_BOUNDS.items():
        value = getattr(obj, name)
        if name == "friction_angle_rad":
            _require(low < value <= high, name, value,
                     f"must be in (0, {math.degrees(high):g}] deg (physical range, SOIL_BOUNDS)")
        else:
            _require(low <= value <= high, name, value,
                     f"must be in [{low:g}, {high:g}]{_UNITS.get(name, '')} (physical range, "
                     "SOIL_BOUNDS)")
    pressure = (obj.k_c / _PLATE_WIDTH_M + obj.k_phi) * _PLATE_SINKAGE_M ** obj.n
    _require(pressure <= MAX_PLATE_PRESSURE_PA, "k_phi", obj.k_phi,
             f"the plate pressure (k_c / 0.1 m + k_phi) (0.01 m)^n = {pressure:.4g} Pa must be <= "
             f"{MAX_PLATE_PRESSURE_PA:g} Pa (k_c={obj.k_c!r}, n={obj.n!r}; MAX_PLATE_PRESSURE_PA)")


@dataclass(frozen=True)
class SoilParameters:
    """Terramechanics parameters of one soil (Bekker pressure-sinkage, Janosi shear, Wong-Reece
    stress distribution, Hegedus bulldozing).

    The ranges below are :data:`SOIL_BOUNDS` (physical, with their sources).

    Attributes:
        cohesion_pa: cohesion c [Pa], in [0, 1e5].
        friction_angle_rad: internal friction angle phi [rad], in (0, 55] deg.
        k_c: cohesive modulus of deformation [N/m^(n+1)], in [0, 1e6].
        k_phi: frictional modulus of deformation [N/m^(n+2)], in [0, 1e8] (k_c + k_phi > 0;
            the plate pressure ``(k_c / 0.1 m + k_phi) (0.01 m)^n`` <= 2 MPa).
        n: sinkage exponent [-], in [0.05, 2].
        a0, a1: angle of maximum normal stress theta_m = (a0 + a1 s) theta_f [-]; a0 in (0, 1),
            a1 in [0, 1).
        k_x_m, k_y_m: Janosi shear deformation moduli, longitudinal and lateral [m], in
            [1e-3, 0.2].
        density_kg_m3: bulk density rho [kg/m^3], in [20, 3000]; enters the bulldozing term as
            rho*g.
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
            _as_float(self, f.name)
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
        _check_bounds(self)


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
            _as_float(self, name)
        for name in ("radius_m", "width_m"):
            _require(getattr(self, name) > 0.0, name, getattr(self, name), "must be > 0")
        h, count = self.grouser_height_m, self.grouser_count
        _require(0.0 <= h <= 0.5 * self.radius_m, "grouser_height_m", h,
                 f"must be in [0, radius_m / 2 = {0.5 * self.radius_m!r}]")
        if not is_int(count) or count < 0:
            raise invalid("grouser_count", count, "must be an int >= 0")
        object.__setattr__(self, "grouser_count", int(count))
        if h > 0.0 and count == 0:
            raise ValueError(f"grouser_count={count!r} is invalid: must be >= 1 when "
                             f"grouser_height_m={h!r} > 0")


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
    # The sand of the CMU K10 single-wheel trials, calibrated on the smooth wheel's trials of
    # 0-75 deg slip angle with the "calibrated_cmu" contact model (CONTACT_MODELS), values to 4
    # digits: `python -m train.studies.single_wheel --preset` prints them
    # (docs/experiments/single_wheel_data.md). Density 1330 kg/m^3 and the friction angle's
    # window (29 +- 5 deg) are the trials' measured values; k_c = 0 (one wheel width).
    "cmu_sand_calibrated": SoilParameters(
        cohesion_pa=212.2, friction_angle_rad=0.5934, k_c=0.0, k_phi=2.567e7, n=1.5,
        a0=0.4959, a1=0.03344, k_x_m=0.01265, k_y_m=0.01277, density_kg_m3=1330.0,
        sinkage_ratio=0.0, n1=0.07201,
    ),
    # Lunar soil, nominal values as copied from Wong / Bekker. K about 0.018 m. Density
    # 1600 kg/m^3 assumed (Apollo bulk densities are 1500-1700 kg/m^3).
    "lunar_nominal": SoilParameters(
        cohesion_pa=170.0, friction_angle_rad=35.0 * _DEG, k_c=1.4e3, k_phi=820e3, n=1.0,
        a0=0.40, a1=0.15, k_x_m=0.018, k_y_m=0.018, density_kg_m3=1600.0,
    ),
}
