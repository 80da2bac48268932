"""The action <-> command mapping shared by the env and the agents."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rover_env.action_scaling import PAPER_WHEEL_SPEED_RAD_S, ActionScaling
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv


def test_zero_action_is_straight_at_nominal_speed_and_the_ends_are_reachable():
    s = ActionScaling()
    steer, wheels = s.commands(np.zeros(8))
    assert np.all(steer == 0.0)
    np.testing.assert_allclose(wheels, PAPER_WHEEL_SPEED_RAD_S)
    steer, wheels = s.commands(np.array([1, -1, 0.5, 0, 1, -1, 0.5, -0.5]))
    np.testing.assert_allclose(steer, np.radians([45, -45, 22.5, 0]))
    nom, top = PAPER_WHEEL_SPEED_RAD_S, 2.5
    np.testing.assert_allclose(wheels, [top, -top, nom + 0.5 * (top - nom), nom - 0.5 * (top + nom)])
    # out-of-range actions are clipped
    np.testing.assert_allclose(s.wheel_speed_rad_s([3.0, -7.0]), [top, -top])


def test_inverse_and_monotone():
    s = ActionScaling(max_steering_deg=30.0, max_wheel_speed_rad_s=2.0,
                      nominal_wheel_speed_rad_s=0.5)
    w = np.linspace(-2.0, 2.0, 41)
    np.testing.assert_allclose(s.wheel_speed_rad_s(s.wheel_action(w)), w, atol=1e-12)
    a = np.linspace(-1, 1, 201)
    assert np.all(np.diff(s.wheel_speed_rad_s(a)) > 0)
    np.testing.assert_allclose(s.steering_rad(s.steering_action(np.radians([-30, 0, 10]))),
                               np.radians([-30, 0, 10]), atol=1e-12)
    act = s.action(np.radians([10, 10, -5, -5]), 0.5)
    assert act.dtype == np.float32 and act.shape == (8,)
    np.testing.assert_allclose(act[4:], 0.0)


@pytest.mark.parametrize("kwargs, field", [
    ({"max_steering_deg": 0.0}, "max_steering_deg"),
    ({"max_wheel_speed_rad_s": -1.0}, "max_wheel_speed_rad_s"),
    ({"nominal_wheel_speed_rad_s": 2.5}, "nominal_wheel_speed_rad_s"),
    ({"nominal_wheel_speed_rad_s": float("nan")}, "nominal_wheel_speed_rad_s"),
])
def test_bad_scaling_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ActionScaling(**kwargs)


def test_from_env_and_env_arguments():
    env = RoverSlopeTraverseEnv(max_steering_deg=30.0, nominal_wheel_speed_rad_s=1.0)
    try:
        s = ActionScaling.from_env(env)
        assert s == ActionScaling(30.0, 2.5, 1.0)
        assert s.max_steering_rad == pytest.approx(math.radians(30.0))
    finally:
        env.close()
    with pytest.raises(ValueError, match="nominal_wheel_speed_rad_s"):
        RoverSlopeTraverseEnv(nominal_wheel_speed_rad_s=3.0)
    with pytest.raises(ValueError, match="action_scaling"):
        ActionScaling.from_env(object())


def test_counts_come_from_the_rover_spec():
    from rover_env.rovers import DEFAULT_ROVER

    scaling = ActionScaling()
    assert (scaling.n_steered, scaling.n_wheels) == (DEFAULT_ROVER.n_steered,
                                                     DEFAULT_ROVER.n_wheels)
    assert scaling.action_dim == 8
    # a rover steering two of six wheels: 2 steering actions, then 6 wheel actions
    six = ActionScaling(n_steered=2, n_wheels=6)
    action = six.action(np.radians(10.0), six.nominal_wheel_speed_rad_s)
    assert action.shape == (8,)
    steer, wheels = six.commands(action)
    assert steer.shape == (2,) and wheels.shape == (6,)
    np.testing.assert_allclose(steer, np.radians(10.0), rtol=1e-6)
    for kwargs, message in (({"n_wheels": 0}, "n_wheels=0"), ({"n_steered": 1.0}, "n_steered=1.0"),
                            ({"n_steered": -1}, "n_steered=-1")):
        with pytest.raises(ValueError, match=message):
            ActionScaling(**kwargs)
