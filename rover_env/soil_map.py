"""Which soil lies where: a per-node soil index on the height map's grid, and drift patches.

A :class:`SoilMap` holds a uint8 index per grid node (1 byte a node: 4 MB for a 100 m x 100 m
map at 5 cm) into a tuple of :class:`~rover_env.terramechanics.soil.SoilParameters`, on the
grid convention of :class:`~rover_env.terrain_grid.TerrainGrid`; a wheel reads the soil of the
node nearest to it. :func:`drifts` makes patches of loose drift sand in a firm crust, the
ground that traps rovers on Mars (Spirit at Troy, Opportunity at Purgatory ripple).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .terrain_grid import COURSE_GRID, TRAVERSE_GRID, TerrainGrid
from .terramechanics.soil import SOIL_PRESETS, SoilParameters
from .validation import bounded, invalid, is_int, positive

__all__ = ["SoilMap", "SoilMapRecipe", "SOIL_MAP_RECIPES", "drifts", "drift_soil_map", "FIRM_CRUST",
           "DRIFT_SAND", "MAX_SOILS"]

#: Most soils of a map (the indices are uint8).
MAX_SOILS = 256

#: The firm crust between drifts: Wong's LETE sand, the densest, stiffest sand of the presets
#: (plate pressure ~160 kPa at 1 cm under a 10 cm plate, with 1.3 kPa cohesion): a wheel
#: barely sinks, as on a cemented duricrust.
FIRM_CRUST: SoilParameters = SOIL_PRESETS["lete_sand"]
#: The loose drift sand: Wong's dry sand (Land Locomotion Lab), the loosest sand of the presets
#: with a rover-scale sinkage (plate pressure ~10 kPa at 1 cm, n = 1.1 so it keeps giving way,
#: friction angle 28 deg, the lowest of the sands): what a wind-blown drift is.
DRIFT_SAND: SoilParameters = SOIL_PRESETS["dry_sand_lll"]


class SoilMap:
    """Soil of every grid node: ``indices[j, i]`` into ``soils`` at world
    ``(x0 + i * cell_size_m, y0 + j * cell_size_m)``. Read-only.

    Args:
        indices: integer array (ny, nx), ny, nx >= 2, each in [0, len(soils)); stored as a
            read-only uint8 copy.
        soils: one or more SoilParameters (at most 256).
        cell_size_m: node spacing [m] (> 0).
        origin_m: world (x, y) of node [0, 0] [m]; default: the grid centred on the origin.
    """

    __slots__ = ("_indices", "_soils", "_grid")

    def __init__(self, indices, soils, cell_size_m: float, origin_m=None) -> None:
        soils = tuple(soils)
        if not 1 <= len(soils) <= MAX_SOILS:
            raise invalid("soils", soils, f"must hold 1 to {MAX_SOILS} SoilParameters")
        for k, soil in enumerate(soils):
            if not isinstance(soil, SoilParameters):
                raise invalid(f"soils[{k}]", soil, "must be a SoilParameters")
        a = np.asarray(indices)
        if a.ndim != 2 or a.shape[0] < 2 or a.shape[1] < 2:
            raise invalid("indices", f"<array of shape {a.shape}>",
                          "must be a 2-D array (ny, nx) with ny, nx >= 2")
        if not np.issubdtype(a.dtype, np.integer):
            raise invalid("indices", f"<array of dtype {a.dtype}>", "must be integers")
        lo, hi = int(a.min()), int(a.max())
        if lo < 0 or hi >= len(soils):
            raise invalid("indices", f"<array with values in [{lo}, {hi}]>",
                          f"must be in [0, {len(soils) - 1}] (len(soils) = {len(soils)})")
        a = np.array(a, dtype=np.uint8, order="C")
        a.setflags(write=False)
        self._indices = a
        self._soils = soils
        self._grid = TerrainGrid(a.shape[1], a.shape[0], cell_size_m, origin_m)

    @classmethod
    def uniform(cls, soil: SoilParameters, grid: TerrainGrid) -> SoilMap:
        """One soil everywhere on ``grid``."""
        return cls(np.zeros(grid.shape, dtype=np.uint8), (soil,), grid.cell_size_m,
                   grid.origin_m)

    @property
    def indices(self) -> np.ndarray:
        """The read-only uint8 index array (ny, nx)."""
        return self._indices

    @property
    def soils(self) -> tuple[SoilParameters, ...]:
        """The soils the indices point into."""
        return self._soils

    @property
    def grid(self) -> TerrainGrid:
        """The map's grid."""
        return self._grid

    def __setattr__(self, name, value):
        if hasattr(self, "_grid"):
            raise AttributeError(f"SoilMap is read-only (cannot set {name!r})")
        object.__setattr__(self, name, value)

    def index_at(self, x_m, y_m) -> np.ndarray:
        """Soil index (intp) of the node nearest to world (x, y), clamped to the map outside
        it; shape broadcast(x, y).shape."""
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        g = self._grid
        x0, y0 = g.origin_m
        i = np.clip(np.rint((x - x0) / g.cell_size_m), 0, g.nx - 1).astype(np.intp)
        j = np.clip(np.rint((y - y0) / g.cell_size_m), 0, g.ny - 1).astype(np.intp)
        return self._indices[j, i].astype(np.intp)

    def soils_at(self, x_m, y_m) -> list[SoilParameters]:
        """The SoilParameters at each point of world (x, y), flattened in C order (one per
        wheel for the wheels' centre arrays)."""
        return [self._soils[k] for k in self.index_at(x_m, y_m).ravel()]

    def cover_fraction(self, soil_index: int) -> float:
        """Share of the nodes with soil ``soil_index``."""
        return float(np.count_nonzero(self._indices == soil_index)) / self._indices.size


def _smooth_noise(rng: np.random.Generator, shape: tuple[int, int], sigma_cells: float):
    """White noise smoothed by a Gaussian of ``sigma_cells`` (FFT on a grid padded by 3 sigma,
    so that the field does not wrap round the map's edges), float32 ``shape`` (half the
    transient memory of float64; the threshold needs no more)."""
    pad = int(math.ceil(3.0 * sigma_cells))
    ny, nx = shape[0] + 2 * pad, shape[1] + 2 * pad
    noise = rng.standard_normal((ny, nx), dtype=np.float32)
    ky = np.fft.fftfreq(ny)[:, None]
    kx = np.fft.rfftfreq(nx)[None, :]
    kernel = np.exp(-2.0 * (math.pi * sigma_cells) ** 2 * (kx * kx + ky * ky)).astype(np.float32)
    field = np.fft.irfft2(np.fft.rfft2(noise) * kernel, s=(ny, nx))
    return field[pad:pad + shape[0], pad:pad + shape[1]]


def drifts(rng: np.random.Generator, grid: TerrainGrid, base_soil_index: int = 0,
           drift_soil_index: int = 1, cover_fraction: float = 0.3,
           patch_scale_m: float = 2.0) -> np.ndarray:
    """A uint8 index array (ny, nx) of drift patches: ``drift_soil_index`` where a smoothed
    noise field exceeds its (1 - cover_fraction) quantile, ``base_soil_index`` elsewhere, so
    the drifts cover ``cover_fraction`` of the nodes (to one node, bar ties).

    Args:
        rng: the generator of the noise.
        grid: the map's grid.
        base_soil_index, drift_soil_index: soil indices, ints in [0, 255].
        cover_fraction: share of the map under drift, in [0, 1].
        patch_scale_m: standard deviation of the Gaussian smoothing [m] (> 0): patches are
            typically 2-4 times as wide.
    """
    if not isinstance(rng, np.random.Generator):
        raise invalid("rng", rng, "must be a numpy.random.Generator")
    if not isinstance(grid, TerrainGrid):
        raise invalid("grid", grid, "must be a TerrainGrid")
    for name, value in (("base_soil_index", base_soil_index),
                        ("drift_soil_index", drift_soil_index)):
        if not is_int(value) or not 0 <= value < MAX_SOILS:
            raise invalid(name, value, f"must be an int in [0, {MAX_SOILS - 1}]")
    cover_fraction = bounded("cover_fraction", cover_fraction, 0.0, 1.0)
    patch_scale_m = positive("patch_scale_m", patch_scale_m)
    field = _smooth_noise(rng, grid.shape, patch_scale_m / grid.cell_size_m)
    out = np.full(grid.shape, base_soil_index, dtype=np.uint8)
    k = round(cover_fraction * field.size)  # nodes under drift
    if k > 0:
        threshold = np.partition(field.ravel(), field.size - k)[field.size - k]
        out[field >= threshold] = drift_soil_index
    return out


def drift_soil_map(rng: np.random.Generator, grid: TerrainGrid, cover_fraction: float = 0.3,
                   patch_scale_m: float = 2.0, crust: SoilParameters = FIRM_CRUST,
                   drift: SoilParameters = DRIFT_SAND) -> SoilMap:
    """A SoilMap of ``drift`` patches (index 1) in ``crust`` (index 0) (:func:`drifts`)."""
    indices = drifts(rng, grid, 0, 1, cover_fraction, patch_scale_m)
    return SoilMap(indices, (crust, drift), grid.cell_size_m, grid.origin_m)


@dataclasses.dataclass(frozen=True)
class SoilMapRecipe:
    """Drift patches of ``drift`` soil in a ``crust`` (:func:`drift_soil_map`), drawn per
    episode: frozen and hashable, a field of a frozen config.

    Attributes:
        grid: the map's :class:`~rover_env.terrain_grid.TerrainGrid`.
        cover_fraction: share of the map under drift, in [0, 1].
        patch_scale_m: smoothing scale of the patches [m] (> 0; :func:`drifts`).
        crust, drift: the two soils (SoilParameters or names in ``SOIL_PRESETS``).
    """

    grid: TerrainGrid
    cover_fraction: float = 0.3
    patch_scale_m: float = 0.5
    crust: SoilParameters | str = FIRM_CRUST
    drift: SoilParameters | str = DRIFT_SAND

    def __post_init__(self) -> None:
        if not isinstance(self.grid, TerrainGrid):
            raise invalid("grid", self.grid, "must be a TerrainGrid")
        object.__setattr__(self, "cover_fraction",
                           bounded("cover_fraction", self.cover_fraction, 0.0, 1.0))
        object.__setattr__(self, "patch_scale_m", positive("patch_scale_m", self.patch_scale_m))
        for name in ("crust", "drift"):
            value = getattr(self, name)
            if isinstance(value, str):
                if value not in SOIL_PRESETS:
                    raise invalid(name, value, f"must be SoilParameters or one of "
                                  f"{sorted(SOIL_PRESETS)}")
                object.__setattr__(self, name, SOIL_PRESETS[value])
            elif not isinstance(value, SoilParameters):
                raise invalid(name, value, "must be SoilParameters or a preset name")

    @property
    def soils(self) -> tuple[SoilParameters, SoilParameters]:
        """(crust, drift): index 0 and 1 of the maps this recipe builds."""
        return self.crust, self.drift

    def build(self, rng: np.random.Generator) -> SoilMap:
        """The soil map of this recipe for the generator state ``rng``."""
        return drift_soil_map(rng, self.grid, self.cover_fraction, self.patch_scale_m,
                              self.crust, self.drift)


#: Built-in soil-map recipes by name (``gym.make(..., soil_map=name)``), on the grid of the
#: built-in height-map recipes: a third of the course (a quarter of the traverse's map) under
#: drift sand in patches about 1-2 m across, in the firm crust.
SOIL_MAP_RECIPES: dict[str, SoilMapRecipe] = {
    "drifts": SoilMapRecipe(COURSE_GRID),
    "traverse_drifts": SoilMapRecipe(TRAVERSE_GRID, cover_fraction=0.25),
}
