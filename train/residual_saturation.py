"""How often a residual policy's correction sits at its bound (is its authority the limit?).

    python -m train.residual_saturation --policy shipped --condition hard --first-seed 2000 \\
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

from rover_env.cli import int_at_least

from .evaluate import CONDITIONS, ENV_ID, make_agent


def saturation(policy: str, condition: str, seeds: list[int],
               threshold: float = 0.95) -> dict[str, np.ndarray | float]:
    """Per action dimension: fraction of steps with |residual| > threshold, mean residual; and
    the success rate over the episodes."""
    import gymnasium as gym

    import rover_env  # noqa: F401
    from agents.residual import ResidualAgent, combine

    residuals, successes = [], []
    envs = [gym.make(ENV_ID, **kwargs) for kwargs in CONDITIONS[condition]]
    try:
        agent = make_agent(policy, envs[0])
        if not isinstance(agent, ResidualAgent):
            raise ValueError(f"policy={policy!r} is not a residual policy")
        for seed in seeds:
            env = envs[seed % len(envs)]
            obs, _ = env.reset(seed=seed)
            start, done, info = np.array([True]), False, {}
            while not done:
                net_obs, base = agent.observation_builder(np.asarray(obs, np.float64), start)
                start = np.array([False])
                residual, _ = agent.residual_policy.predict(net_obs, deterministic=True)
                residual = np.clip(np.asarray(residual, np.float64).reshape(base.shape), -1, 1)
                residuals.append(residual[0])
                obs, _, terminated, truncated, info = env.step(
                    combine(base, residual, agent.scale)[0])
                done = terminated or truncated
            successes.append(bool(info.get("is_success")))
    finally:
        for env in envs:
            env.close()
    r = np.array(residuals)
    return {"at_bound": (np.abs(r) > threshold).mean(axis=0), "mean": r.mean(axis=0),
            "success": float(np.mean(successes)), "steps": len(r)}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog="python -m train.residual_saturation",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", default="shipped")
    parser.add_argument("--condition", default="hard", choices=list(CONDITIONS))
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
