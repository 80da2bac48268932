"""The mapping between the env's normalized actions and the rover's actuator commands.

One :class:`ActionScaling` is shared by the env and every agent (``ActionScaling.from_env(env)``),
so an agent never assumes the env's defaults.

Actions are ``Box(-1, 1, (n_steered + n_wheels,))``: one steering angle per steering wheel, then
one speed per wheel, in the order of the rover's spec (:mod:`rover_env.rovers`); the paper's
rover has ``(8,)``: four steering angles, then four wheel speeds.

* steering: ``angle = a * max_steering_rad`` (linear, 0 = straight);
* wheel speed, piecewise linear through the nominal speed so that the zero action drives:
  ``a = -1 -> -max``, ``a = 0 -> nominal``, ``a = +1 -> +max``. Full reverse and full speed stay
  reachable; a freshly initialized Gaussian policy (mean 0) drives forward at the nominal speed
  instead of standing still (which the bog-down rule ends).

Out-of-range actions are clipped to [-1, 1]. The largest steering angle and wheel speed an
action may map to are the actuators' limits (:mod:`rover_env.rover`): the steering joint limit
(90 deg) and the motor's speed limit (3 rad/s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .rover import STEER_LIMIT_RAD, WHEEL_MAX_SPEED_RAD_S
from .rovers import DEFAULT_ROVER
from .units import PAPER_WHEEL_SPEED_RAD_S
from .validation import finite, invalid, is_int

__all__ = ["ActionScaling", "DEFAULT_MAX_STEERING_DEG", "DEFAULT_MAX_WHEEL_SPEED_RAD_S",
           "DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S", "PAPER_WHEEL_SPEED_RAD_S",
           "MAX_STEERING_DEG"]

DEFAULT_MAX_STEERING_DEG = 45.0
DEFAULT_MAX_WHEEL_SPEED_RAD_S = 2.5
#: The paper's 12 rpm (``rover_env.units``; re-exported here).
DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S = PAPER_WHEEL_SPEED_RAD_S
#: Largest ``max_steering_deg``: the steering joint limit.
MAX_STEERING_DEG = math.degrees(STEER_LIMIT_RAD)


@dataclasses.dataclass(frozen=True)
class ActionScaling:
    """Action <-> command mapping (see the module docstring).

    Attributes:
        max_steering_deg: steering angle at action +-1 [deg], in (0, 90] (the steering joint
            limit, ``MAX_STEERING_DEG``).
        max_wheel_speed_rad_s: wheel speed at action +-1 [rad/s], in (0, 3] (the motor limit,
            ``rover_env.rover.WHEEL_MAX_SPEED_RAD_S``).
        nominal_wheel_speed_rad_s: wheel speed at action 0 [rad/s], in [0, max).
        n_steered, n_wheels: steering actions and wheel actions (the rover spec's
            ``n_steered`` and ``n_wheels``; the default rover's by default).
        steer_axle_signs: per steering action, +1 for a front wheel and -1 for a rear one (the
            spec's ``steer_axle_signs``); None: the first half front, the rest rear (the order
            of the built-in rovers). :meth:`front_rear_steering_rad` reads it.
    """

    max_steering_deg: float = DEFAULT_MAX_STEERING_DEG
    max_wheel_speed_rad_s: float = DEFAULT_MAX_WHEEL_SPEED_RAD_S
    nominal_wheel_speed_rad_s: float = DEFAULT_NOMINAL_WHEEL_SPEED_RAD_S
    n_steered: int = DEFAULT_ROVER.n_steered
    n_wheels: int = DEFAULT_ROVER.n_wheels
    steer_axle_signs: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        # each field in turn; the messages quote the value given
        steer, top, nominal = (self.max_steering_deg, self.max_wheel_speed_rad_s,
                               self.nominal_wheel_speed_rad_s)
        if not 0.0 < finite("max_steering_deg", steer) <= MAX_STEERING_DEG:
            raise invalid("max_steering_deg", steer, f"must be in (0, {MAX_STEERING_DEG:g}] deg "
                          "(the steering joint limit)")
        if not 0.0 < finite("max_wheel_speed_rad_s", top) <= WHEEL_MAX_SPEED_RAD_S:
            raise invalid("max_wheel_speed_rad_s", top, f"must be in (0, "
                          f"{WHEEL_MAX_SPEED_RAD_S:g}] rad/s (the motor limit)")
        if not 0.0 <= finite("nominal_wheel_speed_rad_s", nominal) < top:
            raise invalid("nominal_wheel_speed_rad_s", nominal,
                          f"must be in [0, max_wheel_speed_rad_s={float(top)!r})")
        for name in ("max_steering_deg", "max_wheel_speed_rad_s", "nominal_wheel_speed_rad_s"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name, low in (("n_steered", 0), ("n_wheels", 1)):
            count = getattr(self, name)
            if not is_int(count) or count < low:
                raise invalid(name, count, f"must be an int >= {low}")
            object.__setattr__(self, name, int(count))
        signs = self.steer_axle_signs
        if signs is None:
            front = (self.n_steered + 1) // 2
            signs = (1,) * front + (-1,) * (self.n_steered - front)
        elif (not isinstance(signs, (tuple, list)) or len(signs) != self.n_steered
              or any(isinstance(v, bool) or v not in (1, -1) for v in signs)):
            raise invalid("steer_axle_signs", signs,
                          f"must be {self.n_steered} values, each +1 (front) or -1 (rear)")
        object.__setattr__(self, "steer_axle_signs", tuple(int(v) for v in signs))

    @property
    def action_dim(self) -> int:
        """Length of an action: the steering actions, then the wheel actions."""
        return self.n_steered + self.n_wheels

    @property
    def max_steering_rad(self) -> float:
        return math.radians(self.max_steering_deg)

    @classmethod
    def from_env(cls, env) -> ActionScaling:
        """The scaling of an env (unwrapping Gymnasium wrappers)."""
        scaling = getattr(getattr(env, "unwrapped", env), "action_scaling", None)
        if not isinstance(scaling, cls):
            raise ValueError(f"env={env!r} has no action_scaling (not a RoverSlopeTraverse env)")
        return scaling

    # ------------------------------------------------------------------ actions -> commands
    def steering_rad(self, action) -> np.ndarray:
        """Steering angles [rad] of steering actions (clipped to [-1, 1])."""
        return np.clip(np.asarray(action, dtype=float), -1.0, 1.0) * self.max_steering_rad

    def wheel_speed_rad_s(self, action) -> np.ndarray:
        """Wheel speeds [rad/s] of wheel actions (clipped to [-1, 1])."""
        a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        nom, top = self.nominal_wheel_speed_rad_s, self.max_wheel_speed_rad_s
        return np.where(a >= 0.0, nom + a * (top - nom), nom + a * (top + nom))

    def commands(self, action) -> tuple[np.ndarray, np.ndarray]:
        """(steering_rad (n_steered,), wheel_speed_rad_s (n_wheels,)) of an (action_dim,)
        action."""
        a = np.asarray(action, dtype=float)
        k = self.n_steered
        return self.steering_rad(a[..., :k]), self.wheel_speed_rad_s(a[..., k:])

    def front_rear_steering_rad(self, front_rad: float, rear_rad: float) -> np.ndarray:
        """Steering angles [rad], shape (n_steered,), with every front steering wheel at
        ``front_rad`` and every rear one at ``rear_rad``: how the paper's fixed-angle cases and
        the controllers (a crab angle with a front/rear yaw correction) steer any rover."""
        return np.where(np.array(self.steer_axle_signs) > 0, float(front_rad), float(rear_rad))

    # ------------------------------------------------------------------ commands -> actions
    def steering_action(self, steering_rad) -> np.ndarray:
        """Actions of steering angles [rad] (clipped to [-1, 1])."""
        return np.clip(np.asarray(steering_rad, dtype=float) / self.max_steering_rad, -1.0, 1.0)

    def wheel_action(self, wheel_speed_rad_s) -> np.ndarray:
        """Actions of wheel speeds [rad/s] (clipped to [-1, 1]); inverse of wheel_speed_rad_s."""
        w = np.asarray(wheel_speed_rad_s, dtype=float)
        nom, top = self.nominal_wheel_speed_rad_s, self.max_wheel_speed_rad_s
        a = np.where(w >= nom, (w - nom) / (top - nom), (w - nom) / (top + nom))
        return np.clip(a, -1.0, 1.0)

    def action(self, steering_rad, wheel_speed_rad_s) -> np.ndarray:
        """The (action_dim,) float32 action of the steering angles and the wheel speeds (each
        broadcast to n_steered and n_wheels)."""
        steer = np.broadcast_to(self.steering_action(steering_rad), (self.n_steered,))
        wheels = np.broadcast_to(self.wheel_action(wheel_speed_rad_s), (self.n_wheels,))
        return np.concatenate([steer, wheels]).astype(np.float32)
