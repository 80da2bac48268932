"""Tests of the rover specs: frozen, validated, and the default one matches its URDF."""

import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest

from rover_env import rover as rv
from rover_env.rovers import (
    DEFAULT_ROVER,
    ROVERS,
    DifferentialSpec,
    RockerSpec,
    RoverSpec,
    WheelSpec,
    rover_spec,
)


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def _urdf(spec=DEFAULT_ROVER):
    return ET.parse(spec.urdf_path).getroot()


BUILT_IN = pytest.mark.parametrize("spec", list(ROVERS.values()), ids=list(ROVERS))


def test_builtin_rovers():
    assert ROVERS["ishigami_4wheel"] is DEFAULT_ROVER
    assert all(name == spec.name for name, spec in ROVERS.items())
    assert rover_spec("ishigami_4wheel") is DEFAULT_ROVER
    assert rover_spec(DEFAULT_ROVER) is DEFAULT_ROVER
    with pytest.raises(ValueError, match="rover='no_such_rover'.*ishigami_4wheel"):
        rover_spec("no_such_rover")


def test_default_rover_shape():
    spec = DEFAULT_ROVER
    assert spec.n_wheels == 4 and spec.n_steered == 4
    assert spec.wheel_names == ("front_left", "front_right", "rear_left", "rear_right")
    assert spec.steered_wheels == (0, 1, 2, 3)
    assert spec.rocker_names == ("left", "right")
    assert spec.differentials == (DifferentialSpec("left", "right", 1.0),)
    assert spec.link_count == 11
    assert spec.wheel_link_mass_kg == 1.0


def test_rover_module_constants_come_from_the_spec():
    assert rv.DEFAULT_SPEC is DEFAULT_ROVER
    assert rv.WHEEL_NAMES == DEFAULT_ROVER.wheel_names
    assert rv.ROCKER_NAMES == DEFAULT_ROVER.rocker_names
    assert rv.ROVER_MASS_KG == DEFAULT_ROVER.mass_kg == 35.0
    assert (rv.WHEEL_RADIUS_M, rv.WHEEL_WIDTH_M) == (0.09, 0.11)
    assert rv.NOMINAL_BASE_HEIGHT_M == DEFAULT_ROVER.nominal_base_height_m
    assert rv.DEFAULT_URDF_PATH == DEFAULT_ROVER.urdf_path
    assert DEFAULT_ROVER.urdf_path.is_file()


def test_specs_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_ROVER.mass_kg = 40.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_ROVER.wheels[0].link = "x"
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_ROVER.differentials[0].gear_ratio = -1.0
    assert isinstance(DEFAULT_ROVER, RoverSpec)
    hash(DEFAULT_ROVER)  # usable as a cache key (max_stable_physics_dt_s is cached)


@BUILT_IN
def test_spec_names_match_the_urdf(spec):
    root = _urdf(spec)
    links = {e.get("name") for e in root.iter("link")}
    joints = {e.get("name"): e for e in root.iter("joint")}
    assert {name for name, _ in spec.link_masses_kg} == links
    assert spec.base_link in links
    for w in spec.wheels:
        assert w.link in links and joints[w.joint].get("type") == "continuous"
        assert joints[w.joint].find("child").get("link") == w.link
        if w.steers:
            assert joints[w.steer_joint].get("type") == "revolute"
            assert joints[w.steer_joint].find("child").get("link") == w.steer_link
            assert joints[w.joint].find("parent").get("link") == w.steer_link
        else:  # a fixed wheel hangs from a rocker or bogie
            assert joints[w.joint].find("parent").get("link") in {r.link for r in spec.rockers}
    rocker_links = {r.link for r in spec.rockers}
    for r in spec.rockers:
        assert joints[r.joint].find("child").get("link") == r.link
        assert joints[r.joint].find("parent").get("link") in {spec.base_link} | rocker_links
    for d in spec.differentials:  # differentials join rockers on the body
        for end in (d.rocker_a, d.rocker_b):
            rocker = next(r for r in spec.rockers if r.name == end)
            assert joints[rocker.joint].find("parent").get("link") == spec.base_link
    steer_joints = {w.steer_joint for w in spec.wheels if w.steers}
    assert set(joints) == ({w.joint for w in spec.wheels} | steer_joints
                           | {r.joint for r in spec.rockers})


@BUILT_IN
def test_spec_masses_and_wheels_match_the_urdf(spec):
    root = _urdf(spec)
    for link in root.iter("link"):
        mass = float(link.find("inertial").find("mass").get("value"))
        assert spec.link_mass_kg(link.get("name")) == mass
    for w in spec.wheels:
        link = next(e for e in root.iter("link") if e.get("name") == w.link)
        cylinder = link.find("visual").find("geometry").find("cylinder")
        assert float(cylinder.get("radius")) == spec.wheel_radius_m
        assert float(cylinder.get("length")) == spec.wheel_width_m


@BUILT_IN
def test_spec_wheel_centres_are_the_loaded_rovers(client, spec):
    rover = rv.Rover(client, base_position_m=(0.0, 0.0, spec.nominal_base_height_m), spec=spec)
    for w, link in zip(spec.wheels, rover.wheel_link_ids, strict=True):
        world = p.getLinkState(rover.body_id, int(link), physicsClientId=client)[4]
        expected = np.array(w.centre_in_base_m) + [0.0, 0.0, spec.nominal_base_height_m]
        np.testing.assert_allclose(world, expected, atol=1e-6)  # PyBullet: float32
        assert world[2] == pytest.approx(spec.wheel_radius_m, abs=1e-6)
    assert rover.total_mass_kg() == pytest.approx(spec.mass_kg, abs=1e-9)
    assert len(rover.differential_ids) == len(spec.differentials)


def test_spec_mass_is_the_loaded_rovers(client):
    rover = rv.Rover(client, spec=DEFAULT_ROVER)
    assert rover.spec is DEFAULT_ROVER
    assert rover.total_mass_kg() == pytest.approx(DEFAULT_ROVER.mass_kg, abs=1e-9)
    for name, mass in DEFAULT_ROVER.link_masses_kg:
        assert p.getDynamicsInfo(rover.body_id, rover.link_index(name),
                                 physicsClientId=client)[0] == pytest.approx(mass)
    assert len(rover.differential_ids) == 1


def _replace(**changes):
    return dataclasses.replace(DEFAULT_ROVER, **changes)


@pytest.mark.parametrize(("changes", "message"), [
    ({"wheel_radius_m": 0.0}, "wheel_radius_m=0.0"),
    ({"wheel_width_m": -0.1}, "wheel_width_m=-0.1"),
    ({"mass_kg": float("nan")}, "mass_kg=nan"),
    ({"mass_kg": 36.0}, "mass_kg=36.0 is invalid: must equal the sum of link_masses_kg"),
    ({"physics_dt_s": 0}, "physics_dt_s=0"),
    ({"soil_damping_n_s_m": -1.0}, "soil_damping_n_s_m=-1.0"),
    ({"nominal_base_height_m": 0.3}, "centre_in_base_m=.*must be wheel_radius_m=0.09"),
    ({"rocker_pivot_z_in_base_m": float("inf")}, "rocker_pivot_z_in_base_m=inf"),
    ({"name": ""}, "name=''"),
    ({"urdf": None}, "urdf=None"),
    ({"wheels": ()}, "wheels=()"),
    ({"wheels": list(DEFAULT_ROVER.wheels)}, "wheels=.*must be a tuple"),
    ({"wheels": DEFAULT_ROVER.wheels[:1] * 2}, "wheels=.*names must be unique"),
    ({"differentials": (DifferentialSpec("left", "middle"),)}, "rocker 'middle'"),
    ({"link_masses_kg": DEFAULT_ROVER.link_masses_kg[1:]}, "link_masses_kg=.*exactly once"),
    ({"link_masses_kg": (("body", -22.0),) + DEFAULT_ROVER.link_masses_kg[1:]},
     r"link_masses_kg\['body'\]=-22.0"),
])
def test_spec_validation_names_field_and_value(changes, message):
    with pytest.raises(ValueError, match=message):
        _replace(**changes)


def test_part_validation():
    with pytest.raises(ValueError, match="steer_joint=None.*both"):
        WheelSpec("w", "w_wheel", "w_joint", steer_link="w_steer")
    assert not WheelSpec("w", "w_wheel", "w_joint").steers
    with pytest.raises(ValueError, match="wheel 'w' link=''"):
        WheelSpec("w", "", "w_joint")
    with pytest.raises(ValueError, match="rocker 'left' joint=3"):
        RockerSpec("left", "left_rocker", 3)
    with pytest.raises(ValueError, match="gear_ratio=0.0"):
        DifferentialSpec("left", "right", 0.0)
    with pytest.raises(ValueError, match="rocker_b='left'"):
        DifferentialSpec("left", "left")


def test_duplicate_link_names_are_refused():
    wheels = (DEFAULT_ROVER.wheels[0],
              dataclasses.replace(DEFAULT_ROVER.wheels[1], link=DEFAULT_ROVER.wheels[0].link),
              *DEFAULT_ROVER.wheels[2:])
    with pytest.raises(ValueError, match="link names must be unique"):
        _replace(wheels=wheels)


def test_traction_margin_takes_the_wheel_count():
    import math

    from rover_env.config import EnvConfig
    from rover_env.traction import traction_margin

    cfg = EnvConfig()
    args = (cfg.soil.nominal, cfg.rover.wheel, math.radians(10.0), DEFAULT_ROVER.mass_kg, 9.81)
    with pytest.raises(ValueError, match="n_wheels=0"):
        traction_margin(*args, n_wheels=0)
    # the same load per wheel, the same margin: 4 wheels of 35 kg are 8 of 70 kg
    four = traction_margin(*args, n_wheels=4)
    eight = traction_margin(*args[:3], 2 * DEFAULT_ROVER.mass_kg, 9.81, n_wheels=8)
    assert four == pytest.approx(eight, rel=1e-12) and 0.0 < four < math.inf
    assert cfg.rover.spec is DEFAULT_ROVER


def test_env_config_rover_round_trips():
    from rover_env.config import EnvConfig

    default = EnvConfig()
    assert default.to_kwargs()["rover"] == "ishigami_4wheel"
    assert default.rover.spec is DEFAULT_ROVER
    given = EnvConfig.from_kwargs(rover=DEFAULT_ROVER)  # a built-in spec is given as its name
    assert given.rover.spec is DEFAULT_ROVER and given == default
    assert given.to_kwargs()["rover"] == "ishigami_4wheel"
    custom = EnvConfig.from_kwargs(rover=dataclasses.replace(DEFAULT_ROVER, name="my_rover"))
    assert custom.rover.spec.name == "my_rover" and custom != default
    for cfg in (default, custom):
        assert EnvConfig.from_kwargs(**cfg.to_kwargs()) == cfg
    assert "rover" in EnvConfig.kwarg_names()
    for bad in ("no_such_rover", 3, None):
        with pytest.raises(ValueError, match=f"rover={bad!r} is invalid"):
            EnvConfig.from_kwargs(rover=bad)


def test_gym_make_takes_the_rover():
    import gymnasium as gym
    import numpy as np

    import rover_env  # noqa: F401  (registers the envs)

    env = gym.make("RoverSlopeTraverse-v1", rover="ishigami_4wheel")
    try:
        assert env.unwrapped.config.rover.spec is DEFAULT_ROVER
        assert env.unwrapped.sim is None or env.unwrapped.sim.spec is DEFAULT_ROVER
        assert env.action_space.shape == (DEFAULT_ROVER.n_steered + DEFAULT_ROVER.n_wheels,)
        env.reset(seed=0)
        assert env.unwrapped.sim.spec is DEFAULT_ROVER
        obs, *_ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        assert env.observation_space.contains(obs)
    finally:
        env.close()
