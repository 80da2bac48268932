"""Cost of one coupled physics step against a bare ``stepSimulation`` of the same rover.

    python -m train.benchmarks.env_step [--steps 4000]

Both are measured side by side in one run, on the same state: the rover driving at 12 rpm on
the 10 deg Table-1 slope. A snapshot (``saveState``) is restored every 20 steps so that the bare
steps (no soil forces: the rover starts to fall) never reach a different contact situation.
Prints JSON with the median cost per step [us] of the coupled step (read wheel states, contact
frames, terramechanics, apply forces, step, read motor torques), of the bare step, their ratio
``coupled_to_bare_ratio``, of the wheel-contact part alone, of its two floors (the PyBullet
calls a coupled step makes besides ``stepSimulation``, ``pybullet_io_us``, and the compiled
wheel-soil step alone, ``contact_kernel_us``; with them ``env_step_ratio_floor``, the ratio an
env step would have if it did nothing else), and the real-time factor of the
coupled simulation (wall-clock seconds per simulated second, < 1 = faster than real time); and
the median cost of one env step of ``RoverSlopeTraverse-v1`` (``env_step_ms``) with its ratio
to the median bare step of the same run, ``env_step_to_bare_step_ratio`` (machines of this kind
differ 2-3x in speed from day to day; the ratio does not); and the same ratio per sub-env step
of the native vector env (:mod:`rover_env.vector`) at 16 sub-envs,
``vector_env_step_to_bare_step_ratio`` (the median vector step over 16, same bare step); and
the env step with ``deformable_terrain=True`` (``deformable_env_step_ms``) with its ratio to
the same env without it, the two stepped alternately (``deformable_to_plain_env_step_ratio``);
the env step on the same slope as a featureless height map against the plane, stepped
alternately (``height_map_to_plane_env_step_ratio``: the wheels' height and normal lookup);
``decomposition_in_bare_steps``: both env steps split into ``stepSimulation``, the other
PyBullet calls, the compiled wheel-soil step (batched over the 16 rovers' wheels in the vector
env, ``batched_contact_kernel_us_per_rover``) and the Python rest (:func:`decomposition`);
``shared_world_to_bare_step_ratio``: one ``stepSimulation`` of 16 copies of the rover in one
PyBullet world, per rover, over the bare step (one rover per world, as the vector env has it):
whether N rovers in one client would step cheaper than N clients (:class:`_SharedWorld`).

``--physics-dt S`` measures another physics step (the env's control period stays 0.1 s, so an
env step is 0.1 / S physics steps). ``--profile`` adds ``profile``: where an env step's time
goes, the share of each function's own time (cProfile ``tottime``) over ``--profile-steps``
env steps; the profiler's per-call overhead inflates the many small calls, so the shares are
a guide and the medians above are the measurement.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import math
import pstats
import time
from pathlib import Path

import numpy as np
import pybullet as p

from rover_env.action_scaling import ActionScaling
from rover_env.cli import command_prog, int_at_least, positive_float
from rover_env.config import EnvConfig
from rover_env.sim import DEFAULT_PHYSICS_DT_S, RoverSim, SimConfig
from rover_env.terrain import SlopeTerrain
from rover_env.terramechanics import SOIL_PRESETS
from rover_env.units import PAPER_WHEEL_SPEED_RAD_S

BLOCK = 20


def _median_us(fn, sim: RoverSim, snapshot: tuple, steps: int) -> float:
    times = np.empty(steps)
    for i in range(steps):
        if i % BLOCK == 0:
            sim.restore_state(snapshot)
        t0 = time.perf_counter()
        fn()
        times[i] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


def run(steps: int = 4000, physics_dt_s: float = DEFAULT_PHYSICS_DT_S) -> dict:
    sim = RoverSim(SlopeTerrain(math.radians(10.0)), SOIL_PRESETS["ishigami_lunar_simulant"],
                   SimConfig(physics_dt_s=physics_dt_s))
    try:
        sim.reset()
        sim.set_commands(np.zeros(sim.spec.n_steered),
                         np.full(sim.spec.n_wheels, PAPER_WHEEL_SPEED_RAD_S))
        sim.step(round(1.0 / physics_dt_s))
        cid = sim.client_id
        snapshot = sim.save_state()
        pybullet_io = _pybullet_io(sim)
        link_states, normal, ground = sim.wheel_contact_inputs()
        shared = _SharedWorld(sim, VECTOR_NUM_ENVS)
        coupled, bare, contact, io, kernel, shared_us = [], [], [], [], [], []
        n = steps // 5
        try:
            for _ in range(5):  # interleave so that machine noise hits all alike
                coupled.append(_median_us(lambda: sim.step(1), sim, snapshot, n))
                bare.append(_median_us(lambda: p.stepSimulation(physicsClientId=cid), sim, snapshot,
                                       n))
                contact.append(_median_us(sim.wheel_forces, sim, snapshot, n))
                io.append(_median_us(pybullet_io, sim, snapshot, n))
                kernel.append(_median_us(lambda: sim.contact.step(link_states, normal, ground), sim,
                                         snapshot, n))
                shared_us.append(shared.median_step_us(n))
        finally:
            shared.close()
        sim.remove_state(snapshot)
        coupled_us = float(np.median(coupled))
        bare_us = float(np.median(bare))
        io_us = float(np.median(io))
        kernel_us = float(np.median(kernel))
        batched = _batched_kernel_us(sim, VECTOR_NUM_ENVS, link_states, normal, ground, n)
        steps_per_env_step = _physics_steps_per_env_step(sim.config.physics_dt_s)
        return {
            "physics_dt_s": sim.config.physics_dt_s,
            "coupled_step_us": coupled_us,
            "bare_step_us": bare_us,
            "coupled_to_bare_ratio": coupled_us / bare_us,
            "wheel_contact_us": float(np.median(contact)),
            "pybullet_io_us": io_us,
            "contact_kernel_us": kernel_us,
            # the compiled wheel-soil step once for the 4 N wheels of VECTOR_NUM_ENVS rovers, per
            # rover: what the vector env pays per sub-env and physics step for the kernel
            "batched_contact_kernel_us_per_rover": batched / VECTOR_NUM_ENVS,
            # one stepSimulation of VECTOR_NUM_ENVS rovers in one PyBullet world, per rover, over
            # the bare step (one rover per world): what N rovers in one client would pay
            "shared_world_step_us_per_rover": float(np.median(shared_us)) / VECTOR_NUM_ENVS,
            "shared_world_to_bare_step_ratio":
                float(np.median(shared_us)) / VECTOR_NUM_ENVS / bare_us,
            # An env step that did nothing but these calls (no Python glue, no observation,
            # reward or info): the floor of env_step_to_bare_step_ratio at this physics step.
            "env_step_ratio_floor": steps_per_env_step * (1.0 + (io_us + kernel_us) / bare_us),
            # wall-clock seconds per simulated second (Chrono's convention: < 1 = faster than
            # real time), and its inverse
            "real_time_factor": coupled_us * 1e-6 / sim.config.physics_dt_s,
            "simulated_s_per_wall_s": sim.config.physics_dt_s / (coupled_us * 1e-6),
        }
    finally:
        sim.close()


def _batched_kernel_us(sim: RoverSim, n_rovers: int, link_states, normal, ground,
                       repeats: int) -> float:
    """Median time [us] of one call of the compiled wheel-soil step on the wheels of
    ``n_rovers`` copies of ``sim``'s state (the vector env's one call per physics step)."""
    from rover_env.wheel_contact import QUADRATURE_TABLE, wheel_contact

    c = sim.contact

    def tile(a: np.ndarray) -> np.ndarray:
        return np.tile(a, (n_rovers, 1)) if a.ndim == 2 else np.tile(a, n_rovers)

    slip, tan_beta = c.get_state()
    args = (tile(link_states), tile(normal), tile(ground), tile(slip), tile(tan_beta),
            tile(c.sim_rows), tile(c.soil_rows), QUADRATURE_TABLE)
    wheel_contact(*args)
    times = np.empty(max(repeats, 5))
    for i in range(times.size):
        t0 = time.perf_counter()
        wheel_contact(*args)
        times[i] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


#: Distance between neighbouring rovers of the shared world [m] (the rover is about 1 m long
#: and wide): they stand in a row along the slope's contour, out of each other's reach.
SHARED_WORLD_SPACING_M = 2.5


class _SharedWorld:
    """``n`` copies of ``sim``'s rover in one PyBullet world (one client) on the same terrain, in
    a row along the contour (+x), each in ``sim``'s state and with its motor targets: what one
    client holding the vector env's N rovers would step. Only the bare ``stepSimulation`` is
    timed (as the bare step of one rover per world is), restored every ``BLOCK`` steps."""

    def __init__(self, sim: RoverSim, n: int) -> None:
        from rover_env.rover import Rover

        self.client_id = cid = p.connect(p.DIRECT)
        try:
            p.setTimeStep(sim.config.physics_dt_s, physicsClientId=cid)
            p.setGravity(0.0, 0.0, -sim.config.gravity_m_s2, physicsClientId=cid)
            sim.terrain.add_to_pybullet(cid)
            src, scid = sim.rover.body_id, sim.client_id
            pos, orn = p.getBasePositionAndOrientation(src, physicsClientId=scid)
            lin, ang = p.getBaseVelocity(src, physicsClientId=scid)
            joints = [p.getJointState(src, j, physicsClientId=scid)[:2]
                      for j in range(p.getNumJoints(src, physicsClientId=scid))]
            for i in range(n):
                rover = Rover(cid, wheel_torque_limit_nm=sim.config.wheel_torque_limit_nm,
                              physics_dt_s=sim.config.physics_dt_s)
                dx = SHARED_WORLD_SPACING_M * (i - (n - 1) / 2)
                p.resetBasePositionAndOrientation(rover.body_id, (pos[0] + dx, pos[1], pos[2]),
                                                  orn, physicsClientId=cid)
                p.resetBaseVelocity(rover.body_id, lin, ang, physicsClientId=cid)
                for j, (q, qd) in enumerate(joints):
                    p.resetJointState(rover.body_id, j, q, qd, physicsClientId=cid)
                rover.set_steering_rad(sim.rover.steering_target_rad)
                rover.set_wheel_speeds_rad_s(sim.rover.wheel_speed_target_rad_s)
            self._snapshot = p.saveState(physicsClientId=cid)
        except BaseException:
            p.disconnect(cid)
            raise

    def median_step_us(self, steps: int) -> float:
        """Median time [us] of one ``stepSimulation`` of the whole world."""
        cid = self.client_id
        times = np.empty(steps)
        for i in range(steps):
            if i % BLOCK == 0:
                p.restoreState(self._snapshot, physicsClientId=cid)
            t0 = time.perf_counter()
            p.stepSimulation(physicsClientId=cid)
            times[i] = time.perf_counter() - t0
        return float(np.median(times) * 1e6)

    def close(self) -> None:
        p.disconnect(self.client_id)


def _pybullet_io(sim: RoverSim):
    """The PyBullet calls one coupled step makes besides ``stepSimulation``, as a function: read
    the four wheel link states, apply a (zero) force and torque to each wheel, read the wheel
    motor joints. Zero wrenches leave the state untouched."""
    cid, body, links, joints = sim.bullet_handles
    zero = [0.0, 0.0, 0.0]

    def io():
        states = p.getLinkStates(body, links, computeLinkVelocity=1, computeForwardKinematics=1,
                                 physicsClientId=cid)
        for link, state in zip(links, states):
            p.applyExternalForce(body, link, zero, state[0], p.WORLD_FRAME, physicsClientId=cid)
            p.applyExternalTorque(body, link, zero, p.WORLD_FRAME, physicsClientId=cid)
        p.getJointStates(body, joints, physicsClientId=cid)
    return io


def decomposition(result: dict) -> dict:
    """Where an env step goes, in bare steps, for the single env and per sub-env step of the
    vector env: the ``stepSimulation`` calls (one bare step each), the other PyBullet calls
    (``pybullet_io_us`` per physics step), the compiled wheel-soil step (alone for one rover;
    batched, per rover, in the vector env) and the rest: the Python of the physics loop and of
    the observation, sensing, reward, termination and ``info``."""
    bare, k = result["bare_step_us"], result["physics_steps_per_env_step"]
    out = {}
    for name, total, kernel_us in (
            ("single", result["env_step_to_bare_step_ratio"], result["contact_kernel_us"]),
            ("vector_per_sub_env", result["vector_env_step_to_bare_step_ratio"],
             result["batched_contact_kernel_us_per_rover"])):
        parts = {"step_simulation": float(k), "pybullet_io": k * result["pybullet_io_us"] / bare,
                 "contact_kernel": k * kernel_us / bare}
        parts["python_and_rest"] = total - sum(parts.values())
        out[name] = parts
    return out


def _physics_steps_per_env_step(physics_dt_s: float) -> int:
    """Physics steps of one env step at the env's default control period."""
    return EnvConfig.from_kwargs(physics_dt_s=physics_dt_s).physics_steps_per_control


def _case_c_env(physics_dt_s: float, **kwargs):
    from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

    return RoverSlopeTraverseEnv(physics_dt_s=physics_dt_s, **kwargs)


#: The paper's case C (front 15 deg, rear 15 deg) at 12 rpm in the env's default action scaling
CASE_C_ACTION = ActionScaling().action(np.radians([15.0, 15.0, 15.0, 15.0]),
                                       PAPER_WHEEL_SPEED_RAD_S)


def env_step_ms(steps: int = 1000, physics_dt_s: float = DEFAULT_PHYSICS_DT_S) -> float:
    """Median wall time of one ``RoverSlopeTraverse-v1`` step (0.1 s: 12 physics steps at the
    default 1/120 s) [ms], driving the paper's case C on the nominal condition, resetting at
    episode ends."""
    env = _case_c_env(physics_dt_s)
    try:
        env.reset(seed=0)
        action = CASE_C_ACTION
        times = np.empty(steps)
        for i in range(steps):
            t0 = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(action)
            times[i] = time.perf_counter() - t0
            if terminated or truncated:
                env.reset()
        return float(np.median(times) * 1e3)
    finally:
        env.close()


def paired_env_step_ms(steps: int, physics_dt_s: float, **kwargs) -> tuple[float, float]:
    """Median wall time [ms] of one env step as :func:`env_step_ms` measures it, of the
    default env and of the env with ``kwargs``, the two stepped alternately in the same run so
    that both see the same machine load."""
    envs = [_case_c_env(physics_dt_s), _case_c_env(physics_dt_s, **kwargs)]
    try:
        for env in envs:
            env.reset(seed=0)
        times = np.empty((2, steps))
        for i in range(steps):
            for k, env in enumerate(envs):
                t0 = time.perf_counter()
                _, _, terminated, truncated, _ = env.step(CASE_C_ACTION)
                times[k, i] = time.perf_counter() - t0
                if terminated or truncated:
                    env.reset()
        plain, other = np.median(times, axis=1) * 1e3
        return float(plain), float(other)
    finally:
        for env in envs:
            env.close()


def deformable_env_step_ms(steps: int = 1000, physics_dt_s: float = DEFAULT_PHYSICS_DT_S
                           ) -> tuple[float, float]:
    """:func:`paired_env_step_ms` of ``deformable_terrain=True`` (rover_env.deformable_terrain):
    (plain, deformable) [ms]."""
    return paired_env_step_ms(steps, physics_dt_s, deformable_terrain=True)


def height_map_env_step_ms(steps: int = 1000, physics_dt_s: float = DEFAULT_PHYSICS_DT_S
                           ) -> tuple[float, float]:
    """:func:`paired_env_step_ms` of the same 10 deg slope as a featureless height map (the
    built-in recipes' 10 m x 6 m grid at 5 cm): (plane, height map) [ms], the cost of the
    height and normal lookup under the wheels against the plane's."""
    from rover_env.terrain_generators import TerrainRecipe
    from rover_env.terrain_grid import COURSE_GRID

    return paired_env_step_ms(steps, physics_dt_s, height_map=TerrainRecipe(COURSE_GRID))


#: Sub-envs of the vector env measured for ``vector_env_step_to_bare_step_ratio``.
VECTOR_NUM_ENVS = 16


def vector_env_step_ms(num_envs: int = VECTOR_NUM_ENVS, steps: int = 1000,
                       physics_dt_s: float = DEFAULT_PHYSICS_DT_S) -> float:
    """Median wall time per sub-env step of the native vector env
    (:class:`rover_env.vector.RoverSlopeTraverseVectorEnv`, ``num_envs`` sub-envs driving case
    C on the nominal condition, seeds 0..num_envs-1, same-step autoresets) [ms]: the median
    vector step over ``num_envs``, from about ``steps`` sub-env steps in all."""
    from rover_env.vector import RoverSlopeTraverseVectorEnv

    venv = RoverSlopeTraverseVectorEnv(num_envs, physics_dt_s=physics_dt_s)
    try:
        venv.reset(seed=0)
        action = np.tile(CASE_C_ACTION, (num_envs, 1))
        venv.step(action)  # warm up (numba compiles the batched kernel on its first call)
        times = np.empty(max(steps // num_envs, 5))
        for i in range(times.size):
            t0 = time.perf_counter()
            venv.step(action)
            times[i] = time.perf_counter() - t0
        return float(np.median(times) * 1e3 / num_envs)
    finally:
        venv.close()


def profile_env_step(steps: int = 600, physics_dt_s: float = DEFAULT_PHYSICS_DT_S,
                     top: int = 12) -> list[dict]:
    """The ``top`` functions by own time (cProfile ``tottime``) over ``steps`` env steps of case
    C: name, calls per env step and share of the profiled total, largest first."""
    env = _case_c_env(physics_dt_s)
    try:
        env.reset(seed=0)

        def drive():
            for _ in range(steps):
                _, _, terminated, truncated, _ = env.step(CASE_C_ACTION)
                if terminated or truncated:
                    env.reset()

        drive()  # warm up (numba, caches)
        profiler = cProfile.Profile()
        profiler.runcall(drive)
    finally:
        env.close()
    stats = pstats.Stats(profiler).stats
    total = sum(v[2] for v in stats.values())
    rows = sorted(stats.items(), key=lambda kv: -kv[1][2])[:top]
    return [{"function": f"{Path(file).name}:{line}({name})" if file != "~" else name,
             "calls_per_env_step": calls / steps, "share": tottime / total}
            for (file, line, name), (_, calls, tottime, _, _) in rows]


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.benchmarks.env_step"),
                                     description="coupled vs bare physics step cost")
    parser.add_argument("--steps", type=int_at_least(5), default=4000,
                        help="physics steps of each kind measured")
    parser.add_argument("--env-steps", type=int_at_least(1), default=1000,
                        help="env steps measured")
    parser.add_argument("--physics-dt", type=positive_float, default=DEFAULT_PHYSICS_DT_S,
                        help="physics step [s]; 0.1 s must be a multiple of it")
    parser.add_argument("--profile", action="store_true", help="add the env step's profile")
    parser.add_argument("--profile-steps", type=int_at_least(1), default=600)
    args = parser.parse_args(argv)
    result = run(args.steps, args.physics_dt)
    result["env_step_ms"] = env_step_ms(args.env_steps, args.physics_dt)
    result["physics_steps_per_env_step"] = _physics_steps_per_env_step(args.physics_dt)
    result["env_step_to_bare_step_ratio"] = result["env_step_ms"] * 1e3 / result["bare_step_us"]
    # per sub-env step of the native vector env at VECTOR_NUM_ENVS sub-envs, same bare step
    result["vector_env_step_to_bare_step_ratio"] = vector_env_step_ms(
        VECTOR_NUM_ENVS, args.env_steps, args.physics_dt) * 1e3 / result["bare_step_us"]
    result["decomposition_in_bare_steps"] = decomposition(result)
    # deformable terrain against the same env without it, stepped alternately
    plain_ms, deformable_ms = deformable_env_step_ms(args.env_steps, args.physics_dt)
    result["deformable_env_step_ms"] = deformable_ms
    result["deformable_to_plain_env_step_ratio"] = deformable_ms / plain_ms
    # the height-map lookup against the plane's, stepped alternately
    plane_ms, map_ms = height_map_env_step_ms(args.env_steps, args.physics_dt)
    result["height_map_env_step_ms"] = map_ms
    result["height_map_to_plane_env_step_ratio"] = map_ms / plane_ms
    if args.profile:
        result["profile"] = profile_env_step(args.profile_steps, args.physics_dt)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
