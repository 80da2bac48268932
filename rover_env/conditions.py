"""The benchmark: the named conditions policies are scored on, as data.

A *condition* is one or more *families* of env keyword arguments. Seed ``s`` of a condition is
the episode ``reset(seed=s)`` of the env built from family ``s % len(families)``
(:func:`family_index`, the one rule); every condition is reachable through Gymnasium's registry::

    env = gym.make("rover_env:RoverSlopeTraverse-v1", condition="hard")
    obs, info = env.reset(seed=7)   # the episode train.evaluate scores as seed 7 of "hard"

Keyword arguments given beside ``condition`` override the family's (``physics_dt_s=1/120``,
``render_mode="rgb_array"``, ...), in every family.

* ``nominal``: the paper's 10 deg slope and Table-1 soil, ideal sensing; goal offset (+-0.5 m)
  and start pose (+-0.05 m, +-5 deg) drawn per seed;
* ``randomized``: the training distribution: slopes 5-20 deg, soil factors as in
  ``DEFAULT_SOIL_RANGES``, realistic sensing, traction margin >= :data:`FEASIBLE_MARGIN`;
* ``hard``: feasible but marginal: slopes 5-30 deg, traction margin in
  :data:`HARD_MARGIN_BAND`, realistic sensing;
* ``held-out``: outside the training distribution but feasible, six families cycled by seed
  (:data:`HELD_OUT_FAMILIES`): four soils not trained on (unscaled), a rough slope
  (cross-slope inclination +-5 deg along the traverse) and strong sensor noise and delay.

Beside the report's four, :data:`EXTRA_CONDITIONS` (reachable by name, not in
:data:`CONDITION_NAMES`, so not in the default evaluation): ``held-out-deformable``, the
training distribution on deformable terrain (the rear wheels run in the front wheels' ruts:
``deformable_terrain=True``). A seventh family of ``held-out`` would re-map every seed of it
(seed s plays family s % n): its results and the tests' seed -> family pairs would change, so
the new physics is a separate condition.

The thresholds come from the margin study (``docs/experiments/margin_study.md``): below a
traction margin of 2.0 the controller and the best fixed angle succeed in 1 of 228 episodes;
in the 2.0-2.5 band the controller succeeds on about half.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

__all__ = [
    "Condition",
    "CONDITIONS",
    "CONDITION_NAMES",
    "EXTRA_CONDITIONS",
    "TRAVERSE_CONDITIONS",
    "FEASIBLE_MARGIN",
    "HARD_MARGIN_BAND",
    "HELD_OUT_FAMILIES",
    "MARGIN_BANDS",
    "MARGIN_STUDY_BANDS",
    "family_index",
    "get_condition",
]

#: Traction margin above which the randomized and held-out conditions are drawn.
FEASIBLE_MARGIN = 2.0
#: The hard band: feasible, and the controller succeeds on about half of it.
HARD_MARGIN_BAND = (2.0, 2.5)
#: Traction-margin bands [low, high) of the evaluation report.
MARGIN_BANDS: tuple[tuple[float, float], ...] = (
    (0.0, FEASIBLE_MARGIN), HARD_MARGIN_BAND, (HARD_MARGIN_BAND[1], 3.0), (3.0, 4.0),
    (4.0, math.inf))
#: The margin study's finer bands below the feasible threshold, then the report's.
MARGIN_STUDY_BANDS: tuple[tuple[float, float], ...] = (
    (0.0, 1.0), (1.0, 1.5), (1.5, FEASIBLE_MARGIN), *MARGIN_BANDS[1:])

_FEASIBLE = {"traction_margin_range": (FEASIBLE_MARGIN, math.inf)}
_REALISTIC = {"randomize": True, "sensing": "realistic"}

#: The held-out families, by name: env kwargs of each, in the order seeds cycle through them.
HELD_OUT_FAMILIES: Mapping[str, Mapping[str, Any]] = MappingProxyType({
    **{soil: {"soil": soil, "soil_ranges": {}, **_REALISTIC, **_FEASIBLE}
       for soil in ("lete_sand", "dry_sand_lll", "lunar_nominal",
                    "ishigami_lunar_simulant_slip_sinkage")},
    "rough_slope": {**_REALISTIC, "slope_undulation_deg": 5.0, **_FEASIBLE},
    "strong_sensing": {"randomize": True, "sensing": "strong", **_FEASIBLE},
})


@dataclasses.dataclass(frozen=True)
class Condition:
    """A named benchmark condition: its families of env kwargs, cycled by seed."""

    name: str
    description: str
    families: tuple[Mapping[str, Any], ...]
    family_names: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.families or len(self.families) != len(self.family_names):
            raise ValueError(f"condition {self.name!r}: one name per family, at least one")

    def family_of_seed(self, seed: int) -> int:
        """The family seed ``seed`` is drawn from (:func:`family_index`)."""
        return family_index(seed, len(self.families))

    def env_kwargs(self, seed: int, **overrides: Any) -> dict[str, Any]:
        """The env kwargs of seed ``seed`` (a fresh dict): its family's, updated with
        ``overrides``."""
        return self.family_kwargs(self.family_of_seed(seed), **overrides)

    def family_kwargs(self, index: int, **overrides: Any) -> dict[str, Any]:
        """The env kwargs of family ``index`` (a fresh dict), updated with ``overrides``."""
        return {**_copy(self.families[index]), **overrides}


def family_index(seed: int, n_families: int) -> int:
    """The one rule: seed ``s`` of a condition with ``n`` families is drawn from family
    ``s % n``."""
    if isinstance(seed, bool) or not isinstance(seed, int) and not hasattr(seed, "__index__"):
        raise ValueError(f"seed={seed!r} is invalid: must be an int")
    return int(seed) % n_families


def _copy(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    return {k: dict(v) if isinstance(v, Mapping) else v for k, v in kwargs.items()}


def _condition(name: str, description: str, families: Mapping[str, Mapping[str, Any]]):
    return Condition(name, description,
                     tuple(MappingProxyType(dict(f)) for f in families.values()),
                     tuple(families))


#: The conditions, by name, in the order of the report.
CONDITIONS: Mapping[str, Condition] = MappingProxyType({c.name: c for c in (
    _condition("nominal", "the paper's 10 deg slope, Table-1 soil, ideal sensing; goal offset "
               "and start pose drawn per seed",
               {"nominal": {"slope_deg": 10.0, "soil": "ishigami_lunar_simulant",
                            "randomize": True, "slope_deg_range": None, "soil_ranges": {}}}),
    _condition("randomized", "the training distribution: slopes 5-20 deg, soil factors, "
               "realistic sensing, traction margin >= 2.0",
               {"randomized": {**_REALISTIC, **_FEASIBLE}}),
    _condition("hard", "feasible but marginal: slopes 5-30 deg, traction margin 2.0-2.5, "
               "realistic sensing",
               {"hard": {**_REALISTIC, "slope_deg_range": (5.0, 30.0),
                         "traction_margin_range": HARD_MARGIN_BAND}}),
    _condition("held-out", "outside the training distribution: four soils not trained on, a "
               "rough slope, strong sensing (cycled by seed)", HELD_OUT_FAMILIES),
)})
#: The condition names, in order.
CONDITION_NAMES: tuple[str, ...] = tuple(CONDITIONS)
#: Conditions beside the report's (module docstring): reachable by name, not evaluated by
#: default.
EXTRA_CONDITIONS: Mapping[str, Condition] = MappingProxyType({c.name: c for c in (
    _condition("held-out-deformable", "the training distribution on deformable terrain: the "
               "soil keeps the wheels' ruts (multi-pass; rover_env.deformable_terrain)",
               {"deformable": {**_REALISTIC, **_FEASIBLE, "deformable_terrain": True}}),
)})


_TRAVERSE = {"randomize": True, "soil_ranges": {}, "goal_distance_m": 5.0,
             "goal_tolerance_m": 0.3, "height_scan": True}

#: The traverse's conditions (``rover_env:RoverTraverse-v1``, :mod:`rover_env.envs.traverse`),
#: easiest first: every goal 5 m away at a bearing of +-30 deg, half the episodes with a
#: crater across the straight line, the height scan in the observation. ``traverse-hard`` is where the classical baseline
#: succeeds on about half (docs/experiments/terrain_maps.md).
TRAVERSE_CONDITIONS: Mapping[str, Condition] = MappingProxyType({c.name: c for c in (
    _condition("traverse-easy", "scattered rocks on a 3-8 deg slope, the Table-1 soil, ideal "
               "sensing",
               {"rocky": {**_TRAVERSE, "height_map": "traverse_rocky",
                          "slope_deg_range": (3.0, 8.0)}}),
    _condition("traverse-hard", "craters and rocks on a 5-15 deg slope, the Table-1 soil, "
               "realistic sensing",
               {"cratered": {**_TRAVERSE, "height_map": "traverse_cratered",
                             "slope_deg_range": (5.0, 15.0), "sensing": "realistic"}}),
    _condition("traverse-drifts", "traverse-hard with a quarter of the map under drift sand in "
               "a firm crust (not yet calibrated: the path planner reaches about a quarter of "
               "its goals)",
               {"cratered_drifts": {**_TRAVERSE, "height_map": "traverse_cratered",
                                    "soil_map": "traverse_drifts",
                                    "slope_deg_range": (5.0, 15.0), "sensing": "realistic"}}),
)})


def get_condition(name: str) -> Condition:
    """The condition called ``name`` (:data:`CONDITIONS`, :data:`EXTRA_CONDITIONS` or
    :data:`TRAVERSE_CONDITIONS`); ValueError listing the names if there is none."""
    for table in (CONDITIONS, EXTRA_CONDITIONS, TRAVERSE_CONDITIONS):
        if isinstance(name, str) and name in table:
            return table[name]
    raise ValueError(f"condition={name!r} is invalid: must be one of "
                     f"{[*CONDITION_NAMES, *EXTRA_CONDITIONS, *TRAVERSE_CONDITIONS]}")
