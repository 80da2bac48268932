"""Fixed-angle baselines: constant steering angles and wheel speed, the paper's cases.

The agents have Stable-Baselines3's ``predict(observation, state=None, episode_start=None,
deterministic=True) -> (action, state)``, so ``evaluate_policy`` and ``train.evaluate`` take
them like a trained model.
"""

from __future__ import annotations

import math

import numpy as np

from rover_env.action_scaling import ActionScaling
from rover_env.units import PAPER_WHEEL_RPM, rpm_to_rad_s

__all__ = ["FixedSteeringAgent", "paper_cases", "PAPER_WHEEL_RPM"]


class FixedSteeringAgent:
    """Front wheels at ``front_deg``, rear wheels at ``rear_deg`` (positive = left, uphill when
    crossing the slope along +x), all wheels at ``wheel_rpm``, whatever it observes.

    ``scaling`` must be the env's (``ActionScaling.from_env(env)``; default: the env's default
    scaling). Angles or speeds outside its range raise ValueError.
    """

    def __init__(self, front_deg: float, rear_deg: float, wheel_rpm: float = PAPER_WHEEL_RPM,
                 scaling: ActionScaling | None = None, name: str | None = None) -> None:
        scaling = scaling or ActionScaling()
        limit = scaling.max_steering_deg
        for field, value in (("front_deg", front_deg), ("rear_deg", rear_deg)):
            if not (math.isfinite(value) and abs(value) <= limit):
                raise ValueError(f"{field}={value!r} is invalid: must be within +-{limit} deg")
        speed = rpm_to_rad_s(wheel_rpm)
        if not (math.isfinite(speed) and abs(speed) <= scaling.max_wheel_speed_rad_s + 1e-12):
            raise ValueError(f"wheel_rpm={wheel_rpm!r} is invalid: exceeds "
                             f"max_wheel_speed_rad_s={scaling.max_wheel_speed_rad_s} rad/s")
        self.front_deg = float(front_deg)
        self.rear_deg = float(rear_deg)
        self.wheel_rpm = float(wheel_rpm)
        self.name = name or f"fixed_f{front_deg:g}_r{rear_deg:g}_{wheel_rpm:g}rpm"
        self.action = scaling.action(scaling.front_rear_steering_rad(math.radians(front_deg),
                                                                   math.radians(rear_deg)), speed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The constant action (batched when ``observation`` is a batch)."""
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.tile(self.action, (obs.shape[0], 1)), state
        return self.action.copy(), state

    def __repr__(self) -> str:
        return (f"FixedSteeringAgent(front_deg={self.front_deg:g}, rear_deg={self.rear_deg:g}, "
                f"wheel_rpm={self.wheel_rpm:g})")


def paper_cases(wheel_rpm: float = PAPER_WHEEL_RPM,
                scaling: ActionScaling | None = None) -> dict[str, FixedSteeringAgent]:
    """The paper's slope cases as agents: A (0/0), B (15/0), C (15/15), at ``wheel_rpm``."""
    return {
        name: FixedSteeringAgent(f, r, wheel_rpm, scaling, name=f"paper_{name}_{wheel_rpm:g}rpm")
        for name, (f, r) in {"A": (0.0, 0.0), "B": (15.0, 0.0), "C": (15.0, 15.0)}.items()
    }

