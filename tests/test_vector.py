"""rover_env.vector: the native vector env against the single env and Gymnasium's SyncVectorEnv.

Short episodes (goal 0.3 m ahead, a few tens of control steps) so that sub-envs end and are
autoreset while the others go on; every action sequence comes from a seeded generator.
"""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from rover_env import ENV_ID, SLOPE_TRAVERSE_MAX_EPISODE_STEPS
from rover_env.sim import RoverSim, SimBatch
from rover_env.terrain import SlopeTerrain
from rover_env.terramechanics import SOIL_PRESETS
from rover_env.terramechanics.forces import QUADRATURE_TABLE
from rover_env.undulating_terrain import UndulatingSlopeTerrain
from rover_env.vector import LockStep, RoverSlopeTraverseVectorEnv, sub_env_kwargs
from rover_env.wheel_contact import wheel_contact

SHORT = {"goal_distance_m": 0.3}


def make_vec(num_envs: int, **kwargs) -> RoverSlopeTraverseVectorEnv:
    return gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point",
                        **kwargs)


def actions(seed: int, steps: int, num_envs: int) -> np.ndarray:
    """Mostly straight driving a little faster than nominal, with seeded noise (float32, as a
    policy gives them): the 0.3 m episodes end after 20 to 50 steps."""
    rng = np.random.default_rng(seed)
    a = rng.normal(0.0, 0.3, (steps, num_envs, 8))
    a[..., 4:] += 0.5
    return np.clip(a, -1, 1).astype(np.float32)


def single_run(kwargs: dict, seed: int, acts: np.ndarray):
    """The single env's trajectory under ``acts``: reset(seed) once, reset() at episode ends."""
    env = gym.make(ENV_ID, **kwargs)
    try:
        obs, _ = env.reset(seed=seed)
        out = [(obs, None, False, False, None)]
        for a in acts:
            obs, reward, term, trunc, info = env.step(a)
            reason = info["termination_reason"]
            if term or trunc:
                final = obs
                obs, _ = env.reset()
                out.append((obs, reward, term, trunc, (reason, final)))
            else:
                out.append((obs, reward, term, trunc, None))
        return out
    finally:
        env.close()


# ------------------------------------------------------------------ registration, spaces


def test_make_vec_gives_the_native_vector_env_with_batched_spaces():
    venv = make_vec(3)
    try:
        assert isinstance(venv, RoverSlopeTraverseVectorEnv)
        assert isinstance(venv, gym.vector.VectorEnv)
        assert venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
        assert venv.num_envs == 3 and venv.max_episode_steps == SLOPE_TRAVERSE_MAX_EPISODE_STEPS
        single = gym.make(ENV_ID)
        assert venv.single_observation_space == single.observation_space
        assert venv.single_action_space == single.action_space
        assert venv.observation_space == batch_space(single.observation_space, 3)
        assert venv.action_space == batch_space(single.action_space, 3)
        single.close()
        obs, info = venv.reset(seed=0)
        assert obs.dtype == np.float32 and obs.shape == (3, 28)
        assert venv.observation_space.contains(obs)
        obs, reward, term, trunc, info = venv.step(venv.action_space.sample())
        assert venv.observation_space.contains(obs)
        assert reward.dtype == np.float64 and reward.shape == (3,)
        assert term.dtype == np.bool_ and trunc.dtype == np.bool_
        assert info["_x_m"].all() and info["x_m"].dtype == np.float64
        assert info["slip_ratio"].shape == (3, 4)
    finally:
        venv.close()


# ------------------------------------------------------------------ equivalence


@pytest.mark.parametrize("condition, seed", [("nominal", 11), ("randomized", 3),
                                             ("held-out", 20)])
def test_sub_env_i_follows_the_single_env_of_its_seed_through_autoresets(condition, seed):
    """reset(seed=s): sub-env i is gym.make's env reset with s + i, step for step, including
    the episodes after same-step autoresets (reset() without a seed)."""
    n, steps = 3, 60
    kwargs = {"condition": condition, **SHORT}
    acts = actions(seed, steps, n)
    venv = make_vec(n, max_episode_steps=45, **kwargs)
    try:
        obs, _ = venv.reset(seed=seed)
        vec = [obs]
        steps_out = []
        for a in acts:
            obs, reward, term, trunc, info = venv.step(a)
            vec.append(obs)
            steps_out.append((reward, term, trunc, info))
    finally:
        venv.close()
    terminations_while_others_run = 0
    for i in range(n):
        ref = single_run({**kwargs, "max_episode_steps": 45}, seed + i, acts[:, i])
        np.testing.assert_allclose(vec[0][i], ref[0][0], rtol=0, atol=1e-6)
        for t, (reward, term, trunc, info) in enumerate(steps_out):
            r_obs, r_reward, r_term, r_trunc, r_end = ref[t + 1]
            assert (term[i], trunc[i]) == (r_term, r_trunc), (condition, i, t)
            assert reward[i] == pytest.approx(r_reward, abs=1e-6)
            np.testing.assert_allclose(vec[t + 1][i], r_obs, rtol=0, atol=1e-6)
            ended = bool(term[i] or trunc[i])
            assert bool(info.get("_final_obs", np.zeros(n, bool))[i]) == ended
            if ended:
                reason, final = r_end
                np.testing.assert_allclose(info["final_obs"][i], final, rtol=0, atol=1e-6)
                assert info["final_info"]["termination_reason"][i] == reason
                assert info["final_info"]["_termination_reason"][i]
                # the returned observation and info are the new episode's first
                assert info["time_s"][i] == 0.0 and info["termination_reason"][i] is None
                if term[i] and not (term | trunc)[np.arange(n) != i].all():
                    terminations_while_others_run += 1
    assert terminations_while_others_run >= 1  # the case the test is about happened


def test_mixtures_per_env_kwargs_and_seed_lists_follow_their_single_envs():
    """env_kwargs_per_env entry i % len updates the common kwargs (a condition name is
    {"condition": name}); reset(seed=[...]) seeds each sub-env."""
    per_env = [{}, {"traction_margin_range": (2.0, 2.5)}, "held-out"]
    common = {"condition": "randomized", **SHORT}
    n, steps, seeds = 4, 25, [7, 0, 5, 7]
    assert sub_env_kwargs(n, common, per_env)[3] == common
    acts = actions(1, steps, n)
    venv = make_vec(n, env_kwargs_per_env=per_env, **common)
    try:
        obs, _ = venv.reset(seed=seeds)
        vec = [obs]
        for a in acts:
            vec.append(venv.step(a)[0])
        margins = [task.episode.traction_margin for task in venv.get_attr("task")]
    finally:
        venv.close()
    assert 2.0 <= margins[1] <= 2.5
    for i in range(n):
        kwargs = {**common, **({"condition": per_env[i % 3]} if isinstance(per_env[i % 3], str)
                               else per_env[i % 3])}
        ref = single_run(kwargs, seeds[i], acts[:, i])
        for t in range(steps + 1):
            np.testing.assert_allclose(vec[t][i], ref[t][0], rtol=0, atol=1e-6)


def test_matches_gymnasiums_sync_vector_env_with_same_step_autoreset():
    """Observations, rewards, flags and the whole info (keys, `_key` masks, dtypes, values,
    final_obs / final_info) as SyncVectorEnv(autoreset_mode=SAME_STEP) over gym.make envs."""
    n, steps = 2, 40
    kwargs = {"condition": "held-out", **SHORT, "max_episode_steps": 30}
    acts = actions(4, steps, n)
    ours = make_vec(n, **kwargs)
    ref = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync",
                       vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, **kwargs)
    try:
        assert ours.observation_space == ref.observation_space
        assert ours.action_space == ref.action_space
        results = [(ours.reset(seed=2), ref.reset(seed=2))]
        for a in acts:
            results.append((ours.step(a), ref.step(a)))
    finally:
        ours.close()
        ref.close()
    ended = 0
    for mine, theirs in results:
        assert len(mine) == len(theirs)
        for x, y in zip(mine[:-1], theirs[:-1], strict=True):
            assert x.dtype == y.dtype and x.shape == y.shape
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-6)
        _assert_same_info(mine[-1], theirs[-1])
        ended += "final_obs" in mine[-1]
    assert ended >= 2


def _assert_same_info(a: dict, b: dict) -> None:
    assert set(a) == set(b)
    for key, x in a.items():
        y = b[key]
        if isinstance(x, dict):
            _assert_same_info(x, y)
            continue
        assert type(x) is type(y) and x.dtype == y.dtype and x.shape == y.shape, key
        if x.dtype == object:
            for u, v in zip(x, y, strict=True):
                if isinstance(u, np.ndarray):
                    np.testing.assert_allclose(u, v, rtol=0, atol=1e-6)
                else:
                    assert u == v, key
        else:
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-6, err_msg=key)


def test_time_limit_truncates_each_sub_env_and_resets_it_alone():
    venv = make_vec(2, max_episode_steps=3)
    try:
        venv.reset(seed=0)
        zero = np.zeros((2, 8), np.float32)
        venv.step(zero)
        venv.step(zero)
        venv.reset(seed=[None, 5], options={"reset_mask": np.array([False, True])})
        _, _, term, trunc, info = venv.step(zero)
        assert trunc.tolist() == [True, False] and not term.any()
        assert info["_final_obs"].tolist() == [True, False]
        _, _, _, trunc, _ = venv.step(zero)
        assert trunc.tolist() == [False, False]
        _, _, _, trunc, _ = venv.step(zero)
        assert trunc.tolist() == [False, True]
    finally:
        venv.close()


# ------------------------------------------------------------------ bad input


def _snapshot(venv):
    return ([rng.bit_generator.state for rng in venv.np_random],
            [env.sim.pose().position_m.copy() for env in venv.envs],
            [env.sim.time_s for env in venv.envs])


@pytest.mark.parametrize("bad_call, match", [
    (lambda v: v.step(np.zeros((2, 7))), r"shape \(3, 8\).*got \(2, 7\)"),
    (lambda v: v.step(np.zeros((8,))), r"shape \(3, 8\)"),
    (lambda v: v.step(np.where(np.arange(3)[:, None] == 1, np.nan, 0.0) * np.ones((3, 8))),
     r"finite: sub-env\(s\) \[1\]"),
    (lambda v: v.step(np.full((3, 8), "a")), "real numbers"),
    (lambda v: v.reset(seed=[1, 2]), r"seed list has length 2, but num_envs=3"),
    (lambda v: v.reset(seed=[1, 2, -1]), r"seed\[2\]"),
])
def test_bad_input_is_a_value_error_before_any_sub_env_moves(bad_call, match):
    venv = make_vec(3, **SHORT)
    clean = make_vec(3, **SHORT)
    try:
        a = actions(0, 3, 3)
        for v in (venv, clean):
            v.reset(seed=9)
            v.step(a[0])
        before = _snapshot(venv)
        with pytest.raises(ValueError, match=match):
            bad_call(venv)
        after = _snapshot(venv)
        assert before[0] == after[0] and before[2] == after[2]
        for p0, p1 in zip(before[1], after[1], strict=True):
            np.testing.assert_array_equal(p0, p1)
        for t in (1, 2):  # and it goes on exactly as an undisturbed one
            x, y = venv.step(a[t]), clean.step(a[t])
            np.testing.assert_array_equal(x[0], y[0])
            np.testing.assert_array_equal(x[1], y[1])
    finally:
        venv.close()
        clean.close()


def test_out_of_range_actions_are_clipped_as_in_the_single_env():
    big = np.full((2, 8), 5.0)
    venv = make_vec(2)
    other = make_vec(2)
    try:
        venv.reset(seed=1)
        other.reset(seed=1)
        np.testing.assert_array_equal(venv.step(big)[0], other.step(np.ones((2, 8)))[0])
    finally:
        venv.close()
        other.close()


def test_step_before_reset_and_bad_constructor_arguments():
    venv = make_vec(2)
    with pytest.raises(gym.error.ResetNeeded):
        venv.step(np.zeros((2, 8)))
    venv.close()
    with pytest.raises(ValueError, match="num_envs"):
        RoverSlopeTraverseVectorEnv(0)
    with pytest.raises(ValueError, match="sub-env 1: .*slope_deg"):
        RoverSlopeTraverseVectorEnv(2, env_kwargs_per_env=[{}, {"slope_deg": -3.0}])
    with pytest.raises(ValueError, match="render_mode"):
        RoverSlopeTraverseVectorEnv(1, render_mode="human")
    with pytest.raises(ValueError, match="env_kwargs_per_env"):
        RoverSlopeTraverseVectorEnv(1, env_kwargs_per_env=[])


# ------------------------------------------------------------------ the batched physics


def test_lockstep_steps_the_envs_given_actions_and_counts_each_ones_time_limit():
    """LockStep, the loop of the vector env and of run_episodes: an env given no action sits
    the step out, an env's step is the single env's, each time limit counts from the env's
    reset, and wrappers other than gym.make's are refused."""
    from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

    envs = [RoverSlopeTraverseEnv(**SHORT) for _ in range(2)]
    single = gym.make(ENV_ID, **SHORT)
    try:
        lockstep = LockStep(envs, [2, None])
        for i in range(2):
            lockstep.reset(i, seed=5)
        single.reset(seed=5)
        a = actions(1, 2, 1)[:, 0]
        first = lockstep.step([a[0], None])
        assert first[1] is None and envs[1].sim.time_s == 0.0
        expected = single.step(a[0])
        assert np.array_equal(first[0][0], expected[0]) and first[0][1:4] == expected[1:4]
        second = lockstep.step([a[1], a[1]])
        assert second[0][3] and not second[1][3]  # env 0 at its limit of 2; env 1 has none
        assert lockstep.elapsed_steps.tolist() == [2, 1]
        lockstep.reset(0)
        assert lockstep.elapsed_steps.tolist() == [0, 1]
        with pytest.raises(ValueError, match="one entry per env"):
            lockstep.step([a[0]])
        with pytest.raises(ValueError, match="no wrappers but gym.make's"):
            LockStep([gym.wrappers.ClipReward(single, -1.0, 1.0)])
        other = gym.make("CartPole-v1")
        with pytest.raises(ValueError, match="LockStep takes RoverSlopeTraverseEnv envs, got "
                                             "CartPoleEnv"):
            LockStep([other])
        other.close()
    finally:
        for env in envs:
            env.close()
        single.close()


def test_contact_rows_of_several_rovers_equal_each_rovers_own_step_bit_for_bit():
    """Three rovers on different slopes and soils in one contact-step call: each rover's rows
    are what the call with its own four rows gives."""
    base = SOIL_PRESETS["ishigami_lunar_simulant"]
    sims, inputs = [], []
    for k in range(3):
        soil = dataclasses.replace(base, cohesion_pa=base.cohesion_pa * (1 + 0.4 * k))
        sim = RoverSim(SlopeTerrain(math.radians(5 + 6 * k)), soil)
        sim.reset()
        sim.set_commands(np.full(4, 0.1 * k), np.full(4, [0.0, 1.3, -0.5][k]))
        sim.step(40 + 25 * k)
        sims.append(sim)
        inputs.append(sim.wheel_contact_inputs())
    try:
        stacked = [np.concatenate([x[j] for x in inputs]) for j in range(3)]
        slip = np.concatenate([s.contact.get_state()[0] for s in sims])
        tan_beta = np.concatenate([s.contact.get_state()[1] for s in sims])
        sim_rows = np.concatenate([s.contact.sim_rows for s in sims])
        soil_rows = np.concatenate([s.contact.soil_rows for s in sims])
        assert len(np.unique(soil_rows, axis=0)) == 3
        force, torque, tel = wheel_contact(*stacked, slip, tan_beta, sim_rows, soil_rows,
                                           QUADRATURE_TABLE)
        for k, sim in enumerate(sims):
            c = sim.contact
            f1, t1, tel1 = wheel_contact(*inputs[k], *c.get_state(), c.sim_rows, c.soil_rows,
                                         QUADRATURE_TABLE)
            rows = slice(4 * k, 4 * k + 4)
            np.testing.assert_array_equal(force[rows], f1)
            np.testing.assert_array_equal(torque[rows], t1)
            np.testing.assert_array_equal(tel[:, rows], tel1)
        assert np.abs(tel[11]).max() > 0.05  # rolling, slipping wheels, not a trivial state
    finally:
        for sim in sims:
            sim.close()


def test_sim_batch_step_equals_each_sims_own_step():
    """Uniform and undulating slopes, different soils and step counts."""
    base = SOIL_PRESETS["ishigami_lunar_simulant"]

    def build():
        terrains = [SlopeTerrain(math.radians(8.0)),
                    UndulatingSlopeTerrain(math.radians(12.0), math.radians(5.0), 1.5, 0.3)]
        sims = []
        for k, terrain in enumerate(terrains):
            sim = RoverSim(terrain, dataclasses.replace(base, k_x_m=base.k_x_m * (1 + k)))
            sim.reset()
            sim.set_commands(np.full(4, 0.2), np.full(4, 1.2566))
            sims.append(sim)
        return sims

    batched, single = build(), build()
    try:
        batch = SimBatch(batched)
        for counts in ([24, 24], [24, 12], [5, 30]):
            batch.step(counts)
            for sim, k in zip(single, counts, strict=True):
                sim.step(k)
            for a, b in zip(batched, single, strict=True):
                np.testing.assert_array_equal(a.pose().position_m, b.pose().position_m)
                assert a.energy_j == b.energy_j and a.time_s == b.time_s
                for x, y in zip(a.telemetry, b.telemetry, strict=True):
                    np.testing.assert_array_equal(x, y)
                np.testing.assert_array_equal(a.contact.get_state()[0], b.contact.get_state()[0])
        with pytest.raises(ValueError, match="one count per simulation"):
            batch.step([24])
    finally:
        for sim in batched + single:
            sim.close()


def test_the_traverse_has_a_native_vector_env_whose_sub_envs_are_its_single_envs():
    """gym.make_vec of RoverTraverse-v1 builds RoverTraverseVectorEnv (the traverse's time limit);
    sub-env i follows the single traverse env reset with seed s + i, through an autoreset."""
    from rover_env import TRAVERSE_ENV_ID, TRAVERSE_MAX_EPISODE_STEPS
    from rover_env.vector import RoverTraverseVectorEnv

    n, steps, seed = 2, 40, 7
    kwargs = {"condition": "traverse-hard", "goal_distance_m": 0.3}
    venv = gym.make_vec(TRAVERSE_ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                        **kwargs)
    try:
        assert isinstance(venv, RoverTraverseVectorEnv)
        assert venv.max_episode_steps == TRAVERSE_MAX_EPISODE_STEPS
        assert venv.single_observation_space.shape == (28 + 81,)  # the height scan
        venv.max_episode_steps = 25
        acts = actions(seed, steps, n)
        obs, _ = venv.reset(seed=seed)
        vec, ends = [obs], []
        for a in acts:
            obs, _, term, trunc, _ = venv.step(a)
            vec.append(obs)
            ends.append(term | trunc)
    finally:
        venv.close()
    assert np.array(ends).any()
    for i in range(n):
        env = gym.make(TRAVERSE_ENV_ID, max_episode_steps=25, **kwargs)
        try:
            obs, _ = env.reset(seed=seed + i)
            np.testing.assert_allclose(vec[0][i], obs, rtol=0, atol=1e-6)
            for t, a in enumerate(acts[:, i]):
                obs, _, term, trunc, _ = env.step(a)
                if term or trunc:
                    obs, _ = env.reset()
                np.testing.assert_allclose(vec[t + 1][i], obs, rtol=0, atol=1e-6)
        finally:
            env.close()
