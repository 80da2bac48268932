"""Episodes of any agent with SB3's ``predict()`` in Gymnasium envs, with their outcomes: one at a
time (:func:`run_episode`), or several envs in lock-step with one batched physics step for all
(:func:`run_episodes`), which give each seed the same outcome."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

__all__ = ["EPISODE_FIELDS", "EpisodeOutcome", "run_episode", "run_episodes"]

#: The episode's draw, returned with its outcome: outcome name -> field of the env's current
#: episode (``env.unwrapped.task.episode``, read when the episode starts), where the env has one
#: (RoverSlopeTraverse's does).
EPISODE_FIELDS = {"episode_slope_deg": "slope_deg", "episode_traction_margin": "traction_margin",
                  "goal_x_m": "goal_x_m", "goal_y_m": "goal_y_m"}


class EpisodeOutcome(dict):
    """An episode's outcome: a dict whose values keep their full precision (for programs); its
    repr, what ``print`` shows a person, gives floats to 6 significant digits (``'time_s': 15``,
    not ``14.999999999999789``, the sum of the physics steps)."""

    def __repr__(self) -> str:
        return "{" + ", ".join(f"{key!r}: {_readable(value)}" for key, value in self.items()) + "}"


def _readable(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


class _EpisodeLog:
    """What an episode's outcome is computed from, gathered step by step."""

    def __init__(self, env, info: dict, record_trajectory: bool) -> None:
        episode = getattr(getattr(env.unwrapped, "task", None), "episode", None)
        self.episode = {} if episode is None else {
            name: getattr(episode, field) for name, field in EPISODE_FIELDS.items()}
        self.errors = [info["cross_track_error_m"]]
        self.slips: list[float] = []
        self.sinkages = [float(np.max(info["sinkage_m"]))]
        self.record = record_trajectory
        self.xs, self.ys, self.yaws = [info["x_m"]], [info["y_m"]], [info["yaw_rad"]]
        self.total = 0.0

    def add(self, reward: float, info: dict) -> None:
        self.total += float(reward)
        self.errors.append(info["cross_track_error_m"])
        self.slips.append(float(np.mean(info["slip_ratio"])))
        self.sinkages.append(float(np.max(info["sinkage_m"])))
        if self.record:
            self.xs.append(info["x_m"])
            self.ys.append(info["y_m"])
            self.yaws.append(info["yaw_rad"])

    def outcome(self, info: dict, truncated: bool) -> EpisodeOutcome:
        out = EpisodeOutcome({
            "success": bool(info["is_success"]),
            "termination_reason": info["termination_reason"] or (
                "time_limit" if truncated else None),
            "time_s": float(info["time_s"]),
            "mean_cross_track_error_m": float(np.mean(self.errors)),
            "energy_j": float(info["energy_j"]),
            "mean_slip_ratio": float(np.mean(self.slips)),
            "max_sinkage_m": float(np.max(self.sinkages)),
            "return": self.total,
            **self.episode,
        })
        if self.record:
            out.update(x_m=np.array(self.xs), y_m=np.array(self.ys), yaw_rad=np.array(self.yaws))
        return out


def run_episode(agent, env, seed: int | None = None, record_trajectory: bool = False) -> dict:
    """Drive one episode deterministically; ``episode_start`` is True on the first step so that
    stateful agents reset.

    Returns ``success, termination_reason, time_s, mean_cross_track_error_m, energy_j,
    mean_slip_ratio, max_sinkage_m, return``, the episode's draw (:data:`EPISODE_FIELDS`) and,
    with ``record_trajectory``, ``x_m, y_m, yaw_rad`` arrays (one entry per control step, the
    start included), as an :class:`EpisodeOutcome` (a dict printed with rounded floats).
    """
    obs, info = env.reset(seed=seed)
    log = _EpisodeLog(env, info, record_trajectory)
    episode_start = np.array([True])
    done = False
    while not done:
        action, _ = agent.predict(obs, state=None, episode_start=episode_start, deterministic=True)
        episode_start = np.array([False])
        obs, reward, terminated, truncated, info = env.step(action)
        log.add(reward, info)
        done = terminated or truncated
    return log.outcome(info, truncated)


def run_episodes(agents: Sequence, envs: Sequence, seeds: Sequence[int],
                 record_trajectory: Callable[[int], bool] = lambda k: False) -> list[dict]:
    """The episodes of ``seeds`` (episode ``k`` is ``reset(seed=seeds[k])``), played on the
    envs (``gym.make`` envs of :class:`~rover_env.envs.slope_traverse.RoverSlopeTraverseEnv`,
    each with its own agent, ``agents[i]`` for ``envs[i]``) in lock-step
    (:class:`rover_env.vector.LockStep`, the vector env's loop): every env that has an episode
    running takes its agent's action, their physics steps run together (one call of the
    compiled wheel-soil step for all wheels), and an env whose episode ends starts the next
    seed. Each episode's outcome is :func:`run_episode`'s for its seed (the agent reset by
    ``episode_start`` at each episode's first step); ``record_trajectory(k)`` says whether
    episode ``k`` keeps its trajectory. The time limit is each env's ``spec.max_episode_steps``
    (``gym.make``'s ``TimeLimit``). The envs' physics is stepped past their wrappers: an env
    wrapped in anything but ``gym.make``'s ``TimeLimit``, ``OrderEnforcing`` and
    ``PassiveEnvChecker`` is a ValueError (:func:`rover_env.vector.check_lockstep_envs`).
    Envs beyond ``len(seeds)`` are not used. Returns the outcomes in the order of ``seeds``."""
    from rover_env.vector import LockStep, check_lockstep_envs

    if len(agents) != len(envs) or not envs:
        raise ValueError(f"run_episodes needs one agent per env, got {len(agents)} agents and "
                         f"{len(envs)} envs")
    check_lockstep_envs(envs, "run_episodes")
    envs, agents = list(envs)[:len(seeds)], list(agents)[:len(seeds)]  # one per episode at most
    if not envs:
        return []
    lockstep = LockStep(envs, [env.spec.max_episode_steps if env.spec is not None else None
                               for env in envs])
    queue = list(enumerate(seeds))[::-1]
    outcomes: dict[int, dict] = {}
    running: list[dict | None] = [None] * len(envs)

    def start(i: int) -> None:
        if not queue:
            running[i] = None
            return
        k, seed = queue.pop()
        obs, info = lockstep.reset(i, seed=seed)
        running[i] = {"k": k, "obs": obs, "log": _EpisodeLog(envs[i], info, record_trajectory(k))}

    for i in range(len(envs)):
        start(i)
    while any(r is not None for r in running):
        actions = [None if run is None else agents[i].predict(
            run["obs"], state=None, episode_start=np.array([lockstep.elapsed_steps[i] == 0]),
            deterministic=True)[0] for i, run in enumerate(running)]
        for i, result in enumerate(lockstep.step(actions)):
            if result is None:
                continue
            obs, reward, terminated, truncated, info = result
            run = running[i]
            run["obs"] = obs
            run["log"].add(reward, info)
            if terminated or truncated:
                outcomes[run["k"]] = run["log"].outcome(info, truncated)
                start(i)
    return [outcomes[k] for k in range(len(seeds))]
