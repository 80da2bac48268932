"""Candidate rollouts of the privileged planners: from the env's current state, roll each
candidate behaviour a few control steps ahead and report how it ended, in one of two places.

* :func:`rollout_sequential`: one candidate after another in the env's own simulator, put back
  to a ``RoverSim.save_state`` snapshot after each.
* :class:`CloneRollouts`: the candidates together, each in a sub-env of a
  :class:`rover_env.vector.RoverSlopeTraverseVectorEnv` of clones of the env (built with its
  constructor arguments and reset on its episode seed), every clone set to the env's state
  through a PyBullet state file (``saveBullet`` / ``restoreState(fileName=)``) with the slip
  states, clock, motor targets and a deformable terrain's ruts copied; one batched physics step
  (``SimBatch``) for all of them per control step.

Both give each candidate the same rollout (the clones are the env's state exactly), hence the
planners the same scores and trajectories (tests/test_planner.py, tests/test_cem_planner.py).
A candidate is anything ``commands(sim, candidate, k)`` turns into the steering and wheel
commands of control step ``k`` at ``sim``'s current state; ``ended(frame)`` says after each
step, from the sim's slope frame, whether the rollout failed (tipped over, left the corridor)
and whether it is done (failed or at the goal line).
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pybullet as p

__all__ = ["CloneRollouts", "Rollout", "ended", "rollout_sequential", "score"]

#: commands(sim, candidate, k) -> (steering [rad] (4,), wheel speed [rad/s] (4,))
Commands = Callable[[Any, Any, int], tuple[np.ndarray, np.ndarray]]
#: ended(slope frame) -> (failed, done)
Ended = Callable[[dict], tuple[bool, bool]]


class Rollout(NamedTuple):
    """How one candidate's rollout ended: the slope frame at its last step (the start frame if
    it made none), the mean wheel slip ratio of each control step, and whether it failed."""

    end: dict
    slips: list[float]
    failed: bool


def ended(env, f: dict) -> tuple[bool, bool]:
    """(failed, done) of a rollout in ``env``'s episode at slope frame ``f``: tipped over or out
    of the corridor; or at the goal line."""
    task, episode = env.config.task, env.task.episode
    tilt = math.radians(task.max_tilt_deg)
    failed = (abs(f["roll_rad"]) > tilt or abs(f["pitch_rad"]) > tilt
              or abs(f["y_m"] - episode.goal_y_m) > task.corridor_half_width_m)
    return failed, failed or f["x_m"] >= episode.goal_x_m


def score(env, start: dict, rollout: Rollout, miss_cost: Callable[[float], float]) -> float:
    """The planners' score of a rollout from slope frame ``start``: the progress along the
    contour minus ``miss_cost`` of the miss at the goal line if the rollout's course were held
    to it; -inf if it failed; below every other score if it would bog down (mean slip or
    progress beyond the env's bog-down limits)."""
    end, slips, failed = rollout
    if failed:
        return -math.inf
    task, episode = env.config.task, env.task.episode
    dx = end["x_m"] - start["x_m"]
    duration_s = len(slips) * task.control_period_s
    if np.mean(slips) > task.bog_max_slip or dx < task.bog_min_speed_m_s * duration_s:
        return -1e3 + dx  # would bog down: the least bad of these only if nothing else
    if dx <= 1e-3:
        return dx - miss_cost(abs(end["y_m"] - episode.goal_y_m))
    # where this course, held, would cross the goal line
    y_at_goal = end["y_m"] + (end["y_m"] - start["y_m"]) / dx * max(
        episode.goal_x_m - end["x_m"], 0.0)
    return dx - miss_cost(abs(y_at_goal - episode.goal_y_m))


def rollout_sequential(env, candidates: Sequence, horizon_steps: int, commands: Commands,
                       ended: Ended, snapshot: tuple) -> list[Rollout]:
    """Roll each candidate out in ``env``'s own simulator, restoring ``snapshot`` (its
    ``save_state`` at the current state) after each."""
    sim = env.sim
    start = sim.slope_frame()
    out = []
    for candidate in candidates:
        f, slips, failed = start, [], False
        for k in range(horizon_steps):
            sim.set_commands(*commands(sim, candidate, k))
            sim.step(env.config.physics_steps_per_control)
            f = sim.slope_frame()
            slips.append(float(np.mean(sim.contact.telemetry.slip_ratio)))
            failed, done = ended(f)
            if done:
                break
        out.append(Rollout(f, slips, failed))
        sim.restore_state(snapshot)
    return out


class CloneRollouts:
    """Candidates rolled out together in ``size`` clones of ``env``'s episode (module
    docstring). :meth:`ready` builds the clones for the current episode (anew for each: PyBullet
    keeps every state file a client restored in memory until the client closes, about 30 kB
    each); :meth:`rollout` sets them to the env's state and rolls a batch out. Close with
    :meth:`close`."""

    def __init__(self, env, size: int) -> None:
        self.env = env.unwrapped
        self.size = int(size)
        #: The clone vector env of the current episode, or None.
        self.clones = None
        self._key = None
        self._state_dir: str | None = None
        self._files = 0

    def ready(self, episode: int) -> bool:
        """Whether the clones hold episode ``episode`` (a counter of the caller's) of the env:
        built on its first call for that episode with the env's constructor arguments and
        reset on its episode seed; False if the env was not reset with a seed or a clone's
        episode (its draw, :meth:`_same_episode`) is not the env's. Also checked when the
        clones of ``episode`` exist already, so that a caller who does not count its episodes
        (no ``episode_start``) never rolls out in another episode's clones."""
        env = self.env
        key = (episode, id(env.sim))
        if key == self._key and (self.clones is None or self._same_episode(self.clones.envs[0])):
            return self.clones is not None
        self._key = key
        self.close()
        seed = getattr(env, "np_random_seed", None)
        if seed is None or seed < 0:
            return False
        from rover_env.vector import RoverSlopeTraverseVectorEnv

        kwargs = {k: v for k, v in env.constructor_kwargs.items() if k != "render_mode"}
        self.clones = RoverSlopeTraverseVectorEnv(self.size, max_episode_steps=None, **kwargs)
        self.clones.reset(seed=[int(seed)] * self.size)
        self._state_dir = tempfile.mkdtemp(prefix="planner_clones_")
        ok = all(self._same_episode(c) for c in self.clones.envs)
        if not ok:
            self.close()
        return ok

    def _same_episode(self, clone) -> bool:
        """Whether a clone plays the env's episode: the same draw (slope, soil, traction margin,
        goal, start, the rough slope's phase) and the same soil rows of the wheel contact."""
        env = self.env
        return (clone.task.episode == env.task.episode
                and np.array_equal(clone.sim.contact.soil_rows, env.sim.contact.soil_rows))

    def rollout(self, candidates: Sequence, horizon_steps: int, commands: Commands,
                ended: Ended) -> list[Rollout]:
        """Roll the candidates out from the env's current state, ``size`` at a time (call
        :meth:`ready` first)."""
        main = self.env.sim
        # a new name each time: PyBullet caches a restored state file by its name
        bullet_file = os.path.join(self._state_dir, f"{self._files}.bullet")
        self._files += 1
        p.saveBullet(bullet_file, physicsClientId=main.client_id)
        try:
            return self._rollout(bullet_file, candidates, horizon_steps, commands, ended)
        finally:
            Path(bullet_file).unlink(missing_ok=True)

    def _rollout(self, bullet_file: str, candidates: Sequence, horizon_steps: int,
                 commands: Commands, ended: Ended) -> list[Rollout]:
        env, main = self.env, self.env.sim
        sims = [e.sim for e in self.clones.envs]
        batch = self.clones.sim_batch()
        start = main.slope_frame()
        # slip states, clock, motor targets and a deformable terrain's ruts: what the PyBullet
        # state file does not carry
        step_state = main.step_state()
        n = env.config.physics_steps_per_control
        out: list[Rollout] = []
        for first in range(0, len(candidates), len(sims)):
            part = candidates[first:first + len(sims)]
            for sim in sims[:len(part)]:
                p.restoreState(fileName=bullet_file, physicsClientId=sim.client_id)
                sim.set_step_state(step_state)
            active = [True] * len(part) + [False] * (len(sims) - len(part))
            ends = [start] * len(part)
            slips: list[list[float]] = [[] for _ in part]
            failed = [False] * len(part)
            for k in range(horizon_steps):
                for i, candidate in enumerate(part):
                    if active[i]:
                        sims[i].set_commands(*commands(sims[i], candidate, k))
                batch.step([n if a else 0 for a in active])
                for i in range(len(part)):
                    if not active[i]:
                        continue
                    ends[i] = sims[i].slope_frame()
                    slips[i].append(float(np.mean(sims[i].contact.telemetry.slip_ratio)))
                    failed[i], done = ended(ends[i])
                    active[i] = not done
                if not any(active):
                    break
            out += [Rollout(ends[i], slips[i], failed[i]) for i in range(len(part))]
        return out

    def __del__(self):  # pragma: no cover - best effort, for owners that are not closed
        try:
            self.close()
        except Exception:
            pass

    def close(self) -> None:
        """Close the clone vector env (if any) and remove its state-file folder."""
        if self.clones is not None:
            self.clones.close()
            self.clones = None
        if self._state_dir is not None:
            shutil.rmtree(self._state_dir, ignore_errors=True)
            self._state_dir = None
