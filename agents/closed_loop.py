"""A classical closed-loop slope-traverse controller: course-to-goal crab steering with slip
compensation, heading hold from the gravity vector.

From the observation (no privileged state):

* the **course** of the chassis, ``chi = atan2(v_y, v_x)`` of its body-frame velocity, is the
  direction it actually travels relative to its heading: on a slope it points downhill of the
  heading by the lateral slip;
* the **bearing** of the goal, ``b = atan2(goal_left, goal_ahead)``;
* the **heading error** relative to the contour line, from gravity in the body frame:
  ``psi = atan2(-g_x, -g_y)`` (0 when heading along the contour with downhill on the right,
  positive when turned uphill); undefined on flat ground, where it is switched off.

Steering = crab angle + yaw correction, front wheels ``delta_c + delta_psi``, rear wheels
``delta_c - delta_psi``:

* crab (slip compensation): a PI controller drives the course error ``b - chi`` to zero, i.e.
  it steers all wheels uphill until the rover *travels* towards the goal, whatever it slides;
  the feed-forward term is the measured mean slip angle of the wheels, ``-beta_mean``
  (crab uphill by the slip angle), and the integrator learns what is left;
* yaw hold: a PI controller ``delta_psi = -k_psi psi - k_psi_i integral(psi)`` keeps the body
  along the contour, so the crab angle does the work and the rover does not turn into the slope
  (a turned rover climbs or slides). The integral is needed because a rover crossing a slope
  yaws downhill on its own (docs/simulation.md, "What remains different from the paper").

A rover whose wheels do not all steer (the six-wheel rocker-bogie's middle wheels) cannot fully
crab: its fixed wheels hold the body's heading while the steered ones point elsewhere. Its
controller hands a share of the crab angle to the **heading** (``heading_share``, 0 for a rover
whose wheels all steer): the yaw hold turns the body to ``psi_ref = share * delta_c``, and the
wheels steer the rest, front ``(1 - share) delta_c - k_psi (psi - psi_ref) + ...``, rear
``(1 - share) delta_c + k_psi (psi - psi_ref) - ...``. Share 1 is pure heading steering (the
wheels roll along the body), 0 the crab above.

Wheel speed is constant. Gains (defaults; tuned by hand on the nominal 10 deg condition, then
checked against a 24-candidate grid on the randomized condition with realistic sensing,
``python -m train.studies.tune_controller``, which found none better; see
docs/experiments/controller_tuning.md): ``k_p = 1.0``, ``k_i = 0.5 1/s``, ``k_psi = 3.0``,
``k_psi_i = 1.0 1/s``, integrators clipped to +-30 deg, steering to +-40 deg.
"""

from __future__ import annotations

import math

import numpy as np

from rover_env.action_scaling import ActionScaling
from rover_env.envs.observation import observation_layout, observation_table
from rover_env.rovers import DEFAULT_ROVER, RoverSpec

__all__ = ["FIXED_WHEEL_HEADING_SHARE", "SlipCompensatingController"]

#: The share of the crab angle a rover with fixed (unsteered) wheels takes by its heading
#: (module docstring; docs/experiments/rocker_bogie.md: selected on seeds the reports do not use).
FIXED_WHEEL_HEADING_SHARE = 0.25


class SlipCompensatingController:
    """Closed-loop crab steering towards the goal with slip compensation (module docstring).

    Stateful (the integrator): ``predict`` keeps one integrator per environment of a batch and
    resets it where ``episode_start`` is True (SB3's convention), or on the first call.
    ``scaling`` and ``rover`` are the env's (``ActionScaling.from_env(env)``,
    ``env.unwrapped.config.rover.spec``; default: the default rover's): the action's layout and
    where each block sits in the observation; front and rear steering wheels get the front and
    rear angles.
    """

    def __init__(self, wheel_speed_rad_s: float | None = None, k_p: float = 1.0,
                 k_i_per_s: float = 0.5, k_psi: float = 3.0, k_psi_i_per_s: float = 1.0,
                 control_period_s: float = 0.1, integrator_limit_deg: float = 30.0,
                 steering_limit_deg: float = 40.0, scaling: ActionScaling | None = None,
                 name: str = "closed_loop", rover: RoverSpec | None = None,
                 heading_share: float | None = None) -> None:
        self.scaling = scaling or ActionScaling()
        rover = rover or DEFAULT_ROVER
        if heading_share is None:  # a rover with fixed wheels cannot crab
            heading_share = (0.0 if rover.n_steered == rover.n_wheels
                             else FIXED_WHEEL_HEADING_SHARE)
        if not (isinstance(heading_share, (int, float)) and 0.0 <= heading_share <= 1.0):
            raise ValueError(f"heading_share={heading_share!r} is invalid: must be in [0, 1]")
        self.heading_share = float(heading_share)
        # where each block sits in the observation of the env's rover (default: the default's)
        self._layout = observation_layout(observation_table(rover))
        if wheel_speed_rad_s is None:  # default: the top of the range
            wheel_speed_rad_s = self.scaling.max_wheel_speed_rad_s
        values = dict(wheel_speed_rad_s=wheel_speed_rad_s, k_p=k_p, k_i_per_s=k_i_per_s,
                      k_psi=k_psi, k_psi_i_per_s=k_psi_i_per_s, control_period_s=control_period_s,
                      integrator_limit_deg=integrator_limit_deg,
                      steering_limit_deg=steering_limit_deg)
        for field, value in values.items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{field}={value!r} is invalid: must be finite and >= 0")
        if wheel_speed_rad_s > self.scaling.max_wheel_speed_rad_s:
            raise ValueError(f"wheel_speed_rad_s={wheel_speed_rad_s!r} is invalid: exceeds "
                             f"max_wheel_speed_rad_s={self.scaling.max_wheel_speed_rad_s}")
        self.__dict__.update(values)
        self.name = name
        self._integral_rad: np.ndarray | None = None
        self._yaw_integral_rad: np.ndarray | None = None

    def reset(self, n_envs: int = 1) -> None:
        """Zero the integrators of ``n_envs`` environments."""
        self._integral_rad = np.zeros(n_envs)
        self._yaw_integral_rad = np.zeros(n_envs)

    def integrator_state_rad(self) -> np.ndarray:
        """(n, 2): the course and yaw integrators [rad] of each env of the batch (what a
        residual policy needs to see to know what the controller will do next)."""
        if self._integral_rad is None:
            raise RuntimeError("integrator_state_rad() before the first predict() or reset()")
        return np.stack([self._integral_rad, self._yaw_integral_rad], axis=1)

    def _block(self, obs: np.ndarray, name: str) -> np.ndarray:
        lo, hi = self._layout[name]
        return obs[lo:hi]

    def _act(self, obs: np.ndarray, i: int) -> np.ndarray:
        g = self._block(obs, "gravity_body")
        v = self._block(obs, "linear_velocity_body_m_s")
        goal = self._block(obs, "goal_body_m")
        slip_angle = self._block(obs, "slip_angle_rad")
        bearing = math.atan2(goal[1], goal[0])
        speed = math.hypot(v[0], v[1])
        course = math.atan2(v[1], v[0]) if speed > 0.02 else -float(np.mean(slip_angle))
        error = math.atan2(math.sin(bearing - course), math.cos(bearing - course))
        lim_i = math.radians(self.integrator_limit_deg)
        self._integral_rad[i] = float(np.clip(
            self._integral_rad[i] + self.k_i_per_s * error * self.control_period_s, -lim_i, lim_i))
        crab = -float(np.mean(slip_angle)) + self.k_p * error + self._integral_rad[i]
        downhill = math.hypot(g[0], g[1])
        psi = math.atan2(-g[0], -g[1]) if downhill > math.sin(math.radians(2.0)) else 0.0
        if self.heading_share:  # a share of the crab angle becomes the heading to hold
            psi_ref = self.heading_share * crab
            psi, crab = psi - psi_ref, crab - psi_ref
        self._yaw_integral_rad[i] = float(np.clip(
            self._yaw_integral_rad[i] - self.k_psi_i_per_s * psi * self.control_period_s,
            -lim_i, lim_i))
        yaw_corr = -self.k_psi * psi + self._yaw_integral_rad[i]
        lim = math.radians(self.steering_limit_deg)
        front = float(np.clip(crab + yaw_corr, -lim, lim))
        rear = float(np.clip(crab - yaw_corr, -lim, lim))
        return self.scaling.action(self.scaling.front_rear_steering_rad(front, rear),
                                   self.wheel_speed_rad_s)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """SB3-style predict for one observation (shape (28,)) or a batch (n, 28)."""
        obs = np.asarray(observation, dtype=np.float64)
        batch = obs.reshape(-1, obs.shape[-1])
        n = batch.shape[0]
        if self._integral_rad is None or self._integral_rad.shape[0] != n:
            self.reset(n)
        if episode_start is not None:
            starts = np.asarray(episode_start, dtype=bool).reshape(-1)
            self._integral_rad[starts] = 0.0
            self._yaw_integral_rad[starts] = 0.0
        actions = np.stack([self._act(batch[i], i) for i in range(n)])
        return (actions if obs.ndim == 2 else actions[0]), state
