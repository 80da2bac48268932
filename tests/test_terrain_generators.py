"""Procedural height maps: the plane against SlopeTerrain, determinism, crater statistics and
shape, dune asymmetry, rocks, the recipe and input checks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rover_env.height_map import HeightMapTerrain
from rover_env.terrain import SlopeTerrain
from rover_env.terrain_generators import (
    CraterField,
    DuneField,
    RockField,
    TerrainRecipe,
    craters,
    dunes,
    plane,
    rocks,
    sample_craters,
)
from rover_env.terrain_grid import TerrainGrid

GRID = TerrainGrid.from_size(20.0, 0.1)  # 201 x 201, centred


@pytest.mark.parametrize("slope_deg", [0.0, 10.0, 25.0])
def test_plane_equals_slope_terrain_inside_the_map(slope_deg):
    t = HeightMapTerrain(plane(GRID, slope_deg), GRID.cell_size_m)
    s = SlopeTerrain(math.radians(slope_deg))
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-10.0, 10.0, 200), rng.uniform(-10.0, 10.0, 200)
    h, n = t.height_and_normal(x, y)
    # float32 heights (|z| <= 4.7 m): 1e-6 m, and gradients from them 1e-5
    np.testing.assert_allclose(h, s.height_m(x, y), atol=1e-6)
    np.testing.assert_allclose(n, s.normal(x, y), atol=1e-5)
    assert t.slope_rad == pytest.approx(math.radians(slope_deg), abs=1e-6)


def _crater_field(**kw):
    return {"density_per_m2": 0.05, "diameter_range_m": (0.5, 4.0), **kw}


@pytest.mark.parametrize("make", [
    lambda rng: craters(rng, GRID, **_crater_field()),
    lambda rng: dunes(rng, GRID, 3.0, 0.1, direction_deg=20.0),
    lambda rng: rocks(rng, GRID, 0.5, (0.1, 0.4)),
])
def test_generators_are_deterministic_per_seed_and_differ_across_seeds(make):
    a, b, c = make(np.random.default_rng(1)), make(np.random.default_rng(1)), make(
        np.random.default_rng(2))
    assert a.dtype == np.float32 and a.shape == GRID.shape
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 1e-3


def test_crater_sizes_follow_the_cumulative_power_law():
    """20 000+ craters, b = 2 and 2.5: the slope of log N(>D) (the truncation at d_max undone)
    against log D over [d_min, 10 d_min] (300+ craters per bin) is -b within 0.1."""
    big = TerrainGrid.from_size(200.0, 1.0)
    for b in (2.0, 2.5):
        field = CraterField(0.5, (0.2, 20.0), sfd_exponent=b)
        _, _, d = sample_craters(np.random.default_rng(3), big, field)
        assert len(d) > 20000 and d.min() >= 0.2 and d.max() <= 20.0
        sizes = np.geomspace(0.2, 2.0, 12)
        counts = np.array([(d >= s).sum() for s in sizes])
        # the truncated law N(>D) = n (D^-b - d_max^-b) / (d_min^-b - d_max^-b), undone
        power = counts / len(d) * (0.2 ** -b - 20.0 ** -b) + 20.0 ** -b
        slope = np.polyfit(np.log(sizes), np.log(power), 1)[0]
        assert slope == pytest.approx(-b, abs=0.1)


def test_crater_count_and_shape():
    field = CraterField(0.01, (2.0, 2.0))
    big = TerrainGrid.from_size(100.0, 0.5)
    x, _, _ = sample_craters(np.random.default_rng(4), big, field)
    grown = (100.0 + 2 * 3.0) ** 2  # the grid grown by the ejecta reach (3 radii of 1 m)
    assert len(x) == pytest.approx(0.01 * grown, rel=0.2)
    r = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 4.0])
    z = field.profile_m(r, 2.0)
    # floor 0.2 D below the rim crest, rim 0.04 D up, ejecta thinning to zero at 3 radii
    assert z[0] == pytest.approx(0.04 * 2.0 - 0.2 * 2.0)
    assert z[2] == pytest.approx(0.04 * 2.0) and 0.0 < z[3] < z[2]
    assert z[4] == pytest.approx(0.0) and z[5] == 0.0


def test_dunes_have_a_gentle_stoss_and_a_steep_lee():
    grid = TerrainGrid.from_size((30.0, 2.0), 0.02)
    field = DuneField(5.0, 0.15, direction_deg=0.0, asymmetry=0.8, meander_amplitude_m=0.0)
    z = dunes(np.random.default_rng(5), grid, **dataclasses.asdict(field)).astype(float)
    dz = np.diff(z[50]) / 0.02  # along +x, the wind's direction
    assert dz.max() == pytest.approx(math.pi * 0.15 / (0.8 * 5.0), rel=0.02)  # stoss
    assert -dz.min() == pytest.approx(field.lee_slope, rel=0.02)  # lee, 4x steeper
    assert z.max() == pytest.approx(0.15, abs=1e-3) and z.min() == pytest.approx(-0.15, abs=1e-3)
    # wind along +y: the profile runs along y instead
    zy = dunes(np.random.default_rng(5), TerrainGrid.from_size((2.0, 30.0), 0.02),
               5.0, 0.15, direction_deg=90.0, asymmetry=0.8, meander_amplitude_m=0.0)
    assert np.abs(np.diff(zy, axis=1)).max() < 1e-6 < np.abs(np.diff(zy, axis=0)).max()


def test_rocks_are_bumps_of_the_given_size():
    grid = TerrainGrid.from_size(10.0, 0.02)
    z = rocks(np.random.default_rng(6), grid, 0.2, (0.3, 0.3), height_ratio=0.5)
    assert z.min() >= 0.0 and 0.14 <= z.max() <= 0.15 * 3  # grid sampling; overlaps add
    assert 0.0 < (z > 0.01).mean() < 0.2


def test_recipe_sums_its_features_and_is_hashable():
    rec = TerrainRecipe(GRID, slope_deg=5.0, craters=CraterField(**_crater_field()),
                        dunes=DuneField(4.0, 0.1), rocks=RockField(0.5, (0.1, 0.3)))
    same = TerrainRecipe(GRID, slope_deg=5.0, craters=CraterField(**_crater_field()),
                         dunes=DuneField(4.0, 0.1), rocks=RockField(0.5, (0.1, 0.3)))
    assert rec == same and hash(rec) == hash(same) and len({rec, same}) == 1
    t = rec.build(np.random.default_rng(8))
    assert isinstance(t, HeightMapTerrain) and t.heights_m.shape == GRID.shape
    np.testing.assert_array_equal(t.heights_m, same.build(np.random.default_rng(8)).heights_m)
    assert t.slope_rad == pytest.approx(math.radians(5.0), abs=math.radians(1.0))
    # each feature has its own stream: dropping the rocks keeps the craters and dunes
    no_rocks = dataclasses.replace(rec, rocks=None).heights_m(np.random.default_rng(8))
    child = np.random.default_rng(8).spawn(3)[2]
    np.testing.assert_allclose(no_rocks + rocks(child, GRID, 0.5, (0.1, 0.3)), t.heights_m,
                               atol=1e-5)


@pytest.mark.parametrize("make, field", [
    (lambda: CraterField(0.0, (1.0, 2.0)), "density_per_m2"),
    (lambda: CraterField(0.1, (2.0, 1.0)), "diameter_range_m"),
    (lambda: CraterField(0.1, (0.0, 1.0)), "diameter_range_m"),
    (lambda: CraterField(0.1, (1.0, 2.0), sfd_exponent=-1.0), "sfd_exponent"),
    (lambda: CraterField(0.1, (1.0, 2.0), rim_height_ratio=0.3), "rim_height_ratio"),
    (lambda: CraterField(0.1, (1.0, 2.0), ejecta_extent_radii=1.0), "ejecta_extent_radii"),
    (lambda: DuneField(0.0, 0.1), "wavelength_m"),
    (lambda: DuneField(5.0, 1.0), "amplitude_m"),  # lee face steeper than the angle of repose
    (lambda: DuneField(5.0, 0.1, asymmetry=1.0), "asymmetry"),
    (lambda: DuneField(5.0, 0.1, meander_wavelength_m=0.0), "meander_wavelength_m"),
    (lambda: RockField(0.1, (0.1, 0.2), height_ratio=0.0), "height_ratio"),
    (lambda: RockField(math.nan, (0.1, 0.2)), "density_per_m2"),
    (lambda: plane(GRID, 60.0), "slope_deg"),
    (lambda: TerrainRecipe(GRID, slope_deg=-1.0), "slope_deg"),
    (lambda: TerrainRecipe(GRID, craters=DuneField(5.0, 0.1)), "craters"),
    (lambda: TerrainRecipe((10, 10)), "grid"),
    (lambda: craters(1, GRID, 0.1, (1.0, 2.0)), "rng"),
    (lambda: TerrainGrid.from_size(1.05, 0.1), "size_m"),
    (lambda: TerrainGrid(1, 5, 0.1), "nx"),
])
def test_bad_parameters_name_the_field(make, field):
    with pytest.raises(ValueError, match=f"^{field}="):
        make()
