"""The configs an env is built from: the one of its keyword arguments or ``config=``, or, with
``condition=``, one per family of the benchmark condition.

``condition`` is a name of :data:`rover_env.conditions.CONDITIONS` or ``EXTRA_CONDITIONS``
(another name is a ``ValueError`` listing them); the env takes each family's keyword arguments,
and keyword arguments given beside ``condition`` override the family's, in every family
(``condition="hard", physics_dt_s=1/120``). Its ``reset(seed=s)`` plays family
``condition.family_of_seed(s)``; ``reset()`` without a seed draws the family uniformly from
``np_random`` (after seeding it, before the episode's own draws; single-family conditions draw
nothing).

One env holds one simulation, one pair of spaces and one control loop for all its families, so
the families must agree on what those are built from: :data:`FAMILY_SHARED_SETTINGS` (else a
``ValueError``). They may differ in what an episode may change (slope, soil, sensing, the task's
ranges).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..conditions import Condition, get_condition
from ..config import EnvConfig, RenderConfig, RoverConfig

__all__ = ["FAMILY_SHARED_SETTINGS", "family_configs"]

#: The keywords the families of one condition env must agree on: the rover (its spec, action
#: scaling and wheels), the simulation (physics step, numerical settings), the control loop and
#: the renderer are built once per env, not per episode.
FAMILY_SHARED_SETTINGS: tuple[str, ...] = (
    *RoverConfig.keywords(), "physics_dt_s", "sim_config", "control_period_s",
    *RenderConfig.keywords())


def family_configs(config: EnvConfig | None, condition: str | None, kwargs: Mapping[str, Any]
                   ) -> tuple[Condition | None, tuple[EnvConfig, ...]]:
    """The condition (or None) and the config of each of its families (without a condition,
    the one config of ``config`` or of the keyword arguments ``kwargs``). ValueError for
    ``config`` beside keyword arguments or ``condition``, for an invalid family, and for
    families that differ in a :data:`FAMILY_SHARED_SETTINGS` keyword."""
    if condition is None:
        if config is None:
            return None, (EnvConfig.from_kwargs(**kwargs),)
        if kwargs:
            raise ValueError(
                f"RoverSlopeTraverseEnv takes either config= or keyword arguments, not "
                f"both (got config and {sorted(kwargs)}); for a variation of a config use "
                "config.with_kwargs(...) or dataclasses.replace(config, <section>=...)"
            )
        if not isinstance(config, EnvConfig):
            raise ValueError(f"config={config!r} is invalid: must be an EnvConfig "
                             "(rover_env.config)")
        return None, (config,)
    if config is not None:
        raise ValueError(f"RoverSlopeTraverseEnv takes either config= or condition=, not both "
                         f"(got config and condition={condition!r}); keyword arguments beside "
                         "condition= override its families'")
    cond = get_condition(condition)
    configs = []
    for index, family in enumerate(cond.family_names):
        try:
            configs.append(EnvConfig.from_kwargs(**cond.family_kwargs(index, **kwargs)))
        except ValueError as e:
            raise ValueError(f"condition={cond.name!r}, family {family!r}: {e}") from e
    family_kwargs = [c.to_kwargs() for c in configs]
    for name in FAMILY_SHARED_SETTINGS:
        values = [kw[name] for kw in family_kwargs]
        if any(v != values[0] for v in values[1:]):
            by_family = ", ".join(f"{f}: {v!r}" for f, v in zip(cond.family_names, values,
                                                                 strict=True))
            raise ValueError(
                f"condition={cond.name!r}: its families differ in {name} ({by_family}); the "
                f"families of one env must agree on {', '.join(FAMILY_SHARED_SETTINGS)}")
    return cond, tuple(configs)
