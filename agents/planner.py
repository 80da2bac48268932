"""A privileged sampling-based planner: an upper bound on what the physics allows.

It knows everything a policy does not: the true soil, the slope, the exact state. Every
``replan_steps`` control steps it saves the simulator (``RoverSim.save_state``: PyBullet state,
slip states, clock, motor targets), rolls each candidate behaviour ``horizon_steps`` control steps ahead in the *same*
simulator, restores it, and commits to the best candidate until the next replan (receding
horizon, i.e. sampling-based model-predictive control with a perfect model).

A candidate is a crab angle (all four wheels steered uphill by it) with exact heading hold
(front/rear differential steering ``-k_psi psi`` from the true yaw) at one wheel speed; the
grid spans crab angles -10..45 deg and the nominal and maximum wheel speeds. Its score after
the horizon is the progress along the contour minus ``cross_track_weight`` times the miss
distance at the goal line if the rollout's course were held to it; -inf if the rollout tips
over or leaves the corridor, and below every other score if it would bog down (mean slip or
progress beyond the env's bog-down limits).

Costs ``len(candidates) * horizon_steps / replan_steps`` (= 16 * 20 / 10 = 32) env steps of
simulation per step: an evaluation tool, not a controller. Has SB3's ``predict()`` but needs
the env itself (``PrivilegedPlanner(env)``).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from rover_env.action_scaling import ActionScaling

__all__ = ["PrivilegedPlanner", "DEFAULT_CRAB_DEG"]

DEFAULT_CRAB_DEG = (-10.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0)


class PrivilegedPlanner:
    """Receding-horizon search over crab steering with exact heading hold (module docstring)."""

    def __init__(self, env, crab_deg=DEFAULT_CRAB_DEG, wheel_speeds_rad_s=None,
                 horizon_steps: int = 20, replan_steps: int = 10, k_psi: float = 2.0,
                 cross_track_weight: float = 3.0, name: str = "privileged_planner") -> None:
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
        self.name = name
        self._plan = None
        self._age = 0

    # ------------------------------------------------------------------ behaviour
    def _commands(self, crab_rad: float, wheel_rad_s: float):
        """Steering and wheel commands of a candidate at the current state."""
        psi = self.env.sim.slope_frame()["yaw_rad"]
        lim = self.scaling.max_steering_rad
        corr = -self.k_psi * psi
        front = float(np.clip(crab_rad + corr, -lim, lim))
        rear = float(np.clip(crab_rad - corr, -lim, lim))
        return np.array([front, front, rear, rear]), np.full(4, wheel_rad_s)

    def _rollout_score(self, candidate) -> float:
        env, sim = self.env, self.env.sim
        start = sim.slope_frame()
        slips = []
        for _ in range(self.horizon_steps):
            sim.set_commands(*self._commands(*candidate))
            sim.step(env.physics_steps_per_control)
            f = sim.slope_frame()
            slips.append(float(np.mean(sim.contact.telemetry.slip_ratio)))
            tilt = math.radians(env.max_tilt_deg)
            if (abs(f["roll_rad"]) > tilt or abs(f["pitch_rad"]) > tilt
                    or abs(f["y_m"] - env.goal_y_m) > env.corridor_half_width_m):
                return -math.inf
            if f["x_m"] >= env.goal_x_m:
                break
        dx = f["x_m"] - start["x_m"]
        duration_s = len(slips) * env.control_period_s
        if np.mean(slips) > env.bog_max_slip or dx < env.bog_min_speed_m_s * duration_s:
            return -1e3 + dx  # would bog down: the least bad of these only if nothing else
        if dx <= 1e-3:
            return dx - self.cross_track_weight * abs(f["y_m"] - env.goal_y_m)
        # where this behaviour, held, would cross the goal line
        y_at_goal = f["y_m"] + (f["y_m"] - start["y_m"]) / dx * max(env.goal_x_m - f["x_m"], 0.0)
        return dx - self.cross_track_weight * abs(y_at_goal - env.goal_y_m)

    def _replan(self):
        sim = self.env.sim
        snapshot = sim.save_state()
        scores = []
        try:
            for candidate in self.candidates:
                scores.append(self._rollout_score(candidate))
                sim.restore_state(snapshot)
        finally:
            sim.restore_state(snapshot)
            sim.remove_state(snapshot)
        return self.candidates[int(np.argmax(scores))]

    # ------------------------------------------------------------------ SB3 interface
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The action of the current plan (replanned every ``replan_steps`` calls and at an
        episode start). One env only: the planner steps its own env's simulator."""
        start = episode_start is not None and bool(np.asarray(episode_start).reshape(-1)[0])
        if start or self._plan is None or self._age >= self.replan_steps:
            self._plan = self._replan()
            self._age = 0
        self._age += 1
        steer, wheels = self._commands(*self._plan)
        return self.scaling.action(steer, wheels), state
