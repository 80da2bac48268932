"""Policies with Stable-Baselines3's ``predict()`` signature: fixed-angle baselines (the
paper's cases and the best fixed angle for a condition), a classical closed-loop controller,
the privileged planner and trained policies, all by name through :func:`make_agent`
(:mod:`agents.registry`). Trained policies are loaded with :mod:`agents.sb3_policy`."""

from .closed_loop import SlipCompensatingController
from .fixed import FixedSteeringAgent, paper_cases
from .registry import AGENT_NAMES, BASELINES, PLANNER, SHIPPED, make_agent, policy_label

__all__ = ["AGENT_NAMES", "BASELINES", "FixedSteeringAgent", "PLANNER", "SHIPPED",
           "SlipCompensatingController", "make_agent", "paper_cases", "policy_label"]
