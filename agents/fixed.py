"""Fixed-angle baselines: constant steering angles and wheel speed, the paper's cases.

The agents have Stable-Baselines3's ``predict(observation, state=None, episode_start=None,
deterministic=True) -> (action, state)``, so ``evaluate_policy`` and ``train.evaluate`` take
them like a trained model.
"""

from __future__ import annotations

import math

import numpy as np

from rover_env.envs.slope_traverse import DEFAULT_MAX_STEERING_DEG, DEFAULT_MAX_WHEEL_SPEED_RAD_S

__all__ = ["FixedSteeringAgent", "paper_cases", "PAPER_WHEEL_RPM", "ENV_MAX_STEERING_DEG",
           "ENV_MAX_WHEEL_SPEED_RAD_S"]

PAPER_WHEEL_RPM = 12.0
#: The env's default action scaling (``max_steering_deg``, ``max_wheel_speed_rad_s``).
ENV_MAX_STEERING_DEG = DEFAULT_MAX_STEERING_DEG
ENV_MAX_WHEEL_SPEED_RAD_S = DEFAULT_MAX_WHEEL_SPEED_RAD_S


def _rpm_to_rad_s(rpm: float) -> float:
    return rpm * 2.0 * math.pi / 60.0


class FixedSteeringAgent:
    """Front wheels at ``front_deg``, rear wheels at ``rear_deg`` (positive = left, uphill when
    crossing the slope along +x), all wheels at ``wheel_rpm``, whatever it observes.

    ``max_steering_deg`` and ``max_wheel_speed_rad_s`` must be the env's action scaling (its
    defaults by default). Angles or speeds outside the env's range raise ValueError.
    """

    def __init__(self, front_deg: float, rear_deg: float, wheel_rpm: float = PAPER_WHEEL_RPM,
                 max_steering_deg: float = ENV_MAX_STEERING_DEG,
                 max_wheel_speed_rad_s: float = ENV_MAX_WHEEL_SPEED_RAD_S,
                 name: str | None = None) -> None:
        for field, value, limit in (("front_deg", front_deg, max_steering_deg),
                                    ("rear_deg", rear_deg, max_steering_deg)):
            if not (math.isfinite(value) and abs(value) <= limit):
                raise ValueError(f"{field}={value!r} is invalid: must be within +-{limit} deg")
        speed = _rpm_to_rad_s(wheel_rpm)
        if not (math.isfinite(speed) and abs(speed) <= max_wheel_speed_rad_s + 1e-12):
            raise ValueError(f"wheel_rpm={wheel_rpm!r} is invalid: exceeds "
                             f"max_wheel_speed_rad_s={max_wheel_speed_rad_s} rad/s")
        self.front_deg = float(front_deg)
        self.rear_deg = float(rear_deg)
        self.wheel_rpm = float(wheel_rpm)
        self.name = name or f"fixed_f{front_deg:g}_r{rear_deg:g}_{wheel_rpm:g}rpm"
        steer = np.array([front_deg, front_deg, rear_deg, rear_deg]) / max_steering_deg
        wheels = np.full(4, speed / max_wheel_speed_rad_s)
        self.action = np.clip(np.concatenate([steer, wheels]), -1.0, 1.0).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The constant action (batched when ``observation`` is a batch)."""
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.tile(self.action, (obs.shape[0], 1)), state
        return self.action.copy(), state

    def __repr__(self) -> str:
        return (f"FixedSteeringAgent(front_deg={self.front_deg:g}, rear_deg={self.rear_deg:g}, "
                f"wheel_rpm={self.wheel_rpm:g})")


def paper_cases(wheel_rpm: float = PAPER_WHEEL_RPM, **scaling) -> dict[str, FixedSteeringAgent]:
    """The paper's slope cases as agents: A (0/0), B (15/0), C (15/15), at ``wheel_rpm``."""
    return {
        name: FixedSteeringAgent(f, r, wheel_rpm, name=f"paper_{name}_{wheel_rpm:g}rpm", **scaling)
        for name, (f, r) in {"A": (0.0, 0.0), "B": (15.0, 0.0), "C": (15.0, 15.0)}.items()
    }

