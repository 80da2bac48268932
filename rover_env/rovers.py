"""The rover as data: :class:`RoverSpec` names a rover's URDF, its wheels (link and joint names,
which of them steer), the wheel geometry, the link masses and the rocker joints with their
coupling; :data:`ROVERS` holds the built-in specs by name.

Pure data: this module imports neither PyBullet nor Gymnasium. :mod:`rover_env.rover` loads a
spec's URDF and finds its joints and links by the names given here; every per-wheel array of
the package is in the order of ``RoverSpec.wheels``.
"""

from __future__ import annotations

import importlib.resources
import math
import pathlib
from dataclasses import dataclass

from .validation import finite, invalid, positive

__all__ = ["DEFAULT_ROVER", "ROVERS", "DifferentialSpec", "RockerSpec", "RoverSpec",
           "WheelSpec", "rover_spec"]


def _name(field: str, value: object) -> str:
    """A non-empty string, or ValueError naming the field."""
    if not isinstance(value, str) or not value:
        raise invalid(field, value, "must be a non-empty string")
    return value


@dataclass(frozen=True)
class WheelSpec:
    """One wheel: its name in per-wheel arrays, its wheel link and spin joint, and its steering
    link and joint (both None for a wheel that does not steer). Every wheel is driven.

    Args:
        name: e.g. ``"front_left"``.
        link, joint: URDF names of the wheel link and of its continuous spin joint (axis +y:
            positive rate rolls the rover forward).
        steer_link, steer_joint: URDF names of the steering link and its revolute joint (axis
            +z, positive turns the wheel left), or both None.
    """

    name: str
    link: str
    joint: str
    steer_link: str | None = None
    steer_joint: str | None = None

    def __post_init__(self) -> None:
        _name("name", self.name)
        _name(f"wheel {self.name!r} link", self.link)
        _name(f"wheel {self.name!r} joint", self.joint)
        if (self.steer_link is None) != (self.steer_joint is None):
            raise invalid(f"wheel {self.name!r} steer_joint", self.steer_joint,
                          f"steer_link={self.steer_link!r} and steer_joint must both be names "
                          "or both be None")
        if self.steer_link is not None:
            _name(f"wheel {self.name!r} steer_link", self.steer_link)
            _name(f"wheel {self.name!r} steer_joint", self.steer_joint)

    @property
    def steers(self) -> bool:
        """Whether the wheel has a steering joint."""
        return self.steer_joint is not None


@dataclass(frozen=True)
class RockerSpec:
    """A passive rocker (or bogie) pivot: its name in per-rocker arrays and its URDF link and
    revolute joint (axis +y)."""

    name: str
    link: str
    joint: str

    def __post_init__(self) -> None:
        _name("name", self.name)
        _name(f"rocker {self.name!r} link", self.link)
        _name(f"rocker {self.name!r} joint", self.joint)


@dataclass(frozen=True)
class DifferentialSpec:
    """The coupling of two rockers by a differential: PyBullet's gear constraint
    ``gear_ratio * qdot_a + qdot_b = 0`` between rockers ``rocker_a`` and ``rocker_b`` (names
    of :class:`RockerSpec`). ``gear_ratio = 1`` gives ``q_a = -q_b``, which keeps the body
    pitch at the mean of the two rocker pitches."""

    rocker_a: str
    rocker_b: str
    gear_ratio: float = 1.0

    def __post_init__(self) -> None:
        _name("rocker_a", self.rocker_a)
        _name("rocker_b", self.rocker_b)
        if self.rocker_a == self.rocker_b:
            raise invalid("rocker_b", self.rocker_b, "must differ from rocker_a")
        ratio = finite("gear_ratio", self.gear_ratio)
        if ratio == 0.0:
            raise invalid("gear_ratio", self.gear_ratio, "must be non-zero")


@dataclass(frozen=True)
class RoverSpec:
    """A rover described as data.

    Args:
        name: the key in :data:`ROVERS`.
        urdf: the URDF's resource path inside the package data ``rover_env.assets``, e.g.
            ``"rover/rover.urdf"`` (the repository's ``assets/``).
        base_link: the URDF's base link name (the chassis; its frame is the base frame).
        wheels: the wheels, in the order of every per-wheel array.
        rockers: the passive rocker and bogie pivots, in the order of per-rocker arrays.
        differentials: the couplings between rockers.
        wheel_radius_m: wheel radius without grousers [m] (every wheel alike).
        wheel_width_m: wheel width [m].
        link_masses_kg: ``(link name, mass)`` of every link of the URDF, base included.
        mass_kg: total mass [kg]; must equal the sum of ``link_masses_kg``.
        nominal_base_height_m: height of the base frame above flat ground with every wheel
            centre ``wheel_radius_m`` above it and every joint at zero.
        wheelbase_m, track_m: wheel-centre spacing front to rear and left to right [m].
        rocker_pivot_z_in_base_m: height of the rocker pivots in the base frame [m].
    """

    name: str
    urdf: str
    base_link: str
    wheels: tuple[WheelSpec, ...]
    rockers: tuple[RockerSpec, ...]
    differentials: tuple[DifferentialSpec, ...]
    wheel_radius_m: float
    wheel_width_m: float
    link_masses_kg: tuple[tuple[str, float], ...]
    mass_kg: float
    nominal_base_height_m: float
    wheelbase_m: float
    track_m: float
    rocker_pivot_z_in_base_m: float

    def __post_init__(self) -> None:
        _name("name", self.name)
        _name("urdf", self.urdf)
        _name("base_link", self.base_link)
        for field in ("wheels", "rockers", "differentials", "link_masses_kg"):
            if not isinstance(getattr(self, field), tuple):
                raise invalid(field, getattr(self, field), "must be a tuple")
        if not self.wheels:
            raise invalid("wheels", self.wheels, "must name at least one wheel")
        for field, values, kind in (("wheels", self.wheels, WheelSpec),
                                    ("rockers", self.rockers, RockerSpec),
                                    ("differentials", self.differentials, DifferentialSpec)):
            for v in values:
                if not isinstance(v, kind):
                    raise invalid(field, v, f"must hold {kind.__name__} instances")
        for field, names in (("wheels", [w.name for w in self.wheels]),
                             ("rockers", [r.name for r in self.rockers])):
            if len(set(names)) != len(names):
                raise invalid(field, tuple(names), "names must be unique")
        rocker_names = {r.name for r in self.rockers}
        for d in self.differentials:
            for end in (d.rocker_a, d.rocker_b):
                if end not in rocker_names:
                    raise invalid("differentials", d,
                                  f"rocker {end!r} is not one of {sorted(rocker_names)}")
        for field in ("wheel_radius_m", "wheel_width_m", "mass_kg", "nominal_base_height_m",
                      "wheelbase_m", "track_m"):
            positive(field, getattr(self, field))
        finite("rocker_pivot_z_in_base_m", self.rocker_pivot_z_in_base_m)
        links = [self.base_link]
        joints: list[str] = []
        for w in self.wheels:
            links.append(w.link)
            joints.append(w.joint)
            if w.steers:
                links.append(w.steer_link)
                joints.append(w.steer_joint)
        links += [r.link for r in self.rockers]
        joints += [r.joint for r in self.rockers]
        if len(set(links)) != len(links):
            raise invalid("wheels", self.wheels, "link names must be unique (base link included)")
        if len(set(joints)) != len(joints):
            raise invalid("wheels", self.wheels, "joint names must be unique")
        for entry in self.link_masses_kg:
            if (not isinstance(entry, tuple) or len(entry) != 2
                    or not isinstance(entry[0], str)):
                raise invalid("link_masses_kg", entry, "entries must be (link name, mass) pairs")
            positive(f"link_masses_kg[{entry[0]!r}]", entry[1])
        massed = [name for name, _ in self.link_masses_kg]
        if sorted(massed) != sorted(links):
            raise invalid("link_masses_kg", tuple(massed),
                          f"must give the mass of each link exactly once: {sorted(links)}")
        total = math.fsum(m for _, m in self.link_masses_kg)
        if not math.isclose(total, self.mass_kg, rel_tol=1e-9):
            raise invalid("mass_kg", self.mass_kg,
                          f"must equal the sum of link_masses_kg ({total} kg)")

    # ---------------------------------------------------------------- derived
    @property
    def n_wheels(self) -> int:
        """Number of wheels (every wheel is driven)."""
        return len(self.wheels)

    @property
    def wheel_names(self) -> tuple[str, ...]:
        """Wheel names, the order of every per-wheel array."""
        return tuple(w.name for w in self.wheels)

    @property
    def steered_wheels(self) -> tuple[int, ...]:
        """Indices (into :attr:`wheels`) of the wheels that steer."""
        return tuple(i for i, w in enumerate(self.wheels) if w.steers)

    @property
    def n_steered(self) -> int:
        """Number of steering joints."""
        return len(self.steered_wheels)

    @property
    def rocker_names(self) -> tuple[str, ...]:
        """Rocker names, the order of per-rocker arrays."""
        return tuple(r.name for r in self.rockers)

    @property
    def link_count(self) -> int:
        """Number of links of the URDF, base included."""
        return len(self.link_masses_kg)

    def link_mass_kg(self, link: str) -> float:
        """The mass [kg] of a named link."""
        for name, mass in self.link_masses_kg:
            if name == link:
                return mass
        raise invalid("link", link, f"is not a link of rover {self.name!r}")

    @property
    def wheel_link_mass_kg(self) -> float:
        """The lightest wheel link's mass [kg]."""
        return min(self.link_mass_kg(w.link) for w in self.wheels)

    @property
    def urdf_path(self) -> pathlib.Path:
        """The URDF's file path (package data, so an installed wheel finds it too)."""
        return pathlib.Path(str(importlib.resources.files("rover_env.assets").joinpath(
            *self.urdf.split("/"))))


def _ishigami_4wheel() -> RoverSpec:
    corners = ("front_left", "front_right", "rear_left", "rear_right")
    sides = ("left", "right")
    wheels = tuple(WheelSpec(w, f"{w}_wheel", f"{w}_wheel_joint", f"{w}_steer",
                             f"{w}_steer_joint") for w in corners)
    rockers = tuple(RockerSpec(s, f"{s}_rocker", f"{s}_rocker_joint") for s in sides)
    masses = (("body", 22.0),
              *((f"{s}_rocker", 1.5) for s in sides),
              *((f"{w}_steer", 1.5) for w in corners),
              *((f"{w}_wheel", 1.0) for w in corners))
    return RoverSpec(
        name="ishigami_4wheel",
        urdf="rover/rover.urdf",
        base_link="body",
        wheels=wheels,
        rockers=rockers,
        differentials=(DifferentialSpec("left", "right", gear_ratio=1.0),),
        wheel_radius_m=0.09,
        wheel_width_m=0.11,
        link_masses_kg=masses,
        mass_kg=35.0,
        nominal_base_height_m=0.34,
        wheelbase_m=0.44,
        track_m=0.42,
        rocker_pivot_z_in_base_m=-0.09,
    )


#: The four-wheel, all-wheel-steered rocker test bed of Ishigami et al. (paper section 3.1;
#: ``assets/rover/README.md`` lists every dimension and assumed value): wheel 0.18 m diameter
#: and 0.11 m wide (Table 1), about 35 kg, two rockers joined by a differential.
DEFAULT_ROVER: RoverSpec = _ishigami_4wheel()

#: The built-in rovers by name.
ROVERS: dict[str, RoverSpec] = {DEFAULT_ROVER.name: DEFAULT_ROVER}


def rover_spec(rover: str | RoverSpec) -> RoverSpec:
    """The spec of a built-in rover's name, or ``rover`` itself if it is a spec."""
    if isinstance(rover, RoverSpec):
        return rover
    try:
        return ROVERS[rover]
    except (KeyError, TypeError):
        raise invalid("rover", rover, f"must be a RoverSpec or one of {sorted(ROVERS)}") from None
