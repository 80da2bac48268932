"""A privileged sampling-based planner: an upper bound on what the physics allows.

It knows everything a policy does not: the true soil, the slope, the exact state. Every
``replan_steps`` control steps it rolls each candidate behaviour ``horizon_steps`` control steps
ahead from the env's exact state (in clones of the env, or in its own simulator put back
afterwards: ``backend`` below) and commits to the best candidate until the next replan
(receding horizon, i.e. sampling-based model-predictive control with a perfect model).

A candidate is a crab angle (all four wheels steered uphill by it) with exact heading hold
(front/rear differential steering ``-k_psi psi`` from the true yaw) at one wheel speed; the
grid spans crab angles -10..45 deg and the nominal and maximum wheel speeds. Its score after
the horizon is the progress along the contour minus ``cross_track_weight`` times the miss
distance at the goal line if the rollout's course were held to it; -inf if the rollout tips
over or leaves the corridor, and below every other score if it would bog down (mean slip or
progress beyond the env's bog-down limits).

Costs ``len(candidates) * horizon_steps / replan_steps`` (= 16 * 20 / 10 = 32) env steps of
simulation per step: an evaluation tool, not a controller. Where the candidates run
(``backend``, :mod:`agents.candidates`): ``"vector"`` (default) together, in a vector env of 16
clones of the env, one batched physics step for all; ``"sequential"`` one after another in the
env's own simulator with ``save_state`` / ``restore_state``; both give the same trajectory, and
an env not reset with a seed falls back to sequential (``python -m train.studies.cem_cost``
times both). Has SB3's ``predict()`` but needs the env itself (``PrivilegedPlanner(env)``).
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from rover_env.action_scaling import ActionScaling

from .candidates import CloneRollouts, ended, rollout_sequential, score

__all__ = ["BACKENDS", "DEFAULT_CRAB_DEG", "PrivilegedPlanner"]

DEFAULT_CRAB_DEG = (-10.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0)
#: Where the candidates run: in the env's own simulator one after the other, or together in a
#: vector env of clones (agents.candidates).
BACKENDS = ("sequential", "vector")


class PrivilegedPlanner:
    """Receding-horizon search over crab steering with exact heading hold (module docstring)."""

    def __init__(self, env, crab_deg=DEFAULT_CRAB_DEG, wheel_speeds_rad_s=None,
                 horizon_steps: int = 20, replan_steps: int = 10, k_psi: float = 2.0,
                 cross_track_weight: float = 3.0, backend: str = "vector",
                 name: str = "privileged_planner") -> None:
        self.env = env.unwrapped
        self.scaling = ActionScaling.from_env(env)
        if wheel_speeds_rad_s is None:
            wheel_speeds_rad_s = (self.scaling.nominal_wheel_speed_rad_s,
                                  self.scaling.max_wheel_speed_rad_s)
        for field, value in (("horizon_steps", horizon_steps), ("replan_steps", replan_steps)):
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{field}={value!r} is invalid: must be an int >= 1")
        self.candidates = list(itertools.product([math.radians(c) for c in crab_deg],
                                                 [float(w) for w in wheel_speeds_rad_s]))
        self.horizon_steps = horizon_steps
        self.replan_steps = replan_steps
        self.k_psi = float(k_psi)
        self.cross_track_weight = float(cross_track_weight)
        if backend not in BACKENDS:
            raise ValueError(f"backend={backend!r} is invalid: must be one of {BACKENDS}")
        self.backend = backend
        self.name = name
        self._plan = None
        self._age = 0
        self._episode = 0
        self._clones = CloneRollouts(env, len(self.candidates))
        self._ended_at = functools.partial(ended, self.env)  # (failed, done) at a frame
        #: control steps simulated in rollouts since construction: the cost.
        self.rollout_steps = 0

    # ------------------------------------------------------------------ behaviour
    def _commands(self, sim, candidate, k: int = 0):
        """Steering and wheel commands of a candidate (crab [rad], wheel speed [rad/s]) at
        ``sim``'s current state (the same at every step ``k`` of the horizon)."""
        crab_rad, wheel_rad_s = candidate
        psi = sim.slope_frame()["yaw_rad"]
        lim = self.scaling.max_steering_rad
        corr = -self.k_psi * psi
        front = float(np.clip(crab_rad + corr, -lim, lim))
        rear = float(np.clip(crab_rad - corr, -lim, lim))
        return (self.scaling.front_rear_steering_rad(front, rear),
                np.full(self.scaling.n_wheels, wheel_rad_s))

    def _miss_cost(self, miss_m: float) -> float:
        """What a miss of ``miss_m`` at the goal line costs in the score."""
        return self.cross_track_weight * miss_m

    def _replan(self):
        sim = self.env.sim
        start = sim.slope_frame()
        snapshot = sim.save_state()
        try:
            if self.backend == "vector" and self._clones.ready(self._episode):
                rollouts = self._clones.rollout(self.candidates, self.horizon_steps,
                                                self._commands, self._ended_at)
            else:
                rollouts = rollout_sequential(self.env, self.candidates, self.horizon_steps,
                                              self._commands, self._ended_at, snapshot)
        finally:
            sim.restore_state(snapshot)
            sim.remove_state(snapshot)
        self.rollout_steps += sum(len(r.slips) for r in rollouts)
        scores = [score(self.env, start, r, self._miss_cost) for r in rollouts]
        return self.candidates[int(np.argmax(scores))]

    def close(self) -> None:
        """Close the clone vector env (if any; otherwise closed when collected)."""
        self._clones.close()

    # ------------------------------------------------------------------ SB3 interface
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The action of the current plan (replanned every ``replan_steps`` calls and at an
        episode start). One env only: the planner steps its own env's simulator."""
        start = episode_start is not None and bool(np.asarray(episode_start).reshape(-1)[0])
        if start:
            self._episode += 1
        if start or self._plan is None or self._age >= self.replan_steps:
            self._plan = self._replan()
            self._age = 0
        self._age += 1
        steer, wheels = self._commands(self.env.sim, self._plan)
        return self.scaling.action(steer, wheels), state
