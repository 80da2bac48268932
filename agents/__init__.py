"""Policies with Stable-Baselines3's ``predict()`` signature: fixed-angle baselines (the
paper's cases and the best fixed angle for a condition) and a classical closed-loop
controller. Trained policies are loaded with :mod:`agents.sb3_policy`."""

from .closed_loop import SlipCompensatingController
from .fixed import FixedSteeringAgent, paper_cases

__all__ = ["FixedSteeringAgent", "SlipCompensatingController", "paper_cases"]
