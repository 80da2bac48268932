"""Each rule in one place (issue 18): the shared validators, the constants of rover_env.units and
the cross-field checks of EnvConfig that used to fail only at reset()."""

from __future__ import annotations

import dataclasses
import math
import re
from unittest import mock

import numpy as np
import pytest

from rover_env import action_scaling, config, sim, units
from rover_env.action_scaling import ActionScaling
from rover_env.config import EnvConfig
from rover_env.sensing import SensorNoise
from rover_env.sim import SimConfig, physics_steps_per_period
from rover_env.terramechanics import SOIL_PRESETS
from rover_env.undulating_terrain import MAX_UNDULATION_DEG, UndulatingSlopeTerrain
from rover_env.validation import bounded, finite, is_int, non_negative, pair, positive

TABLE1 = SOIL_PRESETS["ishigami_lunar_simulant"]


# ---------------------------------------------------------------------- validators
@pytest.mark.parametrize("value", [3, 3.5, np.int64(3), np.int8(3), np.float32(3.5),
                                   np.float64(3.5)])
def test_finite_accepts_python_and_numpy_reals_as_float(value):
    out = finite("x", value)
    assert type(out) is float and out == float(value)


@pytest.mark.parametrize("value, rule", [
    (True, "must be a real number"), (np.bool_(False), "must be a real number"),
    (1 + 0j, "must be a real number"), ("1.0", "must be a real number"),
    (None, "must be a real number"), (np.array([1.0]), "must be a real number"),
    (math.nan, "must be finite"), (-math.inf, "must be finite"),
    (np.float32("inf"), "must be finite"),
])
def test_finite_rejects_with_the_common_message(value, rule):
    with pytest.raises(ValueError) as err:
        finite("x", value)
    assert str(err.value) == f"x={value!r} is invalid: {rule}"


def test_ranges_and_pairs():
    assert positive("x", 1e-300) == 1e-300
    with pytest.raises(ValueError, match=r"^x=0 is invalid: must be > 0$"):
        positive("x", 0)
    assert non_negative("x", 0) == 0.0
    with pytest.raises(ValueError, match=r"^x=-1 is invalid: must be >= 0$"):
        non_negative("x", -1)
    assert bounded("x", 45, 0.0, 45.0, " m", low_open=True) == 45.0
    with pytest.raises(ValueError, match=r"^x=0.0 is invalid: must be in \(0, 45\] m$"):
        bounded("x", 0.0, 0.0, 45.0, " m", low_open=True)
    with pytest.raises(ValueError, match=r"^x=30.0 is invalid: must be in \[0, 30\) deg$"):
        bounded("x", 30.0, 0.0, 30.0, " deg", high_open=True)
    assert pair("p", (np.float32(1), 2)) == (1.0, 2.0)
    with pytest.raises(ValueError, match=r"^p=\(2, 1\) is invalid: low must be <= high$"):
        pair("p", (2, 1))
    with pytest.raises(ValueError, match="must be a pair"):
        pair("p", 1.0)
    assert is_int(np.int32(3)) and is_int(3)
    assert not (is_int(True) or is_int(3.0) or is_int(np.bool_(True)))


@pytest.mark.parametrize("build", [
    lambda v: SimConfig(relaxation_length_m=v),
    lambda v: ActionScaling(max_steering_deg=v),
    lambda v: SensorNoise(gravity_std=v),
    lambda v: EnvConfig.from_kwargs(goal_distance_m=v),
    lambda v: dataclasses.replace(TABLE1, k_c=v),
])
def test_every_argument_check_takes_the_same_numbers(build):
    """The same types are accepted (NumPy scalars included) and rejected everywhere."""
    for ok in (np.float32(0.5), np.int64(1), 1):
        build(ok)
    for bad in (True, "0.5", 0.5 + 0j, math.nan):
        with pytest.raises(ValueError, match=re.escape(f"={bad!r} is invalid: must be ")):
            build(bad)


# ---------------------------------------------------------------------- units
def test_units_and_their_old_names():
    from agents import best_fixed, fixed

    assert units.PAPER_WHEEL_SPEED_RAD_S == 12.0 * 2.0 * math.pi / 60.0  # bit for bit
    assert units.rpm_to_rad_s(units.PAPER_WHEEL_RPM) == units.PAPER_WHEEL_SPEED_RAD_S
    assert units.rad_s_to_rpm(units.PAPER_WHEEL_SPEED_RAD_S) == pytest.approx(12.0, abs=1e-12)
    assert action_scaling.PAPER_WHEEL_SPEED_RAD_S is units.PAPER_WHEEL_SPEED_RAD_S
    assert action_scaling.DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S == units.PAPER_WHEEL_SPEED_RAD_S
    assert fixed.PAPER_WHEEL_RPM == 12.0
    assert best_fixed.ENV_MAX_WHEEL_RPM == pytest.approx(2.5 * 60 / (2 * math.pi), rel=1e-15)
    assert config.MIN_PHYSICS_DT_S is sim.MIN_PHYSICS_DT_S
    assert SimConfig().gravity_m_s2 == units.EARTH_GRAVITY_M_S2 == 9.81
    from rover_env.terramechanics import forces

    assert forces.STANDARD_GRAVITY_M_S2 == units.STANDARD_GRAVITY_M_S2 == 9.80665
    assert forces.MAX_GRAVITY_M_S2 == units.MAX_GRAVITY_M_S2


# ---------------------------------------------------------------------- physics step
def test_physics_step_bounds_live_with_simconfig():
    for dt in (1e-5, 0.025):
        with pytest.raises(ValueError, match="physics_dt_s="):
            SimConfig(physics_dt_s=dt)
        # the env's error names its own argument, not the nested sim_config
        with pytest.raises(ValueError, match=f"^physics_dt_s={dt!r} is invalid"):
            EnvConfig.from_kwargs(physics_dt_s=dt, control_period_s=0.1)
    assert SimConfig(physics_dt_s=sim.MAX_PHYSICS_DT_S).physics_dt_s == 0.02
    assert type(SimConfig(physics_dt_s=np.float32(0.005)).physics_dt_s) is float


def test_physics_steps_per_period():
    assert physics_steps_per_period(0.1, 1 / 240) == 24
    assert physics_steps_per_period(np.float32(0.1), np.float32(0.005)) == 20
    fine = EnvConfig.from_kwargs(control_period_s=0.05, physics_dt_s=1 / 480)
    assert fine.physics_steps_per_control == 24
    with pytest.raises(ValueError, match=r"^control_period_s=0.105 is invalid: must be an "
                                         r"integer multiple of physics_dt_s=0.01$"):
        EnvConfig.from_kwargs(control_period_s=0.105, physics_dt_s=0.01)
    with pytest.raises(ValueError, match="period_s=0.001 is invalid"):
        physics_steps_per_period(0.001, 0.01)


# ---------------------------------------------------------------------- action scaling
def test_actuator_limits_live_with_action_scaling():
    with pytest.raises(ValueError, match=r"max_steering_deg=91.0 is invalid: must be in "
                                         r"\(0, 90\] deg \(the steering joint limit\)"):
        ActionScaling(max_steering_deg=91.0)
    with pytest.raises(ValueError, match=r"max_wheel_speed_rad_s=3.5 is invalid: must be in "
                                         r"\(0, 3\] rad/s \(the motor limit\)"):
        ActionScaling(max_wheel_speed_rad_s=3.5)
    for kwargs in ({"max_steering_deg": 91.0}, {"max_wheel_speed_rad_s": 3.5}):
        with pytest.raises(ValueError, match=f"^{next(iter(kwargs))}="):
            EnvConfig.from_kwargs(**kwargs)


def test_the_rover_section_builds_its_action_scaling_once():
    with mock.patch.object(config, "ActionScaling", wraps=ActionScaling) as spy:
        cfg = EnvConfig.from_kwargs(max_steering_deg=np.float32(30.0),
                                    nominal_wheel_speed_rad_s=1)
        assert spy.call_count == 1
        assert cfg.rover.action_scaling == ActionScaling(30.0, 2.5, 1.0)
        assert spy.call_count == 1
    rover = cfg.rover
    assert type(rover.max_steering_deg) is float and rover.nominal_wheel_speed_rad_s == 1.0


# ---------------------------------------------------------------------- undulation
def test_one_undulation_limit():
    rough = EnvConfig.from_kwargs(slope_deg=5.0, slope_undulation_deg=29.95)
    assert rough.terrain.slope_undulation_deg == 29.95
    UndulatingSlopeTerrain(math.radians(5.0), math.radians(29.95))
    for deg in (MAX_UNDULATION_DEG, 30.5):
        with pytest.raises(ValueError, match=r"slope_undulation_deg=.* must be in \[0, 30\) deg"):
            EnvConfig.from_kwargs(slope_deg=5.0, slope_undulation_deg=deg)
        with pytest.raises(ValueError, match="undulation_rad"):
            UndulatingSlopeTerrain(math.radians(5.0), math.radians(deg))


def test_slope_plus_undulation_is_checked_at_construction():
    with pytest.raises(ValueError, match=r"^slope_undulation_deg=15 is invalid: slope_deg \+ "
                                         r"slope_undulation_deg = 50 \+ 15 deg must be < 60 deg"):
        EnvConfig.from_kwargs(slope_deg=50.0, slope_undulation_deg=15)
    # randomizing: the top of the slope range is the steepest slope an episode gets
    with pytest.raises(ValueError, match=r"slope_deg_range\[1\] \+ slope_undulation_deg = 50"):
        EnvConfig.from_kwargs(randomize=True, slope_deg_range=(5.0, 50.0),
                              slope_undulation_deg=15.0)
    # ... and slope_deg is not used then
    EnvConfig.from_kwargs(randomize=True, slope_deg=50.0, slope_deg_range=(5.0, 20.0),
                          slope_undulation_deg=15.0)
    # without randomizing the range is not used
    EnvConfig.from_kwargs(slope_deg=10.0, slope_deg_range=(5.0, 50.0),
                          slope_undulation_deg=15.0)
    EnvConfig.from_kwargs(slope_deg=44.9, slope_undulation_deg=15.0)
    # randomize without a range draws slope_deg
    with pytest.raises(ValueError, match=r"slope_deg \+ slope_undulation_deg"):
        EnvConfig.from_kwargs(randomize=True, slope_deg=50.0, slope_deg_range=None,
                              slope_undulation_deg=15.0)


# ---------------------------------------------------------------------- bearing
def test_bearing_check_uses_the_configured_gravity():
    """A soft soil (Table 1 at 15% of its moduli) carries the rover on Mars, not on Earth."""
    soft = dataclasses.replace(TABLE1, k_c=0.15 * TABLE1.k_c, k_phi=0.15 * TABLE1.k_phi)
    cfg = EnvConfig.from_kwargs(soil=soft, sim_config={"gravity_m_s2": 3.71})
    assert cfg.sim.gravity_m_s2 == 3.71
    with pytest.raises(ValueError, match="soil=.* is invalid: the soil cannot carry the rover"):
        EnvConfig.from_kwargs(soil=soft)
    with pytest.raises(ValueError, match="the soil cannot carry the rover"):
        EnvConfig.from_kwargs(soil=soft, sim_config=SimConfig(gravity_m_s2=9.81))
