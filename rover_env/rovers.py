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

__all__ = ["DEFAULT_ROVER", "ROCKER_BOGIE_6WHEEL", "ROVERS", "DifferentialSpec", "RockerSpec", "RoverSpec",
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
        centre_in_base_m: the wheel centre ``(x, y, z)`` in the base frame with every joint at
            zero [m] (a :class:`RoverSpec` needs it: it places the wheels front to rear and
            derives the wheelbase and track; the tests check it against the URDF).
    """

    name: str
    link: str
    joint: str
    steer_link: str | None = None
    steer_joint: str | None = None
    centre_in_base_m: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        _name("name", self.name)
        _name(f"wheel {self.name!r} link", self.link)
        _name(f"wheel {self.name!r} joint", self.joint)
        if self.centre_in_base_m is not None:
            centre = self.centre_in_base_m
            if not isinstance(centre, tuple) or len(centre) != 3:
                raise invalid(f"wheel {self.name!r} centre_in_base_m", centre,
                              "must be a tuple (x, y, z) [m]")
            object.__setattr__(self, "centre_in_base_m", tuple(
                finite(f"wheel {self.name!r} centre_in_base_m", v) for v in centre))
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
    """A passive suspension pivot, a rocker on the body or a bogie on a rocker: its name in
    per-rocker arrays and its URDF link and revolute joint (axis +y, positive pitches the link
    front-down)."""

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
            centre ``wheel_radius_m`` above it and every joint at zero (each wheel's
            ``centre_in_base_m`` z is ``wheel_radius_m - nominal_base_height_m``).
        rocker_pivot_z_in_base_m: height of the rocker pivots in the base frame [m].
        source: where the dimensions and masses come from (one line; the URDF's README in
            ``assets/`` has the table).
        physics_dt_s: the physics step [s] the rover is simulated at unless one is given
            (``SimConfig.for_rover``, the env's ``physics_dt_s``): the largest step at which its
            lightest suspension mode is integrated without chatter.
        soil_damping_n_s_m: the vertical soil damping per wheel [N s/m] it is simulated with
            unless one is given: a damping ratio of about 0.7 of one wheel's share of the
            rover's mass on the soil spring (``2 * 0.7 * sqrt(k m)``).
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
    rocker_pivot_z_in_base_m: float
    source: str = ""
    physics_dt_s: float = 1.0 / 120.0
    soil_damping_n_s_m: float = 300.0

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
                      "physics_dt_s", "soil_damping_n_s_m"):
            positive(field, getattr(self, field))
        finite("rocker_pivot_z_in_base_m", self.rocker_pivot_z_in_base_m)
        for w in self.wheels:
            if w.centre_in_base_m is None:
                raise invalid(f"wheel {w.name!r} centre_in_base_m", None,
                              "must be given for every wheel of a rover")
            height_m = self.nominal_base_height_m + w.centre_in_base_m[2]
            if not math.isclose(height_m, self.wheel_radius_m, rel_tol=1e-9, abs_tol=1e-12):
                raise invalid(f"wheel {w.name!r} centre_in_base_m", w.centre_in_base_m,
                              f"puts the wheel centre {height_m:g} m above flat ground at "
                              f"nominal_base_height_m={self.nominal_base_height_m:g}; it must "
                              f"be wheel_radius_m={self.wheel_radius_m:g}")
        if self.steered_wheels and any(self.wheels[i].centre_in_base_m[0] == 0.0
                                       for i in self.steered_wheels):
            raise invalid("wheels", self.wheel_names, "a steering wheel must sit ahead of or "
                          "behind the base origin (x != 0): its sign says front or rear")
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
    def steer_axle_signs(self) -> tuple[int, ...]:
        """Per steering wheel (order :attr:`steered_wheels`): +1 for a wheel ahead of the base
        origin (a front wheel), -1 behind it (a rear wheel); the action scaling's
        ``front_rear_steering_rad`` steers by it."""
        return tuple(1 if self.wheels[i].centre_in_base_m[0] > 0.0 else -1
                     for i in self.steered_wheels)

    @property
    def wheelbase_m(self) -> float:
        """Wheel-centre spacing front to rear [m] (foremost to rearmost wheel)."""
        xs = [w.centre_in_base_m[0] for w in self.wheels]
        return max(xs) - min(xs)

    @property
    def track_m(self) -> float:
        """Wheel-centre spacing left to right [m]."""
        ys = [w.centre_in_base_m[1] for w in self.wheels]
        return max(ys) - min(ys)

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
    centres = ((0.22, 0.21, -0.25), (0.22, -0.21, -0.25), (-0.22, 0.21, -0.25),
               (-0.22, -0.21, -0.25))
    wheels = tuple(WheelSpec(w, f"{w}_wheel", f"{w}_wheel_joint", f"{w}_steer",
                             f"{w}_steer_joint", centre)
                   for w, centre in zip(corners, centres, strict=True))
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
        rocker_pivot_z_in_base_m=-0.09,
        source="Ishigami et al., section 3.1 and Table 1 (assets/rover/README.md)",
        physics_dt_s=1.0 / 120.0,
        soil_damping_n_s_m=300.0,
    )


def _rocker_bogie_6wheel() -> RoverSpec:
    sides = ("left", "right")
    # wheel centres: front on the rocker, middle and rear on the bogie (assets README table)
    axles = (("front", 0.25), ("middle", 0.0), ("rear", -0.25))
    wheels = []
    for axle, x_m in axles:
        for side, sign in zip(sides, (1.0, -1.0), strict=True):
            w = f"{axle}_{side}"
            steer = (f"{w}_steer", f"{w}_steer_joint") if axle != "middle" else (None, None)
            wheels.append(WheelSpec(w, f"{w}_wheel", f"{w}_wheel_joint", *steer,
                                    centre_in_base_m=(x_m, sign * 0.205, -0.135)))
    rockers = (*(RockerSpec(s, f"{s}_rocker", f"{s}_rocker_joint") for s in sides),
               *(RockerSpec(f"{s}_bogie", f"{s}_bogie", f"{s}_bogie_joint") for s in sides))
    masses = (("body", 6.7),
              *((f"{s}_rocker", 0.4) for s in sides),
              *((f"{s}_bogie", 0.3) for s in sides),
              *((wheels[i].steer_link, 0.25) for i in range(6) if wheels[i].steers),
              *((w.link, 0.4) for w in wheels))
    return RoverSpec(
        name="rocker_bogie_6wheel",
        urdf="rocker_bogie_6wheel/rover.urdf",
        base_link="body",
        wheels=tuple(wheels),
        rockers=rockers,
        differentials=(DifferentialSpec("left", "right", gear_ratio=1.0),),
        wheel_radius_m=0.065,
        wheel_width_m=0.07,
        link_masses_kg=masses,
        mass_kg=11.5,
        nominal_base_height_m=0.20,
        rocker_pivot_z_in_base_m=0.0,
        source=("NASA Mars Pathfinder rover Sojourner: 11.5 kg, 0.63 x 0.48 x 0.28 m, 0.13 m "
                "wheels (assets/rocker_bogie_6wheel/README.md)"),
        # its bogies are light (0.026 kg m^2 about the pivot with their wheels): parked at
        # 1/120 s the rolling direction of their wheels flips every step and the bogies chatter
        physics_dt_s=1.0 / 240.0,
        soil_damping_n_s_m=90.0,
    )


#: The four-wheel, all-wheel-steered rocker test bed of Ishigami et al. (paper section 3.1;
#: ``assets/rover/README.md`` lists every dimension and assumed value): wheel 0.18 m diameter
#: and 0.11 m wide (Table 1), about 35 kg, two rockers joined by a differential.
DEFAULT_ROVER: RoverSpec = _ishigami_4wheel()

#: A six-wheel rocker-bogie rover of the MER/MSL arrangement (rockers joined by a
#: differential, a bogie at each rocker's rear end carrying the middle and rear wheels,
#: steering on the four corner wheels), sized from Sojourner
#: (``assets/rocker_bogie_6wheel/README.md``): 11.5 kg, wheels 0.13 m across and 0.07 m wide.
ROCKER_BOGIE_6WHEEL: RoverSpec = _rocker_bogie_6wheel()

#: The built-in rovers by name.
ROVERS: dict[str, RoverSpec] = {spec.name: spec for spec in (DEFAULT_ROVER, ROCKER_BOGIE_6WHEEL)}


def rover_spec(rover: str | RoverSpec) -> RoverSpec:
    """The spec of a built-in rover's name, or ``rover`` itself if it is a spec."""
    if isinstance(rover, RoverSpec):
        return rover
    try:
        return ROVERS[rover]
    except (KeyError, TypeError):
        raise invalid("rover", rover, f"must be a RoverSpec or one of {sorted(ROVERS)}") from None
