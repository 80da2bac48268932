"""EnvConfig: one validated, frozen, hashable config of RoverSlopeTraverse-v1 in sections, given
to the env as ``config=`` or built from its keyword arguments (``rover_env/config.py``)."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import json
import pickle

import gymnasium as gym
import numpy as np
import pytest

from rover_env import ENV_ID
from rover_env import config as config_module
from rover_env.config import (
    DEFAULT_REWARD_WEIGHTS,
    EnvConfig,
    FrozenMapping,
    RenderConfig,
    RoverConfig,
    SensingConfig,
    SoilConfig,
    TaskConfig,
    TerrainConfig,
)
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv
from rover_env.sensing import SENSOR_PRESETS, SensorNoise
from rover_env.sim import SimConfig
from rover_env.terramechanics import CONTACT_MODELS, PAPER_MODEL, SOIL_PRESETS, ContactModel

pytestmark = pytest.mark.filterwarnings("ignore:.*Box observation space m.*:UserWarning")

#: Configurations touching every kind of field: presets, objects, mappings, pairs, nested sim.
KWARGS = [
    {},
    {"randomize": True, "sensing": "realistic"},
    {"randomize": True, "soil": "ishigami_lunar_simulant_slip_sinkage", "n1_range": (0.5, 1.0),
     "soil_ranges": {"k_c": (0.8, 1.2), "cohesion_pa": [0.9, 1.1]}, "slope_undulation_deg": 5.0,
     "grouser_height_m": 0.01, "grouser_count": 12, "sim_config": {"gravity_m_s2": 3.71},
     "reward_weights": {"energy": 0.1}, "traction_margin_range": (0.0, 5.0),
     "physics_dt_s": 1 / 480, "control_period_s": 0.05, "contact_model": "calibrated_cmu"},
    {"soil": dataclasses.replace(SOIL_PRESETS["ishigami_lunar_simulant"], cohesion_pa=900.0),
     "sensing": SensorNoise(velocity_std_m_s=0.01), "sim_config": SimConfig(soil_damping_n_s_m=400.0),
     "contact_model": ContactModel(skid_bulldozing=1.0)},
]


def test_frozen():
    cfg = EnvConfig.from_kwargs(reward_weights={"energy": 0.1}, soil_ranges={"k_c": (0.5, 1.5)})
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.terrain = TerrainConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.terrain.slope_deg = 12.0
    with pytest.raises(TypeError):
        cfg.task.reward_weights["energy"] = 1.0
    with pytest.raises(TypeError):
        cfg.soil.ranges["k_c"] = (0.1, 0.2)
    with pytest.raises(AttributeError):
        cfg.task.reward_weights._data = {}
    assert isinstance(cfg.task.reward_weights, FrozenMapping)
    assert cfg.soil.ranges["k_c"] == (0.5, 1.5)
    env = RoverSlopeTraverseEnv(cfg)
    try:
        with pytest.raises(AttributeError):
            env.config = cfg
    finally:
        env.close()


def test_the_env_reads_the_config_by_section_and_mirrors_no_field():
    """The env's settings are its config's sections; no env attribute repeats a keyword."""
    env = RoverSlopeTraverseEnv(slope_deg=12.0, goal_tolerance_m=0.3, render_mode="rgb_array")
    try:
        cfg = env.config
        assert (cfg.terrain.slope_deg, cfg.task.goal_tolerance_m) == (12.0, 0.3)
        assert env.action_scaling is cfg.rover.action_scaling
        assert env.render_mode == cfg.render.mode == "rgb_array"  # Gymnasium's attribute
        mirrored = {k for k in EnvConfig.kwarg_names() if hasattr(env, k)} - {"render_mode"}
        assert mirrored == set()
    finally:
        env.close()


def test_sections_validate_themselves_naming_the_keyword():
    """Each section checks its own fields (the messages name the gym.make keyword), EnvConfig
    what involves several."""
    for build, message in [
        (lambda: TerrainConfig(slope_deg=70.0), "slope_deg=70.0 is invalid"),
        (lambda: TerrainConfig(deformable="yes"), "deformable_terrain='yes' is invalid"),
        (lambda: SoilConfig(nominal="mud"), "soil='mud' is invalid"),
        (lambda: SoilConfig(ranges={"k_c": (0.0, 1.0)}), "soil_ranges['k_c']=(0.0, 1.0)"),
        (lambda: TaskConfig(goal_distance_m=46.0), "goal_distance_m=46.0 is invalid"),
        (lambda: SensingConfig(noise="noisy"), "sensing='noisy' is invalid"),
        (lambda: RenderConfig(width=0), "render_width=0 is invalid"),
        (lambda: RoverConfig(spec="no_such_rover"), "rover='no_such_rover' is invalid"),
        (lambda: RoverConfig(max_steering_deg=91.0), "max_steering_deg=91.0 is invalid"),
        (lambda: SimConfig(physics_dt_s=1.0), "physics_dt_s=1.0 is invalid"),
        # across sections: the control period against the sim's step, the slope and undulation
        (lambda: EnvConfig(task=TaskConfig(control_period_s=0.105),
                           sim=SimConfig(physics_dt_s=0.01)),
         "control_period_s=0.105 is invalid: must be an integer multiple of physics_dt_s=0.01"),
        (lambda: EnvConfig(terrain=TerrainConfig(slope_deg=50.0, slope_undulation_deg=15.0)),
         "slope_deg + slope_undulation_deg = 50 + 15 deg"),
    ]:
        with pytest.raises(ValueError) as err:
            build()
        assert message in str(err.value)
    with pytest.raises(ValueError, match=r"^terrain=\{'slope_deg': 12.0\} is invalid: must be a "
                                         "TerrainConfig"):
        EnvConfig(terrain={"slope_deg": 12.0})


def test_sections_build_the_config_their_keywords_build():
    by_section = EnvConfig(terrain=TerrainConfig(slope_deg=15.0),
                           task=TaskConfig(randomize=True, control_period_s=0.05),
                           sensing=SensingConfig(noise="realistic"),
                           sim=SimConfig(physics_dt_s=1 / 480, gravity_m_s2=3.71))
    by_keyword = EnvConfig.from_kwargs(slope_deg=15.0, randomize=True, control_period_s=0.05,
                                       sensing="realistic", physics_dt_s=1 / 480,
                                       sim_config={"gravity_m_s2": 3.71})
    assert by_section == by_keyword and hash(by_section) == hash(by_keyword)
    assert by_section.to_kwargs() == by_keyword.to_kwargs()
    assert by_section.sim.physics_dt_s == 1 / 480 and by_section.physics_steps_per_control == 24
    # every keyword lives in one section field, named in keyword_paths
    paths = EnvConfig.keyword_paths()
    assert tuple(paths) == EnvConfig.kwarg_names()
    assert paths["soil"] == "soil.nominal" and paths["physics_dt_s"] == "sim.physics_dt_s"
    assert paths["sim_config"] == "sim"
    for keyword, path in paths.items():
        section, _, field = path.partition(".")
        if keyword != "sim_config":
            assert hasattr(getattr(by_keyword, section), field)


def test_the_physics_step_is_stored_once():
    cfg = EnvConfig.from_kwargs(physics_dt_s=1 / 480)
    assert cfg.sim.physics_dt_s == 1 / 480
    stored = [f.name for section in (cfg.rover, cfg.terrain, cfg.soil, cfg.task, cfg.sensing,
                                     cfg.render) for f in dataclasses.fields(section)]
    assert "physics_dt_s" not in stored + [f.name for f in dataclasses.fields(EnvConfig)]
    assert cfg.to_kwargs()["physics_dt_s"] == 1 / 480 and "physics_dt_s" not in (
        cfg.to_kwargs()["sim_config"])


def test_normalized_configs_are_equal_and_hash_alike():
    """Values that build the same env give equal configs with equal hashes."""
    plain = EnvConfig.from_kwargs(slope_deg=12.0, slope_deg_range=(5.0, 20.0), grouser_count=8,
                                  grouser_height_m=0.01, soil="ishigami_lunar_simulant",
                                  sensing="strong")
    spelled = EnvConfig.from_kwargs(
        slope_deg=np.float32(12.0), slope_deg_range=[5, np.float64(20)],
        grouser_count=np.int64(8), grouser_height_m=0.01,
        soil=SOIL_PRESETS["ishigami_lunar_simulant"], sensing=SENSOR_PRESETS["strong"],
        reward_weights=DEFAULT_REWARD_WEIGHTS, sim_config={})
    assert plain == spelled and hash(plain) == hash(spelled) and len({plain, spelled}) == 1
    assert plain.soil.name == "ishigami_lunar_simulant" and spelled.soil.name is None  # labels
    terrain = spelled.terrain
    assert type(terrain.slope_deg) is float and type(spelled.rover.grouser_count) is int
    assert terrain.slope_deg_range == (5.0, 20.0) and isinstance(terrain.slope_deg_range, tuple)
    assert spelled.task.reward_weights == DEFAULT_REWARD_WEIGHTS  # all five, defaults merged
    assert EnvConfig.from_kwargs(reward_weights={"energy": 0.1}).task.reward_weights == {
        **DEFAULT_REWARD_WEIGHTS, "energy": 0.1}
    assert spelled.sim == SimConfig()
    assert plain != plain.with_kwargs(slope_deg=13.0)
    assert EnvConfig().soil.ranges is None  # the default ranges, checked only when randomizing


@pytest.mark.parametrize("kwargs", KWARGS, ids=["default", "realistic", "physics", "objects"])
def test_from_kwargs_to_kwargs_round_trip(kwargs):
    cfg = EnvConfig.from_kwargs(**kwargs)
    back = cfg.to_kwargs()
    assert list(back) == list(EnvConfig.kwarg_names())
    assert EnvConfig.from_kwargs(**back) == cfg
    assert EnvConfig.from_kwargs(**back).to_kwargs() == back
    assert pickle.loads(pickle.dumps(cfg)) == cfg and copy.deepcopy(cfg) == cfg
    env = gym.make(ENV_ID, **back)
    try:
        assert env.unwrapped.config == cfg
    finally:
        env.close()
    if not any(dataclasses.is_dataclass(v) for v in back.values()):
        json.dumps(back)  # presets, pairs and mappings only: a plain run config


def test_replace_keeps_preset_names_while_they_hold():
    cfg = EnvConfig.from_kwargs(soil="ishigami_lunar_simulant", sensing="realistic")
    steeper = dataclasses.replace(cfg, terrain=TerrainConfig(slope_deg=15.0))
    assert (steeper.soil.name, steeper.sensing.name) == ("ishigami_lunar_simulant", "realistic")
    assert steeper.to_kwargs()["soil"] == "ishigami_lunar_simulant"
    assert cfg.with_kwargs(slope_deg=15.0).soil.name == "ishigami_lunar_simulant"
    other = dataclasses.replace(cfg, soil=dataclasses.replace(
        cfg.soil, nominal=dataclasses.replace(cfg.soil.nominal, cohesion_pa=900.0)))
    assert other.soil.name is None and other.to_kwargs()["soil"] == other.soil.nominal
    slip = dataclasses.replace(cfg.soil, nominal="ishigami_lunar_simulant_slip_sinkage")
    assert slip.name == "ishigami_lunar_simulant_slip_sinkage"


def test_replace_keeps_the_contact_model_name_while_it_holds():
    cfg = EnvConfig.from_kwargs(contact_model="calibrated_cmu")
    assert cfg.soil.contact_model == CONTACT_MODELS["calibrated_cmu"]
    assert cfg.with_kwargs(slope_deg=15.0).to_kwargs()["contact_model"] == "calibrated_cmu"
    model = cfg.soil.contact_model.with_changes(skid_sinkage=0.0)
    other = dataclasses.replace(cfg, soil=dataclasses.replace(cfg.soil, contact_model=model))
    assert other.soil.contact_model_name is None and other.to_kwargs()["contact_model"] == model
    assert EnvConfig().soil.contact_model == PAPER_MODEL
    assert EnvConfig().to_kwargs()["contact_model"] == "paper"


def test_physics_step_variations():
    cfg = EnvConfig.from_kwargs(sim_config={"gravity_m_s2": 3.71})
    fine = cfg.with_kwargs(physics_dt_s=1 / 480)
    assert fine.sim == SimConfig(physics_dt_s=1 / 480, gravity_m_s2=3.71)
    assert fine.physics_steps_per_control == 48
    assert dataclasses.replace(cfg, sim=dataclasses.replace(cfg.sim, physics_dt_s=1 / 480)) == fine
    # as keywords, physics_dt_s is the step and a step inside sim_config must agree with it
    with pytest.raises(ValueError, match="its physics_dt_s differs from physics_dt_s="):
        EnvConfig.from_kwargs(sim_config=SimConfig(physics_dt_s=1 / 480))
    assert EnvConfig.from_kwargs(physics_dt_s=1 / 480,
                                 sim_config=SimConfig(physics_dt_s=1 / 480)).sim.physics_dt_s == (
        1 / 480)


def _trajectory(env, seed: int, steps: int = 60) -> bytes:
    rng = np.random.default_rng(7)
    chunks = []
    for episode in range(2):
        obs, _ = env.reset(seed=seed + episode)
        chunks.append(obs.tobytes())
        for _ in range(steps):
            obs, reward, terminated, truncated, info = env.step(
                rng.uniform(-1, 1, 8).astype(np.float32))
            chunks += [obs.tobytes(), np.float64(reward).tobytes()]
            if terminated or truncated:
                break
    return b"".join(chunks)


def test_make_with_config_and_with_kwargs_give_identical_trajectories():
    kwargs = {"randomize": True, "sensing": "realistic", "slope_undulation_deg": 3.0,
              "sim_config": {"soil_damping_n_s_m": 350.0}}
    a = gym.make(ENV_ID, **kwargs)
    b = gym.make(ENV_ID, config=EnvConfig.from_kwargs(**kwargs))
    try:
        assert a.unwrapped.config == b.unwrapped.config
        assert _trajectory(a, 11) == _trajectory(b, 11)
    finally:
        a.close()
        b.close()


def test_config_and_kwargs_together_is_an_error():
    with pytest.raises(ValueError, match=r"either config= or keyword arguments, not both "
                                         r"\(got config and \['slope_deg'\]\)"):
        gym.make(ENV_ID, config=EnvConfig(), slope_deg=12.0)
    with pytest.raises(ValueError, match=r"config=\{'slope_deg': 12.0\} is invalid: must be an "
                                         "EnvConfig"):
        RoverSlopeTraverseEnv(config={"slope_deg": 12.0})
    with pytest.raises(TypeError, match=r"unexpected keyword argument\(s\) \['slope'\]"):
        RoverSlopeTraverseEnv(slope=12.0)
    with pytest.raises(TypeError, match="unexpected keyword argument"):
        EnvConfig.from_kwargs(sim={})  # the gym.make name is sim_config


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"goal_distance_m": 46.0}, "goal_distance_m=46.0 is invalid: must be in (0, 45] m"),
    ({"control_period_s": 1e4}, "control_period_s=10000.0 is invalid: must be in (0, 1] s"),
    ({"soil": "mud"}, "soil='mud' is invalid: must be SoilParameters or one of"),
    ({"sensing": "noisy"}, "sensing='noisy' is invalid"),
    ({"reward_weights": {"speed": 1.0}}, "unknown key 'speed'"),
    ({"sim_config": {"soil_damping_n_s_m": -1.0}},
     "sim_config={'soil_damping_n_s_m': -1.0} is invalid"),
    ({"randomize": "yes"}, "randomize='yes' is invalid: must be a bool"),
    ({"render_width": 2.5}, "render_width=2.5 is invalid: must be an int in [1, 4096]"),
    ({"contact_model": "bekker"}, "contact_model='bekker' is invalid: must be a ContactModel or "
                                  "one of ['calibrated_cmu', 'paper']"),
])
def test_a_bad_keyword_names_keyword_and_value(kwargs, message):
    with pytest.raises(ValueError) as direct:
        EnvConfig.from_kwargs(**kwargs)
    assert message in str(direct.value)
    with pytest.raises(ValueError) as varied:
        EnvConfig().with_kwargs(**kwargs)
    assert message in str(varied.value)


def test_sim_config_nested_through_gym_make():
    env = gym.make(ENV_ID, config=EnvConfig(sim=SimConfig(gravity_m_s2=3.71)))
    other = gym.make(ENV_ID, sim_config={"soil_damping_n_s_m": 450.0})
    try:
        env.reset(seed=0)
        other.reset(seed=0)
        assert env.unwrapped.sim.config == env.unwrapped.config.sim
        assert env.unwrapped.sim.config.gravity_m_s2 == 3.71
        assert other.unwrapped.config.sim.soil_damping_n_s_m == 450.0
        assert other.unwrapped.sim.config.soil_damping_n_s_m == 450.0
    finally:
        env.close()
        other.close()


def test_copies_of_a_config_env_rebuild_it_with_their_own_client():
    env = gym.make(ENV_ID, config=EnvConfig.from_kwargs(randomize=True, sensing="realistic"))
    try:
        obs, _ = env.reset(seed=5)
        for clone in (copy.deepcopy(env), pickle.loads(pickle.dumps(env))):
            try:
                assert clone.unwrapped.config == env.unwrapped.config
                assert clone.unwrapped.sim is None
                np.testing.assert_array_equal(clone.reset(seed=5)[0], obs)
                assert clone.unwrapped.sim.client_id != env.unwrapped.sim.client_id
            finally:
                clone.close()
    finally:
        env.close()


def test_env_signature_lists_the_keywords_and_the_section_defaults():
    params = inspect.signature(RoverSlopeTraverseEnv.__init__).parameters
    assert list(params)[:3] == ["self", "config", "condition"]
    assert tuple(params)[3:] == EnvConfig.kwarg_names()
    assert params["sim_config"].default is None
    assert params["physics_dt_s"].default is None  # the rover's step
    defaults = EnvConfig().to_kwargs()
    for name in ("slope_deg", "soil", "control_period_s", "render_width", "sensing", "rover"):
        assert params[name].default == defaults[name]


def test_the_arguments_table_lists_every_keyword_in_its_section():
    """The Arguments table of rover_env.config has one row per gym.make keyword, under the
    heading of the section the keyword lives in."""
    doc = config_module.__doc__.split("## Arguments", 1)[1]
    rows = {}
    for part in doc.split("### ")[1:]:
        section = part.split("\n", 1)[0].strip()
        for line in part.splitlines():
            if line.startswith("| `"):
                rows[line.split("`")[1]] = section
    expected = {k: path.partition(".")[0] for k, path in EnvConfig.keyword_paths().items()}
    assert rows == expected
