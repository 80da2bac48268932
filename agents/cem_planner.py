"""A stronger privileged teacher: the cross-entropy method over a continuous plan.

Like :class:`agents.planner.PrivilegedPlanner` it knows the true soil, slope and state and
plans in the env's own simulator (``RoverSim.save_state`` / ``restore_state``), replanning every
``replan_steps`` control steps (receding horizon). Where that planner picks one of 16 constant
behaviours from a grid, this one optimises a *time-varying* plan over the horizon with the
cross-entropy method (CEM):

* **A plan** is ``n_knots`` piecewise-constant segments over ``horizon_steps`` control steps,
  each a crab angle ``c`` (all wheels steered uphill by it), a heading offset ``psi_ref`` and a
  wheel speed ``w``, all continuous within ``crab_range_deg``, ``heading_offset_range_deg`` and
  ``wheel_speed_range_rad_s``. At each control step the commands are the planner's with the
  heading hold shifted: front ``c - k_psi (psi - psi_ref)``, rear ``c + k_psi (psi - psi_ref)``
  (``psi`` the true yaw), clipped to the steering limit; wheels ``w``. With ``psi_ref = 0`` and a
  constant plan this is exactly a grid candidate of the planner.
* **The score** of a rollout is the planner's (progress along the contour minus
  ``cross_track_weight`` times the miss at the goal line if the course were held; ``-inf`` for
  tipping over or leaving the corridor; below everything else for bogging down), so both
  planners optimise the same objective and differ only in what they search.
* **A replan** evaluates (iteration 0) the previous best plan shifted by ``replan_steps`` (its
  last segment repeated), and, with ``grid=True``, the planner's 16 grid candidates, then
  ``iterations`` rounds of ``population`` plans drawn from a Gaussian (clipped to the bounds)
  around the mean of the ``elites`` best plans evaluated so far in this replan (the first
  round's mean: the best of iteration 0, so CEM starts from the better of the warm starts). The
  best plan ever evaluated is executed, so a replan never scores below its warm starts. The
  Gaussian's standard deviation starts at ``init_std`` (crab [deg], heading offset [deg], wheel
  [rad/s]) each replan and is then the elites' (floored at ``min_std_fraction`` of it).

Deterministic: the Gaussian draws come from a ``numpy.random.Generator`` seeded at each episode
start from a copy of the env's ``np_random`` (so from the episode seed; the env's own generator
is not advanced) and ``seed``: the same episode seed gives the same trajectory.

Cost per env step, in env steps of simulation: ``evaluations per replan * horizon_steps /
replan_steps`` with ``1 + iterations * population`` evaluations, 16 more with ``grid=True`` and
at the first replan of an episode (fewer steps when a rollout ends early by tipping, leaving
the corridor or reaching the goal line); the default (population 8, 2 iterations, horizon 20,
replan 10, the grid at the episode start only) is about 34, 1.07x the grid planner's 32, and
``grid=True`` about 64.
:attr:`CEMPlanner.rollout_steps` counts the control steps simulated in rollouts.

Where the candidates run (``backend``, :mod:`agents.candidates`, as for the grid planner):
``"vector"`` (default) runs each batch of candidates together in clones of the env (a
:class:`rover_env.vector.RoverSlopeTraverseVectorEnv` set to the env's state), one batched
physics step for all; ``"sequential"`` rolls them out one after another in the env's own
simulator with ``save_state`` / ``restore_state``. Both give the same scores, hence the same
trajectory (tests/test_cem_planner.py); the vector backend took 0.76x the wall time at 1/240 s
and 0.90x at the default 1/120 s (``python -m train.studies.cem_cost``). It falls back to
sequential for an episode the clones cannot replay (an env reset without a seed). The
measurements behind the defaults: docs/experiments/stronger_teacher.md.

Has SB3's ``predict()`` but needs the env itself (``CEMPlanner(env)``, or
``make_agent("privileged_cem", env)``).
"""

from __future__ import annotations

import copy
import functools
import math

import numpy as np

from rover_env.action_scaling import ActionScaling

from .candidates import CloneRollouts, ended, rollout_sequential, score
from .planner import BACKENDS, DEFAULT_CRAB_DEG, PrivilegedPlanner

__all__ = ["BACKENDS", "CEMPlanner", "CEM_NAME"]

CEM_NAME = "privileged_cem"


def _int_at_least(field: str, value, low: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < low:
        raise ValueError(f"{field}={value!r} is invalid: must be an int >= {low}")
    return int(value)


def _real(field: str, value, low: float | None = None, high: float | None = None,
          open_low: bool = False) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)) or not math.isfinite(float(value)):
        raise ValueError(f"{field}={value!r} is invalid: must be a finite real number")
    v = float(value)
    if low is not None and (v <= low if open_low else v < low):
        raise ValueError(f"{field}={value!r} is invalid: must be {'>' if open_low else '>='} "
                         f"{low:g}")
    if high is not None and v > high:
        raise ValueError(f"{field}={value!r} is invalid: must be <= {high:g}")
    return v


def _range(field: str, value, low: float, high: float) -> tuple[float, float]:
    rule = f"must be a (low, high) pair of finite numbers with {low:g} <= low <= high <= {high:g}"
    try:
        lo, hi = (_real(field, v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{field}={value!r} is invalid: {rule}") from None
    if not (low <= lo <= hi <= high):
        raise ValueError(f"{field}={value!r} is invalid: {rule}")
    return lo, hi


class CEMPlanner:
    """Receding-horizon CEM over piecewise-constant crab, heading offset and wheel speed
    (module docstring)."""

    def __init__(self, env, population: int = 8, iterations: int = 2, elites: int = 3,
                 horizon_steps: int = 20, replan_steps: int = 10, n_knots: int = 2,
                 grid: bool = False, crab_range_deg=(-15.0, 45.0),
                 heading_offset_range_deg=(-20.0, 20.0), wheel_speed_range_rad_s=None,
                 init_std=(10.0, 5.0, 0.5), min_std_fraction: float = 0.1,
                 k_psi: float = 2.0, cross_track_weight: float = 3.0,
                 tolerance_weight: float = 0.0, tolerance_fraction: float = 0.5, seed: int = 0,
                 backend: str = "vector", name: str = CEM_NAME) -> None:
        self.env = env.unwrapped
        self.scaling = ActionScaling.from_env(env)
        self.population = _int_at_least("population", population, 1)
        self.iterations = _int_at_least("iterations", iterations, 0)
        self.elites = _int_at_least("elites", elites, 1)
        if self.iterations > 0 and self.elites > self.population:
            raise ValueError(f"elites={elites!r} is invalid: must be <= population="
                             f"{population!r}")
        self.horizon_steps = _int_at_least("horizon_steps", horizon_steps, 1)
        self.replan_steps = _int_at_least("replan_steps", replan_steps, 1)
        if self.replan_steps > self.horizon_steps:
            raise ValueError(f"replan_steps={replan_steps!r} is invalid: must be <= "
                             f"horizon_steps={horizon_steps!r}")
        self.n_knots = _int_at_least("n_knots", n_knots, 1)
        if self.n_knots > self.horizon_steps:
            raise ValueError(f"n_knots={n_knots!r} is invalid: must be <= horizon_steps="
                             f"{horizon_steps!r}")
        if not isinstance(grid, (bool, np.bool_)):
            raise ValueError(f"grid={grid!r} is invalid: must be a bool")
        self.grid = bool(grid)
        steer_deg = self.scaling.max_steering_deg
        crab = _range("crab_range_deg", crab_range_deg, -steer_deg, steer_deg)
        heading = _range("heading_offset_range_deg", heading_offset_range_deg, -90.0, 90.0)
        if wheel_speed_range_rad_s is None:
            wheel_speed_range_rad_s = (0.5 * self.scaling.nominal_wheel_speed_rad_s,
                                       self.scaling.max_wheel_speed_rad_s)
        wheels = _range("wheel_speed_range_rad_s", wheel_speed_range_rad_s, 0.0,
                        self.scaling.max_wheel_speed_rad_s)
        self.low = np.array([math.radians(crab[0]), math.radians(heading[0]), wheels[0]])
        self.high = np.array([math.radians(crab[1]), math.radians(heading[1]), wheels[1]])
        rule = ("must be three finite numbers >= 0 (crab [deg], heading offset [deg], wheel "
                "speed [rad/s])")
        try:
            std = [_real("init_std", v, 0.0) for v in init_std]
        except (TypeError, ValueError):
            raise ValueError(f"init_std={init_std!r} is invalid: {rule}") from None
        if len(std) != 3:
            raise ValueError(f"init_std={init_std!r} is invalid: {rule}")
        self.init_std = np.array([math.radians(std[0]), math.radians(std[1]), std[2]])
        self.min_std_fraction = _real("min_std_fraction", min_std_fraction, 0.0, 1.0)
        self.k_psi = _real("k_psi", k_psi, 0.0)
        self.cross_track_weight = _real("cross_track_weight", cross_track_weight, 0.0)
        self.tolerance_weight = _real("tolerance_weight", tolerance_weight, 0.0)
        self.tolerance_fraction = _real("tolerance_fraction", tolerance_fraction, 0.0, 1.0)
        self.seed = _int_at_least("seed", seed, 0)
        if backend not in BACKENDS:
            raise ValueError(f"backend={backend!r} is invalid: must be one of {BACKENDS}")
        self.backend = backend
        self._episode = 0
        self.name = name
        # the grid planner: its candidates and its commands (psi_ref = 0)
        self._grid = PrivilegedPlanner(env, crab_deg=DEFAULT_CRAB_DEG,
                                       horizon_steps=self.horizon_steps,
                                       replan_steps=self.replan_steps, k_psi=self.k_psi,
                                       cross_track_weight=self.cross_track_weight,
                                       backend="sequential")
        # the clones: every batch of candidates at once (the grid's 16 + the shifted plan, or
        # a population)
        self._clones = CloneRollouts(env, max(self.population, 1 + len(self._grid.candidates)))
        self._ended_at = functools.partial(ended, self.env)  # (failed, done) at a frame
        # segment of each step of the horizon
        self._segment = np.minimum(np.arange(self.horizon_steps) * self.n_knots
                                   // self.horizon_steps, self.n_knots - 1)
        self._rng: np.random.Generator | None = None
        self._plan: np.ndarray | None = None  # (horizon_steps, 3): the plan being executed
        self._age = 0
        #: control steps simulated in rollouts (and replans) since construction: the cost.
        self.rollout_steps = 0
        self.replans = 0

    # ------------------------------------------------------------------ behaviour
    def step_commands(self, sim, crab_rad: float, psi_ref_rad: float, wheel_rad_s: float):
        """Steering and wheel commands of one plan step (crab angle, reference heading, wheel
        speed) at ``sim``'s current state: what the planner commands and its rollouts
        simulate, public so that a study can hold one plan step on a simulation."""
        psi = sim.slope_frame()["yaw_rad"]
        lim = self.scaling.max_steering_rad
        corr = -self.k_psi * (psi - psi_ref_rad)
        front = float(np.clip(crab_rad + corr, -lim, lim))
        rear = float(np.clip(crab_rad - corr, -lim, lim))
        return (self.scaling.front_rear_steering_rad(front, rear),
                np.full(self.scaling.n_wheels, wheel_rad_s))

    def _expand(self, knots: np.ndarray) -> np.ndarray:
        """(horizon_steps, 3) per-step plan of (n_knots, 3) knots."""
        return knots[self._segment]

    def _knots_of(self, plan: np.ndarray) -> np.ndarray:
        """(n_knots, 3): each segment's mean of a per-step plan."""
        return np.stack([plan[self._segment == k].mean(axis=0) for k in range(self.n_knots)])

    def _miss_cost(self, miss_m: float) -> float:
        """``cross_track_weight`` times the miss at the goal line, plus ``tolerance_weight``
        times what it exceeds ``tolerance_fraction`` of the goal tolerance by (0 by default:
        the grid planner's score)."""
        excess = max(miss_m - self.tolerance_fraction * self.env.config.task.goal_tolerance_m, 0.0)
        return self.cross_track_weight * miss_m + self.tolerance_weight * excess

    def _plan_commands(self, sim, plan: np.ndarray, k: int):
        """Commands of step ``k`` of a per-step plan at ``sim``'s current state."""
        return self.step_commands(sim, *plan[k])

    def _warm_starts(self) -> list[np.ndarray]:
        """Iteration 0: the previous plan shifted by replan_steps, and the grid candidates."""
        starts = []
        if self._plan is not None:
            shifted = np.concatenate([self._plan[self.replan_steps:],
                                      np.repeat(self._plan[-1:], self.replan_steps, axis=0)])
            starts.append(shifted)
        if self.grid or self._plan is None:
            for crab, wheel in self._grid.candidates:
                starts.append(np.tile([crab, 0.0, wheel], (self.horizon_steps, 1)))
        return starts

    def _replan(self) -> np.ndarray:
        sim = self.env.sim
        start = sim.slope_frame()
        snapshot = sim.save_state()
        plans: list[np.ndarray] = []
        scores: list[float] = []
        clones = self.backend == "vector" and self._clones.ready(self._episode)

        def evaluate(batch):
            if clones:
                rollouts = self._clones.rollout(batch, self.horizon_steps, self._plan_commands,
                                                self._ended_at)
            else:
                rollouts = rollout_sequential(self.env, batch, self.horizon_steps,
                                              self._plan_commands, self._ended_at, snapshot)
            self.rollout_steps += sum(len(r.slips) for r in rollouts)
            plans.extend(batch)
            scores.extend(score(self.env, start, r, self._miss_cost) for r in rollouts)

        try:
            evaluate(self._warm_starts())
            mean = self._knots_of(plans[int(np.argmax(scores))])
            std = np.tile(self.init_std, (self.n_knots, 1))
            floor = self.min_std_fraction * std
            for _ in range(self.iterations):
                samples = mean + std * self._rng.standard_normal((self.population, *mean.shape))
                evaluate([self._expand(k) for k in np.clip(samples, self.low, self.high)])
                order = np.argsort(-np.asarray(scores), kind="stable")[:self.elites]
                elite = np.stack([self._knots_of(plans[i]) for i in order])
                mean = elite.mean(axis=0)
                std = np.maximum(elite.std(axis=0), floor)
        finally:
            sim.restore_state(snapshot)
            sim.remove_state(snapshot)
        self.replans += 1
        return plans[int(np.argmax(scores))]

    def close(self) -> None:
        """Close the clone vector env (if any; otherwise closed when collected)."""
        self._clones.close()

    # ------------------------------------------------------------------ SB3 interface
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The action of the current plan (replanned every ``replan_steps`` calls and at an
        episode start). One env only: the planner steps its own env's simulator."""
        start = episode_start is not None and bool(np.asarray(episode_start).reshape(-1)[0])
        if start or self._rng is None:
            # from the env's generator as reset left it, without advancing it
            words = copy.deepcopy(self.env.np_random).integers(0, 2**32, size=4)
            self._rng = np.random.default_rng([self.seed, *words.tolist()])
            self._plan = None
            self._episode += 1
        if self._plan is None or self._age >= self.replan_steps:
            self._plan = self._replan()
            self._age = 0
        step = self._plan[self._age]
        self._age += 1
        steer, wheels = self.step_commands(self.env.sim, *step)
        return self.scaling.action(steer, wheels), state
