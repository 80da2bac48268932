"""Physical bounds: soil fields outside SOIL_BOUNDS (or a plate pressure above
MAX_PLATE_PRESSURE_PA), a non-positive static_sinkage tolerance and an impossible gravity are
ValueErrors naming field and value; the default soil_ranges do not reject a valid soil that is
not randomized; soils at the corners of the bounds do not throw the rover."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rover_env.action_scaling import DEFAULT_MAX_WHEEL_SPEED_RAD_S
from rover_env.envs.slope_traverse import DEFAULT_SOIL_RANGES, RoverSlopeTraverseEnv
from rover_env.rover import WHEEL_RADIUS_M, WHEEL_WIDTH_M
from rover_env.sim import SimConfig, max_stable_physics_dt_s
from rover_env.terramechanics import (
    SOIL_PRESETS,
    WheelGeometry,
    contact_forces,
    contact_forces_numpy,
    static_sinkage,
)
from rover_env.terramechanics.forces import MAX_GRAVITY_M_S2
from rover_env.terramechanics.soil import MAX_PLATE_PRESSURE_PA, SOIL_BOUNDS

TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]
WHEEL = WheelGeometry(radius_m=0.09, width_m=0.11)

pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")


def _plate_pressure(soil) -> float:
    return (soil.k_c / 0.1 + soil.k_phi) * 0.01 ** soil.n


@pytest.mark.parametrize("name", sorted(SOIL_PRESETS))
def test_presets_and_their_default_randomization_lie_inside_the_bounds(name):
    soil = SOIL_PRESETS[name]
    for field, (low, high) in SOIL_BOUNDS.items():
        assert low <= getattr(soil, field) <= high, field
    assert _plate_pressure(soil) <= MAX_PLATE_PRESSURE_PA
    for end in (0, 1):  # the env's default factors keep every preset valid
        dataclasses.replace(soil, **{k: getattr(soil, k) * r[end]
                                     for k, r in DEFAULT_SOIL_RANGES.items()})


@pytest.mark.parametrize(("field", "value"), [
    ("cohesion_pa", 8e6),           # the issue: throws the rover at 14 m/s
    ("cohesion_pa", 1.0001e5),
    ("density_kg_m3", 1.6e7),       # the issue: 25 m/s
    ("density_kg_m3", 3001.0),
    ("density_kg_m3", 19.0),
    ("friction_angle_rad", math.radians(56.0)),
    ("k_c", 2e6),
    ("k_phi", 2e8),
    ("n", 2.5),
    ("n", 0.04),
    ("k_x_m", 5e-4),
    ("k_y_m", 0.3),
])
def test_soil_outside_physical_range_names_field_and_value(field, value):
    with pytest.raises(ValueError, match=f"{field}=") as err:
        dataclasses.replace(TABLE1, **{field: value})
    assert repr(value) in str(err.value) and "physical range" in str(err.value)


def test_rock_like_modulus_combination_is_rejected_through_the_plate_pressure():
    # k_phi = 1e8 and n = 0.05 are each in range; together they give 79 MPa at 1 cm (rock)
    with pytest.raises(ValueError, match=r"k_phi=100000000.0 is invalid: the plate pressure"):
        dataclasses.replace(TABLE1, k_phi=1e8, n=0.05)
    k_phi = MAX_PLATE_PRESSURE_PA / 0.01 ** 0.05 - TABLE1.k_c / 0.1
    dataclasses.replace(TABLE1, k_phi=k_phi * (1 - 1e-9), n=0.05)  # just inside
    with pytest.raises(ValueError, match="plate pressure"):
        dataclasses.replace(TABLE1, k_phi=k_phi * (1 + 1e-9), n=0.05)


# The worst corners of the bounds found by a sweep (n, c, phi, K, density at their ends, the
# plate pressure at its limit). Their vertical stiffness under a wheel (6e5-1e7 N/m) needs
# physics steps of 0.4-2.5 ms for a stable explicit soil force: at the default 1/120 s they are
# refused, naming the soil and the step they need; at that step they never throw the rover the
# way the soils outside the bounds did (14-114 m/s; at 1/120 s these corners reached 22 m/s).
def _corner_soil(n, cohesion_pa, k_x_m):
    return dataclasses.replace(
        TABLE1, n=n, cohesion_pa=cohesion_pa, friction_angle_rad=SOIL_BOUNDS["friction_angle_rad"][1],
        k_x_m=k_x_m, k_y_m=k_x_m, density_kg_m3=3000.0, k_c=0.0,
        k_phi=min(MAX_PLATE_PRESSURE_PA / 0.01 ** n, SOIL_BOUNDS["k_phi"][1]) * (1 - 1e-12))


@pytest.mark.parametrize(("n", "cohesion_pa", "k_x_m", "slope_deg", "mode"), [
    (0.5, 1e5, 1e-3, 0.0, "random"),
    (0.05, 0.0, 1e-3, 0.0, "forward"),
    (0.13, 1e5, 1e-3, 59.0, "random"),
    (2.0, 1e5, 0.2, 30.0, "forward"),
])
def test_corner_soils_do_not_throw_the_rover(n, cohesion_pa, k_x_m, slope_deg, mode):
    soil = _corner_soil(n, cohesion_pa, k_x_m)
    limit_s = max_stable_physics_dt_s(soil, WheelGeometry(WHEEL_RADIUS_M, WHEEL_WIDTH_M))
    dt = 0.1 / math.ceil(0.1 / min(limit_s, 1 / 120))  # the largest step <= both dividing 0.1 s
    if limit_s < 1 / 120:
        with pytest.raises(ValueError, match=r"soil=.* too stiff for physics_dt_s=0.00833333"):
            RoverSlopeTraverseEnv(soil=soil, slope_deg=slope_deg)
    rng = np.random.default_rng(0)
    e = RoverSlopeTraverseEnv(soil=soil, slope_deg=slope_deg, physics_dt_s=dt)
    try:
        e.reset(seed=0)
        rim_speed = DEFAULT_MAX_WHEEL_SPEED_RAD_S * WHEEL_RADIUS_M
        for k in range(1, 41):
            if mode == "random":
                action = rng.uniform(-1.0, 1.0, 8).astype(np.float32)
            else:
                action = np.r_[np.zeros(4), np.ones(4)].astype(np.float32)
            _, _, terminated, truncated, info = e.step(action)
            t = k * e.config.task.control_period_s
            # the speed of a body that fell freely along the slope, plus the wheels' rim speed
            bound = 9.81 * math.sin(math.radians(slope_deg)) * t + rim_speed
            assert info["speed_m_s"] <= bound + 6.0, (k, info["speed_m_s"])
            if terminated or truncated:
                break
    finally:
        e.close()


def test_the_stable_step_bound_of_the_presets_and_the_ranges():
    """Every preset the rover can stand on allows the default step, with the randomized
    ranges' stiffest corner too; the bound shrinks as the soil stiffens and as 1/sqrt(mass)."""
    wheel = WheelGeometry(WHEEL_RADIUS_M, WHEEL_WIDTH_M)
    for name in ("ishigami_lunar_simulant", "dry_sand_lll", "lete_sand", "sandy_loam",
                 "clayey_soil", "lunar_nominal"):
        assert max_stable_physics_dt_s(SOIL_PRESETS[name], wheel) > 1.2 / 120, name
    stiff = dataclasses.replace(TABLE1, k_phi=1.5 * TABLE1.k_phi, k_c=1.5 * TABLE1.k_c)
    assert max_stable_physics_dt_s(stiff, wheel) < max_stable_physics_dt_s(TABLE1, wheel)
    assert math.isclose(max_stable_physics_dt_s(TABLE1, wheel, mass_kg=4.0),
                        2 * max_stable_physics_dt_s(TABLE1, wheel), rel_tol=1e-9)
    RoverSlopeTraverseEnv(randomize=True).close()  # the ranges' corners pass at 1/120 s
    with pytest.raises(ValueError, match=r"soil_ranges=.* too stiff"):
        RoverSlopeTraverseEnv(randomize=True, soil_ranges={"k_c": (1.0, 100.0),
                                                           "k_phi": (1.0, 100.0)})


@pytest.mark.parametrize("tolerance", [0.0, -1e-9, float("nan"), float("inf")])
def test_static_sinkage_tolerance_must_be_finite_and_positive(tolerance):
    with pytest.raises(ValueError, match=r"tolerance_m=.* is invalid: must be (finite|> 0)"):
        static_sinkage(TABLE1, WHEEL, 85.8, tolerance_m=tolerance)


@pytest.mark.parametrize("gravity", [float("nan"), 0.0, -9.81, float("inf"), 30.01, 1e3, True,
                                     "9.81"])
@pytest.mark.parametrize("function", [contact_forces, contact_forces_numpy])
def test_contact_forces_gravity_must_be_physical(function, gravity):
    with pytest.raises(ValueError, match="gravity_m_s2=") as err:
        function(TABLE1, WHEEL, 0.02, 0.2, 0.1, gravity)
    assert repr(gravity) in str(err.value)


def test_gravity_bound_accepts_every_planet():
    for g in (1.62, 3.71, 9.81, np.float32(24.79), MAX_GRAVITY_M_S2):
        f = contact_forces(TABLE1, WHEEL, 0.02, 0.2, 0.1, g)
        assert math.isfinite(float(f.side_force_n))
    with pytest.raises(ValueError, match="gravity_m_s2=nan"):
        static_sinkage(TABLE1, WHEEL, 85.8, gravity_m_s2=float("nan"))


def test_sim_config_gravity_upper_bound():
    assert SimConfig(gravity_m_s2=24.79).gravity_m_s2 == 24.79
    # the same bound, and message, as the terramechanics functions'
    with pytest.raises(ValueError, match=r"gravity_m_s2=30.5 is invalid: must be in \(0, 30\] m/s\^2"):
        SimConfig(gravity_m_s2=30.5)
    with pytest.raises(ValueError, match=r"gravity_m_s2=30.5 is invalid: must be in \(0, 30\] m/s\^2"):
        contact_forces(TABLE1, WHEEL, 0.02, 0.2, 0.1, 30.5)


def test_default_soil_ranges_checked_only_when_randomizing():
    """A valid soil near a physical bound: the default factors (friction x1.1) would leave the
    bounds, which matters only when they are applied."""
    soil = dataclasses.replace(TABLE1, friction_angle_rad=math.radians(52.0))
    e = RoverSlopeTraverseEnv(soil=soil)  # randomize=False: the defaults are never applied
    try:
        e.reset(seed=0)
        e.step(np.zeros(8, dtype=np.float32))
    finally:
        e.close()
    with pytest.raises(ValueError, match=r"soil_ranges=.* is invalid: friction_angle_rad="):
        RoverSlopeTraverseEnv(soil=soil, randomize=True)
    # ranges the caller passes are checked either way
    with pytest.raises(ValueError, match=r"soil_ranges=.* is invalid: cohesion_pa="):
        RoverSlopeTraverseEnv(soil_ranges={"cohesion_pa": (1.0, 200.0)})
