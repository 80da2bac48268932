"""The contact model's options beyond the paper (rover_env/terramechanics/contact_model.py):
off by default, the same on both kernels, each with the sign and the regime it is built for, and
reachable from gym.make."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from rover_env import ENV_ID
from rover_env.terramechanics import (
    CONTACT_MODELS,
    PAPER_MODEL,
    SOIL_PRESETS,
    ContactModel,
    WheelGeometry,
    contact_forces,
    contact_forces_numpy,
    static_sinkage,
)
from rover_env.terramechanics.forces import HAVE_NUMBA

SOIL = SOIL_PRESETS["ishigami_lunar_simulant"]
WHEEL = WheelGeometry(radius_m=0.09, width_m=0.1)
EVERY_OPTION = CONTACT_MODELS["calibrated_cmu"]


def _inputs(seed: int, n: int = 400):
    rng = np.random.default_rng(seed)
    return (rng.uniform(0.001, 0.05, n), rng.uniform(-1.0, 1.0, n),
            rng.uniform(-math.pi / 2, math.pi / 2, n))


@pytest.mark.parametrize("model", [
    PAPER_MODEL, EVERY_OPTION, ContactModel(shear_direction="resultant"),
    ContactModel(side_face="full"), ContactModel(skid_bulldozing=1.5, skid_sinkage=0.4),
    ContactModel(lateral_displacement="slip_velocity", side_face_scaling="sin_beta"),
], ids=["paper", "every", "resultant", "full_face", "skid", "lateral"])
@pytest.mark.skipif(not HAVE_NUMBA, reason="without numba both paths are the numpy kernel")
def test_compiled_and_numpy_kernels_agree_with_every_option(model):
    z, s, beta = _inputs(0)
    fast = contact_forces(SOIL, WHEEL, z, s, beta, model=model)
    ref = contact_forces_numpy(SOIL, WHEEL, z, s, beta, model=model)
    for name in fast._fields:
        np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), rtol=1e-9,
                                   atol=1e-9, err_msg=name)


#: contact_forces of the code before the contact model existed (the slip-sinkage preset, a
#: grouser wheel, a skidding, a driven and a slipping wheel at -30, 5 and 60 deg).
BEFORE_OPTIONS = {
    "drawbar_pull_n": [-1.2224448366950054, 3.208777905355567, 9.747842790747322],
    "side_force_n": [1.8707334320330071, -7.95776257334305, -32.698330470278236],
    "vertical_force_n": [0.3001453545617402, 39.586067365481945, 32.205222587633955],
    "resisting_torque_nm": [-0.11291147696347562, 1.5726859459164808, 2.4193835339895506],
    "entry_angle_rad": [0.33489615843937875, 0.6796738189082439, 0.9817653565786227],
    "aligning_moment_nm": [0.0208096631494692, -0.17736819729383702, -1.1367535330688663],
    "overturning_moment_nm": [0.1658308025359462, -0.659751485016896, -2.4810628387996037],
}


def test_the_paper_model_is_the_default_and_the_code_before_the_options():
    soil = SOIL_PRESETS["ishigami_lunar_simulant_slip_sinkage"]
    wheel = WheelGeometry(0.09, 0.11, grouser_height_m=0.01, grouser_count=12)
    z, s, beta = np.array([0.005, 0.02, 0.04]), np.array([-0.7, 0.1, 0.6]), np.radians(
        [-30.0, 5.0, 60.0])
    for kernel in (contact_forces, contact_forces_numpy):
        for model in (None, PAPER_MODEL):
            f = kernel(soil, wheel, z, s, beta, model=model)
            for name, expected in BEFORE_OPTIONS.items():
                np.testing.assert_allclose(getattr(f, name), expected, rtol=1e-12, atol=1e-15,
                                           err_msg=f"{kernel.__name__} {name}")


def test_slip_velocity_lateral_displacement_changes_only_skidding_wheels():
    z, s, beta = _inputs(2)
    model = ContactModel(lateral_displacement="slip_velocity")
    paper = contact_forces(SOIL, WHEEL, z, s, beta)
    new = contact_forces(SOIL, WHEEL, z, s, beta, model=model)
    driven, skid = s >= 0, (s < -0.2) & (np.abs(beta) > 0.2)
    np.testing.assert_array_equal(new.side_force_n[driven], paper.side_force_n[driven])
    # skidding, the paper's (1 - s) > 1 overstates the lateral shear: less side force
    assert np.all(np.abs(new.side_force_n[skid]) <= np.abs(paper.side_force_n[skid]) + 1e-9)


def test_resultant_shear_is_the_per_axis_law_without_a_slip_angle_and_shares_it_with_one():
    z, s = np.full(50, 0.02), np.linspace(-0.9, 0.9, 50)
    model = ContactModel(shear_direction="resultant")
    straight = contact_forces(SOIL, WHEEL, z, s, 0.0, model=model)
    paper = contact_forces(SOIL, WHEEL, z, s, 0.0)
    np.testing.assert_allclose(straight.drawbar_pull_n, paper.drawbar_pull_n, rtol=1e-9,
                               atol=1e-9)
    crab = contact_forces(SOIL, WHEEL, z, np.full(50, 0.3), np.linspace(0.05, 1.2, 50),
                          model=model)
    crab_paper = contact_forces(SOIL, WHEEL, z, np.full(50, 0.3), np.linspace(0.05, 1.2, 50))
    # sliding sideways leaves less of the shear strength for traction, and the reverse
    assert np.all(crab.drawbar_pull_n < crab_paper.drawbar_pull_n)
    assert np.all(np.abs(crab.side_force_n) < np.abs(crab_paper.side_force_n))


def test_skid_bulldozing_holds_back_a_skidding_wheel_only():
    z, s = np.full(41, 0.02), np.linspace(-1.0, 1.0, 41)
    paper = contact_forces(SOIL, WHEEL, z, s, 0.0)
    heap = contact_forces(SOIL, WHEEL, z, s, 0.0, model=ContactModel(skid_bulldozing=1.0))
    extra = paper.drawbar_pull_n - heap.drawbar_pull_n
    assert np.all(extra[s >= 0] == 0.0)
    assert np.all(extra[s < 0] > 0) and np.all(np.diff(extra[s <= 0]) < 0)  # grows as -s
    np.testing.assert_array_equal(heap.vertical_force_n, paper.vertical_force_n)


@pytest.mark.parametrize(("option", "regime"), [
    ("skid_sinkage", "skid"), ("slip_angle_sinkage", "slip_angle")])
def test_sinkage_options_sink_the_wheel_deeper_where_they_act(option, regime):
    load = 60.0
    model = ContactModel(**{option: 0.5})
    if regime == "skid":
        s, beta = np.array([-0.8, -0.3, 0.0, 0.5]), np.zeros(4)
    else:
        s, beta = np.full(4, 0.2), np.radians([0.0, 15.0, 45.0, 75.0])
    paper = static_sinkage(SOIL, WHEEL, load, s, beta)
    deeper = static_sinkage(SOIL, WHEEL, load, s, beta, model=model)
    acts = s < 0 if regime == "skid" else beta > 0
    assert np.all(deeper[acts] > paper[acts])
    np.testing.assert_allclose(deeper[~acts], paper[~acts], rtol=1e-9)
    if regime == "slip_angle":
        assert np.all(np.diff(deeper) > 0)  # deeper the more the wheel slides sideways


def test_the_full_side_face_ploughs_more_than_the_contact_arc():
    z, s, beta = np.full(3, 0.03), np.full(3, 0.2), np.radians([30.0, 60.0, 89.0])
    bare = ContactModel(side_face="paper")
    full = ContactModel(side_face="full")
    a = contact_forces(SOIL, WHEEL, z, s, beta, model=bare)
    b = contact_forces(SOIL, WHEEL, z, s, beta, model=full)
    assert np.all(np.abs(b.side_force_n) > np.abs(a.side_force_n))
    assert np.all(b.side_force_n < 0)  # against the slide towards +y


def test_sin_beta_scaling_grows_the_side_face_with_the_slip_angle():
    beta = np.radians([5.0, 15.0, 45.0, 89.0])
    z, s = np.full(4, 0.03), np.full(4, 0.2)
    fade = contact_forces(SOIL, WHEEL, z, s, beta, model=ContactModel(side_face="full"))
    sin_b = contact_forces(SOIL, WHEEL, z, s, beta,
                           model=ContactModel(side_face="full", side_face_scaling="sin_beta"))
    # below 90 deg sin(beta) < tanh(beta / 2 deg) = 1: less side force, converging at 90 deg
    assert np.all(np.abs(sin_b.side_force_n[:3]) < np.abs(fade.side_force_n[:3]))
    assert abs(sin_b.side_force_n[3] - fade.side_force_n[3]) < 1e-3 * abs(fade.side_force_n[3])
    assert np.all(np.diff(np.abs(sin_b.side_force_n)) > 0)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"skid_bulldozing": -1.0}, "skid_bulldozing=-1.0 is invalid"),
    ({"slip_angle_sinkage": float("nan")}, "slip_angle_sinkage=nan is invalid"),
    ({"side_face": "whole"}, "side_face='whole' is invalid: must be one of ['paper', 'full']"),
    ({"shear_direction": "velocity"}, "shear_direction='velocity' is invalid"),
])
def test_a_bad_option_names_field_and_value(kwargs, message):
    with pytest.raises(ValueError) as err:
        ContactModel(**kwargs)
    assert message in str(err.value)
    with pytest.raises(ValueError, match=r"unknown ContactModel option\(s\) \['heap'\]"):
        PAPER_MODEL.with_changes(heap=1.0)
    with pytest.raises(TypeError, match="model must be ContactModel"):
        contact_forces(SOIL, WHEEL, 0.02, 0.1, 0.1, model="calibrated_cmu")


def test_gym_make_takes_a_contact_model_and_a_seed_draws_the_same_episode_under_each():
    envs = {name: gym.make(ENV_ID, condition="hard", contact_model=name)
            for name in ("paper", "calibrated_cmu")}
    try:
        draws, sinkages = {}, {}
        for name, env in envs.items():
            env.reset(seed=11)
            episode = env.unwrapped.task.episode
            draws[name] = (episode.slope_deg, episode.traction_margin,
                           env.unwrapped.config.soil.contact_model)
            action = np.zeros(env.action_space.shape, np.float32)
            action[4:] = 1.0  # full speed ahead, no steering
            for _ in range(10):
                obs, reward, terminated, truncated, info = env.step(action)
                assert np.all(np.isfinite(obs)) and math.isfinite(reward)
            sinkages[name] = np.asarray(info["sinkage_m"])
        assert draws["paper"][:2] == draws["calibrated_cmu"][:2]
        assert draws["paper"][2] == PAPER_MODEL
        assert draws["calibrated_cmu"][2] == CONTACT_MODELS["calibrated_cmu"]
        assert not np.allclose(sinkages["paper"], sinkages["calibrated_cmu"])
    finally:
        for env in envs.values():
            env.close()
