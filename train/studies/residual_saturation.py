"""How often a residual policy's correction sits at its bound (is its authority the limit?).

    python -m train.studies.residual_saturation --policy shipped --condition hard --first-seed 2000 \\
        --episodes 12

Runs a residual policy (``shipped`` or a residual run's model ``.zip``) deterministically on
the seeded episodes of a ``train.evaluate`` condition and prints, per action dimension (four
steering angles, then four wheel speeds), the fraction of control steps on which the network's
residual is beyond ``--threshold`` (default 0.95) in magnitude, i.e. at its +-1 bound, and its
mean. A correction that is mostly at its bound would do more with a larger ``scale``.
"""

from __future__ import annotations

import argparse

import numpy as np

from agents.registry import make_agent
from rover_env import ENV_ID
from rover_env.cli import command_prog, int_at_least
from rover_env.conditions import CONDITION_NAMES


class _RecordingPolicy:
    """The residual network with its clipped outputs kept (the agent's own ``predict`` then
    composes the env action exactly as in evaluation)."""

    def __init__(self, policy) -> None:
        self.policy = policy
        self.residuals: list[np.ndarray] = []

    def predict(self, observation, **kwargs):
        residual, state = self.policy.predict(observation, **kwargs)
        self.residuals.append(np.clip(np.asarray(residual, np.float64).reshape(-1, 8)[0], -1, 1))
        return residual, state


def saturation(policy: str, condition: str, seeds: list[int],
               threshold: float = 0.95) -> dict[str, np.ndarray | float]:
    """Per action dimension: fraction of steps with |residual| > threshold, mean residual; and
    the success rate over the episodes."""
    import gymnasium as gym

    import rover_env  # noqa: F401
    from agents.residual import ResidualAgent
    from agents.rollout import run_episode

    successes = []
    env = gym.make(ENV_ID, condition=condition)
    try:
        agent = make_agent(policy, env)
        if not isinstance(agent, ResidualAgent):
            raise ValueError(f"policy={policy!r} is not a residual policy")
        recorder = agent.residual_policy = _RecordingPolicy(agent.residual_policy)
        for seed in seeds:
            successes.append(run_episode(agent, env, seed=seed)["success"])
    finally:
        env.close()
    r = np.array(recorder.residuals)
    return {"at_bound": (np.abs(r) > threshold).mean(axis=0), "mean": r.mean(axis=0),
            "success": float(np.mean(successes)), "steps": len(r)}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.residual_saturation"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", default="shipped")
    parser.add_argument("--condition", default="hard", choices=list(CONDITION_NAMES))
    parser.add_argument("--first-seed", type=int_at_least(0), default=2000)
    parser.add_argument("--episodes", type=int_at_least(1), default=12)
    parser.add_argument("--threshold", type=float, default=0.95)
    args = parser.parse_args(argv)
    if not 0.0 < args.threshold < 1.0:
        parser.error(f"argument --threshold: {args.threshold!r} is not in (0, 1)")
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    out = saturation(args.policy, args.condition, seeds, args.threshold)
    names = [f"steer_{w}" for w in ("fl", "fr", "rl", "rr")] + [
        f"wheel_{w}" for w in ("fl", "fr", "rl", "rr")]
    print(f"{args.policy} on {args.condition}, seeds {seeds[0]}-{seeds[-1]}: {out['steps']} "
          f"steps, success {out['success']:.2f}")
    for name, frac, mean in zip(names, out["at_bound"], out["mean"]):
        print(f"  {name:9s} |residual| > {args.threshold:g} on {frac:5.1%} of steps, "
              f"mean {mean:+.2f}")
    return out


if __name__ == "__main__":
    main()
