"""A short soak of the height and soil maps: env steps over every built-in map (the slope task
on each height-map recipe with and without drifts, the height scan on; the three traverse
conditions; the six-wheeler on the hard traverse) under random, bang-bang, flip-flop and zero
actions, counting non-finite and out-of-space observations and rewards.

    python -m train.studies.maps_smoke --steps 100000 --seed 0

The full soak of the traverse (1M steps, ``rover_env.soak``) is not yet written; this is the
check until it is (docs/experiments/terrain_maps.md). Prints one JSON line.
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import numpy as np

from rover_env.cli import command_prog, int_at_least

#: Steps of one episode's action mode before the env is rebuilt on the next configuration.
STEPS_PER_ENV = 400
MODES = ("random", "bang_bang", "flip_flop", "zero")


def configurations() -> list[tuple[str, dict]]:
    """(env id, keywords) of every built-in map configuration."""
    from rover_env import ENV_ID, TRAVERSE_ENV_ID
    from rover_env.conditions import TRAVERSE_CONDITIONS
    from rover_env.terrain_generators import TERRAIN_RECIPES

    out = [(TRAVERSE_ENV_ID, {"condition": c}) for c in TRAVERSE_CONDITIONS]
    out += [(ENV_ID, {"height_map": h, "soil_map": s, "randomize": True, "height_scan": True})
            for h in TERRAIN_RECIPES if not h.startswith("traverse") for s in (None, "drifts")]
    out.append((TRAVERSE_ENV_ID, {"condition": "traverse-hard", "rover": "rocker_bogie_6wheel",
                                  "height_scan": True}))
    return out


def _action(mode: str, i: int, env, rng: np.random.Generator) -> np.ndarray:
    shape = env.action_space.shape
    if mode == "random":
        return rng.uniform(-1.0, 1.0, shape).astype(np.float32)
    if mode == "bang_bang":
        return np.sign(rng.uniform(-1.0, 1.0, shape)).astype(np.float32)
    if mode == "flip_flop":
        return np.full(shape, 1.0 if (i // 10) % 2 else -1.0, dtype=np.float32)
    return np.zeros(shape, dtype=np.float32)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.maps_smoke"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int_at_least(1), default=100000)
    parser.add_argument("--seed", type=int_at_least(0), default=0)
    args = parser.parse_args(argv)

    import gymnasium as gym

    rng = np.random.default_rng(args.seed)
    configs = configurations()
    counts = collections.Counter()
    ends: collections.Counter = collections.Counter()
    t0 = time.perf_counter()
    k = 0
    while counts["steps"] < args.steps:
        env_id, kwargs = configs[k % len(configs)]
        mode = MODES[(k // len(configs)) % len(MODES)]
        env = gym.make(env_id, **kwargs)
        try:
            env.reset(seed=int(rng.integers(2**31)))
            for i in range(min(STEPS_PER_ENV, args.steps - counts["steps"])):
                obs, reward, terminated, truncated, info = env.step(_action(mode, i, env, rng))
                counts["steps"] += 1
                if not (np.all(np.isfinite(obs)) and np.isfinite(reward)):
                    counts["non_finite"] += 1
                elif not env.observation_space.contains(obs):
                    counts["out_of_space"] += 1
                if terminated or truncated:
                    ends[info["termination_reason"] or "time_limit"] += 1
                    env.reset(seed=int(rng.integers(2**31)))
        except Exception:  # noqa: BLE001 - counted, the run goes on
            counts["exceptions"] += 1
        finally:
            env.close()
        k += 1
    result = {"steps": counts["steps"], "envs": k, "configurations": len(configs),
              "non_finite": counts["non_finite"], "out_of_space": counts["out_of_space"],
              "exceptions": counts["exceptions"], "ends": dict(sorted(ends.items())),
              "wall_time_s": round(time.perf_counter() - t0, 1)}
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
