"""Procedural height maps: a tilted plane, craters, dunes and rocks, and a recipe that sums them.

Each generator is a pure function of its parameters and (for the random ones) a
``np.random.Generator``, and returns the heights [m] of a
:class:`~rover_env.terrain_grid.TerrainGrid` as a float32 array (ny, nx); the same generator
state gives the same map. The parameters of each feature live in a frozen dataclass that
validates them (:class:`CraterField`, :class:`DuneField`, :class:`RockField`), and
:class:`TerrainRecipe` holds a grid, a base slope and the chosen features: hashable, so that it
can sit in a frozen config, with ``build(rng)`` giving the :class:`HeightMapTerrain`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .height_map import HeightMapTerrain
from .terrain import MAX_SLOPE_RAD
from .terrain_grid import COURSE_GRID, TRAVERSE_GRID, TerrainGrid
from .validation import bounded, finite, invalid, non_negative, pair, positive

__all__ = ["plane", "craters", "sample_craters", "dunes", "rocks", "sample_rocks",
           "CraterField", "DuneField", "RockField", "TerrainRecipe",
           "sample_power_law", "MAX_DUNE_LEE_SLOPE_DEG", "TERRAIN_RECIPES"]

#: Steepest lee face a dune profile may have [deg]: the angle of repose of dry sand (30-35 deg;
#: a slip face steeper than that avalanches).
MAX_DUNE_LEE_SLOPE_DEG = 34.0


def _node_xy(grid: TerrainGrid, rows: slice = slice(None), cols: slice = slice(None)):
    """World x (1, n) and y (m, 1) of a window of the grid's nodes (broadcastable)."""
    return grid.node_x_m()[cols][None, :], grid.node_y_m()[rows][:, None]


def sample_power_law(rng: np.random.Generator, n: int, d_min: float, d_max: float,
                     exponent: float) -> np.ndarray:
    """``n`` sizes in [d_min, d_max] whose cumulative count follows N(>D) ∝ D^-exponent
    (a Pareto law truncated at d_max), by inverting its CDF."""
    u = rng.random(n)
    ratio = (d_min / d_max) ** exponent
    return d_min * (1.0 - u * (1.0 - ratio)) ** (-1.0 / exponent)


def _check_grid(grid) -> TerrainGrid:
    if not isinstance(grid, TerrainGrid):
        raise invalid("grid", grid, "must be a TerrainGrid")
    return grid


def _check_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise invalid("rng", rng, "must be a numpy.random.Generator (np.random.default_rng)")
    return rng


def _as_float_fields(obj, names) -> None:
    for name in names:
        object.__setattr__(obj, name, finite(name, getattr(obj, name)))


def _as_range(obj, name: str, low_limit: float = 0.0) -> None:
    low, high = pair(name, getattr(obj, name))
    if low <= low_limit:
        raise invalid(name, getattr(obj, name), f"low must be > {low_limit:g}")
    object.__setattr__(obj, name, (low, high))


# ---------------------------------------------------------------------- plane
def plane(grid: TerrainGrid, slope_deg: float = 0.0) -> np.ndarray:
    """z = y tan(slope): the plane of :class:`~rover_env.terrain.SlopeTerrain` (contours along
    +x, downhill towards -y, through the world origin), ``slope_deg`` in [0, 60)."""
    grid = _check_grid(grid)
    slope_deg = bounded("slope_deg", slope_deg, 0.0, math.degrees(MAX_SLOPE_RAD), " deg",
                        high_open=True)
    _, y = _node_xy(grid)
    z = np.broadcast_to(y * math.tan(math.radians(slope_deg)), grid.shape)
    return np.ascontiguousarray(z, dtype=np.float32)


# ---------------------------------------------------------------------- craters
@dataclass(frozen=True)
class CraterField:
    """Simple (bowl-shaped) impact craters with a power-law size-frequency distribution.

    Planetary crater populations are described by their cumulative size-frequency distribution
    (SFD), the number of craters per area larger than D, N(>D) ∝ D^-b; small fresh craters on
    the Moon and Mars follow b ≈ 2 to 3 (Shoemaker 1965; Neukum, Ivanov & Hartmann 2001), and a
    surface in equilibrium (saturation, small craters on old mare) b ≈ 2 (Gault 1970). The
    shape is that of fresh simple craters (Pike 1977): a paraboloid bowl of depth
    ``depth_ratio`` D below the rim crest, a rim raised ``rim_height_ratio`` D above the
    surroundings, and ejecta outside the rim thinning as (r / R)^-3 (McGetchin, Settle & Head
    1973), tapered to zero at ``ejecta_extent_radii`` R. Overlapping craters add.

    Attributes:
        density_per_m2: craters with D >= d_min per square metre (> 0).
        diameter_range_m: (d_min, d_max) [m], 0 < d_min <= d_max.
        sfd_exponent: b of the cumulative SFD (> 0; default 2).
        depth_ratio: rim-crest-to-floor depth over D (> 0; default 0.2).
        rim_height_ratio: rim height above the surroundings over D, in [0, depth_ratio)
            (default 0.04).
        ejecta_extent_radii: where the ejecta end, in crater radii (> 1; default 3).
    """

    density_per_m2: float
    diameter_range_m: tuple[float, float]
    sfd_exponent: float = 2.0
    depth_ratio: float = 0.2
    rim_height_ratio: float = 0.04
    ejecta_extent_radii: float = 3.0

    def __post_init__(self) -> None:
        _as_float_fields(self, ("density_per_m2", "sfd_exponent", "depth_ratio",
                                "rim_height_ratio", "ejecta_extent_radii"))
        _as_range(self, "diameter_range_m")
        positive("density_per_m2", self.density_per_m2)
        positive("sfd_exponent", self.sfd_exponent)
        positive("depth_ratio", self.depth_ratio)
        if not 0.0 <= self.rim_height_ratio < self.depth_ratio:
            raise invalid("rim_height_ratio", self.rim_height_ratio,
                          f"must be in [0, depth_ratio={self.depth_ratio!r})")
        if self.ejecta_extent_radii <= 1.0:
            raise invalid("ejecta_extent_radii", self.ejecta_extent_radii, "must be > 1")

    def profile_m(self, r_over_radius: np.ndarray, diameter_m: float) -> np.ndarray:
        """Height relative to the surroundings at normalized radius r / R [m]."""
        r = np.asarray(r_over_radius, dtype=float)
        rim_m = self.rim_height_ratio * diameter_m
        bowl = rim_m - self.depth_ratio * diameter_m * (1.0 - r * r)
        e3 = self.ejecta_extent_radii ** -3
        ejecta = rim_m * np.clip((np.maximum(r, 1.0) ** -3 - e3) / (1.0 - e3), 0.0, None)
        return np.where(r <= 1.0, bowl, ejecta)


def sample_craters(rng: np.random.Generator, grid: TerrainGrid, field: CraterField):
    """Centres x, y [m] and diameters D [m] of the craters of ``field`` that touch the grid:
    a Poisson number over the grid grown by the widest ejecta blanket (so that the density is
    the same at the map's edges), uniform centres, power-law diameters."""
    rng, grid = _check_rng(rng), _check_grid(grid)
    reach_m = 0.5 * field.diameter_range_m[1] * field.ejecta_extent_radii
    x_min, x_max, y_min, y_max = grid.extent_m
    x_min, x_max, y_min, y_max = x_min - reach_m, x_max + reach_m, y_min - reach_m, y_max + reach_m
    n = rng.poisson(field.density_per_m2 * (x_max - x_min) * (y_max - y_min))
    x = rng.uniform(x_min, x_max, n)
    y = rng.uniform(y_min, y_max, n)
    d = sample_power_law(rng, n, *field.diameter_range_m, field.sfd_exponent)
    return x, y, d


def craters(rng: np.random.Generator, grid: TerrainGrid, density_per_m2: float,
            diameter_range_m: tuple[float, float], sfd_exponent: float = 2.0,
            depth_ratio: float = 0.2, rim_height_ratio: float = 0.04,
            ejecta_extent_radii: float = 3.0) -> np.ndarray:
    """Heights [m] of a cratered plain at z = 0: the craters of :func:`sample_craters` added
    (parameters: :class:`CraterField`)."""
    field = CraterField(density_per_m2, diameter_range_m, sfd_exponent, depth_ratio,
                        rim_height_ratio, ejecta_extent_radii)
    grid = _check_grid(grid)
    z = np.zeros(grid.shape)
    for cx, cy, d in zip(*sample_craters(rng, grid, field)):
        radius = 0.5 * d
        rows, cols = grid.cells_within(cx, cy, radius * field.ejecta_extent_radii)
        if rows.start == rows.stop or cols.start == cols.stop:
            continue
        x, y = _node_xy(grid, rows, cols)
        r = np.hypot(x - cx, y - cy) / radius
        z[rows, cols] += field.profile_m(r, d)
    return z.astype(np.float32)


# ---------------------------------------------------------------------- dunes
@dataclass(frozen=True)
class DuneField:
    """Transverse dunes: parallel asymmetric ridges across the wind.

    Along the wind each ridge rises over a gentle stoss (windward) side, a fraction
    ``asymmetry`` of the wavelength long, and falls over a steep lee (slip) face on the rest,
    each side a half-cosine (so the profile is smooth at crest and trough). The crest lines
    meander sideways by ``meander_amplitude_m`` with wavelength ``meander_wavelength_m``. The
    lee face's steepest slope, pi amplitude / ((1 - asymmetry) wavelength), must not exceed
    :data:`MAX_DUNE_LEE_SLOPE_DEG` (the angle of repose of dry sand).

    Attributes:
        wavelength_m: crest spacing [m] (> 0).
        amplitude_m: half the crest-to-trough height [m] (> 0); the mean height is 0.
        direction_deg: direction the wind blows towards (the lee faces look that way), counter-
            clockwise from +x [deg], finite.
        asymmetry: share of the wavelength taken by the stoss side, in [0.5, 1) (0.5:
            symmetric; default 0.75).
        meander_amplitude_m: sideways crest displacement [m] (>= 0; default 0.05 wavelength).
        meander_wavelength_m: along-crest wavelength of the meander [m] (> 0; default 5
            wavelengths).
    """

    wavelength_m: float
    amplitude_m: float
    direction_deg: float = 0.0
    asymmetry: float = 0.75
    meander_amplitude_m: float | None = None
    meander_wavelength_m: float | None = None

    def __post_init__(self) -> None:
        _as_float_fields(self, ("wavelength_m", "amplitude_m", "direction_deg", "asymmetry"))
        positive("wavelength_m", self.wavelength_m)
        positive("amplitude_m", self.amplitude_m)
        bounded("asymmetry", self.asymmetry, 0.5, 1.0, high_open=True)
        if self.meander_amplitude_m is None:
            object.__setattr__(self, "meander_amplitude_m", 0.05 * self.wavelength_m)
        if self.meander_wavelength_m is None:
            object.__setattr__(self, "meander_wavelength_m", 5.0 * self.wavelength_m)
        object.__setattr__(self, "meander_amplitude_m",
                           non_negative("meander_amplitude_m", self.meander_amplitude_m))
        object.__setattr__(self, "meander_wavelength_m",
                           positive("meander_wavelength_m", self.meander_wavelength_m))
        lee_deg = math.degrees(math.atan(self.lee_slope))
        if lee_deg > MAX_DUNE_LEE_SLOPE_DEG:
            raise invalid("amplitude_m", self.amplitude_m,
                          f"gives a lee face of {lee_deg:.1f} deg (pi amplitude / ((1 - "
                          f"asymmetry) wavelength)), steeper than the angle of repose "
                          f"{MAX_DUNE_LEE_SLOPE_DEG:g} deg; lower it or lengthen the dunes")

    @property
    def lee_slope(self) -> float:
        """Steepest gradient of the lee face (tan of its angle)."""
        return math.pi * self.amplitude_m / ((1.0 - self.asymmetry) * self.wavelength_m)

    def profile(self, phase: np.ndarray) -> np.ndarray:
        """Ridge profile in [-1, 1] at phase (in wavelengths, any real): rising over the
        first ``asymmetry`` of each period, falling over the rest."""
        q = np.mod(phase, 1.0)
        a = self.asymmetry
        rise = -np.cos(np.pi * q / a)
        fall = np.cos(np.pi * (q - a) / (1.0 - a))
        return np.where(q < a, rise, fall)


def dunes(rng: np.random.Generator, grid: TerrainGrid, wavelength_m: float,
          amplitude_m: float, direction_deg: float = 0.0, asymmetry: float = 0.75,
          meander_amplitude_m: float | None = None,
          meander_wavelength_m: float | None = None) -> np.ndarray:
    """Heights [m] of a transverse dune field of mean height 0 (parameters:
    :class:`DuneField`); the generator draws the ridges' phase and the meander's phase."""
    field = DuneField(wavelength_m, amplitude_m, direction_deg, asymmetry, meander_amplitude_m,
                      meander_wavelength_m)
    rng, grid = _check_rng(rng), _check_grid(grid)
    phase0, meander_phase = rng.uniform(0.0, 2.0 * math.pi, 2)
    a = math.radians(field.direction_deg)
    z = np.empty(grid.shape, dtype=np.float32)
    x = grid.node_x_m()
    for j, y in enumerate(grid.node_y_m()):  # row by row: no (ny, nx) float64 temporaries
        along = x * math.cos(a) + y * math.sin(a)
        across = -x * math.sin(a) + y * math.cos(a)
        shift = field.meander_amplitude_m * np.sin(
            2.0 * math.pi * across / field.meander_wavelength_m + meander_phase)
        z[j] = field.amplitude_m * field.profile((along + shift) / field.wavelength_m
                                                 + phase0 / (2.0 * math.pi))
    return z


# ---------------------------------------------------------------------- rocks
@dataclass(frozen=True)
class RockField:
    """Scattered rocks as Gaussian bumps, height ``height_ratio`` D and standard deviation
    D / 4 (so the bump is about D wide at its base), diameters from a power law N(>D) ∝ D^-b
    as rock counts on Mars follow (Golombek & Rapp 1997 give an exponential in D; a power law
    over a narrow range is close to it). Overlapping rocks add.

    Attributes:
        density_per_m2: rocks with D >= d_min per square metre (> 0).
        diameter_range_m: (d_min, d_max) [m], 0 < d_min <= d_max.
        height_ratio: height over diameter (> 0; default 0.5: rocks half buried).
        size_exponent: b of the cumulative size distribution (> 0; default 2.5).
    """

    density_per_m2: float
    diameter_range_m: tuple[float, float]
    height_ratio: float = 0.5
    size_exponent: float = 2.5

    def __post_init__(self) -> None:
        _as_float_fields(self, ("density_per_m2", "height_ratio", "size_exponent"))
        _as_range(self, "diameter_range_m")
        positive("density_per_m2", self.density_per_m2)
        positive("height_ratio", self.height_ratio)
        positive("size_exponent", self.size_exponent)


#: A rock's bump is cut off at this many standard deviations (exp(-4.5) ≈ 1 % of its height).
ROCK_CUTOFF_SIGMAS = 3.0


def sample_rocks(rng: np.random.Generator, grid: TerrainGrid, field: RockField):
    """Centres x, y [m] and diameters [m] of the rocks on the grid (Poisson count)."""
    rng, grid = _check_rng(rng), _check_grid(grid)
    x_min, x_max, y_min, y_max = grid.extent_m
    n = rng.poisson(field.density_per_m2 * grid.area_m2)
    x = rng.uniform(x_min, x_max, n)
    y = rng.uniform(y_min, y_max, n)
    return x, y, sample_power_law(rng, n, *field.diameter_range_m, field.size_exponent)


def rocks(rng: np.random.Generator, grid: TerrainGrid, density_per_m2: float,
          diameter_range_m: tuple[float, float], height_ratio: float = 0.5,
          size_exponent: float = 2.5) -> np.ndarray:
    """Heights [m] of rocks on a plain at z = 0 (parameters: :class:`RockField`)."""
    field = RockField(density_per_m2, diameter_range_m, height_ratio, size_exponent)
    grid = _check_grid(grid)
    z = np.zeros(grid.shape)
    for cx, cy, d in zip(*sample_rocks(rng, grid, field)):
        sigma = 0.25 * d
        rows, cols = grid.cells_within(cx, cy, ROCK_CUTOFF_SIGMAS * sigma)
        if rows.start == rows.stop or cols.start == cols.stop:
            continue
        x, y = _node_xy(grid, rows, cols)
        z[rows, cols] += field.height_ratio * d * np.exp(
            -((x - cx) ** 2 + (y - cy) ** 2) / (2.0 * sigma * sigma))
    return z.astype(np.float32)


# ---------------------------------------------------------------------- recipe
@dataclass(frozen=True)
class TerrainRecipe:
    """A procedural terrain: a grid, a base slope (as :func:`plane`) and optional craters,
    dunes and rocks, summed. Frozen and hashable (a field of a frozen config).

    ``build(rng)`` draws each feature from its own child of ``rng`` (``rng.spawn``), so that
    adding rocks to a recipe leaves its craters where they were.

    Attributes:
        grid: the map's :class:`~rover_env.terrain_grid.TerrainGrid`.
        slope_deg: base slope in [0, 60) deg (default 0).
        craters, dunes, rocks: the features' parameters, or None (the default) for none.
        collision_cell_size_m: passed to :class:`HeightMapTerrain` (default: its default).
    """

    grid: TerrainGrid
    slope_deg: float = 0.0
    craters: CraterField | None = None
    dunes: DuneField | None = None
    rocks: RockField | None = None
    collision_cell_size_m: float | None = None

    def __post_init__(self) -> None:
        _check_grid(self.grid)
        object.__setattr__(self, "slope_deg",
                           bounded("slope_deg", self.slope_deg, 0.0,
                                   math.degrees(MAX_SLOPE_RAD), " deg", high_open=True))
        for name, kind in (("craters", CraterField), ("dunes", DuneField),
                           ("rocks", RockField)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                raise invalid(name, value, f"must be a {kind.__name__} or None")
        if self.collision_cell_size_m is not None:
            object.__setattr__(self, "collision_cell_size_m",
                               positive("collision_cell_size_m", self.collision_cell_size_m))

    def heights_m(self, rng: np.random.Generator) -> np.ndarray:
        """The summed heights, float32 (ny, nx) [m]."""
        crater_rng, dune_rng, rock_rng = _check_rng(rng).spawn(3)
        z = plane(self.grid, self.slope_deg)
        if self.craters is not None:
            z += craters(crater_rng, self.grid, **asdict(self.craters))
        if self.dunes is not None:
            z += dunes(dune_rng, self.grid, **asdict(self.dunes))
        if self.rocks is not None:
            z += rocks(rock_rng, self.grid, **asdict(self.rocks))
        return z

    def build(self, rng: np.random.Generator) -> HeightMapTerrain:
        """The terrain of this recipe for the generator state ``rng``."""
        return HeightMapTerrain(self.heights_m(rng), self.grid.cell_size_m, self.grid.origin_m,
                                self.collision_cell_size_m)


#: Built-in recipes by name (``gym.make(..., height_map=name)``). Their base slope is the
#: episode's (the slope task replaces ``slope_deg``). Sized for the paper's rover (0.09 m
#: wheels, 0.5 m wheelbase): craters 0.4 per m^2 up to 1.2 m across (0.24 m deep), dunes 5 cm high, 2 rocks per m^2
#: up to 12 cm across (6 cm high, two thirds of a wheel radius); the dunes' crests run across
#: the traverse (wind along +x).
TERRAIN_RECIPES: dict[str, TerrainRecipe] = {
    "cratered": TerrainRecipe(COURSE_GRID, craters=CraterField(0.4, (0.3, 1.2))),
    "dunes": TerrainRecipe(COURSE_GRID, dunes=DuneField(1.5, 0.025)),
    "rocky": TerrainRecipe(COURSE_GRID, rocks=RockField(2.0, (0.04, 0.12))),
    "mixed": TerrainRecipe(COURSE_GRID, craters=CraterField(0.2, (0.3, 1.0)),
                           dunes=DuneField(2.0, 0.015, direction_deg=60.0),
                           rocks=RockField(1.0, (0.04, 0.10))),
    # the traverse's (TRAVERSE_GRID): scattered rocks; craters with rocks between them
    "traverse_rocky": TerrainRecipe(TRAVERSE_GRID, rocks=RockField(1.0, (0.04, 0.10))),
    "traverse_cratered": TerrainRecipe(TRAVERSE_GRID, craters=CraterField(0.3, (0.3, 1.2)),
                                       rocks=RockField(0.5, (0.04, 0.10))),
}
